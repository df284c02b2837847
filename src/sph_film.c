/*
 * sph_film.c - drawing SPH scenes.
 *
 * 2D scenes live in the plane z = 0 and are seen from +z through an
 * orthographic camera: each particle is a shaded disc of radius spacing/2,
 * and the walls are drawn as flat slabs behind them.  3D scenes use a
 * perspective camera that frames the domain.
 */
#include "fluid/sph_film.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/film.h"
#include "fluid/overlay.h"
#include "fluid/render.h"
#include "fluid/scene.h"
#include "fluid/sph.h"
#include "fluid/sph_tank.h"
#include "fluid/util.h"

struct sph_film {
    const struct scene *sc;
    struct render_camera cam;
    int have_camera;
    float *pos, *col;
    int cap;
    double cmin, cmax;
    int cmap;
    float *spray; /* 3D: the spray droplets drawn white */
    int spray_cap;
    /* the 2D surface: the splatted field, its colour, the image */
    float *field, *tint;
    uint8_t *img;
};

void sph_film_color_range(const struct scene *sc, const struct sph *s, double *lo, double *hi)
{
    double L = s->dom_hi[1] - s->dom_lo[1];
    double g = sqrt(s->prm.g[0] * s->prm.g[0] + s->prm.g[1] * s->prm.g[1] +
                    s->prm.g[2] * s->prm.g[2]);
    switch (sc->render.color_by) {
    case COLOR_SPEED:
        *lo = 0;
        *hi = sqrt(2 * g * L);
        break;
    case COLOR_PRESSURE:
        *lo = 0;
        *hi = s->prm.rho0 * g * L;
        break;
    case COLOR_DENSITY:
        *lo = 0.98 * s->prm.rho0;
        *hi = 1.02 * s->prm.rho0;
        break;
    default:
        *lo = 0;
        *hi = 1;
    }
    if (!(*hi > *lo))
        *hi = *lo + 1;
    if (!isnan(sc->render.color_min))
        *lo = sc->render.color_min;
    if (!isnan(sc->render.color_max))
        *hi = sc->render.color_max;
}

struct sph_film *sph_film_create(const struct scene *sc, const struct sph *s)
{
    struct sph_film *f = fluid_alloc(1, sizeof *f, "sph film");
    if (!f)
        return NULL;
    f->sc = sc;
    sph_film_color_range(sc, s, &f->cmin, &f->cmax);
    f->cmap = sc->render.color_by == COLOR_SPEED ? RENDER_CMAP_WATER : RENDER_CMAP_VIRIDIS;
    return f;
}

void sph_film_destroy(struct sph_film *f)
{
    if (!f)
        return;
    free(f->pos);
    free(f->col);
    free(f->spray);
    free(f->field);
    free(f->tint);
    free(f->img);
    free(f);
}

static const double glass[4] = {0.70, 0.84, 0.92, 0.14};
static const double edge[4] = {0.12, 0.18, 0.25, 1.0};
static const double solid[4] = {0.55, 0.53, 0.50, 1.0};
static const double none[4] = {0, 0, 0, 0};

/* In 2D, slabs are drawn as flat quads just behind the particle plane. */
static int slab(struct render *r, int dim, const double lo[3], const double hi[3],
                const double fill[4], double depth)
{
    if (dim == 3)
        return render_draw_box(r, lo, hi, fill, edge, 0);
    double z = -depth;
    double q[4][3] = {{lo[0], lo[1], z}, {hi[0], lo[1], z}, {hi[0], hi[1], z}, {lo[0], hi[1], z}};
    double f2[4] = {fill[0], fill[1], fill[2], 1.0};
    return render_draw_quad(r, q, f2);
}

static int draw_tank(struct render *r, const struct collider *c, int dim, double depth)
{
    double w = c->wall;
    double lo[3], hi[3];
    const double *fill = dim == 3 ? glass : solid;
    /* floor */
    for (int d = 0; d < 3; d++) {
        lo[d] = c->lo[d] - (d == 1 || dim == 3 ? w : 0);
        hi[d] = c->hi[d] + (d != 1 && dim == 3 ? w : 0);
    }
    if (dim == 2) {
        lo[0] = c->lo[0] - w;
        hi[0] = c->hi[0] + w;
        lo[2] = hi[2] = 0;
    }
    hi[1] = c->lo[1];
    if (slab(r, dim, lo, hi, fill, depth))
        return -1;
    /* side walls along x (at lo[0], hi[0]) and along z (3D) */
    for (int axis = 0; axis < (dim == 3 ? 3 : 1); axis += 2)
        for (int side = -1; side <= 1; side += 2) {
            for (int d = 0; d < 3; d++) {
                lo[d] = c->lo[d] - (dim == 3 && d != 1 ? w : 0);
                hi[d] = c->hi[d] + (dim == 3 && d != 1 ? w : 0);
            }
            if (dim == 2)
                lo[2] = hi[2] = 0;
            if (side < 0) {
                lo[axis] = c->lo[axis] - w;
                hi[axis] = c->lo[axis];
            } else {
                lo[axis] = c->hi[axis];
                hi[axis] = c->hi[axis] + w;
            }
            lo[1] = c->lo[1] - w;
            int orifice_here = axis == c->orifice_axis && side == c->orifice_side;
            if (orifice_here && dim == 2 && c->open) {
                /* the slot: two pieces, below and above it */
                double top = hi[1];
                hi[1] = c->orifice_y - c->orifice_r;
                if (slab(r, dim, lo, hi, fill, depth))
                    return -1;
                lo[1] = c->orifice_y + c->orifice_r;
                hi[1] = top;
            }
            if (slab(r, dim, lo, hi, fill, depth))
                return -1;
            if (orifice_here && dim == 3) {
                /* a dark ring marks the orifice on the outer face */
                float seg[6 * 32];
                int b = axis == 0 ? 2 : 0;
                double mid = 0.5 * (c->lo[b] + c->hi[b]);
                double face = side > 0 ? hi[axis] + 1e-4 : lo[axis] - 1e-4;
                for (int k = 0; k < 32; k++)
                    for (int e = 0; e < 2; e++) {
                        double a = 2 * M_PI * (k + e) / 32;
                        double p[3];
                        p[axis] = face;
                        p[1] = c->orifice_y + c->orifice_r * sin(a);
                        p[b] = mid + c->orifice_r * cos(a);
                        for (int d = 0; d < 3; d++)
                            seg[6 * k + 3 * e + d] = (float)p[d];
                    }
                const double ring[4] = {0.05, 0.05, 0.1, 1};
                if (render_draw_lines(r, seg, 32, ring))
                    return -1;
            }
        }
    return 0;
}

static int draw_cylinder(struct render *r, const struct collider *c, const double fill[4])
{
    enum { N = 48 };
    float tri[N * 4 * 9];
    int t = 0;
    double y0 = c->c[1], y1 = c->c[1] + c->height;
    for (int k = 0; k < N; k++) {
        double a0 = 2 * M_PI * k / N, a1 = 2 * M_PI * (k + 1) / N;
        double x0 = c->c[0] + c->radius * cos(a0), z0 = c->c[2] + c->radius * sin(a0);
        double x1 = c->c[0] + c->radius * cos(a1), z1 = c->c[2] + c->radius * sin(a1);
        double q[4][3] = {{x0, y0, z0}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z0}};
        static const int idx[6] = {0, 1, 2, 0, 2, 3};
        for (int i = 0; i < 6; i++)
            for (int d = 0; d < 3; d++)
                tri[9 * t + 3 * (i % 3) + d + (i >= 3 ? 9 : 0)] = (float)q[idx[i]][d];
        t += 2;
        double cap[3][3] = {{c->c[0], y1, c->c[2]}, {x0, y1, z0}, {x1, y1, z1}};
        for (int i = 0; i < 3; i++)
            for (int d = 0; d < 3; d++)
                tri[9 * t + 3 * i + d] = (float)cap[i][d];
        t++;
    }
    return render_draw_triangles(r, tri, (size_t)t, fill);
}

static int draw_colliders(struct render *r, const struct sph *s)
{
    int dim = s->prm.dim;
    double depth = 2 * s->prm.spacing;
    for (int i = 0; i < s->ncol; i++) {
        const struct collider *c = &s->col[i];
        switch (c->shape) {
        case SHAPE_TANK:
            if (draw_tank(r, c, dim, depth))
                return -1;
            break;
        case SHAPE_BOX:
            if (c->inside) {
                double lo[3] = {c->lo[0], c->lo[1], dim == 3 ? c->lo[2] : -depth};
                double hi[3] = {c->hi[0], c->hi[1], dim == 3 ? c->hi[2] : -depth};
                if (dim == 3 ? render_draw_box(r, lo, hi, glass, edge, 0)
                             : render_draw_box(r, lo, hi, none, edge, 0))
                    return -1;
            } else if (slab(r, dim, c->lo, c->hi, solid, depth)) {
                return -1;
            }
            break;
        case SHAPE_SPHERE: {
            float p[3] = {(float)c->c[0], (float)c->c[1], dim == 3 ? (float)c->c[2] : (float)-depth};
            if (!c->inside) {
                if (render_draw_spheres(r, p, NULL, c->radius, NULL, solid, 1))
                    return -1;
            } else {
                float seg[6 * 64];
                for (int k = 0; k < 64; k++)
                    for (int e = 0; e < 2; e++) {
                        double a = 2 * M_PI * (k + e) / 64;
                        seg[6 * k + 3 * e] = (float)(c->c[0] + c->radius * cos(a));
                        seg[6 * k + 3 * e + 1] = (float)(c->c[1] + c->radius * sin(a));
                        seg[6 * k + 3 * e + 2] = p[2];
                    }
                if (render_draw_lines(r, seg, 64, edge))
                    return -1;
            }
            break;
        }
        case SHAPE_CYLINDER:
            if (dim == 3) {
                if (draw_cylinder(r, c, c->inside ? glass : solid))
                    return -1;
            } else {
                double lo[3] = {c->c[0] - c->radius, c->c[1], 0};
                double hi[3] = {c->c[0] + c->radius, c->c[1] + c->height, 0};
                if (slab(r, dim, lo, hi, c->inside ? glass : solid, depth))
                    return -1;
            }
            break;
        case SHAPE_PLANE: {
            /* a square of the domain's size centred on the foot of the domain
             * centre, spanned by two tangents */
            double ctr[3], ext = 0;
            for (int d = 0; d < 3; d++) {
                ctr[d] = 0.5 * (s->dom_lo[d] + s->dom_hi[d]);
                ext = fmax(ext, s->dom_hi[d] - s->dom_lo[d]);
            }
            double dist = -c->d;
            for (int d = 0; d < dim; d++)
                dist += c->n[d] * ctr[d];
            for (int d = 0; d < dim; d++)
                ctr[d] -= dist * c->n[d];
            double t1[3], t2[3];
            if (dim == 2) {
                /* a strip across the whole view (the camera frames more than
                 * the domain: 0.75 of it left the plate of sessile_drop_2d
                 * ending mid-picture), 0.0375 of the domain thick */
                double a[3] = {-c->n[1], c->n[0], 0};
                double L = 4 * ext, w = 0.0375 * ext;
                double q[4][3] = {{ctr[0] - L * a[0], ctr[1] - L * a[1], -depth},
                                  {ctr[0] + L * a[0], ctr[1] + L * a[1], -depth},
                                  {ctr[0] + L * a[0] - w * c->n[0],
                                   ctr[1] + L * a[1] - w * c->n[1], -depth},
                                  {ctr[0] - L * a[0] - w * c->n[0],
                                   ctr[1] - L * a[1] - w * c->n[1], -depth}};
                if (render_draw_quad(r, q, solid))
                    return -1;
                break;
            }
            double up[3] = {fabs(c->n[1]) < 0.9 ? 0 : 1, fabs(c->n[1]) < 0.9 ? 1 : 0, 0};
            t1[0] = c->n[1] * up[2] - c->n[2] * up[1];
            t1[1] = c->n[2] * up[0] - c->n[0] * up[2];
            t1[2] = c->n[0] * up[1] - c->n[1] * up[0];
            double l = sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
            for (int d = 0; d < 3; d++)
                t1[d] /= l;
            t2[0] = c->n[1] * t1[2] - c->n[2] * t1[1];
            t2[1] = c->n[2] * t1[0] - c->n[0] * t1[2];
            t2[2] = c->n[0] * t1[1] - c->n[1] * t1[0];
            double L = 0.75 * ext, q[4][3];
            for (int k = 0; k < 4; k++) {
                double a = (k == 1 || k == 2) ? L : -L, b = (k >= 2) ? L : -L;
                for (int d = 0; d < 3; d++)
                    q[k][d] = ctr[d] + a * t1[d] + b * t2[d] - 1e-3 * L * c->n[d];
            }
            const double floor_rgba[4] = {0.78, 0.80, 0.76, 1};
            if (render_draw_quad(r, q, floor_rgba))
                return -1;
            break;
        }
        }
    }
    for (int k = 0; k < s->nsinks; k++) {
        double lo[3], hi[3];
        for (int d = 0; d < 3; d++) {
            lo[d] = d < dim ? s->sink_lo[k][d] : -depth;
            hi[d] = d < dim ? s->sink_hi[k][d] : -depth;
        }
        const double sink[4] = {0.85, 0.3, 0.25, 0.12}, sedge[4] = {0.6, 0.15, 0.1, 1};
        if (render_draw_box(r, lo, hi, dim == 3 ? sink : none, sedge, 0))
            return -1;
    }
    return 0;
}

/* The perfect-fluid prediction over a tank: the free surface at the
 * Torricelli level and the jet parabola for v = sqrt(2 g h). */
static int draw_prediction(struct render *r, const struct sph *s, const struct sph_tank *t)
{
    double hl = sph_tank_torricelli_level(t, s->t);
    if (!isfinite(hl))
        return 0;
    int dim = s->prm.dim;
    const double line[4] = {0.95, 0.35, 0.05, 1};
    double zf = dim == 3 ? 0.5 * (t->lo[2] + t->hi[2]) : 2 * s->prm.spacing;
    float seg[6 * 130];
    int n = 0;
    /* surface line across the tank (3D: around it at mid depth and across) */
    float sl[6] = {(float)t->lo[0], (float)hl, (float)zf, (float)t->hi[0], (float)hl, (float)zf};
    memcpy(seg, sl, sizeof sl);
    n++;
    if (dim == 3) {
        float s2[6] = {(float)(0.5 * (t->lo[0] + t->hi[0])), (float)hl, (float)t->lo[2],
                       (float)(0.5 * (t->lo[0] + t->hi[0])), (float)hl, (float)t->hi[2]};
        memcpy(seg + 6, s2, sizeof s2);
        n++;
    }
    double h = hl - t->orifice_y;
    double v = sqrt(2 * t->g * fmax(h, 0));
    if (v > 1e-6) {
        /* down to the ground: the highest upward-facing plane below the
         * orifice, else the bottom of the domain */
        double ymin = s->dom_lo[1];
        for (int c = 0; c < s->ncol; c++) {
            const struct collider *cc = &s->col[c];
            if (cc->shape == SHAPE_PLANE && cc->n[1] > 0.99 && cc->d < t->orifice_y)
                ymin = fmax(ymin, cc->d / cc->n[1]);
        }
        double T = sqrt(2 * fmax(t->orifice_y - ymin, 0) / t->g);
        int b = t->axis == 0 ? 2 : 0;
        double mid = dim == 3 ? 0.5 * (t->lo[b] + t->hi[b]) : 0;
        for (int k = 0; k < 120; k++) {
            for (int e = 0; e < 2; e++) {
                double tau = T * (k + e) / 120.0;
                double p[3];
                p[t->axis] = t->wall_out + t->side * v * tau;
                p[1] = t->orifice_y - 0.5 * t->g * tau * tau;
                if (dim == 3)
                    p[b] = mid;
                else
                    p[2] = zf;
                for (int d = 0; d < 3; d++)
                    seg[6 * n + 3 * e + d] = (float)p[d];
            }
            n++;
        }
    }
    return render_draw_lines(r, seg, (size_t)n, line);
}

static float *spray_grow(struct sph_film *f, int n)
{
    if (n <= f->spray_cap)
        return f->spray;
    int cap = f->spray_cap ? 2 * f->spray_cap : 256;
    while (cap < n)
        cap *= 2;
    float *p = realloc(f->spray, (size_t)cap * 3 * sizeof *p);
    if (!p)
        return NULL;
    f->spray_cap = cap;
    return p;
}

/* The 2D surface (render.style = surface): every particle splats
 * w = (1 - d^2 / R^2)^3, R = SURF_RADIUS spacings, into a field on the
 * frame's pixels (with its colour, weighted alike); the liquid is where the
 * field passes SURF_LEVEL, drawn as one filled region with an antialiased
 * edge and a light band along its free surface.  With R = 1.5 s and the
 * level 0.5 an isolated particle still shows, as a droplet of 0.68 s radius,
 * and a flat surface sits 0.24 s (half a particle radius) beyond the last
 * row's spheres; inside a lattice the field is 1.69 and nowhere below 1.88
 * between particles, so the inside has no holes. */
#define SURF_RADIUS 1.5
#define SURF_LEVEL 0.5

static int draw_surface_2d(struct sph_film *f, struct render *r, const struct sph *s)
{
    const struct scene *sc = f->sc;
    const int W = sc->render.width, H = sc->render.height;
    const size_t np = (size_t)W * (size_t)H;
    if (!f->field) {
        f->field = fluid_alloc(np, sizeof *f->field, "surface field");
        f->tint = fluid_alloc(np * 3, sizeof *f->tint, "surface field");
        f->img = fluid_alloc(np, 4, "surface image");
        if (!f->field || !f->tint || !f->img)
            return -1;
    }
    memset(f->field, 0, np * sizeof *f->field);
    memset(f->tint, 0, np * 3 * sizeof *f->tint);
    const struct sph_particles *P = &s->P;
    const double R = SURF_RADIUS * s->prm.spacing * render_pixels_per_metre(r, 1.0);
    const double R2 = R * R;
    const int tinted = sc->render.color_by != COLOR_NONE;
    for (int i = 0; i < P->n; i++) {
        double p[3] = {P->x[i], P->y[i], P->z[i]}, px, py;
        render_project(r, p, &px, &py);
        int x0 = (int)floor(px - R), x1 = (int)ceil(px + R);
        int y0 = (int)floor(py - R), y1 = (int)ceil(py + R);
        x0 = x0 < 0 ? 0 : x0, y0 = y0 < 0 ? 0 : y0;
        x1 = x1 >= W ? W - 1 : x1, y1 = y1 >= H ? H - 1 : y1;
        const float *c = f->col + 3 * i;
        for (int y = y0; y <= y1; y++) {
            double dy = y + 0.5 - py;
            for (int x = x0; x <= x1; x++) {
                double dx = x + 0.5 - px, q = (dx * dx + dy * dy) / R2;
                if (q >= 1)
                    continue;
                float w = (float)((1 - q) * (1 - q) * (1 - q));
                size_t k = (size_t)y * (size_t)W + (size_t)x;
                f->field[k] += w;
                if (tinted) {
                    f->tint[3 * k] += w * c[0];
                    f->tint[3 * k + 1] += w * c[1];
                    f->tint[3 * k + 2] += w * c[2];
                }
            }
        }
    }
    const float water[3] = {0.10f, 0.38f, 0.74f}, foam[3] = {0.80f, 0.90f, 0.98f};
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < np; k++) {
        float phi = f->field[k];
        uint8_t *o = f->img + 4 * k;
        if (phi < SURF_LEVEL - 0.06f) {
            o[0] = o[1] = o[2] = o[3] = 0;
            continue;
        }
        float col[3];
        for (int c = 0; c < 3; c++)
            col[c] = tinted ? 0.4f * water[c] + 0.6f * f->tint[3 * k + c] / phi : water[c];
        /* the band near the level: the free surface (and spray) lit */
        float e = (phi - SURF_LEVEL) / 0.45f;
        e = e < 0 ? 0 : e > 1 ? 1 : e;
        float lit = (1 - e) * (1 - e) * 0.75f;
        float a = (phi - (SURF_LEVEL - 0.06f)) / 0.12f; /* antialiased edge */
        a = a > 1 ? 1 : a;
        o[0] = (uint8_t)(255 * (col[2] + (foam[2] - col[2]) * lit)); /* BGRA */
        o[1] = (uint8_t)(255 * (col[1] + (foam[1] - col[1]) * lit));
        o[2] = (uint8_t)(255 * (col[0] + (foam[0] - col[0]) * lit));
        o[3] = (uint8_t)(255 * 0.94f * a);
    }
    return render_draw_image(r, f->img);
}

int sph_film_style(const struct scene *sc)
{
    int st = sc->render.style;
    if (st == STYLE_AUTO)
        st = STYLE_SURFACE;
    return st;
}

int sph_film_draw(struct sph_film *f, struct render *r, struct frame_hud *hud,
                  const struct sph *s, const struct sph_tank *tank)
{
    const struct scene *sc = f->sc;
    int dim = s->prm.dim;
    const struct sph_particles *P = &s->P;
    int by = sc->render.color_by;
    /* HUD */
    struct sph_stats st;
    sph_stats(s, sc->probe.present ? sc->probe.min : NULL, sc->probe.present ? sc->probe.max : NULL,
              &st);
    snprintf(hud->title, sizeof hud->title, "%s - SPH (%s), %dD", sc->scene.name,
             sc->fluid.solver == SPH_DFSPH ? "DFSPH, incompressible" : "Mueller, weakly compressible",
             dim);
    overlay_line(hud, "t = %.3f s   (%ld steps, dt %.2e s)", s->t, s->steps, s->dt_last);
    overlay_line(hud, "particles %d   removed %ld", P->n, s->removed_domain + s->removed_sink);
    overlay_line(hud, "density error max %.2f%%  mean %.2f%%", 100 * st.density_error_max,
                 100 * st.density_error_mean);
    if (s->prm.solver == SPH_DFSPH) /* what the pressure solve reached this step */
        overlay_line(hud, "compression %.3f%% after %d + %d iterations",
                     100 * s->dfsph.density_error, s->dfsph.density_iterations,
                     s->dfsph.divergence_iterations);
    overlay_line(hud, "front x = %.3f m   v max = %.2f m/s", st.front_x, st.v_max);
    /* the liquid's own properties where they are the point of the scene */
    if (s->visc.implicit || s->prm.sigma > 0 || s->mu_max != s->prm.mu) {
        char mu[64] = "", sig[48] = "";
        if (s->mu_max != s->prm.mu)
            snprintf(mu, sizeof mu, "mu %g to %g Pa s", s->prm.mu, s->mu_max);
        else
            snprintf(mu, sizeof mu, "mu %g Pa s", s->mu_max);
        if (s->prm.sigma > 0)
            snprintf(sig, sizeof sig, "   sigma %g N/m", s->prm.sigma);
        if (s->visc.implicit)
            overlay_line(hud, "%s (implicit, %d iterations)%s", mu, s->visc.iterations, sig);
        else
            overlay_line(hud, "%s%s", mu, sig);
    }
    if (tank && tank->present) {
        overlay_line(hud, "level %.3f m   Torricelli %.3f m", tank->level,
                     sph_tank_torricelli_level(tank, s->t));
        double q = sph_tank_recent_flow(tank);
        double hh = tank->level - tank->orifice_y;
        double qi = hh > 0 ? tank->s * sqrt(2 * tank->g * hh) : NAN;
        overlay_line(hud, "flow %.3g %s   ideal %.3g   ratio %.2f", q,
                     dim == 3 ? "m^3/s" : "m^2/s", qi, q / qi);
        double js = tank->jet_speed_now;
        if (s->t >= tank->open_at && isfinite(js) && hh > 0)
            overlay_line(hud, "jet %.2f m/s = %.2f x sqrt(2 g h), %.0f deg down", js,
                         js / sqrt(2 * tank->g * hh), tank->jet_angle_now);
        if (s->t < tank->open_at)
            overlay_line(hud, "orifice closed until t = %.2f s (settling)", tank->open_at);
    } else if (sc->probe.present) {
        overlay_line(hud, "level %.3f m", st.level);
    }
    if (by != COLOR_NONE) {
        hud->has_colorbar = 1;
        hud->colormap = f->cmap;
        hud->cmin = f->cmin;
        hud->cmax = f->cmax;
        snprintf(hud->clabel, sizeof hud->clabel, "%s",
                 by == COLOR_SPEED ? "speed (m/s)" : by == COLOR_PRESSURE ? "pressure (Pa)"
                                                                          : "density (kg/m^3)");
    }
    double lo[3], hi[3];
    for (int d = 0; d < 3; d++) {
        lo[d] = d < dim ? s->dom_lo[d] : -s->prm.spacing;
        hi[d] = d < dim ? s->dom_hi[d] : s->prm.spacing;
    }
    if (!f->have_camera) {
        double dir[3] = {0.55, 0.5, 1.0};
        film_camera(sc, lo, hi, dir, hud, &f->cam);
        f->have_camera = 1;
    }
    render_set_camera(r, &f->cam);
    film_report_scene(r, lo, hi, hud);
    render_begin(r, sc->render.background);
    if (draw_colliders(r, s))
        return -1;
    if (P->n > f->cap) {
        int cap = P->n + P->n / 4 + 16;
        float *p = realloc(f->pos, (size_t)cap * 3 * sizeof *p);
        if (!p)
            return -1;
        f->pos = p;
        float *c = realloc(f->col, (size_t)cap * 3 * sizeof *c);
        if (!c)
            return -1;
        f->col = c;
        f->cap = cap;
    }
    double span = f->cmax - f->cmin;
    for (int i = 0; i < P->n; i++) {
        f->pos[3 * i] = (float)P->x[i];
        f->pos[3 * i + 1] = (float)P->y[i];
        f->pos[3 * i + 2] = (float)P->z[i];
        double v = 0;
        if (by == COLOR_SPEED)
            v = sqrt(P->vx[i] * P->vx[i] + P->vy[i] * P->vy[i] + P->vz[i] * P->vz[i]);
        else if (by == COLOR_PRESSURE)
            v = P->p[i];
        else if (by == COLOR_DENSITY)
            v = P->rho[i];
        render_colormap(f->cmap, by == COLOR_NONE ? 0.25 : (v - f->cmin) / span, f->col + 3 * i);
    }
    if (sph_film_style(sc) == STYLE_SURFACE && dim == 2) {
        if (draw_surface_2d(f, r, s))
            return -1;
    } else if (sph_film_style(sc) == STYLE_SURFACE) {
        /* only the particles that can be seen: those short of a full set of
         * fluid neighbours (the free surface, the walls seen through the
         * glass, spray); the inside of the body is hidden behind them, and
         * on llvmpipe each point costs as much as its pixels */
        const double full = 1.05 * s->lattice_neighbours, spray = 0.2 * s->lattice_neighbours;
        int m = 0, ns = 0;
        for (int i = 0; i < P->n; i++) {
            if (s->t > 0 && sph_support(s, i) < spray) {
                /* spray: a particle nearly alone in the air is a white droplet,
                 * not part of the body (foam and spray of the issue) */
                float *grown = spray_grow(f, ns + 1);
                if (!grown)
                    return -1;
                f->spray = grown;
                memcpy(f->spray + 3 * ns, f->pos + 3 * i, 3 * sizeof *f->pos);
                ns++;
                continue;
            }
            if (P->nnb[i] < full) { /* (before the first step nnb is 0: all drawn) */
                memmove(f->pos + 3 * m, f->pos + 3 * i, 3 * sizeof *f->pos);
                memmove(f->col + 3 * m, f->col + 3 * i, 3 * sizeof *f->col);
                m++;
            }
        }
        const double foam[3] = {0.93, 0.96, 1.0};
        if (ns && render_draw_spheres(r, f->spray, NULL, s->prm.radius, NULL, foam,
                                      (size_t)ns))
            return -1;
        /* spheres of 1.5 radii close the gaps of a disordered surface layer
         * (0.25 spacings of bloat, which the smoothing rounds off) */
        if (render_draw_fluid(r, f->pos, 1.5 * s->prm.radius, by == COLOR_NONE ? NULL : f->col,
                              (size_t)m))
            return -1;
    } else if (render_draw_spheres(r, f->pos, NULL, s->prm.radius, f->col, NULL, (size_t)P->n)) {
        return -1;
    }
    if (tank && tank->present && draw_prediction(r, s, tank))
        return -1;

    return 0;
}
