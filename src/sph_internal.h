/*
 * sph_internal.h - what the solver files (sph.c: the shared state, grid,
 * neighbours, density and boundary terms; sph_mueller.c: Mueller's model;
 * sph_dfsph.c: DFSPH) share and nobody else sees.
 */
#ifndef FLUID_SPH_INTERNAL_H
#define FLUID_SPH_INTERNAL_H

#include <math.h>
#include <stddef.h>
#include <stdlib.h>

#include "fluid/sph.h"

/* The neighbour lists of particle i (nbcap / bnbcap slots; nnb[i] / bnb[i]
 * entries when they fit). */
static inline int *nb_list(const struct sph *s, int i)
{
    return s->nbl + (size_t)i * (size_t)s->nbcap;
}

static inline int *bnb_list(const struct sph *s, int i)
{
    return s->bnl + (size_t)i * (size_t)s->bnbcap;
}

static inline int sph_any_periodic(const struct sph *s)
{
    return s->grid.periodic[0] || s->grid.periodic[1] || s->grid.periodic[2];
}

/* The candidates of the particles of cell c: the 3^d cells around it as runs
 * of the cell-ordered arrays (fluid: grid.cell_start; boundary:
 * B.cell_start).  Brute force: one run of everything. */
static inline int cell_runs(const struct sph *s, const int *cell_start, int nall, int c,
                            int run[GRID_MAX_RUNS][2])
{
    if (s->brute) {
        run[0][0] = 0;
        run[0][1] = nall;
        return 1;
    }
    return grid_runs(&s->grid, cell_start, c, run);
}

/* A pass, compiled twice: for AVX2 (the distance loop runs 4 doubles
 * wide) and for the baseline x86-64; the loader picks the one the CPU has
 * (GCC function multiversioning).  Same arithmetic, same order: the results
 * are bitwise the same either way. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SPH_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define SPH_CLONES
#endif

/* The separation of two particles along the used axes, nearest image on
 * periodic axes (per is a compile-time constant in the specialised passes). */
#define SEPARATION(g, per, dim, xi, yi, zi, xj, yj, zj, dx, dy, dz)                               \
    do {                                                                                          \
        dx = (xi) - (xj);                                                                         \
        dy = (yi) - (yj);                                                                         \
        dz = (dim) == 3 ? (zi) - (zj) : 0.0;                                                      \
        if (per) {                                                                                \
            dx = grid_wrap(g, 0, dx);                                                             \
            dy = grid_wrap(g, 1, dy);                                                             \
            if ((dim) == 3)                                                                       \
                dz = grid_wrap(g, 2, dz);                                                         \
        }                                                                                         \
    } while (0)

/* The fluid and boundary neighbours of i as index runs (the lists of the
 * density pass, or its cells again when a list overflowed). */
struct nbrs {
    int run[GRID_MAX_RUNS][2], nr;
    const int *list; /* NULL: runs are indices */
};

static inline void fluid_nbrs(const struct sph *s, int i, struct nbrs *b)
{
    if (s->P.nnb[i] <= s->nbcap) {
        b->list = nb_list(s, i);
        b->run[0][0] = 0, b->run[0][1] = s->P.nnb[i], b->nr = 1;
    } else {
        b->list = NULL;
        b->nr = cell_runs(s, s->grid.cell_start, s->P.n, s->brute ? 0 : s->grid.cell_sorted[i],
                          b->run);
    }
}

static inline void boundary_nbrs(const struct sph *s, int i, struct nbrs *b)
{
    if (!s->B.n) {
        b->nr = 0;
        b->list = NULL;
    } else if (s->P.bnb[i] <= s->bnbcap) {
        b->list = bnb_list(s, i);
        b->run[0][0] = 0, b->run[0][1] = s->P.bnb[i], b->nr = 1;
    } else {
        b->list = NULL;
        b->nr = cell_runs(s, s->B.cell_start, s->B.n, s->brute ? 0 : s->grid.cell_sorted[i],
                          b->run);
    }
}

#define FOR_NBRS(b, jj, j)                                                                        \
    for (int rr_ = 0; rr_ < (b).nr; rr_++)                                                        \
        for (int jj = (b).run[rr_][0], j = 0; jj < (b).run[rr_][1]; jj++)                         \
            if ((j = (b).list ? (b).list[jj] : jj), 1)

/* No slip at a wall (collider friction f_b > 0): the wall's velocity is
 * extrapolated antisymmetrically, v_b = -(d_b / d_i) v_i, so v_i - v_b =
 * beta v_i with beta = 1 + d_b / d_i capped at 1.5 (Morris, Fox and Zhu,
 * JCP 136, 1997, sec. 3.3).  phi_i caches particle i's distance to each
 * collider (NAN: not yet asked). */
static inline double wall_slip_beta(const struct sph *s, int b, double phi_i[SPH_MAX_COLLIDERS],
                                    double xi, double yi, double zi)
{
    int c = s->B.collider[b];
    if (isnan(phi_i[c]))
        phi_i[c] = collider_phi(&s->col[c], (const double[3]){xi, yi, zi});
    double h = s->kern.h, di = phi_i[c] > 1e-3 * h ? phi_i[c] : 1e-3 * h;
    double beta = 1.0 + s->B.depth[b] / di;
    return beta < 1.5 ? beta : 1.5;
}

/* The inverse of a symmetric 3x3 matrix m = (xx, yy, zz, xy, xz, yz) into o
 * (the same layout); returns the determinant (o is not finite if it is 0). */
static inline double sym3_inverse(const double *m, double *o)
{
    double a = m[0], b = m[1], c = m[2], d = m[3], e = m[4], f = m[5];
    double c00 = b * c - f * f, c01 = e * f - d * c, c02 = d * f - b * e;
    double det = a * c00 + d * c01 + e * c02;
    o[0] = c00 / det;
    o[1] = (a * c - e * e) / det;
    o[2] = (a * b - d * d) / det;
    o[3] = c01 / det;
    o[4] = c02 / det;
    o[5] = (d * e - a * f) / det;
    return det;
}

/* Room for the step's pair lists in CSR form (dfsph's solves, the implicit
 * viscosity): off[i] .. off[i + 1] for the density pass's nnb[i] neighbours
 * of particle i, nj and `width` floats per pair grown to fit (pcap pairs).
 * -1 on OOM. */
static inline int pairs_reserve(const struct sph *s, size_t *off, int **nj, float **val,
                                int width, size_t *pcap)
{
    const int n = s->P.n;
    size_t total = 0;
    for (int i = 0; i < n; i++) {
        off[i] = total;
        total += (size_t)s->P.nnb[i];
    }
    off[n] = total;
    if (total <= *pcap)
        return 0;
    size_t cap = total + total / 4 + 1024;
    int *a = realloc(*nj, cap * sizeof *a);
    if (!a)
        return -1;
    *nj = a;
    float *b = realloc(*val, (size_t)width * cap * sizeof *b);
    if (!b)
        return -1;
    *val = b;
    *pcap = cap;
    return 0;
}

/* The fluid in columns along gravity, when gravity points along -y and y
 * does not wrap: cells a spacing wide along x (and z), wider where the
 * fluid spreads over more than max_side spacings, each with its highest
 * and lowest particle (the DFSPH step's hydrostatic start and its
 * deep-fluid cap, sph_fluid_depth).  0 ok (free top); 1 no columns (other
 * gravity, no particles, positions not finite); -1 out of memory. */
struct sph_columns {
    double lo[2], w[2]; /* x and z: the first column's corner, the widths */
    long nx, nz;
    double *top, *bottom; /* per column; -HUGE_VAL / HUGE_VAL when empty */
};
int sph_columns_build(const struct sph *s, long max_side, struct sph_columns *c);
long sph_column(const struct sph_columns *c, const struct sph *s, int i); /* -1: none */

/* The collision guard's distance from a wall (sph_collide). */
double sph_guard_distance(const struct sph *s);

/* The steps' shared phases (sph.c). */
int sph_neighbours_build(struct sph *s); /* grid, reorder, tanks, boundary; -1 on OOM */
void sph_density_pass(struct sph *s);    /* rho, neighbour lists, rho_wall */
void sph_collide(struct sph *s);
void sph_sinks(struct sph *s);
int sph_check_stability(struct sph *s, double dt, char *err, size_t cap);

/* Mueller's model (sph_mueller.c): its step; the equation of state (p from
 * rho; with dfsph only 1/rho in spare); the force pass, a from rho, p and
 * 1/rho in spare (DFSPH's non-pressure pass too, with pressure_forces = 0). */
int sph_mueller_step(struct sph *s, double dt, char *err, size_t cap);
void sph_pressure_pass(struct sph *s);
void sph_force_pass(struct sph *s);

/* DFSPH's step (sph_dfsph.c). */
int sph_dfsph_step(struct sph *s, double dt, char *err, size_t cap);
void sph_dfsph_free(struct sph_dfsph *d);
int sph_dfsph_reserve(struct sph_dfsph *d, int n); /* room for n particles; -1 on OOM */

/* Surface tension (sph_surface.c): adds sigma kappa n / rho to a; returns
 * the largest |a| after it.  Needs sph_surface_reserve for the particles. */
double sph_surface_tension(struct sph *s);
int sph_surface_reserve(struct sph_surface *t, int n); /* -1 on OOM */
void sph_surface_free(struct sph_surface *t);

/* Implicit viscosity (sph_viscosity.c). */
void sph_visc_setup(struct sph *s);      /* the lattice factor; explicit or implicit */
int sph_visc_solve(struct sph *s, double dt); /* v* -> v; -1 on OOM */
void sph_visc_free(struct sph_visc *v);

#endif
