/*
 * sweep.c - parameter studies.
 *
 * Each variant is an ordinary `fluid run` of the scene with --set overrides,
 * started as a child process (argument vector, no shell) with one thread, up
 * to `jobs` at a time; a variant that fails does not stop the others.  The
 * sweep then reads every variant's summary.json (cJSON) and timeseries.csv,
 * and writes:
 *   <i>_<values>/    each variant's own run folder
 *   results.csv/.md  one row per variant: the varied keys, status, headline numbers
 *   plots/<q>.png    the main time series of every variant on the same axes
 *   sweep.mp4        the variants' films tiled side by side, frame by frame,
 *                    each labelled with its values (a failed one shows why)
 */
#include "fluid/sweep.h"

#include <cairo.h>
#include <cjson/cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <ini.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fluid/datadir.h"
#include "fluid/numerics.h"
#include "fluid/plot.h"
#include "fluid/runner.h"
#include "fluid/scene.h"
#include "fluid/util.h"
#include "fluid/video.h"

#define MAX_VARIANTS 256

int sweep_parse_vary(const char *spec, struct sweep_vary *v, char *err, size_t cap)
{
    memset(v, 0, sizeof *v);
    const char *eq = strchr(spec, '=');
    const char *dot = strchr(spec, '.');
    if (!eq || !dot || dot > eq || eq == spec || (size_t)(eq - spec) >= sizeof v->key) {
        snprintf(err, cap, "--vary %s: expected SECTION.KEY=V1,V2,... or SECTION.KEY=START:STOP:COUNT[:log]",
                 spec);
        return -1;
    }
    memcpy(v->key, spec, (size_t)(eq - spec));
    const char *list = eq + 1;
    if (!*list) {
        snprintf(err, cap, "--vary %s: no values", spec);
        return -1;
    }
    if (strchr(list, ':')) {
        char buf[256];
        snprintf(buf, sizeof buf, "%s", list);
        char *parts[5];
        int np = 0;
        for (char *t = strtok(buf, ":"); t && np < 5; t = strtok(NULL, ":"))
            parts[np++] = t;
        char *e1, *e2, *e3;
        double a = np >= 3 ? strtod(parts[0], &e1) : 0, b = np >= 3 ? strtod(parts[1], &e2) : 0;
        long n = np >= 3 ? strtol(parts[2], &e3, 10) : 0;
        int logscale = np == 4 && !strcmp(parts[3], "log");
        if (np < 3 || np > 4 || *e1 || *e2 || *e3 || (np == 4 && !logscale) || n < 1 ||
            n > SWEEP_MAX_VALUES || !isfinite(a) || !isfinite(b)) {
            snprintf(err, cap, "--vary %s: expected START:STOP:COUNT[:log] with 1 <= COUNT <= %d",
                     spec, SWEEP_MAX_VALUES);
            return -1;
        }
        if (logscale && !(a > 0 && b > 0)) {
            snprintf(err, cap, "--vary %s: a log range needs START and STOP > 0", spec);
            return -1;
        }
        for (long i = 0; i < n; i++) {
            double f = n == 1 ? 0 : (double)i / (double)(n - 1);
            double x = logscale ? a * pow(b / a, f) : a + (b - a) * f;
            if (i == n - 1 && n > 1)
                x = b; /* the end exactly */
            snprintf(v->values[i], SWEEP_VALUE_MAX, "%.10g", x);
        }
        v->n = (int)n;
        return 0;
    }
    const char *p = list;
    while (*p) {
        const char *c = strchr(p, ',');
        size_t len = c ? (size_t)(c - p) : strlen(p);
        if (len == 0 || len >= SWEEP_VALUE_MAX || v->n >= SWEEP_MAX_VALUES) {
            snprintf(err, cap, "--vary %s: %s", spec,
                     len == 0 ? "empty value in the list" : "too many or too long values");
            return -1;
        }
        memcpy(v->values[v->n], p, len);
        v->values[v->n][len] = '\0';
        v->n++;
        p += len + (c ? 1 : 0);
        if (c && !*p) {
            snprintf(err, cap, "--vary %s: empty value in the list", spec);
            return -1;
        }
    }
    return 0;
}

int sweep_grid_size(const struct sweep_vary *v, int nv)
{
    long n = 1;
    for (int i = 0; i < nv; i++) {
        n *= v[i].n;
        if (n > MAX_VARIANTS)
            return -1;
    }
    return (int)n;
}

void sweep_grid_choice(const struct sweep_vary *v, int nv, int idx, int *choice)
{
    for (int i = nv - 1; i >= 0; i--) {
        choice[i] = idx % v[i].n;
        idx /= v[i].n;
    }
}

void sweep_tile_layout(int n, int *cols, int *rows)
{
    /* Tiles keep the canvas aspect, so a tile's side scales as
     * 1 / max(cols, rows): the most square grid, with the spare cells in the
     * last row (cols >= rows on a landscape canvas). */
    int c = (int)ceil(sqrt((double)n));
    if (c < 1)
        c = 1;
    *cols = c;
    *rows = (n + c - 1) / c;
}

/* ---- variants ----------------------------------------------------------------- */

struct variant {
    char label[256];  /* "fluid.viscosity=0.5" */
    char dir[700];
    char sets[8][160];
    int nsets;
    int status;       /* exit status */
    char reason[200]; /* first line of stderr on failure */
    cJSON *summary;
    int frames;       /* frames the run wrote (from its summary) */
    struct numerics_result num; /* --numerics: its numerical viscosity */
    int num_of;       /* the variant whose numerics it shares (itself: measured here) */
    /* time series */
    int rows, cols;
    char **names;
    double *data;
};

static int self_path(char *buf, size_t cap)
{
    ssize_t n = readlink("/proc/self/exe", buf, cap - 1);
    if (n <= 0)
        return -1;
    buf[n] = '\0';
    return 0;
}

static pid_t start_variant(const char *exe, const char *scene, const char *const *sets, int nsets,
                           struct variant *v, const struct run_options *o)
{
    const char *argv[64 + 2 * 8 + 300];
    int n = 0;
    argv[n++] = exe;
    argv[n++] = "run";
    argv[n++] = scene;
    argv[n++] = "-o";
    argv[n++] = v->dir;
    argv[n++] = "--threads";
    argv[n++] = "1";
    argv[n++] = "--quiet";
    if (!o->video)
        argv[n++] = "--no-video";
    for (int i = 0; i < nsets && n < 300; i++) {
        argv[n++] = "--set";
        argv[n++] = sets[i];
    }
    for (int i = 0; i < v->nsets; i++) {
        argv[n++] = "--set";
        argv[n++] = v->sets[i];
    }
    argv[n] = NULL;
    char logp[800];
    snprintf(logp, sizeof logp, "%s.log", v->dir);
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(logp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        int null = open("/dev/null", O_RDWR);
        dup2(null, 0);
        dup2(null, 1);
        dup2(fd >= 0 ? fd : null, 2);
        char *args[400];
        memcpy(args, argv, (size_t)(n + 1) * sizeof *args);
        execv(exe, args);
        _exit(127);
    }
    return pid;
}

static void read_reason(struct variant *v)
{
    char logp[800];
    snprintf(logp, sizeof logp, "%s.log", v->dir);
    FILE *fp = fopen(logp, "r");
    v->reason[0] = '\0';
    if (!fp)
        return;
    char line[1024];
    while (fgets(line, sizeof line, fp)) {
        line[strcspn(line, "\n")] = '\0';
        if (strstr(line, "warning"))
            continue;
        /* drop the "file:" prefix for the tile */
        const char *msg = line;
        const char *c = strstr(line, ": ");
        if (c && strchr(line, '/') && strchr(line, '/') < c)
            msg = c + 2;
        snprintf(v->reason, sizeof v->reason, "%.199s", msg);
        if (v->reason[0])
            break;
    }
    fclose(fp);
}

static void load_results(struct variant *v)
{
    char path[800];
    snprintf(path, sizeof path, "%s/summary.json", v->dir);
    FILE *fp = fopen(path, "rb");
    if (fp) {
        fseek(fp, 0, SEEK_END);
        long n = ftell(fp);
        fseek(fp, 0, SEEK_SET);
        char *text = malloc((size_t)n + 1);
        if (text && fread(text, 1, (size_t)n, fp) == (size_t)n) {
            text[n] = '\0';
            v->summary = cJSON_Parse(text);
            const cJSON *fr = cJSON_GetObjectItemCaseSensitive(v->summary, "frames");
            v->frames = cJSON_IsNumber(fr) ? fr->valueint : 0;
        }
        free(text);
        fclose(fp);
    }
    snprintf(path, sizeof path, "%s/timeseries.csv", v->dir);
    fp = fopen(path, "r");
    if (!fp)
        return;
    char line[8192];
    if (!fgets(line, sizeof line, fp)) {
        fclose(fp);
        return;
    }
    line[strcspn(line, "\n")] = '\0';
    v->cols = 1;
    for (char *p = line; *p; p++)
        v->cols += *p == ',';
    v->names = calloc((size_t)v->cols, sizeof *v->names);
    int c = 0;
    for (char *t = strtok(line, ","); t && c < v->cols; t = strtok(NULL, ","))
        v->names[c++] = strdup(t);
    int cap = 256;
    v->data = malloc((size_t)cap * (size_t)v->cols * sizeof(double));
    while (v->data && fgets(line, sizeof line, fp)) {
        if (v->rows == cap) {
            cap *= 2;
            double *d = realloc(v->data, (size_t)cap * (size_t)v->cols * sizeof(double));
            if (!d)
                break;
            v->data = d;
        }
        char *p = line;
        for (int k = 0; k < v->cols; k++) {
            char *end;
            double x = strtod(p, &end);
            v->data[(size_t)v->rows * v->cols + k] = end == p ? NAN : x;
            p = strchr(end, ',');
            if (!p)
                break;
            p++;
        }
        v->rows++;
    }
    fclose(fp);
}

static int column(const struct variant *v, const char *name)
{
    for (int i = 0; i < v->cols; i++)
        if (v->names[i] && !strcmp(v->names[i], name))
            return i;
    return -1;
}

/* Headline numbers, by kind, under their summary.json names. */
static const char *const tower_heads[] = {"t_empty", "t_empty_ode", "v0", "q0", "jet_range0",
                                          "h_max_abs_error", NULL};
static const char *const sph_heads[] = {"t_front_far", "density_error_mean", "density_error_max",
                                        "compression_mean", "spray_fraction_max",
                                        "energy_dissipated",
                                        "mean_neighbours",
                                        "steps", "particle_steps_per_second", "removed",
                                        "discharge_coefficient_measured", "jet_speed_ratio",
                                        "jet_range_ratio",
                                        NULL};

static double headline(const struct variant *v, const char *name)
{
    if (!v->summary)
        return NAN;
    const cJSON *it = cJSON_GetObjectItemCaseSensitive(v->summary, name);
    if (cJSON_IsNumber(it))
        return it->valuedouble;
    return NAN;
}

static int write_tables(struct variant *vs, int n, const struct sweep_vary *vary, int nv,
                        const char *const *heads, int numerics, const char *dir)
{
    char path[800];
    struct util_file csv, md;
    snprintf(path, sizeof path, "%s/results.csv", dir);
    if (util_file_open(&csv, path))
        return -1;
    snprintf(path, sizeof path, "%s/results.md", dir);
    if (util_file_open(&md, path)) {
        util_file_abort(&csv);
        return -1;
    }
    fprintf(md.fp, "| ");
    for (int k = 0; k < nv; k++) {
        fprintf(csv.fp, "%s,", vary[k].key);
        fprintf(md.fp, "`%s` | ", vary[k].key);
    }
    int nh = 0;
    for (; heads[nh]; nh++) {
        fprintf(csv.fp, "%s%s", nh ? "," : "", heads[nh]);
        fprintf(md.fp, " %s |", heads[nh]);
    }
    if (numerics) {
        fprintf(csv.fp, ",numerical_viscosity,numerical_dynamic_viscosity");
        fprintf(md.fp, " numerical viscosity (m^2/s) | its mu (Pa s) |");
    }
    fprintf(csv.fp, ",status\n");
    fprintf(md.fp, " status |");
    fprintf(md.fp, "\n|");
    for (int k = 0; k < nv + 1 + nh + 2 * numerics; k++)
        fprintf(md.fp, " --- |");
    fprintf(md.fp, "\n");
    for (int i = 0; i < n; i++) {
        int choice[8];
        sweep_grid_choice(vary, nv, i, choice);
        fprintf(md.fp, "| ");
        for (int k = 0; k < nv; k++) {
            fprintf(csv.fp, "%s,", vary[k].values[choice[k]]);
            fprintf(md.fp, "%s | ", vary[k].values[choice[k]]);
        }
        for (int h = 0; h < nh; h++) {
            double x = headline(&vs[i], heads[h]);
            if (isfinite(x)) {
                {
                    char num[UTIL_DOUBLE_CHARS];
                    fprintf(csv.fp, "%s%s", h ? "," : "", util_fmt_double(num, sizeof num, x));
                }
                fprintf(md.fp, " %.4g |", x);
            } else {
                fprintf(csv.fp, "%s", h ? "," : "");
                fprintf(md.fp, " - |");
            }
        }
        if (numerics) {
            const struct numerics_result *r = &vs[vs[i].num_of].num;
            char a[UTIL_DOUBLE_CHARS], b[UTIL_DOUBLE_CHARS];
            if (r->measured) {
                fprintf(csv.fp, ",%s,%s", util_fmt_double(a, sizeof a, r->nu),
                        util_fmt_double(b, sizeof b, r->mu));
                fprintf(md.fp, " %.3g | %.3g |", r->nu, r->mu);
            } else {
                fprintf(csv.fp, ",,");
                fprintf(md.fp, " - | - |");
            }
        }
        fprintf(csv.fp, ",%s\n", vs[i].status == 0 ? "ok" : "failed");
        fprintf(md.fp, " %s |", vs[i].status == 0 ? "ok" : "**failed**");
        fprintf(md.fp, "\n");
    }
    for (int i = 0; i < n; i++)
        if (vs[i].status)
            fprintf(md.fp, "\nFailed: %s: %s\n", vs[i].label, vs[i].reason);
    if (numerics) {
        fprintf(md.fp, "\nNumerical viscosity: what the numerics of each variant dissipate (its "
                       "[fluid] keys without its viscosity and surface tension, on the standing "
                       "wave of scenes/verification/standing_wave_2d.scene scaled to its particle "
                       "spacing: 80 x 24 spacings); its mu is nu times the rest density, to set "
                       "beside the viscosity the variant sets.\n");
        for (int i = 0; i < n; i++)
            if (vs[i].num_of == i && !vs[i].num.measured)
                fprintf(md.fp, "\nNot measured for %s: %s\n", vs[i].label, vs[i].num.why);
    }
    int rc = util_file_commit(&csv);
    return util_file_commit(&md) || rc;
}

static int overlay_plot(struct variant *vs, int n, const char *col, const char *ylabel,
                        const char *title, const char *path)
{
    struct plot_series s[MAX_VARIANTS];
    double *x[MAX_VARIANTS], *y[MAX_VARIANTS];
    int ns = 0;
    for (int i = 0; i < n && ns < 12; i++) {
        int ct = column(&vs[i], "t"), cy = column(&vs[i], col);
        if (ct < 0 || cy < 0 || vs[i].rows < 2)
            continue;
        x[ns] = malloc((size_t)vs[i].rows * sizeof(double));
        y[ns] = malloc((size_t)vs[i].rows * sizeof(double));
        if (!x[ns] || !y[ns]) {
            free(x[ns]);
            free(y[ns]);
            break;
        }
        for (int r = 0; r < vs[i].rows; r++) {
            x[ns][r] = vs[i].data[(size_t)r * vs[i].cols + ct];
            y[ns][r] = vs[i].data[(size_t)r * vs[i].cols + cy];
        }
        memset(&s[ns], 0, sizeof s[ns]);
        s[ns].x = x[ns];
        s[ns].y = y[ns];
        s[ns].n = vs[i].rows;
        s[ns].label = vs[i].label;
        plot_palette(ns, s[ns].rgb);
        s[ns].width = 2;
        ns++;
    }
    int rc = 0;
    if (ns > 0) {
        struct plot_spec p = {title, "t (s)", ylabel, s, ns, NAN, NAN, NAN, NAN, 0, 0, 0, 0};
        rc = plot_write_png(&p, 1100, 680, path);
    }
    for (int i = 0; i < ns; i++) {
        free(x[i]);
        free(y[i]);
    }
    return rc;
}

/* One tiled frame k: each variant's frame k (or its last one), scaled into
 * its tile, with its label; failed variants show their reason. */
static int tile_frame(struct variant *vs, int n, int k, int W, int H, const char *path)
{
    int cols, rows;
    sweep_tile_layout(n, &cols, &rows);
    cairo_surface_t *out = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
    cairo_t *cr = cairo_create(out);
    cairo_set_source_rgb(cr, 0.12, 0.12, 0.14);
    cairo_paint(cr);
    double tw = (double)W / cols, th = (double)H / rows;
    double side = fmin(tw / 16.0, th / 9.0);
    double cw = 16 * side, ch = 9 * side;
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    for (int i = 0; i < n; i++) {
        double x0 = (i % cols) * tw + (tw - cw) / 2, y0 = (i / cols) * th + (th - ch) / 2;
        char fp[900];
        cairo_surface_t *img = NULL;
        if (vs[i].frames > 0) {
            /* a shorter run holds its last frame */
            int kk = k < vs[i].frames ? k : vs[i].frames - 1;
            snprintf(fp, sizeof fp, "%s/frames/frame_%05d.png", vs[i].dir, kk);
            img = cairo_image_surface_create_from_png(fp);
            if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) {
                cairo_surface_destroy(img);
                img = NULL;
            }
        }
        cairo_save(cr);
        cairo_rectangle(cr, x0, y0, cw, ch);
        cairo_clip(cr);
        if (img) {
            double sx = cw / cairo_image_surface_get_width(img);
            double sy = ch / cairo_image_surface_get_height(img);
            cairo_translate(cr, x0, y0);
            cairo_scale(cr, sx, sy);
            cairo_set_source_surface(cr, img, 0, 0);
            cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_GOOD);
            cairo_paint(cr);
            cairo_surface_destroy(img);
        } else {
            cairo_set_source_rgb(cr, 0.35, 0.08, 0.08);
            cairo_paint(cr);
        }
        cairo_restore(cr);
        double fs = fmax(10, ch / 20);
        cairo_set_font_size(cr, fs);
        cairo_set_source_rgba(cr, 0, 0, 0, 0.6);
        cairo_rectangle(cr, x0, y0 + ch - 1.6 * fs, cw, 1.6 * fs);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 1, 0.9, 0.4);
        cairo_move_to(cr, x0 + 0.4 * fs, y0 + ch - 0.45 * fs);
        cairo_show_text(cr, vs[i].label);
        if (vs[i].status) {
            cairo_set_font_size(cr, 0.6 * fs);
            cairo_set_source_rgb(cr, 1, 1, 1);
            /* the reason, wrapped at ~60 characters */
            const char *r = vs[i].reason[0] ? vs[i].reason : "failed";
            double ly = y0 + 1.5 * fs;
            char line[80];
            while (*r && ly < y0 + ch - 2 * fs) {
                size_t len = strlen(r) > 60 ? 60 : strlen(r);
                if (len == 60)
                    while (len > 20 && r[len] != ' ')
                        len--;
                memcpy(line, r, len);
                line[len] = '\0';
                cairo_move_to(cr, x0 + 0.5 * fs, ly);
                cairo_show_text(cr, line);
                r += len;
                while (*r == ' ')
                    r++;
                ly += 0.9 * fs;
            }
        }
    }
    cairo_destroy(cr);
    int rc = cairo_surface_write_to_png(out, path) == CAIRO_STATUS_SUCCESS ? 0 : -1;
    cairo_surface_destroy(out);
    return rc;
}

static void sanitize(char *s)
{
    for (; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') ||
              strchr("._=-+", *s)))
            *s = '_';
}

/* --numerics: each variant's numerical viscosity (numerics.h), measured
 * once for each distinct set of numerical keys.  -1 on OOM. */
static int measure_numerics(struct variant *v, int n, const char *scene, const char *const *sets,
                            int nsets, const struct run_options *o)
{
    struct scene *sc = fluid_alloc(1, sizeof *sc, "scene");
    char (*keys)[2048] = fluid_alloc((size_t)n, sizeof *keys, "numerics keys");
    if (!sc || !keys) {
        free(sc);
        free(keys);
        return -1;
    }
    double t0 = util_now();
    for (int i = 0; i < n; i++) {
        const char *all[MAX_VARIANTS + 8];
        int na = 0;
        for (int k = 0; k < nsets && na < MAX_VARIANTS; k++)
            all[na++] = sets[k];
        for (int k = 0; k < v[i].nsets; k++)
            all[na++] = v[i].sets[k];
        struct scene_error se;
        v[i].num_of = i;
        if (scene_load(sc, scene, all, na, &se)) {
            memset(&v[i].num, 0, sizeof v[i].num);
            v[i].num.nu = v[i].num.mu = NAN;
            snprintf(v[i].num.why, sizeof v[i].num.why, "%.250s", se.msg);
            keys[i][0] = '\0';
            continue;
        }
        char ks[48][128];
        int nk = numerics_sets(sc, ks, 48);
        size_t m = 0;
        keys[i][0] = '\0';
        for (int k = 0; k < nk && m < sizeof keys[i]; k++)
            m += (size_t)snprintf(keys[i] + m, sizeof keys[i] - m, "%s;", ks[k]);
        for (int j = 0; j < i; j++)
            if (keys[j][0] && !strcmp(keys[i], keys[j])) {
                v[i].num_of = v[j].num_of;
                break;
            }
        if (v[i].num_of != i)
            continue;
        if (!o->quiet)
            fprintf(stderr, "  numerical viscosity of %s (standing wave at %g m) ...", v[i].label,
                    sc->fluid.particle_spacing);
        numerics_viscosity(sc, &v[i].num);
        if (!o->quiet) {
            if (v[i].num.measured)
                fprintf(stderr, " %.3g m^2/s (%.0f s)\n", v[i].num.nu, util_now() - t0);
            else
                fprintf(stderr, " not measured: %s\n", v[i].num.why);
        }
    }
    free(keys);
    free(sc);
    return 0;
}

int sweep_main(const char *scene, const char *const *sets, int nsets, const char *const *vary,
               int nvary, const struct run_options *o, int jobs)
{
    char err[512];
    if (nvary < 1) {
        fprintf(stderr, "fluid sweep: give at least one --vary SECTION.KEY=V1,V2,...\n");
        return 2;
    }
    struct sweep_vary vs_[8];
    for (int i = 0; i < nvary; i++)
        if (sweep_parse_vary(vary[i], &vs_[i], err, sizeof err)) {
            fprintf(stderr, "fluid sweep: %s\n", err);
            return 2;
        }
    int n = sweep_grid_size(vs_, nvary);
    if (n < 1) {
        fprintf(stderr, "fluid sweep: at most %d variants\n", MAX_VARIANTS);
        return 2;
    }
    struct scene *sc = fluid_alloc(1, sizeof *sc, "scene");
    struct variant *v = fluid_alloc((size_t)n, sizeof *v, "variants");
    if (!sc || !v) {
        free(sc);
        free(v);
        return 1;
    }
    struct scene_error se;
    if (scene_load(sc, scene, sets, nsets, &se)) {
        fprintf(stderr, "%s\n", se.msg);
        free(sc);
        free(v);
        return 2;
    }
    /* the variants' --set lines and labels */
    for (int i = 0; i < n; i++) {
        int choice[8];
        sweep_grid_choice(vs_, nvary, i, choice);
        size_t m = 0;
        for (int k = 0; k < nvary; k++) {
            snprintf(v[i].sets[k], sizeof v[i].sets[k], "%s=%s", vs_[k].key,
                     vs_[k].values[choice[k]]);
            m += (size_t)snprintf(v[i].label + m, sizeof v[i].label - m, "%s%s", k ? "  " : "",
                                  v[i].sets[k]);
        }
        v[i].nsets = nvary;
    }
    /* every variant must be a scene: a typo in a key or a value is a usage
     * error, refused before anything runs or is written, not a failure found
     * one variant at a time */
    const int nbase = nsets < MAX_VARIANTS ? nsets : MAX_VARIANTS;
    struct scene *tmp = fluid_alloc(1, sizeof *tmp, "scene");
    for (int i = 0; i < n; i++) {
        const char *all[MAX_VARIANTS + 8];
        for (int k = 0; k < nbase; k++)
            all[k] = sets[k];
        for (int k = 0; k < nvary; k++)
            all[nbase + k] = v[i].sets[k];
        if (!tmp || scene_load(tmp, scene, all, nbase + nvary, &se)) {
            fprintf(stderr, "fluid sweep: variant %d of %d is not a scene: %s\n", i + 1, n,
                    tmp ? se.msg : "out of memory");
            free(tmp);
            free(sc);
            free(v);
            return 2;
        }
    }
    free(tmp);
    char outdir[512];
    if (o->outdir) {
        snprintf(outdir, sizeof outdir, "%s", o->outdir);
    } else {
        size_t m = (size_t)snprintf(outdir, sizeof outdir, "out/%s-sweep", sc->scene.name);
        for (int k = 0; k < nvary && m < sizeof outdir; k++)
            m += (size_t)snprintf(outdir + m, sizeof outdir - m, "-%s", vs_[k].key);
    }
    char plotdir[600];
    snprintf(plotdir, sizeof plotdir, "%s/plots", outdir);
    if (util_mkdirs(outdir) || util_mkdirs(plotdir)) {
        fprintf(stderr, "fluid sweep: cannot create %s\n", outdir);
        free(sc);
        free(v);
        return 1;
    }
    for (int i = 0; i < n; i++) {
        char tag[200] = "";
        for (int k = 0; k < nvary; k++) {
            size_t tl = strlen(tag);
            snprintf(tag + tl, sizeof tag - tl, "%s%s", k ? "_" : "", v[i].sets[k]);
        }
        sanitize(tag);
        snprintf(v[i].dir, sizeof v[i].dir, "%s/%02d_%s", outdir, i, tag);
    }
    char exe[1024];
    if (self_path(exe, sizeof exe)) {
        fprintf(stderr, "fluid sweep: cannot find its own executable\n");
        free(sc);
        free(v);
        return 1;
    }
    if (jobs < 1) {
        long nc = sysconf(_SC_NPROCESSORS_ONLN);
        jobs = nc > 0 ? (int)nc : 1;
    }
    if (!o->quiet)
        fprintf(stderr, "fluid sweep: %d variants of %s, %d at a time, into %s/\n", n,
                sc->scene.name, jobs, outdir);
    pid_t *pids = fluid_alloc((size_t)n, sizeof *pids, "pids");
    int next = 0, running = 0, done = 0, failed = 0;
    double t0 = util_now();
    while (done < n) {
        while (running < jobs && next < n) {
            pids[next] = start_variant(exe, scene, sets, nsets, &v[next], o);
            if (pids[next] < 0) {
                v[next].status = 127;
                snprintf(v[next].reason, sizeof v[next].reason, "could not start: %s",
                         strerror(errno));
                done++;
            } else {
                running++;
            }
            next++;
        }
        int st;
        pid_t pid = wait(&st);
        if (pid < 0)
            break;
        for (int i = 0; i < n; i++)
            if (pids[i] == pid) {
                v[i].status = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
                if (v[i].status) {
                    read_reason(&v[i]);
                    failed++;
                }
                if (!o->quiet)
                    fprintf(stderr, "  [%d/%d] %s: %s%s%s (%.0f s)\n", done + 1, n, v[i].label,
                            v[i].status ? "FAILED" : "ok", v[i].status ? ": " : "",
                            v[i].status ? v[i].reason : "", util_now() - t0);
            }
        running--;
        done++;
    }
    free(pids);
    for (int i = 0; i < n; i++)
        load_results(&v[i]);
    int numerics = o->numerics && sc->scene.kind == SCENE_SPH;
    if (numerics && measure_numerics(v, n, scene, sets, nsets, o)) {
        free(v);
        free(sc);
        return 1;
    }
    const char *const *heads = sc->scene.kind == SCENE_TOWER ? tower_heads : sph_heads;
    int rc = write_tables(v, n, vs_, nvary, heads, numerics, outdir);
    /* overlaid curves: column, y label, what it is, file */
    static const char *const tower_plots[][4] = {
        {"h", "h (m)", "level h(t)", "level"},
        {"q", "Q (m^3/s)", "flow Q(t)", "flow"},
        {"v", "v (m/s)", "jet speed v(t)", "speed"}};
    static const char *const sph_plots[][4] = {
        {"front_x", "front x (m)", "front position", "front"},
        {"spray_fraction", "fraction of the particles", "the liquid scattered as spray",
         "spray"},
        {"density_error_max", "|rho - rho0| / rho0", "max density error", "density_error"},
        {"kinetic_energy", "E (J; 2D: J/m)", "kinetic energy", "kinetic_energy"},
        {"mechanical_energy", "E (J; 2D: J/m)", "mechanical energy (lost: dissipated)",
         "mechanical_energy"},
        {"level", "level (m)", "level", "level"},
        {"q", "q", "measured flow", "flow"}};
    int tower = sc->scene.kind == SCENE_TOWER;
    int np = tower ? 3 : (int)(sizeof sph_plots / sizeof sph_plots[0]);
    char path[1200], title[300];
    for (int k = 0; k < np; k++) {
        const char *const *pl = tower ? tower_plots[k] : sph_plots[k];
        int any = 0; /* tank columns exist only for tanks: plot what has data */
        for (int i = 0; i < n; i++)
            if (column(&v[i], pl[0]) >= 0 && v[i].rows > 1) {
                int c = column(&v[i], pl[0]);
                for (int r = 0; r < v[i].rows && !any; r++)
                    any = isfinite(v[i].data[(size_t)r * v[i].cols + c]);
            }
        if (!any)
            continue;
        snprintf(path, sizeof path, "%s/%s.png", plotdir, pl[3]);
        snprintf(title, sizeof title, "%s: %s for each variant", sc->scene.name, pl[2]);
        rc |= overlay_plot(v, n, pl[0], pl[1], title, path);
    }
    /* the side-by-side film */
    if (o->video) {
        int nf = 0;
        for (int i = 0; i < n; i++)
            nf = v[i].frames > nf ? v[i].frames : nf;
        char fdir[700];
        snprintf(fdir, sizeof fdir, "%s/frames", outdir);
        if (nf > 0 && util_mkdirs(fdir) == 0) {
            int W = 1280, H = 720;
            for (int k = 0; k < nf; k++) {
                snprintf(path, sizeof path, "%s/frame_%05d.png", fdir, k);
                if (tile_frame(v, n, k, W, H, path)) {
                    rc = -1;
                    break;
                }
                if (!o->quiet && (k % 30 == 0 || k == nf - 1))
                    fprintf(stderr, "\r  tiling frames %d/%d ", k + 1, nf);
            }
            if (!o->quiet)
                fprintf(stderr, "\n");
            char mp4[800], logp[800];
            snprintf(mp4, sizeof mp4, "%s/sweep.mp4", outdir);
            snprintf(logp, sizeof logp, "%s/ffmpeg.log", outdir);
            int vs = video_encode(fdir, sc->scene.fps, nf, mp4, logp);
            if (vs == VIDEO_OK && !o->quiet)
                printf("video: %s\n", mp4);
            else if (vs != VIDEO_OK)
                fprintf(stderr, "fluid sweep: no sweep.mp4 (%s)\n",
                        vs == VIDEO_NO_FFMPEG ? "ffmpeg not found" : "ffmpeg failed");
        }
    }
    if (!o->quiet)
        fprintf(stderr, "fluid sweep: %d of %d variants ok; results in %s/results.md\n",
                n - failed, n, outdir);
    for (int i = 0; i < n; i++) {
        cJSON_Delete(v[i].summary);
        for (int c = 0; c < v[i].cols; c++)
            free(v[i].names ? v[i].names[c] : NULL);
        free(v[i].names);
        free(v[i].data);
    }
    free(v);
    free(sc);
    return failed || rc ? 1 : 0;
}

/* ---- study files ------------------------------------------------------------------- */

struct study {
    char scene[512];
    char vary[8][256];
    int nvary;
    char set[32][256];
    int nset;
    int numerics; /* numerical_viscosity = yes */
    int bad;
};

/* Split "a | b | c" into trimmed parts. */
static int split_bars(const char *s, char out[][256], int max)
{
    int n = 0;
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", s);
    for (char *t = strtok(buf, "|"); t && n < max; t = strtok(NULL, "|")) {
        while (*t == ' ' || *t == '\t')
            t++;
        char *e = t + strlen(t);
        while (e > t && (e[-1] == ' ' || e[-1] == '\t'))
            *--e = '\0';
        char *hash = strstr(t, " #");
        if (hash)
            *hash = '\0';
        if (*t)
            snprintf(out[n++], 256, "%s", t);
    }
    return n;
}

static int study_handler(void *user, const char *section, const char *name, const char *value)
{
    struct study *s = user;
    if (strcmp(section, "study"))
        return s->bad = 1, 0;
    char v[1024];
    snprintf(v, sizeof v, "%s", value);
    char *hash = strstr(v, " #");
    if (hash)
        *hash = '\0';
    if (!strcmp(name, "scene")) {
        char *e = v + strlen(v);
        while (e > v && e[-1] == ' ')
            *--e = '\0';
        snprintf(s->scene, sizeof s->scene, "%s", v);
    } else if (!strcmp(name, "vary")) {
        s->nvary = split_bars(v, s->vary, 8);
    } else if (!strcmp(name, "set")) {
        s->nset = split_bars(v, s->set, 32);
    } else if (!strcmp(name, "numerical_viscosity")) {
        char *e = v + strlen(v);
        while (e > v && e[-1] == ' ')
            *--e = '\0';
        if (!strcmp(v, "yes"))
            s->numerics = 1;
        else if (strcmp(v, "no"))
            return s->bad = 1, 0;
    } else {
        return s->bad = 1, 0;
    }
    return 1;
}

int sweep_study_main(const char *path, const struct run_options *o, int jobs)
{
    struct study st;
    memset(&st, 0, sizeof st);
    int rc = ini_parse(path, study_handler, &st);
    if (rc < 0) {
        fprintf(stderr, "%s: cannot open study: %s\n", path, strerror(errno));
        return 2;
    }
    if (rc > 0 || st.bad || !st.scene[0] || !st.nvary) {
        fprintf(stderr,
                "%s:%d: expected a [study] section with scene, vary (and set, "
                "numerical_viscosity = yes | no) keys\n",
                path, rc > 0 ? rc : 1);
        return 2;
    }
    const char *vary[8], *sets[32];
    for (int i = 0; i < st.nvary; i++)
        vary[i] = st.vary[i];
    for (int i = 0; i < st.nset; i++)
        sets[i] = st.set[i];
    char scene[1024];
    if (datadir_find(DATADIR_SCENE, st.scene, scene, sizeof scene)) {
        fprintf(stderr, "%s: the study's scene \"%s\" was not found\n", path, st.scene);
        return 2;
    }
    struct run_options ro = *o;
    ro.numerics |= st.numerics;
    return sweep_main(scene, sets, st.nset, vary, st.nvary, &ro, jobs);
}
