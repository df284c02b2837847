/*
 * sweep.h - `fluid sweep`: one scene run for every value (or grid of values)
 * of the varied keys, in parallel, with a side-by-side film, overlaid plots
 * and a results table.
 */
#ifndef FLUID_SWEEP_H
#define FLUID_SWEEP_H

struct run_options;

int sweep_main(const char *scene, const char *const *sets, int nsets, const char *const *vary,
               int nvary, const struct run_options *o, int jobs);

#endif
