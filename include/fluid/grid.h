/*
 * grid.h - the fixed uniform cell grid for neighbour search.
 *
 * The grid covers the simulation domain with cubic cells of side >= h (the
 * kernel support), so all neighbours of a particle lie in the 3^d cells
 * around its own.  It is rebuilt every step by a counting sort: cell_start
 * has ncells + 1 entries and the particles of cell c are order[cell_start[c]
 * .. cell_start[c+1]-1] (no per-cell allocation).  The grid owns only
 * indices; the particle arrays belong to struct sph_particles.
 *
 * Cells are numbered x fastest, so the three cells (cx-1..cx+1, cy, cz) are
 * consecutive: once the particles are stored in cell order the neighbours of
 * a particle are 3^(d-1) contiguous runs of memory.
 */
#ifndef FLUID_GRID_H
#define FLUID_GRID_H

#include <stddef.h>

struct grid {
    int dim;
    double min[3]; /* m, lower corner of the domain */
    double cell;   /* m, cell side */
    int n[3];      /* cells per axis (1 for unused axes) */
    size_t ncells;
    int *cell_start; /* ncells + 1 */
    int *cell_of;    /* per particle: its cell, or -1 outside the domain */
    int *order;      /* particle indices sorted by cell */
    int *count;      /* scratch: ncells */
    size_t cap;      /* particles the per-particle arrays hold */
};

/* Set up a grid over [min, max] with cell side >= h. -1 when it would need
 * more than 2^31 cells or memory fails. */
int grid_init(struct grid *g, int dim, const double min[3], const double max[3], double h);
void grid_free(struct grid *g);

/* Cell of a position, or -1 outside the domain. */
int grid_cell_of(const struct grid *g, double x, double y, double z);

/* Counting sort of n particles (coordinates in x, y, z; z ignored in 2D).
 * Fills cell_of, cell_start and order; particles outside the domain get
 * cell_of = -1 and come last in order.  Returns the number inside, or -1 on
 * allocation failure. */
int grid_build(struct grid *g, const double *x, const double *y, const double *z, int n);

/* Reference: all j != i with |x_i - x_j| < h, by the grid (3^d cells) or by
 * brute force over every particle.  Output sorted ascending; returns the
 * count (at most cap written). */
int grid_neighbours(const struct grid *g, const double *x, const double *y, const double *z,
                    int n, int i, double h, int *out, int cap);
int grid_neighbours_brute(int dim, const double *x, const double *y, const double *z, int n,
                          int i, double h, int *out, int cap);

#endif
