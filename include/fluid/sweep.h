/*
 * sweep.h - `fluid sweep`: one scene run for every value (or grid of values)
 * of the varied keys, in parallel child processes, then a side-by-side film
 * (sweep.mp4), overlaid curves (plots/<quantity>.png) and a results table
 * (results.csv, results.md).
 */
#ifndef FLUID_SWEEP_H
#define FLUID_SWEEP_H

#include <stddef.h>

struct run_options;

#define SWEEP_MAX_VALUES 64
#define SWEEP_VALUE_MAX 48

struct sweep_vary {
    char key[96]; /* section.key */
    int n;
    char values[SWEEP_MAX_VALUES][SWEEP_VALUE_MAX];
};

/* Parse "section.key=v1,v2,..." or "section.key=start:stop:count[:log]".
 * 0 on success, -1 with err set. */
int sweep_parse_vary(const char *spec, struct sweep_vary *v, char *err, size_t cap);

/* Number of variants of the grid (product of the list lengths). */
int sweep_grid_size(const struct sweep_vary *v, int nv);
/* Value index of each varied key for variant idx (the last key varies
 * fastest). */
void sweep_grid_choice(const struct sweep_vary *v, int nv, int idx, int *choice);

/* Tiles for n variants on a w x h canvas: the column count that makes the
 * tiles largest (tiles keep the canvas aspect). */
void sweep_tile_layout(int n, int *cols, int *rows);

int sweep_main(const char *scene, const char *const *sets, int nsets, const char *const *vary,
               int nvary, const struct run_options *o, int jobs);

/* `fluid study FILE`: a study file names a scene, its --vary and --set
 * options (see scenes/studies/). */
int sweep_study_main(const char *study, const struct run_options *o, int jobs);

#endif
