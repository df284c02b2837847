/*
 * runner.c - the frame loop shared by every scene kind, and the outputs.
 *
 * Order of a run: create the simulation (the scene is already validated) ->
 * create the output folder and write scene.resolved -> walk the merged
 * schedule of samples and frames: advance, sample, draw -> timeseries.csv,
 * summary.json, plots -> the MP4.  Every file is written under a temporary
 * name and renamed when complete.  A failed advance (instability) still
 * writes the time series recorded so far and a summary saying why.
 */
#include "fluid/runner.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fluid/image.h"
#include "fluid/overlay.h"
#include "fluid/record.h"
#include "fluid/render.h"
#include "fluid/scene.h"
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

/* Remove frame_*.png left by an earlier run, so the video is this run's. */
static void clear_frames(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *e;
    char path[1400];
    while ((e = readdir(d)))
        if (!strncmp(e->d_name, "frame_", 6) &&
            util_path(path, sizeof path, "%s/%s", dir, e->d_name) == 0)
            remove(path);
    closedir(d);
}

int runner_run(const struct scene *sc, const struct run_options *o)
{
    const struct sim_ops *ops = sc->scene.kind == SCENE_TOWER ? &tower_scene_ops : &sph_scene_ops;
    char err[512] = "";
    double wall0 = util_now();
    char outdir[512], plotdir[600], framedir[600], path[1200];
    if (o->outdir)
        snprintf(outdir, sizeof outdir, "%s", o->outdir);
    else
        snprintf(outdir, sizeof outdir, "out/%s", sc->scene.name);
    struct run_options ro = *o;
    ro.outdir_resolved = outdir;
    o = &ro;
    void *sim = ops->create(sc, o, err, sizeof err);
    if (!sim) {
        fprintf(stderr, "fluid: %s: %s\n", sc->path, err);
        return 1;
    }
    snprintf(plotdir, sizeof plotdir, "%s/plots", outdir);
    snprintf(framedir, sizeof framedir, "%s/frames", outdir);
    int status = 1;
    struct record_series *ts = NULL;
    struct render *r = NULL;
    cJSON *root = NULL;
    double *row = NULL;
    struct frame_hud *hud = NULL;
    if (util_mkdirs(outdir) || util_mkdirs(plotdir) || (o->video && util_mkdirs(framedir))) {
        fprintf(stderr, "fluid: cannot create the output folder %s\n", outdir);
        goto out;
    }
    struct util_file rf;
    snprintf(path, sizeof path, "%s/scene.resolved", outdir);
    if (util_file_open(&rf, path))
        goto out;
    scene_write_resolved(sc, rf.fp);
    if (util_file_commit(&rf))
        goto out;

    int video = o->video && ops->draw != NULL;
    int have_ffmpeg = video ? video_have_ffmpeg() : 0;
    if (video && !have_ffmpeg)
        fprintf(stderr, "fluid: ffmpeg not found: the frames will be written but no MP4 "
                        "(install it with: apt-get install ffmpeg)\n");
    if (video) {
        clear_frames(framedir);
        r = render_create(sc->render.width, sc->render.height, sc->render.msaa, err, sizeof err);
        if (!r) {
            fprintf(stderr, "fluid: %s\n", err);
            goto out;
        }
    }
    ts = record_series_create(ops->ncols, ops->columns);
    row = fluid_alloc((size_t)ops->ncols, sizeof *row, "time-series row");
    if (!ts || !row)
        goto out;

    int ns = ops->nsamples(sim), nf = video ? ops->nframes(sim) : 0;
    int i = 0, k = 0, failed = 0;
    struct progress pr = {isatty(2), o->quiet, -1, util_now()};
    double t_render = 0, t_draw = 0, t_read = 0, t_hud = 0, t_png = 0, t_sim = 0;
    hud = fluid_alloc(1, sizeof *hud, "hud");
    if (!hud)
        goto out;
    if (!o->quiet)
        fprintf(stderr, "fluid: running %s (%s, %d samples%s%d frames)\n", sc->scene.name,
                ops->kind, ns, video ? ", " : ", no video", video ? nf : 0);
    if (!video)
        nf = 0;
    while (i < ns || k < nf) {
        double t_s = i < ns ? ops->sample_time(sim, i) : HUGE_VAL;
        double t_f = k < nf ? ops->frame_time(sim, k) : HUGE_VAL;
        double t = fmin(t_s, t_f);
        double a0 = util_now();
        if (ops->advance(sim, t, err, sizeof err)) {
            fprintf(stderr, "%sfluid: %s: %s\n", pr.tty && !o->quiet ? "\n" : "", sc->path, err);
            failed = 1;
            break;
        }
        t_sim += util_now() - a0;
        if (t_s <= t) {
            ops->sample(sim, row);
            if (record_series_add(ts, row))
                goto out;
            i++;
        }
        if (t_f <= t) {
            double r0 = util_now();
            overlay_clear(hud);
            if (ops->draw(sim, r, hud) || render_finish(r)) {
                fprintf(stderr, "fluid: rendering frame %d failed\n", k);
                goto out;
            }
            double dm, rm;
            render_last_timings(r, &dm, &rm);
            t_draw += dm;
            t_read += rm;
            double r1 = util_now();
            int w, h, stride;
            uint8_t *px = render_pixels(r, &w, &h, &stride);
            if (sc->render.hud && overlay_draw(px, w, h, stride, hud)) {
                fprintf(stderr, "fluid: drawing the HUD of frame %d failed\n", k);
                goto out;
            }
            double r2 = util_now();
            snprintf(path, sizeof path, "%s/frame_%05d.png", framedir, k);
            if (image_write_png(path, px, w, h, stride))
                goto out;
            double r3 = util_now();
            t_render += r1 - r0;
            t_hud += r2 - r1;
            t_png += r3 - r2;
            k++;
        }
        progress_show(&pr, video ? k : i, video ? nf : ns, t);
    }

    /* Outputs. */
    if (ops->finalize)
        ops->finalize(sim, ts);
    snprintf(path, sizeof path, "%s/timeseries.csv", outdir);
    if (record_series_write_csv(ts, path))
        goto out;
    double t_enc = 0;
    int video_ok = 0;
    char mp4[1200] = "";
    if (video && !failed && k > 0) {
        snprintf(mp4, sizeof mp4, "%s/%s.mp4", outdir, sc->scene.name);
        char logp[1200];
        snprintf(logp, sizeof logp, "%s/ffmpeg.log", outdir);
        double e0 = util_now();
        int vs = have_ffmpeg ? video_encode(framedir, sc->scene.fps, mp4, logp) : VIDEO_NO_FFMPEG;
        t_enc = util_now() - e0;
        if (vs == VIDEO_FAILED) {
            fprintf(stderr, "fluid: ffmpeg failed; see %s (the frames are kept)\n", logp);
            failed = 1;
        } else if (vs == VIDEO_NO_FFMPEG && o->require_video) {
            failed = 1;
        }
        video_ok = vs == VIDEO_OK;
    }
    root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "scene", sc->scene.name);
    cJSON_AddStringToObject(root, "kind", ops->kind);
    cJSON_AddStringToObject(root, "scene_file", sc->path);
    cJSON_AddStringToObject(root, "fluid_version", FLUID_VERSION);
    cJSON_AddStringToObject(root, "status", failed ? "failed" : "ok");
    if (failed && err[0])
        cJSON_AddStringToObject(root, "error", err);
    scene_to_json(sc, root);
    ops->summary(sim, root);
    record_json_add(root, "rows", ts->rows);
    record_json_add(root, "frames", k);
    double wall = util_now() - wall0;
    record_json_add(root, "wall_seconds", wall);
    record_json_add(root, "simulation_seconds", t_sim);
    if (k > 0) {
        record_json_add(root, "render_ms_per_frame", 1e3 * t_render / k);
        record_json_add(root, "draw_ms_per_frame", t_draw / k);
        record_json_add(root, "readback_ms_per_frame", t_read / k);
        record_json_add(root, "hud_ms_per_frame", 1e3 * t_hud / k);
        record_json_add(root, "png_ms_per_frame", 1e3 * t_png / k);
        record_json_add(root, "encode_ms_per_frame", 1e3 * t_enc / k);
        record_json_add(root, "rendering_seconds", t_render + t_hud + t_png + t_enc);
        cJSON_AddStringToObject(root, "renderer", render_backend(r));
        record_json_add(root, "width", sc->render.width);
        record_json_add(root, "height", sc->render.height);
        record_json_add(root, "fps", sc->scene.fps);
    }
    if (video_ok)
        cJSON_AddStringToObject(root, "video", mp4);
    if (ts->rows > 1 && ops->plots(sim, ts, plotdir))
        fprintf(stderr, "fluid: writing the plots failed\n");
    snprintf(path, sizeof path, "%s/summary.json", outdir);
    if (record_write_json(root, path))
        goto out;
    if (!o->quiet) {
        fprintf(stderr, "fluid: %s %s in %.1f s; results in %s/\n", sc->scene.name,
                failed ? "FAILED" : "done", wall, outdir);
        if (video_ok)
            printf("video: %s\n", mp4);
        else if (video && k > 0)
            printf("frames: %s/ (no video)\n", framedir);
    }
    status = failed ? 1 : 0;
out:
    free(hud);
    cJSON_Delete(root);
    free(row);
    record_series_destroy(ts);
    render_destroy(r);
    ops->destroy(sim);
    return status;
}
