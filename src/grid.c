/*
 * grid.c - counting-sort cell grid and reference neighbour queries.
 */
#include "fluid/grid.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/util.h"

int grid_init(struct grid *g, int dim, const double min[3], const double max[3], double h,
              const int *periodic)
{
    memset(g, 0, sizeof *g);
    g->dim = dim;
    double total = 1;
    for (int d = 0; d < 3; d++) {
        g->min[d] = min[d];
        g->cell[d] = h;
        g->half[d] = HUGE_VAL;
        if (d < dim && periodic && periodic[d]) {
            double L = max[d] - min[d], n = floor(L / h);
            if (!(n >= 3))
                return -2;
            if (n > 1e9)
                return -1;
            g->n[d] = (int)n;
            g->cell[d] = L / n;
            g->periodic[d] = 1;
            g->period[d] = L;
            g->half[d] = 0.5 * L;
        } else if (d < dim) {
            /* floor + 1: a particle exactly on the upper face is inside */
            double n = floor((max[d] - min[d]) / h) + 1;
            if (!(n >= 1))
                n = 1;
            if (n > 1e9)
                return -1;
            g->n[d] = (int)n;
        } else {
            g->n[d] = 1;
        }
        g->inv[d] = 1.0 / g->cell[d];
        total *= g->n[d];
    }
    if (total > (double)INT_MAX - 1)
        return -1;
    g->ncells = (size_t)total;
    g->cell_start = fluid_alloc(g->ncells + 1, sizeof(int), "grid cells");
    g->count = fluid_alloc(g->ncells, sizeof(int), "grid cells");
    if (!g->cell_start || !g->count) {
        grid_free(g);
        return -1;
    }
    return 0;
}

void grid_free(struct grid *g)
{
    free(g->cell_start);
    free(g->count);
    free(g->cell_of);
    free(g->order);
    free(g->cell_sorted);
    memset(g, 0, sizeof *g);
}

int grid_cell_of(const struct grid *g, double x, double y, double z)
{
    double p[3] = {x, y, z};
    int c[3] = {0, 0, 0};
    for (int d = 0; d < g->dim; d++) {
        double f = grid_coord(g, d, p[d]);
        if (!(f >= 0) || f >= g->n[d]) /* also NaN */
            return -1;
        c[d] = (int)f;
    }
    return c[0] + g->n[0] * (c[1] + g->n[1] * c[2]);
}

void grid_cell_coords(const struct grid *g, int c, int xyz[3])
{
    xyz[0] = c % g->n[0];
    xyz[1] = (c / g->n[0]) % g->n[1];
    xyz[2] = c / (g->n[0] * g->n[1]);
}

void grid_wrap_position(const struct grid *g, double *x, double *y, double *z)
{
    double *p[3] = {x, y, z};
    for (int d = 0; d < g->dim; d++) {
        if (!g->periodic[d] || !isfinite(*p[d]))
            continue;
        double L = g->period[d], lo = g->min[d];
        double v = *p[d] - L * floor((*p[d] - lo) / L);
        /* round-off can land exactly on the upper face: that is the lower one */
        if (!(grid_coord(g, d, v) < g->n[d]))
            v = lo;
        if (grid_coord(g, d, v) < 0)
            v = lo;
        *p[d] = v;
    }
}

/* The cell range [c - 1, c + 1] along axis d as one or two intervals. */
static int axis_ranges(const struct grid *g, int d, int c, int lo[2], int hi[2])
{
    int n = g->n[d];
    if (d >= g->dim) {
        lo[0] = hi[0] = 0;
        return 1;
    }
    int a = c - 1, b = c + 1;
    if (!g->periodic[d]) {
        lo[0] = a < 0 ? 0 : a;
        hi[0] = b >= n ? n - 1 : b;
        return 1;
    }
    if (a < 0) {
        lo[0] = a + n, hi[0] = n - 1, lo[1] = 0, hi[1] = b;
        return 2;
    }
    if (b >= n) {
        lo[0] = a, hi[0] = n - 1, lo[1] = 0, hi[1] = b - n;
        return 2;
    }
    lo[0] = a, hi[0] = b;
    return 1;
}

int grid_runs(const struct grid *g, const int *cell_start, int c, int run[GRID_MAX_RUNS][2])
{
    int xyz[3];
    grid_cell_coords(g, c, xyz);
    int xl[2], xh[2], yl[2], yh[2], zl[2], zh[2];
    int nx = axis_ranges(g, 0, xyz[0], xl, xh);
    int ny = axis_ranges(g, 1, xyz[1], yl, yh);
    int nz = axis_ranges(g, 2, xyz[2], zl, zh);
    int nr = 0;
    for (int iz = 0; iz < nz; iz++)
        for (int Z = zl[iz]; Z <= zh[iz]; Z++)
            for (int iy = 0; iy < ny; iy++)
                for (int Y = yl[iy]; Y <= yh[iy]; Y++) {
                    int base = g->n[0] * (Y + g->n[1] * Z);
                    for (int ix = 0; ix < nx; ix++) {
                        int r0 = cell_start[base + xl[ix]], r1 = cell_start[base + xh[ix] + 1];
                        if (r1 > r0) {
                            run[nr][0] = r0;
                            run[nr][1] = r1;
                            nr++;
                        }
                    }
                }
    return nr;
}

int grid_build(struct grid *g, const double *x, const double *y, const double *z, int n)
{
    if ((size_t)n > g->cap) {
        size_t cap = (size_t)n + (size_t)n / 4 + 16;
        int *co = realloc(g->cell_of, cap * sizeof *co);
        if (!co)
            return -1;
        g->cell_of = co;
        int *ord = realloc(g->order, cap * sizeof *ord);
        if (!ord)
            return -1;
        g->order = ord;
        int *cs = realloc(g->cell_sorted, cap * sizeof *cs);
        if (!cs)
            return -1;
        g->cell_sorted = cs;
        g->cap = cap;
    }
    int inside = 0;
#pragma omp parallel for schedule(static) reduction(+ : inside)
    for (int i = 0; i < n; i++) {
        int c = grid_cell_of(g, x[i], y[i], g->dim == 3 ? z[i] : 0.0);
        g->cell_of[i] = c;
        inside += c >= 0;
    }
    /* Counting sort: histogram, exclusive prefix sum, stable scatter. */
    memset(g->count, 0, g->ncells * sizeof *g->count);
    for (int i = 0; i < n; i++)
        if (g->cell_of[i] >= 0)
            g->count[g->cell_of[i]]++;
    int acc = 0;
    for (size_t c = 0; c < g->ncells; c++) {
        g->cell_start[c] = acc;
        acc += g->count[c];
        g->count[c] = g->cell_start[c];
    }
    g->cell_start[g->ncells] = acc;
    int out = acc;
    for (int i = 0; i < n; i++) {
        int c = g->cell_of[i];
        if (c >= 0) {
            g->cell_sorted[g->count[c]] = c;
            g->order[g->count[c]++] = i;
        } else {
            g->order[out++] = i;
        }
    }
    return inside;
}

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

int grid_neighbours(const struct grid *g, const double *x, const double *y, const double *z,
                    int n, int i, double h, int *out, int cap)
{
    (void)n;
    int c = g->cell_of[i];
    if (c < 0)
        return 0;
    int cnt = 0;
    double h2 = h * h;
    int run[GRID_MAX_RUNS][2];
    int nr = grid_runs(g, g->cell_start, c, run);
    for (int r = 0; r < nr; r++)
        for (int k = run[r][0]; k < run[r][1]; k++) {
            int j = g->order[k];
            if (j == i)
                continue;
            double ddx = grid_wrap(g, 0, x[i] - x[j]), ddy = grid_wrap(g, 1, y[i] - y[j]);
            double ddz = g->dim == 3 ? grid_wrap(g, 2, z[i] - z[j]) : 0.0;
            if (ddx * ddx + ddy * ddy + ddz * ddz < h2) {
                if (cnt < cap)
                    out[cnt] = j;
                cnt++;
            }
        }
    qsort(out, (size_t)(cnt < cap ? cnt : cap), sizeof *out, cmp_int);
    return cnt;
}

static double nearest_image(double dx, const double *period, int d)
{
    if (!period || !(period[d] > 0))
        return dx;
    return dx - period[d] * nearbyint(dx / period[d]);
}

int grid_neighbours_brute(int dim, const double *period, const double *x, const double *y,
                          const double *z, int n, int i, double h, int *out, int cap)
{
    int cnt = 0;
    double h2 = h * h;
    for (int j = 0; j < n; j++) {
        if (j == i)
            continue;
        double dx = nearest_image(x[i] - x[j], period, 0);
        double dy = nearest_image(y[i] - y[j], period, 1);
        double dz = dim == 3 ? nearest_image(z[i] - z[j], period, 2) : 0.0;
        if (dx * dx + dy * dy + dz * dz < h2) {
            if (cnt < cap)
                out[cnt] = j;
            cnt++;
        }
    }
    return cnt;
}
