/*
 * main.c - the command line.  Only main decides the exit status:
 * 0 success, 1 the run failed, 2 bad usage or a bad scene.
 */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/bench.h"
#include "fluid/datadir.h"
#include "fluid/runner.h"
#include "fluid/scene.h"
#include "fluid/sweep.h"
#include "fluid/util.h"
#include "fluid/verify.h"

#define MAX_SETS 256

static void usage(FILE *fp)
{
    fprintf(fp,
            "fluid %s - perfect and real fluids, simulated and filmed\n"
            "\n"
            "usage:\n"
            "  fluid run SCENE [-o DIR] [--set SECTION.KEY=VALUE]... [--threads N]\n"
            "                  [--no-video] [--require-video] [--vtk] [--neighbours grid|brute]\n"
            "                  [--quiet]\n"
            "  fluid check SCENE [--set ...]     validate; print the resolved parameters\n"
            "  fluid sweep SCENE --vary SECTION.KEY=V1,V2,...|START:STOP:COUNT[:log]...\n"
            "                  [-o DIR] [--jobs N] [--set ...] [--no-video] [--quiet]\n"
            "  fluid study STUDY [--jobs N] [--no-video]   a shipped study (scenes/studies/)\n"
            "  fluid bench [--dim 2|3] [--particles N] [--steps K] [--threads N]\n"
            "              [--neighbours grid|brute] [--json]\n"
            "  fluid verify [SCENE...] [--set ...]  verification cases against their analytic\n"
            "                  answers (default: scenes/verification/*.scene); prints a table\n"
            "  fluid keys [--markdown|--man]     every scene key, with units and defaults\n"
            "  fluid scenes                      the shipped scenes, verification cases and\n"
            "                                    studies, with what each shows\n"
            "  fluid --help | --version\n"
            "\n"
            "SCENE and STUDY are a file, or a name found in the working folder and then\n"
            "among the shipped ones (%s; FLUID_DATADIR overrides).\n"
            "Outputs of run go to out/<scene name>/ (or DIR): summary.json, timeseries.csv,\n"
            "scene.resolved, plots/*.png, frames/frame_NNNNN.png and <scene name>.mp4.\n"
            "Exit status: 0 ok, 1 the run failed, 2 bad usage or a bad scene.\n",
            FLUID_VERSION, datadir_path()[0] ? datadir_path() : "none found");
}

static int bad_usage(const char *msg, const char *arg)
{
    fprintf(stderr, "fluid: %s%s%s\n(see fluid --help)\n", msg, arg ? ": " : "", arg ? arg : "");
    return 2;
}

static int parse_int_arg(const char *s, int lo, int hi, int *out)
{
    char *end;
    long v = strtol(s, &end, 10);
    if (!*s || *end || v < lo || v > hi)
        return -1;
    *out = (int)v;
    return 0;
}

/* Options shared by run, check and sweep. */
struct cli {
    const char *scene;
    const char *sets[MAX_SETS];
    int nsets;
    struct run_options run;
    const char *vary[8];
    int nvary;
    int jobs;
};

static int parse_common(int argc, char **argv, struct cli *c, int allow_run, int allow_sweep)
{
    memset(c, 0, sizeof *c);
    c->run.video = 1;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        const char *val = NULL;
#define NEED_VALUE()                                                                               \
    do {                                                                                           \
        if (i + 1 >= argc)                                                                         \
            return bad_usage("missing value after", a);                                            \
        val = argv[++i];                                                                           \
    } while (0)
        if (!strcmp(a, "--set")) {
            NEED_VALUE();
            if (c->nsets >= MAX_SETS)
                return bad_usage("too many --set options", NULL);
            c->sets[c->nsets++] = val;
        } else if (!strncmp(a, "--set=", 6)) {
            if (c->nsets >= MAX_SETS)
                return bad_usage("too many --set options", NULL);
            c->sets[c->nsets++] = a + 6;
        } else if (allow_run && (!strcmp(a, "-o") || !strcmp(a, "--output"))) {
            NEED_VALUE();
            c->run.outdir = val;
        } else if (allow_run && !strcmp(a, "--threads")) {
            NEED_VALUE();
            if (parse_int_arg(val, 1, 1024, &c->run.threads))
                return bad_usage("--threads: expected an integer >= 1, got", val);
        } else if (allow_run && !strcmp(a, "--no-video")) {
            c->run.video = 0;
        } else if (allow_run && !strcmp(a, "--require-video")) {
            c->run.require_video = 1;
        } else if (allow_run && !strcmp(a, "--vtk")) {
            c->run.vtk = 1;
        } else if (allow_run && !strcmp(a, "--quiet")) {
            c->run.quiet = 1;
        } else if (allow_run && !strcmp(a, "--neighbours")) {
            NEED_VALUE();
            if (!strcmp(val, "brute"))
                c->run.brute_neighbours = 1;
            else if (strcmp(val, "grid"))
                return bad_usage("--neighbours: expected grid or brute, got", val);
        } else if (allow_sweep && !strcmp(a, "--vary")) {
            NEED_VALUE();
            if (c->nvary >= 8)
                return bad_usage("at most 8 --vary options", NULL);
            c->vary[c->nvary++] = val;
        } else if (allow_sweep && !strcmp(a, "--jobs")) {
            NEED_VALUE();
            if (parse_int_arg(val, 1, 256, &c->jobs))
                return bad_usage("--jobs: expected an integer >= 1, got", val);
        } else if (a[0] == '-' && a[1]) {
            return bad_usage("unknown option", a);
        } else if (!c->scene) {
            c->scene = a;
        } else {
            return bad_usage("unexpected argument", a);
        }
#undef NEED_VALUE
    }
    if (!c->scene)
        return bad_usage("missing the SCENE file", NULL);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(cmd, "--version")) {
        printf("fluid %s\n", FLUID_VERSION);
        return 0;
    }
    if (!strcmp(cmd, "keys")) {
        enum scene_keys_format f = KEYS_TEXT;
        if (argc > 2 && !strcmp(argv[2], "--markdown"))
            f = KEYS_MARKDOWN;
        else if (argc > 2 && !strcmp(argv[2], "--man"))
            f = KEYS_MAN;
        else if (argc > 2)
            return bad_usage("keys: expected --markdown or --man, got", argv[2]);
        scene_print_keys(stdout, f);
        return 0;
    }
    if (!strcmp(cmd, "scenes"))
        return datadir_list(stdout) ? 1 : 0;
    if (!strcmp(cmd, "bench"))
        return bench_main(argc - 1, argv + 1);
    if (!strcmp(cmd, "verify"))
        return verify_main(argc - 1, argv + 1);
    int is_run = !strcmp(cmd, "run"), is_check = !strcmp(cmd, "check");
    int is_sweep = !strcmp(cmd, "sweep"), is_study = !strcmp(cmd, "study");
    if (is_study)
        is_sweep = 1;
    if (!is_run && !is_check && !is_sweep)
        return bad_usage("unknown command", cmd);
    struct cli c;
    int rc = parse_common(argc, argv, &c, is_run || is_sweep, is_sweep);
    if (rc)
        return rc;
    char found[1024];
    if (datadir_find(is_study ? DATADIR_STUDY : DATADIR_SCENE, c.scene, found, sizeof found))
        return 2;
    c.scene = found;
    if (is_study)
        return sweep_study_main(c.scene, &c.run, c.jobs);
    if (is_sweep)
        return sweep_main(c.scene, c.sets, c.nsets, c.vary, c.nvary, &c.run, c.jobs);
    struct scene *sc = fluid_alloc(1, sizeof *sc, "scene");
    if (!sc)
        return 1;
    struct scene_error err;
    if (scene_load(sc, c.scene, c.sets, c.nsets, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        free(sc);
        return 2;
    }
    if (is_check) {
        scene_print(sc, stdout);
        free(sc);
        return 0;
    }
    if (c.run.threads > 0)
        omp_set_num_threads(c.run.threads);
    if (sc->output.vtk)
        c.run.vtk = 1;
    rc = runner_run(sc, &c.run);
    free(sc);
    return rc;
}
