/*
 * plot.h - line plots drawn with cairo: axes with "nice" ticks, labels with
 * units, a legend and a title.  Used for the plots/ PNG files and for the small inset
 * plots of the HUD (plot_draw into an existing cairo context).
 */
#ifndef FLUID_PLOT_H
#define FLUID_PLOT_H

struct _cairo;

struct plot_series {
    const double *x, *y; /* n points; non-finite points break the line */
    int n;
    const char *label;   /* legend text; NULL = not in the legend */
    double rgb[3];
    int dashed;
    double width; /* line width in px; 0 = 2 */
};

struct plot_spec {
    const char *title;
    const char *xlabel, *ylabel; /* with units: "t (s)" */
    const struct plot_series *series;
    int nseries;
    double xmin, xmax, ymin, ymax; /* NAN = from the data */
    int marker;                    /* draw a dot at (mx, my) */
    double mx, my;
    double font_scale; /* 0 = 1 */
};

/* Draw into the rectangle (x, y, w, h) of cr (device pixels). */
void plot_draw(struct _cairo *cr, const struct plot_spec *p, double x, double y, double w,
               double h);

/* Render to a PNG file of w x h pixels (written atomically). 0 on success. */
int plot_write_png(const struct plot_spec *p, int w, int h, const char *path);

/* The tick step of a "nice" axis over [lo, hi] with about `target` ticks. */
double plot_nice_step(double lo, double hi, int target);

/* A palette of distinguishable colours (Okabe-Ito); i wraps around. */
void plot_palette(int i, double rgb[3]);

#endif
