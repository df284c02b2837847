/*
 * sph_dfsph.c - the divergence-free SPH solver of J. Bender and D. Koschier,
 * "Divergence-free SPH for incompressible and viscous fluids", IEEE TVCG
 * 23(3), 2017 (fluid.solver = dfsph), over the shared particle state, grid,
 * neighbour lists and boundary particles of sph.c.
 *
 * One step (the paper's Algorithm 1, with dt from the CFL of the particle
 * speed and no speed of sound):
 *   neighbours -> densities rho_i and factors alpha_i (eq. 8)
 *   -> the divergence-free solve: v such that D rho / Dt = 0 (sec. 4.2,
 *      warm started from the previous step's stiffness)
 *   -> non-pressure accelerations (gravity, viscosity, boundary friction:
 *      the force pass of sph_mueller.c without its pressure terms), v* = v + dt a
 *      (implicit viscosity: then v* <- the solve of sph_viscosity.c)
 *   -> the constant-density solve: v* such that the density predicted at
 *      t + dt is rho0 (sec. 4.1, warm started; a step that dt = auto
 *      shortened for the solve's sake removes only its share of the
 *      compression it starts with: compression_share), stopping below
 *      max_density_error by the gap the last steps measured between the
 *      density it predicted and the one summed at the moved positions
 *      (measure_gap, SPH_DFSPH_GAP_STEPS)
 *   -> pairs about to come closer than SPH_DFSPH_CONTACT spacings stop
 *      approaching (a free surface has no pressure to keep them apart), and
 *      particles about to come within the collision guard's distance of a
 *      wall get the guard's response on their velocity (pair_contact)
 *   -> x += dt v.
 * dt = auto also keeps an artificial viscosity's explicit damping stable
 * (sph_av_rate): its c is the gas's, which this solver does not use.
 *
 * Both solves find stiffnesses pr_i = p_i / rho_i^2 >= 0 whose pressure
 * accelerations
 *   a_i = -sum_j m (pr_i + pr_j) grad W_ij - sum_b psi_b pr_i grad W_ib
 * (the boundary particles of Akinci et al. 2012 in the second sum) change
 * the density, over dt, by what the solve removes: dt^2 A(pr)_i = rho0 -
 * rho*_i (density; rho*_i the density predicted from the velocities) or
 * dt A(pr)_i = -max(D rho_i / Dt, 0) (divergence), where A(pr)_i = sum_j m
 * (a_i - a_j) . grad W_ij + sum_b psi_b a_i . grad W_ib.  The diagonal of A
 * is -1 / alpha_i, with
 *   1 / alpha_i = |sum_j m grad W_ij + sum_b psi_b grad W_ib|^2 + sum_j |m grad W_ij|^2
 * (the paper's eq. 8), so a Jacobi sweep is
 *   pr_i <- max(0, pr_i - omega r_i alpha_i / dt^k),   r_i = source_i - dt^k A(pr)_i,
 * with omega = 1/2 (less for kernels wider than 2.5 spacings, where 1/2
 * diverges: sph_dfsph_omega): the paper's per-particle kappa_i = (rho*_i -
 * rho0) alpha_i / dt^2 (eq. 9) is its first sweep.  This is the form SPlisHSPlasH
 * uses today (a projected Jacobi on the pressure, as in IISPH), not the
 * paper's sum of clamped increments, which can only raise a stiffness.
 * fluid.solve_acceleration = chebyshev accelerates the density solve's
 * sweeps by Chebyshev's semi-iteration (see solve()).
 * (Both release the same ~1 J/m from a 0.4 m column started on a square
 * lattice: the lattice rearranges under gravity, whatever the solver.)
 * Only compression is corrected (pr >= 0): a free surface is never pulled
 * together.  The velocities change once, by dt a(pr), after
 * the last sweep.  A liquid that fills its domain (fluid.free_surface =
 * false: a periodic box, a closed channel) has no surface to spare and
 * pressure of either sign: its solves are two-sided, by conjugate
 * gradients (solve_closed).
 *
 * Kernels: the density and the solves use the cubic spline (kernels.h), the
 * solves its gradient: the velocity change then changes the density that
 * is summed at the next step, as the paper's derivation assumes.  Measured
 * before: poly6's gradient (consistent with Mueller's density but zero at r
 * = 0) let the 2D column pair up and blow up within 0.03 s with h = 3 s;
 * spiky's (inconsistent with poly6) kept it alive but left 1% density error
 * and pairs 2e-4 spacings apart.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/sph.h"
#include "fluid/util.h"
#include "sph_internal.h"

/* |grad W| / r of the solves' kernel (see the top) */
static inline double grad_over_r(const struct kernel *k, double r2)
{
    return kernel_cubic_grad_over_r(k, r2);
}

double sph_dfsph_jacobi_bound(int dim, double spacing, double h)
{
    const struct kernel k = kernel_make(dim, h / spacing); /* in spacings */
    const int R = (int)ceil(h / spacing), K = dim == 3 ? 16 : 32;
    const double h2 = k.h2;
    /* the lattice's neighbours within the support and their gradients */
    enum { MAXN = 13 * 13 * 13 };
    double off[MAXN][3], gw[MAXN];
    int n = 0;
    if (R > 6)
        return NAN;
    for (int a = -R; a <= R; a++)
        for (int b = -R; b <= R; b++)
            for (int c = dim == 3 ? -R : 0; c <= (dim == 3 ? R : 0); c++) {
                double r2 = (double)(a * a + b * b + c * c);
                if (r2 == 0 || !(r2 < h2))
                    continue;
                off[n][0] = a, off[n][1] = b, off[n][2] = c;
                gw[n++] = kernel_cubic_grad_over_r(&k, r2);
            }
    double diag = 0;
    for (int j = 0; j < n; j++)
        diag += gw[j] * gw[j] * (off[j][0] * off[j][0] + off[j][1] * off[j][1] +
                                 off[j][2] * off[j][2]);
    if (!(diag > 0))
        return NAN;
    /* k in [0, pi]^dim: the lattice's reflections give the rest */
    double best = 0;
    for (int a = 0; a <= K; a++)
        for (int b = 0; b <= K; b++)
            for (int c = 0; c <= (dim == 3 ? K : 0); c++) {
                double kv[3] = {M_PI * a / K, M_PI * b / K, M_PI * c / K}, v[3] = {0, 0, 0};
                for (int j = 0; j < n; j++) {
                    double sn = sin(kv[0] * off[j][0] + kv[1] * off[j][1] + kv[2] * off[j][2]);
                    for (int d = 0; d < 3; d++)
                        v[d] += sn * gw[j] * off[j][d];
                }
                double lam = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / diag;
                best = lam > best ? lam : best;
            }
    return best;
}

double sph_dfsph_omega(int dim, double spacing, double h)
{
    double lam = sph_dfsph_jacobi_bound(dim, spacing, h);
    if (!(lam > 0)) /* a support beyond 6 spacings */
        return 0.02;
    return fmin(0.5, SPH_DFSPH_OMEGA_MARGIN / lam);
}

void sph_dfsph_free(struct sph_dfsph *d)
{
    free(d->alpha), free(d->kappa), free(d->kappa_v), free(d->src), free(d->ap), free(d->res);
    free(d->bsum), free(d->cnt), free(d->off), free(d->nj), free(d->g), free(d->dir), free(d->a3);
    d->dir = d->a3 = NULL;
    d->alpha = d->kappa = d->kappa_v = d->src = d->ap = d->res = d->bsum = NULL;
    d->cnt = d->nj = NULL;
    d->g = NULL;
    d->off = NULL;
    d->pcap = 0;
    d->cap = 0;
}

int sph_dfsph_reserve(struct sph_dfsph *d, int n)
{
    if (n <= d->cap && d->alpha)
        return 0;
    int cap = n > 1024 ? n : 1024;
    double **a[] = {&d->alpha, &d->kappa, &d->kappa_v, &d->src, &d->ap, &d->res};
    for (int k = 0; k < 6; k++) {
        double *p = realloc(*a[k], (size_t)cap * sizeof *p);
        if (!p)
            return -1;
        memset(p + d->cap, 0, (size_t)(cap - d->cap) * sizeof *p);
        *a[k] = p;
    }
    double *b = realloc(d->bsum, 3 * (size_t)cap * sizeof *b);
    if (!b)
        return -1;
    d->bsum = b;
    b = realloc(d->a3, 3 * (size_t)cap * sizeof *b);
    if (!b)
        return -1;
    d->a3 = b;
    b = realloc(d->dir, (size_t)cap * sizeof *b);
    if (!b)
        return -1;
    d->dir = b;
    int *c = realloc(d->cnt, (size_t)cap * sizeof *c);
    if (!c)
        return -1;
    d->cnt = c;
    size_t *o = realloc(d->off, ((size_t)cap + 1) * sizeof *o);
    if (!o)
        return -1;
    d->off = o;
    d->cap = cap;
    return 0;
}

/* The step's pairs (sec. "Pairs" at the top): for each particle its fluid
 * neighbours j != i within h with g_ij = m grad W_ij, the sum B_i = sum_b
 * psi_b grad W_ib over its boundary neighbours, and alpha_i.  -1 on OOM. */
static int build_pairs(struct sph *s)
{
    const struct sph_particles *P = &s->P;
    const struct grid *g = &s->grid;
    const struct kernel *k = &s->kern;
    struct sph_dfsph *d = &s->dfsph;
    const int n = P->n, dim = s->prm.dim, per = sph_any_periodic(s);
    const double m = s->prm.mass, h2 = k->h2;
    int *cnt = d->cnt;
    if (pairs_reserve(s, d->off, &d->nj, &d->g, 3, &d->pcap))
        return -1;
    int *nj = d->nj;
    float *gv = d->g;
    double *bs = d->bsum, *alpha = d->alpha;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        struct nbrs f, b;
        fluid_nbrs(s, i, &f);
        boundary_nbrs(s, i, &b);
        size_t q = d->off[i], qend = d->off[i + 1];
        double sx = 0, sy = 0, sz = 0, s2 = 0;
        FOR_NBRS(f, jj, j)
        {
            if (j == i)
                continue;
            double dx, dy, dz;
            SEPARATION(g, per, dim, P->x[i], P->y[i], P->z[i], P->x[j], P->y[j], P->z[j], dx,
                       dy, dz);
            double r2 = dx * dx + dy * dy + dz * dz;
            if (!(r2 < h2) || q == qend)
                continue;
            /* float: the passes are bound by memory traffic; the sums below
             * and the solves use what is stored, so they stay consistent,
             * and g_ji = -g_ij exactly (momentum) */
            double gw = m * grad_over_r(k, r2);
            float g0 = (float)(gw * dx), g1 = (float)(gw * dy), g2 = (float)(gw * dz);
            nj[q] = j;
            gv[3 * q] = g0, gv[3 * q + 1] = g1, gv[3 * q + 2] = g2;
            sx += g0, sy += g1, sz += g2;
            s2 += (double)g0 * g0 + (double)g1 * g1 + (double)g2 * g2;
            q++;
        }
        double bx = 0, by = 0, bz = 0;
        FOR_NBRS(b, jj, j)
        {
            double dx, dy, dz;
            SEPARATION(g, per, dim, P->x[i], P->y[i], P->z[i], s->B.x[j], s->B.y[j], s->B.z[j],
                       dx, dy, dz);
            double r2 = dx * dx + dy * dy + dz * dz;
            if (!(r2 < h2))
                continue;
            double gw = s->B.psi[j] * grad_over_r(k, r2);
            bx += gw * dx, by += gw * dy, bz += gw * dz;
        }
        cnt[i] = (int)(q - d->off[i]);
        bs[3 * i] = bx, bs[3 * i + 1] = by, bs[3 * i + 2] = bz;
        sx += bx, sy += by, sz += bz;
        double D = sx * sx + sy * sy + sz * sz + s2;
        alpha[i] = D > 1e-30 ? 1.0 / D : 0.0;
    }
    return 0;
}

/* The SPH divergence of a vector field f, as the rate of density change it
 * would cause: out_i = sum_j (f_i - f_j) . g_ij + f_i . B_i (static walls).
 * f_i's components are fx[w i], fy[w i], fz[w i] (w = 1: three arrays; 3:
 * one array of triples).  f = v: D rho_i / Dt; f = the pressure
 * accelerations: their effect. */
static void pair_divergence(struct sph *s, const double *fx, const double *fy, const double *fz,
                            size_t w, double *out)
{
    const struct sph_dfsph *d = &s->dfsph;
    const int n = s->P.n;
    const double *bs = d->bsum;
    const float *gv = d->g;
    const int *nj = d->nj;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        const double xi = fx[w * i], yi = fy[w * i], zi = fz[w * i];
        double r = xi * bs[3 * i] + yi * bs[3 * i + 1] + zi * bs[3 * i + 2];
        for (size_t q = d->off[i], e = q + (size_t)d->cnt[i]; q < e; q++) {
            const size_t j = w * (size_t)nj[q];
            r += (xi - fx[j]) * gv[3 * q] + (yi - fy[j]) * gv[3 * q + 1] +
                 (zi - fz[j]) * gv[3 * q + 2];
        }
        out[i] = r;
    }
}

static void density_rate(struct sph *s, double *rate)
{
    pair_divergence(s, s->P.vx, s->P.vy, s->P.vz, 1, rate);
}

/* The pressure accelerations of the stiffnesses pr (p / rho^2) into d->a3
 * (x, y, z of each particle side by side: the divergence below gathers a
 * neighbour's three in one cache line, not three):
 *   a_i = -sum_j (pr_i + pr_j) g_ij - pr_i B_i. */
static void pressure_accel(struct sph *s, const double *pr)
{
    struct sph_dfsph *d = &s->dfsph;
    const int n = s->P.n;
    const double *bs = d->bsum;
    const float *gv = d->g;
    const int *nj = d->nj;
    double *a3 = d->a3;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        double ki = pr[i], fx = ki * bs[3 * i], fy = ki * bs[3 * i + 1], fz = ki * bs[3 * i + 2];
        for (size_t q = d->off[i], e = q + (size_t)d->cnt[i]; q < e; q++) {
            double kij = ki + pr[nj[q]];
            fx += kij * gv[3 * q], fy += kij * gv[3 * q + 1], fz += kij * gv[3 * q + 2];
        }
        a3[3 * i] = -fx, a3[3 * i + 1] = -fy, a3[3 * i + 2] = -fz;
    }
}

/* pair_divergence of the accelerations in d->a3 */
static void accel_divergence(struct sph *s, double *out)
{
    const double *a = s->dfsph.a3;
    pair_divergence(s, a, a + 1, a + 2, 3, out);
}

/* v += dt a, a the pressure accelerations of d->a3 */
static void apply_accel(struct sph *s, double dt)
{
    struct sph_particles *P = &s->P;
    const double *a = s->dfsph.a3;
    const int n = P->n;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        P->vx[i] += dt * a[3 * i];
        P->vy[i] += dt * a[3 * i + 1];
        P->vz[i] += dt * a[3 * i + 2];
    }
}

/* The share of the compression a step starts with that its density solve
 * removes.  All of it, as the paper has it, but for a step that dt = auto
 * shortened because the solve did not converge (dt_scale < 1): that one
 * removes the share it would have removed over the full step, dt_scale.
 * The solve turns a compression e into the velocity e h / dt that removes
 * it within the step, so halving dt doubled that kick: in the tower's 0.6 m
 * tank at 6 mm with its own viscosities the floor row, compressed against
 * the wall, got kicks growing with every halving, and the run blew up at
 * 0.11 s (max_iterations = 300, before SPH_DFSPH_DT_DEPTH) or stopped
 * unconverged at 0.019 s (100).  A step at the full dt is unchanged. */
static double compression_share(const struct sph *s)
{
    return isnan(s->prm.dt_fixed) ? fmin(1.0, s->dfsph.dt_scale) : 1.0;
}

/* The density solve's source: the compression predicted at t + dt without
 * pressure, from the density rate `rate`, less what this step leaves of
 * the compression it starts with ((1 - share) = 0 at the full dt: the same
 * numbers as rho + dt rate - rho0). */
static inline double predicted_compression(const struct sph *s, int i, double dt, double rate,
                                           double share)
{
    const double rho = s->P.rho[i], rho0 = s->prm.rho0;
    return rho + dt * rate - rho0 - (1.0 - share) * (rho - rho0);
}

/* solve_acceleration = chebyshev: plain sweeps before the Chebyshev
 * weights start (Wang 2015 lets the error's high frequencies go first) */
#define CHEBYSHEV_START 2

/* One solve (see the top): the stiffnesses pr_i >= 0 such that the pressure
 * accelerations, applied for dt, remove the predicted compression (density
 * solve) or the compressing part of the divergence (divergence solve).
 * Returns the iterations; *final the mean compression left, as a fraction
 * of rho0 (divergence: times dt). */
static int solve(struct sph *s, double dt, int divergence, double *final)
{
    struct sph_dfsph *d = &s->dfsph;
    struct sph_particles *P = &s->P;
    const int n = P->n, maxit = s->prm.max_iterations;
    const double rho0 = s->prm.rho0;
    double eta = divergence ? s->prm.max_divergence_error : s->prm.max_density_error;
    if (!divergence) /* the tolerance bounds the fluid's compression (SPH_DFSPH_GAP_STEPS) */
        eta -= fmin(fmax(d->prediction_gap, 0.0), SPH_DFSPH_GAP_SHARE * eta);
    /* pr in p / rho^2, kept between steps as it is: the pressure that holds
     * a column up does not depend on dt (storing pr dt^2, as SPlisHSPlasH
     * does, scales it by (dt_old / dt_new)^2 when dt changes: a step
     * shortened to land on a frame time then started at 7x the hydrostatic
     * pressure and the column blew up) */
    double *pr = divergence ? d->kappa_v : d->kappa, *src = d->src, *ap = d->ap, *res = d->res;
    const double tk = divergence ? dt : dt * dt;
    /* fewer neighbours than this (fluid plus the walls' share): spray, the
     * free surface's edge; the divergence solve leaves them alone */
    const double sparse = 0.5 * s->lattice_neighbours;
    const double share = compression_share(s);
    density_rate(s, src);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        double e; /* compression predicted without pressure (rate or density) */
        if (divergence) {
            e = sph_support(s, i) < sparse ? 0.0 : fmax(src[i], 0.0);
            src[i] = -e;
        } else {
            e = predicted_compression(s, i, dt, src[i], share);
            src[i] = -e;
        }
        /* warm start (sec. 4.3): half the last step's stiffness where the
         * particle is compressed now (as SPlisHSPlasH); the first step starts
         * from the hydrostatic pressure.  Measured alternatives: the whole
         * last stiffness (with or without the condition) needs 2-3
         * iterations a step but lets the pressure drift up, because the solve
         * stops on compression alone: a 0.4 m column settled 30-80% above
         * hydrostatic (4-11% with max_density_error = 1e-4); halving
         * forgets that drift, at the price of rebuilding half the pressure
         * each step (a 0.6 m tank at 1 cm needs more than 100 iterations
         * while it starts, hence max_iterations = 300) */
        if (s->steps == 0 && !divergence)
            ; /* the hydrostatic start */
        else if (e <= 0)
            pr[i] = 0.0;
        else
            pr[i] = 0.5 * pr[i];
    }
    double err = 0;
    int it = 0;
    const int min_it = divergence ? 1 : 2;
    const double omega = d->omega, rho2 = SPH_DFSPH_CHEBYSHEV * SPH_DFSPH_CHEBYSHEV;
    /* fluid.solve_acceleration = chebyshev: the density solve's sweeps
     * accelerated by Chebyshev's semi-iteration (H. Wang, "A Chebyshev
     * semi-iterative approach for accelerating projective and
     * position-based dynamics", ACM TOG 34(6), 2015).  From sweep
     * CHEBYSHEV_START on, the stiffness goes to w (y - prev) + prev, y the
     * plain sweep's result and prev the stiffness before the sweep before,
     * with w from the sweep's spectral radius SPH_DFSPH_CHEBYSHEV, then back
     * onto pr >= 0.  It meets the stopping criterion in about half the
     * sweeps but with a smooth pressure error the criterion hardly sees (a
     * smooth error changes the density little): at max_density_error = 1e-3
     * the settled 3D tank of hydrostatic_3d read its pressure 3.9% low; at
     * 2.5e-4 it keeps every row of the tanks at the plain solve's cost at
     * 1e-3 (docs/NOTES.md, "Stop 31"). */
    const int cheb = !divergence && s->prm.solve_acceleration == SPH_ACCEL_CHEBYSHEV;
    double *prev = d->dir, w = 1.0; /* set by every sweep before it is read */
    while (it < maxit) {
        /* this sweep extrapolates: Chebyshev's weight w_k */
        const int extrapolate = cheb && it >= CHEBYSHEV_START;
        if (extrapolate)
            w = it == CHEBYSHEV_START ? 2.0 / (2.0 - rho2) : 4.0 / (4.0 - rho2 * w);
        pressure_accel(s, pr);
        accel_divergence(s, ap);
#pragma omp parallel for schedule(static)
        for (int i = 0; i < n; i++) {
            /* residual: the compression left (< 0) or the expansion (> 0) */
            double r = src[i] - tk * ap[i];
            if (divergence && src[i] == 0 && sph_support(s, i) < sparse)
                r = 0.0;
            /* relaxed Jacobi (omega = 1/2, less for wide kernels: see
             * sph_dfsph_omega), projected onto pr >= 0: a free surface is
             * never pulled together */
            double y = fmax(pr[i] - omega * r * d->alpha[i] / tk, 0.0);
            if (cheb) {
                const double p0 = pr[i];
                if (extrapolate)
                    y = fmax(w * (y - prev[i]) + prev[i], 0.0);
                prev[i] = p0;
            }
            pr[i] = y;
            res[i] = fmax(-r, 0.0);
        }
        /* summed in particle order, not by an OpenMP reduction: the
         * iteration count, and so the run, does not depend on the threads */
        double esum = 0;
        for (int i = 0; i < n; i++)
            esum += res[i];
        it++;
        err = n ? esum / n / rho0 : 0.0;
        if (divergence)
            err *= dt;
        if (err <= eta && it >= min_it)
            break;
    }
    pressure_accel(s, pr);
    apply_accel(s, dt);
    *final = err;
    return it;
}

/* The solve of a fluid without a free surface (fluid.free_surface = false:
 * it fills a closed or periodic domain).  The pressure may pull as well as
 * push there, so the stiffnesses take either sign and the projection of
 * solve() goes; what is left is linear, dt^k A(pr) = src, with A symmetric
 * and negative semi-definite: the pressure accelerations are a = -D^T pr
 * for the divergence D of pair_divergence (the derivative of (D f)_i by f_k,
 * summed against pr, is sum_j (pr_k + pr_j) g_kj), so A = -D D^T.
 * Conjugate gradients on -dt^k A converge in O(sqrt(condition)) sweeps
 * where the Jacobi sweep needs O(condition), and the pressure of a closed
 * flow is smooth over the whole domain (a Taylor-Green vortex's over 25
 * spacings: measured, 5000 Jacobi sweeps a step still left it short).
 * The source loses its mean: a closed domain's volume cannot change, so a
 * mean compression (a disordered set sums to a lower density than the
 * lattice) is not the solve's to remove, and the constant stiffness that
 * would remove it is close to A's null space.  Preconditioner: the
 * diagonal, alpha_i / dt^k.  The warm start is the whole last stiffness
 * (a two-sided residual corrects a drift either way).  Returns the
 * iterations. */
static int solve_closed(struct sph *s, double dt, int divergence, double *final)
{
    struct sph_dfsph *d = &s->dfsph;
    const int n = s->P.n, maxit = s->prm.max_iterations;
    const double rho0 = s->prm.rho0, tk = divergence ? dt : dt * dt;
    const double eta = divergence ? s->prm.max_divergence_error : s->prm.max_density_error;
    const double scale = (divergence ? dt : 1.0) / (rho0 * (n ? n : 1));
    double *pr = divergence ? d->kappa_v : d->kappa, *r = d->src, *ap = d->ap;
    double *p = d->dir, *z = d->res;
    const double *alpha = d->alpha;
    const double share = compression_share(s);
    density_rate(s, r);
    double mean = 0;
    for (int i = 0; i < n; i++) {
        r[i] = divergence ? r[i] : predicted_compression(s, i, dt, r[i], share);
        mean += r[i];
    }
    mean = n ? mean / n : 0.0;
    /* r = b - M pr with M = -dt^k A and b the compression less its mean */
    pressure_accel(s, pr);
    accel_divergence(s, ap);
    double err = 0, rz = 0;
    for (int i = 0; i < n; i++) {
        r[i] += tk * ap[i] - mean;
        z[i] = alpha[i] / tk * r[i];
        p[i] = z[i];
        rz += r[i] * z[i];
        err += fabs(r[i]);
    }
    err *= scale;
    int it = 0;
    while (it < maxit && err > eta) {
        pressure_accel(s, p);
        accel_divergence(s, ap);
        /* sums in particle order: the run does not depend on the threads */
        double pmp = 0;
        for (int i = 0; i < n; i++)
            pmp -= tk * p[i] * ap[i];
        it++;
        if (!(pmp > 0))
            break; /* p in A's null space: nothing left to remove */
        const double a = rz / pmp;
        double rz1 = 0;
        err = 0;
        for (int i = 0; i < n; i++) {
            pr[i] += a * p[i];
            r[i] += a * tk * ap[i];
            z[i] = alpha[i] / tk * r[i];
            rz1 += r[i] * z[i];
            err += fabs(r[i]);
        }
        err *= scale;
        const double beta = rz > 0 ? rz1 / rz : 0.0;
        rz = rz1;
        for (int i = 0; i < n; i++)
            p[i] = z[i] + beta * p[i];
    }
    pressure_accel(s, pr);
    apply_accel(s, dt);
    *final = err;
    return it;
}

/* The first step's warm start: the fluid at rest under gravity along -y,
 * each particle under the water above it: pr_i = rho0 g (top - y_i) /
 * rho_i^2, top the highest particle of its stretch of liquid (the particles
 * of its column, one spacing wide along x and z, with no gap of more than
 * SEGMENT_GAP spacings between them) plus half a spacing, and 0 for a
 * stretch that nothing holds up (no collider's solid a kernel radius under
 * its lowest particle): a falling drop, or the air above a pool.  Without
 * the warm start the Jacobi solve builds the pressure of a deep column from
 * nothing, one kernel radius per iteration, while the column sinks: a 0.6 m
 * tank at 1 cm compressed past 1e-3 in five steps and then never converged
 * in 100 iterations (with dt halved four times).  With the column's highest
 * particle as its top, a block in mid-air got the pressure of its own depth
 * and the pool under a drop that of the drop and the air between: the solve
 * removes compression only, so that push stayed in the step: a 0.2 m block
 * falling freely at a fixed 3 ms step had 0.015% more kinetic energy after
 * 0.3 s than the fall gives (test_free_fall_energy: now to round-off).
 * Returns -1 on OOM. */
#define SEGMENT_GAP 1.5

struct column_entry {
    long k;
    double y;
    int i;
};

static int by_column_then_height(const void *a, const void *b)
{
    const struct column_entry *p = a, *q = b;
    if (p->k != q->k)
        return p->k < q->k ? -1 : 1;
    if (p->y != q->y)
        return p->y > q->y ? -1 : 1; /* highest first */
    return p->i - q->i;
}

/* A collider's solid within a kernel radius under particle i. */
static int held_up(const struct sph *s, int i)
{
    const double x[3] = {s->P.x[i], s->P.y[i] - s->prm.h, s->P.z[i]};
    for (int c = 0; c < s->ncol; c++)
        if (collider_phi(&s->col[c], x) < 0)
            return 1;
    return 0;
}

static int hydrostatic_start(struct sph *s)
{
    const struct sph_particles *P = &s->P;
    const struct sph_params *q = &s->prm;
    double *pr = s->dfsph.kappa;
    const int n = P->n;
    for (int i = 0; i < n; i++)
        pr[i] = 0.0;
    struct sph_columns c;
    int rc = sph_columns_build(s, 10000, &c); /* columns a spacing wide up to 100 m at 1 cm */
    if (rc)
        return rc < 0 ? -1 : 0;
    struct column_entry *e = malloc((size_t)(n > 0 ? n : 1) * sizeof *e);
    if (!e) {
        free(c.top);
        return -1;
    }
    int m = 0;
    for (int i = 0; i < n; i++) {
        long k = sph_column(&c, s, i);
        if (k >= 0)
            e[m++] = (struct column_entry){k, P->y[i], i};
    }
    free(c.top);
    qsort(e, (size_t)m, sizeof *e, by_column_then_height);
    const double gap = SEGMENT_GAP * q->spacing, rg = q->rho0 * -q->g[1];
    for (int a = 0; a < m;) {
        int b = a + 1; /* e[a .. b) is one stretch, highest first */
        while (b < m && e[b].k == e[a].k && e[b - 1].y - e[b].y <= gap)
            b++;
        if (held_up(s, e[b - 1].i)) {
            const double top = e[a].y + 0.5 * q->spacing;
            for (int j = a; j < b; j++) {
                const int i = e[j].i;
                pr[i] = rg * (top - P->y[i]) / (P->rho[i] * P->rho[i]);
            }
        }
        a = b;
    }
    free(e);
    return 0;
}

/* The walls' contact: particle i, moving so that it would end the step
 * within the guard's distance of a collider, gets the guard's response now,
 * on its velocity (vn' = -e vn, vt' = (1 - friction) vt; with boundary
 * particles vt' = vt, since their viscous wall term is the wall's friction
 * and the step would add to it wherever a row sits near the guard's
 * distance: the gravity current of verify.c, at a kernel of 2 spacings,
 * spread with an effective viscosity 41% above the set one with it, 29%
 * without), and stays where
 * it is; the guard stays for what gets past.  The guard sets a particle
 * that got through back onto the plane at that distance, and where the
 * wall cannot hold the first row (the one-sided wall pressure: with h = 3
 * spacings the whole row sits on that plane) two particles moving into the
 * wall one behind the other were set on it together: hydrostatic_2d_dfsph
 * at h = 3 spacings put two on one point of each side wall within 1.3 s.
 * nw (if not NULL) gets the outward normal of the first such wall, found
 * with the velocity as it was (0 if none). */
static void wall_contact(struct sph *s, int i, double dt, double nw[3])
{
    struct sph_particles *P = &s->P;
    const double r = sph_guard_distance(s);
    if (nw)
        nw[0] = nw[1] = nw[2] = 0.0;
    for (int c = 0; c < s->ncol; c++) {
        const struct collider *col = &s->col[c];
        double v[3] = {P->vx[i], P->vy[i], P->vz[i]};
        const double x[3] = {P->x[i] + dt * v[0], P->y[i] + dt * v[1], P->z[i] + dt * v[2]};
        if (!(collider_phi(col, x) < r))
            continue;
        double nv[3];
        collider_normal(col, x, 1e-3 * r, nv);
        if (nw) {
            memcpy(nw, nv, sizeof nv);
            nw = NULL;
        }
        if (collider_respond(col, nv, s->B.n ? 0.0 : col->friction, v))
            P->vx[i] = v[0], P->vy[i] = v[1], P->vz[i] = v[2];
    }
}

/* The contact of SPH_DFSPH_CONTACT (sph.h), on the final velocities, with
 * the walls' contact before and after it.  Each particle's change comes
 * from its own pairs and the velocities before the pass, so the result does
 * not depend on the threads, and a pair's two changes are the same numbers
 * from both ends (its predicted separation n, its approach speed, and which
 * end a wall stops).  A pair that closes in now and comes closer than the
 * contact somewhere along the step without ending there (it passes through
 * itself: a fast particle meets a slow one) is caught too, along its
 * separation now: honey_vs_water_2d's splash put a pair at 0.011 spacings
 * without it, 0.26 with it.  A pair's approach u (< 0) along n goes by
 * dv_i = lambda t_i, dv_j = -lambda t_j, lambda = -u / (t_i.n + t_j.n):
 * t = n (half each, the momentum kept) for a particle free to move, and for
 * one that the walls stop (wall_contact, on the velocities before the pass:
 * the normal nw) and that the push drives into its wall, n without its part
 * along nw (it slides along the wall; the wall takes the momentum).  With
 * halves, a particle closing in on one that the wall held kept half its
 * approach every step and slid onto it.  Uses the solves' scratch arrays
 * (a3: the walls' normals). */
static void pair_contact(struct sph *s, double dt)
{
    struct sph_particles *P = &s->P;
    struct sph_dfsph *d = &s->dfsph;
    const struct grid *g = &s->grid;
    const int n = P->n, dim = s->prm.dim, per = sph_any_periodic(s);
    const double rc = SPH_DFSPH_CONTACT * s->prm.spacing, rc2 = rc * rc;
    double *dvx = d->src, *dvy = d->res, *dvz = d->ap, *nw = d->a3;
    /* with boundary particles, a particle with none within h is more than
     * a kernel radius from every wall: a step (at most cfl spacings) cannot
     * take it to the guard */
    const int sampled = !s->walls && s->B.n > 0;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        if (sampled && P->bnb[i] == 0)
            nw[3 * i] = nw[3 * i + 1] = nw[3 * i + 2] = 0.0;
        else
            wall_contact(s, i, dt, nw + 3 * i);
    }
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        double ax = 0, ay = 0, az = 0;
        const double *wi = nw + 3 * i;
        for (size_t q = d->off[i], e = q + (size_t)d->cnt[i]; q < e; q++) {
            const int j = d->nj[q];
            double dx, dy, dz; /* the separation now */
            SEPARATION(g, per, dim, P->x[i], P->y[i], P->z[i], P->x[j], P->y[j], P->z[j], dx, dy,
                       dz);
            const double wx = P->vx[i] - P->vx[j], wy = P->vy[i] - P->vy[j],
                         wz = P->vz[i] - P->vz[j];
            double ex, ey, ez; /* after the step */
            SEPARATION(g, per, dim, P->x[i] + dt * P->vx[i], P->y[i] + dt * P->vy[i],
                       P->z[i] + dt * P->vz[i], P->x[j] + dt * P->vx[j],
                       P->y[j] + dt * P->vy[j], P->z[j] + dt * P->vz[j], ex, ey, ez);
            const double r2 = ex * ex + ey * ey + ez * ez, d2 = dx * dx + dy * dy + dz * dz,
                         w2 = wx * wx + wy * wy + wz * wz;
            /* farther than rc + dt |w| (bounded by twice the sum of the
             * squares): never within rc during the step; nearly every pair,
             * and a branch that predicts well */
            if (!(r2 < rc2) && !(d2 < 2.0 * (rc2 + dt * dt * w2)))
                continue;
            double u = 0, nv[3] = {0, 0, 0};
            if (r2 < rc2 && r2 > 0) { /* along the predicted separation */
                const double r = sqrt(r2);
                nv[0] = ex / r, nv[1] = ey / r, nv[2] = ez / r;
                u = wx * nv[0] + wy * nv[1] + wz * nv[2];
            }
            if (!(u < 0)) {
                /* or closing now and closer than rc somewhere along the step
                 * (passing through each other): along the separation now.
                 * The closest point is at t = -d.w / w^2 if that is within
                 * the step (else it is the end, not within rc), where the
                 * distance^2 is d^2 - (d.w)^2 / w^2 */
                const double dw = dx * wx + dy * wy + dz * wz;
                if (!(dw < 0) || !(-dw < dt * w2) || !(d2 * w2 - dw * dw < rc2 * w2) ||
                    !(d2 > 0))
                    continue;
                const double r = sqrt(d2);
                nv[0] = dx / r, nv[1] = dy / r, nv[2] = dz / r;
                u = dw / r;
            }
            /* i is pushed along n, j along -n */
            const double *wj = nw + 3 * (size_t)j;
            const double ci = wi[0] * nv[0] + wi[1] * nv[1] + wi[2] * nv[2],
                         cj = wj[0] * nv[0] + wj[1] * nv[1] + wj[2] * nv[2];
            const double ai = ci < 0 ? ci : 0.0, aj = cj > 0 ? cj : 0.0;
            const double den = 2.0 - ai * ai - aj * aj; /* t_i.n + t_j.n */
            if (!(den > 1e-6))
                continue;
            const double lam = -u / den;
            ax += lam * (nv[0] - ai * wi[0]);
            ay += lam * (nv[1] - ai * wi[1]);
            az += lam * (nv[2] - ai * wi[2]);
        }
        dvx[i] = ax, dvy[i] = ay, dvz[i] = az;
    }
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        if (dvx[i] == 0 && dvy[i] == 0 && dvz[i] == 0)
            continue; /* the walls' contact above already holds */
        P->vx[i] += dvx[i];
        P->vy[i] += dvy[i];
        P->vz[i] += dvz[i];
        wall_contact(s, i, dt, NULL);
    }
}

/* The density the last step's position update added to its solve's
 * prediction, into the running mean of SPH_DFSPH_GAP_STEPS steps. */
static void measure_gap(struct sph *s)
{
    struct sph_dfsph *d = &s->dfsph;
    if (s->P.n == 0)
        return;
    const double gap = sph_compression(s, NULL) - d->density_error;
    d->prediction_gap += (gap - d->prediction_gap) / SPH_DFSPH_GAP_STEPS;
}

int sph_dfsph_step(struct sph *s, double dt, char *err, size_t cap)
{
    struct sph_particles *P = &s->P;
    struct sph_dfsph *d = &s->dfsph;
    double t0 = util_now();
    if (sph_neighbours_build(s) || sph_dfsph_reserve(d, P->cap)) {
        snprintf(err, cap, "out of memory building the grid");
        return -2;
    }
    double t1 = util_now();
    sph_density_pass(s);
    if (s->steps == 0 && hydrostatic_start(s)) {
        snprintf(err, cap, "out of memory for the first step's pressure");
        return -2;
    }
    if (s->steps > 0 && !s->prm.closed)
        measure_gap(s);
    if (build_pairs(s)) {
        snprintf(err, cap, "out of memory for the pressure solve's pairs");
        return -2;
    }
    /* the divergence-free solve on the velocities the last step left */
    int (*solver)(struct sph *, double, int, double *) = s->prm.closed ? solve_closed : solve;
    d->divergence_iterations = solver(s, dt, 1, &d->divergence_error);
    double t2 = util_now();
    /* non-pressure accelerations: the force pass with the pressure off */
    const int n = P->n;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        P->p[i] = 0;
        s->spare[i] = 1.0 / P->rho[i];
    }
    sph_force_pass(s);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        P->vx[i] += dt * P->ax[i];
        P->vy[i] += dt * P->ay[i];
        P->vz[i] += dt * P->az[i];
    }
    if (s->visc.implicit && sph_visc_solve(s, dt)) {
        snprintf(err, cap, "out of memory for the viscosity solve");
        return -2;
    }
    double t3 = util_now();
    d->density_iterations = solver(s, dt, 0, &d->density_error);
    pair_contact(s, dt);
    /* the pressure, for the outputs: p_i = pr_i rho_i^2; positions move
     * with v plus the XSPH correction of the force pass (as in mueller) */
    const int xs = s->prm.xsph > 0;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        P->p[i] = d->kappa[i] * P->rho[i] * P->rho[i];
        P->x[i] += dt * (P->vx[i] + (xs ? s->xs[0][i] : 0.0));
        P->y[i] += dt * (P->vy[i] + (xs ? s->xs[1][i] : 0.0));
        P->z[i] += dt * (P->vz[i] + (xs ? s->xs[2][i] : 0.0));
    }
    double t4 = util_now();
    s->t += dt;
    s->steps++;
    s->dt_last = dt;
    int rc = sph_check_stability(s, dt, err, cap);
    int stuck = d->density_iterations >= s->prm.max_iterations &&
                d->density_error > s->prm.max_density_error;
    d->unconverged_steps = stuck ? d->unconverged_steps + 1 : 0;
    /* dt = auto: an unconverged solve halves the next steps, an easy one
     * (a quarter of the iterations) lets them grow back by 10% a step */
    if (stuck)
        d->dt_scale *= 0.5;
    else if (d->density_iterations <= s->prm.max_iterations / 4)
        d->dt_scale = fmin(1.0, 1.1 * d->dt_scale);
    if (!rc && d->unconverged_steps >= SPH_DFSPH_UNCONVERGED_STEPS) {
        snprintf(err, cap,
                 "the pressure solve did not converge at t = %.6g s, step %ld: mean density "
                 "error %.3g (fluid.max_density_error = %g) after %d iterations "
                 "(fluid.max_iterations) in %d steps in a row; try a smaller fluid.cfl or more "
                 "fluid.max_iterations",
                 s->t, s->steps, d->density_error, s->prm.max_density_error,
                 s->prm.max_iterations, d->unconverged_steps);
        rc = -1;
    }
    sph_collide(s);
    sph_sinks(s);
    double t5 = util_now();
    s->phase_seconds[PH_GRID] += t1 - t0;
    s->phase_seconds[PH_DENSITY] += t2 - t1;
    s->phase_seconds[PH_FORCES] += t3 - t2 + t4 - t3;
    s->phase_seconds[PH_COLLIDE] += t5 - t4;
    return rc;
}
