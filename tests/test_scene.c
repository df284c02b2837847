/*
 * test_scene.c - the scene loader: good scenes, every error class with its
 * message, --set overrides, and the resolved file reloading to the same
 * values.
 */
#include "helpers.h"

#include <math.h>

#include "fluid/scene.h"

static const char *tower_ok =
    "# a comment line\n"
    "; another comment\n"
    "\n"
    "[scene]\n"
    "name = t1\n"
    "kind = tower            # trailing comment\n"
    "fps = 25 ; inline semicolon comment\n"
    "\n"
    "[tank]\n"
    "side = 2.5\n"
    "water_height = 1.5\n"
    "orifice_diameter = 0.05\n"
    "orifice_height = 2\n"
    "pressure = 5e4\n";

static char path[256];

/* Load text; return 0/-1 and leave the message in err. */
static int load_text(struct scene *sc, const char *text, const char *const *sets, int nsets,
                     struct scene_error *err)
{
    write_temp(path, sizeof path, ".scene", text);
    int rc = scene_load(sc, path, sets, nsets, err);
    remove(path);
    return rc;
}

/* The load must fail and the message must contain each of the fragments;
 * "@" in a fragment stands for the temporary path. */
static void expect_error(const char *text, const char *const *sets, int nsets, const char *frag1,
                         const char *frag2)
{
    struct scene sc;
    struct scene_error err;
    int rc = load_text(&sc, text, sets, nsets, &err);
    if (rc == 0) {
        print_error("expected an error containing \"%s\"\n", frag1);
        fail();
    }
    const char *frags[2] = {frag1, frag2};
    for (int i = 0; i < 2; i++) {
        if (!frags[i])
            continue;
        char want[400];
        if (frags[i][0] == '@')
            snprintf(want, sizeof want, "%s%s", path, frags[i] + 1);
        else
            snprintf(want, sizeof want, "%s", frags[i]);
        if (!strstr(err.msg, want)) {
            print_error("message \"%s\" lacks \"%s\"\n", err.msg, want);
            fail();
        }
    }
    assert_null(strchr(err.msg, '\n')); /* one line */
}

static char *with(const char *base, const char *extra)
{
    static char buf[4096];
    snprintf(buf, sizeof buf, "%s%s", base, extra);
    return buf;
}

static void test_good_scene(void **state)
{
    (void)state;
    struct scene sc;
    struct scene_error err;
    assert_int_equal(load_text(&sc, tower_ok, NULL, 0, &err), 0);
    assert_string_equal(sc.scene.name, "t1");
    assert_int_equal(sc.scene.kind, SCENE_TOWER);
    assert_double_equal(sc.scene.fps, 25, 0);
    assert_double_equal(sc.tank.side, 2.5, 0);
    assert_double_equal(sc.tank.pressure, 5e4, 0);
    assert_double_equal(sc.tank.density, 1000, 0); /* default */
    assert_double_equal(sc.tank.discharge_coefficient, 1, 0);
    /* area from the diameter: pi d^2 / 4, to round-off */
    assert_double_equal(sc.tank.orifice_area, M_PI * 0.0025 / 4, 1e-18);
    assert_true(isnan(sc.scene.duration)); /* auto */
    assert_double_equal(sc.scene.gravity[1], -9.81, 0);
    assert_int_equal(sc.render.width, 1280);
}

static void test_shipped_scenes_load(void **state)
{
    (void)state;
    const char *names[] = {"scenes/water_tower.scene", "scenes/water_tower_pressurised.scene",
                           "scenes/water_tower_real_orifice.scene"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        struct scene sc;
        struct scene_error err;
        if (scene_load(&sc, names[i], NULL, 0, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
    }
}

static void test_unknown_section_and_key(void **state)
{
    (void)state;
    expect_error(with(tower_ok, "[tnak]\nside = 1\n"), NULL, 0, "@:15: [tnak]: unknown section",
                 "expected one of");
    expect_error(with(tower_ok, "sid = 3\n"), NULL, 0, "@:15: tank.sid: unknown key",
                 "keys of [tank]: side");
    /* a key of the other kind */
    expect_error(with(tower_ok, "[fluid]\nviscosity = 1\n"), NULL, 0, "@:15: [fluid]",
                 "not used by kind = tower");
}

static void test_missing_keys(void **state)
{
    (void)state;
    expect_error("[scene]\nname = a\nkind = tower\n[tank]\nwater_height = 1\norifice_area = "
                 "1e-4\norifice_height = 1\n",
                 NULL, 0, "@:4: tank.side: missing", "m");
    expect_error("[scene]\nname = a\nkind = tower\n[tank]\nside = 1\nwater_height = "
                 "1\norifice_height = 1\n",
                 NULL, 0, "tank.orifice_diameter: missing", "orifice_area");
    expect_error("[scene]\nname = a\nkind = tower\n", NULL, 0, "[tank]: missing section", NULL);
    expect_error("[tank]\nside = 1\n", NULL, 0, "[scene]: missing section", NULL);
    expect_error("[scene]\nkind = tower\n", NULL, 0, "@:1: scene.name: missing", NULL);
}

static void test_bad_values(void **state)
{
    (void)state;
    expect_error(with(tower_ok, "density = abc\n"), NULL, 0,
                 "@:15: tank.density: expected a number > 0 (kg/m^3), got \"abc\"", NULL);
    expect_error(with(tower_ok, "density = 0\n"), NULL, 0, "tank.density: expected a number > 0",
                 "got \"0\"");
    expect_error(with(tower_ok, "density = -5\n"), NULL, 0, "got \"-5\"", NULL);
    expect_error(with(tower_ok, "discharge_coefficient = 1.2\n"), NULL, 0,
                 "tank.discharge_coefficient: expected a number > 0 and <= 1", NULL);
    expect_error(with(tower_ok, "density = 1e999\n"), NULL, 0, "tank.density", "1e999");
    /* a wide bound the listing leaves out is said once a value breaks it */
    expect_error(with(tower_ok, "density = 2e6\n"), NULL, 0,
                 "@:15: tank.density: expected a number > 0 and <= 1e+06 (kg/m^3), got \"2e6\"",
                 NULL);
    expect_error(with(tower_ok, "density = 12abc\n"), NULL, 0, "tank.density", NULL);
    /* strtod reads hexadecimal and "infinity"; a scene's numbers are decimal */
    expect_error(with(tower_ok, "density = 0x3e8\n"), NULL, 0, "tank.density", "got \"0x3e8\"");
    expect_error(with(tower_ok, "density = infinity\n"), NULL, 0, "tank.density", NULL);
    /* negative size: the first key after [tank] */
    char bad[2048];
    snprintf(bad, sizeof bad, "%s", tower_ok);
    char *p = strstr(bad, "side = 2.5");
    memcpy(p, "side = -25", 10);
    expect_error(bad, NULL, 0, "@:10: tank.side: expected a number > 0 (m), got \"-25\"", NULL);
    expect_error(with(tower_ok, "[scene]\n"), NULL, 0, "[scene]: section given twice", NULL);
    expect_error(with(tower_ok, "side = 3\n"), NULL, 0, "@:15: tank.side: given twice",
                 "line 10");
    expect_error("[scene]\nname = a b\nkind = tower\n", NULL, 0, "scene.name: expected a name",
                 NULL);
    expect_error("[scene]\nname = a\nkind = water\n", NULL, 0,
                 "scene.kind: expected one of tower | sph, got \"water\"", NULL);
    expect_error(with(tower_ok, "[scene]\n"), NULL, 0, "given twice", NULL);
}

static void test_orifice_rules(void **state)
{
    (void)state;
    /* both spellings in one file */
    expect_error(with(tower_ok, "orifice_area = 1e-3\n"), NULL, 0,
                 "give either orifice_diameter or orifice_area, not both", NULL);
    /* an orifice larger than the floor */
    char big[2048];
    snprintf(big, sizeof big, "%s", tower_ok);
    char *p = strstr(big, "orifice_diameter = 0.05");
    memcpy(p, "orifice_diameter = 3.00", 23);
    expect_error(big, NULL, 0, "tank.orifice_diameter: expected less than the tank side", NULL);
    const char *set_area[] = {"tank.orifice_area=7"};
    expect_error(tower_ok, set_area, 1, "tank.orifice_area: expected less than the tank floor",
                 NULL);
    /* a --set of one spelling replaces the other */
    const char *set_ok[] = {"tank.orifice_area=1e-3"};
    struct scene sc;
    struct scene_error err;
    assert_int_equal(load_text(&sc, tower_ok, set_ok, 1, &err), 0);
    assert_double_equal(sc.tank.orifice_area, 1e-3, 0);
    assert_true(isnan(sc.tank.orifice_diameter));
}

static void test_overrides(void **state)
{
    (void)state;
    struct scene sc;
    struct scene_error err;
    const char *sets[] = {"tank.side=3", "tank.density = 850", "render.width=640",
                          "scene.duration=100"};
    assert_int_equal(load_text(&sc, tower_ok, sets, 4, &err), 0);
    assert_double_equal(sc.tank.side, 3, 0);
    assert_double_equal(sc.tank.density, 850, 0);
    assert_int_equal(sc.render.width, 640);
    assert_double_equal(sc.scene.duration, 100, 0);
    const char *bad1[] = {"tank.sidee=3"};
    expect_error(tower_ok, bad1, 1, "--set tank.sidee=3", "unknown key");
    const char *bad2[] = {"tank.side=-1"};
    expect_error(tower_ok, bad2, 1, "--set tank.side=-1: tank.side: expected a number > 0",
                 NULL);
    const char *bad3[] = {"tankside3"};
    expect_error(tower_ok, bad3, 1, "expected SECTION.KEY=VALUE", NULL);
    const char *bad4[] = {"nope.side=3"};
    expect_error(tower_ok, bad4, 1, "[nope]: unknown section", NULL);
}

static void test_inih_pitfalls(void **state)
{
    (void)state;
    char longline[400];
    memset(longline, 'x', sizeof longline);
    memcpy(longline, "name = ", 7);
    longline[250] = '\n';
    longline[251] = '\0';
    char text[1024];
    snprintf(text, sizeof text, "[scene]\n%s", longline);
    expect_error(text, NULL, 0, "@:2: line is 250 bytes long", NULL);
    expect_error(with(tower_ok, "  pressure2 = 1\n"), NULL, 0, "@:15: indented line", NULL);
    expect_error(with(tower_ok, "just words\n"), NULL, 0, "@:15: expected \"key = value\"",
                 NULL);
    expect_error(with(tower_ok, "[tank\n"), NULL, 0, "@:15: expected \"[section]\"", NULL);
    /* an indented comment is fine */
    struct scene sc;
    struct scene_error err;
    assert_int_equal(load_text(&sc, with(tower_ok, "   # indented comment\n"), NULL, 0, &err), 0);
    /* a missing file */
    assert_int_equal(scene_load(&sc, "/nonexistent/x.scene", NULL, 0, &err), -1);
    assert_non_null(strstr(err.msg, "/nonexistent/x.scene: cannot open scene"));
}

static void test_resolved_round_trip(void **state)
{
    (void)state;
    const char *files[] = {"scenes/water_tower.scene", "scenes/water_tower_real_orifice.scene"};
    for (int f = 0; f < 2; f++) {
        struct scene a, b;
        struct scene_error err;
        const char *sets[] = {"tank.density=997.0470001", "render.background=0.1 0.2 0.3"};
        assert_int_equal(scene_load(&a, files[f], sets, 2, &err), 0);
        char out[256];
        snprintf(out, sizeof out, "/tmp/fluid-test-resolved-XXXXXX");
        int fd = mkstemp(out);
        FILE *fp = fdopen(fd, "w");
        scene_write_resolved(&a, fp);
        fclose(fp);
        if (scene_load(&b, out, NULL, 0, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        remove(out);
        /* every converted value is the same double */
        assert_memory_equal(&a.tank, &b.tank, sizeof a.tank);
        assert_memory_equal(&a.render, &b.render, sizeof a.render);
        assert_string_equal(a.scene.name, b.scene.name);
        assert_double_equal(a.scene.fps, b.scene.fps, 0);
        assert_memory_equal(a.scene.gravity, b.scene.gravity, sizeof a.scene.gravity);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good_scene),
        cmocka_unit_test(test_shipped_scenes_load),
        cmocka_unit_test(test_unknown_section_and_key),
        cmocka_unit_test(test_missing_keys),
        cmocka_unit_test(test_bad_values),
        cmocka_unit_test(test_orifice_rules),
        cmocka_unit_test(test_overrides),
        cmocka_unit_test(test_inih_pitfalls),
        cmocka_unit_test(test_resolved_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
