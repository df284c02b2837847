/*
 * test_surface.c - surface tension (sph_surface.c) and ball-shaped blocks:
 * the pressure in a disc against Laplace's sigma / R, a square that pulls
 * itself round, a drop that rings at Rayleigh's period, the fill of a
 * [block] shape = ball, a wetting wall against a non-wetting one.
 */
#include <math.h>

#include "sph_helpers.h"

#include "fluid/verify.h"

static int run(const char *scene, const char *const *sets, int nsets, struct verify_row *rows)
{
    char err[768];
    int n = verify_scene(scene, sets, nsets, rows, VERIFY_MAX_ROWS, err, sizeof err);
    if (n < 0)
        print_error("%s\n", err);
    assert_int_equal(n, 3);
    for (int i = 0; i < n; i++)
        print_message("    %s = %.5g (analytic %.5g, error %.3g) %s\n", rows[i].quantity,
                      rows[i].measured, rows[i].analytic, rows[i].error,
                      rows[i].pass ? "pass" : "FAIL");
    return n;
}

/* A disc of R = 10 mm, 20 particles across, 0.3 s: the inward traction of
 * the surface force per area within 15% of sigma / R (the issue's
 * tolerance; measured 1.8%, 6.3% before the curvature left out the band's
 * wrong-facing normals) and the Laplace pressure, the mean SPH pressure
 * within R / 2, within 15% of sigma / R (measured 1.1%, 6.7% before; 1.1%
 * and 10.4% at twice sigma).  (With the normals and the curvature smoothed, as
 * to stop 22: 1.2% and 1.0%, but the force did work, see
 * test_drop_oscillates.  Before the curvature was taken as a surface
 * divergence over the band and the delta function normalised by its
 * integral, the same disc measured 12-20 times, then 0.56 times.) */
static void test_disc_surface_force(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    const char *sets[] = {"fluid.particle_spacing=0.001", "fluid.kernel_radius=0.003",
                          "scene.duration=0.3"};
    run("scenes/verification/drop_2d.scene", sets, 3, r);
    assert_true(r[0].pass);
    assert_true(r[1].pass);
    /* sigma means N/m: twice the tension, twice the force */
    const char *sets2[] = {"fluid.particle_spacing=0.001", "fluid.kernel_radius=0.003",
                           "scene.duration=0.3", "fluid.surface_tension=0.1456"};
    struct verify_row r2[VERIFY_MAX_ROWS];
    run("scenes/verification/drop_2d.scene", sets2, 4, r2);
    assert_true(r2[0].pass);
    assert_true(r2[1].pass);
    assert_double_equal(r2[0].analytic, 2 * r[0].analytic, 1e-12);
}

/* A square, 20 particles across (the 20+), 1 s (eight capillary
 * times): round, the largest surface radius within 10% of the smallest
 * (measured 6.2%), its surface force per area and its pressure within 15%
 * of sigma / R (measured 6.3% and 8.0%).  Before the curvature left out the
 * band's wrong-facing normals (sph_surface.c) the same square read 28% and
 * 30% low, and this test failed.  The filter does not make every size
 * pass: at 22 across (0.9 mm) the pressure reads 24% high at 0.5 s and 15%
 * at 1 s (4.3% and 0.7% before), its force 4.7% and 4.1% low (21% and 12%
 * before).  At 14 across it stays lumpy (16%): the unsmoothed curvature
 * needs the resolution. */
static void test_square_becomes_round(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    const char *sets[] = {"fluid.particle_spacing=0.001", "fluid.kernel_radius=0.003",
                          "scene.duration=1.0"};
    run("scenes/verification/square_drop_2d.scene", sets, 3, r);
    assert_true(r[2].pass);
    assert_true(r[0].pass);
    assert_true(r[1].pass);
    /* and without surface tension it stays a square: the corners are at
     * sqrt(2) times the edges' middles */
    const char *sets0[] = {"fluid.particle_spacing=0.0009", "fluid.kernel_radius=0.0027",
                           "scene.duration=0.05", "fluid.surface_tension=1e-9"};
    run("scenes/verification/square_drop_2d.scene", sets0, 4, r);
    assert_true(r[2].measured > 0.3);
}

/* The oscillating drop (drop_oscillation) at 20 particles across (1 mm,
 * the shipped case has 24): the n = 2 mode rings at Rayleigh's period
 * within the row's 10% (measured 3.9%; 4.8% before the curvature left out
 * the band's wrong-facing normals) and decays: its effective viscosity is
 * positive and within a factor 2 of the set one (measured 1.23 times; 1.4
 * before; 1.42 at 24 across, 0.95 before).  With the normals and the curvature
 * smoothed over the band, as to stop 22, the mode rang 37% slow and grew
 * (a negative viscosity): the surface force did work of its own. */
static void test_drop_oscillates(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    char err[768];
    const char *sets[] = {"fluid.particle_spacing=0.001", "fluid.kernel_radius=0.003"};
    int n = verify_scene("scenes/verification/oscillating_drop_2d.scene", sets, 2, r,
                         VERIFY_MAX_ROWS, err, sizeof err);
    if (n < 0)
        print_error("%s\n", err);
    assert_int_equal(n, 2);
    for (int i = 0; i < n; i++)
        print_message("    %s = %.5g (analytic %.5g, error %.3g) %s\n", r[i].quantity,
                      r[i].measured, r[i].analytic, r[i].error, r[i].pass ? "pass" : "FAIL");
    assert_true(r[0].pass);
    assert_true(r[1].measured > 0.5 * r[1].analytic && r[1].measured < 2 * r[1].analytic);
}

/* [block] shape = ball: the lattice points inside the disc (ball), about
 * pi R^2 / s^2 (4/3 pi R^3 / s^3) of them, and none outside; its
 * strain_rate = S is the n = 2 mode's straining flow about the centre,
 * S (x, -y) in 2D and S (x, -y/2, -z/2) in 3D (divergence-free). */
static void test_ball_block(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        char text[1024];
        snprintf(text, sizeof text,
                 "[scene]\nname = ball\nkind = sph\ndim = %d\nduration = 1\ngravity = %s\n"
                 "[fluid]\nparticle_spacing = 0.01\n"
                 "[domain]\nmin = %s\nmax = %s\n"
                 "[block]\nshape = ball\ncenter = %s\nradius = 0.1\nstrain_rate = 2\n",
                 dim, dim == 3 ? "0 0 0" : "0 0", dim == 3 ? "-1 -1 -1" : "-1 -1",
                 dim == 3 ? "1 1 1" : "1 1", dim == 3 ? "0.2 0.3 0.1" : "0.2 0.3");
        struct scene sc;
        struct sph *s = scene_sim(text, &sc);
        double expect = dim == 3 ? 4.0 / 3.0 * M_PI * 1e3 : M_PI * 1e2;
        print_message("    %dD ball: %d particles (volume / s^d = %.1f)\n", dim, s->P.n, expect);
        assert_double_equal(s->P.n, expect, 0.05 * expect);
        for (int i = 0; i < s->P.n; i++) {
            double dx = s->P.x[i] - 0.2, dy = s->P.y[i] - 0.3, dz = dim == 3 ? s->P.z[i] - 0.1 : 0;
            assert_true(dx * dx + dy * dy + dz * dz < 0.01);
            double f = dim == 3 ? 0.5 : 1.0;
            assert_double_equal(s->P.vx[i], 2 * dx, 1e-12);
            assert_double_equal(s->P.vy[i], -2 * f * dy, 1e-12);
            assert_double_equal(s->P.vz[i], -2 * f * dz, 1e-12);
        }
        sph_destroy(s);
    }
}

/* The width of the liquid's contact with the plate y = 0 (particles within
 * 1.5 spacings of it), 0 when it has left the plate. */
static double contact_width(const struct sph *s)
{
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int i = 0; i < s->P.n; i++)
        if (s->P.y[i] < 1.5 * s->prm.spacing)
            lo = fmin(lo, s->P.x[i]), hi = fmax(hi, s->P.x[i]);
    return hi >= lo ? hi - lo + s->prm.spacing : 0.0;
}

/* Adhesion 1 against 0 (sessile_drop_2d as shipped, 0.5 mm, for 0.5 s):
 * the wetting wall spreads the 8 mm square to more than 1.5 times its
 * width; the non-wetting one lets it round up and leave (measured: 19.0 mm
 * against 0, 18.9 before stop 26's walls' contact; with the normals
 * smoothed, to stop 22: 29 mm at 1 mm and 0.3 s). */
static void test_adhesion_spreads(void **state)
{
    (void)state;
    double width[2];
    for (int a = 0; a < 2; a++) {
        char path[] = "scenes/sessile_drop_2d.scene";
        const char *sets[] = {a ? "collider.adhesion=1" : "collider.adhesion=0"};
        struct scene sc;
        struct scene_error se;
        assert_int_equal(scene_load(&sc, path, sets, 1, &se), 0);
        char err[512];
        struct sph *s = sph_create_from_scene(&sc, err, sizeof err, NULL);
        assert_non_null(s);
        assert_int_equal(sph_advance(s, 0.5, err, sizeof err), 0);
        width[a] = contact_width(s);
        sph_destroy(s);
    }
    print_message("    contact width: adhesion 0 %.1f mm, adhesion 1 %.1f mm\n", 1e3 * width[0],
                  1e3 * width[1]);
    assert_true(width[1] > 0.012);
    assert_true(width[0] < 0.5 * width[1]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_disc_surface_force),
        cmocka_unit_test(test_square_becomes_round),
        cmocka_unit_test(test_drop_oscillates),
        cmocka_unit_test(test_ball_block),
        cmocka_unit_test(test_adhesion_spreads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
