/*
 * sph_internal.h - what the solver files (sph.c: the shared state, grid,
 * neighbours, boundary terms and Mueller's model; sph_dfsph.c: DFSPH) share
 * and nobody else sees.
 */
#ifndef FLUID_SPH_INTERNAL_H
#define FLUID_SPH_INTERNAL_H

#include <stddef.h>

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

/* The steps' shared phases (sph.c). */
int sph_neighbours_build(struct sph *s); /* grid, reorder, tanks, boundary; -1 on OOM */
void sph_density_pass(struct sph *s);    /* rho, neighbour lists, rho_wall */
void sph_force_pass(struct sph *s);      /* a from rho, p (and 1/rho in spare) */
void sph_collide(struct sph *s);
void sph_sinks(struct sph *s);
int sph_check_stability(struct sph *s, double dt, char *err, size_t cap);

/* DFSPH's step (sph_dfsph.c). */
int sph_dfsph_step(struct sph *s, double dt, char *err, size_t cap);
void sph_dfsph_free(struct sph_dfsph *d);
int sph_dfsph_reserve(struct sph_dfsph *d, int n); /* room for n particles; -1 on OOM */

#endif
