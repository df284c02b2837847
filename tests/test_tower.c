/*
 * test_tower.c - the water tower against closed forms and the seed's numbers.
 *
 * Tolerances: closed forms are compared to round-off (1e-12 relative: a
 * handful of flops on doubles); the GSL rk8pd drain is required to follow the
 * closed form to 1e-10 H in level and 1e-9 T in the emptying time (the issue's
 * bounds: h(t) is a quadratic in t, so a high-order stepper at tight
 * tolerance gets near round-off; measured here ~2e-15).
 */
#include "helpers.h"

#include <math.h>

#include "fluid/scene.h"
#include "fluid/tower.h"

static struct tower_model seed_model(void)
{
    struct tower_model m = {.S = 16, .s = 4e-4, .H = 4, .y0 = 3.4, .P = 0, .rho = 1000,
                            .g = 9.81, .cd = 1, .cv = 1};
    return m;
}

static void rel_close(double a, double b, double tol)
{
    if (!(fabs(a - b) <= tol * fabs(b))) {
        print_error("expected %.17g, got %.17g (rel err %.3g > %.3g)\n", b, a,
                    fabs(a - b) / fabs(b), tol);
        fail();
    }
}

static void test_seed_numbers(void **state)
{
    (void)state;
    struct tower_model m = seed_model();
    /* v0 = sqrt(2 g H) = sqrt(78.48) = 3 sqrt(218) / 5 (the seed's exact form). */
    rel_close(tower_jet_speed(&m, m.H), 3.0 * sqrt(218.0) / 5.0, 1e-14);
    rel_close(tower_jet_speed(&m, m.H), 8.8589, 1e-5);
    /* T = (S/s) sqrt(2H/g) = 40000 sqrt(8/9.81) = 36121.89 s (about ten hours). */
    rel_close(tower_t_empty(&m), 40000.0 * sqrt(8.0 / 9.81), 1e-12);
    assert_true(fabs(tower_t_empty(&m) - 36122) < 0.5);
    /* D0 = 2 sqrt(H y0) = 4 sqrt(y0) for H = 4. */
    for (double y0 = 0.5; y0 < 20; y0 *= 1.7) {
        m.y0 = y0;
        rel_close(tower_jet_range(&m, m.H), 4.0 * sqrt(y0), 1e-14);
        rel_close(tower_landing_time(&m), sqrt(2 * y0 / 9.81), 1e-14);
    }
    /* Q0 = s v0 */
    m = seed_model();
    rel_close(tower_flow(&m, m.H), 4e-4 * 3.0 * sqrt(218.0) / 5.0, 1e-14);
}

static void test_pressure_and_cd_hand_derived(void **state)
{
    (void)state;
    /* P = 1 bar, Cd = 0.62, Cv = 0.97, S = 16, s = 4e-4, H = 4:
     * P/rho + g H = 100 + 39.24 = 139.24, u0 = sqrt(278.48), u_end = sqrt(200),
     * T = S / (Cd s g) (u0 - u_end). */
    struct tower_model m = seed_model();
    m.P = 1e5;
    m.cd = 0.62;
    m.cv = 0.97;
    double u0 = sqrt(278.48), ue = sqrt(200.0);
    rel_close(tower_jet_speed(&m, 4), 0.97 * u0, 1e-14);
    rel_close(tower_flow(&m, 4), 0.62 * 4e-4 * u0, 1e-14);
    double T = 16.0 / (0.62 * 4e-4 * 9.81) * (u0 - ue);
    rel_close(tower_t_empty(&m), T, 1e-12);
    /* Halfway in time u is the mean of u0 and u_end: h = (u^2 - 2P/rho) / 2g. */
    double um = 0.5 * (u0 + ue);
    rel_close(tower_level_exact(&m, 0.5 * T), (um * um - 200.0) / (2 * 9.81), 1e-11);
    /* Empty: the jet still leaves at sqrt(2 P / rho). */
    rel_close(tower_jet_speed(&m, 0), 0.97 * ue, 1e-14);
    assert_true(tower_level_exact(&m, 1.01 * T) == 0.0);
}

static void test_limits_reproduce_seed(void **state)
{
    (void)state;
    /* Cd -> 1 and P -> 0: the general formula tends to S/(Cd s) sqrt(2H/g). */
    struct tower_model m = seed_model();
    double seed = 40000.0 * sqrt(8.0 / 9.81);
    m.cd = 1 - 1e-9;
    m.P = 1e-9;
    rel_close(tower_t_empty(&m), seed, 1e-6);
    m.cd = 1 - 1e-12;
    m.P = 1e-15;
    rel_close(tower_t_empty(&m), seed, 1e-9);
}

/* Solve at n uniform samples up to the closed-form T; return max |h - h_exact|
 * and the relative emptying-time error. */
static void drain_errors(const struct tower_model *m, double rtol, double atol, int n,
                         double *hmax, double *terr, double *vbal)
{
    double T = tower_t_empty(m);
    double *times = malloc((size_t)n * sizeof *times);
    for (int i = 0; i < n; i++)
        times[i] = T * i / (n - 1.0);
    struct tower_solution sol;
    assert_int_equal(tower_solve(m, times, n, rtol, atol, &sol), TOWER_OK);
    *hmax = 0;
    *vbal = 0;
    double vq = 0; /* the quadrature of the closed-form flow: independent of the ODE */
    for (int i = 0; i < n; i++) {
        *hmax = fmax(*hmax, fabs(sol.h[i] - tower_level_exact(m, times[i])));
        double dv = 0;
        if (i > 0)
            assert_int_equal(tower_volume_out_exact(m, times[i - 1], times[i], &dv), 0);
        vq += dv;
        *vbal = fmax(*vbal, fabs(sol.volume_out[i] - vq) / (m->S * m->H));
    }
    *terr = fabs(sol.t_empty - T) / T;
    tower_solution_free(&sol);
    free(times);
}

static void test_ode_matches_closed_form(void **state)
{
    (void)state;
    struct tower_model cases[3] = {seed_model(), seed_model(), seed_model()};
    cases[1].P = 1e5;
    cases[2].cd = 0.62;
    cases[2].P = 2.5e4;
    cases[2].S = 2.25;
    cases[2].H = 1.3;
    for (int c = 0; c < 3; c++) {
        double hmax, terr, vbal;
        drain_errors(&cases[c], 1e-13, 1e-15, 2001, &hmax, &terr, &vbal);
        if (!(hmax <= 1e-10 * cases[c].H) || !(terr <= 1e-9) || !(vbal <= 1e-8)) {
            print_error("case %d: max |h - h_exact| = %.3g m, t_empty rel err %.3g, volume "
                        "balance %.3g\n",
                        c, hmax, terr, vbal);
            fail();
        }
    }
}

static void test_error_follows_tolerance(void **state)
{
    (void)state;
    /* Loosening the tolerance must make the error grow and tightening it must
     * make it shrink: the solver really integrates.  With P > 0 the solution
     * h(t) is a smooth quadratic that rk8pd reproduces to round-off at any
     * tolerance, so the case that exercises the control is P = 0, where
     * dh/dt ~ sqrt(h) is singular at the empty instant; 3 samples leave the
     * step sizes to the controller. */
    struct tower_model m = seed_model();
    double e[3], hmax, vbal;
    const double tol[3] = {1e-3, 1e-7, 1e-11};
    for (int i = 0; i < 3; i++)
        drain_errors(&m, tol[i], tol[i] * 1e-2, 3, &hmax, &e[i], &vbal);
    print_message("    t_empty relative error at rtol 1e-3, 1e-7, 1e-11: %.3g %.3g %.3g\n", e[0],
                  e[1], e[2]);
    assert_true(e[0] > 10 * e[1]);
    assert_true(e[1] > 10 * e[2]);
    assert_true(e[0] > 1e-8); /* a loose tolerance shows */
    /* and the level error at 2001 samples shrinks from rtol 1e-9 to 1e-13 */
    double h9, h13, t9, t13;
    drain_errors(&m, 1e-9, 1e-11, 2001, &h9, &t9, &vbal);
    drain_errors(&m, 1e-13, 1e-15, 2001, &h13, &t13, &vbal);
    print_message("    max level error at rtol 1e-9, 1e-13: %.3g %.3g m\n", h9, h13);
    assert_true(h9 > h13);
}

static void test_only_t_empty(void **state)
{
    (void)state;
    struct tower_model m = seed_model();
    struct tower_solution sol;
    assert_int_equal(tower_solve(&m, NULL, 0, 1e-13, 1e-15, &sol), TOWER_OK);
    rel_close(sol.t_empty, tower_t_empty(&m), 1e-9);
    assert_true(sol.steps > 10);
    tower_solution_free(&sol);
}

static void test_from_scene(void **state)
{
    (void)state;
    struct scene sc;
    struct scene_error err;
    assert_int_equal(scene_load(&sc, "scenes/water_tower.scene", NULL, 0, &err), 0);
    struct tower_model m;
    tower_model_from_scene(&m, &sc.tank, 9.81);
    rel_close(m.S, 16, 1e-15);
    rel_close(m.s, 4e-4, 1e-15);
    rel_close(tower_t_empty(&m), 36121.89, 1e-6);
    assert_int_equal(scene_load(&sc, "scenes/water_tower_real_orifice.scene", NULL, 0, &err), 0);
    tower_model_from_scene(&m, &sc.tank, 9.81);
    rel_close(m.s, M_PI * 0.25 * 0.022568 * 0.022568, 1e-15);
    rel_close(tower_t_empty(&m), 16 / (0.62 * m.s) * sqrt(8 / 9.81), 1e-12);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_seed_numbers),
        cmocka_unit_test(test_pressure_and_cd_hand_derived),
        cmocka_unit_test(test_limits_reproduce_seed),
        cmocka_unit_test(test_ode_matches_closed_form),
        cmocka_unit_test(test_error_follows_tolerance),
        cmocka_unit_test(test_only_t_empty),
        cmocka_unit_test(test_from_scene),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
