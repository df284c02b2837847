/*
 * test_verify.c - the verification cases at small sizes (the full sizes are
 * `make verify`): each test runs a shipped scene of scenes/verification/
 * through the same code as `fluid verify` and asserts the rows that the
 * README states as met, at the README's tolerances.
 */
#include "helpers.h"

#include "fluid/verify.h"

static int run(const char *scene, const char *const *sets, int nsets, struct verify_row *rows)
{
    char err[768];
    int n = verify_scene(scene, sets, nsets, rows, VERIFY_MAX_ROWS, err, sizeof err);
    if (n < 0)
        print_error("%s\n", err);
    assert_true(n > 0);
    for (int i = 0; i < n; i++)
        print_message("    %s: %s = %.5g (analytic %.5g, error %.3g, tolerance %.3g) %s\n",
                      rows[i].name, rows[i].quantity, rows[i].measured, rows[i].analytic,
                      rows[i].error, rows[i].tolerance, rows[i].pass ? "pass" : "FAIL");
    return n;
}

/* Poiseuille at nu = 0.1 m^2/s, 40 particles across (the shipped size: it
 * takes 0.2 simulated seconds): the centre-line speed within 3% of
 * g H^2 / (8 nu).  Periodic x, no-slip plates, viscosity only. */
static void test_poiseuille(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    run("scenes/verification/poiseuille_2d_nu01.scene", NULL, 0, r);
    assert_true(r[0].pass);
    assert_double_equal(r[0].measured, r[0].analytic, 0.03 * r[0].analytic);
}

/* The 2D tank at spacing 0.02 (20 x 20 particles), both solvers.  The
 * pressure is fitted two kernel radii off the walls, the floor and the
 * surface, over 100 samples of the last 20% (verify.c).
 * - dfsph: bottom pressure within 1% of rho0 g H (issue 10's target for
 *   the incompressible solver; measured 0.70%), corners
 *   within 2%, no pair closer than a quarter spacing; the slope misses its
 *   1% target (measured 1.79% here, 1.56% at full size: the cubic kernel's
 *   gradient on a disordered set of ~12 neighbours, 1.5% weak), asserted
 *   within 3% so that a regression shows.  The mean compression of the
 *   summed density within the solve's target, 0.1% (measured 0.0994% here,
 *   0.0999% at full size; 0.101% and 0.1002% when the solve stopped on the
 *   density it predicts, without the gap the next step sums on top of it:
 *   SPH_DFSPH_GAP_STEPS).
 * - mueller (weakly compressible, c = 10 m/s): corners within 2%, no close
 *   pairs; its interior pressure is high (measured: slope 4.4% over rho g,
 *   bottom 2.6%; 6.0% and 4.4% at full size), asserted within 8% and 5%.
 *   Its mean compression is the equation of state's, rho0 g (H - y) / k
 *   averaged over the column: g H / (2 c^2) = 1.96% (measured 1.955% here,
 *   2.03% at full size), asserted within 5% (the rows within a kernel
 *   radius of the surface, 3 of 20, miss part of their neighbours). */
static void test_hydrostatic_2d(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    const char *sets[] = {"fluid.particle_spacing=0.02", "fluid.kernel_radius=0.04"};
    assert_int_equal(run("scenes/verification/hydrostatic_2d_dfsph.scene", sets, 2, r), 5);
    assert_true(r[1].pass); /* bottom pressure */
    assert_true(r[2].pass); /* corners */
    assert_true(r[3].pass); /* min pair distance */
    assert_true(r[0].error <= 0.03);
    assert_true(r[4].measured > 0 && r[4].pass); /* mean compression */
    const char *setm[] = {"fluid.particle_spacing=0.02", "fluid.kernel_radius=0.06"};
    assert_int_equal(run("scenes/verification/hydrostatic_2d.scene", setm, 2, r), 5);
    assert_true(r[2].pass);
    assert_true(r[3].pass);
    assert_true(r[0].error <= 0.08);
    assert_true(r[1].error <= 0.05);
    const double c2 = 100, eos = 9.81 * 0.4 / (2 * c2); /* the scene's k = c^2 and H */
    assert_double_equal(r[4].measured, eos, 0.05 * eos);
    assert_false(r[4].pass); /* a weakly compressible column is not incompressible */
}

/* The 3D tank at spacing 0.04 (10^3 particles), 2 s: every bottom vertex,
 * bottom edge and vertical edge within 2% of the hydrostatic density, and
 * no coincident particles. */
static void test_hydrostatic_3d_corners(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    const char *sets[] = {"fluid.particle_spacing=0.04", "fluid.kernel_radius=0.08",
                          "scene.duration=2"};
    assert_int_equal(run("scenes/verification/hydrostatic_3d.scene", sets, 3, r), 5);
    assert_true(r[2].pass);
    assert_true(r[3].pass);
}

/* The same 3D tank with the divergence-free solver: its mean compression,
 * summed at the moved positions, within fluid.max_density_error (1e-3).
 * The solve stops on the compression it predicts linearly; the summed one
 * is larger by the step's second-order error (SPH_DFSPH_GAP_STEPS), which
 * the solve now measures and stops below.  Measured here: 0.094%; 0.116%
 * when the solve stopped at the tolerance itself (0.107% on make verify's
 * 0.4 m tank, 0.0996% now). */
static void test_hydrostatic_3d_compression(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    const char *sets[] = {"fluid.particle_spacing=0.04", "fluid.kernel_radius=0.08",
                          "scene.duration=2", "fluid.solver=dfsph",
                          "fluid.artificial_viscosity=0"};
    assert_int_equal(run("scenes/verification/hydrostatic_3d.scene", sets, 5, r), 5);
    assert_true(r[4].pass);
    assert_true(r[4].measured > 0.5e-3); /* the solve stops near its target, not far below */
}

/* The implicit walls, kept for comparison, are measurably wrong in corners:
 * the verification must see it (else it could not see a regression). */
static void test_implicit_corners_detected(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    const char *sets[] = {"fluid.particle_spacing=0.02", "fluid.kernel_radius=0.06",
                          "fluid.boundary=implicit"};
    run("scenes/verification/hydrostatic_2d.scene", sets, 3, r);
    assert_false(r[2].pass && r[3].pass);
}

/* The standing wave at 2 cm (40 x 12 particles, half the shipped
 * resolution), 3 s (two and a half periods): the first sloshing mode's
 * period within 10% of linear theory, and a decay that is the numerics',
 * not water's: the effective viscosity it implies is thousands of times
 * water's (measured 0.0154 m^2/s here, 6.1e-3 at 1 cm, against 1e-6; the
 * README reports it beside the studies).  10%, not make verify's 3%: this
 * coarse column's period is long and scattered.  Seven runs that differ
 * only by round-off (max_density_error 0.98-1.02e-3, viscosity 0.9-1.1e-3)
 * read it 0.3-7.2% long here (2.77% as shipped; a reordered sum in the
 * pressure solve moved it to 5.7%), 0.1-3.7% at 2 cm over 5 s, against
 * 0.5-1.5% for make verify's 1 cm over 5 s.  A dispersion relation without
 * its tanh(k H) would be 16% off; a cut surface that did not slosh would
 * have no zero crossings and fail the period. */
static void test_standing_wave(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    const char *sets[] = {"scene.duration=3", "fluid.particle_spacing=0.02",
                          "fluid.kernel_radius=0.04"};
    assert_int_equal(run("scenes/verification/standing_wave_2d.scene", sets, 3, r), 2);
    assert_true(r[0].error <= 0.10);
    assert_true(r[1].measured > 1e-3 && r[1].measured < 0.05);
}

/* The swing analyser on a known signal: A e^(-gamma t) sin(omega t) sampled
 * 100 times a period, preceded by noise around 0 of 1% of A (as a drop
 * that starts round): the period to 0.1% (the crossings are interpolated
 * linearly: an error of order (omega dt)^2 / 24, 2e-4 here) and gamma to 1%
 * (the extremes are samples, not the curve's maxima: a time error of half a
 * sample); the noise's own sign changes are not crossings.  Without the
 * hysteresis the 20 noise samples give 19 crossings more. */
static void test_swings(void **state)
{
    (void)state;
    enum { N = 1011 };
    const double omega = 2 * M_PI / 0.3, gamma = 0.5, dt = 0.003, t0 = 20 * dt;
    double t[N], d[N];
    for (int k = 0; k < N; k++) {
        t[k] = k * dt;
        d[k] = t[k] < t0 ? 0.01 * (k % 2 ? 1 : -1)
                         : exp(-gamma * (t[k] - t0)) * sin(omega * (t[k] - t0));
    }
    struct verify_swings w = verify_swings(t, d, N);
    print_message("    %d crossings, period %.6f (0.3), %d extremes, gamma %.4f (0.5)\n",
                  w.crossings, w.period, w.extremes, w.gamma);
    assert_int_equal(w.crossings, 19); /* at 0.15 s, 0.30 s, ... 2.85 s after t0 */
    assert_double_equal(w.period, 0.3, 0.3e-3);
    assert_double_equal(w.gamma, gamma, 0.01 * gamma);
    /* too short: no period */
    struct verify_swings few = verify_swings(t, d, 60);
    assert_true(isnan(few.period));
}

/* The contact angle as shipped (0.5 mm) for 0.5 s: the non-wetting plate
 * lets the square leave (180 degrees, Young's answer for adhesion 0, a
 * passing row); the wetting one holds a cap below 90 degrees (measured 44.9
 * at 0.5 s, 37 at 1 s; 44.5 and 48 before the walls' contact of stop 26;
 * Young says 0, the row fails, as the README states). */
static void test_contact_angle(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    const char *sets[] = {"scene.duration=0.5"};
    assert_int_equal(run("scenes/verification/contact_angle_nonwetting_2d.scene", sets, 1, r), 1);
    assert_true(r[0].pass);
    assert_double_equal(r[0].measured, 180.0, 1e-9);
    assert_int_equal(run("scenes/verification/contact_angle_wetting_2d.scene", sets, 1, r), 1);
    assert_true(r[0].measured > 0 && r[0].measured < 90);
    assert_double_equal(r[0].analytic, 0.0, 1e-9);
}

/* The angle is read from the cap's particles, so a drop that is still on
 * the plate but has lost some of them has none: the wetting cap spreads to
 * about 25 mm, and in a domain 12 mm wide it runs off both ends (measured
 * over 0.8 s: 127 of its 256 particles by 0.66 s, the first reading).  The case fails with the reason instead
 * of reading an angle from what is left (before: Mueller's wetting drop
 * read 44 degrees from 7 of its 256 particles in make verify). */
static void test_contact_angle_lost_liquid(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    char err[768];
    const char *sets[] = {"scene.duration=0.8", "domain.min=-0.006 -0.005",
                          "domain.max=0.006 0.02"};
    int n = verify_scene("scenes/verification/contact_angle_wetting_2d.scene", sets, 3, r,
                         VERIFY_MAX_ROWS, err, sizeof err);
    assert_int_equal(n, -1);
    assert_non_null(strstr(err, "the drop shed"));
    assert_non_null(strstr(err, "no contact angle to measure"));
}

/* Taylor-Green at Re = 100 with dfsph at 50 x 50 (the shipped scene has
 * 200 x 200) over its first 0.3 s, while the particles still sit near
 * their lattice: with
 * fluid.free_surface = false the two-sided solve (conjugate gradients)
 * leaves the kinetic energy decaying at the set viscosity, measured 1.0005
 * times it; asserted within 5%, half the row's tolerance.  The one-sided
 * solve of a free-surface fluid cannot hold the vortex's low-pressure
 * centres together (no pressure below zero): measured 3.8 times the set
 * viscosity, asserted above 2.  (Over the whole 1 s both lose more as the
 * particles disorder at this size: 1.61 and 4.34; at the shipped 200 x 200
 * the two-sided solve gives 1.05, the row the README reports.) */
/* Huppert's front by its fit: eta_N from its integral is the paper's 1.411;
 * a current that follows x_N = eta_N (g A^3 (t - 0.3) / (3 nu))^(1/5) (a
 * virtual origin at 0.3 s) gives back nu and the origin; a noisy one (1% on
 * x) within 5% on nu (5 x 1%); too few points give NAN. */
static void test_huppert_fit(void **state)
{
    (void)state;
    assert_double_equal(verify_huppert_eta(), 1.411, 5e-4);
    enum { N = 81 };
    const double A = 5e-3, g = 9.81, nu = 0.01, eta = verify_huppert_eta();
    double t[N], x[N], xn[N];
    for (int k = 0; k < N; k++) {
        t[k] = 0.1 * k;
        x[k] = t[k] > 0.3 ? eta * pow(g * A * A * A * (t[k] - 0.3) / (3 * nu), 0.2) : 0.05;
        xn[k] = x[k] * (1 + 0.01 * (k % 2 ? 1 : -1));
    }
    double t0;
    assert_double_equal(verify_current_viscosity(t, x, N, A, g, 1.0, &t0), nu, 1e-9 * nu);
    assert_double_equal(t0, 0.3, 1e-9);
    assert_double_equal(verify_current_viscosity(t, xn, N, A, g, 1.0, NULL), nu, 0.05 * nu);
    assert_true(isnan(verify_current_viscosity(t, x, 2, A, g, 0.0, NULL)));
}

/* The viscous gravity current at 5 mm (10 particles across the column's
 * width, a kernel of 3 spacings as the shipped case), 4 s: measured 3.9%
 * short of Huppert's front and an effective viscosity 6.9% high, from a
 * current still approaching the similarity solution (the shipped case, 2.5
 * mm and 8 s: 0.26%).  Asserted with a margin of two on each: 8% and 15%.
 * With a free-slip floor (friction 0) the same column reaches the far
 * wall, 0.6 m, 2.4 times Huppert's 0.246 m, within the 4 s; a kernel of 2
 * spacings reads 8.4% and 42% (README, "Known limits"). */
static void test_gravity_current(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    const char *sets[] = {"scene.duration=4", "fluid.particle_spacing=0.005",
                          "fluid.kernel_radius=0.015"};
    assert_int_equal(run("scenes/verification/gravity_current_2d.scene", sets, 3, r), 2);
    assert_double_equal(r[0].measured, r[0].analytic, 0.15 * r[0].analytic);
    assert_double_equal(r[1].measured, r[1].analytic, 0.08 * r[1].analytic);
    /* a refused scene: free slip is not the case's floor */
    char err[768];
    const char *slip[] = {"collider.friction=0"};
    assert_int_equal(verify_scene("scenes/verification/gravity_current_2d.scene", slip, 1, r,
                                  VERIFY_MAX_ROWS, err, sizeof err),
                     -2);
    assert_non_null(strstr(err, "friction = 1"));
}

static void test_taylor_green_closed(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    const char *sets[] = {"scene.duration=0.3", "fluid.solver=dfsph",
                          "fluid.particle_spacing=0.02", "fluid.kernel_radius=0.06"};
    assert_int_equal(run("scenes/verification/taylor_green_2d.scene", sets, 4, r), 1);
    assert_double_equal(r[0].measured, 1.0, 0.05);
    const char *open_[] = {"scene.duration=0.3", "fluid.solver=dfsph",
                           "fluid.particle_spacing=0.02", "fluid.kernel_radius=0.06",
                           "fluid.free_surface=true"};
    assert_int_equal(run("scenes/verification/taylor_green_2d.scene", open_, 5, r), 1);
    assert_true(r[0].measured > 2.0);
}

/* A scene without a case is refused with the file named. */
static void test_not_a_case(void **state)
{
    (void)state;
    struct verify_row r[VERIFY_MAX_ROWS];
    char err[768];
    int n = verify_scene("scenes/sloshing_2d.scene", NULL, 0, r, VERIFY_MAX_ROWS, err,
                         sizeof err);
    assert_int_equal(n, -2);
    assert_non_null(strstr(err, "sloshing_2d.scene"));
    assert_non_null(strstr(err, "[verify] case"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_poiseuille),
        cmocka_unit_test(test_hydrostatic_2d),
        cmocka_unit_test(test_hydrostatic_3d_corners),
        cmocka_unit_test(test_hydrostatic_3d_compression),
        cmocka_unit_test(test_implicit_corners_detected),
        cmocka_unit_test(test_standing_wave),
        cmocka_unit_test(test_swings),
        cmocka_unit_test(test_contact_angle),
        cmocka_unit_test(test_contact_angle_lost_liquid),
        cmocka_unit_test(test_huppert_fit),
        cmocka_unit_test(test_gravity_current),
        cmocka_unit_test(test_taylor_green_closed),
        cmocka_unit_test(test_not_a_case),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
