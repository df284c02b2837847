/*
 * film.c - camera resolution, ground and HUD helpers shared by the films.
 */
#include "fluid/film.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fluid/overlay.h"
#include "fluid/plot.h"
#include "fluid/render.h"
#include "fluid/scene.h"

/* The largest part of the frame free of the read-out boxes for a picture
 * whose half extents on the view plane are hw x hh: every rectangle with
 * edges on the frame's or the boxes' edges (with a margin), kept if it
 * meets no box, scored by the scale the picture would get. */
static void free_rect(const double box[][4], int nb, int w, int h, double hw, double hh,
                      double margin, double out[4])
{
    double xs[2 + 2 * 4], ys[2 + 2 * 4];
    int nx = 0, ny = 0;
    xs[nx++] = 0, xs[nx++] = w, ys[ny++] = 0, ys[ny++] = h;
    for (int b = 0; b < nb; b++) {
        xs[nx++] = box[b][0] - margin, xs[nx++] = box[b][2] + margin;
        ys[ny++] = box[b][1] - margin, ys[ny++] = box[b][3] + margin;
    }
    double best = -1;
    out[0] = 0, out[1] = 0, out[2] = w, out[3] = h;
    for (int a = 0; a < nx; a++)
        for (int b = 0; b < nx; b++)
            for (int c = 0; c < ny; c++)
                for (int d = 0; d < ny; d++) {
                    double x0 = fmax(0, xs[a]), x1 = fmin(w, xs[b]);
                    double y0 = fmax(0, ys[c]), y1 = fmin(h, ys[d]);
                    if (x1 - x0 < 0.2 * w || y1 - y0 < 0.2 * h)
                        continue;
                    int clear = 1;
                    for (int k = 0; k < nb && clear; k++)
                        clear = x1 <= box[k][0] || x0 >= box[k][2] || y1 <= box[k][1] ||
                                y0 >= box[k][3];
                    if (!clear)
                        continue;
                    double score = fmin((x1 - x0) / hw, (y1 - y0) / hh);
                    if (score > best) {
                        best = score;
                        out[0] = x0, out[1] = y0, out[2] = x1, out[3] = y1;
                    }
                }
}

void film_camera(const struct scene *sc, const double bmin[3], const double bmax[3],
                 const double dir[3], const struct frame_hud *hud, struct render_camera *cam)
{
    const struct scene_camera *c = &sc->camera;
    int w = sc->render.width, h = sc->render.height;
    memset(cam, 0, sizeof *cam);
    memcpy(cam->up, c->up, sizeof cam->up);
    cam->fov_deg = c->fov;
    int ortho = c->projection == PROJ_ORTHOGRAPHIC ||
                (c->projection == PROJ_AUTO && sc->scene.dim == 2);
    double d2[3] = {0, 0, 1};
    const double *d = sc->scene.dim == 2 ? d2 : dir;
    int explicit_camera = !isnan(c->look_at[0]) || !isnan(c->position[0]);
    double aspect = (double)w / h;
    if (hud && sc->render.hud && !explicit_camera) {
        /* the automatic camera frames the scene in the part of the frame the
         * read-outs leave free */
        double box[4][4];
        int nb = overlay_boxes(hud, w, h, box, 4);
        double u[3] = {c->up[0], c->up[1], c->up[2]}, dn[3] = {d[0], d[1], d[2]}, sv[3], uv[3];
        double ln = sqrt(dn[0] * dn[0] + dn[1] * dn[1] + dn[2] * dn[2]);
        for (int i = 0; i < 3; i++)
            dn[i] /= ln;
        if (u[0] == 0 && u[1] == 0 && u[2] == 0)
            u[1] = 1;
        sv[0] = dn[1] * u[2] - dn[2] * u[1], sv[1] = dn[2] * u[0] - dn[0] * u[2],
        sv[2] = dn[0] * u[1] - dn[1] * u[0];
        uv[0] = sv[1] * dn[2] - sv[2] * dn[1], uv[1] = sv[2] * dn[0] - sv[0] * dn[2],
        uv[2] = sv[0] * dn[1] - sv[1] * dn[0];
        double hw = 0, hh = 0, ls = sqrt(sv[0] * sv[0] + sv[1] * sv[1] + sv[2] * sv[2]);
        double lu = sqrt(uv[0] * uv[0] + uv[1] * uv[1] + uv[2] * uv[2]);
        for (int i = 0; i < 3; i++) {
            double e = 0.5 * (bmax[i] - bmin[i]);
            hw += fabs(sv[i] / ls) * e;
            hh += fabs(uv[i] / lu) * e;
        }
        double r[4];
        free_rect(box, nb, w, h, fmax(hw, 1e-9), fmax(hh, 1e-9), fmax(10.0, h / 42.0) * 0.6, r);
        cam->view[0] = r[0] / w, cam->view[1] = r[1] / h;
        cam->view[2] = r[2] / w, cam->view[3] = r[3] / h;
        aspect = (r[2] - r[0]) / (r[3] - r[1]);
    }
    render_camera_frame_box(cam, bmin, bmax, d, ortho, aspect);
    if (cam->view[2] > cam->view[0]) {
        /* frame_box fits the bounding sphere: instead, the closest camera
         * (bisection on its distance, or on the orthographic height) whose
         * picture of the box's corners stays inside the free rectangle */
        double r[4] = {cam->view[0] * w, cam->view[1] * h, cam->view[2] * w, cam->view[3] * h};
        struct render_camera base = *cam;
        double lo = 0.2, hi = 5.0;
        for (int it = 0; it < 40; it++) {
            double k = 0.5 * (lo + hi);
            struct render_camera t = base;
            if (ortho) {
                t.half_height *= k;
            } else {
                for (int i = 0; i < 3; i++)
                    t.eye[i] = t.target[i] + k * (t.eye[i] - t.target[i]);
                t.znear *= k;
                t.zfar *= k;
            }
            int inside = 1;
            for (int q = 0; q < 8 && inside; q++) {
                double p[3] = {q & 1 ? bmax[0] : bmin[0], q & 2 ? bmax[1] : bmin[1],
                               q & 4 ? bmax[2] : bmin[2]}, px, py;
                render_camera_project(&t, w, h, p, &px, &py);
                inside = px >= r[0] && py >= r[1] && px <= r[2] && py <= r[3];
            }
            if (inside)
                hi = k;
            else
                lo = k;
        }
        double k = hi * 1.02; /* a little air around the corners */
        if (ortho) {
            cam->half_height = base.half_height * k;
        } else {
            for (int i = 0; i < 3; i++)
                cam->eye[i] = base.target[i] + k * (base.eye[i] - base.target[i]);
            cam->znear = base.znear * k;
            cam->zfar = base.zfar * k;
        }
    }
    if (!isnan(c->look_at[0]))
        memcpy(cam->target, c->look_at, sizeof cam->target);
    if (!isnan(c->position[0])) {
        memcpy(cam->eye, c->position, sizeof cam->eye);
        double dd = 0, rad = 0;
        for (int i = 0; i < 3; i++) {
            dd += (cam->eye[i] - cam->target[i]) * (cam->eye[i] - cam->target[i]);
            rad += 0.25 * (bmax[i] - bmin[i]) * (bmax[i] - bmin[i]);
        }
        dd = sqrt(dd);
        rad = sqrt(rad);
        cam->znear = fmax(1e-3, 0.01 * dd);
        cam->zfar = dd + 4 * rad + 1;
    }
}

void film_report_scene(struct render *r, const double bmin[3], const double bmax[3],
                       struct frame_hud *hud)
{
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    for (int k = 0; k < 8; k++) {
        double p[3] = {k & 1 ? bmax[0] : bmin[0], k & 2 ? bmax[1] : bmin[1],
                       k & 4 ? bmax[2] : bmin[2]};
        double px, py;
        render_project(r, p, &px, &py);
        x0 = fmin(x0, px), y0 = fmin(y0, py), x1 = fmax(x1, px), y1 = fmax(y1, py);
    }
    hud->has_scene = 1;
    hud->scene_box[0] = x0, hud->scene_box[1] = y0;
    hud->scene_box[2] = x1, hud->scene_box[3] = y1;
}

int film_ground(struct render *r, struct frame_hud *hud, double x0, double x1, double z0,
                double z1, double xref, double step)
{
    double q[4][3] = {{x0, 0, z0}, {x0, 0, z1}, {x1, 0, z1}, {x1, 0, z0}};
    const double ground[4] = {0.78, 0.80, 0.76, 1.0};
    if (render_draw_quad(r, q, ground))
        return -1;
    const double mark[4] = {0.35, 0.36, 0.33, 1.0};
    const double lab[3] = {0.15, 0.15, 0.15};
    int k = 0;
    float lift = (float)(0.002 * (x1 - x0)); /* above the ground, no depth fight */
    for (double x = xref; x <= x1 + 1e-9 && k < 200; x += step, k++) {
        float seg[6] = {(float)x, lift, (float)(0.5 * z1), (float)x, lift, (float)z1};
        if (k == 0)
            seg[2] = (float)z0;
        if (render_draw_lines(r, seg, 1, mark))
            return -1;
        if (hud && hud->nlabels < HUD_MAX_LABELS - 2) {
            double p[3] = {x, 0, z1}, px, py;
            render_project(r, p, &px, &py);
            char buf[32];
            snprintf(buf, sizeof buf, "%g m", x - xref);
            overlay_label(hud, px, py + 16, lab, buf);
        }
    }
    return 0;
}

void film_format_time(double t, char *buf, size_t cap)
{
    if (t < 60) {
        snprintf(buf, cap, "%.2f s", t);
        return;
    }
    long s = lround(t);
    snprintf(buf, cap, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
}
