/*
 * test_sweep.c - parameter studies: --vary lists, ranges and grids, the tile
 * layout, and a sweep with a failing variant end to end.
 */
#include "helpers.h"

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
                       "tank.water_height=1,-2,4", "--no-video", "--quiet", "--jobs", "2", "-o",
                       dir, "--set", "scene.samples=50", NULL);
    assert_int_equal(rc, 1); /* some variants failed */
    snprintf(path, sizeof path, "%s/results.csv", dir);
    char *text = read_all(path);
    assert_non_null(text);
    const char *header = "tank.water_height,t_empty,t_empty_ode,v0,q0,jet_range0,h_max_abs_error,"
                         "status\n";
    assert_memory_equal(text, header, strlen(header));
    /* one row per variant, in order, with its value and status */
    char *line = strchr(text, '\n') + 1;
    const char *vals[3] = {"1,", "-2,", "4,"}, *status[3] = {",ok\n", ",failed\n", ",ok\n"};
    int rows = 0;
    for (int i = 0; i < 3; i++) {
        assert_memory_equal(line, vals[i], strlen(vals[i]));
        char *end = strchr(line, '\n') + 1;
        assert_memory_equal(end - strlen(status[i]), status[i], strlen(status[i]));
        line = end;
        rows++;
    }
    assert_int_equal(*line, '\0');
    assert_int_equal(rows, 3);
    /* the ok rows carry their numbers: t_empty = (S/s) sqrt(2H/g) */
    char *r1 = strchr(text, '\n') + 1;
    double t1 = atof(strchr(r1, ',') + 1);
    assert_double_equal(t1, 40000 * sqrt(2 / 9.81), 1e-6);
    free(text);
    /* the failure reason is in results.md */
    snprintf(path, sizeof path, "%s/results.md", dir);
    text = read_all(path);
    assert_non_null(strstr(text, "tank.water_height: expected a number > 0"));
    free(text);
    snprintf(path, sizeof path, "%s/plots/level.png", dir);
    assert_true(path_exists(path));
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
    /* a typo in the varied key is a usage error */
    assert_int_equal(run_fluid(err, sizeof err, "sweep", "scenes/water_tower.scene", "--vary",
                               "tank.heigth=1,2", "--no-video", "--quiet", "-o", dir, NULL),
                     2);
    assert_non_null(strstr(err, "unknown key"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_lists_and_ranges),
        cmocka_unit_test(test_grid),
        cmocka_unit_test(test_tile_layout),
        cmocka_unit_test(test_sweep_with_a_failing_variant),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
