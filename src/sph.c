/*
 * sph.c - the SPH core both solvers share (see sph.h): the particle state,
 * the cell grid and neighbour lists, the density pass (Mueller et al. 2003,
 * eq. 3, with poly6; the cubic spline for dfsph) with the walls' share
 * (boundary particles, Akinci et al. 2012, eq. 6, or the implicit walls),
 * the time step's limits, collisions, sinks, the instability check, the
 * diagnostics and the checkpoint.  The methods are in their own files:
 * sph_mueller.c (Mueller's weakly compressible model, the seed's) and
 * sph_dfsph.c (Bender and Koschier's divergence-free solver); surface tension
 * in sph_surface.c, the implicit viscosity in sph_viscosity.c.
 */
#include "fluid/sph.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/checkpoint.h"
#include "fluid/util.h"
#include "sph_internal.h"

/* Cells of side h / K searched +-K around a particle: K = 2 scans (5/6)^3 =
 * 58% of the volume of the classic 3^3 cells of side h (fewer candidates per
 * neighbour found) in 25 contiguous runs. */
#ifndef SPH_CELLS_PER_H
#define SPH_CELLS_PER_H 1
#endif

static void wall_table(struct sph *s);

static double vnorm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* sum over the lattice points x_k of spacing s within the support of
 * f(|x_k|^2): the lattice sums behind the particle mass and the viscosity
 * factor.  *count gets the points inside the support other than the origin. */
static double lattice_sum(int dim, double spacing, double h,
                          double (*f)(const struct kernel *, double r2), int *count)
{
    struct kernel k = kernel_make(dim, h);
    int m = (int)ceil(h / spacing) + 1, nb = 0;
    double sum = 0;
    for (int a = -m; a <= m; a++)
        for (int b = -m; b <= m; b++)
            for (int c = (dim == 3 ? -m : 0); c <= (dim == 3 ? m : 0); c++) {
                double r2 = spacing * spacing * (double)(a * a + b * b + c * c);
                sum += f(&k, r2);
                nb += r2 < k.h2 && r2 > 0;
            }
    if (count)
        *count = nb;
    return sum;
}

static double poly6_of_r2(const struct kernel *k, double r2)
{
    return kernel_poly6(k, r2);
}

static double r2_visc_lap(const struct kernel *k, double r2)
{
    return r2 * kernel_visc_lap(k, sqrt(r2));
}

/* D_ij / (m alpha c h_s / rho0) of sph_av_rate */
static double av_of_r2(const struct kernel *k, double r2)
{
    if (!(r2 < k->h2) || r2 == 0)
        return 0.0;
    const double r = sqrt(r2), hr = k->h - r, hs = 0.5 * k->h;
    return k->c_spiky * hr * hr * r / (r2 + 0.01 * hs * hs);
}

double sph_av_rate(int dim, double spacing, double h, double mass, double rho0, double alpha,
                   double c)
{
    if (!(alpha > 0) || !(c > 0))
        return 0.0;
    return mass / rho0 * alpha * c * 0.5 * h * lattice_sum(dim, spacing, h, av_of_r2, NULL);
}

static double cubic_of_r2(const struct kernel *k, double r2)
{
    return kernel_cubic(k, r2);
}

double sph_lattice_mass(int dim, double spacing, double h, double rho0, double *neighbours)
{
    int nb;
    double sum = lattice_sum(dim, spacing, h, poly6_of_r2, &nb);
    if (neighbours)
        *neighbours = nb;
    return rho0 / sum;
}

double sph_viscosity_lattice_factor(int dim, double spacing, double h, double mass, double rho0)
{
    return 2.0 * dim / (mass / rho0 * lattice_sum(dim, spacing, h, r2_visc_lap, NULL));
}

/* ---- particle storage ----------------------------------------------------- */

static int particles_reserve(struct sph *s, int need)
{
    struct sph_particles *P = &s->P;
    if (need <= P->cap)
        return 0;
    if (need < 0 || need > SPH_MAX_PARTICLES) {
        fprintf(stderr, "fluid: %d particles exceed the limit of %d\n", need, SPH_MAX_PARTICLES);
        return -1;
    }
    /* Doubling in 64 bits, clamped to the limit: an int would overflow. */
    long long grow = P->cap ? P->cap : 1024;
    while (grow < need)
        grow *= 2;
    int cap = (int)(grow < SPH_MAX_PARTICLES ? grow : SPH_MAX_PARTICLES);
    double **arrs[] = {&P->x, &P->y, &P->z, &P->vx, &P->vy, &P->vz,
                       &P->ax, &P->ay, &P->az, &P->rho, &P->p, &s->spare, &P->rho_wall,
                       &P->mu, &s->xs[0], &s->xs[1], &s->xs[2]};
    int narr = s->prm.xsph > 0 ? 17 : 14;
    for (int i = 0; i < narr; i++) {
        double *a = realloc(*arrs[i], (size_t)cap * sizeof(double));
        if (!a) {
            fprintf(stderr, "fluid: out of memory for %d particles\n", cap);
            return -1;
        }
        memset(a + P->cap, 0, (size_t)(cap - P->cap) * sizeof(double));
        *arrs[i] = a;
    }
    int **iarrs[] = {&P->nnb, &P->bnb, &P->id, &s->ispare};
    for (int i = 0; i < 4; i++) {
        int *a = realloc(*iarrs[i], (size_t)cap * sizeof(int));
        if (!a) {
            fprintf(stderr, "fluid: out of memory for %d particles\n", cap);
            return -1;
        }
        memset(a + P->cap, 0, (size_t)(cap - P->cap) * sizeof(int));
        *iarrs[i] = a;
    }
    int *l = realloc(s->nbl, (size_t)cap * (size_t)s->nbcap * sizeof(int));
    if (!l) {
        fprintf(stderr, "fluid: out of memory for the neighbour lists of %d particles\n", cap);
        return -1;
    }
    s->nbl = l;
    l = realloc(s->bnl, (size_t)cap * (size_t)s->bnbcap * sizeof(int));
    if (!l) {
        fprintf(stderr, "fluid: out of memory for the neighbour lists of %d particles\n", cap);
        return -1;
    }
    s->bnl = l;
    P->cap = cap;
    return 0;
}

double sph_bytes_per_particle(const struct sph *s)
{
    int narr = s->prm.xsph > 0 ? 16 : 13;
    double per = narr * sizeof(double) + 4 * sizeof(int) + 3 * sizeof(int) /* + grid */
                 + (s->nbcap + s->bnbcap) * sizeof(int);                   /* lists */
    double cells = (double)(s->grid.ncells * 2 + 1) * sizeof(int);
    double boundary = (double)s->B.n * (4 * sizeof(double) + sizeof(int)) +
                      (s->B.n ? (double)(s->grid.ncells + 1) * sizeof(int) : 0);
    return per + (s->P.n > 0 ? (cells + boundary) / s->P.n : 0);
}

struct sph *sph_create(const struct sph_params *prm, const double lo[3], const double hi[3],
                       char *err, size_t cap)
{
    struct sph *s = fluid_alloc(1, sizeof *s, "sph");
    if (!s) {
        snprintf(err, cap, "out of memory");
        return NULL;
    }
    s->prm = *prm;
    s->kern = kernel_make(prm->dim, prm->h);
    sph_lattice_mass(prm->dim, prm->spacing, prm->h, prm->rho0, &s->lattice_neighbours);
    /* Room for 40% more neighbours than a lattice at rest; a particle with
     * more (strong compression) falls back to scanning its cells. */
    s->nbcap = (int)ceil(1.4 * s->lattice_neighbours) + 1;
    /* Boundary neighbours: one layer per wall; three walls meet at a 3D
     * vertex.  More falls back to scanning the cells. */
    s->bnbcap = (int)ceil(0.75 * s->lattice_neighbours) + 4;
    s->min_pair_distance = HUGE_VAL;
    if (!(s->prm.mass > 0))
        s->prm.mass = sph_lattice_mass(prm->dim, prm->spacing, prm->h, prm->rho0, NULL);
    if (prm->solver == SPH_DFSPH) /* its density kernel is the cubic spline */
        s->prm.mass = prm->rho0 / lattice_sum(prm->dim, prm->spacing, prm->h, cubic_of_r2, NULL);
    s->visc_lattice = sph_viscosity_lattice_factor(prm->dim, prm->spacing, prm->h, s->prm.mass,
                                                   prm->rho0);
    s->av_rate = sph_av_rate(prm->dim, prm->spacing, prm->h, s->prm.mass, prm->rho0, prm->alpha,
                             s->prm.c);
    for (int d = 0; d < 3; d++) {
        s->dom_lo[d] = d < prm->dim ? lo[d] : 0;
        s->dom_hi[d] = d < prm->dim ? hi[d] : 0;
    }
    if (isnan(s->prm.max_speed)) {
        /* A weakly compressible fluid must stay well below its speed of
         * sound; faster than c plus twice a free fall across the domain is
         * a blow-up, not a flow (initial velocities are added when the
         * blocks are filled). */
        double L = 0;
        for (int d = 0; d < prm->dim; d++)
            L = fmax(L, s->dom_hi[d] - s->dom_lo[d]);
        s->prm.max_speed = prm->c + 2.0 * sqrt(2.0 * vnorm3(prm->g) * L);
        s->auto_max_speed = 1;
    }
    s->a_max = vnorm3(prm->g);
    s->walls = prm->boundary == SPH_BOUNDARY_IMPLICIT;
    s->dfsph.dt_scale = 1.0;
    s->dfsph.omega = sph_dfsph_omega(prm->dim, prm->spacing, prm->h);
    s->pressure_forces = prm->solver == SPH_MUELLER;
    s->mu_max = prm->mu;
    sph_visc_setup(s);
    if (s->walls)
        wall_table(s);
    /* A domain of many more cells than any fluid fills (a +-300 m box
     * around a 2 m tank) gets a grid over the fluid's bounding box instead,
     * moved when the fluid leaves it (grid_follow).  Until the first step it
     * is a token grid of 3 cells per axis at the domain's corner. */
    double cells = 1;
    for (int d = 0; d < prm->dim; d++)
        cells *= prm->periodic[d] ? 1 : floor((s->dom_hi[d] - s->dom_lo[d]) / prm->h) + 1;
    s->grid_bounded = cells > SPH_BOUNDED_GRID_CELLS;
    double glo[3], ghi[3];
    for (int d = 0; d < 3; d++) {
        glo[d] = s->dom_lo[d];
        ghi[d] = s->grid_bounded && d < prm->dim && !prm->periodic[d]
                     ? fmin(s->dom_hi[d], s->dom_lo[d] + 3 * prm->h)
                     : s->dom_hi[d];
    }
    int rc = grid_init(&s->grid, prm->dim, glo, ghi, prm->h, prm->periodic);
    if (rc == -2) {
        static const char axis[] = "xyz";
        int d = 0;
        while (d < 2 && !(prm->periodic[d] && s->dom_hi[d] - s->dom_lo[d] < 3 * prm->h))
            d++;
        snprintf(err, cap,
                 "the periodic axis %c is %g m long: expected at least 3 kernel radii (%g m)",
                 axis[d], s->dom_hi[d] - s->dom_lo[d], 3 * prm->h);
        free(s);
        return NULL;
    }
    if (rc) {
        snprintf(err, cap, "the domain needs too many grid cells (h = %g m over [%g..%g])",
                 prm->h, lo[0], hi[0]);
        free(s);
        return NULL;
    }
    s->open_at = 0;
    return s;
}

void sph_destroy(struct sph *s)
{
    if (!s)
        return;
    struct sph_particles *P = &s->P;
    free(P->x), free(P->y), free(P->z), free(P->vx), free(P->vy), free(P->vz);
    free(P->ax), free(P->ay), free(P->az), free(P->rho), free(P->p), free(P->nnb), free(P->id);
    free(P->bnb), free(P->rho_wall), free(P->mu);
    free(s->spare), free(s->ispare), free(s->nbl), free(s->bnl);
    boundary_free(&s->B);
    free(s->xs[0]), free(s->xs[1]), free(s->xs[2]);
    sph_dfsph_free(&s->dfsph);
    sph_visc_free(&s->visc);
    sph_surface_free(&s->surf);
    grid_free(&s->grid);
    free(s);
}

int sph_add_collider(struct sph *s, const struct collider *c)
{
    if (s->ncol >= SPH_MAX_COLLIDERS)
        return -1;
    s->col[s->ncol++] = *c;
    s->boundary_dirty = 1;
    return 0;
}

int sph_add_particle(struct sph *s, const double x[3], const double v[3])
{
    if (particles_reserve(s, s->P.n + 1))
        return -1;
    struct sph_particles *P = &s->P;
    int i = P->n++;
    P->x[i] = x[0];
    P->y[i] = x[1];
    P->z[i] = s->prm.dim == 3 ? x[2] : 0;
    P->vx[i] = v[0];
    P->vy[i] = v[1];
    P->vz[i] = s->prm.dim == 3 ? v[2] : 0;
    P->rho[i] = s->prm.rho0;
    P->mu[i] = s->prm.mu;
    P->id[i] = i;
    /* the first step's CFL limit sees the initial velocities */
    s->v_max = fmax(s->v_max, vnorm3((const double[3]){v[0], v[1], s->prm.dim == 3 ? v[2] : 0}));
    return 0;
}

int sph_add_block(struct sph *s, const double lo[3], const double hi[3], const double v[3])
{
    double sp = s->prm.spacing;
    int n[3] = {1, 1, 1};
    double want = 1;
    for (int d = 0; d < s->prm.dim; d++) {
        double c = floor((hi[d] - lo[d]) / sp + 1e-9);
        c = c < 1 ? 1 : c;
        want *= c;
        if (want > SPH_MAX_PARTICLES) { /* checked in double: the counts may not fit an int */
            fprintf(stderr, "fluid: a block of more than %d particles\n", SPH_MAX_PARTICLES);
            return -1;
        }
        n[d] = (int)c;
    }
    long total = (long)n[0] * n[1] * n[2];
    if (s->auto_max_speed)
        s->prm.max_speed = fmax(s->prm.max_speed, s->prm.c + 2.0 * vnorm3(v) +
                                                      (s->prm.max_speed - s->prm.c));
    if (total > SPH_MAX_PARTICLES - s->P.n || particles_reserve(s, s->P.n + (int)total))
        return -1;
    int added = 0;
    for (int k = 0; k < n[2]; k++)
        for (int j = 0; j < n[1]; j++)
            for (int i = 0; i < n[0]; i++) {
                double x[3] = {lo[0] + (i + 0.5) * sp, lo[1] + (j + 0.5) * sp,
                               s->prm.dim == 3 ? lo[2] + (k + 0.5) * sp : 0};
                if (sph_add_particle(s, x, v))
                    return -1;
                added++;
            }
    return added;
}

/* Keep the particles from `first` on for which keep(s, x, ctx) holds, in
 * order (renumbered); returns the new count. */
static int compact(struct sph *s, int first,
                   int (*keep)(const struct sph *, const double x[3], const void *),
                   const void *ctx)
{
    struct sph_particles *P = &s->P;
    int w = first;
    for (int i = first; i < P->n; i++) {
        double x[3] = {P->x[i], P->y[i], P->z[i]};
        if (!keep(s, x, ctx))
            continue;
        P->x[w] = P->x[i], P->y[w] = P->y[i], P->z[w] = P->z[i];
        P->vx[w] = P->vx[i], P->vy[w] = P->vy[i], P->vz[w] = P->vz[i];
        P->mu[w] = P->mu[i];
        P->id[w] = w;
        w++;
    }
    P->n = w;
    return w;
}

struct ball {
    double c[3], r2;
};

static int inside_ball(const struct sph *s, const double x[3], const void *ctx)
{
    const struct ball *b = ctx;
    double dx = x[0] - b->c[0], dy = x[1] - b->c[1], dz = s->prm.dim == 3 ? x[2] - b->c[2] : 0;
    return dx * dx + dy * dy + dz * dz < b->r2;
}

int sph_add_ball(struct sph *s, const double c[3], double R, const double v[3])
{
    double lo[3], hi[3];
    for (int d = 0; d < 3; d++)
        lo[d] = c[d] - R, hi[d] = c[d] + R;
    int first = s->P.n;
    if (sph_add_block(s, lo, hi, v) < 0)
        return -1;
    struct ball b = {{c[0], c[1], s->prm.dim == 3 ? c[2] : 0.0}, R * R};
    return compact(s, first, inside_ball, &b) - first;
}

/* The mode's velocity potential is S r^2 P_2(cos theta) / 2 about x in 3D
 * (Lamb, Hydrodynamics, 1932, sec. 275), S (x^2 - y^2) / 2 in 2D: both
 * divergence-free; a drop of radius R that starts round with it swings to
 * an amplitude of about S / omega R. */
void sph_add_strain(struct sph *s, int first, const double c[3], double S)
{
    struct sph_particles *P = &s->P;
    const int dim = s->prm.dim;
    const double f = dim == 3 ? 0.5 : 1.0;
    for (int i = first; i < P->n; i++) {
        double dx = P->x[i] - c[0], dy = P->y[i] - c[1], dz = dim == 3 ? P->z[i] - c[2] : 0;
        P->vx[i] += S * dx;
        P->vy[i] -= f * S * dy;
        if (dim == 3)
            P->vz[i] -= f * S * dz;
        double v2 = P->vx[i] * P->vx[i] + P->vy[i] * P->vy[i] + P->vz[i] * P->vz[i];
        s->v_max = fmax(s->v_max, sqrt(v2));
    }
}

void sph_set_viscosity(struct sph *s, int first, int last, double mu)
{
    for (int i = first; i < last && i < s->P.n; i++)
        s->P.mu[i] = mu;
    s->mu_max = 0;
    for (int i = 0; i < s->P.n; i++)
        s->mu_max = fmax(s->mu_max, s->P.mu[i]);
    sph_visc_setup(s);
}

/* ---- neighbours ------------------------------------------------------------- */

/* Permute one array into cell order through the spare buffer (pointer swap). */
static void permute(double **arr, double **spare, const int *order, int n)
{
    double *src = *arr, *dst = *spare;
#pragma omp parallel for schedule(static)
    for (int k = 0; k < n; k++)
        dst[k] = src[order[k]];
    *arr = dst;
    *spare = src;
}

/* Tanks' orifices are closed until open_at: decided at the start of each
 * step (step 0 included), before any pass sees the walls. */
static void tanks_update(struct sph *s)
{
    for (int c = 0; c < s->ncol; c++)
        if (s->col[c].shape == SHAPE_TANK) {
            int open = s->t >= s->open_at;
            if (open != s->col[c].open) {
                s->col[c].open = open;
                s->boundary_dirty = 1;
            }
        }
}

/* Build the grid, reorder the particles into cell order and drop those that
 * left the domain.  The reorder happens every step: the counting sort is
 * O(N) and the passes then stream through memory.  The boundary particles
 * are (re)sampled when a collider changed. */
/* A bounded grid (see sph_create) covers the particles inside the domain
 * with a margin of at least 4 h (so every boundary particle within h of the
 * fluid, and all its own neighbours, are in it); when a particle reaches
 * the last h of the margin, the grid is rebuilt over the new bounding box
 * plus half its extent (so the rebuilds are few as the fluid spreads), its
 * corner on the domain's cell lattice, and the boundary particles are
 * sampled again for it.  -1 out of memory. */
static int grid_follow(struct sph *s)
{
    const struct sph_particles *P = &s->P;
    const int n = P->n, dim = s->prm.dim;
    const double h = s->prm.h;
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    const double *X[3] = {P->x, P->y, P->z};
    for (int d = 0; d < dim; d++) {
        double a = HUGE_VAL, b = -HUGE_VAL;
        const double *x = X[d], dl = s->dom_lo[d], dh = s->dom_hi[d];
#pragma omp parallel for reduction(min : a) reduction(max : b) schedule(static)
        for (int i = 0; i < n; i++)
            if (x[i] >= dl && x[i] <= dh) {
                a = fmin(a, x[i]);
                b = fmax(b, x[i]);
            }
        lo[d] = a, hi[d] = b;
    }
    if (!(lo[0] <= hi[0]))
        return 0; /* no particle in the domain */
    const struct grid *g = &s->grid;
    int inside = 1;
    for (int d = 0; d < dim; d++) {
        if (g->periodic[d])
            continue;
        double glo = g->min[d], ghi = g->min[d] + g->n[d] * g->cell[d];
        inside &= (lo[d] - h >= glo || glo <= s->dom_lo[d]) &&
                  (hi[d] + h <= ghi || ghi >= s->dom_hi[d]);
    }
    if (inside && s->grid_placed)
        return 0;
    double nlo[3], nhi[3];
    for (int d = 0; d < 3; d++) {
        nlo[d] = s->dom_lo[d];
        nhi[d] = s->dom_hi[d];
        if (d >= dim || g->periodic[d])
            continue;
        double pad = fmax(4 * h, 0.5 * (hi[d] - lo[d]));
        double a = fmax(s->dom_lo[d], lo[d] - pad), b = fmin(s->dom_hi[d], hi[d] + pad);
        nlo[d] = s->dom_lo[d] + floor((a - s->dom_lo[d]) / h) * h;
        nhi[d] = b;
    }
    int periodic[3] = {g->periodic[0], g->periodic[1], g->periodic[2]};
    grid_free(&s->grid);
    if (grid_init(&s->grid, dim, nlo, nhi, h, periodic))
        return -1;
    s->grid_placed = 1;
    s->boundary_dirty = 1;
    return 0;
}

int sph_neighbours_build(struct sph *s)
{
    struct sph_particles *P = &s->P;
    tanks_update(s);
    if (s->grid_bounded && grid_follow(s))
        return -1;
    if (s->prm.sigma > 0 && sph_surface_reserve(&s->surf, P->cap))
        return -1;
    if (sph_any_periodic(s)) {
        const int n = P->n;
#pragma omp parallel for schedule(static)
        for (int i = 0; i < n; i++)
            grid_wrap_position(&s->grid, &P->x[i], &P->y[i], &P->z[i]);
    }
    int inside = grid_build(&s->grid, P->x, P->y, P->z, P->n);
    if (inside < 0)
        return -1;
    const int *order = s->grid.order;
    if (inside < P->n) { /* particles left the domain: their energy goes with them */
        double e = 0;
        for (int i = 0; i < P->n; i++)
            e += sph_energy(s, i);
        for (int k = 0; k < inside; k++)
            e -= sph_energy(s, order[k]);
        s->removed_energy += e;
    }
    double **arrs[] = {&P->x, &P->y, &P->z, &P->vx, &P->vy, &P->vz, &P->mu};
    for (int a = 0; a < 7; a++)
        permute(arrs[a], &s->spare, order, inside);
    /* the pressure solver's warm start travels with its particle */
    if (s->dfsph.kappa) {
        permute(&s->dfsph.kappa, &s->spare, order, inside);
        permute(&s->dfsph.kappa_v, &s->spare, order, inside);
    }
    /* rho, p, a are recomputed every step: no need to carry them. */
    int *ids = s->ispare;
    for (int k = 0; k < inside; k++)
        ids[k] = P->id[order[k]];
    s->ispare = P->id;
    P->id = ids;
    s->removed_domain += P->n - inside;
    P->n = inside;
    if (s->boundary_dirty && !s->walls) {
        if (boundary_build(&s->B, s->col, s->ncol, &s->grid, &s->kern, s->prm.spacing,
                           s->prm.rho0, s->prm.solver == SPH_DFSPH))
            return -1;
    }
    s->boundary_dirty = 0;
    return 0;
}

/* ---- the passes (templated on dim and periodicity by constant propagation) -- */

/* ---- walls as fluid at rest (boundary = implicit) --------------------------------
 *
 * A particle near a collider misses the part of its kernel that lies beyond
 * the surface.  Without a correction its density is too low there, its
 * pressure vanishes (or pulls), and the fluid piles up against the walls.
 * The wall is treated as the continuation of the fluid at rest beyond the
 * tangent plane at the particle's distance d = phi(x):
 *     rho_wall(d) = rho0 F(d),
 * F(d) = the share of a full lattice's poly6 sum that lies in the rows
 * beyond the wall.  A row at distance k s below the particle (s the
 * spacing) stands for the slab [d - k s - s/2, d - k s + s/2] and counts by
 * the fraction of that slab behind the surface, which makes F continuous in
 * d.  The lattice sum (rather than the continuum integral of W) makes a
 * lattice particle next to a wall have exactly rho0: the continuum version
 * overshoots by ~1% in the first rows, which is more than the hydrostatic
 * compression of a weakly compressible column.
 *
 * With the wall's pressure mirrored (p_wall = p_i) the symmetric pressure term
 * of the force pass against those rows is
 *     a_wall = -(2 p_i / (rho_i rho0)) grad rho_wall = -(2 p_i / rho_i) F'(d) n,
 * a push along the normal n for p_i > 0 (F' < 0).  It cancels the p_i grad(S)
 * part of the fluid's own sum (S = 1 - F, the cut Shepard sum), which would
 * otherwise pull a pressurised particle into the wall.
 *
 * Each collider is corrected on its own from its nearest surface, which is
 * exact on a flat face but not at corners and edges (a particle in a box
 * corner misses the second face's share): boundary = particles is right
 * there by construction and is the default; this model is kept to compare. */

static void wall_table(struct sph *s)
{
    const struct kernel *k = &s->kern;
    double sp = s->prm.spacing, h = k->h;
    int m = (int)ceil(h / sp) + 1, dim = s->prm.dim;
    /* row sums: R[j] = sum over the lattice row at offset -j s of W */
    double R[64] = {0}, full = 0;
    for (int j = -m; j <= m; j++)
        for (int a = -m; a <= m; a++)
            for (int c = (dim == 3 ? -m : 0); c <= (dim == 3 ? m : 0); c++) {
                double w = kernel_poly6(k, sp * sp * (double)(a * a + j * j + c * c));
                full += w;
                if (j > 0 && j < 64)
                    R[j] += w;
            }
    for (int t = 0; t <= SPH_WALL_TABLE; t++) {
        double d = h * t / SPH_WALL_TABLE, f = 0;
        for (int j = 1; j <= m && j < 64; j++) {
            double frac = (j * sp - d) / sp + 0.5;
            frac = frac < 0 ? 0 : frac > 1 ? 1 : frac;
            f += frac * R[j];
        }
        s->wall_F[t] = f / full;
    }
}

static inline double wall_F(const struct sph *s, double d)
{
    if (d >= s->kern.h)
        return 0.0;
    if (d <= 0)
        return s->wall_F[0];
    double f = d / s->kern.h * SPH_WALL_TABLE;
    int k = (int)f;
    if (k >= SPH_WALL_TABLE)
        return 0.0;
    f -= k;
    return s->wall_F[k] * (1 - f) + s->wall_F[k + 1] * f;
}

static inline double wall_density(const struct sph *s, double x, double y, double z)
{
    if (!s->walls)
        return 0.0;
    double p[3] = {x, y, z}, rho = 0;
    for (int c = 0; c < s->ncol; c++) {
        double d = collider_phi(&s->col[c], p);
        if (d < s->kern.h)
            rho += s->prm.rho0 * wall_F(s, d);
    }
    return rho;
}

/* ---- density ------------------------------------------------------------------
 *
 * rho_i = sum_j m W_poly6(|x_i - x_j|)      (self included; Mueller eq. 3)
 *       + sum_b psi_b W_poly6(|x_i - x_b|)  (boundary particles; Akinci eq. 6)
 * or + rho0 F(phi) per collider with boundary = implicit. */

/* One particle (the brute-force reference, and the fallback of a cell whose
 * buffer could not grow).  Always inlined so that dim and per are
 * compile-time constants inside the OpenMP-outlined loops. */
/* The density kernel without its normalisation: poly6's (h^2 - r^2)^3, or
 * the cubic spline's W / sigma (cub, for dfsph), for r2 < h^2. */
static inline __attribute__((always_inline)) double w_unit(const struct kernel *k, double r2,
                                                            const int cub)
{
    if (cub)
        return kernel_cubic_unit(k, r2);
    double d = k->h2 - r2;
    return d * d * d;
}

static inline double w_norm(const struct kernel *k, const int cub)
{
    return cub ? k->c_cubic : k->c_poly6;
}

static inline __attribute__((always_inline)) double density_one(struct sph *s, int i,
                                                                 const int dim, const int per,
                                                                 const int cub)
{
    struct sph_particles *P = &s->P;
    const struct grid *g = &s->grid;
    const struct sph_boundary *B = &s->B;
    const double h2 = s->kern.h2;
    const double *x = P->x, *y = P->y, *z = P->z;
    const double xi = x[i], yi = y[i], zi = dim == 3 ? z[i] : 0.0;
    const int c = s->brute ? 0 : g->cell_sorted[i];
    double sum = 0, rmin2 = HUGE_VAL;
    int nb = 0;
    const int cap = s->nbcap;
    int *list = nb_list(s, i);
    int run[GRID_MAX_RUNS][2];
    int nr = cell_runs(s, g->cell_start, P->n, c, run);
    for (int r = 0; r < nr; r++)
        for (int j = run[r][0]; j < run[r][1]; j++) {
            double dx, dy, dz;
            SEPARATION(g, per, dim, xi, yi, zi, x[j], y[j], z[j], dx, dy, dz);
            double r2 = dx * dx + dy * dy + dz * dz;
            if (r2 < h2) {
                sum += w_unit(&s->kern, r2, cub);
                if (j != i) {
                    if (nb < cap)
                        list[nb] = j;
                    nb++;
                    rmin2 = r2 < rmin2 ? r2 : rmin2;
                }
            }
        }
    double bsum = 0;
    int bnb = 0;
    if (B->n) {
        int *bl = bnb_list(s, i);
        nr = cell_runs(s, B->cell_start, B->n, c, run);
        for (int r = 0; r < nr; r++)
            for (int j = run[r][0]; j < run[r][1]; j++) {
                double dx, dy, dz;
                SEPARATION(g, per, dim, xi, yi, zi, B->x[j], B->y[j], B->z[j], dx, dy, dz);
                double r2 = dx * dx + dy * dy + dz * dz;
                if (r2 < h2) {
                    bsum += B->psi[j] * w_unit(&s->kern, r2, cub);
                    if (bnb < s->bnbcap)
                        bl[bnb] = j;
                    bnb++;
                }
            }
    }
    double wall = w_norm(&s->kern, cub) * bsum + wall_density(s, xi, yi, zi);
    P->rho[i] = s->prm.mass * w_norm(&s->kern, cub) * sum + wall;
    P->rho_wall[i] = wall;
    P->nnb[i] = nb;
    P->bnb[i] = bnb;
    return rmin2;
}

/* The density of the particles of one cell: the candidates of its 3^d cells
 * are gathered once into a compact buffer (they are the same for every
 * particle of the cell), then each particle scans that buffer in order.
 * The sums run over the same candidates in the same order as density_one,
 * so the two give bitwise the same result. */
struct cand_buf {
    double *x, *y, *z, *r2, *w;
    int *j, *sel;
    int cap;
};

static int cand_reserve(struct cand_buf *b, int need)
{
    if (need <= b->cap)
        return 0;
    int cap = b->cap ? b->cap : 256;
    while (cap < need)
        cap *= 2;
    double **d[] = {&b->x, &b->y, &b->z, &b->r2, &b->w};
    for (size_t k = 0; k < sizeof d / sizeof d[0]; k++) {
        double *p = realloc(*d[k], (size_t)cap * sizeof *p);
        if (!p)
            return -1;
        *d[k] = p;
    }
    int **ip[] = {&b->j, &b->sel};
    for (size_t k = 0; k < sizeof ip / sizeof ip[0]; k++) {
        int *p = realloc(*ip[k], (size_t)cap * sizeof *p);
        if (!p)
            return -1;
        *ip[k] = p;
    }
    b->cap = cap;
    return 0;
}

static void cand_free(struct cand_buf *b)
{
    free(b->x), free(b->y), free(b->z), free(b->r2), free(b->w), free(b->j), free(b->sel);
}

/* Gather the candidates of runs into b (w: the boundary's psi, or NULL). */
static inline __attribute__((always_inline)) int
cand_gather(struct cand_buf *b, int run[GRID_MAX_RUNS][2], int nr, const double *x,
            const double *y, const double *z, const double *w, const int dim)
{
    int m = 0;
    for (int r = 0; r < nr; r++)
        m += run[r][1] - run[r][0];
    if (cand_reserve(b, m))
        return -1;
    m = 0;
    for (int r = 0; r < nr; r++)
        for (int j = run[r][0]; j < run[r][1]; j++, m++) {
            b->x[m] = x[j];
            b->y[m] = y[j];
            b->z[m] = dim == 3 ? z[j] : 0.0;
            if (w)
                b->w[m] = w[j];
            b->j[m] = j;
        }
    return m;
}

/* Squared distances from (xi, yi, zi) to the m candidates of b, then the
 * branch-free selection of those inside the support (about one in eight: a
 * branch there mispredicts often).  Returns the count selected. */
static inline __attribute__((always_inline)) int
cand_select(const struct grid *g, struct cand_buf *b, int m, double xi, double yi, double zi,
            double h2, const int dim, const int per)
{
    const double *bx = b->x, *by = b->y, *bz = b->z;
    double *r2b = b->r2;
    for (int k = 0; k < m; k++) {
        double dx, dy, dz;
        SEPARATION(g, per, dim, xi, yi, zi, bx[k], by[k], bz[k], dx, dy, dz);
        r2b[k] = dx * dx + dy * dy + dz * dz;
    }
    int *sel = b->sel, ns = 0;
    for (int k = 0; k < m; k++) {
        sel[ns] = k;
        ns += r2b[k] < h2;
    }
    return ns;
}

static inline __attribute__((always_inline)) int density_cell(struct sph *s, int c,
                                                              struct cand_buf *fb,
                                                              struct cand_buf *bb, const int dim,
                                                              const int per, const int cub,
                                                              double *rmin2_out)
{
    const struct grid *g = &s->grid;
    const struct sph_boundary *B = &s->B;
    struct sph_particles *P = &s->P;
    int p0 = g->cell_start[c], p1 = g->cell_start[c + 1];
    if (p0 == p1)
        return 0;
    int run[GRID_MAX_RUNS][2];
    int nr = grid_runs(g, g->cell_start, c, run);
    int m = cand_gather(fb, run, nr, P->x, P->y, P->z, NULL, dim);
    if (m < 0)
        return -1;
    int mb = 0;
    if (B->n) {
        nr = grid_runs(g, B->cell_start, c, run);
        mb = cand_gather(bb, run, nr, B->x, B->y, B->z, B->psi, dim);
        if (mb < 0)
            return -1;
    }
    const double h2 = s->kern.h2, c6 = w_norm(&s->kern, cub), f = s->prm.mass * c6;
    const int cap = s->nbcap, bcap = s->bnbcap;
    double rmin2 = *rmin2_out;
    for (int i = p0; i < p1; i++) {
        const double xi = P->x[i], yi = P->y[i], zi = dim == 3 ? P->z[i] : 0.0;
        int *list = nb_list(s, i);
        double sum = 0;
        int nb = 0;
        int ns = cand_select(g, fb, m, xi, yi, zi, h2, dim, per);
        for (int q = 0; q < ns; q++) {
            int k = fb->sel[q];
            double r2 = fb->r2[k];
            sum += w_unit(&s->kern, r2, cub);
            int j = fb->j[k];
            if (j != i) {
                if (nb < cap)
                    list[nb] = j;
                nb++;
                rmin2 = r2 < rmin2 ? r2 : rmin2;
            }
        }
        double bsum = 0;
        int bnb = 0;
        if (mb) {
            int *bl = bnb_list(s, i);
            int nsb = cand_select(g, bb, mb, xi, yi, zi, h2, dim, per);
            for (int q = 0; q < nsb; q++) {
                int k = bb->sel[q];
                bsum += bb->w[k] * w_unit(&s->kern, bb->r2[k], cub);
                if (bnb < bcap)
                    bl[bnb] = bb->j[k];
                bnb++;
            }
        }
        double wall = c6 * bsum + wall_density(s, xi, yi, zi);
        P->rho[i] = f * sum + wall;
        P->rho_wall[i] = wall;
        P->nnb[i] = nb;
        P->bnb[i] = bnb;
    }
    *rmin2_out = rmin2;
    return 0;
}

#define DENSITY_VARIANT(name, DIM, PER, CUB)                                                      \
    SPH_CLONES static int name(struct sph *s, int c, struct cand_buf *fb, struct cand_buf *bb,    \
                               double *rmin2)                                                     \
    {                                                                                             \
        return density_cell(s, c, fb, bb, DIM, PER, CUB, rmin2);                                  \
    }
DENSITY_VARIANT(density_cell2, 2, 0, 0)
DENSITY_VARIANT(density_cell3, 3, 0, 0)
DENSITY_VARIANT(density_cell2p, 2, 1, 0)
DENSITY_VARIANT(density_cell3p, 3, 1, 0)
DENSITY_VARIANT(density_cell2c, 2, 0, 1)
DENSITY_VARIANT(density_cell3c, 3, 0, 1)
DENSITY_VARIANT(density_cell2pc, 2, 1, 1)
DENSITY_VARIANT(density_cell3pc, 3, 1, 1)

static double density_one_any(struct sph *s, int i)
{
    int per = sph_any_periodic(s), cub = s->prm.solver == SPH_DFSPH;
    if (cub)
        return s->prm.dim == 3 ? density_one(s, i, 3, 1, 1) : density_one(s, i, 2, 1, 1);
    if (s->prm.dim == 3)
        return per ? density_one(s, i, 3, 1, 0) : density_one(s, i, 3, 0, 0);
    return per ? density_one(s, i, 2, 1, 0) : density_one(s, i, 2, 0, 0);
}

void sph_density_pass(struct sph *s)
{
    const int n = s->P.n;
    double rmin2 = HUGE_VAL;
    if (s->brute) {
#pragma omp parallel for schedule(static) reduction(min : rmin2)
        for (int i = 0; i < n; i++) {
            double r = density_one_any(s, i);
            rmin2 = r < rmin2 ? r : rmin2;
        }
    } else {
        const int ncells = (int)s->grid.ncells, dim = s->prm.dim, per = sph_any_periodic(s);
        int (*cell)(struct sph *, int, struct cand_buf *, struct cand_buf *, double *);
        if (s->prm.solver == SPH_DFSPH)
            cell = dim == 3 ? (per ? density_cell3pc : density_cell3c)
                            : (per ? density_cell2pc : density_cell2c);
        else
            cell = dim == 3 ? (per ? density_cell3p : density_cell3)
                            : (per ? density_cell2p : density_cell2);
#pragma omp parallel reduction(min : rmin2)
        {
            struct cand_buf fb = {0}, bb = {0};
#pragma omp for schedule(dynamic, 64)
            for (int c = 0; c < ncells; c++) {
                if (cell(s, c, &fb, &bb, &rmin2)) {
                    /* out of memory for the buffers: this cell particle by particle */
                    for (int i = s->grid.cell_start[c]; i < s->grid.cell_start[c + 1]; i++) {
                        double r = density_one_any(s, i);
                        rmin2 = r < rmin2 ? r : rmin2;
                    }
                }
            }
            cand_free(&fb);
            cand_free(&bb);
        }
    }
    double r = sqrt(rmin2);
    s->min_pair_distance = r < s->min_pair_distance ? r : s->min_pair_distance;
}

/* ---- integration, collisions, sinks ----------------------------------------- */

/* With boundary particles the walls' pressure keeps the fluid about a
 * spacing away; the guard acts only on a particle that got through to
 * within a quarter spacing (it would otherwise pin the first layer). */
double sph_guard_distance(const struct sph *s)
{
    return s->walls ? s->prm.radius : SPH_GUARD_FRACTION * s->prm.spacing;
}

void sph_collide(struct sph *s)
{
    struct sph_particles *P = &s->P;
    const int n = P->n;
    const double r = sph_guard_distance(s);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        double x[3] = {P->x[i], P->y[i], P->z[i]}, v[3] = {P->vx[i], P->vy[i], P->vz[i]};
        int hit = 0;
        for (int c = 0; c < s->ncol; c++)
            hit |= collider_resolve(&s->col[c], x, v, r);
        if (hit) {
            P->x[i] = x[0], P->y[i] = x[1], P->z[i] = x[2];
            P->vx[i] = v[0], P->vy[i] = v[1], P->vz[i] = v[2];
        }
    }
}

int sph_in_sink(const struct sph *s, const double x[3])
{
    for (int k = 0; k < s->nsinks; k++) {
        int in = 1;
        for (int d = 0; d < s->prm.dim; d++)
            in &= x[d] >= s->sink_lo[k][d] && x[d] <= s->sink_hi[k][d];
        if (in)
            return k + 1;
    }
    return 0;
}

/* Remove the particles inside a sink (keeping the order of the others) and
 * count their volume m / rho0 as outflow. */
void sph_sinks(struct sph *s)
{
    if (!s->nsinks)
        return;
    struct sph_particles *P = &s->P;
    int w = 0;
    for (int i = 0; i < P->n; i++) {
        double x[3] = {P->x[i], P->y[i], P->z[i]};
        if (sph_in_sink(s, x)) {
            s->removed_sink++;
            s->removed_energy += sph_energy(s, i);
            s->outflow_volume += s->prm.mass / s->prm.rho0;
            continue;
        }
        if (w != i) {
            P->x[w] = P->x[i], P->y[w] = P->y[i], P->z[w] = P->z[i];
            P->vx[w] = P->vx[i], P->vy[w] = P->vy[i], P->vz[w] = P->vz[i];
            P->ax[w] = P->ax[i], P->ay[w] = P->ay[i], P->az[w] = P->az[i];
            P->rho[w] = P->rho[i], P->p[w] = P->p[i], P->nnb[w] = P->nnb[i], P->id[w] = P->id[i];
            P->bnb[w] = P->bnb[i], P->rho_wall[w] = P->rho_wall[i], P->mu[w] = P->mu[i];
            if (s->dfsph.kappa)
                s->dfsph.kappa[w] = s->dfsph.kappa[i], s->dfsph.kappa_v[w] = s->dfsph.kappa_v[i];
        }
        w++;
    }
    P->n = w;
}

double sph_dfsph_dt_max(const struct sph_params *q)
{
    double g = sqrt(q->g[0] * q->g[0] + q->g[1] * q->g[1] + q->g[2] * q->g[2]);
    double t = g > 0 ? SPH_DFSPH_DT_GRAVITY * sqrt(q->spacing / g) : SPH_DFSPH_DT_MAX;
    return fmin(t, SPH_DFSPH_DT_MAX);
}

int sph_columns_build(const struct sph *s, long max_side, struct sph_columns *c)
{
    const struct sph_particles *P = &s->P;
    const struct sph_params *q = &s->prm;
    const int n = P->n, dim = q->dim;
    memset(c, 0, sizeof *c);
    if (!(q->g[1] < 0) || q->g[0] != 0 || q->g[2] != 0 || n == 0 || s->grid.periodic[1])
        return 1;
    double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
    for (int i = 0; i < n; i++) {
        lo[0] = fmin(lo[0], P->x[i]), hi[0] = fmax(hi[0], P->x[i]);
        if (dim == 3)
            lo[1] = fmin(lo[1], P->z[i]), hi[1] = fmax(hi[1], P->z[i]);
    }
    if (dim != 3)
        lo[1] = hi[1] = 0;
    if (!(hi[0] - lo[0] < HUGE_VAL) || !(hi[1] - lo[1] < HUGE_VAL))
        return 1; /* not finite: the stability check says so */
    const double sp = q->spacing;
    for (int a = 0; a < 2; a++) {
        c->lo[a] = lo[a];
        c->w[a] = fmax(sp, (hi[a] - lo[a]) / (double)max_side);
    }
    c->nx = (long)floor((hi[0] - lo[0]) / c->w[0]) + 1;
    c->nz = (long)floor((hi[1] - lo[1]) / c->w[1]) + 1;
    const long nc = c->nx * c->nz;
    c->top = malloc(2 * (size_t)nc * sizeof *c->top);
    if (!c->top)
        return -1;
    c->bottom = c->top + nc;
    for (long k = 0; k < nc; k++)
        c->top[k] = -HUGE_VAL, c->bottom[k] = HUGE_VAL;
    for (int i = 0; i < n; i++) {
        long k = sph_column(c, s, i);
        if (k < 0)
            continue;
        c->top[k] = fmax(c->top[k], P->y[i]);
        c->bottom[k] = fmin(c->bottom[k], P->y[i]);
    }
    return 0;
}

long sph_column(const struct sph_columns *c, const struct sph *s, int i)
{
    double fx = (s->P.x[i] - c->lo[0]) / c->w[0],
           fz = s->prm.dim == 3 ? (s->P.z[i] - c->lo[1]) / c->w[1] : 0.0;
    if (!(fx >= 0 && fx < (double)c->nx && fz >= 0 && fz < (double)c->nz))
        return -1; /* not finite (the stability check reports it) */
    return (long)fz * c->nx + (long)fx;
}

double sph_fluid_depth(const struct sph *s)
{
    struct sph_columns c;
    if (sph_columns_build(s, 1024, &c)) /* no columns, or out of memory: no cap */
        return 0.0;
    double depth = 0;
    for (long k = 0; k < c.nx * c.nz; k++)
        if (c.top[k] >= c.bottom[k])
            depth = fmax(depth, c.top[k] - c.bottom[k] + s->prm.spacing);
    free(c.top);
    return depth;
}

double sph_dfsph_dt_cap(const struct sph *s)
{
    const struct sph_params *q = &s->prm;
    double cap = sph_dfsph_dt_max(q), D = sph_fluid_depth(s);
    double g = sqrt(q->g[0] * q->g[0] + q->g[1] * q->g[1] + q->g[2] * q->g[2]);
    if (D > SPH_DFSPH_DT_DEPTH * q->spacing) /* sqrt(D0 / D) times the cap above D0 */
        cap = fmin(cap, SPH_DFSPH_DT_GRAVITY * sqrt(SPH_DFSPH_DT_DEPTH) * q->spacing / sqrt(g * D));
    return cap;
}

double sph_dt_limits(const struct sph *s, double *cfl_limit, double *force_limit,
                     double *visc_limit)
{
    const struct sph_params *q = &s->prm;
    double h = q->h;
    if (q->solver == SPH_DFSPH) /* incompressible: the particle speed, capped */
        *cfl_limit = s->dfsph.dt_scale *
                     fmin(sph_dfsph_dt_cap(s), s->v_max > 0 ? q->cfl * q->spacing / s->v_max
                                                           : HUGE_VAL);
    else
        *cfl_limit = q->cfl * h / (q->c + s->v_max);
    *force_limit = s->a_max > 0 ? 0.25 * sqrt(h / s->a_max) : HUGE_VAL;
    if (q->sigma > 0) { /* capillary waves as short as a spacing (sph_surface.c) */
        double dx = q->spacing, sig = q->sigma;
        *force_limit = fmin(*force_limit, 0.25 * sqrt(q->rho0 * dx * dx * dx / (2 * M_PI * sig)));
    }
    /* the viscosity the force pass applies (implicit: none) */
    double mu = s->visc.implicit ? 0.0 : s->mu_max * s->visc_lattice;
    *visc_limit = mu > 0 ? 0.125 * h * h * q->rho0 / mu : HUGE_VAL;
    if (q->solver == SPH_DFSPH && s->av_rate > 0)
        *visc_limit = fmin(*visc_limit, 1.0 / s->av_rate);
    return fmin(*cfl_limit, fmin(*force_limit, *visc_limit));
}

int sph_update_density(struct sph *s)
{
    if (sph_neighbours_build(s))
        return -1;
    sph_density_pass(s);
    sph_pressure_pass(s);
    return 0;
}

/* First particle (lowest id) that is non-finite or faster than the bound. */
int sph_check_stability(struct sph *s, double dt, char *err, size_t cap)
{
    struct sph_particles *P = &s->P;
    double vmax2 = 0, bound2 = s->prm.max_speed * s->prm.max_speed;
    int bad = -1, bad_id = 0;
    const char *what = NULL;
    double val = 0;
    const double rho_bound = 2.0 * s->prm.rho0; /* 100% compression: not a liquid */
    for (int i = 0; i < P->n; i++) {
        double v2 = P->vx[i] * P->vx[i] + P->vy[i] * P->vy[i] + P->vz[i] * P->vz[i];
        int fin = isfinite(P->x[i]) && isfinite(P->y[i]) && isfinite(P->z[i]) && isfinite(v2);
        if (!fin || v2 > bound2 || P->rho[i] > rho_bound) {
            if (bad < 0 || P->id[i] < bad_id) {
                bad = i;
                bad_id = P->id[i];
                what = !fin ? "a non-finite position or velocity" : v2 > bound2 ? "speed"
                                                                              : "density";
                val = what[0] == 'd' ? P->rho[i] : sqrt(v2);
            }
            continue;
        }
        if (v2 > vmax2)
            vmax2 = v2;
    }
    s->v_max = sqrt(vmax2);
    if (bad < 0)
        return 0;
    double cl, fl, vl;
    sph_dt_limits(s, &cl, &fl, &vl);
    char hint[256];
    double cfl_plain = s->prm.cfl * s->prm.h / (s->prm.c + 0); /* at rest */
    if (!isnan(s->prm.dt_fixed) && s->prm.dt_fixed > fmin(cfl_plain, vl))
        snprintf(hint, sizeof hint,
                 "the fixed dt = %g s exceeds the %s limit %.3g s: use a smaller fluid.dt or "
                 "dt = auto",
                 s->prm.dt_fixed, s->prm.dt_fixed > cfl_plain ? "CFL" : "viscous",
                 s->prm.dt_fixed > cfl_plain ? cfl_plain : vl);
    else
        snprintf(hint, sizeof hint,
                 "dt = %.3g s (limits: CFL %.3g, force %.3g, viscous %.3g s): try a smaller "
                 "fluid.cfl, more viscosity or artificial_viscosity",
                 dt, cl, fl, vl);
    if (what[0] == 'd')
        snprintf(err, cap,
                 "unstable at t = %.6g s, step %ld: particle %d has density %.4g kg/m^3, twice "
                 "the rest density or more; %s",
                 s->t, s->steps, bad_id, val, hint);
    else if (what[0] == 's')
        snprintf(err, cap,
                 "unstable at t = %.6g s, step %ld: particle %d has speed %.3g m/s, above the "
                 "bound %.3g m/s (fluid.max_speed); %s",
                 s->t, s->steps, bad_id, val, s->prm.max_speed, hint);
    else
        snprintf(err, cap, "unstable at t = %.6g s, step %ld: particle %d has %s; %s", s->t,
                 s->steps, bad_id, what, hint);
    return -1;
}

int sph_step(struct sph *s, double dt, char *err, size_t cap)
{
    return s->prm.solver == SPH_DFSPH ? sph_dfsph_step(s, dt, err, cap)
                                      : sph_mueller_step(s, dt, err, cap);
}

int sph_advance(struct sph *s, double t_end, char *err, size_t cap)
{
    while (s->t < t_end) {
        if (s->should_stop && s->should_stop())
            return SPH_STOPPED;
        double dt;
        if (!isnan(s->prm.dt_fixed)) {
            dt = s->prm.dt_fixed;
        } else {
            double cl, fl, vl;
            dt = sph_dt_limits(s, &cl, &fl, &vl);
        }
        /* Land exactly on t_end in equal steps: the n = ceil(left / dt)
         * steps left share the time evenly (recomputed each step, as dt
         * follows the flow).  A short last step instead (a third of dt, as
         * before) made the divergence-free solver remove its residual
         * compression over a third of the time, at nine times the pressure:
         * every frame and every sample then landed on a pressure spike
         * (measured on hydrostatic_3d_dfsph: the bottom pressure read 38% high
         * at the samples, 4% averaged over the steps). */
        double left = t_end - s->t;
        if (dt >= left * (1 - 1e-9)) {
            dt = left;
        } else {
            double steps = ceil(left / dt * (1 - 1e-9));
            dt = left / steps;
        }
        if (!(dt > 0)) {
            snprintf(err, cap, "time step collapsed to %g s at t = %g s", dt, s->t);
            return -1;
        }
        int last = dt == left;
        int rc = sph_step(s, dt, err, cap);
        if (rc)
            return rc;
        if (last)
            s->t = t_end; /* no round-off sliver left over */
    }
    return 0;
}

/* Particle i's potential energy -m g . (x - v dt / 2): at x - v dt / 2
 * symplectic Euler's positions are in step with its velocities (a falling
 * particle's x + v dt leads the exact fall by g dt t / 2, so its energy
 * would seem to leak at a rate proportional to dt); there a fall keeps its
 * energy exactly. */
static inline double potential(const struct sph *s, int i)
{
    const struct sph_particles *P = &s->P;
    const double *g = s->prm.g, hd = 0.5 * s->dt_last;
    return -s->prm.mass * (g[0] * (P->x[i] - hd * P->vx[i]) + g[1] * (P->y[i] - hd * P->vy[i]) +
                           g[2] * (P->z[i] - hd * P->vz[i]));
}

double sph_energy(const struct sph *s, int i)
{
    const struct sph_particles *P = &s->P;
    const double v2 = P->vx[i] * P->vx[i] + P->vy[i] * P->vy[i] + P->vz[i] * P->vz[i];
    return 0.5 * s->prm.mass * v2 + potential(s, i);
}

double sph_compression(const struct sph *s, double *max)
{
    const struct sph_particles *P = &s->P;
    const double rho0 = s->prm.rho0;
    double sum = 0, top = 0;
    for (int i = 0; i < P->n; i++) {
        double c = fmax(P->rho[i] - rho0, 0.0) / rho0;
        top = fmax(top, c);
        sum += c;
    }
    if (max)
        *max = top;
    return P->n ? sum / P->n : 0;
}

void sph_stats(const struct sph *s, const double *probe_lo, const double *probe_hi,
               struct sph_stats *st)
{
    const struct sph_particles *P = &s->P;
    memset(st, 0, sizeof *st);
    st->particles = P->n;
    st->front_x = -HUGE_VAL;
    double m = s->prm.mass, rho0 = s->prm.rho0;
    double full = 0.9 * s->lattice_neighbours, err_sum = 0, v2max = 0;
    const double *g = s->prm.g;
    int pe_defined = 1;
    for (int d = 0; d < 3; d++)
        pe_defined &= !(s->prm.periodic[d] && g[d] != 0);
    long nfull = 0, nb = 0, nbb = 0, nspray = 0;
    int dim = s->prm.dim;
    /* level: equivalent flat-surface height from the particle volume in the
     * probe column, narrowed by 1.5 h from its side walls. */
    double area = 1, lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    long in_probe = 0;
    if (probe_lo) {
        for (int d = 0; d < dim; d++) {
            lo[d] = probe_lo[d];
            hi[d] = probe_hi[d];
            if (d != 1) {
                lo[d] += 1.5 * s->prm.h;
                hi[d] -= 1.5 * s->prm.h;
                area *= fmax(hi[d] - lo[d], 1e-12);
            }
        }
    }
    for (int i = 0; i < P->n; i++) {
        double v2 = P->vx[i] * P->vx[i] + P->vy[i] * P->vy[i] + P->vz[i] * P->vz[i];
        st->kinetic_energy += 0.5 * m * v2;
        st->potential_energy += potential(s, i);
        st->momentum[0] += m * P->vx[i];
        st->momentum[1] += m * P->vy[i];
        st->momentum[2] += m * P->vz[i];
        v2max = fmax(v2max, v2);
        /* the front: the largest x of the liquid, not of the spray ahead
         * of it (particles with less than half a lattice's support) */
        double sup = sph_support(s, i);
        if (sup >= 0.5 * s->lattice_neighbours || s->steps == 0) /* (no neighbours yet) */
            st->front_x = fmax(st->front_x, P->x[i]);
        else
            nspray++;
        nb += P->nnb[i];
        nbb += P->bnb[i];
        /* full support: its fluid neighbours plus the share of the kernel
         * the walls cover (rho_wall / rho0 of a lattice's neighbours), so
         * that particles at walls, corners and edges count too */
        if (sup >= full) {
            double e = fabs(P->rho[i] - rho0) / rho0;
            st->density_error_max = fmax(st->density_error_max, e);
            err_sum += e;
            nfull++;
        }
        if (probe_lo) {
            double x[3] = {P->x[i], P->y[i], P->z[i]};
            int in = 1;
            for (int d = 0; d < dim; d++)
                in &= x[d] >= lo[d] && x[d] <= hi[d];
            in_probe += in;
        }
    }
    st->v_max = sqrt(v2max);
    if (!pe_defined)
        st->potential_energy = NAN;
    st->density_error_mean = nfull ? err_sum / nfull : 0;
    st->compression_mean = sph_compression(s, &st->compression_max);
    st->mean_neighbours = P->n ? (double)nb / P->n : 0;
    st->spray_fraction = P->n ? (double)nspray / P->n : 0;
    st->mean_boundary_neighbours = P->n ? (double)nbb / P->n : 0;
    if (P->n == 0 || st->front_x == -HUGE_VAL)
        st->front_x = NAN;
    st->level = probe_lo ? lo[1] + in_probe * (m / rho0) / area : NAN;
    st->min_pair_distance = s->min_pair_distance;
}

int sph_filter(struct sph *s, int first,
               int (*keep)(const struct sph *, const double x[3], const void *), const void *ctx)
{
    return compact(s, first, keep, ctx) - first;
}


/* ---- checkpoint -------------------------------------------------------------- */

/* What evolves: time and counters, the colliders (a tank's orifice opens),
 * every particle array a step reads before writing it (positions,
 * velocities, and the last pass's fields the dt limits and the statistics
 * read), in the current (grid-sorted) order.  The boundary particles are a
 * function of the colliders and are rebuilt; the grid and the neighbour
 * lists are rebuilt by the next step. */
int sph_save(const struct sph *s, struct ckpt *c)
{
    const struct sph_particles *P = &s->P;
    CKPT_PUT(c, s->t);
    CKPT_PUT(c, s->steps);
    CKPT_PUT(c, s->dt_last);
    CKPT_PUT(c, s->v_max);
    CKPT_PUT(c, s->a_max);
    CKPT_PUT(c, s->removed_domain);
    CKPT_PUT(c, s->removed_sink);
    CKPT_PUT(c, s->outflow_volume);
    CKPT_PUT(c, s->removed_energy);
    CKPT_PUT(c, s->min_pair_distance);
    CKPT_PUT(c, s->phase_seconds);
    CKPT_PUT(c, s->prm.max_speed);
    CKPT_PUT(c, s->ncol);
    ckpt_put(c, s->col, sizeof s->col[0] * (size_t)s->ncol);
    CKPT_PUT(c, P->n);
    size_t n = (size_t)P->n;
    const double *d[] = {P->x, P->y, P->z, P->vx, P->vy, P->vz, P->ax, P->ay, P->az,
                         P->rho, P->p, P->rho_wall, P->mu};
    for (size_t a = 0; a < sizeof d / sizeof d[0]; a++)
        ckpt_put(c, d[a], n * sizeof(double));
    const int *iv[] = {P->nnb, P->bnb, P->id};
    for (size_t a = 0; a < sizeof iv / sizeof iv[0]; a++)
        ckpt_put(c, iv[a], n * sizeof(int));
    for (int k = 0; k < 3 && s->prm.xsph > 0; k++)
        ckpt_put(c, s->xs[k], n * sizeof(double));
    if (s->prm.solver == SPH_DFSPH) { /* the warm start and the solves' last figures */
        const struct sph_dfsph *df = &s->dfsph;
        int have = df->kappa != NULL;
        CKPT_PUT(c, have);
        CKPT_PUT(c, df->density_iterations);
        CKPT_PUT(c, df->divergence_iterations);
        CKPT_PUT(c, df->density_error);
        CKPT_PUT(c, df->divergence_error);
        CKPT_PUT(c, df->unconverged_steps);
        CKPT_PUT(c, df->dt_scale);
        CKPT_PUT(c, df->prediction_gap);
        if (have) {
            ckpt_put(c, df->kappa, n * sizeof(double));
            ckpt_put(c, df->kappa_v, n * sizeof(double));
        }
    }
    return c->bad ? -1 : 0;
}

int sph_load(struct sph *s, struct ckpt *c)
{
    struct sph_particles *P = &s->P;
    CKPT_GET(c, s->t);
    CKPT_GET(c, s->steps);
    CKPT_GET(c, s->dt_last);
    CKPT_GET(c, s->v_max);
    CKPT_GET(c, s->a_max);
    CKPT_GET(c, s->removed_domain);
    CKPT_GET(c, s->removed_sink);
    CKPT_GET(c, s->outflow_volume);
    CKPT_GET(c, s->removed_energy);
    CKPT_GET(c, s->min_pair_distance);
    CKPT_GET(c, s->phase_seconds);
    CKPT_GET(c, s->prm.max_speed);
    int ncol = -1;
    CKPT_GET(c, ncol);
    if (c->bad || ncol != s->ncol)
        return -1; /* not this scene's colliders */
    ckpt_get(c, s->col, sizeof s->col[0] * (size_t)ncol);
    int n = -1;
    CKPT_GET(c, n);
    if (c->bad || n < 0 || n > SPH_MAX_PARTICLES || particles_reserve(s, n))
        return -1;
    P->n = n;
    double *d[] = {P->x, P->y, P->z, P->vx, P->vy, P->vz, P->ax, P->ay, P->az,
                   P->rho, P->p, P->rho_wall, P->mu};
    for (size_t a = 0; a < sizeof d / sizeof d[0]; a++)
        ckpt_get(c, d[a], (size_t)n * sizeof(double));
    int *iv[] = {P->nnb, P->bnb, P->id};
    for (size_t a = 0; a < sizeof iv / sizeof iv[0]; a++)
        ckpt_get(c, iv[a], (size_t)n * sizeof(int));
    for (int k = 0; k < 3 && s->prm.xsph > 0; k++)
        ckpt_get(c, s->xs[k], (size_t)n * sizeof(double));
    if (s->prm.solver == SPH_DFSPH) {
        struct sph_dfsph *df = &s->dfsph;
        int have = 0;
        CKPT_GET(c, have);
        CKPT_GET(c, df->density_iterations);
        CKPT_GET(c, df->divergence_iterations);
        CKPT_GET(c, df->density_error);
        CKPT_GET(c, df->divergence_error);
        CKPT_GET(c, df->unconverged_steps);
        CKPT_GET(c, df->dt_scale);
        CKPT_GET(c, df->prediction_gap);
        if (!c->bad && have) {
            if (sph_dfsph_reserve(df, P->cap))
                return -1;
            ckpt_get(c, df->kappa, (size_t)n * sizeof(double));
            ckpt_get(c, df->kappa_v, (size_t)n * sizeof(double));
        }
    }
    s->boundary_dirty = 1;
    return c->bad ? -1 : 0;
}
