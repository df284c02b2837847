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
 * a particle are 3^(d-1) contiguous runs of memory (two more where a
 * periodic x axis wraps).
 *
 * One cell formula: grid_coord() is the only place a coordinate becomes a
 * cell index.  grid_build bins with it and the solver's passes use the cell
 * index the build stored (cell_sorted), never a recomputation, so a particle
 * on a cell face is in exactly one cell for every reader.
 *
 * Periodic axes: the domain [min, max) wraps.  Such an axis has n = floor(L
 * / h) >= 3 cells of side L / n (>= h), so the cells -1, 0, +1 around any
 * cell are three distinct cells and a pair is never seen twice; distances
 * along it take the nearest image (grid_wrap).
 */
#ifndef FLUID_GRID_H
#define FLUID_GRID_H

#include <stddef.h>

struct grid {
    int dim;
    double min[3];    /* m, lower corner of the domain */
    double cell[3];   /* m, cell side per axis (>= h; L / n on periodic axes) */
    double inv[3];    /* 1 / cell */
    int n[3];         /* cells per axis (1 for unused axes) */
    int periodic[3];  /* the axis wraps */
    double period[3]; /* m, L along periodic axes, else 0 */
    double half[3];   /* m, L / 2 along periodic axes, else +inf (see grid_wrap) */
    size_t ncells;
    int *cell_start; /* ncells + 1 */
    int *cell_of;    /* per particle: its cell, or -1 outside the domain */
    int *order;      /* particle indices sorted by cell */
    int *cell_sorted; /* cell of the k-th particle in cell order (the first `inside`) */
    int *count;      /* scratch: ncells */
    size_t cap;      /* particles the per-particle arrays hold */
};

/* Set up a grid over [min, max] with cell side >= h; periodic (may be NULL)
 * flags the axes that wrap.  -1 when it would need more than 2^31 cells or
 * memory fails; -2 when a periodic axis is shorter than 3 h. */
int grid_init(struct grid *g, int dim, const double min[3], const double max[3], double h,
              const int *periodic);
void grid_free(struct grid *g);

/* The cell coordinate along axis d as a real number (floor of it is the
 * cell): the one formula every reader uses. */
static inline double grid_coord(const struct grid *g, int d, double x)
{
    return (x - g->min[d]) * g->inv[d];
}

/* The nearest image of a separation dx along axis d: unchanged on an axis
 * that does not wrap (half = +inf), branch-free so that it vectorises. */
static inline double grid_wrap(const struct grid *g, int d, double dx)
{
    double L = g->period[d], hl = g->half[d];
    return dx > hl ? dx - L : (dx < -hl ? dx + L : dx);
}

/* Cell of a position, or -1 outside the domain. */
int grid_cell_of(const struct grid *g, double x, double y, double z);

/* Cell coordinates of cell c. */
void grid_cell_coords(const struct grid *g, int c, int xyz[3]);

/* Put a position back into [min, max) along the periodic axes. */
void grid_wrap_position(const struct grid *g, double *x, double *y, double *z);

/* The particles of the 3^d cells around cell c as at most GRID_MAX_RUNS runs
 * [run[r][0], run[r][1]) of a cell-ordered array whose cell c holds entries
 * cell_start[c] .. cell_start[c+1]-1 (the fluid's or the boundary's). */
#define GRID_MAX_RUNS 18
int grid_runs(const struct grid *g, const int *cell_start, int c, int run[GRID_MAX_RUNS][2]);

/* Counting sort of n particles (coordinates in x, y, z; z ignored in 2D).
 * Fills cell_of, cell_start and order; particles outside the domain get
 * cell_of = -1 and come last in order.  Returns the number inside, or -1 on
 * allocation failure. */
int grid_build(struct grid *g, const double *x, const double *y, const double *z, int n);

/* Reference: all j != i with |x_i - x_j| < h (nearest image on periodic
 * axes), by the grid (3^d cells) or by brute force over every particle; the
 * brute-force one takes the periods (m, 0 = not periodic; NULL = none).
 * Output sorted ascending; returns the count (at most cap written). */
int grid_neighbours(const struct grid *g, const double *x, const double *y, const double *z,
                    int n, int i, double h, int *out, int cap);
int grid_neighbours_brute(int dim, const double *period, const double *x, const double *y,
                          const double *z, int n, int i, double h, int *out, int cap);

#endif
