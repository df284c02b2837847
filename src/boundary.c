/*
 * boundary.c - sampling the colliders with boundary particles and their
 * Akinci volumes (see boundary.h).
 *
 * Layers.  One layer of boundary particles on the surface (Akinci's
 * setting) over-counts the missing kernel volume with a support of two or
 * three spacings: the fluid's own rows end half a spacing from the wall but
 * a single layer of psi_b = rho0 / sum W stands for a whole half-space, so
 * a fluid particle at s/2 sees ~0.8 rho0 from the wall instead of the ~0.2
 * rho0 the missing rows would give, and the fluid stands 1.3-1.7 spacings
 * off every wall (measured: a 2D column with h = 3 s settled with its first
 * row at 1.7 s), which closes a ten-particle orifice.  So the solid is
 * sampled to the depth of the kernel support in layers one spacing apart,
 * the first half a spacing below the surface: the boundary continues the
 * fluid's lattice (whose particles sit half a spacing from the faces of
 * their blocks) and the surface lies midway between the last fluid row and
 * the first boundary row.  The volumes keep Akinci's definition, V_b = 1 /
 * sum_k W(x_b - x_k), with the sum taken over the boundary particles and
 * over virtual ones that continue the sampling the same depth into the
 * fluid side (then dropped): a boundary particle then sees a full
 * neighbourhood, its V_b is the lattice volume on a flat face, and where
 * the sampling is denser (a curved wall, two colliders meeting) V_b shrinks
 * so that the walls' density stays right.
 *
 * Sampling.  Walls that are flat and axis-aligned (boxes, tanks, axis-aligned
 * planes) take the lattice points themselves: the lattice is aligned with
 * the collider (a box's or tank's corner plus half a step, with the step
 * adjusted so that each side is a whole number of steps; an axis-aligned
 * plane's point plus half a step) so corners and edges come out as pieces of
 * the same lattice, exact by construction.  Curved walls (spheres,
 * cylinders) and oblique planes take the lattice points of each layer's band
 * projected onto the layer's offset surface phi = -(k + 1/2) s along the
 * normal, thinned so that no two lie closer than BOUNDARY_MIN_DIST spacings.
 * Along periodic axes the lattice spans the period in whole steps, so the
 * sampling is seamless across the wrap.
 */
#include "fluid/boundary.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/scene.h"
#include "fluid/util.h"

/* Closest allowed distance of two boundary particles, in spacings. */
#define BOUNDARY_MIN_DIST 0.55

struct pts {
    double *p; /* xyz triples */
    int *col;
    int n, cap;
};

static int pts_add(struct pts *s, const double x[3], int col)
{
    if (s->n == s->cap) {
        int cap = s->cap ? 2 * s->cap : 4096;
        double *p = realloc(s->p, (size_t)cap * 3 * sizeof *p);
        if (!p)
            return -1;
        s->p = p;
        int *c = realloc(s->col, (size_t)cap * sizeof *c);
        if (!c)
            return -1;
        s->col = c;
        s->cap = cap;
    }
    memcpy(s->p + 3 * (size_t)s->n, x, 3 * sizeof *x);
    s->col[s->n++] = col;
    return 0;
}

/* The grid's domain: [lo, hi] along each used axis. */
static void grid_box(const struct grid *g, double lo[3], double hi[3])
{
    for (int d = 0; d < 3; d++) {
        lo[d] = g->min[d];
        hi[d] = d < g->dim ? g->min[d] + g->n[d] * g->cell[d] : g->min[d];
    }
}

/* Lattice of one collider: anchor, step and index range per axis. */
static void lattice_of(const struct collider *c, const struct grid *g, double spacing,
                       double anchor[3], double step[3], long i0[3], long i1[3])
{
    double glo[3], ghi[3], blo[3], bhi[3];
    grid_box(g, glo, ghi);
    int finite = collider_bounds(c, blo, bhi);
    for (int d = 0; d < 3; d++) {
        anchor[d] = 0;
        step[d] = spacing;
        i0[d] = i1[d] = 0;
        if (d >= g->dim)
            continue;
        double lo = glo[d], hi = ghi[d];
        if (finite) {
            lo = fmax(lo, blo[d] - spacing);
            hi = fmin(hi, bhi[d] + spacing);
        }
        if (g->periodic[d]) {
            double L = g->period[d];
            long m = lround(L / spacing);
            step[d] = L / (double)(m > 0 ? m : 1);
            anchor[d] = g->min[d] + 0.5 * step[d];
            i0[d] = 0;
            i1[d] = (m > 0 ? m : 1) - 1;
            continue;
        }
        switch (c->shape) {
        case SHAPE_BOX:
        case SHAPE_TANK: {
            double L = c->hi[d] - c->lo[d];
            long m = lround(L / spacing);
            step[d] = L / (double)(m > 0 ? m : 1);
            anchor[d] = c->lo[d] + 0.5 * step[d];
            break;
        }
        case SHAPE_SPHERE:
        case SHAPE_CYLINDER:
            anchor[d] = c->c[d];
            break;
        case SHAPE_PLANE:
        default:
            /* the plane midway between two lattice planes along its normal */
            anchor[d] = fabs(c->n[d]) == 1.0 ? c->d * c->n[d] + 0.5 * spacing
                                             : g->min[d] + 0.5 * spacing;
            break;
        }
        i0[d] = (long)ceil((lo - anchor[d]) / step[d] - 1e-9);
        i1[d] = (long)floor((hi - anchor[d]) / step[d] + 1e-9);
    }
}

/* The walls whose lattice points are used as they are (see the top). */
static int is_lattice_aligned(const struct collider *c)
{
    if (c->shape == SHAPE_BOX || c->shape == SHAPE_TANK)
        return 1;
    if (c->shape == SHAPE_PLANE)
        for (int d = 0; d < c->dim; d++)
            if (fabs(c->n[d]) == 1.0)
                return 1;
    return 0;
}

/* Project x onto phi = target; 0 when it converged. */
static int project(const struct collider *c, double x[3], double target, double spacing)
{
    for (int it = 0; it < 6; it++) {
        double phi = collider_phi(c, x) - target;
        if (fabs(phi) < 1e-9 * spacing)
            return 0;
        double n[3];
        collider_normal(c, x, 1e-4 * spacing, n);
        if (n[0] == 0 && n[1] == 0 && n[2] == 0)
            return -1;
        for (int d = 0; d < c->dim; d++)
            x[d] -= phi * n[d];
    }
    return fabs(collider_phi(c, x) - target) < 1e-3 * spacing ? 0 : -1;
}

/* The lattice points of one collider from D on the fluid side to 2 D deep (projected onto the offset surfaces of the layers where the wall is
 * curved). */
static int sample_collider(const struct collider *c, int ci, const struct grid *g,
                           double spacing, double D, struct pts *out)
{
    double anchor[3], step[3], glo[3], ghi[3];
    long i0[3], i1[3];
    lattice_of(c, g, spacing, anchor, step, i0, i1);
    for (int d = 0; d < g->dim; d++) {
        /* the band reaches D beyond the collider's bounds */
        long extra = (long)ceil(D / step[d]) + 1;
        if (!g->periodic[d] && c->shape != SHAPE_PLANE) {
            i0[d] -= extra;
            i1[d] += extra;
        }
    }
    grid_box(g, glo, ghi);
    int aligned = is_lattice_aligned(c);
    for (long k = i0[2]; k <= i1[2]; k++)
        for (long j = i0[1]; j <= i1[1]; j++)
            for (long i = i0[0]; i <= i1[0]; i++) {
                double x[3] = {anchor[0] + (double)i * step[0], anchor[1] + (double)j * step[1],
                               g->dim == 3 ? anchor[2] + (double)k * step[2] : 0.0};
                int in = 1;
                for (int d = 0; d < g->dim; d++)
                    in &= g->periodic[d] || (x[d] >= glo[d] && x[d] <= ghi[d]);
                if (!in)
                    continue;
                double phi = collider_phi(c, x);
                if (!(phi < D && phi > -(D + D)))
                    continue;
                if (!aligned && project(c, x, (floor(phi / spacing) + 0.5) * spacing, spacing))
                    continue;
                grid_wrap_position(g, &x[0], &x[1], &x[2]);
                if (pts_add(out, x, ci))
                    return -1;
            }
    return 0;
}

/* ---- thinning: greedy, in sampling order, over a hashed cell grid ------- */

struct hash {
    int64_t *key;
    int *head;
    size_t mask;
};

static int64_t cell_key(long a, long b, long c)
{
    return ((int64_t)(a & 0x1FFFFF) << 42) | ((int64_t)(b & 0x1FFFFF) << 21) |
           (int64_t)(c & 0x1FFFFF);
}

/* The slot of key: where it is, or the empty slot where it goes. */
static size_t hash_slot(const struct hash *h, int64_t key)
{
    size_t s = (size_t)((uint64_t)key * 0x9E3779B97F4A7C15ull >> 20) & h->mask;
    while (h->head[s] >= 0 && h->key[s] != key)
        s = (s + 1) & h->mask;
    return s;
}

static int thin(struct pts *p, int dim, double dmin)
{
    if (p->n == 0)
        return 0;
    size_t size = 1;
    while (size < 2 * (size_t)p->n)
        size <<= 1;
    struct hash h = {fluid_alloc(size, sizeof(int64_t), "boundary hash"),
                     fluid_alloc(size, sizeof(int), "boundary hash"), size - 1};
    int *next = fluid_alloc((size_t)p->n, sizeof(int), "boundary hash");
    if (!h.key || !h.head || !next) {
        free(h.key), free(h.head), free(next);
        return -1;
    }
    for (size_t s = 0; s < size; s++)
        h.head[s] = -1;
    double inv = 1.0 / dmin, d2 = dmin * dmin;
    int w = 0;
    for (int i = 0; i < p->n; i++) {
        const double *x = p->p + 3 * (size_t)i;
        long c[3] = {(long)floor(x[0] * inv), (long)floor(x[1] * inv),
                     dim == 3 ? (long)floor(x[2] * inv) : 0};
        int close = 0;
        for (int dz = (dim == 3 ? -1 : 0); dz <= (dim == 3 ? 1 : 0) && !close; dz++)
            for (int dy = -1; dy <= 1 && !close; dy++)
                for (int dx = -1; dx <= 1 && !close; dx++) {
                    size_t s = hash_slot(&h, cell_key(c[0] + dx, c[1] + dy, c[2] + dz));
                    for (int q = h.head[s]; q >= 0 && !close; q = next[q]) {
                        const double *y = p->p + 3 * (size_t)q;
                        double r2 = 0;
                        for (int d = 0; d < dim; d++)
                            r2 += (x[d] - y[d]) * (x[d] - y[d]);
                        close = r2 < d2;
                    }
                }
        if (close)
            continue;
        /* keep: move to slot w and insert */
        if (w != i) {
            memmove(p->p + 3 * (size_t)w, x, 3 * sizeof *x);
            p->col[w] = p->col[i];
        }
        int64_t key = cell_key(c[0], c[1], c[2]);
        size_t s = hash_slot(&h, key);
        h.key[s] = key;
        next[w] = h.head[s];
        h.head[s] = w;
        w++;
    }
    p->n = w;
    free(h.key), free(h.head), free(next);
    return 0;
}

/* ---- the set ------------------------------------------------------------ */

void boundary_free(struct sph_boundary *b)
{
    if (!b)
        return;
    free(b->x), free(b->y), free(b->z), free(b->psi), free(b->depth), free(b->friction);
    free(b->collider);
    free(b->cell_start);
    memset(b, 0, sizeof *b);
}

int boundary_build(struct sph_boundary *b, const struct collider *col, int ncol,
                   const struct grid *g, const struct kernel *k, double spacing, double rho0,
                   int cubic)
{
    boundary_free(b);
    struct pts p = {NULL, NULL, 0, 0};
    int rc = -1;
    int *cell = NULL, *fill = NULL, *real = NULL;
    double *depth = NULL;
    /* Real particles to the depth D of the support below the surface;
     * virtual ones a support beyond them on both sides (the fluid side and
     * deeper in the solid), so that every real one has a full neighbourhood. */
    double D = k->h;
    for (int c = 0; c < ncol; c++)
        if (sample_collider(&col[c], c, g, spacing, D, &p))
            goto done;
    if (thin(&p, g->dim, BOUNDARY_MIN_DIST * spacing))
        goto done;
    /* real (inside some solid: it stays) or virtual (in the fluid: only for
     * the volumes); the depth below the nearest surface of its collider */
    real = fluid_alloc((size_t)(p.n > 0 ? p.n : 1), sizeof(int), "boundary");
    depth = fluid_alloc((size_t)(p.n > 0 ? p.n : 1), sizeof(double), "boundary");
    if (!real || !depth)
        goto done;
    for (int i = 0; i < p.n; i++) {
        const double *x = p.p + 3 * (size_t)i;
        double phimin = HUGE_VAL;
        int cmin = p.col[i];
        for (int c = 0; c < ncol; c++) {
            double f = collider_phi(&col[c], x);
            if (f < phimin)
                phimin = f, cmin = c;
        }
        real[i] = phimin < 0 && phimin > -D;
        depth[i] = -phimin;
        p.col[i] = cmin;
    }
    /* counting sort by the fluid grid's cells; points outside are dropped */
    size_t nc = g->ncells;
    b->cell_start = fluid_alloc(nc + 1, sizeof(int), "boundary cells");
    fill = fluid_alloc(nc + 1, sizeof(int), "boundary cells");
    cell = fluid_alloc((size_t)(p.n > 0 ? p.n : 1), sizeof(int), "boundary cells");
    if (!b->cell_start || !fill || !cell)
        goto done;
    int n = 0;
    for (int i = 0; i < p.n; i++) {
        const double *x = p.p + 3 * (size_t)i;
        cell[i] = grid_cell_of(g, x[0], x[1], x[2]);
        if (cell[i] >= 0) {
            fill[cell[i]]++;
            n++;
        }
    }
    int acc = 0;
    for (size_t c = 0; c < nc; c++) {
        int m = fill[c];
        b->cell_start[c] = acc;
        fill[c] = acc;
        acc += m;
    }
    b->cell_start[nc] = acc;
    /* every point (real and virtual) in cell order */
    size_t cap = (size_t)(n > 0 ? n : 1);
    b->x = fluid_alloc(cap, sizeof(double), "boundary particles");
    b->y = fluid_alloc(cap, sizeof(double), "boundary particles");
    b->z = fluid_alloc(cap, sizeof(double), "boundary particles");
    b->psi = fluid_alloc(cap, sizeof(double), "boundary particles");
    b->depth = fluid_alloc(cap, sizeof(double), "boundary particles");
    b->friction = fluid_alloc(cap, sizeof(double), "boundary particles");
    b->collider = fluid_alloc(cap, sizeof(int), "boundary particles");
    int *keep = fluid_alloc(cap, sizeof(int), "boundary particles");
    if (!b->x || !b->y || !b->z || !b->psi || !b->depth || !b->friction || !b->collider ||
        !keep) {
        free(keep);
        goto done;
    }
    for (int i = 0; i < p.n; i++) {
        if (cell[i] < 0)
            continue;
        int q = fill[cell[i]]++;
        const double *x = p.p + 3 * (size_t)i;
        b->x[q] = x[0];
        b->y[q] = x[1];
        b->z[q] = x[2];
        b->collider[q] = p.col[i];
        b->friction[q] = col[p.col[i]].friction;
        b->depth[q] = depth[i];
        keep[q] = real[i];
    }
    /* V_b = 1 / sum_k W(x_b - x_k) over the boundary and virtual particles
     * (Akinci sec. 3.1; see the top for the virtual ones) */
    const int dim = g->dim;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++) {
        if (!keep[i])
            continue;
        int c = grid_cell_of(g, b->x[i], b->y[i], b->z[i]);
        int run[GRID_MAX_RUNS][2];
        int nr = grid_runs(g, b->cell_start, c, run);
        double sum = 0;
        for (int r = 0; r < nr; r++)
            for (int j = run[r][0]; j < run[r][1]; j++) {
                double dx = grid_wrap(g, 0, b->x[i] - b->x[j]);
                double dy = grid_wrap(g, 1, b->y[i] - b->y[j]);
                double dz = dim == 3 ? grid_wrap(g, 2, b->z[i] - b->z[j]) : 0.0;
                double r2 = dx * dx + dy * dy + dz * dz;
                sum += cubic ? kernel_cubic(k, r2) : kernel_poly6(k, r2);
            }
        b->psi[i] = rho0 / sum; /* sum >= W(0) > 0: the particle itself */
    }
    /* drop the virtual ones, keeping the cell order */
    int w = 0;
    for (size_t c = 0; c < nc; c++) {
        int s0 = b->cell_start[c], s1 = b->cell_start[c + 1];
        b->cell_start[c] = w;
        for (int i = s0; i < s1; i++) {
            if (!keep[i])
                continue;
            b->x[w] = b->x[i], b->y[w] = b->y[i], b->z[w] = b->z[i];
            b->psi[w] = b->psi[i], b->depth[w] = b->depth[i];
            b->friction[w] = b->friction[i], b->collider[w] = b->collider[i];
            w++;
        }
    }
    b->cell_start[nc] = w;
    b->n = w;
    free(keep);
    rc = 0;
done:
    free(p.p), free(p.col), free(cell), free(fill), free(real), free(depth);
    if (rc)
        boundary_free(b);
    return rc;
}
