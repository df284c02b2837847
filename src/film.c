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

void film_camera(const struct scene *sc, const double bmin[3], const double bmax[3],
                 const double dir[3], double aspect, struct render_camera *cam)
{
    const struct scene_camera *c = &sc->camera;
    memset(cam, 0, sizeof *cam);
    memcpy(cam->up, c->up, sizeof cam->up);
    cam->fov_deg = c->fov;
    int ortho = c->projection == PROJ_ORTHOGRAPHIC ||
                (c->projection == PROJ_AUTO && sc->scene.dim == 2);
    double d2[3] = {0, 0, 1};
    render_camera_frame_box(cam, bmin, bmax, sc->scene.dim == 2 ? d2 : dir, ortho, aspect);
    if (!isnan(c->look_at[0]))
        memcpy(cam->target, c->look_at, sizeof cam->target);
    if (!isnan(c->position[0])) {
        memcpy(cam->eye, c->position, sizeof cam->eye);
        double d = 0, rad = 0;
        for (int i = 0; i < 3; i++) {
            d += (cam->eye[i] - cam->target[i]) * (cam->eye[i] - cam->target[i]);
            rad += 0.25 * (bmax[i] - bmin[i]) * (bmax[i] - bmin[i]);
        }
        d = sqrt(d);
        rad = sqrt(rad);
        cam->znear = fmax(1e-3, 0.01 * d);
        cam->zfar = d + 4 * rad + 1;
    }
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
