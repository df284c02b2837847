/*
 * film.h - what the scene kinds share when they draw: the camera of a scene
 * ([camera] keys, or automatic framing), the ground with distance marks, and
 * small formatting helpers for the HUD.
 */
#ifndef FLUID_FILM_H
#define FLUID_FILM_H

#include <stddef.h>

struct scene;
struct render;
struct render_camera;
struct frame_hud;

/* Resolve the camera: explicit [camera] position/look_at win, otherwise frame
 * the box [bmin, bmax] from direction dir, inside the part of the frame
 * that hud's read-out boxes leave free (hud may be NULL: the whole frame).
 * 2D scenes default to an orthographic view down -z. */
void film_camera(const struct scene *sc, const double bmin[3], const double bmax[3],
                 const double dir[3], const struct frame_hud *hud, struct render_camera *cam);
/* Record where the bounds [bmin, bmax] land on the frame (hud->scene_box). */
void film_report_scene(struct render *r, const double bmin[3], const double bmax[3],
                       struct frame_hud *hud);

/* A ground plane y = 0 over [x0, x1] x [z0, z1] with marks every `step` m
 * from x = xref along +x; labels ("2 m") go into the HUD. */
int film_ground(struct render *r, struct frame_hud *hud, double x0, double x1, double z0,
                double z1, double xref, double step);

/* "2:03:45" (h:mm:ss) or "12.34 s" for short times. */
void film_format_time(double t, char *buf, size_t cap);

#endif
