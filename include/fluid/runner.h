/*
 * runner.h - the one frame loop shared by every scene kind.
 *
 * A scene kind (tower, sph) plugs in through struct sim_ops: create from the
 * scene, advance to a time, sample a time-series row, draw a frame, add its
 * headline results to the summary, write its plots, save and load its
 * state for a checkpoint.  The runner owns the schedule (frames and
 * samples), the progress display, the output folder, the signals and the
 * checkpoints.
 *
 * A run ends with one status, in summary.json and the exit code:
 *   ok          everything written (exit 0)
 *   warning     everything written, but a result is suspect: more than
 *               RUN_LOST_FRACTION of the particles left the domain (exit 0)
 *   failed      the simulation went unstable, or an output could not be
 *               written; "error" says which (exit 1)
 *   interrupted SIGINT / SIGTERM: the outputs so far, a checkpoint to
 *               resume from when checkpoints are on (exit 130 / 143)
 */
#ifndef FLUID_RUNNER_H
#define FLUID_RUNNER_H

#include <stddef.h>
#include <stdio.h>

struct scene;
struct ckpt;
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
    int numerics; /* sweep, study: measure each variant's numerical viscosity (numerics.h) */
    int brute_neighbours;
    double max_memory; /* bytes; 0 = the machine's available memory */
    const char *outdir_resolved; /* set by the runner: the output folder */
};

/* A run that loses more than this fraction of its particles out of the
 * domain ends with status "warning". */
#define RUN_LOST_FRACTION 0.01

/* advance's return when a signal stopped it between two steps. */
#define RUN_STOPPED 1

/* What a run will allocate, estimated from the scene alone. */
struct run_estimate {
    double particles, boundary_particles, cells;
    double bytes;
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
    /* Advance to simulated time t (never backwards).  0 ok; RUN_STOPPED
     * when signals_pending() stopped it early (it resumes from there); < 0:
     * err holds the reason (instability, ...) and the run fails. */
    int (*advance)(void *self, double t, char *err, size_t cap);
    int ncols;
    const char *const *columns;
    /* One time-series row; 0 ok, -1 when an output it writes failed (err). */
    int (*sample)(void *self, double *row, char *err, size_t cap);
    /* Draw the current state (NULL: the kind has no film yet). */
    int (*draw)(void *self, struct render *r, struct frame_hud *hud);
    /* After the last sample, before anything is written: fill columns that
     * need the whole series (smoothed rates).  May be NULL. */
    void (*finalize)(void *self, struct record_series *ts);
    /* Headline numbers into the summary object. */
    void (*summary)(void *self, struct cJSON *root);
    /* Plots into <outdir>/plots from the recorded series. 0 ok. */
    int (*plots)(void *self, const struct record_series *ts, const char *plotdir);
    /* A suspect result worth a "warning" status (one line into msg), or 0.
     * May be NULL. */
    int (*warning)(void *self, char *msg, size_t cap);
    /* The evolving state, for checkpoints: save after create, load into a
     * fresh create of the same scene.  0 ok. */
    int (*save)(void *self, struct ckpt *c);
    int (*load)(void *self, struct ckpt *c);
    /* The resources of a scene, before create (NULL: negligible). */
    void (*estimate)(const struct scene *sc, struct run_estimate *e);
    /* What only building the scene can tell (a [block] with no fluid in
     * it): 0, with the particles built in *particles when it is not NULL
     * (-1: not built, for want of memory), or 2 with a "file:line: ..."
     * reason in err.  fluid check runs it; a run whose create fails runs it
     * to choose its exit status.  May be NULL. */
    int (*validate)(const struct scene *sc, char *err, size_t cap, double *particles);
};

extern const struct sim_ops tower_scene_ops;
extern const struct sim_ops sph_scene_ops;

/* Run a loaded scene: returns the process exit status (0; 1 when the run
 * failed; 2 when the output folder is refused or the run too big for the
 * memory; 130 / 143 when interrupted). */
int runner_run(const struct scene *sc, const struct run_options *o);

/* The estimate and the memory it is allowed (o->max_memory, else the
 * machine's available memory); returns 0 when it fits, else prints one line
 * naming the estimate and the key to change and returns 2. */
int runner_check_resources(const struct scene *sc, const struct run_options *o,
                           struct run_estimate *e);
/* `fluid check`: print the estimate; 0 when it fits, else 2. */
int runner_print_estimate(const struct scene *sc, const struct run_options *o, FILE *fp);

/* `fluid resume DIR`: continue the run whose checkpoint is in dir, with the
 * options it was started with (o gives only quiet and threads).  2 when
 * the checkpoint is missing or refused (another binary, a changed scene). */
int runner_resume(const char *dir, const struct run_options *o);

#endif
