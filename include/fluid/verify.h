/*
 * verify.h - verification cases: scenes whose answer is known analytically
 * ([verify] case = ...), run without outputs and compared with the closed
 * form.  `fluid verify` prints one table row per measured quantity.
 */
#ifndef FLUID_VERIFY_H
#define FLUID_VERIFY_H

#include <stdio.h>

struct verify_row {
    char name[64];     /* the scene */
    char quantity[128]; /* what was measured, with its unit */
    double measured, analytic;
    double error;      /* |measured - analytic| / |analytic| (or absolute, see below) */
    double tolerance;  /* the target on error */
    int absolute;      /* 0: relative; 1: measured - analytic against an upper bound;
                        * 2: |measured - analytic| in the quantity's unit; 3: analytic -
                        * measured, the analytic value a lower bound */
    int pass;
};

#define VERIFY_MAX_ROWS 8

/* Run one verification scene (with --set overrides) and fill its rows.
 * Returns the number of rows, -1 for a run failure, -2 for a bad scene (err
 * set). */
int verify_scene(const char *path, const char *const *sets, int nsets, struct verify_row *rows,
                 int cap, char *err, size_t errcap);

/* An oscillation d(t_k), k = 0..n-1: its period from the mean spacing of its
 * zero crossings, 2 (t_last - t_first) / (crossings - 1), and its decay rate
 * gamma from a least-squares line through the log of the swings' extremes
 * (the first, unfinished swing left out).  A crossing counts only once the
 * signal has gone past VERIFY_SWING_HYSTERESIS of its largest |d| on the
 * other side, so noise around zero (a drop that starts round, a noisy
 * solver) is not taken for swings. */
#define VERIFY_SWING_HYSTERESIS 0.05

struct verify_swings {
    int crossings, extremes;
    double period, gamma; /* s, 1/s; NAN with fewer than 3 crossings, 2 extremes */
};

struct verify_swings verify_swings(const double *t, const double *d, int n);

/* A viscous gravity current's front x_N(t_k) (m from its wall), k = 0..n-1,
 * against the similarity solution of H. E. Huppert, "The propagation of
 * two-dimensional and axisymmetric viscous gravity currents over a rigid
 * horizontal surface", J. Fluid Mech. 121 (1982) 43-58, for a 2D current of
 * constant area A on a no-slip floor:
 *     x_N = eta_N (g A^3 t / (3 nu))^(1/5)
 * (the lubrication equation h_t = g / (3 nu) (h^3 h_x)_x, whose profile is
 * h ~ (eta_N^2 - eta^2)^(1/3); eta_N = ((10/3)^(1/3) / I)^(3/5), I = int_0^1
 * (1 - s^2)^(1/3) ds, Huppert's 1.411: verify_huppert_eta).
 * A least-squares line through x_N^5 against t over t_k >= t_from gives the
 * slope eta_N^5 g A^3 / (3 nu) and so the effective viscosity; the line's
 * zero is the current's virtual time origin (a column is not the
 * similarity solution at t = 0).  NAN with fewer than 3 points. */
double verify_huppert_eta(void);
double verify_current_viscosity(const double *t, const double *x, int n, double A, double g,
                                double t_from, double *t_origin);

/* The table, Markdown-compatible. */
void verify_print(FILE *fp, const struct verify_row *rows, int n);

/* `fluid verify [SCENE...] [--set ...]`: every scene of scenes/verification/
 * when none is given.  Exit 0 when every row passes, 1 otherwise, 2 on bad
 * usage or a bad scene. */
int verify_main(int argc, char **argv);

#endif
