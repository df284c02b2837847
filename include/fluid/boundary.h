/*
 * boundary.h - static boundary particles on the colliders' surfaces, after
 * N. Akinci, M. Ihmsen, G. Akinci, B. Solenthaler, M. Teschner, "Versatile
 * rigid-fluid coupling for incompressible SPH", ACM TOG 31(4) (SIGGRAPH 2012).
 *
 * Every collider's solid (where its implicit function is negative) inside
 * the domain is sampled to the depth of the kernel support with particles at
 * the fluid spacing, the first layer half a spacing below the surface (why
 * more than Akinci's single layer: boundary.c).  Each boundary particle b
 * gets the volume of Akinci's sec. 3.1,
 *     V_b = 1 / sum_k W(x_b - x_k)        (k: boundary particles, b included)
 * and its "mass" psi_b = rho0 V_b, so that a fluid particle sees
 *     rho_i = sum_j m W_ij + sum_b psi_b W_ib
 * (the boundary's contribution to the density, Akinci eq. 6) whatever the
 * local sampling density: where two walls meet, at a corner, an edge, a
 * curved wall or an orifice's lip, more boundary particles share the
 * missing volume.  The pressure and friction terms live in sph_mueller.c (Mueller) and
 * sph_dfsph.c (DFSPH).
 *
 * The particles are stored in the cell order of the fluid's grid (same cell
 * geometry, own cell_start), so a fluid particle finds its boundary
 * neighbours in the same 3^d cells as its fluid ones.  They never move; the
 * set is rebuilt when a collider changes (a tank's orifice opening).
 */
#ifndef FLUID_BOUNDARY_H
#define FLUID_BOUNDARY_H

#include "fluid/collider.h"
#include "fluid/grid.h"
#include "fluid/kernels.h"

struct sph_boundary {
    int n;
    double *x, *y, *z;  /* m, position (z = 0 in 2D); in cell order */
    double *psi;        /* kg, rho0 V_b: the fluid mass the particle stands for */
    double *depth;      /* m, below the surface of its collider (> 0) */
    double *friction;   /* its collider's friction (0 slip .. 1 no slip) */
    int *collider;      /* index of its collider */
    int *cell_start;    /* ncells + 1 of the fluid grid */
};

/* Sample the ncol colliders' solids within the grid's domain with spacing
 * about `spacing`, order the particles by cell of g and compute psi with the
 * fluid's density kernel (poly6 of k, or its cubic spline when cubic) and
 * rest density rho0.  Replaces any previous set.  0 ok, -1 out of memory. */
int boundary_build(struct sph_boundary *b, const struct collider *col, int ncol,
                   const struct grid *g, const struct kernel *k, double spacing, double rho0,
                   int cubic);
void boundary_free(struct sph_boundary *b);

#endif
