/*
 * tower_film.c - the water tower drawn with the renderer.
 *
 * World frame: y up, the ground is y = 0, the tank is centred on x = z = 0
 * and the orifice sits in its +x wall at height y0, so the jet flies along
 * +x in the x-y plane.  The tank floor is at the bottom of the orifice.
 *
 * The jet: a drop seen at time t left the orifice tau seconds earlier with
 * the speed of that instant, v(t - tau), and has since followed
 *     x = L/2 + v tau,   y = y0 - g tau^2 / 2
 * (ballistic, no drag).  Drops are placed at equal arc length along the
 * flight.  Over one flight (under a second) v barely changes, so this is the
 * quasi-steady jet of the instant, drawn at its real shape whatever the time
 * lapse.  Drops are drawn at least a few pixels wide so a 2 cm jet stays
 * visible in a 10 m scene.
 */
#include "fluid/tower_film.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/film.h"
#include "fluid/overlay.h"
#include "fluid/plot.h"
#include "fluid/render.h"
#include "fluid/scene.h"
#include "fluid/tower.h"
#include "fluid/util.h"

#define MAX_DROPS 4000

struct tower_film {
    const struct scene *sc;
    struct tower_model m;
    double t_end;
    double L, r_orifice, y_floor, y_top;
    double D0, extent, r_drop;
    int have_camera;
    struct render_camera cam;
    /* Inset: h(t) of the ODE, in time units of tunit. */
    double *it, *ih;
    int n;
    double tunit;
    const char *tlabel;
    float *drops; /* 3 * MAX_DROPS */
};

struct tower_film *tower_film_create(const struct scene *sc, const struct tower_model *m,
                                     double t_end, const struct tower_solution *sol)
{
    struct tower_film *f = fluid_alloc(1, sizeof *f, "tower film");
    if (!f)
        return NULL;
    f->sc = sc;
    f->m = *m;
    f->t_end = t_end;
    f->L = sqrt(m->S);
    f->r_orifice = sqrt(m->s / M_PI);
    f->y_floor = fmax(0.0, m->y0 - f->r_orifice);
    f->y_top = m->y0 + 1.12 * m->H + f->r_orifice;
    f->D0 = tower_jet_range(m, m->H);
    f->extent = fmax(f->y_top, f->L + f->D0);
    f->r_drop = fmax(f->r_orifice, 0.0042 * f->extent);
    f->n = sol->n;
    f->it = fluid_alloc((size_t)sol->n, sizeof(double), "inset");
    f->ih = fluid_alloc((size_t)sol->n, sizeof(double), "inset");
    f->drops = fluid_alloc(3 * MAX_DROPS, sizeof(float), "jet drops");
    if (!f->it || !f->ih || !f->drops) {
        tower_film_destroy(f);
        return NULL;
    }
    f->tunit = t_end > 3 * 3600 ? 3600 : t_end > 300 ? 60 : 1;
    f->tlabel = f->tunit == 3600 ? "t (h)" : f->tunit == 60 ? "t (min)" : "t (s)";
    for (int i = 0; i < sol->n; i++) {
        f->it[i] = sol->t[i] / f->tunit;
        f->ih[i] = sol->h[i];
    }
    return f;
}

void tower_film_destroy(struct tower_film *f)
{
    if (!f)
        return;
    free(f->it);
    free(f->ih);
    free(f->drops);
    free(f);
}

static int draw_tower(struct tower_film *f, struct render *r)
{
    double L = f->L, yf = f->y_floor;
    double leg = 0.06 * L, slab = fmin(0.05 * L, 0.6 * yf);
    const double steel[4] = {0.42, 0.40, 0.38, 1}, none[4] = {0, 0, 0, 0};
    const double brace[4] = {0.30, 0.29, 0.27, 1};
    if (yf <= 0)
        return 0;
    for (int i = 0; i < 4; i++) {
        double sx = (i & 1) ? 1 : -1, sz = (i & 2) ? 1 : -1;
        double lo[3] = {sx * 0.5 * L * 0.9 - leg / 2, 0, sz * 0.5 * L * 0.9 - leg / 2};
        double hi[3] = {lo[0] + leg, yf - slab, lo[2] + leg};
        if (render_draw_box(r, lo, hi, steel, none, 0))
            return -1;
    }
    double lo[3] = {-0.5 * L, yf - slab, -0.5 * L}, hi[3] = {0.5 * L, yf, 0.5 * L};
    if (render_draw_box(r, lo, hi, steel, none, 0))
        return -1;
    /* Cross bracing on each side, in bays of about L tall. */
    int bays = (int)fmax(1, round((yf - slab) / (0.8 * L)));
    double a = 0.45 * L, bay = (yf - slab) / bays;
    float seg[6 * 8 * 64];
    int ns = 0;
    for (int b = 0; b < bays && b < 64; b++) {
        double y0 = b * bay, y1 = (b + 1) * bay;
        double c[4][2] = {{-a, -a}, {a, -a}, {a, a}, {-a, a}};
        for (int s = 0; s < 4; s++) {
            const double *p = c[s], *q = c[(s + 1) % 4];
            float v[12] = {(float)p[0], (float)y0, (float)p[1], (float)q[0], (float)y1, (float)q[1],
                           (float)q[0], (float)y0, (float)q[1], (float)p[0], (float)y1, (float)p[1]};
            memcpy(seg + 6 * ns, v, sizeof v);
            ns += 2;
        }
    }
    return render_draw_lines(r, seg, (size_t)ns, brace);
}

int tower_film_draw(struct tower_film *f, struct render *r, struct frame_hud *hud, double t,
                    double h)
{
    const struct tower_model *m = &f->m;
    const struct scene *sc = f->sc;
    double L = f->L;
    /* HUD first: the camera keeps the scene out of its boxes */
    char tb[32];
    film_format_time(t, tb, sizeof tb);
    snprintf(hud->title, sizeof hud->title, "Water tower - %s (perfect fluid)", sc->scene.name);
    double lapse = f->t_end / sc->render.video_seconds;
    overlay_line(hud, "t = %s   (time lapse x%.0f)", tb, lapse);
    overlay_line(hud, "h = %.3f m above the orifice (H = %.3g m)", h, m->H);
    overlay_line(hud, "v = %.3f m/s    Q = %.3f L/s", tower_jet_speed(m, h),
                 tower_flow(m, h) * 1000);
    overlay_line(hud, "range D = %.3f m   (D0 = %.3f m)", tower_jet_range(m, h), f->D0);
    if (m->P > 0)
        overlay_line(hud, "added pressure P = %.3g bar", m->P / 1e5);
    if (m->cd != 1 || m->cv != 1)
        overlay_line(hud, "Cd = %.3g   Cv = %.3g", m->cd, m->cv);
    hud->has_inset = 1;
    memset(&hud->inset, 0, sizeof hud->inset);
    hud->inset_series[0] = (struct plot_series){f->it, f->ih, f->n, NULL, {0.0, 0.447, 0.698},
                                                0, 2};
    hud->inset.title = "level h(t)";
    hud->inset.xlabel = f->tlabel;
    hud->inset.ylabel = "h (m)";
    hud->inset.nseries = 1;
    hud->inset.xmin = 0;
    hud->inset.xmax = f->t_end / f->tunit;
    hud->inset.ymin = 0;
    hud->inset.ymax = NAN;
    hud->inset.marker = 1;
    hud->inset.mx = t / f->tunit;
    hud->inset.my = h;
    /* the tower, the jet's reach, and the ground's distance marks in front
     * (with room below them for their labels) */
    double mark = plot_nice_step(0, f->D0 + 0.5 * L, 8);
    double bmin[3] = {-0.5 * L - 0.3, -0.08 * (f->y_top + L), -0.5 * L};
    double bmax[3] = {0.5 * L + f->D0 + 0.6, f->y_top, 0.5 * L + 2 * mark};
    if (!f->have_camera) {
        double dir[3] = {0.12, 0.22, 1};
        film_camera(sc, bmin, bmax, dir, hud, &f->cam);
        f->have_camera = 1;
    }
    render_set_camera(r, &f->cam);
    film_report_scene(r, bmin, bmax, hud);
    render_begin(r, sc->render.background);

    double step = plot_nice_step(0, f->D0 + 0.5 * L, 8);
    double gx1 = 0.5 * L + f->D0 + 2 * step;
    if (film_ground(r, hud, -0.5 * L - 2 * step, gx1, -0.5 * L - 2 * step, 0.5 * L + 2 * step,
                    0.5 * L, step))
        return -1;
    if (draw_tower(f, r))
        return -1;

    /* Water: a translucent blue body from the floor to the level. */
    double top = m->y0 + h;
    if (top > f->y_floor + 1e-6) {
        double e = 0.004 * L;
        double lo[3] = {-0.5 * L + e, f->y_floor + e, -0.5 * L + e};
        double hi[3] = {0.5 * L - e, top, 0.5 * L - e};
        const double water[4] = {0.16, 0.45, 0.85, 0.55}, surf[4] = {0.05, 0.25, 0.6, 0.9};
        if (render_draw_box(r, lo, hi, water, surf, 0))
            return -1;
    }
    /* The orifice: a dark ring on the +x wall. */
    {
        float seg[6 * 32];
        double ro = fmax(f->r_orifice, 0.6 * f->r_drop);
        for (int i = 0; i < 32; i++) {
            double a0 = 2 * M_PI * i / 32, a1 = 2 * M_PI * (i + 1) / 32;
            float v[6] = {(float)(0.5 * L + 0.002), (float)(m->y0 + ro * sin(a0)),
                          (float)(ro * cos(a0)),    (float)(0.5 * L + 0.002),
                          (float)(m->y0 + ro * sin(a1)), (float)(ro * cos(a1))};
            memcpy(seg + 6 * i, v, sizeof v);
        }
        const double ring[4] = {0.05, 0.05, 0.08, 1};
        if (render_draw_lines(r, seg, 32, ring))
            return -1;
    }
    /* The jet. */
    double v_now = tower_jet_speed(m, h);
    double g = m->g;
    int nd = 0;
    if (v_now > 1e-3 && (h > 0 || m->P > 0)) {
        double tau = 0, ds = 1.1 * f->r_drop;
        while (nd < MAX_DROPS) {
            double v = tower_jet_speed(m, tower_level_exact(m, fmax(0.0, t - tau)));
            double x = 0.5 * L + v * tau, y = m->y0 - 0.5 * g * tau * tau;
            if (y < f->r_drop * 0.5)
                break;
            f->drops[3 * nd] = (float)x;
            f->drops[3 * nd + 1] = (float)y;
            f->drops[3 * nd + 2] = 0;
            nd++;
            double speed = sqrt(v * v + g * g * tau * tau);
            tau += ds / fmax(speed, 1e-3);
        }
        const double blue[3] = {0.13, 0.42, 0.86};
        if (render_draw_spheres(r, f->drops, NULL, f->r_drop, NULL, blue, (size_t)nd))
            return -1;
    }
    /* Landing marks: now (red) and at the start (faint). */
    double D = tower_jet_range(m, h);
    double mk = 2.2 * f->r_drop;
    for (int k = 0; k < 2; k++) {
        double x = 0.5 * L + (k ? f->D0 : D);
        double q[4][3] = {{x - mk, 0.004, -mk * 3}, {x - mk, 0.004, mk * 3},
                          {x + mk, 0.004, mk * 3}, {x + mk, 0.004, -mk * 3}};
        const double now[4] = {0.85, 0.12, 0.1, 1}, start[4] = {0.85, 0.12, 0.1, 0.3};
        if ((k == 0 && v_now > 1e-3) || k == 1)
            if (render_draw_quad(r, q, k ? start : now))
                return -1;
    }
    /* Glass tank: translucent walls, dark edges; a lid when pressurised. */
    {
        double lo[3] = {-0.5 * L, f->y_floor, -0.5 * L}, hi[3] = {0.5 * L, f->y_top, 0.5 * L};
        const double glass[4] = {0.70, 0.85, 0.92, 0.16}, edge[4] = {0.10, 0.16, 0.22, 1};
        if (render_draw_box(r, lo, hi, glass, edge, m->P <= 0))
            return -1;
    }

    return 0;
}
