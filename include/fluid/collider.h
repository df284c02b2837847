/*
 * collider.h - implicit-function colliders and the collision response.
 *
 * Each collider is a function phi(x): the signed distance to its surface,
 * positive on the fluid side, whose gradient is the surface normal pointing
 * into the fluid.  Shapes: plane, sphere (solid ball or hollow container),
 * box (solid or container), cylinder (vertical axis, capped; solid or
 * container) and tank: a box container with walls of a given thickness, an
 * open top, and a circular orifice (a slot in 2D) through one side wall.
 * The particles that pass the orifice leave the tank; outside it, the tank's
 * walls are solid obstacles.
 *
 * Response (Mueller et al. 2003, sec. 2.4 of the seed): a particle closer to
 * the surface than its radius is moved back onto the offset surface along the
 * normal, the inward normal velocity is reflected with the restitution e
 * (v_n' = -e v_n) and the tangential velocity is damped by `friction`.
 */
#ifndef FLUID_COLLIDER_H
#define FLUID_COLLIDER_H

enum collider_shape { SHAPE_PLANE, SHAPE_SPHERE, SHAPE_BOX, SHAPE_CYLINDER, SHAPE_TANK };

struct collider {
    int shape; /* enum collider_shape */
    int inside;
    int dim;
    double lo[3], hi[3]; /* box, tank (the cavity) */
    double c[3];         /* sphere centre; cylinder base centre */
    double radius, height;
    double n[3];         /* plane: unit normal */
    double d;            /* plane: n . x of its points */
    double e, friction;
    double adhesion; /* surface tension: 0 the wall is like empty space, 1 like liquid */
    /* tank */
    double wall, orifice_r, orifice_y; /* m; orifice_y absolute height */
    int orifice_axis, orifice_side;    /* axis 0 (x) or 2 (z); side -1 or +1 */
    int open;                          /* orifice open (else a closed wall) */
};

/* Signed distance, positive on the fluid side. */
double collider_phi(const struct collider *c, const double x[3]);

/* Unit normal (gradient of phi, central differences of step eps). */
void collider_normal(const struct collider *c, const double x[3], double eps, double n[3]);

/* Resolve a contact for a particle of radius r at x with velocity v (both
 * changed in place). Returns 1 if it was in contact. */
int collider_resolve(const struct collider *c, double x[3], double v[3], double r);

/* The collision response on a velocity v moving into the wall of outward
 * normal n (v . n < 0): vn' = -e vn, vt' = (1 - friction) vt (friction: the
 * collider's own, or 0 where another term carries the wall's friction);
 * otherwise v stays.  Returns 1 if v changed. */
int collider_respond(const struct collider *c, const double n[3], double friction, double v[3]);

/* Axis-aligned bounds of the finite shapes (plane: returns 0). */
int collider_bounds(const struct collider *c, double lo[3], double hi[3]);

#endif
