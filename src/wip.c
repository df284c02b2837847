/* wip.c - commands whose issues are still open (removed as they land). */
#include <stdio.h>

#include "fluid/sweep.h"

int sweep_main(const char *scene, const char *const *sets, int nsets, const char *const *vary,
               int nvary, const struct run_options *o, int jobs)
{
    (void)scene, (void)sets, (void)nsets, (void)vary, (void)nvary, (void)o, (void)jobs;
    fprintf(stderr, "fluid: sweep is not available in this build yet\n");
    return 2;
}

