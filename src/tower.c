/*
 * tower.c - closed forms and the GSL-integrated drain of the water tower.
 * Derivations are in tower.h.
 */
#include "fluid/tower.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/scene.h"
#include "fluid/util.h"

/* Below this fraction of H the last stretch is done by quadrature. */
#define TOWER_SWITCH_FRACTION 1e-6
#define TOWER_MAX_STEPS 10000000L

void tower_model_from_scene(struct tower_model *m, const struct scene_tank *t, double g)
{
    m->S = t->side * t->side;
    m->s = t->orifice_area;
    m->H = t->water_height;
    m->y0 = t->orifice_height;
    m->P = t->pressure;
    m->rho = t->density;
    m->g = g;
    m->cd = t->discharge_coefficient;
    m->cv = t->velocity_coefficient;
}

double tower_ideal_speed(const struct tower_model *m, double h)
{
    double e = m->P / m->rho + m->g * h;
    return e > 0 ? sqrt(2.0 * e) : 0.0;
}

double tower_jet_speed(const struct tower_model *m, double h)
{
    return m->cv * tower_ideal_speed(m, h);
}

double tower_flow(const struct tower_model *m, double h)
{
    return m->cd * m->s * tower_ideal_speed(m, h);
}

double tower_landing_time(const struct tower_model *m)
{
    return sqrt(2.0 * m->y0 / m->g);
}

double tower_jet_range(const struct tower_model *m, double h)
{
    return tower_jet_speed(m, h) * tower_landing_time(m);
}

/* u falls linearly at the rate Cd (s/S) g. */
static double u_rate(const struct tower_model *m)
{
    return m->cd * (m->s / m->S) * m->g;
}

double tower_t_empty(const struct tower_model *m)
{
    return (tower_ideal_speed(m, m->H) - sqrt(2.0 * m->P / m->rho)) / u_rate(m);
}

double tower_level_exact(const struct tower_model *m, double t)
{
    if (t >= tower_t_empty(m))
        return 0.0;
    double u = tower_ideal_speed(m, m->H) - u_rate(m) * t;
    double h = (u * u - 2.0 * m->P / m->rho) / (2.0 * m->g);
    return h > 0 ? h : 0.0;
}

/* y = (h, V): dh/dt = -Q/S, dV/dt = Q.  For h slightly below 0 (inside a
 * trial stage) u is clamped to its value at the orifice, never NaN. */
static int drain_rhs(double t, const double y[], double dydt[], void *params)
{
    (void)t;
    const struct tower_model *m = params;
    double q = tower_flow(m, y[0] > 0 ? y[0] : 0.0);
    dydt[0] = -q / m->S;
    dydt[1] = q;
    return GSL_SUCCESS;
}

/* dt/dh along the drain: S / Q(h), the integrand of the remaining time. */
static double time_per_level(double h, void *params)
{
    const struct tower_model *m = params;
    return m->S / tower_flow(m, h);
}

struct tail {
    struct tower_model *m;
    gsl_integration_workspace *ws;
    double target; /* remaining time wanted */
    int status;
};

/* Time to go from level h to empty. */
static double remaining_time(struct tail *tl, double h)
{
    if (h <= 0)
        return 0.0;
    gsl_function f = {time_per_level, tl->m};
    double res, abserr;
    int st = gsl_integration_qags(&f, 0.0, h, 0.0, 1e-12, 1000, tl->ws, &res, &abserr);
    if (st && st != GSL_EROUND)
        tl->status = st;
    return res;
}

static double tail_residual(double h, void *params)
{
    struct tail *tl = params;
    return remaining_time(tl, h) - tl->target;
}

/* Level with `target` seconds left before empty, 0 < h < hmax. */
static double tail_level(struct tail *tl, double target, double hmax)
{
    tl->target = target;
    gsl_function f = {tail_residual, tl};
    double root;
    int st = util_root_brent(&f, 0.0, hmax, 1e-300, 1e-14, 200, &root);
    /* a failed or unconverged solve is an error, not a guess */
    if (st && !tl->status)
        tl->status = st;
    return root;
}

static double exact_flow_at(double t, void *params)
{
    const struct tower_model *m = params;
    return tower_flow(m, tower_level_exact(m, t));
}

int tower_volume_out_exact(const struct tower_model *m, double t0, double t1, double *vol)
{
    gsl_set_error_handler_off();
    *vol = 0;
    if (!(t1 > t0))
        return 0;
    gsl_integration_workspace *ws = gsl_integration_workspace_alloc(1000);
    if (!ws)
        return -1;
    struct tower_model mm = *m;
    gsl_function f = {exact_flow_at, &mm};
    double abserr;
    int st = gsl_integration_qags(&f, t0, t1, 0.0, 1e-12, 1000, ws, vol, &abserr);
    gsl_integration_workspace_free(ws);
    return st && st != GSL_EROUND ? -1 : 0;
}

void tower_solution_free(struct tower_solution *sol)
{
    if (!sol)
        return;
    free(sol->t);
    free(sol->h);
    free(sol->volume_out);
    memset(sol, 0, sizeof *sol);
}

const char *tower_status_text(int status)
{
    switch (status) {
    case TOWER_OK: return "ok";
    case TOWER_EGSL: return "the GSL integration failed";
    case TOWER_ENOMEM: return "out of memory";
    case TOWER_ESTEPS: return "too many ODE steps (the tank never empties?)";
    }
    return "unknown error";
}

int tower_solve(const struct tower_model *m, const double *times, int n, double rtol,
                double atol, struct tower_solution *sol)
{
    gsl_set_error_handler_off();
    memset(sol, 0, sizeof *sol);
    sol->n = n;
    sol->t = fluid_alloc((size_t)n, sizeof(double), "tower samples");
    sol->h = fluid_alloc((size_t)n, sizeof(double), "tower samples");
    sol->volume_out = fluid_alloc((size_t)n, sizeof(double), "tower samples");
    if (!sol->t || !sol->h || !sol->volume_out) {
        tower_solution_free(sol);
        return TOWER_ENOMEM;
    }
    struct tower_model mm = *m; /* GSL wants a non-const parameter pointer */
    gsl_odeiv2_system sys = {drain_rhs, NULL, 2, &mm};
    gsl_odeiv2_step *step = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, 2);
    gsl_odeiv2_control *ctl = gsl_odeiv2_control_y_new(atol, rtol);
    gsl_odeiv2_evolve *ev = gsl_odeiv2_evolve_alloc(2);
    struct tail tl = {&mm, gsl_integration_workspace_alloc(1000), 0, 0};
    int status = TOWER_OK;
    if (!step || !ctl || !ev || !tl.ws) {
        status = TOWER_ENOMEM;
        goto out;
    }
    double t = 0.0, y[2] = {m->H, 0.0};
    double d0[2];
    drain_rhs(0, y, d0, &mm);
    double dt = 1e-3 * m->H / fabs(d0[0]); /* first trial step: 0.1% of H */
    double h_switch = TOWER_SWITCH_FRACTION * m->H;
    int emptied = 0;
    double t_tail = 0, h_tail = 0, v_tail = 0; /* state where the quadrature takes over */
    int i = 0;
    for (;;) {
        /* Samples reached so far (t_i <= t) are recorded by the stepping below. */
        while (!emptied && i < n && times[i] <= t) {
            sol->t[i] = times[i];
            sol->h[i] = y[0];
            sol->volume_out[i] = y[1];
            i++;
        }
        if (emptied)
            break;
        double t1 = i < n ? times[i] : HUGE_VAL;
        double yp[2] = {y[0], y[1]}, tp = t;
        int st = gsl_odeiv2_evolve_apply(ev, ctl, step, &sys, &t, t1, &dt, y);
        if (st != GSL_SUCCESS) {
            status = TOWER_EGSL;
            goto out;
        }
        if (++sol->steps > TOWER_MAX_STEPS) {
            status = TOWER_ESTEPS;
            goto out;
        }
        if (y[0] < h_switch) {
            /* Take the tail from the last state that was still above the switch
             * level if this step overshot below empty. */
            if (y[0] <= 0) {
                t = tp;
                y[0] = yp[0];
                y[1] = yp[1];
            }
            t_tail = t;
            h_tail = y[0];
            v_tail = y[1];
            /* Samples inside the last accepted step were recorded above, and a
             * sample exactly at t is recorded by the loop head. */
            while (i < n && times[i] <= t) {
                sol->t[i] = times[i];
                sol->h[i] = y[0];
                sol->volume_out[i] = y[1];
                i++;
            }
            sol->t_empty = t_tail + remaining_time(&tl, h_tail);
            emptied = 1;
        }
    }
    /* The last stretch: invert the remaining-time quadrature. */
    for (; i < n; i++) {
        sol->t[i] = times[i];
        double left = sol->t_empty - times[i];
        double h = left > 0 ? tail_level(&tl, left, h_tail) : 0.0;
        sol->h[i] = h;
        sol->volume_out[i] = v_tail + m->S * (h_tail - h);
    }
    if (tl.status)
        status = TOWER_EGSL;
out:
    if (tl.ws)
        gsl_integration_workspace_free(tl.ws);
    if (ev)
        gsl_odeiv2_evolve_free(ev);
    if (ctl)
        gsl_odeiv2_control_free(ctl);
    if (step)
        gsl_odeiv2_step_free(step);
    if (status != TOWER_OK)
        tower_solution_free(sol);
    return status;
}
