/* wip.c - commands whose issues are still open (removed as they land). */
#include <stdio.h>

#include "fluid/bench.h"
#include "fluid/runner.h"
#include "fluid/sweep.h"

int bench_main(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "fluid: bench is not available in this build yet\n");
    return 2;
}

int sweep_main(const char *scene, const char *const *sets, int nsets, const char *const *vary,
               int nvary, const struct run_options *o, int jobs)
{
    (void)scene, (void)sets, (void)nsets, (void)vary, (void)nvary, (void)o, (void)jobs;
    fprintf(stderr, "fluid: sweep is not available in this build yet\n");
    return 2;
}

static void *sph_create(const struct scene *sc, const struct run_options *o, char *err,
                        size_t cap)
{
    (void)sc, (void)o;
    snprintf(err, cap, "kind = sph is not available in this build yet");
    return NULL;
}

const struct sim_ops sph_scene_ops = {.kind = "sph", .create = sph_create};
