/*
 * runner.c - the frame loop shared by every scene kind, and the outputs.
 *
 * A run is four stages over one struct run:
 *   prepare_outputs  the output folder (a previous run's leftovers removed,
 *                    a foreign non-empty folder refused), scene.resolved
 *   step_and_record  walk the merged schedule of samples and frames:
 *                    advance, sample, draw (render_frame); checkpoints every
 *                    output.checkpoint wall seconds; stops at a signal
 *   encode_video     the MP4 from the frames so far, checked before it gets
 *                    its name
 *   finalise         timeseries.csv, plots, summary.json with the status
 * Every file is written under a unique temporary and renamed when complete.
 * A failed advance (instability), a failed write or a signal still writes
 * the time series recorded so far and a summary saying why.
 *
 * runner_resume rebuilds the same struct run from a checkpoint and enters
 * step_and_record where the checkpoint left it.
 */
#include "fluid/runner.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fluid/checkpoint.h"
#include "fluid/frames.h"
#include "fluid/overlay.h"
#include "fluid/record.h"
#include "fluid/render.h"
#include "fluid/scene.h"
#include "fluid/signals.h"
#include "fluid/sph.h"
#include "fluid/util.h"
#include "fluid/video.h"

struct progress {
    int tty, quiet, last_decile;
    double start;
};

static void progress_show(struct progress *p, int done, int total, double t)
{
    if (p->quiet || total <= 0)
        return;
    double frac = (double)done / total, el = util_now() - p->start;
    double eta = frac > 0 ? el * (1 - frac) / frac : 0;
    if (p->tty) {
        char bar[31];
        int n = (int)(frac * 30);
        for (int i = 0; i < 30; i++)
            bar[i] = i < n ? '#' : '.';
        bar[30] = '\0';
        fprintf(stderr, "\r  [%s] %3.0f%%  %d/%d  t = %-10.4g  ETA %4.0f s ", bar, 100 * frac,
                done, total, t, eta);
        if (done == total)
            fputc('\n', stderr);
    } else {
        int dec = (int)(frac * 10);
        if (dec != p->last_decile || done == total) {
            fprintf(stderr, "  %3.0f%%  %d/%d  t = %.6g s  elapsed %.1f s  ETA %.0f s\n",
                    100 * frac, done, total, t, el, eta);
            p->last_decile = dec;
        }
    }
}

/* The state of one run. */
struct run {
    const struct scene *sc;
    const struct sim_ops *ops;
    struct run_options o;
    void *sim;
    char outdir[1024], plotdir[1100], framedir[1100], ckpt_path[1100];
    struct record_series *ts;
    double *row;
    struct render *r;
    struct frame_hud *hud;
    int video, have_ffmpeg;
    int ns, nf, i, k;
    struct progress pr;
    double t_render, t_draw, t_read, t_hud, t_png, t_sim, t_enc;
    double wall0, wall_before; /* this session's start; earlier sessions' seconds */
    double last_ckpt;
    uint64_t scene_hash;
    int signal; /* the signal that stopped the run, or 0 */
    int failed;
    char err[1024];
    char warning[256];
    char mp4[1200];
    int video_ok;
    struct run_estimate est;
    int resumed;                 /* frames of an earlier session are on disk */
    struct frame_sink *sink;     /* PNG frames and the stream, off the main thread */
    struct video_stream *stream; /* the film, encoded while it renders */
    double t_wait, t_stream;     /* main waiting for the queue; worker feeding ffmpeg */
};

/* ---- prepare outputs --------------------------------------------------------- */

/* What a run writes into its folder; a folder holding only these (and our
 * hidden temporaries) is a previous run's. */
static int known_output(const char *name)
{
    static const char *const names[] = {"summary.json", "timeseries.csv", "scene.resolved",
                                        "ffmpeg.log",   CKPT_FILE,        "particles.pvd",
                                        "plots",        "frames",         "vtk"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (!strcmp(name, names[i]))
            return 1;
    size_t n = strlen(name);
    if (n > 4 && !strcmp(name + n - 4, ".mp4"))
        return 1;
    return name[0] == '.' && n > 4 && !strcmp(name + n - 4, ".tmp");
}

/* Remove the files matching prefix/suffix in dir (a previous run's frames,
 * plots or VTK files). */
static void remove_matching(const char *dir, const char *prefix, const char *suffix)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *e;
    char path[1400];
    while ((e = readdir(d))) {
        size_t n = strlen(e->d_name), ns = strlen(suffix);
        if (!strncmp(e->d_name, prefix, strlen(prefix)) && n >= ns &&
            !strcmp(e->d_name + n - ns, suffix) &&
            util_path(path, sizeof path, "%s/%s", dir, e->d_name) == 0)
            remove(path);
    }
    closedir(d);
}

/* A new run in an existing folder: refuse a foreign non-empty folder, else
 * remove the previous run's outputs so that none is left beside the new
 * ones (an old video next to a new summary).  Other runs' temporaries are
 * left alone: they may be live. */
static int clean_previous_run(struct run *R)
{
    DIR *d = opendir(R->outdir);
    if (!d)
        return 0; /* created below */
    struct dirent *e;
    int foreign = 0;
    char first[256] = "";
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        if (!known_output(e->d_name)) {
            foreign = 1;
            snprintf(first, sizeof first, "%s", e->d_name);
            break;
        }
    }
    closedir(d);
    if (foreign) {
        fprintf(stderr,
                "fluid: %s is not empty and is not the output of a fluid run (it holds \"%s\"): "
                "choose another folder with -o\n",
                R->outdir, first);
        return -1;
    }
    static const char *const files[] = {"summary.json", "timeseries.csv", "scene.resolved",
                                        "ffmpeg.log", CKPT_FILE, "particles.pvd"};
    char path[1200];
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
        if (util_path(path, sizeof path, "%s/%s", R->outdir, files[i]) == 0)
            remove(path);
    remove_matching(R->outdir, "", ".mp4");
    remove_matching(R->plotdir, "", ".png");
    remove_matching(R->framedir, "frame_", ".png");
    if (util_path(path, sizeof path, "%s/vtk", R->outdir) == 0)
        remove_matching(path, "particles_", ".vtu");
    return 0;
}

/* The resolved scene, as text: written to scene.resolved, hashed for the
 * checkpoints. */
static char *resolved_text(const struct scene *sc, size_t *len)
{
    char *buf = NULL;
    FILE *m = open_memstream(&buf, len);
    if (!m)
        return NULL;
    scene_write_resolved(sc, m);
    if (fclose(m) != 0) {
        free(buf);
        return NULL;
    }
    return buf;
}

static int prepare_outputs(struct run *R, int resume)
{
    if (!resume && clean_previous_run(R))
        return 2;
    if (util_mkdirs(R->outdir) || util_mkdirs(R->plotdir) ||
        (R->video && util_mkdirs(R->framedir))) {
        /* a path through a file is the request's fault (2); a full disk
         * or missing rights the machine's (1) */
        int e = errno, asked = e == ENOTDIR || e == EEXIST || e == ENAMETOOLONG;
        fprintf(stderr, "fluid: cannot create the output folder %s: %s%s\n", R->outdir,
                strerror(e), asked ? " (a file stands where a folder is needed: choose another -o)"
                                   : "");
        return asked ? 2 : 1;
    }
    if (resume)
        return 0;
    size_t len = 0;
    char *text = resolved_text(R->sc, &len);
    if (!text) {
        fprintf(stderr, "fluid: out of memory writing scene.resolved\n");
        return 1;
    }
    R->scene_hash = ckpt_fnv(CKPT_FNV_SEED, text, len);
    struct util_file rf;
    char path[1200];
    int rc = 1;
    if (util_path(path, sizeof path, "%s/scene.resolved", R->outdir) == 0 &&
        util_file_open(&rf, path) == 0) {
        fwrite(text, 1, len, rf.fp);
        rc = util_file_commit(&rf) ? 1 : 0;
    }
    free(text);
    return rc;
}

/* ---- checkpoints ------------------------------------------------------------- */

/* The run options a resumed run must keep (the rest is the scene). */
struct saved_options {
    int video, require_video, vtk, brute_neighbours;
};

static int checkpoint_write(struct run *R)
{
    /* the frames so far must be on disk: a resumed run films them */
    if (R->sink && frame_sink_flush(R->sink, R->err, sizeof R->err))
        return -1;
    struct ckpt c;
    if (ckpt_write_begin(&c, R->ckpt_path, R->scene_hash))
        return -1;
    struct saved_options so = {R->o.video, R->o.require_video, R->o.vtk, R->o.brute_neighbours};
    CKPT_PUT(&c, so);
    CKPT_PUT(&c, R->ns);
    CKPT_PUT(&c, R->nf);
    CKPT_PUT(&c, R->i);
    CKPT_PUT(&c, R->k);
    double timings[8] = {R->t_render, R->t_draw, R->t_read, R->t_hud,
                         R->t_png,    R->t_sim,  R->wall_before + util_now() - R->wall0, 0};
    CKPT_PUT(&c, timings);
    CKPT_PUT(&c, R->ts->ncols);
    ckpt_put_array(&c, R->ts->data, (size_t)R->ts->rows * (size_t)R->ts->ncols, sizeof(double));
    if (R->ops->save(R->sim, &c)) {
        util_file_abort(&c.file);
        return -1;
    }
    if (ckpt_write_end(&c)) {
        fprintf(stderr, "fluid: writing the checkpoint %s failed\n", R->ckpt_path);
        return -1;
    }
    R->last_ckpt = util_now();
    return 0;
}

/* ---- step and record ---------------------------------------------------------- */

static int render_frame(struct run *R)
{
    double r0 = util_now();
    overlay_clear(R->hud);
    if (R->ops->draw(R->sim, R->r, R->hud) || render_finish(R->r)) {
        snprintf(R->err, sizeof R->err, "rendering frame %d failed", R->k);
        return -1;
    }
    double dm, rm;
    render_last_timings(R->r, &dm, &rm);
    R->t_draw += dm;
    R->t_read += rm;
    double r1 = util_now();
    int w, h, stride;
    uint8_t *px = render_pixels(R->r, &w, &h, &stride);
    if (R->sc->render.hud && overlay_draw(px, w, h, stride, R->hud)) {
        snprintf(R->err, sizeof R->err, "drawing the HUD of frame %d failed", R->k);
        return -1;
    }
    double r2 = util_now();
    if (frame_sink_push(R->sink, R->k, px, stride, R->err, sizeof R->err))
        return -1;
    double r3 = util_now();
    R->t_render += r1 - r0;
    R->t_hud += r2 - r1;
    R->t_png += r3 - r2;
    R->k++;
    return 0;
}

static void step_and_record(struct run *R)
{
    const struct sim_ops *ops = R->ops;
    double every = R->sc->output.checkpoint;
    while (R->i < R->ns || R->k < R->nf) {
        if ((R->signal = signals_pending()))
            break;
        double t_s = R->i < R->ns ? ops->sample_time(R->sim, R->i) : HUGE_VAL;
        double t_f = R->k < R->nf ? ops->frame_time(R->sim, R->k) : HUGE_VAL;
        double t = fmin(t_s, t_f);
        double a0 = util_now();
        int rc = ops->advance(R->sim, t, R->err, sizeof R->err);
        R->t_sim += util_now() - a0;
        if (rc == RUN_STOPPED) {
            R->signal = signals_pending();
            break;
        }
        if (rc) {
            fprintf(stderr, "%sfluid: %s: %s\n", R->pr.tty && !R->o.quiet ? "\n" : "",
                    R->sc->path, R->err);
            R->failed = 1;
            break;
        }
        if (t_s <= t) {
            if (ops->sample(R->sim, R->row, R->err, sizeof R->err)) {
                R->failed = 1;
                break;
            }
            if (record_series_add(R->ts, R->row)) {
                snprintf(R->err, sizeof R->err, "out of memory for the time series");
                R->failed = 1;
                break;
            }
            R->i++;
        }
        if (t_f <= t) {
            if (render_frame(R)) {
                R->failed = 1;
                break;
            }
        }
        progress_show(&R->pr, R->video ? R->k : R->i, R->video ? R->nf : R->ns, t);
        if (every > 0 && util_now() - R->last_ckpt >= every && (R->i < R->ns || R->k < R->nf))
            checkpoint_write(R); /* a failed checkpoint is said, and the run goes on */
    }
    if (R->signal && every > 0)
        checkpoint_write(R); /* resume from where the signal stopped us */
    if (R->signal && !R->o.quiet && R->pr.tty)
        fputc('\n', stderr);
}

/* ---- encode ------------------------------------------------------------------ */

static void encode_video(struct run *R)
{
    if (!R->video)
        return;
    struct frame_sink_stats st = {0};
    char err[512];
    if (frame_sink_close(R->sink, &st, err, sizeof err) && !R->failed) {
        snprintf(R->err, sizeof R->err, "%s", err);
        R->failed = 1;
    }
    R->sink = NULL;
    R->t_png = st.png_seconds; /* the worker's, beside the rendering */
    R->t_stream = st.stream_seconds;
    R->t_wait = st.wait_seconds;
    if (R->failed || R->k == 0) {
        video_stream_abort(R->stream);
        R->stream = NULL;
        return;
    }
    snprintf(R->mp4, sizeof R->mp4, "%s/%s.mp4", R->outdir, R->sc->scene.name);
    char logp[1200];
    snprintf(logp, sizeof logp, "%s/ffmpeg.log", R->outdir);
    if (R->signal && R->have_ffmpeg && !R->o.quiet)
        fprintf(stderr, "fluid: interrupted: finishing the film from its %d frames (Ctrl-C "
                        "again to stop at once)\n",
                R->k);
    double e0 = util_now();
    int vs;
    if (R->stream && !st.stream_failed) {
        vs = video_stream_close(R->stream, R->k);
    } else {
        /* no stream (a resumed run, or ffmpeg left the pipe): from the PNGs */
        video_stream_abort(R->stream);
        vs = R->have_ffmpeg ? video_encode(R->framedir, R->sc->scene.fps, R->k, R->mp4, logp)
                            : VIDEO_NO_FFMPEG;
    }
    R->stream = NULL;
    R->t_enc = util_now() - e0;
    if (vs == VIDEO_INTERRUPTED) {
        if (!R->signal)
            R->signal = signals_pending();
    } else if (vs == VIDEO_FAILED) {
        fprintf(stderr, "fluid: ffmpeg failed; see %s (the frames are kept)\n", logp);
        snprintf(R->err, sizeof R->err, "encoding the video failed (see ffmpeg.log)");
        R->failed = 1;
    } else if (vs == VIDEO_NO_FFMPEG && R->o.require_video) {
        snprintf(R->err, sizeof R->err, "ffmpeg not found (--require-video)");
        R->failed = 1;
    }
    R->video_ok = vs == VIDEO_OK;
}

/* ---- finalise ---------------------------------------------------------------- */

static const char *status_name(const struct run *R)
{
    if (R->failed)
        return "failed";
    if (R->signal)
        return "interrupted";
    return R->warning[0] ? "warning" : "ok";
}

/* A failed write after the loop: the run fails, and the first reason is kept. */
static void fail(struct run *R, const char *what)
{
    if (!R->failed || !R->err[0])
        snprintf(R->err, sizeof R->err, "%s", what);
    R->failed = 1;
}

static int finalise(struct run *R)
{
    const struct sim_ops *ops = R->ops;
    const struct scene *sc = R->sc;
    char path[1200];
    if (ops->finalize)
        ops->finalize(R->sim, R->ts);
    if (!R->failed && !R->signal && ops->warning)
        ops->warning(R->sim, R->warning, sizeof R->warning);
    snprintf(path, sizeof path, "%s/timeseries.csv", R->outdir);
    if (record_series_write_csv(R->ts, path))
        fail(R, "writing timeseries.csv failed");
    if (R->ts->rows > 1 && ops->plots(R->sim, R->ts, R->plotdir))
        fail(R, "writing the plots failed");
    cJSON *root = cJSON_CreateObject();
    if (!root)
        return 1;
    cJSON_AddStringToObject(root, "scene", sc->scene.name);
    cJSON_AddStringToObject(root, "kind", ops->kind);
    cJSON_AddStringToObject(root, "scene_file", sc->path);
    cJSON_AddStringToObject(root, "fluid_version", FLUID_VERSION);
    cJSON_AddStringToObject(root, "status", status_name(R));
    if (R->failed && R->err[0])
        cJSON_AddStringToObject(root, "error", R->err);
    if (R->warning[0])
        cJSON_AddStringToObject(root, "warning", R->warning);
    if (R->signal)
        cJSON_AddStringToObject(root, "signal", R->signal == SIGINT ? "SIGINT" : "SIGTERM");
    scene_to_json(sc, root);
    ops->summary(R->sim, root);
    if (R->est.bytes > 0) {
        cJSON *res = cJSON_AddObjectToObject(root, "resources_estimated");
        record_json_add(res, "particles", R->est.particles);
        record_json_add(res, "boundary_particles", R->est.boundary_particles);
        record_json_add(res, "grid_cells", R->est.cells);
        record_json_add(res, "bytes", R->est.bytes);
    }
    record_json_add(root, "rows", R->ts->rows);
    record_json_add(root, "frames", R->k);
    double wall = R->wall_before + util_now() - R->wall0;
    record_json_add(root, "wall_seconds", wall);
    record_json_add(root, "simulation_seconds", R->t_sim);
    int k = R->k;
    if (k > 0) {
        record_json_add(root, "render_ms_per_frame", 1e3 * R->t_render / k);
        record_json_add(root, "draw_ms_per_frame", R->t_draw / k);
        record_json_add(root, "readback_ms_per_frame", R->t_read / k);
        record_json_add(root, "hud_ms_per_frame", 1e3 * R->t_hud / k);
        /* PNG and encoding run beside the rendering (frames.h): their
         * times overlap it, and the wall time shows what they cost */
        record_json_add(root, "png_ms_per_frame", 1e3 * R->t_png / k);
        record_json_add(root, "stream_ms_per_frame", 1e3 * R->t_stream / k);
        record_json_add(root, "queue_wait_ms_per_frame", 1e3 * R->t_wait / k);
        record_json_add(root, "encode_ms_per_frame", 1e3 * R->t_enc / k);
        record_json_add(root, "rendering_seconds", R->t_render + R->t_hud + R->t_wait + R->t_enc);
        if (R->r)
            cJSON_AddStringToObject(root, "renderer", render_backend(R->r));
        record_json_add(root, "width", sc->render.width);
        record_json_add(root, "height", sc->render.height);
        record_json_add(root, "fps", sc->scene.fps);
    }
    if (R->video_ok)
        cJSON_AddStringToObject(root, "video", R->mp4);
    snprintf(path, sizeof path, "%s/summary.json", R->outdir);
    int json_failed = record_write_json(root, path) != 0;
    cJSON_Delete(root);
    if (json_failed)
        fail(R, "writing summary.json failed");
    /* A finished run has nothing to resume; an interrupted one keeps it. */
    if (!R->signal)
        remove(R->ckpt_path);
    if (R->o.quiet && !R->signal && !R->failed && !R->warning[0])
        return 0;
    if (R->warning[0])
        fprintf(stderr, "fluid: warning: %s\n", R->warning);
    if (R->signal) {
        int resumable = access(R->ckpt_path, F_OK) == 0;
        fprintf(stderr, "fluid: %s interrupted by %s at frame %d/%d, sample %d/%d; outputs so far "
                        "in %s/%s%s%s\n",
                sc->scene.name, R->signal == SIGINT ? "SIGINT" : "SIGTERM", R->k, R->nf, R->i,
                R->ns, R->outdir, resumable ? " (continue with: fluid resume " : "",
                resumable ? R->outdir : "", resumable ? ")" : "");
    } else if (!R->o.quiet) {
        fprintf(stderr, "fluid: %s %s in %.1f s; results in %s/\n", sc->scene.name,
                R->failed ? "FAILED" : "done", wall, R->outdir);
    }
    if (!R->o.quiet) {
        if (R->video_ok)
            printf("video: %s\n", R->mp4);
        else if (R->video && k > 0 && !R->failed)
            printf("frames: %s/ (no video)\n", R->framedir);
    }
    if (R->failed)
        return 1;
    return R->signal ? signals_exit_status(R->signal) : 0;
}

/* ---- resources --------------------------------------------------------------- */

/* The memory a run may take: --max-memory, else what the kernel says is
 * available (MemAvailable), else the physical memory. */
static double memory_allowed(const struct run_options *o, const char **what)
{
    if (o->max_memory > 0) {
        *what = "--max-memory";
        return o->max_memory;
    }
    *what = "the available memory";
    FILE *fp = fopen("/proc/meminfo", "r");
    char line[256];
    double kb = 0;
    while (fp && fgets(line, sizeof line, fp))
        if (sscanf(line, "MemAvailable: %lf kB", &kb) == 1)
            break;
    if (fp)
        fclose(fp);
    if (kb > 0)
        return kb * 1024;
    *what = "the physical memory";
    return (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
}

/* The scene kind's plug-in. */
static const struct sim_ops *kind_ops(const struct scene *sc)
{
    return sc->scene.kind == SCENE_TOWER ? &tower_scene_ops : &sph_scene_ops;
}

static void estimate(const struct scene *sc, struct run_estimate *e)
{
    const struct sim_ops *ops = kind_ops(sc);
    memset(e, 0, sizeof *e);
    if (ops->estimate)
        ops->estimate(sc, e);
}

int runner_check_resources(const struct scene *sc, const struct run_options *o,
                           struct run_estimate *e)
{
    estimate(sc, e);
    const char *what;
    double allowed = memory_allowed(o, &what);
    if (e->bytes <= allowed && e->particles <= SPH_MAX_PARTICLES)
        return 0;
    const char *key = e->cells * 12 > 0.5 * e->bytes ? "[domain] (or fluid.kernel_radius)"
                                                      : "fluid.particle_spacing or the blocks";
    if (e->particles > SPH_MAX_PARTICLES)
        fprintf(stderr, "%s: %.3g particles exceed the limit of %d: raise %s\n", sc->path,
                e->particles, SPH_MAX_PARTICLES, "fluid.particle_spacing or shrink the blocks");
    else
        fprintf(stderr,
                "%s: the run needs about %.3g GB (%.3g particles, %.3g boundary particles, %.3g "
                "grid cells), more than %s (%.3g GB): change %s\n",
                sc->path, e->bytes / 1e9, e->particles, e->boundary_particles, e->cells, what,
                allowed / 1e9, key);
    return 2;
}

int runner_print_estimate(const struct scene *sc, const struct run_options *o, FILE *fp)
{
    struct run_estimate e;
    int rc = runner_check_resources(sc, o, &e);
    if (e.bytes > 0)
        fprintf(fp, "\nresources (estimated): %.0f particles, %.0f boundary particles, %.0f grid "
                    "cells, %.3g MB%s\n",
                    e.particles, e.boundary_particles, e.cells, e.bytes / 1e6,
                    rc ? " (too much: see the message above)" : "");
    const struct sim_ops *ops = kind_ops(sc);
    char err[512];
    double built = -1;
    if (!rc && ops->validate && (rc = ops->validate(sc, err, sizeof err, &built)))
        fprintf(stderr, "%s\n", err);
    else if (!rc && built >= 0 && built != e.particles)
        fprintf(fp, "built: %.0f fluid particles (%.0f of the estimate's lattice points lie "
                    "outside a ball block or inside a solid)\n",
                built, e.particles - built);
    return rc;
}

/* ---- the run ------------------------------------------------------------------ */

static int run_init(struct run *R, const struct scene *sc, const struct run_options *o,
                    const char *outdir)
{
    memset(R, 0, sizeof *R);
    R->sc = sc;
    R->ops = kind_ops(sc);
    R->o = *o;
    R->wall0 = util_now();
    R->last_ckpt = R->wall0;
    if (util_path(R->outdir, sizeof R->outdir, "%s", outdir) ||
        util_path(R->plotdir, sizeof R->plotdir, "%s/plots", outdir) ||
        util_path(R->framedir, sizeof R->framedir, "%s/frames", outdir) ||
        util_path(R->ckpt_path, sizeof R->ckpt_path, "%s/%s", outdir, CKPT_FILE)) {
        fprintf(stderr, "fluid: the output folder's path is too long (%zu bytes; at most %zu)\n",
                strlen(outdir), sizeof R->outdir - 64);
        return 2;
    }
    R->o.outdir_resolved = R->outdir;
    R->video = R->o.video && R->ops->draw != NULL;
    return 0;
}

/* Create what the loop needs once the simulation exists. */
static int run_start(struct run *R)
{
    R->have_ffmpeg = R->video ? video_have_ffmpeg() : 0;
    if (R->video && !R->have_ffmpeg)
        fprintf(stderr, "fluid: ffmpeg not found: the frames will be written but no MP4 "
                        "(install it with: apt-get install ffmpeg)\n");
    if (R->video) {
        R->r = render_create(R->sc->render.width, R->sc->render.height, R->sc->render.msaa,
                             R->err, sizeof R->err);
        if (!R->r) {
            fprintf(stderr, "fluid: %s\n", R->err);
            return 1;
        }
    }
    if (R->video) {
        int w = R->sc->render.width, h = R->sc->render.height;
        if (R->have_ffmpeg && !R->resumed) {
            char mp4[1200], logp[1200];
            snprintf(mp4, sizeof mp4, "%s/%s.mp4", R->outdir, R->sc->scene.name);
            snprintf(logp, sizeof logp, "%s/ffmpeg.log", R->outdir);
            R->stream = video_stream_open(mp4, w, h, R->sc->scene.fps, logp);
        }
        R->sink = frame_sink_open(R->framedir, w, h, R->stream);
        if (!R->sink)
            return 1;
    }
    R->ts = record_series_create(R->ops->ncols, R->ops->columns);
    R->row = fluid_alloc((size_t)R->ops->ncols, sizeof *R->row, "time-series row");
    R->hud = fluid_alloc(1, sizeof *R->hud, "hud");
    if (!R->ts || !R->row || !R->hud)
        return 1;
    R->ns = R->ops->nsamples(R->sim);
    R->nf = R->video ? R->ops->nframes(R->sim) : 0;
    R->pr = (struct progress){isatty(2), R->o.quiet, -1, util_now()};
    return 0;
}

static void run_free(struct run *R)
{
    frame_sink_close(R->sink, NULL, R->err, sizeof R->err);
    video_stream_abort(R->stream);
    free(R->hud);
    free(R->row);
    record_series_destroy(R->ts);
    render_destroy(R->r);
    if (R->sim)
        R->ops->destroy(R->sim);
}

static int run_body(struct run *R)
{
    signals_install();
    step_and_record(R);
    encode_video(R);
    return finalise(R);
}

int runner_run(const struct scene *sc, const struct run_options *o)
{
    char def[600];
    snprintf(def, sizeof def, "out/%s", sc->scene.name); /* names are short (scene.c) */
    struct run R;
    int rc = run_init(&R, sc, o, o->outdir ? o->outdir : def);
    if (rc)
        return rc;
    struct run_estimate e;
    if (runner_check_resources(sc, o, &e))
        return 2;
    R.sim = R.ops->create(sc, &R.o, R.err, sizeof R.err);
    if (!R.sim) {
        /* the scene's fault (exit status 2), or the machine's (1) */
        char why[sizeof R.err];
        if (R.ops->validate && R.ops->validate(sc, why, sizeof why, NULL) == 2) {
            fprintf(stderr, "%s\n", why);
            return 2;
        }
        fprintf(stderr, "fluid: %s: %s\n", sc->path, R.err);
        return 1;
    }
    R.est = e;
    rc = prepare_outputs(&R, 0);
    if (!rc)
        rc = run_start(&R);
    if (!rc) {
        if (!R.o.quiet)
        {
            char fr[32] = "no video";
            if (R.video)
                snprintf(fr, sizeof fr, "%d frames", R.nf);
            fprintf(stderr, "fluid: running %s (%s, %d samples, %s)\n", sc->scene.name,
                    R.ops->kind, R.ns, fr);
        }
        rc = run_body(&R);
    }
    run_free(&R);
    return rc;
}

int runner_resume(const char *dir, const struct run_options *o)
{
    char scene_path[1100], ckpt_path[1100];
    if (util_path(scene_path, sizeof scene_path, "%s/scene.resolved", dir) ||
        util_path(ckpt_path, sizeof ckpt_path, "%s/%s", dir, CKPT_FILE)) {
        fprintf(stderr, "fluid resume: the path is too long: %s\n", dir);
        return 2;
    }
    FILE *fp = fopen(scene_path, "rb");
    if (!fp) {
        fprintf(stderr, "fluid resume: %s: no scene.resolved here (%s): not a fluid run\n", dir,
                strerror(errno));
        return 2;
    }
    uint64_t h = CKPT_FNV_SEED;
    char buf[8192];
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, fp)) > 0)
        h = ckpt_fnv(h, buf, got);
    fclose(fp);
    struct ckpt c;
    if (access(ckpt_path, F_OK) != 0) {
        fprintf(stderr, "fluid resume: %s has no checkpoint (%s): the run finished, or it was "
                        "started with output.checkpoint = 0\n",
                dir, CKPT_FILE);
        return 2;
    }
    if (ckpt_read_begin(&c, ckpt_path, h)) {
        fprintf(stderr, "fluid resume: refused: %s\n", c.why);
        return 2;
    }
    struct scene *sc = fluid_alloc(1, sizeof *sc, "scene");
    struct scene_error se;
    if (!sc || scene_load(sc, scene_path, NULL, 0, &se)) {
        if (sc)
            fprintf(stderr, "%s\n", se.msg);
        fclose(c.fp);
        free(sc);
        return 2;
    }
    struct saved_options so;
    CKPT_GET(&c, so);
    struct run_options ro = *o;
    ro.outdir = dir;
    ro.video = so.video;
    ro.require_video = so.require_video;
    ro.vtk = so.vtk;
    ro.brute_neighbours = so.brute_neighbours;
    struct run R;
    int rc = run_init(&R, sc, &ro, dir);
    if (!rc) {
        R.scene_hash = h;
        estimate(sc, &R.est);
        R.sim = R.ops->create(sc, &R.o, R.err, sizeof R.err);
        if (!R.sim) {
            fprintf(stderr, "fluid resume: %s: %s\n", scene_path, R.err);
            rc = 1;
        }
    }
    if (!rc)
        rc = prepare_outputs(&R, 1);
    R.resumed = 1;
    if (!rc)
        rc = run_start(&R);
    if (!rc) {
        int ns, nf, ncols;
        double timings[8];
        CKPT_GET(&c, ns);
        CKPT_GET(&c, nf);
        CKPT_GET(&c, R.i);
        CKPT_GET(&c, R.k);
        CKPT_GET(&c, timings);
        CKPT_GET(&c, ncols);
        size_t n = 0;
        double *data = ckpt_get_array(&c, &n, sizeof(double), (size_t)1 << 32);
        int bad = c.bad || ns != R.ns || nf != R.nf || ncols != R.ts->ncols ||
                  (ncols > 0 && n % (size_t)ncols) || R.i < 0 || R.i > ns || R.k < 0 || R.k > nf;
        for (size_t r = 0; !bad && ncols > 0 && r < n / (size_t)ncols; r++)
            bad = record_series_add(R.ts, data + r * (size_t)ncols) != 0;
        free(data);
        if (!bad)
            bad = R.ops->load(R.sim, &c) != 0;
        if (bad || ckpt_read_end(&c)) {
            fprintf(stderr, "fluid resume: %s: the checkpoint does not match its scene, or is "
                            "corrupt\n",
                    ckpt_path);
            rc = 2;
        } else {
            R.t_render = timings[0], R.t_draw = timings[1], R.t_read = timings[2];
            R.t_hud = timings[3], R.t_png = timings[4], R.t_sim = timings[5];
            R.wall_before = timings[6];
            c.fp = NULL;
            if (!R.o.quiet)
                fprintf(stderr, "fluid: resuming %s at frame %d/%d, sample %d/%d\n",
                        sc->scene.name, R.k, R.nf, R.i, R.ns);
            rc = run_body(&R);
        }
    }
    if (c.fp)
        fclose(c.fp);
    run_free(&R);
    free(sc);
    return rc;
}
