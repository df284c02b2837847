/*
 * sph_mueller.c - the weakly compressible SPH fluid of M. Mueller, D. Charypar
 * and M. Gross, "Particle-based fluid simulation for interactive
 * applications", SCA 2003 (fluid.solver = mueller, the seed's model), over
 * the shared particle state, grid, neighbour lists and boundary particles of
 * sph.c.
 *
 * One step:
 *   neighbours -> density (eq. 3, poly6, sph.c) -> pressure from the
 *   equation of state (eq. 12, or Tait's) -> forces: pressure (eq. 10, the
 *   spiky gradient, eq. 21), viscosity (eq. 14, the viscosity kernel's
 *   Laplacian, eq. 22), gravity, and where set Monaghan's artificial
 *   viscosity and XSPH (J. J. Monaghan, "Smoothed particle hydrodynamics",
 *   Annu. Rev. Astron. Astrophys. 30, 1992) -> symplectic Euler (v, then x)
 *   -> instability check -> collisions -> sinks.
 *
 * The force pass is also DFSPH's non-pressure pass (viscosity, the walls'
 * friction, gravity, and the artificial viscosity and XSPH where set): there
 * the pressure is off (s->pressure_forces = 0) and the solver supplies it.
 */
#include <math.h>
#include <stdio.h>

#include "fluid/util.h"
#include "sph_internal.h"

/* ---- the implicit walls' pressure (boundary = implicit; the model and its
 * density are in sph.c, "walls as fluid at rest") ------------------------------ */

/* F'(d) of the interpolated table (so the force is the gradient of the
 * density that is used). */
static inline double wall_dF(const struct sph *s, double d)
{
    if (d >= s->kern.h)
        return 0.0;
    if (d < 0)
        d = 0;
    double step = s->kern.h / SPH_WALL_TABLE;
    int k = (int)(d / step);
    if (k >= SPH_WALL_TABLE)
        return 0.0;
    return (s->wall_F[k + 1] - s->wall_F[k]) / step;
}

/* p_over_rho = p_i / rho_i; adds the wall pressure acceleration to a. */
static inline void wall_pressure(const struct sph *s, double x, double y, double z,
                                 double p_over_rho, double a[3])
{
    if (!s->walls || p_over_rho == 0)
        return;
    double p[3] = {x, y, z};
    for (int c = 0; c < s->ncol; c++) {
        double d = collider_phi(&s->col[c], p);
        if (d >= s->kern.h)
            continue;
        double n[3];
        collider_normal(&s->col[c], p, 1e-4 * s->kern.h, n);
        double f = -2.0 * p_over_rho * wall_dF(s, d);
        for (int k = 0; k < s->prm.dim; k++)
            a[k] += f * n[k];
    }
}

/* Equation of state: gas p = k (rho - rho0) (Mueller eq. 12) or Tait
 * p = B ((rho/rho0)^7 - 1), plus the background pressure. */
void sph_pressure_pass(struct sph *s)
{
    struct sph_particles *P = &s->P;
    const struct sph_params *q = &s->prm;
    const int n = P->n;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        s->spare[i] = 1.0 / P->rho[i];
        if (q->solver == SPH_DFSPH) /* p is the pressure solve's, not a state's */
            continue;
        double p;
        if (q->eos == EOS_GAS) {
            p = q->k * (P->rho[i] - q->rho0);
        } else {
            double r = P->rho[i] / q->rho0, r2 = r * r, r4 = r2 * r2;
            p = q->tait_B * (r4 * r2 * r - 1.0);
        }
        p += q->p_background;
        if (q->clamp_negative && p < 0)
            p = 0;
        P->p[i] = p;
    }
}

/* Forces (Mueller eqs. 10 and 14, symmetric pair terms):
 *   a_i = -sum_j m (p_i + p_j) / (rho_i rho_j) grad W_spiky
 *         + mu sum_j m (v_j - v_i) / (rho_i rho_j) lap W_visc
 *         - sum_j m Pi_ij grad W_spiky        (Monaghan, when alpha > 0)
 *         + g
 * with Pi_ij = -alpha c mu_ij / rho_bar, mu_ij = hs v_ij.r_ij / (r^2 + 0.01 hs^2)
 * for approaching pairs (v_ij.r_ij < 0), hs = h/2 the smoothing length.
 * Each pair term is antisymmetric in (i, j) once multiplied by m_i, so the
 * total momentum is conserved to round-off.
 *
 * The pressure term is Mueller's eq. 10 without its factor 1/2.  As printed,
 * -sum_j V_j (p_i + p_j)/2 grad W_ij tends to -(p_i/2) grad(1) - grad(p)/2
 * = -grad(p)/2 in the continuum limit (sum_j V_j f_j grad W_ij -> grad f):
 * half the pressure force, so a column would settle at twice the
 * hydrostatic pressure rho0 g H.  Dropping the 1/2 keeps the pair term
 * symmetric and makes p = k (rho - rho0) the mechanical pressure (it is
 * Mueller's form with k doubled); test_hydrostatic_column checks it.
 *
 * Boundary particles b enter the same sums as fluid particles of mass psi_b
 * at rest (Akinci et al. 2012, eq. 10, written in our symmetric form):
 *   a_i += -sum_b psi_b (p_i + p_b) / (rho_i rho0) grad W_poly6
 *          + f_b mu sum_b psi_b (v_b - v_i) / (rho_i rho0) lap W_visc
 * with the wall pressure extrapolated hydrostatically from the particle,
 * p_b = p_i + rho_i g . (x_b - x_i) (Adami, Hu and Adams, "A generalized wall
 * boundary condition for smoothed particle hydrodynamics", JCP 231, 2012,
 * eq. 27 for a wall at rest), and the gradient of the kernel the walls'
 * density uses (poly6), so that the wall pushes with the gradient of the
 * density it adds, as the implicit walls do with F'(d).  Measured on the 2D
 * column of test_hydrostatic_column (slope of p(depth) against rho0 g):
 * spiky with Akinci's mirror p_b = p_i +42%, spiky with the hydrostatic p_b
 * +22%, poly6 with the mirror +12%, poly6 with the hydrostatic p_b +0.7% (+1.2% once the
 * viscosity got its lattice factor).
 * The mirror leaves the particles next to a floor without the part of the
 * pressure gradient that the wall's side of their kernel carries.
 * f_b is the collider's friction: 0 a free-slip wall, 1 a no-slip wall with
 * the fluid's own viscosity; v_b is the extrapolated wall velocity of Morris
 * et al. (below), without which a Poiseuille channel ran 12% too fast. */
static inline __attribute__((always_inline)) double force_one(struct sph *s, int i,
                                                               const int dim, const int per,
                                                               const int press)
{
    struct sph_particles *P = &s->P;
    const struct grid *g = &s->grid;
    const struct kernel *k = &s->kern;
    const struct sph_params *q = &s->prm;
    const double m = q->mass, h = k->h, h2 = k->h2, alpha = q->alpha, c = q->c;
    const double hs = 0.5 * h, eta2 = 0.01 * hs * hs, eps = q->xsph, cs = k->c_spiky;
    const double *x = P->x, *y = P->y, *z = P->z, *vx = P->vx, *vy = P->vy, *vz = P->vz;
    const double *rho = P->rho, *pr = P->p, *irho = s->spare, *muv = P->mu;
    const double xi = x[i], yi = y[i], zi = dim == 3 ? z[i] : 0.0;
    const double vxi = vx[i], vyi = vy[i], vzi = dim == 3 ? vz[i] : 0.0;
    const double pi = pr[i], rhoi = rho[i], irhoi = irho[i], mui = muv[i];
    double fx = 0, fy = 0, fz = 0; /* pressure + artificial viscosity, per unit rho_i */
    double gx = 0, gy = 0, gz = 0; /* viscosity sum */
    double sx = 0, sy = 0, sz = 0; /* XSPH sum */
    const int cell = s->brute ? 0 : g->cell_sorted[i];
    /* The neighbours found by the density pass, in the same (cell) order; a
     * particle whose list overflowed scans its cells again. */
    const int nnb = P->nnb[i], listed = nnb <= s->nbcap;
    const int *list = nb_list(s, i);
    int run[GRID_MAX_RUNS][2];
    int nr = listed ? 1 : cell_runs(s, g->cell_start, P->n, cell, run);
    if (listed) {
        run[0][0] = 0;
        run[0][1] = nnb;
    }
    for (int rr = 0; rr < nr; rr++)
        for (int jj = run[rr][0]; jj < run[rr][1]; jj++) {
            const int j = listed ? list[jj] : jj;
            double dx, dy, dz;
            SEPARATION(g, per, dim, xi, yi, zi, x[j], y[j], z[j], dx, dy, dz);
            double r2 = dx * dx + dy * dy + dz * dz;
            if (!(r2 < h2) || j == i)
                continue;
            double r = sqrt(r2);
            double hr = h - r;
            double rhoj = rho[j], irhoj = irho[j];
            double dvx = vx[j] - vxi, dvy = vy[j] - vyi, dvz = dim == 3 ? vz[j] - vzi : 0.0;
            double lap = 0.5 * (mui + muv[j]) * k->c_visc * hr * irhoj; /* mu_ij: the mean */
            gx += dvx * lap;
            gy += dvy * lap;
            gz += dvz * lap;
            if (!press)
                continue; /* viscosity only (sph_force_pass) */
            /* grad W_spiky = gw * (dx, dy, dz), gw = -Cs (h - r)^2 / r */
            double gw = r > 0 ? -cs * hr * hr / r : 0.0;
            double coef = -m * (pi + pr[j]) * irhoi * irhoj;
            if (alpha > 0) {
                /* only approaching pairs (v_ij . r_ij < 0); written without a
                 * branch, which would mispredict half the time */
                double vr = -(dvx * dx + dvy * dy + dvz * dz); /* v_ij . r_ij */
                vr = vr < 0 ? vr : 0.0;
                double muij = hs * vr / (r2 + eta2);
                /* 1/rho_bar as the mean of the inverses: symmetric, no division */
                coef += m * alpha * c * muij * 0.5 * (irhoi + irhoj);
            }
            fx += coef * gw * dx;
            fy += coef * gw * dy;
            fz += coef * gw * dz;
            if (eps > 0) {
                double d = h2 - r2;
                double w = k->c_poly6 * d * d * d * m / (0.5 * (rhoi + rhoj));
                sx += dvx * w;
                sy += dvy * w;
                sz += dvz * w;
            }
        }
    /* boundary particles */
    double bpx = 0, bpy = 0, bpz = 0; /* sum psi_b (p_i + p_b) grad W */
    const int clamp = q->clamp_negative;
    double bvx = 0, bvy = 0, bvz = 0; /* sum f_b psi_b lap W (0 - v_i) */
    const struct sph_boundary *B = &s->B;
    if (B->n && P->bnb[i]) {
        double phi_i[SPH_MAX_COLLIDERS];
        for (int c2 = 0; c2 < SPH_MAX_COLLIDERS; c2++)
            phi_i[c2] = NAN;
        const int bn = P->bnb[i], blisted = bn <= s->bnbcap;
        const int *bl = bnb_list(s, i);
        nr = blisted ? 1 : cell_runs(s, B->cell_start, B->n, cell, run);
        if (blisted) {
            run[0][0] = 0;
            run[0][1] = bn;
        }
        for (int rr = 0; rr < nr; rr++)
            for (int jj = run[rr][0]; jj < run[rr][1]; jj++) {
                const int b = blisted ? bl[jj] : jj;
                double dx, dy, dz;
                SEPARATION(g, per, dim, xi, yi, zi, B->x[b], B->y[b], B->z[b], dx, dy, dz);
                double r2 = dx * dx + dy * dy + dz * dz;
                if (!(r2 < h2))
                    continue;
                double r = sqrt(r2), hr = h - r, psi = B->psi[b];
                if (press) {
                    /* grad W_poly6 = gw (x_i - x_b) */
                    double gw = kernel_poly6_grad_over_r(k, r2);
                    /* p_b = p_i + rho_i g . (x_b - x_i), clamped like p */
                    double pb = pi - rhoi * (q->g[0] * dx + q->g[1] * dy + q->g[2] * dz);
                    pb = clamp && pb < 0 ? 0.0 : pb;
                    double cb = psi * (pi + pb) * gw;
                    bpx += cb * dx;
                    bpy += cb * dy;
                    bpz += cb * dz;
                }
                double fric = B->friction[b];
                if (fric > 0) {
                    /* no slip: v_i - v_b = beta v_i (sph_internal.h) */
                    double beta = wall_slip_beta(s, b, phi_i, xi, yi, zi);
                    double lap = fric * beta * psi * k->c_visc * hr;
                    bvx -= vxi * lap;
                    bvy -= vyi * lap;
                    bvz -= vzi * lap;
                }
            }
    }
    /* the viscous terms with the lattice factor (see sph.h); implicit
     * viscosity is solved after this pass (sph_viscosity.c) */
    const double lat = s->visc.implicit ? 0.0 : s->visc_lattice;
    const double bp = s->pressure_forces ? -irhoi / q->rho0 : 0.0, bv = lat * mui * irhoi / q->rho0;
    double vfac = lat * m * irhoi;
    double wall[3] = {0, 0, 0};
    wall_pressure(s, xi, yi, zi, pi * irhoi, wall);
    double ax = fx + vfac * gx + bp * bpx + bv * bvx + wall[0] + q->g[0];
    double ay = fy + vfac * gy + bp * bpy + bv * bvy + wall[1] + q->g[1];
    double az = dim == 3 ? fz + vfac * gz + bp * bpz + bv * bvz + wall[2] + q->g[2] : 0.0;
    P->ax[i] = ax;
    P->ay[i] = ay;
    P->az[i] = az;
    if (eps > 0) {
        s->xs[0][i] = eps * sx;
        s->xs[1][i] = eps * sy;
        s->xs[2][i] = eps * sz;
    }
    return ax * ax + ay * ay + az * az;
}

#define FORCE_VARIANT(name, DIM, PER, PRESS)                                                      \
    SPH_CLONES static double name(struct sph *s, int i)                                           \
    {                                                                                             \
        return force_one(s, i, DIM, PER, PRESS);                                                  \
    }
FORCE_VARIANT(force_one2, 2, 0, 1)
FORCE_VARIANT(force_one3, 3, 0, 1)
FORCE_VARIANT(force_one2p, 2, 1, 1)
FORCE_VARIANT(force_one3p, 3, 1, 1)
/* viscosity only: no pressure (dfsph solves for it), no artificial
 * viscosity, no XSPH; the terms it skips are zeros there */
FORCE_VARIANT(visc_one2, 2, 0, 0)
FORCE_VARIANT(visc_one3, 3, 0, 0)
FORCE_VARIANT(visc_one2p, 2, 1, 0)
FORCE_VARIANT(visc_one3p, 3, 1, 0)

void sph_force_pass(struct sph *s)
{
    const int n = s->P.n, per = sph_any_periodic(s);
    const int visc_only = !s->pressure_forces && !(s->prm.alpha > 0) && !(s->prm.xsph > 0);
    double (*one)(struct sph *, int);
    if (visc_only)
        one = s->prm.dim == 3 ? (per ? visc_one3p : visc_one3) : (per ? visc_one2p : visc_one2);
    else
        one = s->prm.dim == 3 ? (per ? force_one3p : force_one3) : (per ? force_one2p : force_one2);
    double amax = 0;
#pragma omp parallel for schedule(static) reduction(max : amax)
    for (int i = 0; i < n; i++) {
        double a2 = one(s, i);
        amax = a2 > amax ? a2 : amax;
    }
    s->a_max = s->prm.sigma > 0 ? sph_surface_tension(s) : sqrt(amax);
}

/* ---- the step ------------------------------------------------------------------ */

/* Symplectic Euler: v += a dt (then the implicit viscosity), then x += v dt (Mueller's leap-frog
 * is the same scheme with the velocity at half steps). */
static void integrate(struct sph *s, double dt)
{
    struct sph_particles *P = &s->P;
    const int n = P->n, dim = s->prm.dim;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        P->vx[i] += P->ax[i] * dt;
        P->vy[i] += P->ay[i] * dt;
        if (dim == 3)
            P->vz[i] += P->az[i] * dt;
    }
}

/* x += (v + the XSPH correction) dt */
static void drift(struct sph *s, double dt)
{
    struct sph_particles *P = &s->P;
    const int n = P->n, dim = s->prm.dim, xs = s->prm.xsph > 0;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        P->x[i] += (P->vx[i] + (xs ? s->xs[0][i] : 0)) * dt;
        P->y[i] += (P->vy[i] + (xs ? s->xs[1][i] : 0)) * dt;
        if (dim == 3)
            P->z[i] += (P->vz[i] + (xs ? s->xs[2][i] : 0)) * dt;
    }
}

int sph_mueller_step(struct sph *s, double dt, char *err, size_t cap)
{
    double t0 = util_now();
    if (sph_neighbours_build(s)) {
        snprintf(err, cap, "out of memory building the grid");
        return -2;
    }
    double t1 = util_now();
    sph_density_pass(s);
    sph_pressure_pass(s);
    double t2 = util_now();
    sph_force_pass(s);
    double t3 = util_now();
    integrate(s, dt);
    if (s->visc.implicit && sph_visc_solve(s, dt)) {
        snprintf(err, cap, "out of memory for the viscosity solve");
        return -2;
    }
    drift(s, dt);
    double t4 = util_now();
    s->t += dt;
    s->steps++;
    s->dt_last = dt;
    /* Checked before the collisions: a wall would hide a blow-up by killing
     * the normal velocity of the particles it pushes back every step. */
    int unstable = sph_check_stability(s, dt, err, cap);
    sph_collide(s);
    sph_sinks(s);
    double t5 = util_now();
    s->phase_seconds[PH_GRID] += t1 - t0;
    s->phase_seconds[PH_DENSITY] += t2 - t1;
    s->phase_seconds[PH_FORCES] += t3 - t2;
    s->phase_seconds[PH_INTEGRATE] += t4 - t3;
    s->phase_seconds[PH_COLLIDE] += t5 - t4;
    return unstable;
}
