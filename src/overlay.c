/*
 * overlay.c - the HUD, drawn with cairo straight onto the frame buffer
 * (BGRA with opaque alpha is cairo's RGB24 layout on little-endian hosts).
 */
#include "fluid/overlay.h"

#include <cairo.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fluid/render.h"

#define FONT "DejaVu Sans"

void overlay_clear(struct frame_hud *hud)
{
    memset(hud, 0, sizeof *hud);
}

void overlay_line(struct frame_hud *hud, const char *fmt, ...)
{
    if (hud->nlines >= HUD_MAX_LINES)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(hud->lines[hud->nlines++], HUD_LINE_MAX, fmt, ap);
    va_end(ap);
}

void overlay_label(struct frame_hud *hud, double x, double y, const double rgb[3], const char *text)
{
    if (hud->nlabels >= HUD_MAX_LABELS)
        return;
    struct hud_label *l = &hud->labels[hud->nlabels++];
    l->x = x;
    l->y = y;
    memcpy(l->rgb, rgb, sizeof l->rgb);
    snprintf(l->text, sizeof l->text, "%s", text);
}

static void rounded_rect(cairo_t *cr, double x, double y, double w, double h, double r)
{
    cairo_new_sub_path(cr);
    cairo_arc(cr, x + w - r, y + r, r, -M_PI / 2, 0);
    cairo_arc(cr, x + w - r, y + h - r, r, 0, M_PI / 2);
    cairo_arc(cr, x + r, y + h - r, r, M_PI / 2, M_PI);
    cairo_arc(cr, x + r, y + r, r, M_PI, 1.5 * M_PI);
    cairo_close_path(cr);
}

/* The read-out boxes of a HUD on a w x h frame: the one geometry that
 * overlay_draw paints and the camera keeps the scene out of. */
struct layout {
    double fs;
    double panel[4], inset[4], bar[4]; /* x0 y0 x1 y1, px; zero size when absent */
    double pw;                         /* the panel's text width */
};

static void layout_of(cairo_t *cr, const struct frame_hud *hud, int w, int h, struct layout *L)
{
    memset(L, 0, sizeof *L);
    double fs = fmax(10.0, h / 42.0); /* 17 px at 720p */
    L->fs = fs;
    cairo_text_extents_t te;
    if (hud->title[0] || hud->nlines) {
        cairo_save(cr);
        cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
        cairo_set_font_size(cr, fs);
        cairo_text_extents(cr, hud->title, &te);
        double pw = te.x_advance;
        cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
        for (int i = 0; i < hud->nlines; i++) {
            cairo_text_extents(cr, hud->lines[i], &te);
            pw = fmax(pw, te.x_advance);
        }
        cairo_restore(cr);
        double lh = 1.35 * fs, x = 0.8 * fs, y = 0.8 * fs;
        double ph = (hud->nlines + (hud->title[0] ? 1 : 0)) * lh + 0.8 * fs;
        L->pw = pw;
        double r[4] = {x, y, x + pw + 1.4 * fs, y + ph};
        memcpy(L->panel, r, sizeof r);
    }
    if (hud->has_inset) {
        double iw = 0.30 * w, ih = 0.27 * h, ix = w - iw - 0.8 * fs, iy = 0.8 * fs;
        double r[4] = {ix, iy, ix + iw, iy + ih};
        memcpy(L->inset, r, sizeof r);
    }
    if (hud->has_colorbar) {
        double bw = 0.22 * w, bh = 0.8 * fs, bx = w - bw - 1.5 * fs, by = h - 3.2 * fs;
        double r[4] = {bx - 0.6 * fs, by - 1.9 * fs, bx + bw + 0.6 * fs, by + bh + 1.7 * fs};
        memcpy(L->bar, r, sizeof r);
    }
}

int overlay_boxes(const struct frame_hud *hud, int w, int h, double box[][4], int max)
{
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1);
    cairo_t *cr = cairo_create(s);
    struct layout L;
    layout_of(cr, hud, w, h, &L);
    cairo_destroy(cr);
    cairo_surface_destroy(s);
    int n = 0;
    const double *all[3] = {L.panel, L.inset, L.bar};
    for (int i = 0; i < 3 && n < max; i++)
        if (all[i][2] > all[i][0])
            memcpy(box[n++], all[i], 4 * sizeof(double));
    return n;
}

int overlay_draw(uint8_t *bgra, int w, int h, int stride, const struct frame_hud *hud)
{
    if (stride != cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, w))
        return -1;
    cairo_surface_t *s =
        cairo_image_surface_create_for_data(bgra, CAIRO_FORMAT_RGB24, w, h, stride);
    if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS)
        return -1;
    cairo_t *cr = cairo_create(s);
    double fs = fmax(10.0, h / 42.0); /* 17 px at 720p */
    cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, fs);
    cairo_text_extents_t te;

    /* Free labels first, under the panels. */
    for (int i = 0; i < hud->nlabels; i++) {
        const struct hud_label *l = &hud->labels[i];
        cairo_set_font_size(cr, 0.8 * fs);
        cairo_text_extents(cr, l->text, &te);
        cairo_set_source_rgb(cr, l->rgb[0], l->rgb[1], l->rgb[2]);
        cairo_move_to(cr, l->x - te.x_advance / 2, l->y);
        cairo_show_text(cr, l->text);
    }
    cairo_set_font_size(cr, fs);

    struct layout L;
    layout_of(cr, hud, w, h, &L);
    /* Read-out panel, top left. */
    if (L.panel[2] > L.panel[0]) {
        double x = L.panel[0], y = L.panel[1], lh = 1.35 * fs;
        cairo_set_source_rgba(cr, 0.05, 0.08, 0.12, 0.62);
        rounded_rect(cr, x, y, L.panel[2] - x, L.panel[3] - y, 0.4 * fs);
        cairo_fill(cr);
        double ty = y + 0.4 * fs + fs;
        if (hud->title[0]) {
            cairo_save(cr);
            cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
            cairo_set_source_rgb(cr, 1, 1, 1);
            cairo_move_to(cr, x + 0.7 * fs, ty);
            cairo_show_text(cr, hud->title);
            cairo_restore(cr);
            ty += lh;
        }
        cairo_set_source_rgb(cr, 0.92, 0.95, 1.0);
        for (int i = 0; i < hud->nlines; i++, ty += lh) {
            cairo_move_to(cr, x + 0.7 * fs, ty);
            cairo_show_text(cr, hud->lines[i]);
        }
    }
    /* Inset plot, top right. */
    if (hud->has_inset) {
        double ix = L.inset[0], iy = L.inset[1], iw = L.inset[2] - ix, ih = L.inset[3] - iy;
        cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
        rounded_rect(cr, ix, iy, iw, ih, 0.4 * fs);
        cairo_fill(cr);
        struct plot_spec p = hud->inset;
        p.series = hud->inset_series;
        plot_draw(cr, &p, ix, iy, iw, ih);
    }
    /* Colour bar, bottom right. */
    if (hud->has_colorbar) {
        double bw = 0.22 * w, bh = 0.8 * fs, bx = w - bw - 1.5 * fs, by = h - 3.2 * fs;
        cairo_set_source_rgba(cr, 0.05, 0.08, 0.12, 0.55);
        rounded_rect(cr, L.bar[0], L.bar[1], L.bar[2] - L.bar[0], L.bar[3] - L.bar[1], 0.4 * fs);
        cairo_fill(cr);
        cairo_pattern_t *g = cairo_pattern_create_linear(bx, 0, bx + bw, 0);
        for (int i = 0; i <= 16; i++) {
            float c[3];
            render_colormap(hud->colormap, i / 16.0, c);
            cairo_pattern_add_color_stop_rgb(g, i / 16.0, c[0], c[1], c[2]);
        }
        cairo_set_source(cr, g);
        cairo_rectangle(cr, bx, by, bw, bh);
        cairo_fill(cr);
        cairo_pattern_destroy(g);
        char buf[64];
        cairo_set_font_size(cr, 0.75 * fs);
        cairo_set_source_rgb(cr, 1, 1, 1);
        cairo_move_to(cr, bx, by - 0.5 * fs);
        cairo_show_text(cr, hud->clabel);
        snprintf(buf, sizeof buf, "%.3g", hud->cmin);
        cairo_move_to(cr, bx, by + bh + 1.0 * fs);
        cairo_show_text(cr, buf);
        snprintf(buf, sizeof buf, "%.3g", hud->cmax);
        cairo_text_extents(cr, buf, &te);
        cairo_move_to(cr, bx + bw - te.x_advance, by + bh + 1.0 * fs);
        cairo_show_text(cr, buf);
        cairo_set_font_size(cr, fs);
    }
    if (hud->banner[0]) {
        cairo_set_font_size(cr, 1.3 * fs);
        cairo_text_extents(cr, hud->banner, &te);
        double bx = (w - te.x_advance) / 2, by = h / 2.0;
        cairo_set_source_rgba(cr, 0.6, 0.05, 0.05, 0.85);
        rounded_rect(cr, bx - fs, by - 1.6 * fs, te.x_advance + 2 * fs, 2.4 * fs, 0.4 * fs);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 1, 1, 1);
        cairo_move_to(cr, bx, by);
        cairo_show_text(cr, hud->banner);
    }
    cairo_destroy(cr);
    cairo_surface_flush(s);
    int bad = cairo_surface_status(s) != CAIRO_STATUS_SUCCESS;
    cairo_surface_destroy(s);
    return bad ? -1 : 0;
}
