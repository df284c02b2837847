/*
 * test_cli.c - the command line end to end: exit statuses, one-line errors,
 * no output left by a bad scene, and the contract of a tower run's files.
 */
#include "helpers.h"

#include <cjson/cJSON.h>

#include "fluid/image.h"
#include "fluid/video.h"

static void test_help_version(void **state)
{
    (void)state;
    assert_int_equal(run_fluid(NULL, 0, "--help", NULL), 0);
    assert_int_equal(run_fluid(NULL, 0, "--version", NULL), 0);
    char err[4096];
    assert_int_equal(run_fluid(err, sizeof err, "frobnicate", NULL), 2);
    assert_non_null(strstr(err, "unknown command"));
    assert_int_equal(run_fluid(err, sizeof err, "run", NULL), 2);
    assert_int_equal(run_fluid(err, sizeof err, "run", "scenes/water_tower.scene", "--bogus",
                               NULL),
                     2);
}

static void test_bad_scene_exits_2_and_writes_nothing(void **state)
{
    (void)state;
    char scene[256], dir[128], out[300], err[4096];
    write_temp(scene, sizeof scene, ".scene",
               "[scene]\nname = bad\nkind = tower\n[tank]\nside = 4\nwater_height = "
               "4\norifice_area = 4e-4\norifice_height = -3\n");
    temp_dir(dir, sizeof dir);
    snprintf(out, sizeof out, "%s/run", dir);
    assert_int_equal(run_fluid(err, sizeof err, "run", scene, "-o", out, "--quiet", NULL), 2);
    char want[400];
    snprintf(want, sizeof want, "%s:8: tank.orifice_height: expected a number >= 0 (m), got "
                                "\"-3\"\n",
             scene);
    assert_string_equal(err, want);
    assert_false(path_exists(out));
    /* check fails the same way; a good --set repairs it */
    assert_int_equal(run_fluid(err, sizeof err, "check", scene, NULL), 2);
    assert_int_equal(run_fluid(err, sizeof err, "check", scene, "--set", "tank.orifice_height=3",
                               NULL),
                     0);
    remove(scene);
    rmdir(dir);
}

/* A block whose every lattice point lies in a collider's solid (here a
 * box container written with inside = false, so that its inside is the
 * solid) is a bad scene: check and run both say where, with status 2, and
 * the run writes nothing.  Before, check passed it and the run failed with
 * status 1 and no line to look at. */
static void test_block_in_a_solid_is_a_bad_scene(void **state)
{
    (void)state;
    char scene[256], dir[128], out[300], err[4096], want[512];
    write_temp(scene, sizeof scene, ".scene",
               "[scene]\nname = walled_in\nkind = sph\ndim = 2\nduration = 0.01\n"
               "[fluid]\nparticle_spacing = 0.02\n"
               "[block]\nmin = 0.1 0.1\nmax = 0.3 0.3\n"
               "[collider]\nshape = box\ninside = false\nmin = 0 0\nmax = 0.6 0.6\n");
    snprintf(want, sizeof want,
             "%s:8: block: expected some of its 100 lattice points in the fluid, got every one "
             "inside a collider's solid (is the block inside the walls, and a container's "
             "collider.inside = true?)\n",
             scene);
    assert_int_equal(run_fluid(err, sizeof err, "check", scene, NULL), 2);
    assert_string_equal(err, want);
    /* and prints no listing that says "ok" beside the error */
    const char *bin = getenv("FLUID_BIN") ? getenv("FLUID_BIN") : "build/fluid";
    char cmd[600], text[32768];
    snprintf(cmd, sizeof cmd, "'%s' check '%s' 2>/dev/null", bin, scene);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t n = fread(text, 1, sizeof text - 1, p);
    text[n] = '\0';
    assert_int_equal(WEXITSTATUS(pclose(p)), 2);
    assert_int_equal(n, 0);
    temp_dir(dir, sizeof dir);
    snprintf(out, sizeof out, "%s/run", dir);
    assert_int_equal(run_fluid(err, sizeof err, "run", scene, "-o", out, "--quiet", NULL), 2);
    assert_string_equal(err, want);
    assert_false(path_exists(out));
    assert_int_equal(
        run_fluid(err, sizeof err, "check", scene, "--set", "collider.inside=true", NULL), 0);
    /* a block that overlaps the walls is fine, and check says how much of
     * it is fluid: 0.1..0.9 x 0.1..0.3 at 0.02 is 40 x 10 lattice points,
     * the 15 columns beyond x = 0.6 inside the box's walls */
    snprintf(cmd, sizeof cmd,
             "'%s' check '%s' --set collider.inside=true --set 'block.max=0.9 0.3' 2>&1", bin,
             scene);
    p = popen(cmd, "r");
    assert_non_null(p);
    n = fread(text, 1, sizeof text - 1, p);
    text[n] = '\0';
    assert_int_equal(pclose(p), 0);
    assert_non_null(strstr(text, "resources (estimated): 400 particles"));
    assert_non_null(strstr(text, "built: 250 fluid particles (150 of the estimate's lattice "
                                "points lie outside a ball block or inside a solid)"));
    /* a ball smaller than the spacing holds no lattice point: said as such */
    assert_int_equal(run_fluid(err, sizeof err, "check", scene, "--set", "collider.inside=true",
                               "--set", "block.shape=ball", "--set", "block.center=0.2 0.2",
                               "--set", "block.radius=0.001", NULL),
                     2);
    assert_non_null(strstr(err, ":8: block.radius: expected a ball that holds a lattice point"));
    remove(scene);
    /* a block wholly inside a sink would be gone at the first step */
    write_temp(scene, sizeof scene, ".scene",
               "[scene]\nname = sunk\nkind = sph\ndim = 2\nduration = 0.01\n"
               "[fluid]\nparticle_spacing = 0.02\n"
               "[block]\nmin = 0.1 0.1\nmax = 0.3 0.3\n"
               "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 0.6 0.6\n"
               "[sink]\nmin = 0 0\nmax = 0.4 0.4\n");
    snprintf(want, sizeof want,
             "%s:8: block: expected some of its 100 fluid particles outside the sinks, got every "
             "one inside the [sink] of line 16 (the first step would remove them all)\n",
             scene);
    assert_int_equal(run_fluid(err, sizeof err, "check", scene, NULL), 2);
    assert_string_equal(err, want);
    assert_int_equal(run_fluid(err, sizeof err, "run", scene, "-o", out, "--quiet", NULL), 2);
    assert_string_equal(err, want);
    assert_false(path_exists(out));
    assert_int_equal(
        run_fluid(err, sizeof err, "check", scene, "--set", "sink.max=0.2 0.4", NULL), 0);
    remove(scene);
    rmdir(dir);
}

/* Scenes that would build a wrong fluid are refused at load, with the line:
 * two blocks in one place (particles on top of each other), a tank whose
 * orifice reaches below its floor or is wider than its wall, a periodic axis
 * shorter than its neighbourhood (before, the run failed with status 1 and no
 * line); check and run agree, and a --set repairs each. */
static void test_overlaps_and_misfits_are_bad_scenes(void **state)
{
    (void)state;
    char scene[256], err[4096], want[512];
    write_temp(scene, sizeof scene, ".scene",
               "[scene]\nname = twice\nkind = sph\ndim = 2\nduration = 0.01\n"
               "[fluid]\nparticle_spacing = 0.02\n"
               "[block]\nmin = 0.1 0.1\nmax = 0.3 0.3\n"
               "[block]\nshape = ball\ncenter = 0.35 0.2\nradius = 0.06\n"
               "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 0.6 0.6\n");
    snprintf(want, sizeof want,
             "%s:11: block: expected no overlap with the block of line 8 (one place holds one "
             "liquid: set them side by side)\n",
             scene);
    assert_int_equal(run_fluid(err, sizeof err, "check", scene, NULL), 2);
    assert_string_equal(err, want);
    assert_int_equal(run_fluid(err, sizeof err, "run", scene, "--no-video", "--quiet", NULL), 2);
    assert_string_equal(err, want);
    /* a ball 4 cm clear of the box's corner region does not touch it */
    assert_int_equal(
        run_fluid(err, sizeof err, "check", scene, "--set", "block.center=0.4 0.2", NULL), 0);
    remove(scene);
    write_temp(scene, sizeof scene, ".scene",
               "[scene]\nname = hole\nkind = sph\ndim = 3\nduration = 0.01\n"
               "[fluid]\nparticle_spacing = 0.02\n"
               "[block]\nmin = 0.02 0.02 0.02\nmax = 0.18 0.3 0.18\n"
               "[collider]\nshape = tank\nmin = 0 0 0\nmax = 0.2 0.4 0.2\n"
               "orifice_diameter = 0.06\norifice_height = 0.02\n");
    assert_int_equal(run_fluid(err, sizeof err, "check", scene, NULL), 2);
    assert_non_null(strstr(err, ":11: collider.orifice_height: expected the orifice above the "
                                "floor (its centre at least half its diameter, 0.03 m, up), got "
                                "0.02"));
    assert_int_equal(run_fluid(err, sizeof err, "check", scene, "--set",
                               "collider.orifice_height=0.15", "--set",
                               "collider.orifice_diameter=0.25", NULL),
                     2);
    assert_non_null(strstr(err, ":11: collider.orifice_diameter: expected less than the width "
                                "of its wall (0.2 m), got 0.25"));
    assert_int_equal(run_fluid(err, sizeof err, "check", scene, "--set",
                               "collider.orifice_height=0.05", NULL),
                     0);
    remove(scene);
    write_temp(scene, sizeof scene, ".scene",
               "[scene]\nname = ring\nkind = sph\ndim = 2\nduration = 0.01\n"
               "[fluid]\nparticle_spacing = 0.01\nkernel_radius = 0.02\n"
               "[domain]\nmin = 0 0\nmax = 0.05 0.2\nperiodic = x\n"
               "[block]\nmin = 0 0\nmax = 0.05 0.1\n");
    assert_int_equal(run_fluid(err, sizeof err, "check", scene, NULL), 2);
    assert_non_null(strstr(err, ":12: domain.periodic: expected the periodic axis x at least 3 "
                                "kernel radii long (0.06 m), got 0.05 m"));
    assert_int_equal(
        run_fluid(err, sizeof err, "check", scene, "--set", "fluid.kernel_radius=0.015", NULL),
        0);
    remove(scene);
}

static void test_tower_run_outputs(void **state)
{
    (void)state;
    char dir[128], path[400], err[8192];
    temp_dir(dir, sizeof dir);
    int rc = run_fluid(err, sizeof err, "run", "scenes/water_tower.scene", "-o", dir,
                       "--no-video", "--quiet", "--set", "scene.samples=301", NULL);
    if (rc != 0)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    char *text = read_all(path);
    assert_non_null(text);
    cJSON *s = cJSON_Parse(text);
    assert_non_null(s);
    const char *keys[] = {"section", "orifice_area", "v0", "q0", "jet_range0", "landing_time",
                          "t_empty", "t_empty_ode", "h_max_abs_error", "volume_balance_error"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        cJSON *it = cJSON_GetObjectItemCaseSensitive(s, keys[i]);
        if (!cJSON_IsNumber(it)) {
            print_error("summary.json lacks %s\n", keys[i]);
            fail();
        }
    }
    double t_empty = cJSON_GetObjectItemCaseSensitive(s, "t_empty")->valuedouble;
    double t_ode = cJSON_GetObjectItemCaseSensitive(s, "t_empty_ode")->valuedouble;
    assert_double_equal(t_empty, 36121.891278858, 1e-6);
    assert_double_equal(t_ode, t_empty, 1e-9 * t_empty);
    assert_true(cJSON_GetObjectItemCaseSensitive(s, "h_max_abs_error")->valuedouble < 4e-10);
    assert_true(cJSON_IsObject(cJSON_GetObjectItemCaseSensitive(s, "tank")));
    cJSON_Delete(s);
    free(text);
    snprintf(path, sizeof path, "%s/timeseries.csv", dir);
    text = read_all(path);
    assert_non_null(text);
    assert_memory_equal(text, "t,h,h_exact,v,q,jet_range,volume_out\n", 37);
    int rows = 0;
    for (char *p = text; *p; p++)
        rows += *p == '\n';
    assert_int_equal(rows, 302); /* header + 301 samples */
    free(text);
    const char *files[] = {"plots/level.png", "plots/speed.png", "plots/flow.png",
                           "scene.resolved"};
    for (size_t i = 0; i < 4; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, files[i]);
        assert_true(path_exists(path));
    }
    /* the resolved scene reproduces the run */
    snprintf(path, sizeof path, "%s/scene.resolved", dir);
    assert_int_equal(run_fluid(err, sizeof err, "check", path, NULL), 0);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

static void test_tower_film(void **state)
{
    (void)state;
    if (!video_have_ffmpeg()) {
        print_message("    SKIPPED: ffmpeg is not installed\n");
        skip();
    }
    char dir[128], path[400], err[8192];
    temp_dir(dir, sizeof dir);
    int rc = run_fluid(err, sizeof err, "run", "scenes/water_tower_pressurised.scene", "-o", dir,
                       "--quiet", "--set", "render.width=320", "--set", "render.height=180",
                       "--set", "render.video_seconds=1.2", "--set", "scene.fps=10", NULL);
    if (rc != 0)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
    snprintf(path, sizeof path, "%s/water_tower_pressurised.mp4", dir);
    char codec[32], pix[32];
    int n, w, h;
    assert_int_equal(video_probe(path, codec, sizeof codec, pix, sizeof pix, &n, &w, &h), 0);
    assert_string_equal(codec, "h264");
    assert_string_equal(pix, "yuv420p");
    assert_int_equal(n, 12);
    assert_int_equal(w, 320);
    assert_int_equal(h, 180);
    /* the first frame has more water than the last: count watery-blue pixels */
    long blue[2] = {0, 0};
    for (int f = 0; f < 2; f++) {
        snprintf(path, sizeof path, "%s/frames/frame_%05d.png", dir, f ? 11 : 0);
        uint8_t *px;
        int pw, ph;
        assert_int_equal(image_read_png(path, &px, &pw, &ph), 0);
        for (int i = 0; i < pw * ph; i++)
            blue[f] += px[4 * i + 2] > px[4 * i] + 40; /* water: blue well above red */
        free(px);
    }
    print_message("    blue pixels: first frame %ld, last frame %ld\n", blue[0], blue[1]);
    assert_true(blue[0] > 2 * blue[1]);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

/* The README's key table is `fluid keys --markdown`, word for word: a key
 * added without regenerating it fails here (the solver keys once went
 * missing from it). */
static void test_readme_keys_current(void **state)
{
    (void)state;
    const char *bin = getenv("FLUID_BIN") ? getenv("FLUID_BIN") : "build/fluid";
    char cmd[512];
    snprintf(cmd, sizeof cmd, "%s keys --markdown", bin);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t cap = 1 << 20, n = 0;
    char *out = malloc(cap);
    assert_non_null(out);
    size_t got;
    while ((got = fread(out + n, 1, cap - 1 - n, p)) > 0)
        n += got;
    out[n] = '\0';
    assert_int_equal(pclose(p), 0);
    while (n > 0 && out[n - 1] == '\n')
        out[--n] = '\0';
    char *readme = read_all("README.md");
    assert_non_null(readme);
    if (!strstr(readme, out)) {
        print_error("README.md's key table differs from `fluid keys --markdown`: regenerate it\n");
        fail();
    }
    free(readme);
    free(out);
}

/* fluid verify --solver: a bad value is a usage error; a case whose run
 * fails is a FAIL row in the table that says why (not left out), tagged
 * with the solver, the exit status is 1, and the count of passing rows
 * follows the table. */
static void test_verify_solver_rows(void **state)
{
    (void)state;
    char err[4096];
    assert_int_equal(run_fluid(err, sizeof err, "verify", "--solver", "sph", NULL), 2);
    assert_non_null(strstr(err, "expected mueller, dfsph or both"));
    const char *bin = getenv("FLUID_BIN") ? getenv("FLUID_BIN") : "build/fluid";
    char cmd[768];
    snprintf(cmd, sizeof cmd,
             "%s verify scenes/verification/hydrostatic_2d_dfsph.scene --solver dfsph "
             "--set fluid.max_iterations=1 --set fluid.max_density_error=1e-9 2>&1",
             bin);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    char out[8192];
    size_t n = fread(out, 1, sizeof out - 1, p);
    out[n] = '\0';
    int st = pclose(p);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 1);
    assert_non_null(strstr(out, "| hydrostatic_2d_dfsph [dfsph] | the run failed: "));
    assert_non_null(strstr(out, "did not converge"));
    assert_non_null(strstr(out, "| - | - | - | - | FAIL |"));
    /* and the count, after the table */
    const char *count = strstr(out, "fluid verify: 0 of 1 rows pass\n");
    assert_non_null(count);
    assert_true(count > strstr(out, "| - | - | - | - | FAIL |"));
}

/* `fluid bench --json` of a small 2D DFSPH block (1980 particles, 10
 * steps, 1 thread) with the density solve as given; *its the iterations a
 * step.  Returns the "solve_acceleration" it reports (static buffer). */
static const char *bench_dfsph(const char *accel, double *its, double *tol)
{
    static char got[32];
    const char *bin = getenv("FLUID_BIN") ? getenv("FLUID_BIN") : "build/fluid";
    char cmd[768];
    snprintf(cmd, sizeof cmd,
             "%s bench --dim 2 --particles 2000 --steps 10 --threads 1 --solver dfsph "
             "--max-density-error 2.5e-4 --solve-acceleration %s --json",
             bin, accel);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    char out[4096];
    size_t n = fread(out, 1, sizeof out - 1, p);
    out[n] = '\0';
    assert_int_equal(pclose(p), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(j, "solve_acceleration");
    const cJSON *i = cJSON_GetObjectItemCaseSensitive(j, "iterations_per_step");
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(j, "max_density_error");
    assert_true(cJSON_IsString(a) && cJSON_IsNumber(i) && cJSON_IsNumber(t));
    snprintf(got, sizeof got, "%s", a->valuestring);
    *its = i->valuedouble, *tol = t->valuedouble;
    cJSON_Delete(j);
    return got;
}

/* fluid bench's density-solve options: bad values and Mueller's solver are
 * usage errors; with DFSPH they reach the solve (Chebyshev's sweeps take
 * fewer iterations to the same tolerance: measured 7.2 against 8.8 a step,
 * divergence solve included). */
static void test_bench_solve_options(void **state)
{
    (void)state;
    char err[4096];
    assert_int_equal(run_fluid(err, sizeof err, "bench", "--solve-acceleration", "chebyshev",
                               NULL),
                     2);
    assert_non_null(strstr(err, "add --solver dfsph"));
    assert_int_equal(run_fluid(err, sizeof err, "bench", "--max-density-error", "1e-3", NULL), 2);
    assert_int_equal(run_fluid(err, sizeof err, "bench", "--solver", "dfsph",
                               "--solve-acceleration", "fast", NULL),
                     2);
    assert_non_null(strstr(err, "expected none or chebyshev, got fast"));
    assert_int_equal(run_fluid(err, sizeof err, "bench", "--solver", "dfsph",
                               "--max-density-error", "0", NULL),
                     2);
    assert_non_null(strstr(err, "--max-density-error: expected a number > 0"));
    double plain, cheb, tol;
    assert_string_equal(bench_dfsph("none", &plain, &tol), "none");
    assert_true(tol == 2.5e-4);
    assert_string_equal(bench_dfsph("chebyshev", &cheb, &tol), "chebyshev");
    print_message("    iterations a step: %.2f plain, %.2f chebyshev\n", plain, cheb);
    assert_true(cheb < plain);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_help_version),
        cmocka_unit_test(test_bench_solve_options),
        cmocka_unit_test(test_readme_keys_current),
        cmocka_unit_test(test_bad_scene_exits_2_and_writes_nothing),
        cmocka_unit_test(test_block_in_a_solid_is_a_bad_scene),
        cmocka_unit_test(test_overlaps_and_misfits_are_bad_scenes),
        cmocka_unit_test(test_tower_run_outputs),
        cmocka_unit_test(test_tower_film),
        cmocka_unit_test(test_verify_solver_rows),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
