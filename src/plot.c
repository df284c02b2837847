/*
 * plot.c - line plots with cairo.
 *
 * Axis ranges come from the data (or the spec), widened to whole ticks; tick
 * steps are 1, 2 or 5 times a power of ten (Heckbert's "nice numbers").
 */
#include "fluid/plot.h"

#include <cairo.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fluid/util.h"

#define FONT "DejaVu Sans"

double plot_nice_step(double lo, double hi, int target)
{
    double span = hi - lo;
    if (!(span > 0) || !isfinite(span))
        return 1.0;
    double raw = span / (target > 0 ? target : 5);
    double mag = pow(10.0, floor(log10(raw)));
    double f = raw / mag;
    double nice = f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10;
    return nice * mag;
}

void plot_palette(int i, double rgb[3])
{
    static const double pal[][3] = {
        {0.000, 0.447, 0.698}, {0.835, 0.369, 0.000}, {0.000, 0.620, 0.451},
        {0.800, 0.475, 0.655}, {0.902, 0.624, 0.000}, {0.337, 0.706, 0.914},
        {0.941, 0.894, 0.259}, {0.2, 0.2, 0.2},
    };
    int n = (int)(sizeof pal / sizeof pal[0]);
    i = ((i % n) + n) % n;
    memcpy(rgb, pal[i], 3 * sizeof(double));
}

static void data_range(const struct plot_spec *p, int axis, double *lo, double *hi)
{
    *lo = HUGE_VAL;
    *hi = -HUGE_VAL;
    for (int s = 0; s < p->nseries; s++)
        for (int i = 0; i < p->series[s].n; i++) {
            double v = axis ? p->series[s].y[i] : p->series[s].x[i];
            if (!isfinite(v))
                continue;
            *lo = fmin(*lo, v);
            *hi = fmax(*hi, v);
        }
    if (*lo > *hi) {
        *lo = 0;
        *hi = 1;
    }
    if (*hi - *lo < 1e-12 * fmax(1.0, fabs(*hi))) {
        double d = fabs(*hi) > 0 ? 0.1 * fabs(*hi) : 1.0;
        *lo -= d;
        *hi += d;
    }
}

/* Format a tick label with just enough digits for the step. */
static void tick_label(char *buf, size_t cap, double v, double step)
{
    if (fabs(v) < 1e-9 * step)
        v = 0;
    double a = fmax(fabs(v), step);
    if (a >= 1e5 || a < 1e-3) {
        snprintf(buf, cap, "%.3g", v);
        return;
    }
    int dec = step >= 1 ? 0 : (int)ceil(-log10(step) - 1e-9);
    snprintf(buf, cap, "%.*f", dec, v);
}

void plot_draw(cairo_t *cr, const struct plot_spec *p, double x0, double y0, double w, double h)
{
    double fs = (p->font_scale > 0 ? p->font_scale : 1.0) * fmax(9.0, fmin(w, h * 1.6) / 60.0);
    double xlo, xhi, ylo, yhi;
    data_range(p, 0, &xlo, &xhi);
    data_range(p, 1, &ylo, &yhi);
    int fixed_x = isfinite(p->xmin) && isfinite(p->xmax);
    if (isfinite(p->xmin)) xlo = p->xmin;
    if (isfinite(p->xmax)) xhi = p->xmax;
    if (isfinite(p->ymin)) ylo = p->ymin;
    if (isfinite(p->ymax)) yhi = p->ymax;
    double xs = plot_nice_step(xlo, xhi, 6), ys = plot_nice_step(ylo, yhi, 5);
    if (!fixed_x) {
        xlo = floor(xlo / xs + 1e-9) * xs;
        xhi = ceil(xhi / xs - 1e-9) * xs;
    }
    if (!isfinite(p->ymin)) ylo = floor(ylo / ys + 1e-9) * ys;
    if (!isfinite(p->ymax)) yhi = ceil(yhi / ys - 1e-9) * ys;

    cairo_save(cr);
    cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, fs);
    /* Margins sized from the text. */
    char buf[64];
    double ylab_w = 0;
    for (double v = ylo; v <= yhi + 0.5 * ys; v += ys) {
        cairo_text_extents_t te;
        tick_label(buf, sizeof buf, v, ys);
        cairo_text_extents(cr, buf, &te);
        ylab_w = fmax(ylab_w, te.x_advance);
    }
    double left = x0 + ylab_w + 2.2 * fs + (p->ylabel ? 1.2 * fs : 0);
    double right = x0 + w - 1.2 * fs;
    double top = y0 + (p->title ? 2.4 * fs : fs);
    double bottom = y0 + h - (p->xlabel ? 3.2 * fs : 2.0 * fs);
    double pw = right - left, ph = bottom - top;
    if (pw < 10 || ph < 10) {
        cairo_restore(cr);
        return;
    }
#define PX(v) (left + ((v)-xlo) / (xhi - xlo) * pw)
#define PY(v) (bottom - ((v)-ylo) / (yhi - ylo) * ph)
    /* Frame and grid. */
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_rectangle(cr, left, top, pw, ph);
    cairo_fill(cr);
    cairo_set_line_width(cr, 1);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    for (double v = ceil(xlo / xs - 1e-9) * xs; v <= xhi + 1e-9 * xs; v += xs) {
        cairo_move_to(cr, floor(PX(v)) + 0.5, top);
        cairo_line_to(cr, floor(PX(v)) + 0.5, bottom);
    }
    for (double v = ylo; v <= yhi + 1e-9 * ys; v += ys) {
        cairo_move_to(cr, left, floor(PY(v)) + 0.5);
        cairo_line_to(cr, right, floor(PY(v)) + 0.5);
    }
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_rectangle(cr, floor(left) + 0.5, floor(top) + 0.5, floor(pw), floor(ph));
    cairo_stroke(cr);
    /* Tick labels. */
    cairo_text_extents_t te;
    for (double v = ceil(xlo / xs - 1e-9) * xs; v <= xhi + 1e-9 * xs; v += xs) {
        tick_label(buf, sizeof buf, v, xs);
        cairo_text_extents(cr, buf, &te);
        cairo_move_to(cr, PX(v) - te.x_advance / 2, bottom + 1.3 * fs);
        cairo_show_text(cr, buf);
    }
    for (double v = ylo; v <= yhi + 1e-9 * ys; v += ys) {
        tick_label(buf, sizeof buf, v, ys);
        cairo_text_extents(cr, buf, &te);
        cairo_move_to(cr, left - te.x_advance - 0.4 * fs, PY(v) + 0.35 * fs);
        cairo_show_text(cr, buf);
    }
    if (p->xlabel) {
        cairo_text_extents(cr, p->xlabel, &te);
        cairo_move_to(cr, left + pw / 2 - te.x_advance / 2, bottom + 2.7 * fs);
        cairo_show_text(cr, p->xlabel);
    }
    if (p->ylabel) {
        cairo_text_extents(cr, p->ylabel, &te);
        cairo_save(cr);
        cairo_move_to(cr, x0 + 1.2 * fs, top + ph / 2 + te.x_advance / 2);
        cairo_rotate(cr, -M_PI / 2);
        cairo_show_text(cr, p->ylabel);
        cairo_restore(cr);
    }
    if (p->title) {
        cairo_save(cr);
        cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
        cairo_set_font_size(cr, 1.15 * fs);
        cairo_text_extents(cr, p->title, &te);
        cairo_move_to(cr, left + pw / 2 - te.x_advance / 2, y0 + 1.6 * fs);
        cairo_show_text(cr, p->title);
        cairo_restore(cr);
    }
    /* Curves, clipped to the frame. */
    cairo_save(cr);
    cairo_rectangle(cr, left, top, pw, ph);
    cairo_clip(cr);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (int s = 0; s < p->nseries; s++) {
        const struct plot_series *se = &p->series[s];
        cairo_set_source_rgb(cr, se->rgb[0], se->rgb[1], se->rgb[2]);
        cairo_set_line_width(cr, se->width > 0 ? se->width : 2.0);
        double dash[] = {6.0, 4.0};
        cairo_set_dash(cr, dash, se->dashed ? 2 : 0, 0);
        int pen = 0;
        for (int i = 0; i < se->n; i++) {
            if (!isfinite(se->x[i]) || !isfinite(se->y[i])) {
                pen = 0;
                continue;
            }
            if (pen)
                cairo_line_to(cr, PX(se->x[i]), PY(se->y[i]));
            else
                cairo_move_to(cr, PX(se->x[i]), PY(se->y[i]));
            pen = 1;
        }
        cairo_stroke(cr);
    }
    cairo_set_dash(cr, NULL, 0, 0);
    if (p->marker && isfinite(p->mx) && isfinite(p->my)) {
        cairo_set_source_rgb(cr, 0.85, 0.1, 0.1);
        cairo_arc(cr, PX(p->mx), PY(p->my), 0.35 * fs, 0, 2 * M_PI);
        cairo_fill(cr);
    }
    cairo_restore(cr);
    /* Legend, top right inside the frame. */
    int nl = 0;
    double lw = 0;
    for (int s = 0; s < p->nseries; s++)
        if (p->series[s].label) {
            cairo_text_extents(cr, p->series[s].label, &te);
            lw = fmax(lw, te.x_advance);
            nl++;
        }
    if (nl > 0) {
        double bx = right - lw - 3.6 * fs, by = top + 0.5 * fs;
        cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
        cairo_rectangle(cr, bx, by, lw + 3.1 * fs, nl * 1.4 * fs + 0.5 * fs);
        cairo_fill(cr);
        int k = 0;
        for (int s = 0; s < p->nseries; s++) {
            const struct plot_series *se = p->series + s;
            if (!se->label)
                continue;
            double ly = by + (k + 0.5) * 1.4 * fs + 0.5 * fs;
            cairo_set_source_rgb(cr, se->rgb[0], se->rgb[1], se->rgb[2]);
            cairo_set_line_width(cr, se->width > 0 ? se->width : 2.0);
            double dash[] = {6.0, 4.0};
            cairo_set_dash(cr, dash, se->dashed ? 2 : 0, 0);
            cairo_move_to(cr, bx + 0.3 * fs, ly - 0.3 * fs);
            cairo_line_to(cr, bx + 2.1 * fs, ly - 0.3 * fs);
            cairo_stroke(cr);
            cairo_set_dash(cr, NULL, 0, 0);
            cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
            cairo_move_to(cr, bx + 2.5 * fs, ly);
            cairo_show_text(cr, se->label);
            k++;
        }
    }
#undef PX
#undef PY
    cairo_restore(cr);
}

static cairo_status_t write_fp(void *closure, const unsigned char *data, unsigned int len)
{
    return fwrite(data, 1, len, closure) == len ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

int plot_write_png(const struct plot_spec *p, int w, int h, const char *path)
{
    cairo_surface_t *surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    cairo_t *cr = cairo_create(surf);
    cairo_set_source_rgb(cr, 0.97, 0.97, 0.97);
    cairo_paint(cr);
    plot_draw(cr, p, 0, 0, w, h);
    cairo_destroy(cr);
    struct util_file f;
    int rc = -1;
    if (util_file_open(&f, path) == 0) {
        if (cairo_surface_write_to_png_stream(surf, write_fp, f.fp) == CAIRO_STATUS_SUCCESS)
            rc = util_file_commit(&f);
        else
            util_file_abort(&f);
    }
    if (rc)
        fprintf(stderr, "fluid: cannot write %s\n", path);
    cairo_surface_destroy(surf);
    return rc;
}
