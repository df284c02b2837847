/*
 * test_run.c - runs that survive interrupts, faults and bad requests: each
 * case is one of the failures found on the old runner, reproduced through
 * the binary (FLUID_BIN) the way a user meets it.
 */
#include "helpers.h"

#include <dirent.h>
#include <signal.h>
#include <time.h>

static const char *fluid_bin(void)
{
    const char *b = getenv("FLUID_BIN");
    return b ? b : "build/fluid";
}

/* Start fluid with the arguments (NULL-terminated) in the background;
 * stdout and stderr go to log.  Returns the pid. */
static pid_t spawn_fluid(const char *log, ...)
{
    char *argv[64];
    int n = 0;
    argv[n++] = strdup(fluid_bin());
    va_list ap;
    va_start(ap, log);
    const char *a;
    while ((a = va_arg(ap, const char *)) && n < 63)
        argv[n++] = strdup(a);
    va_end(ap);
    argv[n] = NULL;
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(fd, 1);
        dup2(fd, 2);
        execv(argv[0], argv);
        _exit(127);
    }
    for (int i = 0; i < n; i++)
        free(argv[i]);
    return pid;
}

static int wait_exit(pid_t pid)
{
    int st = 0;
    while (waitpid(pid, &st, 0) < 0)
        ;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* Wait (up to 120 s: the sanitizer build is slow) until path exists. */
static int wait_for(const char *path, pid_t pid)
{
    for (int i = 0; i < 12000; i++) {
        if (path_exists(path))
            return 1;
        int st;
        if (waitpid(pid, &st, WNOHANG) == pid)
            return 0; /* it ended first */
        sleep_ms(10);
    }
    return 0;
}

/* Files under dir whose name contains pat (recursive). */
static int count_named(const char *dir, const char *pat)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        char p[1024];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        struct stat st;
        if (lstat(p, &st) == 0 && S_ISDIR(st.st_mode))
            n += count_named(p, pat);
        else if (strstr(e->d_name, pat))
            n++;
    }
    closedir(d);
    return n;
}

/* 1 while a process whose command line names path runs (polled for 3 s:
 * a SIGKILLed child takes a moment to go). */
static int process_left(const char *path)
{
    char cmd[600];
    /* "[/]tmp...": the pattern does not match the shell that runs pgrep */
    snprintf(cmd, sizeof cmd, "pgrep -f -- '[%c]%s' >/dev/null", path[0], path + 1);
    for (int i = 0; i < 300; i++) {
        if (system(cmd) != 0)
            return 0;
        sleep_ms(10);
    }
    return 1;
}

static int csv_rows(const char *path)
{
    char *t = read_all(path);
    if (!t)
        return -1;
    int n = 0;
    for (char *c = t; *c; c++)
        n += *c == '\n';
    free(t);
    return n - 1;
}

/* out/summary.json says "status": status, and holds `also` (may be NULL). */
static void assert_summary(const char *out, const char *status, const char *also)
{
    char path[1400], want[64];
    snprintf(path, sizeof path, "%s/summary.json", out);
    char *json = read_all(path);
    assert_non_null(json);
    snprintf(want, sizeof want, "\"status\":\t\"%s\"", status);
    if (!strstr(json, want) || (also && !strstr(json, also)))
        print_error("%s: expected %s%s%s in:\n%s\n", path, want, also ? " and " : "",
                    also ? also : "", json);
    assert_non_null(strstr(json, want));
    if (also)
        assert_non_null(strstr(json, also));
    free(json);
}

static void rm_rf(const char *dir)
{
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

/* The interrupted runs use dam_break_2d at twice its spacing (a quarter of
 * its particles): what they check does not depend on the resolution. */
#define COARSE_SPACING "fluid.particle_spacing=0.02"
#define COARSE_2D "--set", COARSE_SPACING, "--set", "fluid.kernel_radius=0.06"

/* Ctrl-C during a run: exit 130, the outputs so far, nothing temporary left,
 * no ffmpeg left running. */
static void test_sigint(void **state)
{
    (void)state;
    char dir[128], out[300], log[300], probe[400];
    temp_dir(dir, sizeof dir);
    snprintf(out, sizeof out, "%s/run", dir);
    snprintf(log, sizeof log, "%s/log", dir);
    pid_t pid = spawn_fluid(log, "run", "dam_break_2d", "-o", out, "--set", "scene.duration=4",
                            "--set", "render.width=320", "--set", "render.height=180", COARSE_2D,
                            NULL);
    snprintf(probe, sizeof probe, "%s/frames/frame_00004.png", out);
    assert_true(wait_for(probe, pid));
    assert_int_equal(kill(pid, SIGINT), 0);
    assert_int_equal(wait_exit(pid), 130);
    assert_summary(out, "interrupted", "\"signal\":\t\"SIGINT\"");
    snprintf(probe, sizeof probe, "%s/timeseries.csv", out);
    int rows = csv_rows(probe);
    assert_true(rows >= 5 && rows < 121); /* the rows so far: not none, not all */
    assert_int_equal(count_named(out, ".tmp"), 0);
    /* The film so far, checked and named; the checkpoint to resume from. */
    snprintf(probe, sizeof probe, "%s/dam_break_2d.mp4", out);
    assert_true(path_exists(probe));
    snprintf(probe, sizeof probe, "%s/checkpoint.fluid", out);
    assert_true(path_exists(probe));
    assert_false(process_left(out)); /* no ffmpeg (or anything) working on it */
    char *text = read_all(log);
    assert_non_null(strstr(text, "interrupted by SIGINT"));
    free(text);
    /* A second Ctrl-C while the film is finished: out at once, no temporary
     * left, no ffmpeg left. */
    snprintf(out, sizeof out, "%s/twice", dir);
    pid = spawn_fluid(log, "run", "dam_break_2d", "-o", out, "--set", "scene.duration=4", "--set",
                      "output.checkpoint=0", COARSE_2D, NULL);
    snprintf(probe, sizeof probe, "%s/frames/frame_00030.png", out);
    assert_true(wait_for(probe, pid));
    kill(pid, SIGINT);
    snprintf(probe, sizeof probe, "%s/ffmpeg.log", out); /* encoding has started */
    wait_for(probe, pid);
    kill(pid, SIGINT);
    assert_int_equal(wait_exit(pid), 130);
    assert_int_equal(count_named(out, ".tmp"), 0);
    assert_false(process_left(out));
    /* SIGTERM: 143. */
    snprintf(out, sizeof out, "%s/term", dir);
    pid = spawn_fluid(log, "run", "dam_break_2d", "-o", out, "--no-video", "--set",
                      "scene.duration=4", COARSE_2D, NULL);
    snprintf(probe, sizeof probe, "%s/scene.resolved", out);
    assert_true(wait_for(probe, pid));
    sleep_ms(300);
    kill(pid, SIGTERM);
    assert_int_equal(wait_exit(pid), 143);
    assert_int_equal(count_named(out, ".tmp"), 0);
    rm_rf(dir);
}

/* kill -9 after a checkpoint, then fluid resume: the time series and the
 * final particles byte for byte those of an uninterrupted run. */
/* Run scene for 0.8 s into dir/ref; run it again into dir/cut with
 * checkpoints, SIGKILL it a few frames past the first one, resume it: the
 * time series and the final state must be bitwise those of the reference. */
static void kill_resume_equal(const char *scene, const char *kernel, const char *dir, char *cut,
                              size_t cutcap)
{
    char ref[300], log[300], probe[400];
    snprintf(ref, sizeof ref, "%s/ref", dir);
    snprintf(cut, cutcap, "%s/cut", dir);
    snprintf(log, sizeof log, "%s/log", dir);
    const char *dur = "scene.duration=0.8";
    assert_int_equal(run_fluid(NULL, 0, "run", scene, "-o", ref, "--no-video", "--vtk",
                               "--quiet", "--set", dur, "--set", COARSE_SPACING,
                               "--set", kernel, NULL),
                     0);
    pid_t pid = spawn_fluid(log, "run", scene, "-o", cut, "--no-video", "--vtk", "--set", dur,
                            "--set", "output.checkpoint=0.05", "--set",
                            COARSE_SPACING, "--set", kernel, NULL);
    snprintf(probe, sizeof probe, "%s/checkpoint.fluid", cut);
    assert_true(wait_for(probe, pid));
    snprintf(probe, sizeof probe, "%s/vtk/particles_00006.vtu", cut);
    assert_true(wait_for(probe, pid)); /* a few frames past the first checkpoint */
    kill(pid, SIGKILL);
    assert_int_equal(wait_exit(pid), 128 + SIGKILL);
    snprintf(probe, sizeof probe, "%s/summary.json", cut);
    assert_false(path_exists(probe)); /* it really died mid-run */
    char err[4096];
    assert_int_equal(run_fluid(err, sizeof err, "resume", cut, "--quiet", NULL), 0);
    char a[400], b[400];
    snprintf(a, sizeof a, "%s/timeseries.csv", ref);
    snprintf(b, sizeof b, "%s/timeseries.csv", cut);
    char *ta = read_all(a), *tb = read_all(b);
    assert_non_null(ta);
    assert_non_null(tb);
    assert_string_equal(ta, tb);
    free(ta), free(tb);
    snprintf(a, sizeof a, "%s/vtk/particles_00024.vtu", ref);
    snprintf(b, sizeof b, "%s/vtk/particles_00024.vtu", cut);
    ta = read_all(a), tb = read_all(b);
    assert_non_null(ta);
    assert_non_null(tb);
    assert_string_equal(ta, tb); /* the final state */
    free(ta), free(tb);
}

/* DFSPH carries its warm start, dt scale and the mean gap of its density
 * prediction (SPH_DFSPH_GAP_STEPS) in the checkpoint: without them the
 * resumed run would solve from another start, to another target. */
static void test_kill_and_resume_dfsph(void **state)
{
    (void)state;
    char dir[128], cut[300];
    temp_dir(dir, sizeof dir);
    kill_resume_equal("dam_break_2d_dfsph", "fluid.kernel_radius=0.04", dir, cut, sizeof cut);
    assert_summary(cut, "ok", NULL);
    /* the summary's solver means, compression, energy and spray span the
     * whole run, across the kill */
    const char *keys[] = {"\"density_iterations_mean\"", "\"divergence_iterations_mean\"",
                          "\"compression_mean\"", "\"compression_max\"",
                          "\"energy_dissipated\"", "\"spray_fraction_max\""};
    char a[400], b[400];
    snprintf(a, sizeof a, "%s/ref/summary.json", dir);
    snprintf(b, sizeof b, "%s/summary.json", cut);
    char *ta = read_all(a), *tb = read_all(b);
    assert_non_null(ta);
    assert_non_null(tb);
    for (int k = 0; k < 6; k++) {
        const char *x = strstr(ta, keys[k]), *y = strstr(tb, keys[k]);
        assert_non_null(x);
        assert_non_null(y);
        size_t lx = strcspn(x, ","), ly = strcspn(y, ",");
        assert_int_equal(lx, ly);
        assert_memory_equal(x, y, lx);
    }
    free(ta), free(tb);
    rm_rf(dir);
}

static void test_kill_and_resume(void **state)
{
    (void)state;
    char dir[128], cut[300], log[300], probe[400], err[4096];
    temp_dir(dir, sizeof dir);
    snprintf(log, sizeof log, "%s/log", dir);
    const char *dur = "scene.duration=0.8";
    kill_resume_equal("dam_break_2d", "fluid.kernel_radius=0.06", dir, cut, sizeof cut);
    assert_summary(cut, "ok", NULL);
    snprintf(probe, sizeof probe, "%s/checkpoint.fluid", cut);
    assert_false(path_exists(probe)); /* finished: nothing left to resume */
    assert_int_equal(run_fluid(err, sizeof err, "resume", cut, NULL), 2);
    assert_non_null(strstr(err, "has no checkpoint"));

    /* A changed scene is refused. */
    pid_t pid = spawn_fluid(log, "run", "dam_break_2d", "-o", cut, "--no-video", "--set", dur,
                            "--set", "output.checkpoint=0.05", COARSE_2D, NULL);
    snprintf(probe, sizeof probe, "%s/checkpoint.fluid", cut);
    assert_true(wait_for(probe, pid));
    kill(pid, SIGKILL);
    wait_exit(pid);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "sed -i 's/^viscosity = .*/viscosity = 0.5/' '%s/scene.resolved'",
             cut);
    assert_int_equal(system(cmd), 0);
    assert_int_equal(run_fluid(err, sizeof err, "resume", cut, NULL), 2);
    assert_non_null(strstr(err, "changed since the checkpoint"));
    rm_rf(dir);
}

/* Debian's ffmpeg exits 0 after "Error writing trailer": a fake one that
 * does just that must not leave a video under its final name. */
static void test_broken_video_refused(void **state)
{
    (void)state;
    char dir[128], bin[300], out[300], path[400];
    temp_dir(dir, sizeof dir);
    snprintf(bin, sizeof bin, "%s/bin", dir);
    mkdir(bin, 0755);
    snprintf(path, sizeof path, "%s/ffmpeg", bin);
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs("#!/bin/sh\n"
          "case \" $* \" in *\" -version \"*) echo 'ffmpeg version fake'; exit 0;; esac\n"
          "for last; do :; done\n"
          "printf 'not a video' > \"$last\"\n"
          "echo \"[out#0/mp4] Error writing trailer: No space left on device\" >&2\n"
          "exit 0\n",
          fp);
    fclose(fp);
    chmod(path, 0755);
    snprintf(out, sizeof out, "%s/out", dir);
    char cmd[1200];
    snprintf(cmd, sizeof cmd,
             "PATH='%s':\"$PATH\" '%s' run water_tower -o '%s' --quiet --set render.width=160 "
             "--set render.height=90 --set render.video_seconds=0.5 2>/dev/null",
             bin, fluid_bin(), out);
    int st = system(cmd);
    assert_int_equal(WEXITSTATUS(st), 1);
    snprintf(path, sizeof path, "%s/water_tower.mp4", out);
    assert_false(path_exists(path));
    assert_summary(out, "failed", "encoding the video failed");
    snprintf(path, sizeof path, "%s/ffmpeg.log", out);
    char *log = read_all(path);
    assert_non_null(log);
    assert_non_null(strstr(log, "Error writing trailer"));
    free(log);
    assert_int_equal(count_named(out, ".tmp"), 0);
    rm_rf(dir);
}

/* Plots that cannot be written fail the run (plots/ points where nobody,
 * not even root, can create files). */
static void test_unwritable_plots_fail(void **state)
{
    (void)state;
    char dir[128], out[300], path[400], err[4096];
    temp_dir(dir, sizeof dir);
    snprintf(out, sizeof out, "%s/out", dir);
    mkdir(out, 0755);
    snprintf(path, sizeof path, "%s/plots", out);
    assert_int_equal(symlink("/proc/self/fdinfo", path), 0);
    assert_int_equal(run_fluid(err, sizeof err, "run", "water_tower", "-o", out, "--no-video",
                               "--quiet", NULL),
                     1);
    assert_summary(out, "failed", "writing the plots failed");
    rm_rf(dir);
}

/* Requests that used to overflow or be silently changed are refused. */
static void test_refused_requests(void **state)
{
    (void)state;
    char dir[128], out[300], err[4096], path[1400];
    temp_dir(dir, sizeof dir);
    snprintf(out, sizeof out, "%s/out", dir);
    /* duration x fps overflowed int: "-2147483647 samples", exit 0 */
    assert_int_equal(run_fluid(err, sizeof err, "run", "dam_break_2d", "-o", out, "--no-video",
                               "--set", "scene.duration=1e9", NULL),
                     2);
    assert_non_null(strstr(err, "scene.duration: duration x fps"));
    assert_false(path_exists(out));
    /* collider#4294967297 changed collider 1 */
    assert_int_equal(run_fluid(err, sizeof err, "check", "dam_break_2d", "--set",
                               "collider#4294967297.restitution=0.5", NULL),
                     2);
    assert_int_equal(run_fluid(err, sizeof err, "check", "dam_break_2d", "--set",
                               "collider#2147483648.restitution=0.5", NULL),
                     2);
    /* an -o of 512 bytes or more was silently truncated: 600 bytes now go
     * exactly there, and a path too long for us is refused */
    char longdir[1300];
    int n = snprintf(longdir, sizeof longdir, "%s", dir);
    while (n < 600) {
        longdir[n++] = '/';
        for (int k = 0; k < 99 && n < 600; k++)
            longdir[n++] = 'a';
    }
    longdir[n] = '\0';
    assert_int_equal(strlen(longdir), 600);
    assert_int_equal(run_fluid(err, sizeof err, "run", "water_tower", "-o", longdir, "--no-video",
                               "--quiet", NULL),
                     0);
    snprintf(path, sizeof path, "%s/summary.json", longdir);
    assert_true(path_exists(path));
    while (n < 1200) {
        longdir[n++] = '/';
        for (int k = 0; k < 99 && n < 1200; k++)
            longdir[n++] = 'b';
    }
    longdir[n] = '\0';
    assert_int_equal(run_fluid(err, sizeof err, "run", "water_tower", "-o", longdir, "--no-video",
                               NULL),
                     2);
    assert_non_null(strstr(err, "too long"));
    /* 32 M particles without a word: now the estimate and the key to change */
    assert_int_equal(run_fluid(err, sizeof err, "run", "dam_break_2d", "-o", out, "--no-video",
                               "--max-memory", "1G", "--set", "fluid.particle_spacing=1e-4",
                               "--set", "fluid.kernel_radius=3e-4", NULL),
                     2);
    assert_non_null(strstr(err, "fluid.particle_spacing"));
    assert_non_null(strstr(err, "3.2e+07 particles"));
    assert_false(path_exists(out));
    /* a domain of +-300 m allocated 4e8 cells (3.1 GB) and hung: now a grid
     * over the fluid, within 1 GB, at the speed of the small domain */
    assert_int_equal(run_fluid(err, sizeof err, "run", "dam_break_2d", "-o", out, "--no-video",
                               "--max-memory", "1G", "--set", "domain.min=-300 -300", "--set",
                               "domain.max=300 300", "--set", "scene.duration=0.3", NULL),
                     0);
    snprintf(path, sizeof path, "%s/summary.json", out);
    char *json = read_all(path);
    assert_non_null(json);
    const char *gc = strstr(json, "\"grid_cells\":\t");
    assert_non_null(gc);
    assert_true(atof(gc + 14) < 1e5);
    free(json);
    rm_rf(out);
    /* a grid too big for the memory given is refused with the key to change */
    assert_int_equal(run_fluid(err, sizeof err, "run", "dam_break_2d", "-o", out, "--no-video",
                               "--max-memory", "1M", "--set", "domain.min=-3 -3", "--set",
                               "domain.max=3 3", NULL),
                     2);
    assert_non_null(strstr(err, "grid cells"));
    assert_false(path_exists(out));
    /* fluid check prints the estimate */
    assert_int_equal(run_fluid(err, sizeof err, "check", "dam_break_3d", NULL), 0);
    snprintf(path, sizeof path, "'%s' check dam_break_3d | grep -q 'resources (estimated): 49"
                                "[0-9]* particles'",
             fluid_bin());
    assert_int_equal(system(path), 0);
    /* every subcommand has its --help */
    const char *cmds[] = {"run", "check", "resume", "sweep", "study", "bench", "verify", "keys",
                          "scenes"};
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++)
        assert_int_equal(run_fluid(err, sizeof err, cmds[i], "--help", NULL), 0);
    assert_int_equal(run_fluid(err, sizeof err, "check", "water_tower", "-o", out, NULL), 2);
    assert_non_null(strstr(err, "does not take the option"));
    rm_rf(dir);
}

/* Old outputs never sit beside new ones; a foreign folder is refused; a
 * planted symlink is not followed. */
static void test_output_folder(void **state)
{
    (void)state;
    char dir[128], out[300], path[400], err[4096];
    temp_dir(dir, sizeof dir);
    snprintf(out, sizeof out, "%s/out", dir);
    assert_int_equal(run_fluid(err, sizeof err, "run", "water_tower", "-o", out, "--quiet", "--set",
                               "render.width=160", "--set", "render.height=90", "--set",
                               "render.video_seconds=0.5", NULL),
                     0);
    snprintf(path, sizeof path, "%s/water_tower.mp4", out);
    assert_true(path_exists(path));
    /* rerun without video: the old film must go */
    assert_int_equal(run_fluid(err, sizeof err, "run", "water_tower", "-o", out, "--quiet",
                               "--no-video", NULL),
                     0);
    assert_false(path_exists(path));
    snprintf(path, sizeof path, "%s/frames/frame_00000.png", out);
    assert_false(path_exists(path));
    /* a folder with something else in it is not ours to clean */
    snprintf(path, sizeof path, "%s/notes.txt", out);
    FILE *fp = fopen(path, "w");
    fputs("mine\n", fp);
    fclose(fp);
    assert_int_equal(run_fluid(err, sizeof err, "run", "water_tower", "-o", out, "--quiet",
                               "--no-video", NULL),
                     2);
    assert_non_null(strstr(err, "is not the output of a fluid run"));
    assert_true(path_exists(path));
    /* the old fixed temporary name, planted as a symlink */
    char victim[300], out2[300];
    snprintf(victim, sizeof victim, "%s/victim", dir);
    fp = fopen(victim, "w");
    fputs("precious\n", fp);
    fclose(fp);
    snprintf(out2, sizeof out2, "%s/out2", dir);
    mkdir(out2, 0755);
    snprintf(path, sizeof path, "%s/.scene.resolved.tmp", out2);
    assert_int_equal(symlink(victim, path), 0);
    assert_int_equal(run_fluid(err, sizeof err, "run", "water_tower", "-o", out2, "--quiet",
                               "--no-video", NULL),
                     0);
    char *v = read_all(victim);
    assert_string_equal(v, "precious\n");
    free(v);
    /* -o through a file is the request's fault: status 2, the file kept */
    snprintf(path, sizeof path, "%s/sub", victim);
    assert_int_equal(run_fluid(err, sizeof err, "run", "water_tower", "-o", path, "--quiet",
                               "--no-video", NULL),
                     2);
    assert_non_null(strstr(err, "a file stands where a folder is needed"));
    v = read_all(victim);
    assert_string_equal(v, "precious\n");
    free(v);
    rm_rf(dir);
}

/* Particles lost out of the domain: status warning, and a line. */
static void test_lost_particles_warn(void **state)
{
    (void)state;
    char scene[128], dir[128], out[300], err[4096];
    write_temp(scene, sizeof scene, ".scene",
               "[scene]\nname = lost\nkind = sph\ndim = 2\nduration = 0.6\n"
               "[fluid]\nparticle_spacing = 0.01\ngas_stiffness = 100\n"
               "[block]\nmin = -0.1 0\nmax = 0.1 0.1\n"
               "[collider]\nshape = box\ninside = false\nmin = -0.2 -0.1\nmax = 0 0\n"
               "[domain]\nmin = -0.3 -0.2\nmax = 0.3 0.3\n");
    temp_dir(dir, sizeof dir);
    snprintf(out, sizeof out, "%s/out", dir);
    assert_int_equal(run_fluid(err, sizeof err, "run", scene, "-o", out, "--no-video", NULL), 0);
    assert_non_null(strstr(err, "left the domain"));
    assert_summary(out, "warning", NULL);
    remove(scene);
    rm_rf(dir);
}

/* A dfsph run that keeps an artificial viscosity says that it limits dt =
 * auto, by how much, and that dfsph needs none; a run without one says
 * nothing of it. */
static void test_artificial_viscosity_note(void **state)
{
    (void)state;
    char dir[128], out[300], err[4096];
    temp_dir(dir, sizeof dir);
    snprintf(out, sizeof out, "%s/out", dir);
    assert_int_equal(run_fluid(err, sizeof err, "run", "scenes/verification/hydrostatic_2d.scene",
                               "-o", out, "--no-video", "--set", "fluid.solver=dfsph", "--set",
                               "scene.duration=0.01", NULL),
                     0);
    assert_non_null(strstr(err, "artificial_viscosity = 1 (with c = 10 m/s) keeps dt = auto"));
    assert_non_null(strstr(err, "dfsph needs no artificial viscosity"));
    assert_int_equal(run_fluid(err, sizeof err, "run", "scenes/verification/hydrostatic_2d.scene",
                               "-o", out, "--no-video", "--set", "fluid.solver=dfsph", "--set",
                               "fluid.artificial_viscosity=0", "--set", "scene.duration=0.01",
                               NULL),
                     0);
    assert_null(strstr(err, "artificial_viscosity ="));
    rm_rf(dir);
}

/* Surface tension on a liquid too thin for it at the particle scale (water
 * at 0.83 mm) says so when the run starts, naming the viscosity it needs;
 * the oscillating drop's 0.02 Pa s says nothing; two liquids are judged by
 * the thinner one. */
static void test_surface_tension_viscosity_warning(void **state)
{
    (void)state;
    char dir[128], out[300], err[4096];
    temp_dir(dir, sizeof dir);
    snprintf(out, sizeof out, "%s/out", dir);
    const char *drop = "scenes/verification/oscillating_drop_2d.scene";
    assert_int_equal(run_fluid(err, sizeof err, "run", drop, "-o", out, "--no-video", "--set",
                               "fluid.viscosity=0.001", "--set", "scene.duration=0.002", NULL),
                     0);
    assert_non_null(strstr(err, "Ohnesorge number mu / sqrt(rho0 sigma dx) is 0.0041"));
    assert_non_null(strstr(err, "raise the viscosity to 0.015 Pa s"));
    assert_int_equal(run_fluid(err, sizeof err, "run", drop, "-o", out, "--no-video", "--set",
                               "scene.duration=0.002", NULL),
                     0);
    assert_null(strstr(err, "Ohnesorge"));
    char scene[128];
    write_temp(scene, sizeof scene, ".scene",
               "[scene]\nname = two\nkind = sph\ndim = 2\nduration = 0.002\ngravity = 0 0\n"
               "[fluid]\nsolver = dfsph\nparticle_spacing = 0.000833\n"
               "kernel_radius = 0.0025\nviscosity = 1\nsurface_tension = 0.0728\n"
               "[block]\nmin = -0.005 -0.005\nmax = 0 0.005\n"
               "[block]\nmin = 0.002 -0.005\nmax = 0.007 0.005\nviscosity = 0.001\n"
               "[domain]\nmin = -0.02 -0.02\nmax = 0.02 0.02\n");
    assert_int_equal(run_fluid(err, sizeof err, "run", scene, "-o", out, "--no-video", NULL), 0);
    assert_non_null(strstr(err, "on a liquid of 0.001 Pa s"));
    remove(scene);
    rm_rf(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sigint),
        cmocka_unit_test(test_kill_and_resume),
        cmocka_unit_test(test_kill_and_resume_dfsph),
        cmocka_unit_test(test_broken_video_refused),
        cmocka_unit_test(test_unwritable_plots_fail),
        cmocka_unit_test(test_refused_requests),
        cmocka_unit_test(test_output_folder),
        cmocka_unit_test(test_lost_particles_warn),
        cmocka_unit_test(test_artificial_viscosity_note),
        cmocka_unit_test(test_surface_tension_viscosity_warning),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
