/*
 * sph_tank.c - the real (SPH) tank against the perfect one.
 */
#include "fluid/sph_tank.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/record.h"
#include "fluid/scene.h"
#include "fluid/sph.h"
#include "fluid/util.h"

void sph_tank_init(struct sph_tank *t, const struct scene *sc, const struct sph *s)
{
    memset(t, 0, sizeof *t);
    t->jet_speed_now = t->jet_angle_now = NAN;
    t->cd_measured = t->jet_speed_ratio = t->jet_range_ratio = t->jet_angle = NAN;
    for (int i = 0; i < s->ncol; i++)
        if (s->col[i].shape == SHAPE_TANK) {
            t->present = 1;
            t->collider = i;
            break;
        }
    if (!t->present)
        return;
    const struct collider *c = &s->col[t->collider];
    t->dim = s->prm.dim;
    t->axis = c->orifice_axis;
    t->side = c->orifice_side;
    memcpy(t->lo, c->lo, sizeof t->lo);
    memcpy(t->hi, c->hi, sizeof t->hi);
    if (sc->probe.present) {
        memcpy(t->probe_lo, sc->probe.min, sizeof t->probe_lo);
        memcpy(t->probe_hi, sc->probe.max, sizeof t->probe_hi);
    } else {
        memcpy(t->probe_lo, c->lo, sizeof t->probe_lo);
        memcpy(t->probe_hi, c->hi, sizeof t->probe_hi);
    }
    t->wall_out = t->side > 0 ? c->hi[t->axis] + c->wall : c->lo[t->axis] - c->wall;
    t->orifice_y = c->orifice_y;
    t->orifice_r = c->orifice_r;
    {
        int b = t->axis == 0 ? 2 : 0; /* the other horizontal axis: the hole's middle */
        t->orifice_mid = 0.5 * (c->lo[b] + c->hi[b]);
    }
    t->open_at = sc->tank.open_at;
    t->flow_window = sc->tank.flow_window;
    t->g = sqrt(s->prm.g[0] * s->prm.g[0] + s->prm.g[1] * s->prm.g[1] + s->prm.g[2] * s->prm.g[2]);
    t->jet_y = isnan(sc->tank.jet_height) ? 0.5 * (c->orifice_y + s->dom_lo[1])
                                          : sc->tank.jet_height;
    if (t->dim == 3) {
        t->S = (c->hi[0] - c->lo[0]) * (c->hi[2] - c->lo[2]);
        t->s = M_PI * c->orifice_r * c->orifice_r;
    } else {
        t->S = c->hi[0] - c->lo[0];
        t->s = 2 * c->orifice_r;
    }
}

static void measure(struct sph_tank *t, const struct sph *s)
{
    struct sph_stats st;
    sph_stats(s, t->probe_lo, t->probe_hi, &st);
    t->level = st.level;
    const struct sph_particles *P = &s->P;
    long in = 0;
    for (int i = 0; i < P->n; i++) {
        double x[3] = {P->x[i], P->y[i], P->z[i]};
        int ok = x[1] >= t->lo[1];
        for (int d = 0; d < t->dim; d++)
            if (d != 1)
                ok &= x[d] >= t->lo[d] && x[d] <= t->hi[d];
        in += ok;
    }
    t->volume = in * s->prm.mass / s->prm.rho0;
}

/* The jet where it leaves: the particles within one orifice diameter
 * outside the wall and within the hole's radius of its axis (the vena
 * contracta lies about half a diameter out): their mean speed and the mean
 * angle of their velocity below the horizontal (NAN without particles). */
static void measure_jet(struct sph_tank *t, const struct sph *s)
{
    const struct sph_particles *P = &s->P;
    const double *coord = t->axis == 0 ? P->x : P->z;
    const double *lat = t->axis == 0 ? P->z : P->x;
    const double *along = t->axis == 0 ? P->vx : P->vz;
    const double d = 2 * t->orifice_r;
    double vs = 0, as = 0;
    long m = 0;
    for (int i = 0; i < P->n; i++) {
        double out = (coord[i] - t->wall_out) * t->side, dy = P->y[i] - t->orifice_y;
        double db = t->dim == 3 ? lat[i] - t->orifice_mid : 0;
        if (!(out > 0 && out <= d) || dy * dy + db * db > t->orifice_r * t->orifice_r)
            continue;
        double vx = P->vx[i], vy = P->vy[i], vz = P->vz[i];
        vs += sqrt(vx * vx + vy * vy + vz * vz);
        as += atan2(-vy, along[i] * t->side) * 180 / M_PI;
        m++;
    }
    t->jet_speed_now = m > 0 ? vs / m : NAN;
    t->jet_angle_now = m > 0 ? as / m : NAN;
}

void sph_tank_track(struct sph_tank *t, const struct sph *s)
{
    if (!t->present)
        return;
    measure(t, s);
    measure_jet(t, s);
    if (!t->opened && s->t >= t->open_at) {
        t->opened = 1;
        t->h0 = t->level - t->orifice_y;
        /* The perfect tank: same section, orifice and head, Cd = Cv = 1, P = 0. */
        t->m = (struct tower_model){.S = t->S, .s = t->s, .H = fmax(t->h0, 0.0),
                                    .y0 = t->orifice_y - s->dom_lo[1], .P = 0,
                                    .rho = s->prm.rho0, .g = t->g, .cd = 1, .cv = 1};
    }
    if (t->nhist == SPH_TANK_HISTORY) {
        memmove(t->hist_t, t->hist_t + 1, (SPH_TANK_HISTORY - 1) * sizeof(double));
        memmove(t->hist_v, t->hist_v + 1, (SPH_TANK_HISTORY - 1) * sizeof(double));
        t->nhist--;
    }
    t->hist_t[t->nhist] = s->t;
    t->hist_v[t->nhist] = t->volume;
    t->nhist++;
}

double sph_tank_torricelli_level(const struct sph_tank *t, double time)
{
    if (!t->opened || time < t->open_at)
        return NAN;
    return t->orifice_y + tower_level_exact(&t->m, time - t->open_at);
}

double sph_tank_recent_flow(const struct sph_tank *t)
{
    if (t->nhist < 2)
        return NAN;
    int b = t->nhist - 1, a = b;
    while (a > 0 && t->hist_t[b] - t->hist_t[a] < t->flow_window)
        a--;
    double dt = t->hist_t[b] - t->hist_t[a];
    return dt > 0 ? (t->hist_v[a] - t->hist_v[b]) / dt : NAN;
}

void sph_tank_sample(const struct sph_tank *t, const struct sph *s, double *tank_volume,
                     double *h_tor, double *q_tor, double *jet_x, double *jet_speed,
                     double *jet_angle)
{
    *tank_volume = *h_tor = *q_tor = *jet_x = *jet_speed = *jet_angle = NAN;
    if (!t->present)
        return;
    *tank_volume = t->volume;
    if (t->opened) {
        double hl = sph_tank_torricelli_level(t, s->t);
        *h_tor = hl;
        *q_tor = tower_flow(&t->m, hl - t->orifice_y);
    }
    /* The jet where it crosses jet_y: mean coordinate along the orifice axis
     * of the particles outside the wall in a band of +-h around jet_y. */
    const struct sph_particles *P = &s->P;
    const double *coord = t->axis == 0 ? P->x : P->z;
    double sum = 0;
    long n = 0;
    for (int i = 0; i < P->n; i++)
        if (fabs(P->y[i] - t->jet_y) < s->prm.h && (coord[i] - t->wall_out) * t->side > 0) {
            sum += coord[i];
            n++;
        }
    if (n > 0)
        *jet_x = sum / n;
    *jet_speed = t->jet_speed_now, *jet_angle = t->jet_angle_now;
}

double sph_tank_discharge_coefficient(const double *t, const double *q, const double *h, int n,
                                      double s, double g, double t0, double t1, int *rows)
{
    double sum = 0;
    int k = 0;
    for (int i = 0; i < n; i++) {
        if (t[i] < t0 || t[i] > t1 || !(h[i] > 0) || !isfinite(q[i]))
            continue;
        sum += q[i] / (s * sqrt(2 * g * h[i]));
        k++;
    }
    *rows = k;
    return k ? sum / k : NAN;
}

void sph_tank_finalize(struct sph_tank *t, struct record_series *ts, int ct, int cvol, int cq,
                       int clevel, double fps)
{
    if (!t->present || ts->rows < 3)
        return;
    int n = ts->rows, nc = ts->ncols;
    int w = (int)lround(0.5 * t->flow_window * fps);
    if (w < 1)
        w = 1;
    double *tt = fluid_alloc((size_t)n, sizeof *tt, "tank");
    double *q = fluid_alloc((size_t)n, sizeof *q, "tank");
    double *h = fluid_alloc((size_t)n, sizeof *h, "tank");
    if (!tt || !q || !h)
        goto out;
    for (int i = 0; i < n; i++) {
        int a = i - w < 0 ? 0 : i - w, b = i + w >= n ? n - 1 : i + w;
        double ta = record_series_get(ts, a, ct), tb = record_series_get(ts, b, ct);
        double va = record_series_get(ts, a, cvol), vb = record_series_get(ts, b, cvol);
        tt[i] = record_series_get(ts, i, ct);
        q[i] = tb > ta && tt[i] >= t->open_at ? (va - vb) / (tb - ta) : NAN;
        ts->data[(size_t)i * nc + cq] = q[i];
        h[i] = record_series_get(ts, i, clevel) - t->orifice_y;
    }
    /* The steady part: 3 windows after the opening, until the head is 30% of
     * its initial value (or the end). */
    t->t0 = t->open_at + 3 * t->flow_window;
    t->t1 = tt[n - 1] - t->flow_window;
    for (int i = 0; i < n; i++)
        if (tt[i] > t->t0 && h[i] < 0.3 * t->h0) {
            t->t1 = tt[i];
            break;
        }
    t->cd_measured =
        sph_tank_discharge_coefficient(tt, q, h, n, t->s, t->g, t->t0, t->t1, &t->cd_rows);
    /* The jet's range: the horizontal distance the jet covers falling from
     * the orifice to jet_y, over the fall time of a horizontal launch (the
     * laboratory's Cv = x / (2 sqrt(y h))); against sqrt(2 g h) of the head
     * when those drops left (a fall time earlier).  A jet that leaves
     * downwards lands short: this ratio is below the speed ratio by the
     * launch angle's share. */
    int cjet = record_series_column(ts, "jet_x");
    double fall = sqrt(2 * fmax(t->orifice_y - t->jet_y, 0.0) / t->g);
    double sum = 0;
    int k = 0;
    for (int i = 0; i < n && cjet >= 0 && fall > 0; i++) {
        double jx = record_series_get(ts, i, cjet);
        if (tt[i] - fall < t->t0 || tt[i] > t->t1 || !isfinite(jx))
            continue;
        int j = i;
        while (j > 0 && tt[j] > tt[i] - fall)
            j--;
        if (!(h[j] > 0))
            continue;
        double v = fabs(jx - t->wall_out) / fall;
        sum += v / sqrt(2 * t->g * h[j]);
        k++;
    }
    t->jet_rows = k;
    t->jet_range_ratio = k ? sum / k : NAN;
    /* The velocity coefficient: the jet's speed where it leaves against
     * sqrt(2 g h) of the head at that moment, and its angle, over the same
     * steady window. */
    int cspeed = record_series_column(ts, "jet_speed");
    int cangle = record_series_column(ts, "jet_angle");
    double ssum = 0, asum = 0;
    int ks = 0;
    for (int i = 0; i < n && cspeed >= 0 && cangle >= 0; i++) {
        double v = record_series_get(ts, i, cspeed), a = record_series_get(ts, i, cangle);
        if (tt[i] < t->t0 || tt[i] > t->t1 || !isfinite(v) || !isfinite(a) || !(h[i] > 0))
            continue;
        ssum += v / sqrt(2 * t->g * h[i]);
        asum += a;
        ks++;
    }
    t->jet_speed_ratio = ks ? ssum / ks : NAN;
    t->jet_angle = ks ? asum / ks : NAN;
out:
    free(tt);
    free(q);
    free(h);
}

void sph_tank_summary(const struct sph_tank *t, cJSON *root)
{
    if (!t->present)
        return;
    record_json_add(root, "discharge_coefficient_measured", t->cd_measured);
    record_json_add(root, "jet_speed_ratio", t->jet_speed_ratio);
    record_json_add(root, "jet_range_ratio", t->jet_range_ratio);
    record_json_add(root, "jet_angle", t->jet_angle);
    cJSON *w = cJSON_AddObjectToObject(root, "comparison_window");
    record_json_add(w, "t_start", t->t0);
    record_json_add(w, "t_end", t->t1);
    record_json_add(w, "rows", t->cd_rows);
    record_json_add(w, "jet_rows", t->jet_rows);
    record_json_add(w, "flow_window", t->flow_window);
    record_json_add(root, "head_at_opening", t->h0);
    record_json_add(root, "tank_section", t->S);
    record_json_add(root, "orifice_area", t->s);
    record_json_add(root, "t_empty_torricelli", t->opened ? t->open_at + tower_t_empty(&t->m)
                                                          : NAN);
    record_json_add(root, "jet_height", t->jet_y);
}
