/*
 * grid.c - counting-sort cell grid and reference neighbour queries.
 */
#include "fluid/grid.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/util.h"

int grid_init(struct grid *g, int dim, const double min[3], const double max[3], double h)
{
    memset(g, 0, sizeof *g);
    g->dim = dim;
    g->cell = h;
    double total = 1;
    for (int d = 0; d < 3; d++) {
        g->min[d] = min[d];
        if (d < dim) {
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
    memset(g, 0, sizeof *g);
}

int grid_cell_of(const struct grid *g, double x, double y, double z)
{
    double p[3] = {x, y, z};
    int c[3] = {0, 0, 0};
    for (int d = 0; d < g->dim; d++) {
        double f = (p[d] - g->min[d]) / g->cell;
        if (!(f >= 0) || f >= g->n[d]) /* also NaN */
            return -1;
        c[d] = (int)f;
    }
    return c[0] + g->n[0] * (c[1] + g->n[1] * c[2]);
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
        if (c >= 0)
            g->order[g->count[c]++] = i;
        else
            g->order[out++] = i;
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
    int cx = c % g->n[0], cy = (c / g->n[0]) % g->n[1], cz = c / (g->n[0] * g->n[1]);
    int dz0 = g->dim == 3 ? -1 : 0, dz1 = g->dim == 3 ? 1 : 0;
    int cnt = 0;
    double h2 = h * h;
    for (int dz = dz0; dz <= dz1; dz++)
        for (int dy = -1; dy <= 1; dy++)
            for (int dx = -1; dx <= 1; dx++) {
                int X = cx + dx, Y = cy + dy, Z = cz + dz;
                if (X < 0 || Y < 0 || Z < 0 || X >= g->n[0] || Y >= g->n[1] || Z >= g->n[2])
                    continue;
                int cc = X + g->n[0] * (Y + g->n[1] * Z);
                for (int k = g->cell_start[cc]; k < g->cell_start[cc + 1]; k++) {
                    int j = g->order[k];
                    if (j == i)
                        continue;
                    double ddx = x[i] - x[j], ddy = y[i] - y[j];
                    double ddz = g->dim == 3 ? z[i] - z[j] : 0.0;
                    if (ddx * ddx + ddy * ddy + ddz * ddz < h2) {
                        if (cnt < cap)
                            out[cnt] = j;
                        cnt++;
                    }
                }
            }
    qsort(out, (size_t)(cnt < cap ? cnt : cap), sizeof *out, cmp_int);
    return cnt;
}

int grid_neighbours_brute(int dim, const double *x, const double *y, const double *z, int n,
                          int i, double h, int *out, int cap)
{
    int cnt = 0;
    double h2 = h * h;
    for (int j = 0; j < n; j++) {
        if (j == i)
            continue;
        double dx = x[i] - x[j], dy = y[i] - y[j], dz = dim == 3 ? z[i] - z[j] : 0.0;
        if (dx * dx + dy * dy + dz * dz < h2) {
            if (cnt < cap)
                out[cnt] = j;
            cnt++;
        }
    }
    return cnt;
}
