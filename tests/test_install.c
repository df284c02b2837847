/*
 * test_install.c - `make install` into a temporary DESTDIR, the installed
 * binary run by scene name from an unrelated folder, its manual page, and
 * `make uninstall` removing every installed file.
 */
#include "helpers.h"

#include <libgen.h>

/* Run a shell command; its exit status. */
static int sh(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int sh(const char *fmt, ...)
{
    char cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    assert_true(n > 0 && (size_t)n < sizeof cmd);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

/* The number of regular files under dir. */
static int count_files(const char *dir)
{
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "find '%s' -type f | wc -l", dir);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    int n = -1;
    assert_int_equal(fscanf(p, "%d", &n), 1);
    pclose(p);
    return n;
}

static void test_install_run_uninstall(void **state)
{
    (void)state;
    const char *bin = getenv("FLUID_BIN");
    char build[512];
    snprintf(build, sizeof build, "%s", bin ? bin : "build/fluid");
    char *bdir = dirname(build);
    char dest[128], work[128];
    temp_dir(dest, sizeof dest);
    temp_dir(work, sizeof work);

    /* Install with the binary this test run is testing. */
    assert_int_equal(sh("make -s --no-print-directory install DESTDIR='%s' PREFIX=/usr BUILD='%s'"
                        " >/dev/null",
                        dest, bdir),
                     0);
    char fluid[300];
    snprintf(fluid, sizeof fluid, "%s/usr/bin/fluid", dest);
    assert_true(path_exists(fluid));
    int installed = count_files(dest);
    assert_true(installed > 20); /* binary, man page, README, scenes, studies */

    /* From an unrelated folder, by name, with no hint where the data is. */
    assert_int_equal(sh("cd '%s' && env -u FLUID_DATADIR '%s' run water_tower --no-video --quiet",
                        work, fluid),
                     0);
    char path[400];
    snprintf(path, sizeof path, "%s/out/water_tower/summary.json", work);
    char *json = read_all(path);
    assert_non_null(json);
    assert_non_null(strstr(json, "\"status\":\t\"ok\""));
    char want[300];
    snprintf(want, sizeof want, "%s/usr/share/fluid/scenes/water_tower.scene", dest);
    assert_non_null(strstr(json, want)); /* the installed scene was used */
    assert_non_null(strstr(json, "\"orifice_area\":\t0.0004,")); /* shortest numbers */
    free(json);
    snprintf(path, sizeof path, "%s/out/water_tower/timeseries.csv", work);
    assert_true(path_exists(path));
    assert_int_equal(count_files(dest), installed); /* nothing written into the install */

    /* A scene in the working folder wins over the shipped one. */
    assert_int_equal(sh("cd '%s' && sed 's/^name = .*/name = mine/' '%s' > water_tower.scene && "
                        "env -u FLUID_DATADIR '%s' check water_tower | grep -q '^water_tower.scene: ok'",
                        work, want, fluid),
                     0);
    /* The listing, a study by name, and FLUID_DATADIR. */
    assert_int_equal(sh("cd / && env -u FLUID_DATADIR '%s' scenes | grep -q '^  sph_water_tower_3d '",
                        fluid),
                     0);
    assert_int_equal(sh("cd / && env -u FLUID_DATADIR '%s' scenes | grep -q '^  viscosity '", fluid),
                     0);
    assert_int_equal(sh("cd / && FLUID_DATADIR=/nonexistent '%s' check dam_break_2d 2>/dev/null",
                        fluid),
                     2);
    assert_int_equal(sh("cd / && FLUID_DATADIR='%s/usr/share/fluid' '%s' check hydrostatic_2d "
                        ">/dev/null",
                        dest, fluid),
                     0);

    /* The manual page renders without warnings and carries the key table. */
    char man[300];
    snprintf(man, sizeof man, "%s/usr/share/man/man1/fluid.1", dest);
    assert_int_equal(sh("MANWIDTH=80 man --warnings -l '%s' 2>'%s/man.err' | "
                        "grep -q 'particle_spacing'",
                        man, work),
                     0);
    snprintf(path, sizeof path, "%s/man.err", work);
    char *warn = read_all(path);
    assert_non_null(warn);
    if (warn[0])
        print_error("man warnings: %s\n", warn);
    assert_string_equal(warn, "");
    free(warn);
    assert_int_equal(sh("MANWIDTH=80 man -l '%s' | grep -q '^SCENE KEYS'", man), 0);

    /* Uninstall removes every file it installed. */
    assert_int_equal(sh("make -s --no-print-directory uninstall DESTDIR='%s' PREFIX=/usr "
                        "BUILD='%s' >/dev/null",
                        dest, bdir),
                     0);
    assert_int_equal(count_files(dest), 0);
    snprintf(path, sizeof path, "%s/usr/share/fluid", dest);
    assert_false(path_exists(path));
    sh("rm -rf '%s' '%s'", dest, work);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_install_run_uninstall),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
