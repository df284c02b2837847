/*
 * test_sweep.c - parameter studies: --vary lists, ranges and grids, the tile
 * layout, a sweep with a failing variant end to end, and the numerical
 * viscosity's keys and its failure.
 */
#include "helpers.h"

#include "fluid/numerics.h"
#include "fluid/scene.h"
#include "fluid/sweep.h"

static void test_parse_lists_and_ranges(void **state)
{
    (void)state;
    struct sweep_vary v;
    char err[512];
    assert_int_equal(sweep_parse_vary("fluid.viscosity=0.05,0.5,5", &v, err, sizeof err), 0);
    assert_string_equal(v.key, "fluid.viscosity");
    assert_int_equal(v.n, 3);
    assert_string_equal(v.values[2], "5");
    assert_int_equal(sweep_parse_vary("tank.side=1:3:5", &v, err, sizeof err), 0);
    assert_int_equal(v.n, 5);
    assert_string_equal(v.values[0], "1");
    assert_string_equal(v.values[1], "1.5");
    assert_string_equal(v.values[4], "3");
    assert_int_equal(sweep_parse_vary("fluid.viscosity=0.001:10:5:log", &v, err, sizeof err), 0);
    assert_int_equal(v.n, 5);
    assert_double_equal(atof(v.values[1]), 0.01, 1e-12);
    assert_double_equal(atof(v.values[2]), 0.1, 1e-12);
    assert_string_equal(v.values[4], "10");
    /* errors */
    const char *bad[] = {"viscosity=1,2", "fluid.viscosity", "fluid.viscosity=", "fluid.x=1,,2",
                         "fluid.x=1,2,", "fluid.x=1:2", "fluid.x=1:2:0", "fluid.x=0:1:3:log",
                         "fluid.x=1:2:3:cubic", "fluid.x=a:2:3"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        if (sweep_parse_vary(bad[i], &v, err, sizeof err) == 0) {
            print_error("\"%s\" was accepted\n", bad[i]);
            fail();
        }
        assert_non_null(strstr(err, "--vary"));
    }
}

static void test_grid(void **state)
{
    (void)state;
    struct sweep_vary v[2];
    char err[256];
    sweep_parse_vary("tank.pressure=0,1e5", &v[0], err, sizeof err);
    sweep_parse_vary("tank.density=700,1000,1300", &v[1], err, sizeof err);
    assert_int_equal(sweep_grid_size(v, 2), 6);
    int seen[2][3] = {{0}};
    for (int i = 0; i < 6; i++) {
        int c[2];
        sweep_grid_choice(v, 2, i, c);
        seen[c[0]][c[1]]++;
        if (i == 4) {
            assert_int_equal(c[0], 1); /* the last key varies fastest */
            assert_int_equal(c[1], 1);
        }
    }
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 3; b++)
            assert_int_equal(seen[a][b], 1); /* the product, each once */
}

static void test_tile_layout(void **state)
{
    (void)state;
    const int want[10][2] = {{0, 0}, {1, 1}, {2, 1}, {2, 2}, {2, 2}, {3, 2},
                             {3, 2}, {3, 3}, {3, 3}, {3, 3}};
    for (int n = 1; n <= 9; n++) {
        int c, r;
        sweep_tile_layout(n, &c, &r);
        assert_true(c * r >= n);
        assert_true(c * (r - 1) < n); /* no empty row */
        assert_int_equal(c, want[n][0]);
        assert_int_equal(r, want[n][1]);
    }
}

static void test_sweep_with_a_failing_variant(void **state)
{
    (void)state;
    char dir[128], path[300], err[8192];
    temp_dir(dir, sizeof dir);
    int rc = run_fluid(err, sizeof err, "sweep", "scenes/water_tower.scene", "--vary",
                       "tank.water_height=1,2,4", "--no-video", "--quiet", "--jobs", "2", "-o",
                       dir, "--set", "scene.samples=50", NULL);
    assert_int_equal(rc, 0);
    snprintf(path, sizeof path, "%s/results.csv", dir);
    char *text = read_all(path);
    assert_non_null(text);
    const char *header = "tank.water_height,t_empty,t_empty_ode,v0,q0,jet_range0,h_max_abs_error,"
                         "status\n";
    assert_memory_equal(text, header, strlen(header));
    /* one row per variant, in order, with its value and status */
    char *line = strchr(text, '\n') + 1;
    const char *vals[3] = {"1,", "2,", "4,"};
    int rows = 0;
    for (int i = 0; i < 3; i++) {
        assert_memory_equal(line, vals[i], strlen(vals[i]));
        char *end = strchr(line, '\n') + 1;
        assert_memory_equal(end - 4, ",ok\n", 4);
        line = end;
        rows++;
    }
    assert_int_equal(*line, '\0');
    assert_int_equal(rows, 3);
    /* the rows carry their numbers: t_empty = (S/s) sqrt(2H/g) */
    char *r1 = strchr(text, '\n') + 1;
    double t1 = atof(strchr(r1, ',') + 1);
    assert_double_equal(t1, 40000 * sqrt(2 / 9.81), 1e-6);
    free(text);
    snprintf(path, sizeof path, "%s/plots/level.png", dir);
    assert_true(path_exists(path));
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
    /* a variant that fails while it runs (a fixed dt 56 times the CFL limit
     * goes unstable in two steps) is a failed row with its reason; the
     * others run: status 1 */
    char scene[128];
    write_temp(scene, sizeof scene, ".scene",
               "[scene]\nname = unst\nkind = sph\ndim = 2\nduration = 0.2\n"
               "[fluid]\nparticle_spacing = 0.02\n"
               "[block]\nmin = 0 0\nmax = 0.2 0.2\n"
               "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 0.6 0.4\n");
    rc = run_fluid(err, sizeof err, "sweep", scene, "--vary", "fluid.dt=0.0005,0.02",
                   "--no-video", "--quiet", "--jobs", "2", "-o", dir, NULL);
    assert_int_equal(rc, 1);
    snprintf(path, sizeof path, "%s/results.csv", dir);
    text = read_all(path);
    assert_non_null(text);
    assert_non_null(strstr(text, "\n0.0005,"));
    assert_non_null(strstr(text, ",ok\n0.02,"));
    assert_non_null(strstr(text, ",failed\n"));
    free(text);
    snprintf(path, sizeof path, "%s/results.md", dir);
    text = read_all(path);
    assert_non_null(strstr(text, "Failed: fluid.dt=0.02: "));
    assert_non_null(strstr(text, "unstable at t = "));
    free(text);
    assert_int_equal(system(cmd), 0);
    remove(scene);
    /* a value no variant could run is refused before anything runs or is
     * written, as a typo in the varied key is */
    assert_int_equal(run_fluid(err, sizeof err, "sweep", "scenes/water_tower.scene", "--vary",
                               "tank.water_height=1,-2,4", "--no-video", "--quiet", "-o", dir,
                               NULL),
                     2);
    assert_non_null(strstr(err, "fluid sweep: variant 2 of 3 is not a scene: "));
    assert_non_null(strstr(err, "tank.water_height: expected a number > 0"));
    assert_false(path_exists(dir));
    assert_int_equal(run_fluid(err, sizeof err, "sweep", "scenes/water_tower.scene", "--vary",
                               "tank.heigth=1,2", "--no-video", "--quiet", "-o", dir, NULL),
                     2);
    assert_non_null(strstr(err, "unknown key"));
    assert_false(path_exists(dir));
}

static const char numerics_scene[] =
    "[scene]\nname = n\nkind = sph\ndim = 2\nduration = 1\ngravity = 0 -9.81\n"
    "[fluid]\nsolver = dfsph\nparticle_spacing = 0.02\nkernel_radius = 0.04\ncfl = 0.3\n"
    "viscosity = 0.5\nsurface_tension = 0.07\nartificial_viscosity = 0\n%s"
    "[block]\nmin = 0 0\nmax = 0.2 0.2\n"
    "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 0.4 0.4\n";

static void load_text(struct scene *sc, const char *extra)
{
    char text[1024], path[256];
    snprintf(text, sizeof text, numerics_scene, extra);
    write_temp(path, sizeof path, ".scene", text);
    struct scene_error se;
    int rc = scene_load(sc, path, NULL, 0, &se);
    remove(path);
    if (rc)
        print_error("%s\n", se.msg);
    assert_int_equal(rc, 0);
}

/* The numerical viscosity's run takes the scene's numerical keys, and its
 * physics' keys set to zero: the wave measures the numerics alone. */
static void test_numerics_keys(void **state)
{
    (void)state;
    struct scene sc;
    load_text(&sc, "");
    char sets[48][128];
    int n = numerics_sets(&sc, sets, 48), visc = 0, st = 0, found = 0;
    const char *want[] = {"fluid.solver=dfsph", "fluid.particle_spacing=0.02",
                          "fluid.kernel_radius=0.04", "fluid.cfl=0.3",
                          "fluid.artificial_viscosity=0", "fluid.max_density_error=0.001"};
    for (int i = 0; i < n; i++) {
        visc += !strncmp(sets[i], "fluid.viscosity=", 16);
        st += !strncmp(sets[i], "fluid.surface_tension=", 22);
        assert_true(strcmp(sets[i], "fluid.viscosity=0.5") && strcmp(sets[i], "fluid.surface_tension=0.07"));
        for (size_t k = 0; k < sizeof want / sizeof want[0]; k++)
            found += !strcmp(sets[i], want[k]);
    }
    assert_int_equal(visc, 1);
    assert_int_equal(st, 1);
    assert_int_equal(found, (int)(sizeof want / sizeof want[0]));
    assert_string_equal(sets[n - 2], "fluid.viscosity=0");
    assert_string_equal(sets[n - 1], "fluid.surface_tension=0");
}

/* Numerics that cannot run the wave (a solve allowed one iteration to 1e-9)
 * give no figure and say why, instead of a number. */
static void test_numerics_not_measured(void **state)
{
    (void)state;
    struct scene sc;
    load_text(&sc, "max_iterations = 1\nmax_density_error = 1e-9\n");
    struct numerics_result r;
    int rc = numerics_viscosity(&sc, &r);
    print_message("    %s\n", r.why);
    assert_int_equal(rc, 0);
    assert_int_equal(r.measured, 0);
    assert_true(isnan(r.nu));
    assert_non_null(strstr(r.why, "did not run"));
    assert_non_null(strstr(r.why, "did not converge"));
    assert_double_equal(r.spacing, 0.02, 0);
}

/* A study's numerical_viscosity takes yes or no. */
static void test_study_numerics_key(void **state)
{
    (void)state;
    char path[256], err[4096];
    write_temp(path, sizeof path, ".study",
               "[study]\nscene = scenes/dam_break_2d.scene\nvary = fluid.viscosity=0.1,1\n"
               "numerical_viscosity = maybe\n");
    int rc = run_fluid(err, sizeof err, "study", path, "--no-video", NULL);
    remove(path);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(err, "numerical_viscosity = yes | no"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_lists_and_ranges),
        cmocka_unit_test(test_grid),
        cmocka_unit_test(test_tile_layout),
        cmocka_unit_test(test_sweep_with_a_failing_variant),
        cmocka_unit_test(test_numerics_keys),
        cmocka_unit_test(test_numerics_not_measured),
        cmocka_unit_test(test_study_numerics_key),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
