/*
 * numerics.h - how much a scene's SPH numerics dissipate, measured: the
 * effective viscosity of the standing wave of
 * scenes/verification/standing_wave_2d.scene run with the scene's own
 * numerical keys ([fluid] solver, spacing, kernel radius, time step,
 * tolerances, artificial viscosity ...) and no viscosity of its own.
 *
 * The case's tank is scaled to the scene's particle spacing (80 x 24
 * spacings of water in a box 60 spacings high, as the case is drawn at 1
 * cm) and run for the same number of periods, so the figure is
 * the numerical viscosity of those numerics on a gravity wave resolved by
 * 80 particles per half wavelength: a 3D scene is measured on the 2D wave at
 * its spacing.  Studies report it beside the viscosities they set
 * ([study] numerical_viscosity = yes, `fluid sweep --numerics`).
 */
#ifndef FLUID_NUMERICS_H
#define FLUID_NUMERICS_H

#include <stddef.h>

struct scene;

struct numerics_result {
    double nu;           /* m^2/s, the wave's decay rate as a viscosity; NAN when not measured */
    double mu;           /* Pa s: nu times the scene's rest density */
    double period_error; /* the wave's period against linear theory (fraction) */
    double spacing;      /* m, the spacing it was measured at */
    int measured;        /* 1: the wave kept its period within NUMERICS_PERIOD_TOLERANCE */
    char why[256];       /* when not measured: why */
};

/* A wave whose period is off by more than this is not a wave any more (the
 * numerics' noise swamps it) and its decay rate measures nothing. */
#define NUMERICS_PERIOD_TOLERANCE 0.03

/* The SPH scene sc's numerical viscosity into r.  0 when it was measured
 * (or the wave did not survive: r->measured = 0, r->why); -1 when the run
 * could not be made (r->why). */
int numerics_viscosity(const struct scene *sc, struct numerics_result *r);

/* The [fluid] keys of sc that set its numerics, as --set assignments
 * ("fluid.solver=dfsph", ...) into out (at most max, 128 bytes each),
 * with the viscosity and the surface tension set to 0.  Returns the count. */
int numerics_sets(const struct scene *sc, char (*out)[128], int max);

#endif
