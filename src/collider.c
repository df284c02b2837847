/*
 * collider.c - signed distance functions and the contact response.
 *
 * Distances combine with max/min (intersection/union) of exact SDFs; the
 * result is exact away from edges and a lower bound near them, which is all
 * a contact test needs.
 */
#include "fluid/collider.h"

#include <math.h>
#include <string.h>


/* Exact SDF of the box [lo, hi] (negative inside). */
static double sdf_box(const double lo[3], const double hi[3], const double x[3], int dim)
{
    double out = 0, in = -HUGE_VAL;
    for (int d = 0; d < dim; d++) {
        double q = fabs(x[d] - 0.5 * (lo[d] + hi[d])) - 0.5 * (hi[d] - lo[d]);
        if (q > 0)
            out += q * q;
        in = fmax(in, q);
    }
    return sqrt(out) + fmin(in, 0.0);
}

/* SDF of the solid walls of a tank (negative inside the walls). */
static double sdf_tank_walls(const struct collider *c, const double x[3])
{
    int dim = c->dim;
    double olo[3], ohi[3], ilo[3], ihi[3];
    for (int d = 0; d < 3; d++) {
        olo[d] = c->lo[d] - c->wall;
        ohi[d] = c->hi[d] + c->wall;
        ilo[d] = c->lo[d];
        ihi[d] = c->hi[d];
    }
    ohi[1] = c->hi[1];                                   /* walls end at the rim */
    ihi[1] = c->hi[1] + 2 * c->wall + (c->hi[1] - c->lo[1]); /* open top */
    double s = fmax(sdf_box(olo, ohi, x, dim), -sdf_box(ilo, ihi, x, dim));
    if (c->open) {
        /* The hole: a cylinder (2D: slot) across the wall, along its axis. */
        int a = c->orifice_axis;
        double wall_pos = c->orifice_side > 0 ? c->hi[a] : c->lo[a];
        double along = fabs(x[a] - (wall_pos + 0.5 * c->orifice_side * c->wall)) - c->wall;
        double rad;
        if (dim == 2) {
            rad = fabs(x[1] - c->orifice_y) - c->orifice_r;
        } else {
            int b = a == 0 ? 2 : 0; /* the other horizontal axis */
            double mid = 0.5 * (c->lo[b] + c->hi[b]);
            double dy = x[1] - c->orifice_y, db = x[b] - mid;
            rad = sqrt(dy * dy + db * db) - c->orifice_r;
        }
        double q0 = fmax(along, 0.0), q1 = fmax(rad, 0.0);
        double hole = sqrt(q0 * q0 + q1 * q1) + fmin(fmax(along, rad), 0.0);
        s = fmax(s, -hole);
    }
    return s;
}

double collider_phi(const struct collider *c, const double x[3])
{
    int dim = c->dim;
    switch (c->shape) {
    case SHAPE_PLANE: {
        double s = -c->d;
        for (int d = 0; d < dim; d++)
            s += c->n[d] * x[d];
        return s;
    }
    case SHAPE_SPHERE: {
        double r = 0;
        for (int d = 0; d < dim; d++)
            r += (x[d] - c->c[d]) * (x[d] - c->c[d]);
        r = sqrt(r) - c->radius;
        return c->inside ? -r : r;
    }
    case SHAPE_BOX: {
        double s = sdf_box(c->lo, c->hi, x, dim);
        return c->inside ? -s : s;
    }
    case SHAPE_CYLINDER: {
        double rad;
        if (dim == 2)
            rad = fabs(x[0] - c->c[0]) - c->radius;
        else
            rad = sqrt((x[0] - c->c[0]) * (x[0] - c->c[0]) + (x[2] - c->c[2]) * (x[2] - c->c[2])) -
                  c->radius;
        double ax = fabs(x[1] - (c->c[1] + 0.5 * c->height)) - 0.5 * c->height;
        double q0 = fmax(rad, 0.0), q1 = fmax(ax, 0.0);
        double s = sqrt(q0 * q0 + q1 * q1) + fmin(fmax(rad, ax), 0.0);
        return c->inside ? -s : s;
    }
    case SHAPE_TANK:
        return sdf_tank_walls(c, x);
    }
    return HUGE_VAL;
}

void collider_normal(const struct collider *c, const double x[3], double eps, double n[3])
{
    double l = 0;
    if (c->shape == SHAPE_PLANE) {
        memcpy(n, c->n, 3 * sizeof *n);
        return;
    }
    for (int d = 0; d < 3; d++) {
        n[d] = 0;
        if (d >= c->dim)
            continue;
        double p[3] = {x[0], x[1], x[2]}, m[3] = {x[0], x[1], x[2]};
        p[d] += eps;
        m[d] -= eps;
        n[d] = collider_phi(c, p) - collider_phi(c, m);
        l += n[d] * n[d];
    }
    l = sqrt(l);
    if (l > 0)
        for (int d = 0; d < 3; d++)
            n[d] /= l;
}

int collider_resolve(const struct collider *c, double x[3], double v[3], double r)
{
    double phi = collider_phi(c, x);
    if (!(phi < r))
        return 0;
    double n[3];
    collider_normal(c, x, 1e-3 * r, n);
    if (n[0] == 0 && n[1] == 0 && n[2] == 0)
        return 0;
    /* Back onto the offset surface phi = r (one Newton step along the normal). */
    for (int d = 0; d < c->dim; d++)
        x[d] += (r - phi) * n[d];
    collider_respond(c, n, c->friction, v);
    return 1;
}

int collider_respond(const struct collider *c, const double n[3], double friction, double v[3])
{
    double vn = 0;
    for (int d = 0; d < c->dim; d++)
        vn += v[d] * n[d];
    if (!(vn < 0))
        return 0;
    /* v = vn n + vt:  vn' = -e vn,  vt' = (1 - friction) vt */
    for (int d = 0; d < c->dim; d++) {
        double vt = v[d] - vn * n[d];
        v[d] = (1.0 - friction) * vt - c->e * vn * n[d];
    }
    return 1;
}

int collider_bounds(const struct collider *c, double lo[3], double hi[3])
{
    switch (c->shape) {
    case SHAPE_PLANE:
        return 0;
    case SHAPE_SPHERE:
        for (int d = 0; d < 3; d++) {
            lo[d] = c->c[d] - c->radius;
            hi[d] = c->c[d] + c->radius;
        }
        return 1;
    case SHAPE_CYLINDER:
        for (int d = 0; d < 3; d++) {
            lo[d] = c->c[d] - c->radius;
            hi[d] = c->c[d] + c->radius;
        }
        lo[1] = c->c[1];
        hi[1] = c->c[1] + c->height;
        if (c->dim == 2)
            lo[2] = hi[2] = 0;
        return 1;
    case SHAPE_BOX:
    case SHAPE_TANK:
        for (int d = 0; d < 3; d++) {
            double w = c->shape == SHAPE_TANK ? c->wall : 0;
            lo[d] = c->lo[d] - w;
            hi[d] = c->hi[d] + w;
        }
        return 1;
    }
    return 0;
}
