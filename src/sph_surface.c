/*
 * sph_surface.c - surface tension as a continuum surface force (J. U.
 * Brackbill, D. B. Kothe and C. Zemach, JCP 100, 1992; in SPH: J. P. Morris,
 * "Simulating surface tension with smoothed particle hydrodynamics", IJNMF
 * 33, 2000), fluid.surface_tension = sigma in N/m, with wall adhesion.
 * Both solvers call it at the end of the force pass.
 *
 * The colour c is 1 in the liquid and 0 outside; its gradient, the
 * surface's inward normal with |n| a delta function across the surface
 * (its integral through the surface is 1), is
 *   n_i = sum_j V_j grad W_ij + sum_b a_b (psi_b / rho0) grad W_ib        (Morris eq. 21)
 * (V_j = m / rho_j, the cubic spline), a_b the adhesion of boundary particle
 * b's collider: a wall of adhesion 1 counts as liquid (no liquid-wall
 * surface: the liquid wets it), 0 as empty space (the liquid-wall surface
 * costs sigma, like a free one).  Measured on sessile_drop_2d (a square
 * of water on a plate, no gravity): adhesion 1 spreads it to a contact
 * angle of 22-35 degrees; 0 and 0.5 make it leave the plate as it rounds
 * (Young's cos theta = 2 a - 1, which this colour model suggests, would
 * give 180 and 90 degrees: not reached).  Measured at stop 27, not shipped:
 * the wall as empty space in the colour and adhesion as a wall attraction
 * U_i = -C a sum_b psi_b W_ib, C such that a liquid half-space on a flat wall
 * gains the work of adhesion 2 a sigma per area (Young's split): adhesion 1
 * spread contact_angle_wetting_2d to 2.6 degrees and 0 gave 180, but 0.5 is
 * bistable (5 degrees with C, 153 with C / 2, and the drop left the plate,
 * 180, with C / 4 and 3 C / 4), so no angle in between is reliable.
 * The force per volume is
 *   f_i = sigma kappa_i n_i / I_i,   kappa_i = -div (n / |n|)_i,          (Morris eq. 12)
 * so a disc of radius R (a sphere) gets the Laplace jump sigma / R (2 sigma / R).
 *
 * The curvature.  Morris's SPH divergence sum_j V_j (nh_j - nh_i) . grad W_ij
 * assumes a full kernel; at a free surface the neighbours with a normal lie
 * in a band a few spacings thick, and it was measured 12-20 times the true
 * curvature on a disc.  Here it is the band's surface divergence of the
 * unit normals nh = n / |n|,
 *   G_i = sum_j V_j P (nh_j - nh_i) (P (x_j - x_i))^T w_ij,
 *   M_i = sum_j V_j P (x_j - x_i) (P (x_j - x_i))^T w_ij,   w_ij = |W'(r)| / r,
 *   div nh_i = tr(G_i M_i^+),
 * over the band's neighbours j (|n_j| >= SPH_SURFACE_BAND / h), P = I - nh_i
 * nh_i^T the tangent plane's projector and M^+ the inverse in that plane:
 * exact for a linear field whatever the band's shape (the corrected gradient
 * of Bonet and Lok, CMAME 180, 1999, restricted to the surface).  Without
 * the projection the band's thin direction amplified the normals' noise
 * (kappa h ~ 2.5 on a disc of kappa h = 0.1).  kappa is bounded by (d - 1)
 * SPH_SURFACE_KAPPA_MAX / h (a radius of h); a particle whose band
 * neighbours lie across the surface rather than along it sticks out (a tip:
 * the bound) or sits alone (0).
 *
 * Away from walls neither the normals nor kappa are smoothed.  Smoothing
 * each once over the band (a Shepard mean, as this file did everywhere to
 * stop 22) took the noise out of a drop at rest (the surface force per area
 * on drop_2d within 2.4% of sigma / R, 20% without) but made the force
 * non-conservative: started near rest, the n = 2 mode of a drop grew by
 * itself as e^(9 t), and the oscillating drop rang 37% slow with a negative
 * damping.  Without it the same drop rings within 3.5-9.1% of Rayleigh's
 * period and keeps decaying, so the force does no work of its own (at a
 * rate that is mostly numerical: README, "Verification").  Near a wall (a boundary particle within h)
 * the band is still smoothed: there the colour gradient mixes the liquid's
 * sum with the wall's, and unsmoothed the wetting drop of sessile_drop_2d
 * flung particles off its contact line and broke up by 0.9 s (make verify,
 * README "Fluid properties").
 *
 * The delta function.  The particles sample only the liquid's side of the
 * surface, so sum V |n| through it is not 1 (0.42 on the flat lattice at h
 * = 3 spacings, 0.56 on a settled disc): the force is divided by I_i, the
 * band's integral of |n| through the surface at i (band_integral).
 *
 * Only particles in the band feel the force, and the time step keeps the
 * capillary waves resolved down to a particle spacing dx: dt <= 0.25
 * sqrt(rho0 dx^3 / (2 pi sigma)) (Brackbill et al., eq. 60; sph_dt_limits).
 * kernel_radius must be 3 spacings: with 2 the band is one particle thick.
 *
 * Normals that face the wrong way.  The drops settle in layers, and in the
 * layer under the outermost one the colour gradient of some particles
 * points out of the liquid, against its band neighbours' (24 of drop_2d's
 * 156 band particles, 639 of drop_3d's 5228, at the end of make verify's
 * runs): the discrete colour gradient of a particle just inside a denser
 * outer layer.  Such a normal is not a sample of the surface's normal
 * field, and as a neighbour it pulled the outer layer's curvature down
 * (kappa r = 0.87 on drop_2d's outer ring) and the drops' surface force per
 * area 19-20% low.  So the curvature of a particle whose normal faces the
 * right way leaves out the neighbours whose normal does not (facing: the
 * sign of n_i . sum_j V_j W_ij n_j over the band), in the spirit of Morris's
 * filter, which leaves poorly defined normals out of the curvature.  The
 * particles themselves keep their force.  Measured on drop_2d at 24-48
 * particles across (R = 10 mm, every 4): before, the surface force per area
 * 0.3-20.4% low and the Laplace pressure 0.4-16.1% off, scattered with the
 * packing (32 across failed both at 18.3% and 16.1%); with the filter 0.2-6.8%
 * and 0.02-8.6%.  Tried and not shipped (stop 27): leaving those particles
 * out of the band altogether (the oscillating drop then gained energy), or
 * out of the band integral too (drop_2d's pressure 19% at 24 across), or
 * dividing by the signed band integral (n_j . nh_i, not |n_j|: an energy
 * source, the oscillating drop decaying at gamma = -0.5, 0.0, 0.70, 1.50 /s
 * for nu = 1, 2, 4, 8e-5 m^2/s, Lamb's 2 n (n - 1) nu / R^2 being 0.41 ...
 * 3.2).  With the filter the oscillating drop keeps decaying (no energy
 * source), but at a rate the set viscosity does not set, as before it
 * (README, "Verification").
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/sph.h"
#include "sph_internal.h"

/* particle i is in the surface band: |n_i|^2 >= band2 = (SPH_SURFACE_BAND / h)^2 */
static inline int in_band(const double *nv, int i, double band2)
{
    const double *v = nv + 3 * i;
    return v[0] * v[0] + v[1] * v[1] + v[2] * v[2] >= band2;
}

static inline double band_threshold2(const struct sph *s)
{
    double b = SPH_SURFACE_BAND / s->kern.h;
    return b * b;
}

int sph_surface_reserve(struct sph_surface *t, int n)
{
    if (n <= t->cap && t->n)
        return 0;
    int cap = n > 1024 ? n : 1024;
    double **a[] = {&t->n, &t->u, &t->w, &t->kappa, &t->ks, &t->band, &t->near_wall, &t->facing};
    const int width[] = {3, 3, 3, 1, 1, 1, 1, 1};
    for (size_t q = 0; q < sizeof a / sizeof a[0]; q++) {
        double *x = realloc(*a[q], (size_t)cap * (size_t)width[q] * sizeof(double));
        if (!x)
            return -1;
        *a[q] = x;
    }
    t->cap = cap;
    return 0;
}

void sph_surface_free(struct sph_surface *t)
{
    free(t->n), free(t->u), free(t->w), free(t->kappa), free(t->ks), free(t->band);
    free(t->near_wall), free(t->facing);
    memset(t, 0, sizeof *t);
}

/* n_i (above) into t->n */
static void colour_gradient(struct sph *s)
{
    const struct sph_particles *P = &s->P;
    const struct grid *g = &s->grid;
    const struct kernel *k = &s->kern;
    double *nv = s->surf.n;
    const int n = P->n, dim = s->prm.dim, per = sph_any_periodic(s);
    const double m = s->prm.mass, h2 = k->h2, rho0 = s->prm.rho0;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        struct nbrs f, b;
        fluid_nbrs(s, i, &f);
        boundary_nbrs(s, i, &b);
        double sx = 0, sy = 0, sz = 0;
        FOR_NBRS(f, jj, j)
        {
            double dx, dy, dz;
            SEPARATION(g, per, dim, P->x[i], P->y[i], P->z[i], P->x[j], P->y[j], P->z[j], dx,
                       dy, dz);
            double r2 = dx * dx + dy * dy + dz * dz;
            if (!(r2 < h2) || j == i)
                continue;
            double gw = m / P->rho[j] * kernel_cubic_grad_over_r(k, r2);
            sx += gw * dx, sy += gw * dy, sz += gw * dz;
        }
        int wall = 0;
        FOR_NBRS(b, jj, j)
        {
            double dx, dy, dz;
            SEPARATION(g, per, dim, P->x[i], P->y[i], P->z[i], s->B.x[j], s->B.y[j], s->B.z[j],
                       dx, dy, dz);
            double r2 = dx * dx + dy * dy + dz * dz, a = s->col[s->B.collider[j]].adhesion;
            if (!(r2 < h2))
                continue;
            wall = 1;
            if (!(a > 0))
                continue;
            double gw = a * s->B.psi[j] / rho0 * kernel_cubic_grad_over_r(k, r2);
            sx += gw * dx, sy += gw * dy, sz += gw * dz;
        }
        nv[3 * i] = sx, nv[3 * i + 1] = sy, nv[3 * i + 2] = sz;
        s->surf.near_wall[i] = wall;
    }
}

/* Over particle i's band neighbours j != i within h, in order: acc += V_j
 * W_ij f_j for a field f of width w (1 or 3); returns ws + sum_j V_j W_ij. */
static double band_sum(const struct sph *s, int i, const double *f, int w, double acc[3],
                       double ws)
{
    const struct sph_particles *P = &s->P;
    const struct grid *g = &s->grid;
    const struct kernel *k = &s->kern;
    const double *nv = s->surf.n;
    const int dim = s->prm.dim, per = sph_any_periodic(s);
    const double m = s->prm.mass, h2 = k->h2, band2 = band_threshold2(s);
    struct nbrs fl;
    fluid_nbrs(s, i, &fl);
    FOR_NBRS(fl, jj, j)
    {
        if (j == i || !in_band(nv, j, band2))
            continue;
        double dx, dy, dz;
        SEPARATION(g, per, dim, P->x[i], P->y[i], P->z[i], P->x[j], P->y[j], P->z[j], dx, dy,
                   dz);
        double r2 = dx * dx + dy * dy + dz * dz;
        if (!(r2 < h2))
            continue;
        double wj = m / P->rho[j] * kernel_cubic(k, r2);
        ws += wj;
        for (int c = 0; c < w; c++)
            acc[c] += wj * f[w * j + c];
    }
    return ws;
}

/* Weighted mean over particle i's band neighbours (itself included) of a
 * field f of width w (1 or 3) into out: sum V_j W_ij f_j / sum V_j W_ij,
 * for the particles of the band near a wall (t->near_wall); the others
 * keep f. */
static void band_smooth(struct sph *s, const double *f, int w, double *out)
{
    const struct sph_particles *P = &s->P;
    const double *nv = s->surf.n;
    const int n = P->n;
    const double m = s->prm.mass, band2 = band_threshold2(s);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        double acc[3] = {0, 0, 0};
        if (!(s->surf.near_wall[i] > 0)) {
            for (int c = 0; c < w; c++)
                acc[c] = f[w * i + c];
        } else if (in_band(nv, i, band2)) {
            const double wi = m / P->rho[i] * kernel_cubic(&s->kern, 0);
            for (int c = 0; c < w; c++)
                acc[c] = wi * f[w * i + c];
            const double ws = band_sum(s, i, f, w, acc, wi);
            for (int c = 0; c < w; c++)
                acc[c] /= ws;
        }
        for (int c = 0; c < w; c++)
            out[w * i + c] = acc[c];
    }
}

/* t->facing (see the top, "Normals that face the wrong way"): 1 for a band
 * particle whose colour gradient n_i has a positive component along its
 * band neighbours' kernel-weighted sum_j V_j W_ij n_j, 0 for one whose n_i
 * points against it; 1 outside the band. */
static void facing(struct sph *s)
{
    const double *nv = s->surf.n;
    double *out = s->surf.facing;
    const int n = s->P.n;
    const double band2 = band_threshold2(s);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        out[i] = 1.0;
        if (!in_band(nv, i, band2))
            continue;
        double mv[3] = {0, 0, 0};
        band_sum(s, i, nv, 3, mv, 0.0);
        if (mv[0] * nv[3 * i] + mv[1] * nv[3 * i + 1] + mv[2] * nv[3 * i + 2] < 0)
            out[i] = 0.0;
    }
}

/* kappa_i = -div nh_i (above) for the particles of the band, 0 elsewhere;
 * nh: the unit normals (3 per particle).  A particle whose normal faces
 * the right way leaves out the neighbours whose normal does not. */
static void curvature(struct sph *s, const double *nh)
{
    const struct sph_particles *P = &s->P;
    const struct grid *g = &s->grid;
    const struct kernel *k = &s->kern;
    const double *nv = s->surf.n;
    const double *fc = s->surf.facing;
    double *kap = s->surf.kappa;
    const int n = P->n, dim = s->prm.dim, per = sph_any_periodic(s);
    const double m = s->prm.mass, h2 = k->h2, band2 = band_threshold2(s);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        kap[i] = 0;
        if (!in_band(nv, i, band2))
            continue;
        const int sure = fc[i] > 0; /* i's normal faces the right way */
        double hx = nh[3 * i], hy = nh[3 * i + 1], hz = nh[3 * i + 2];
        double G[9] = {0}, M[6] = {0}; /* G row-major; M (xx, yy, zz, xy, xz, yz) */
        double F = 0;                  /* sum w |d|^2 before the projection */
        double Dn = 0;                 /* sum w d . nh: > 0 when they lie inside */
        struct nbrs f;
        fluid_nbrs(s, i, &f);
        FOR_NBRS(f, jj, j)
        {
            if (j == i || !in_band(nv, j, band2) || (sure && !(fc[j] > 0)))
                continue;
            double dx, dy, dz; /* x_i - x_j */
            SEPARATION(g, per, dim, P->x[i], P->y[i], P->z[i], P->x[j], P->y[j], P->z[j], dx,
                       dy, dz);
            double r2 = dx * dx + dy * dy + dz * dz;
            if (!(r2 < h2))
                continue;
            double w = -m / P->rho[j] * kernel_cubic_grad_over_r(k, r2); /* V |W'| / r */
            const double *uj = nh + 3 * j;
            double ex = uj[0] - hx, ey = uj[1] - hy, ez = uj[2] - hz;
            /* both onto the tangent plane of nh_i: the surface divergence */
            double en = ex * hx + ey * hy + ez * hz, dn = dx * hx + dy * hy + dz * hz;
            F += w * r2;
            Dn -= w * dn; /* d = x_j - x_i */
            ex -= en * hx, ey -= en * hy, ez -= en * hz;
            dx -= dn * hx, dy -= dn * hy, dz -= dn * hz;
            /* d = x_j - x_i = -(dx, dy, dz) */
            G[0] -= w * ex * dx, G[1] -= w * ex * dy, G[2] -= w * ex * dz;
            G[3] -= w * ey * dx, G[4] -= w * ey * dy, G[5] -= w * ey * dz;
            G[6] -= w * ez * dx, G[7] -= w * ez * dy, G[8] -= w * ez * dz;
            M[0] += w * dx * dx, M[1] += w * dy * dy, M[2] += w * dz * dz;
            M[3] += w * dx * dy, M[4] += w * dx * dz, M[5] += w * dy * dz;
        }
        double trM = M[0] + M[1] + M[2];
        /* the band's neighbours must spread along the surface: where they
         * lie mostly across it, the particle sticks out of the surface (its
         * neighbours inside: a tip, the largest curvature) or sits alone on
         * it, and the tangential derivatives are not measured */
        const double kmax = (dim - 1) * SPH_SURFACE_KAPPA_MAX / k->h; /* a radius of h */
        if (!(trM > 0.25 * F * (dim - 1) / dim)) {
            kap[i] = Dn > 0 ? kmax : 0.0;
            continue;
        }
        /* M lives in the tangent plane: M + trM nh nh^T is invertible and
         * its inverse is M's there (G nh = 0) */
        M[0] += trM * hx * hx, M[1] += trM * hy * hy, M[2] += trM * hz * hz;
        M[3] += trM * hx * hy, M[4] += trM * hx * hz, M[5] += trM * hy * hz;
        if (dim == 2) {
            M[2] = 1.0, M[4] = M[5] = 0.0; /* the z row: the identity's */
        } else {
            /* a band whose neighbours lie on one line of the tangent plane
             * is singular there (measured: a ball went non-finite at 0.59
             * s): 2e-4 of the mean eigenvalue in the plane makes the
             * inverse its pseudo-inverse on a line */
            double lam = 1e-4 * trM;
            M[0] += lam * (1 - hx * hx), M[1] += lam * (1 - hy * hy), M[2] += lam * (1 - hz * hz);
            M[3] -= lam * hx * hy, M[4] -= lam * hx * hz, M[5] -= lam * hy * hz;
        }
        double Mi[6];
        sym3_inverse(M, Mi);
        double div = G[0] * Mi[0] + G[1] * Mi[3] + G[2] * Mi[4] + G[3] * Mi[3] + G[4] * Mi[1] +
                     G[5] * Mi[5] + G[6] * Mi[4] + G[7] * Mi[5] + G[8] * Mi[2];
        /* a radius of curvature below h is not resolved: kappa = (d - 1) /
         * h.  (Measured: 1 / h in 3D, where 2 / R is 0.6 / h, cut the
         * noise's upper tail and left drop_3d's force 20% low, 2 / h 12.8%;
         * 2 / h in 2D made the sessile and oscillating drops shed particles.) */
        kap[i] = !isfinite(div) ? 0.0 : -div > kmax ? kmax : -div < -kmax ? -kmax : -div;
    }
}

/* I_i, the band's colour gradient integrated through the surface at i:
 *   I_i = sum_j V_j |n_j| W'_(d-1)(|P_i x_ij|)
 * over the band (i included), W'_(d-1) the cubic spline of support h in the
 * d - 1 dimensions of the tangent plane and P_i its projector.  On a flat
 * band it is the integral of |n| along the normal; the particles sample
 * only the liquid's side of the surface, so it is not 1 (0.42 on the flat
 * lattice at h = 3 s, 0.56 on a settled disc) and the force is divided by
 * it: its integral through the surface is then sigma kappa whatever the
 * particles' arrangement. */
static void band_integral(struct sph *s, const double *nh, double *out)
{
    const struct sph_particles *P = &s->P;
    const struct grid *g = &s->grid;
    const struct kernel *k = &s->kern;
    const double *nv = s->surf.n;
    const int n = P->n, dim = s->prm.dim, per = sph_any_periodic(s);
    const double m = s->prm.mass, h2 = k->h2, band2 = band_threshold2(s);
    /* the cubic spline's constant in d - 1 dimensions (support h) */
    const double c1 = dim == 3 ? 40.0 / (7.0 * M_PI * h2) : 4.0 / (3.0 * k->h);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        const double *ni = nv + 3 * i;
        double l2 = ni[0] * ni[0] + ni[1] * ni[1] + ni[2] * ni[2];
        out[i] = 0;
        if (!(l2 >= band2))
            continue;
        const double hx = nh[3 * i], hy = nh[3 * i + 1], hz = nh[3 * i + 2];
        double sum = m / P->rho[i] * sqrt(l2) * c1; /* j = i */
        struct nbrs f;
        fluid_nbrs(s, i, &f);
        FOR_NBRS(f, jj, j)
        {
            const double *nj = nv + 3 * j;
            double lj2 = nj[0] * nj[0] + nj[1] * nj[1] + nj[2] * nj[2];
            if (j == i || !(lj2 >= band2))
                continue;
            double dx, dy, dz;
            SEPARATION(g, per, dim, P->x[i], P->y[i], P->z[i], P->x[j], P->y[j], P->z[j], dx,
                       dy, dz);
            double r2 = dx * dx + dy * dy + dz * dz;
            if (!(r2 < h2))
                continue;
            double dn = dx * hx + dy * hy + dz * hz, t2 = r2 - dn * dn;
            sum += m / P->rho[j] * sqrt(lj2) * c1 * kernel_cubic_unit(k, t2 > 0 ? t2 : 0);
        }
        out[i] = sum;
    }
}

/* the unit vectors of f (3 per particle; 0 stays 0) in place */
static void normalise(int n, double *f)
{
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        double *v = f + 3 * i, l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        double il = l > 0 ? 1.0 / l : 0.0;
        v[0] *= il, v[1] *= il, v[2] *= il;
    }
}

double sph_surface_tension(struct sph *s)
{
    struct sph_particles *P = &s->P;
    struct sph_surface *t = &s->surf;
    const int n = P->n;
    colour_gradient(s);
    facing(s);
    /* the unit normals, smoothed near walls */
    memcpy(t->u, t->n, 3 * (size_t)n * sizeof *t->u);
    normalise(n, t->u);
    band_smooth(s, t->u, 3, t->w);
    normalise(n, t->w);
    double *x = t->u;
    t->u = t->w, t->w = x;
    curvature(s, t->u);
    band_smooth(s, t->kappa, 1, t->ks);
    x = t->kappa;
    t->kappa = t->ks, t->ks = x;
    band_integral(s, t->u, t->band);
    const double sigma = s->prm.sigma;
    const double *nv = t->n, *kap = t->kappa, *bi = t->band;
    double amax = 0;
#pragma omp parallel for schedule(static) reduction(max : amax)
    for (int i = 0; i < n; i++) {
        double c = bi[i] > 0 ? sigma * kap[i] / (P->rho[i] * bi[i]) : 0.0;
        P->ax[i] += c * nv[3 * i];
        P->ay[i] += c * nv[3 * i + 1];
        P->az[i] += c * nv[3 * i + 2];
        double a2 = P->ax[i] * P->ax[i] + P->ay[i] * P->ay[i] + P->az[i] * P->az[i];
        amax = a2 > amax ? a2 : amax;
    }
    return sqrt(amax);
}
