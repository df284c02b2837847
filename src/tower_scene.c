/*
 * tower_scene.c - the water tower as a scene kind of the runner.
 *
 * The whole drain is computed when the scene is created (the ODE is cheap):
 * the time series is the GSL solution at the sample times next to the closed
 * form.  Frames are a time lapse: video_seconds * fps frames spread over the
 * drain; each shows the quasi-steady jet of its instant.
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/checkpoint.h"
#include "fluid/plot.h"
#include "fluid/record.h"
#include "fluid/runner.h"
#include "fluid/scene.h"
#include "fluid/tower.h"
#include "fluid/tower_film.h"
#include "fluid/util.h"

struct tower_scene {
    const struct scene *sc;
    struct tower_model m;
    struct tower_solution sol;
    double t_end;
    int nframes;
    int cur; /* index of the current sample (advance picks the latest <= t) */
    double t;
    double h_max_abs_error, volume_balance_error;
    struct tower_film *film;
};

static const char *const tower_columns[] = {"t", "h", "h_exact", "v", "q", "jet_range",
                                            "volume_out"};

static double gnorm(const double *g)
{
    return sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
}

static void *tower_create(const struct scene *sc, const struct run_options *o, char *err,
                          size_t cap)
{
    (void)o;
    struct tower_scene *ts = fluid_alloc(1, sizeof *ts, "tower scene");
    if (!ts) {
        snprintf(err, cap, "out of memory");
        return NULL;
    }
    ts->sc = sc;
    tower_model_from_scene(&ts->m, &sc->tank, gnorm(sc->scene.gravity));
    const struct scene_tank *tk = &sc->tank;
    /* First pass: the emptying instant alone, when the duration is "auto". */
    ts->t_end = sc->scene.duration;
    if (isnan(ts->t_end)) {
        struct tower_solution s0;
        int st = tower_solve(&ts->m, NULL, 0, tk->rtol, tk->atol, &s0);
        if (st) {
            snprintf(err, cap, "tower: %s", tower_status_text(st));
            free(ts);
            return NULL;
        }
        ts->t_end = s0.t_empty;
        tower_solution_free(&s0);
    }
    ts->nframes = (int)lround(sc->render.video_seconds * sc->scene.fps);
    if (ts->nframes < 2)
        ts->nframes = 2;
    int n = sc->scene.samples > 0 ? sc->scene.samples : ts->nframes;
    if (n < 2)
        n = 2;
    double *times = fluid_alloc((size_t)n, sizeof *times, "tower sample times");
    if (!times) {
        snprintf(err, cap, "out of memory");
        free(ts);
        return NULL;
    }
    for (int i = 0; i < n; i++)
        times[i] = ts->t_end * (double)i / (double)(n - 1);
    times[n - 1] = ts->t_end;
    int st = tower_solve(&ts->m, times, n, tk->rtol, tk->atol, &ts->sol);
    free(times);
    if (st) {
        snprintf(err, cap, "tower: %s", tower_status_text(st));
        free(ts);
        return NULL;
    }
    /* volume balance: the ODE's volume out against the quadrature of the
     * closed-form flow, accumulated sample to sample */
    double SH = ts->m.S * ts->m.H, vq = 0;
    for (int i = 0; i < n; i++) {
        double he = tower_level_exact(&ts->m, ts->sol.t[i]);
        ts->h_max_abs_error = fmax(ts->h_max_abs_error, fabs(ts->sol.h[i] - he));
        double dv = 0;
        if (i > 0 && tower_volume_out_exact(&ts->m, ts->sol.t[i - 1], ts->sol.t[i], &dv)) {
            snprintf(err, cap, "tower: the quadrature of the closed-form flow failed");
            tower_solution_free(&ts->sol);
            free(ts);
            return NULL;
        }
        vq += dv;
        double vb = fabs(ts->sol.volume_out[i] - vq) / SH;
        ts->volume_balance_error = fmax(ts->volume_balance_error, vb);
    }
    return ts;
}

static void tower_destroy(void *self)
{
    struct tower_scene *ts = self;
    if (!ts)
        return;
    tower_film_destroy(ts->film);
    tower_solution_free(&ts->sol);
    free(ts);
}

static double tower_end_time(void *self)
{
    return ((struct tower_scene *)self)->t_end;
}

static int tower_nsamples(void *self)
{
    return ((struct tower_scene *)self)->sol.n;
}

static double tower_sample_time(void *self, int i)
{
    return ((struct tower_scene *)self)->sol.t[i];
}

static int tower_nframes(void *self)
{
    return ((struct tower_scene *)self)->nframes;
}

static double tower_frame_time(void *self, int k)
{
    struct tower_scene *ts = self;
    return ts->t_end * (double)k / (double)(ts->nframes - 1);
}

static int tower_advance(void *self, double t, char *err, size_t cap)
{
    (void)err;
    (void)cap;
    struct tower_scene *ts = self;
    ts->t = t;
    while (ts->cur + 1 < ts->sol.n && ts->sol.t[ts->cur + 1] <= t * (1 + 1e-15))
        ts->cur++;
    return 0;
}

/* Level at the current time: the ODE sample when t is a sample time, else
 * the closed form (frames between samples only need the picture). */
static double current_level(const struct tower_scene *ts)
{
    if (fabs(ts->sol.t[ts->cur] - ts->t) <= 1e-12 * (1 + ts->t))
        return ts->sol.h[ts->cur];
    return tower_level_exact(&ts->m, ts->t);
}

static int tower_sample(void *self, double *row, char *err, size_t cap)
{
    (void)err;
    (void)cap;
    struct tower_scene *ts = self;
    int i = ts->cur;
    double h = ts->sol.h[i];
    row[0] = ts->sol.t[i];
    row[1] = h;
    row[2] = tower_level_exact(&ts->m, ts->sol.t[i]);
    row[3] = tower_jet_speed(&ts->m, h);
    row[4] = tower_flow(&ts->m, h);
    row[5] = tower_jet_range(&ts->m, h);
    row[6] = ts->sol.volume_out[i];
    return 0;
}

static int tower_draw(void *self, struct render *r, struct frame_hud *hud)
{
    struct tower_scene *ts = self;
    if (!ts->film) {
        ts->film = tower_film_create(ts->sc, &ts->m, ts->t_end, &ts->sol);
        if (!ts->film)
            return -1;
    }
    return tower_film_draw(ts->film, r, hud, ts->t, current_level(ts));
}

static void tower_summary(void *self, cJSON *root)
{
    struct tower_scene *ts = self;
    const struct tower_model *m = &ts->m;
    const struct scene_tank *tk = &ts->sc->tank;
    cJSON *tank = cJSON_AddObjectToObject(root, "tank");
    record_json_add(tank, "side", tk->side);
    record_json_add(tank, "water_height", tk->water_height);
    if (!isnan(tk->orifice_diameter))
        record_json_add(tank, "orifice_diameter", tk->orifice_diameter);
    record_json_add(tank, "orifice_area", tk->orifice_area);
    record_json_add(tank, "orifice_height", tk->orifice_height);
    record_json_add(tank, "pressure", tk->pressure);
    record_json_add(tank, "density", tk->density);
    record_json_add(tank, "discharge_coefficient", tk->discharge_coefficient);
    record_json_add(tank, "velocity_coefficient", tk->velocity_coefficient);
    record_json_add(tank, "gravity", m->g);
    record_json_add(root, "section", m->S);
    record_json_add(root, "orifice_area", m->s);
    record_json_add(root, "v0", tower_jet_speed(m, m->H));
    record_json_add(root, "q0", tower_flow(m, m->H));
    record_json_add(root, "jet_range0", tower_jet_range(m, m->H));
    record_json_add(root, "landing_time", tower_landing_time(m));
    record_json_add(root, "t_empty", tower_t_empty(m));
    record_json_add(root, "t_empty_ode", ts->sol.t_empty);
    record_json_add(root, "t_end", ts->t_end);
    record_json_add(root, "ode_steps", (double)ts->sol.steps);
    record_json_add(root, "h_max_abs_error", ts->h_max_abs_error);
    record_json_add(root, "volume_balance_error", ts->volume_balance_error);
    record_json_add(root, "samples", ts->sol.n);
}

/* Time axis in s, min or h depending on the length of the drain. */
static double time_unit(double t_end, const char **label)
{
    if (t_end > 3 * 3600) {
        *label = "t (h)";
        return 3600;
    }
    if (t_end > 300) {
        *label = "t (min)";
        return 60;
    }
    *label = "t (s)";
    return 1;
}

static int tower_plots(void *self, const struct record_series *rs, const char *dir)
{
    struct tower_scene *ts = self;
    int n = rs->rows;
    double *tx = fluid_alloc((size_t)n, sizeof *tx, "plot");
    double *y[6];
    for (int c = 0; c < 6; c++)
        y[c] = fluid_alloc((size_t)n, sizeof(double), "plot");
    int rc = -1;
    if (!tx || !y[0] || !y[1] || !y[2] || !y[3] || !y[4] || !y[5])
        goto out;
    const char *tl;
    double tu = time_unit(ts->t_end, &tl);
    double u0 = tower_ideal_speed(&ts->m, ts->m.H);
    for (int i = 0; i < n; i++) {
        tx[i] = record_series_get(rs, i, 0) / tu;
        y[0][i] = record_series_get(rs, i, 1);
        y[1][i] = record_series_get(rs, i, 2);
        y[2][i] = record_series_get(rs, i, 3);
        y[4][i] = record_series_get(rs, i, 4) * 1000.0; /* L/s */
        /* Closed-form speed and flow: u(t) = u0 - Cd (s/S) g t. */
        double t = record_series_get(rs, i, 0);
        double u = fmax(u0 - ts->m.cd * ts->m.s / ts->m.S * ts->m.g * t,
                        sqrt(2 * ts->m.P / ts->m.rho));
        if (t > tower_t_empty(&ts->m))
            u = 0;
        y[3][i] = ts->m.cv * u;
        y[5][i] = ts->m.cd * ts->m.s * u * 1000.0;
    }
    char path[1100], title[200];
    struct plot_series s[2] = {{0}};
    s[0] = (struct plot_series){tx, y[0], n, "GSL rk8pd", {0.0, 0.447, 0.698}, 0, 3};
    s[1] = (struct plot_series){tx, y[1], n, "closed form", {0.835, 0.369, 0.0}, 1, 2};
    snprintf(title, sizeof title, "%s: level above the orifice", ts->sc->scene.name);
    struct plot_spec p = {title, tl, "h (m)", s, 2, 0, ts->t_end / tu, 0, NAN, 0, 0, 0, 0};
    if (util_path(path, sizeof path, "%s/level.png", dir) || plot_write_png(&p, 1000, 620, path))
        goto out;
    s[0].y = y[2];
    s[1].y = y[3];
    snprintf(title, sizeof title, "%s: jet speed v = Cv sqrt(2 (P/rho + g h))", ts->sc->scene.name);
    p.ylabel = "v (m/s)";
    if (util_path(path, sizeof path, "%s/speed.png", dir) || plot_write_png(&p, 1000, 620, path))
        goto out;
    s[0].y = y[4];
    s[1].y = y[5];
    snprintf(title, sizeof title, "%s: flow through the orifice Q = Cd s sqrt(2 (P/rho + g h))",
             ts->sc->scene.name);
    p.ylabel = "Q (L/s)";
    if (util_path(path, sizeof path, "%s/flow.png", dir) || plot_write_png(&p, 1000, 620, path))
        goto out;
    rc = 0;
out:
    free(tx);
    for (int c = 0; c < 6; c++)
        free(y[c]);
    return rc;
}

/* The drain is solved whole at creation (deterministic), so a checkpoint is
 * only where the schedule stands. */
static int tower_save(void *self, struct ckpt *c)
{
    struct tower_scene *ts = self;
    CKPT_PUT(c, ts->cur);
    CKPT_PUT(c, ts->t);
    return c->bad ? -1 : 0;
}

static int tower_load(void *self, struct ckpt *c)
{
    struct tower_scene *ts = self;
    CKPT_GET(c, ts->cur);
    CKPT_GET(c, ts->t);
    return c->bad || ts->cur < 0 || ts->cur >= ts->sol.n ? -1 : 0;
}

const struct sim_ops tower_scene_ops = {
    .kind = "tower",
    .create = tower_create,
    .destroy = tower_destroy,
    .end_time = tower_end_time,
    .nsamples = tower_nsamples,
    .sample_time = tower_sample_time,
    .nframes = tower_nframes,
    .frame_time = tower_frame_time,
    .advance = tower_advance,
    .ncols = 7,
    .columns = tower_columns,
    .sample = tower_sample,
    .draw = tower_draw,
    .summary = tower_summary,
    .plots = tower_plots,
    .save = tower_save,
    .load = tower_load,
};
