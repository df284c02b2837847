/*
 * overlay.h - the HUD: text, an inset plot and a colour bar drawn with cairo
 * (DejaVu fonts) onto a finished frame.
 *
 * A scene kind fills a struct frame_hud while it draws; the runner paints it
 * onto the pixels after the 3D pass.
 */
#ifndef FLUID_OVERLAY_H
#define FLUID_OVERLAY_H

#include <stdint.h>

#include "fluid/plot.h"

#define HUD_MAX_LINES 16
#define HUD_LINE_MAX 96
#define HUD_MAX_LABELS 16

struct hud_label {
    double x, y; /* px */
    char text[48];
    double rgb[3];
};

struct frame_hud {
    char title[128];
    char lines[HUD_MAX_LINES][HUD_LINE_MAX];
    int nlines;
    /* Inset plot in the top-right corner (has_inset). */
    int has_inset;
    struct plot_spec inset;
    struct plot_series inset_series[3];
    /* Colour bar (has_colorbar). */
    int has_colorbar;
    int colormap;
    double cmin, cmax;
    char clabel[48];
    /* Free labels at pixel positions (distance marks, ...). */
    struct hud_label labels[HUD_MAX_LABELS];
    int nlabels;
    /* Where the film put the scene's bounds, x0 y0 x1 y1 px (has_scene):
     * for the layout test. */
    int has_scene;
    double scene_box[4];
    /* Message shown big in the middle (failure reason in a sweep tile). */
    char banner[160];
};

void overlay_clear(struct frame_hud *hud);
/* printf a new line of the read-out; silently ignores lines past the max. */
void overlay_line(struct frame_hud *hud, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void overlay_label(struct frame_hud *hud, double x, double y, const double rgb[3], const char *text);

/* The read-out boxes (panel, inset, colour bar) the HUD will paint on a
 * w x h frame, as x0 y0 x1 y1 in pixels (y down); returns how many.  The
 * automatic camera keeps the scene out of them. */
int overlay_boxes(const struct frame_hud *hud, int w, int h, double box[][4], int max);

/* Paint the HUD onto a BGRA frame (rows top-down).  0 on success. */
int overlay_draw(uint8_t *bgra, int w, int h, int stride, const struct frame_hud *hud);

#endif
