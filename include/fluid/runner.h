/*
 * runner.h - the one frame loop shared by every scene kind.
 *
 * A scene kind (tower, sph) plugs in through struct sim_ops: create from the
 * scene, advance to a time, sample a time-series row, draw a frame, add its
 * headline results to the summary, write its plots.  The runner owns the
 * schedule (frames and samples), the progress display and the output folder.
 */
#ifndef FLUID_RUNNER_H
#define FLUID_RUNNER_H

#include <stddef.h>

struct scene;
struct cJSON;
struct record_series;
struct render;
struct frame_hud;

struct run_options {
    const char *outdir; /* NULL = out/<scene name> */
    int quiet;
    int video; /* 0 = --no-video */
    int require_video; /* exit 1 when ffmpeg is missing */
    int threads; /* 0 = OpenMP default */
    int vtk;
    int brute_neighbours;
    const char *outdir_resolved; /* set by the runner: the output folder */
};

struct sim_ops {
    const char *kind;
    /* Create the simulation; on failure write a one-line reason to err and
     * return NULL. */
    void *(*create)(const struct scene *sc, const struct run_options *o, char *err, size_t cap);
    void (*destroy)(void *self);
    double (*end_time)(void *self);     /* simulated seconds of the run */
    int (*nsamples)(void *self);        /* rows of the time series */
    double (*sample_time)(void *self, int i);
    int (*nframes)(void *self);         /* video frames */
    double (*frame_time)(void *self, int k);
    /* Advance to simulated time t (never backwards).  0 ok; otherwise err
     * holds the reason (instability, ...) and the run stops with status 1. */
    int (*advance)(void *self, double t, char *err, size_t cap);
    int ncols;
    const char *const *columns;
    void (*sample)(void *self, double *row);
    /* Draw the current state (NULL: the kind has no film yet). */
    int (*draw)(void *self, struct render *r, struct frame_hud *hud);
    /* After the last sample, before anything is written: fill columns that
     * need the whole series (smoothed rates).  May be NULL. */
    void (*finalize)(void *self, struct record_series *ts);
    /* Headline numbers into the summary object. */
    void (*summary)(void *self, struct cJSON *root);
    /* Plots into <outdir>/plots from the recorded series. 0 ok. */
    int (*plots)(void *self, const struct record_series *ts, const char *plotdir);
};

extern const struct sim_ops tower_scene_ops;
extern const struct sim_ops sph_scene_ops;

/* Run a loaded scene: returns the process exit status (0, or 1 when the run
 * failed). */
int runner_run(const struct scene *sc, const struct run_options *o);

#endif
