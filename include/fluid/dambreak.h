/*
 * dambreak.h - the collapse of a water column (a dam break) against the
 * experiments: the surge front of a column of width L and height 2L on a dry
 * floor, as measured by Martin and Moyce (1952) and by Koshizuka and Oka
 * (1996).  The data are in src/dambreak.c with their sources.
 */
#ifndef FLUID_DAMBREAK_H
#define FLUID_DAMBREAK_H

#include <stddef.h>

enum dambreak_experiment { DAMBREAK_KOSHIZUKA_OKA, DAMBREAK_MARTIN_MOYCE, DAMBREAK_EXPERIMENTS };

/* The experiment's points as Z = front / L against T = t sqrt(2 g / L)
 * (both papers' variables); returns the count. */
int dambreak_points(int which, const double **T, const double **Z);

const char *dambreak_name(int which);

/* The experiments' own gate-opening time: every simulation leads Martin
 * and Moyce by about 0.175 in t sqrt(g / L), 0.175 sqrt 2 in T. */
#define DAMBREAK_MM_LEAD (0.175 * 1.4142135623730951)

/* The mean relative error |Z_sim - Z_exp| / Z_exp of a simulated front
 * (front[k] - x0 at t[k], n samples, t ascending) over the experiment's
 * points with 0 < T, T - shift within the run, and Z below z_max (the far
 * wall, less a margin); the simulation is read at T - shift.  *used = the
 * points compared.  NAN when none. */
double dambreak_front_error(int which, const double *t, const double *front, int n, double x0,
                            double L, double g, double shift, double z_max, int *used);

struct scene;

/* A dam break's geometry from its scene: the first [block] is the column
 * (x0 its low x, L its width along x, H its height), the container box its
 * far wall (z_max in Z, with a margin of 5%; HUGE_VAL without a box).
 * gravity along -y.  0, or -1 with a message in err when the scene is not
 * one (no block, no gravity). */
struct dambreak_geometry {
    double x0, L, H, g, z_max;
};
int dambreak_geometry(const struct scene *sc, struct dambreak_geometry *geo, char *err,
                      size_t cap);

/* The three comparisons every report makes of a front (t[k], front[k], n
 * samples) with a geometry: err[0] against Koshizuka and Oka, err[1]
 * against Martin and Moyce, err[2] against Martin and Moyce with their lead
 * removed; used[k] the points compared. */
void dambreak_front_errors(const struct dambreak_geometry *geo, const double *t,
                           const double *front, int n, double err[3], int used[3]);

#endif
