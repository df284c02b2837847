/*
 * tower.h - the perfect-fluid water tower: a square tank of section S drains
 * through an orifice of area s; the level h is measured above the orifice,
 * whose centre is y0 above the ground.
 *
 * Bernoulli along a streamline from the free surface (speed ~0 since s << S,
 * gauge pressure P) to the orifice (atmospheric pressure) gives the ideal
 * speed  u = sqrt(2 (P/rho + g h)).  The real jet has v = Cv u and the flow
 * is Q = Cd s u.  Volume conservation, S dh/dt = -Q, gives the drain ODE
 *     dh/dt = -(Cd s / S) sqrt(2 (P/rho + g h)).
 * Since du/dt = (g/u) dh/dt = -Cd (s/S) g is constant, u falls linearly:
 *     u(t) = u0 - Cd (s/S) g t,   h(t) = (u^2 - 2P/rho) / (2 g),
 * and the tank is empty (h = 0, u = sqrt(2P/rho)) at
 *     T = S / (Cd s g) (sqrt(2 (P/rho + g H)) - sqrt(2 P/rho)),
 * which is S/(Cd s) sqrt(2H/g) for P = 0.  A drop leaving the orifice
 * horizontally at v lands after sqrt(2 y0 / g), a distance D = v sqrt(2 y0/g)
 * away (D0 = 2 sqrt(H y0) for P = 0, Cv = 1).
 *
 * The closed forms are here for comparison; tower_solve integrates the ODE
 * with GSL (rk8pd, adaptive) and finds the emptying instant itself.  GSL is
 * used only inside tower.c.
 */
#ifndef FLUID_TOWER_H
#define FLUID_TOWER_H

struct scene_tank;

struct tower_model {
    double S;   /* m^2, tank section */
    double s;   /* m^2, orifice area */
    double H;   /* m, initial level above the orifice */
    double y0;  /* m, orifice height above the ground */
    double P;   /* Pa, gauge pressure on the surface */
    double rho; /* kg/m^3 */
    double g;   /* m/s^2, > 0 */
    double cd, cv;
};

/* Build a model from resolved [tank] parameters; g is the gravity norm. */
void tower_model_from_scene(struct tower_model *m, const struct scene_tank *t, double g);

double tower_ideal_speed(const struct tower_model *m, double h); /* u, m/s */
double tower_jet_speed(const struct tower_model *m, double h);   /* v = Cv u */
double tower_flow(const struct tower_model *m, double h);        /* Q, m^3/s */
double tower_landing_time(const struct tower_model *m);          /* s */
double tower_jet_range(const struct tower_model *m, double h);   /* D, m */
double tower_level_exact(const struct tower_model *m, double t); /* h(t), 0 after T */
double tower_t_empty(const struct tower_model *m);              /* closed form T */

/* The volume out between t0 and t1 as the quadrature (GSL QAGS) of the
 * closed-form flow Q(h_exact(t)): a check of the ODE's own volume_out that
 * does not use the ODE.  0 ok, -1 when the quadrature fails. */
int tower_volume_out_exact(const struct tower_model *m, double t0, double t1, double *vol);

/* Result of the numerical drain.  Arrays have n entries (the sample times). */
struct tower_solution {
    int n;
    double *t;          /* s, the requested sample times */
    double *h;          /* m, level from the ODE */
    double *volume_out; /* m^3, integral of Q dt, integrated with h */
    double t_empty;     /* s, the instant h reaches 0 */
    long steps;         /* accepted rk8pd steps */
};

enum tower_status { TOWER_OK = 0, TOWER_EGSL = 1, TOWER_ENOMEM = 2, TOWER_ESTEPS = 3 };

/* Integrate the drain ODE with rk8pd under (rtol, atol) and sample it at the
 * n increasing times `times` (n may be 0: only t_empty).  The empty instant is
 * refined: once h drops below 1e-6 H the remaining time is the quadrature
 * T - t = int_0^h S / (Cd s u(h')) dh' (QAGS, whose extrapolation handles the
 * integrable 1/sqrt(h') singularity of P = 0), not the time of the last step.
 * Returns a tower_status; sol is freed by tower_solution_free. */
int tower_solve(const struct tower_model *m, const double *times, int n, double rtol,
                double atol, struct tower_solution *sol);
void tower_solution_free(struct tower_solution *sol);

const char *tower_status_text(int status);

#endif
