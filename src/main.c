/*
 * main.c - the command line.  Only main decides the exit status:
 * 0 success, 1 the run failed, 2 bad usage or a bad scene.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/bench.h"
#include "fluid/checkpoint.h"
#include "fluid/datadir.h"
#include "fluid/runner.h"
#include "fluid/scene.h"
#include "fluid/sweep.h"
#include "fluid/util.h"
#include "fluid/verify.h"

#define MAX_SETS 256

/* One usage text per subcommand; `fluid --help` prints them all. */
static const struct {
    const char *name, *text;
} commands[] = {
    {"run", "  fluid run SCENE [-o DIR] [--set SECTION.KEY=VALUE]... [--threads N]\n"
            "                  [--no-video] [--require-video] [--vtk] [--neighbours grid|brute]\n"
            "                  [--max-memory BYTES[k|M|G]] [--quiet]\n"},
    {"check", "  fluid check SCENE [--set ...]     validate; print the resolved parameters and\n"
              "                                    the particles, cells and memory it needs\n"},
    {"resume", "  fluid resume DIR [--threads N] [--quiet]   continue an interrupted or killed\n"
               "                  run from DIR/" CKPT_FILE "\n"},
    {"sweep", "  fluid sweep SCENE --vary SECTION.KEY=V1,V2,...|START:STOP:COUNT[:log]...\n"
              "                  [-o DIR] [--jobs N] [--set ...] [--no-video] [--quiet]\n"
              "                  [--numerics]   and each variant's numerical viscosity\n"},
    {"study", "  fluid study STUDY [--jobs N] [--no-video] [--numerics]   a shipped study\n"
              "                                    (scenes/studies/)\n"},
    {"bench", "  fluid bench [--dim 2|3] [--particles N] [--steps K] [--threads N]\n"
              "              [--solver mueller|dfsph] [--neighbours grid|brute] [--json]\n"
              "              [--solve-acceleration none|chebyshev] [--max-density-error E]\n"},
    {"verify", "  fluid verify [SCENE...] [--set ...] [--solver mueller|dfsph|both]\n"
               "                  verification cases against their analytic answers (default:\n"
               "                  scenes/verification/*.scene; both: each case with each solver)\n"},
    {"keys", "  fluid keys [--markdown|--man]     every scene key, with units and defaults\n"},
    {"scenes", "  fluid scenes                      the shipped scenes, verification cases and\n"
               "                                    studies, with what each shows\n"},
};
#define NCOMMANDS (sizeof commands / sizeof commands[0])

static void usage(FILE *fp)
{
    fprintf(fp, "fluid %s - perfect and real fluids, simulated and filmed\n\nusage:\n",
            FLUID_VERSION);
    for (size_t i = 0; i < NCOMMANDS; i++)
        fputs(commands[i].text, fp);
    fprintf(fp,
            "  fluid SUBCOMMAND --help | fluid --help | --version\n"
            "\n"
            "SCENE and STUDY are a file, or a name found in the working folder and then\n"
            "among the shipped ones (%s; FLUID_DATADIR overrides).\n"
            "Outputs of run go to out/<scene name>/ (or DIR): summary.json, timeseries.csv,\n"
            "scene.resolved, plots/*.png, frames/frame_NNNNN.png and <scene name>.mp4.\n"
            "Exit status: 0 ok (or a warning), 1 the run failed, 2 bad usage, a bad scene or\n"
            "too big for the memory, 130/143 interrupted (SIGINT/SIGTERM).\n",
            datadir_path()[0] ? datadir_path() : "none found");
}

static int command_usage(const char *cmd)
{
    for (size_t i = 0; i < NCOMMANDS; i++)
        if (!strcmp(commands[i].name, cmd)) {
            printf("usage:\n%s", commands[i].text);
            return 0;
        }
    return -1;
}

static int bad_usage(const char *msg, const char *arg)
{
    fprintf(stderr, "fluid: %s%s%s\n(see fluid --help)\n", msg, arg ? ": " : "", arg ? arg : "");
    return 2;
}

static int parse_int_arg(const char *s, int lo, int hi, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (!*s || *end || errno == ERANGE || v < lo || v > hi)
        return -1;
    *out = (int)v;
    return 0;
}

/* BYTES with an optional k, M, G or T suffix (powers of 1024). */
static int parse_bytes(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    double mult = 1;
    if (*end == 'k' || *end == 'K')
        mult = 1024.0, end++;
    else if (*end == 'M')
        mult = 1024.0 * 1024, end++;
    else if (*end == 'G')
        mult = 1024.0 * 1024 * 1024, end++;
    else if (*end == 'T')
        mult = 1024.0 * 1024 * 1024 * 1024, end++;
    if (end == s || *end || errno == ERANGE || !(v > 0) || !isfinite(v * mult))
        return -1;
    *out = v * mult;
    return 0;
}

/* Options shared by run, check, resume and sweep. */
struct cli {
    const char *scene;
    const char *sets[MAX_SETS];
    int nsets;
    struct run_options run;
    const char *vary[8];
    int nvary;
    int jobs;
};

enum { OPT_SET = 256, OPT_THREADS, OPT_NO_VIDEO, OPT_REQUIRE_VIDEO, OPT_VTK, OPT_QUIET,
       OPT_NEIGHBOURS, OPT_VARY, OPT_JOBS, OPT_MAX_MEMORY, OPT_NUMERICS };

/* getopt_long over argv[1..] (the subcommand is argv[1]); which options a
 * subcommand takes is checked after parsing, with a message naming it. */
static int parse_common(int argc, char **argv, struct cli *c, const char *cmd)
{
    int is_run = !strcmp(cmd, "run"), is_sweep = !strcmp(cmd, "sweep") || !strcmp(cmd, "study");
    int is_resume = !strcmp(cmd, "resume");
    memset(c, 0, sizeof *c);
    c->run.video = 1;
    static const struct option opts[] = {
        {"set", required_argument, NULL, OPT_SET},
        {"output", required_argument, NULL, 'o'},
        {"threads", required_argument, NULL, OPT_THREADS},
        {"no-video", no_argument, NULL, OPT_NO_VIDEO},
        {"require-video", no_argument, NULL, OPT_REQUIRE_VIDEO},
        {"vtk", no_argument, NULL, OPT_VTK},
        {"quiet", no_argument, NULL, OPT_QUIET},
        {"neighbours", required_argument, NULL, OPT_NEIGHBOURS},
        {"vary", required_argument, NULL, OPT_VARY},
        {"jobs", required_argument, NULL, OPT_JOBS},
        {"max-memory", required_argument, NULL, OPT_MAX_MEMORY},
        {"numerics", no_argument, NULL, OPT_NUMERICS},
        {NULL, 0, NULL, 0},
    };
    optind = 1; /* argv[0] is the subcommand for getopt */
    opterr = 0;
    int ch;
    char **av = argv + 1;
    int ac = argc - 1;
    while ((ch = getopt_long(ac, av, "o:", opts, NULL)) != -1) {
        const char *a = av[optind - 1];
        int allowed = 1;
        switch (ch) {
        case OPT_SET:
            allowed = !is_resume;
            if (c->nsets >= MAX_SETS)
                return bad_usage("too many --set options", NULL);
            c->sets[c->nsets++] = optarg;
            break;
        case 'o':
            allowed = is_run || is_sweep;
            c->run.outdir = optarg;
            break;
        case OPT_THREADS:
            allowed = is_run || is_sweep || is_resume;
            if (parse_int_arg(optarg, 1, 1024, &c->run.threads))
                return bad_usage("--threads: expected an integer from 1 to 1024, got", optarg);
            break;
        case OPT_NO_VIDEO:
            allowed = is_run || is_sweep;
            c->run.video = 0;
            break;
        case OPT_REQUIRE_VIDEO:
            allowed = is_run || is_sweep;
            c->run.require_video = 1;
            break;
        case OPT_VTK:
            allowed = is_run || is_sweep;
            c->run.vtk = 1;
            break;
        case OPT_QUIET:
            allowed = is_run || is_sweep || is_resume;
            c->run.quiet = 1;
            break;
        case OPT_NEIGHBOURS:
            allowed = is_run || is_sweep;
            if (!strcmp(optarg, "brute"))
                c->run.brute_neighbours = 1;
            else if (strcmp(optarg, "grid"))
                return bad_usage("--neighbours: expected grid or brute, got", optarg);
            break;
        case OPT_VARY:
            allowed = is_sweep;
            if (c->nvary >= 8)
                return bad_usage("at most 8 --vary options", NULL);
            c->vary[c->nvary++] = optarg;
            break;
        case OPT_NUMERICS:
            allowed = is_sweep;
            c->run.numerics = 1;
            break;
        case OPT_JOBS:
            allowed = is_sweep;
            if (parse_int_arg(optarg, 1, 256, &c->jobs))
                return bad_usage("--jobs: expected an integer from 1 to 256, got", optarg);
            break;
        case OPT_MAX_MEMORY:
            allowed = is_run || is_resume || !strcmp(cmd, "check");
            if (parse_bytes(optarg, &c->run.max_memory))
                return bad_usage("--max-memory: expected a size such as 2G, 512M or 1e9, got",
                                 optarg);
            break;
        case ':':
            return bad_usage("missing value after", a);
        default:
            return bad_usage("unknown option", a);
        }
        if (!allowed) {
            char msg[128], name[64] = "-o";
            for (const struct option *op = opts; op->name; op++)
                if (op->val == ch && ch != 'o')
                    snprintf(name, sizeof name, "--%s", op->name);
            snprintf(msg, sizeof msg, "fluid %s does not take the option", cmd);
            return bad_usage(msg, name);
        }
    }
    for (int i = optind; i < ac; i++) {
        if (!c->scene)
            c->scene = av[i];
        else
            return bad_usage("unexpected argument", av[i]);
    }
    if (!c->scene)
        return bad_usage(is_resume ? "missing the run's folder DIR"
                                   : !strcmp(cmd, "study") ? "missing the STUDY"
                                                           : "missing the SCENE",
                         NULL);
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
    if (argc > 2 && (!strcmp(argv[2], "--help") || !strcmp(argv[2], "-h")) &&
        command_usage(cmd) == 0)
        return 0;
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
    int is_resume = !strcmp(cmd, "resume");
    if (is_study)
        is_sweep = 1;
    if (!is_run && !is_check && !is_sweep && !is_resume)
        return bad_usage("unknown command", cmd);
    struct cli c;
    int rc = parse_common(argc, argv, &c, cmd);
    if (rc)
        return rc;
    if (is_resume) {
        if (c.run.threads > 0)
            omp_set_num_threads(c.run.threads);
        return runner_resume(c.scene, &c.run);
    }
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
        /* the listing says "ok": it is printed only once the estimate and
         * the fluid's build have found nothing wrong (they say what on
         * stderr) */
        char *buf = NULL;
        size_t len = 0;
        FILE *m = open_memstream(&buf, &len);
        if (!m) {
            fprintf(stderr, "fluid check: out of memory\n");
            free(sc);
            return 1;
        }
        scene_print(sc, m);
        rc = runner_print_estimate(sc, &c.run, m);
        fclose(m);
        if (rc == 0)
            fwrite(buf, 1, len, stdout);
        free(buf);
        free(sc);
        return rc;
    }
    if (c.run.threads > 0)
        omp_set_num_threads(c.run.threads);
    if (sc->output.vtk)
        c.run.vtk = 1;
    rc = runner_run(sc, &c.run);
    free(sc);
    return rc;
}
