/*
 * render.h - off-screen 3D rendering on the CPU (OSMesa/llvmpipe today; the
 * interface hides it so an EGL back-end can replace it).
 *
 * Retained per frame: render_begin clears the lists, the render_draw_* calls
 * append spheres, lines and (translucent) triangles, render_finish draws them
 * in the right order (opaque first, then translucent back to front, depth
 * writes off) into a multisampled framebuffer and resolves it into the
 * pixel buffer.  Pixels are 8-bit BGRA, rows top-down (the flip is done once,
 * by OSMESA_Y_UP = 0), which is also cairo's RGB24 layout on little-endian
 * machines, so the HUD draws straight onto them.
 *
 * Spheres are impostors: one camera-facing quad each (instanced), ray-cast
 * per fragment against the true sphere, with the exact depth written to
 * gl_FragDepth.  Quads instead of point sprites: no 255 px size limit and an
 * exact silhouette under perspective.
 */
#ifndef FLUID_RENDER_H
#define FLUID_RENDER_H

#include <stddef.h>
#include <stdint.h>

struct render;

struct render_camera {
    int ortho;            /* 0 perspective, 1 orthographic */
    double eye[3];        /* m */
    double target[3];     /* m, looked-at point */
    double up[3];
    double fov_deg;       /* perspective: vertical field of view */
    double half_height;   /* orthographic: half the visible height, m */
    double znear, zfar;   /* m, > 0 */
    /* Where the picture goes in the frame: x0 y0 x1 y1 as fractions of the
     * frame, y down (an off-axis projection); all 0 = the whole frame. */
    double view[4];
};

enum render_colormap { RENDER_CMAP_VIRIDIS, RENDER_CMAP_WATER, RENDER_CMAP_COOLWARM };

/* Create a w x h renderer with `msaa` samples per pixel (1 = none).  NULL on
 * failure with the reason in err. */
struct render *render_create(int w, int h, int msaa, char *err, size_t cap);
void render_destroy(struct render *r);

void render_set_camera(struct render *r, const struct render_camera *cam);
/* Where p lands (pixels, y down) on a w x h frame seen by cam. */
void render_camera_project(const struct render_camera *cam, int w, int h, const double p[3],
                           double *px, double *py);
/* Frame the box [bmin, bmax]: look at its centre from direction dir (from
 * the target towards the eye), at a distance that shows all of it.  aspect
 * is that of the part of the frame it goes in (cam->view). */
void render_camera_frame_box(struct render_camera *cam, const double bmin[3],
                             const double bmax[3], const double dir[3], int ortho,
                             double aspect);

void render_begin(struct render *r, const double background[3]);
/* n spheres: centres xyz (3n floats), radii (n floats, or NULL: all `radius`),
 * colours rgb (3n floats, or NULL: all `rgb`). */
int render_draw_spheres(struct render *r, const float *xyz, const float *radii, double radius,
                        const float *colors, const double rgb[3], size_t n);
/* n segments: 6n floats (two endpoints each). */
int render_draw_lines(struct render *r, const float *xyz, size_t n, const double rgba[4]);
/* Particles of radius `radius` drawn as one body of water: the screen-space
 * fluid passes (depth, thickness, smoothing, shading) run at render_finish
 * after the scene and composite over it.  colors (n RGB, may be NULL)
 * tint the water.  0 ok. */
int render_draw_fluid(struct render *r, const float *xyz, double radius, const float *colors,
                      size_t n);
/* An image composited over the frame after every 3D draw (before the HUD):
 * BGRA with straight alpha, rows top-down, the frame's size; for this frame
 * only (render_begin forgets it).  0 ok. */
int render_draw_image(struct render *r, const uint8_t *bgra);
/* n triangles: 9n floats; lit by their face normal; alpha < 1 is drawn
 * translucent after everything opaque. */
int render_draw_triangles(struct render *r, const float *xyz, size_t n, const double rgba[4]);
/* Convenience: a quad (4 corners in order) as two triangles. */
int render_draw_quad(struct render *r, const double c[4][3], const double rgba[4]);
/* A box: faces filled with `fill` (alpha may be < 1) and edges in `edge`
 * (edge alpha 0 = no edges).  open_top leaves out the +y face. */
int render_draw_box(struct render *r, const double bmin[3], const double bmax[3],
                    const double fill[4], const double edge[4], int open_top);

/* Draw everything; 0 on success. */
int render_finish(struct render *r);
/* The last finished frame: BGRA, top-down; *stride in bytes. */
uint8_t *render_pixels(struct render *r, int *w, int *h, int *stride);

/* Window coordinates (px, x right, y down from the top-left corner) of the
 * world point p under the current camera; returns its view depth (m). */
double render_project(const struct render *r, const double p[3], double *px, double *py);
/* Pixels per metre at view depth `depth` (for sizes on screen). */
double render_pixels_per_metre(const struct render *r, double depth);

/* Colour maps, t in [0, 1]. */
void render_colormap(int map, double t, float rgb[3]);

/* Milliseconds spent by the last render_finish drawing (until the GPU
 * finished) and resolving into the pixel buffer (the read-back). */
void render_last_timings(const struct render *r, double *draw_ms, double *readback_ms);

/* Renderer identification string ("llvmpipe ..."), for the summary. */
const char *render_backend(const struct render *r);

#endif
