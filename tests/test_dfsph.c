/*
 * test_dfsph.c - the divergence-free SPH solver (fluid.solver = dfsph,
 * src/sph_dfsph.c) against physics: a column at rest holds hydrostatic
 * pressure without compressing, pair forces conserve momentum, a solve that
 * cannot converge stops the run with a message, threads do not change the
 * run; and the dam-break comparison against the experiments.
 */
#include "sph_helpers.h"

#include <omp.h>

#include "fluid/dambreak.h"
#include "fluid/kernels.h"
#include "fluid/scene.h"
#include "fluid/sph.h"
#include "fluid/sph_scene.h"


static const char column[] =
    "[scene]\nname = column\nkind = sph\ndim = 2\nduration = 2\ngravity = 0 -9.81\n"
    "[fluid]\nsolver = dfsph\nparticle_spacing = 0.01\nkernel_radius = 0.02\n"
    "viscosity = 0.05\nartificial_viscosity = 0\n"
    "[block]\nmin = 0 0\nmax = 0.2 0.2\n"
    "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 0.2 0.4\n";

static void test_column_at_rest(void **state)
{
    (void)state;
    /* A 0.2 m column, 20 x 20 particles, settles for 1.5 s (dt = auto).
     * Then, averaged over ten snapshots 0.05 s apart:
     * - the mean compression max(rho - rho0, 0) / rho0 stays within
     *   fluid.max_density_error (1e-3): the solve stops below its target by
     *   the gap between the density it predicts and the one summed at the
     *   moved positions, measured over the last steps (SPH_DFSPH_GAP_STEPS;
     *   measured 0.0997%, 0.101% when the solve stopped at the tolerance
     *   itself);
     * - the pressure in the bulk (a kernel radius off the floor, two off the
     *   walls and the surface) is hydrostatic within 5%: measured 1.4-3.9%
     *   high on the 0.4 m column of the verification suite, from the cubic
     *   kernel's gradient on a disordered set of ~10 neighbours (1.3% on a
     *   lattice).  Mueller's solver needs alpha = 1 and 5% for this. */
    struct scene sc;
    struct sph *s = scene_sim(column, &sc);
    char err[512];
    assert_int_equal(sph_advance(s, 1.5, err, sizeof err), 0);
    double comp = 0, sp = 0, sh = 0;
    int nc = 0, nb = 0;
    const double H = 0.2, rg = s->prm.rho0 * 9.81, h = s->prm.h;
    for (int k = 1; k <= 10; k++) {
        assert_int_equal(sph_advance(s, 1.5 + 0.05 * k, err, sizeof err), 0);
        const struct sph_particles *P = &s->P;
        for (int i = 0; i < P->n; i++) {
            comp += fmax(P->rho[i] - s->prm.rho0, 0) / s->prm.rho0;
            nc++;
            if (P->x[i] < 2 * h || P->x[i] > 0.2 - 2 * h || P->y[i] < h || P->y[i] > H - 2 * h)
                continue;
            sp += P->p[i];
            sh += rg * (H - P->y[i]);
            nb++;
        }
    }
    comp /= nc;
    print_message("    mean compression %.3g, bulk pressure / hydrostatic %.4f (%d samples), "
                  "%d iterations in the last step\n",
                  comp, sp / sh, nb, s->dfsph.density_iterations);
    assert_true(nb > 500);
    assert_true(comp <= s->prm.max_density_error);
    assert_double_equal(sp / sh, 1.0, 0.05);
    sph_destroy(s);
}

/* Frames land in equal steps: the steps up to a frame time share it evenly
 * (sph_advance), so the landing step is as long as the others.  Before, it
 * took what was left (a third to the whole of a step): the solve then
 * removed its residual compression in that sliver of time, at up to nine
 * times the pressure, and every frame and verification sample read that
 * spike (hydrostatic_3d_dfsph: bottom pressure 38% high at the samples, 4%
 * averaged over the steps).  At rest the step is the solver's cap; a frame
 * of 1/30 s then takes ceil(T / cap) steps of T / ceil(T / cap) each. */
static void test_frames_land_in_equal_steps(void **state)
{
    (void)state;
    struct scene sc;
    struct sph *s = scene_sim(column, &sc);
    char err[512];
    assert_int_equal(sph_advance(s, 0.5, err, sizeof err), 0);
    for (int k = 1; k <= 10; k++) {
        double cl, fl, vl, t = 0.5 + k / 30.0;
        double dt = sph_dt_limits(s, &cl, &fl, &vl);
        long before = s->steps;
        assert_int_equal(sph_advance(s, t, err, sizeof err), 0);
        long n = s->steps - before;
        /* the landing step within 10% of the step the limits gave (the
         * limits move a little with the flow between steps) */
        print_message("    frame %d: %ld steps, last %.4g s, limit %.4g s\n", k, n, s->dt_last, dt);
        assert_true(s->dt_last >= 0.9 * dt * (double)(n - 1) / (double)n);
        assert_true(s->dt_last <= 1.1 * dt);
        assert_double_equal(s->t, t, 1e-12);
    }
    sph_destroy(s);
}

/* Kinetic plus potential energy, the potential at the positions in step
 * with the velocities (sph_stats). */
static double mechanical(const struct sph *s)
{
    struct sph_stats st;
    sph_stats(s, NULL, NULL, &st);
    return st.kinetic_energy + st.potential_energy;
}

/* A block falling freely (no walls, no viscosity: no pressure either, its
 * interior at rho0 and its motion uniform) keeps its mechanical energy to
 * round-off over 0.3 s at a fixed step of 3 ms.  Read at the positions the
 * steps leave, which lead the velocities by half a step, the fall would
 * seem to lose g^2 dt t / 2 per kilogram, 1.0% of its kinetic energy; and
 * a warm start with the pressure of the block's own depth (as when the
 * first step took every column to be standing on a floor) pushed it apart:
 * 0.015% more kinetic energy than the fall gives. */
static const char fall[] =
    "[scene]\nname = fall\nkind = sph\ndim = 2\nduration = 1\ngravity = 0 -9.81\n"
    "[fluid]\nsolver = dfsph\nparticle_spacing = 0.02\nviscosity = 0\n"
    "artificial_viscosity = 0\ndt = 0.003\n"
    "[block]\nmin = 0 1\nmax = 0.2 1.2\n";

static void test_free_fall_energy(void **state)
{
    (void)state;
    struct scene sc;
    char text[1024];
    snprintf(text, sizeof text, "%s[domain]\nmin = -1 -1\nmax = 1 1.5\n", fall);
    struct sph *s = scene_sim(text, &sc);
    char err[512];
    double e0 = mechanical(s);
    assert_int_equal(sph_advance(s, 0.3, err, sizeof err), 0);
    struct sph_stats st;
    sph_stats(s, NULL, NULL, &st);
    const double v = 9.81 * 0.3, ke = 0.5 * s->P.n * s->prm.mass * v * v;
    print_message("    %ld steps: kinetic %.6g J/m (free fall %.6g), mechanical energy "
                  "change %.3g J/m\n",
                  s->steps, st.kinetic_energy, ke, mechanical(s) - e0);
    assert_double_equal(st.kinetic_energy, ke, 1e-9 * ke);
    assert_double_equal(mechanical(s), e0, 1e-9 * ke);
    sph_destroy(s);
    /* the same fall through a sink (the left half of the block) and out of
     * the domain's floor (the right half): the energy the removed particles
     * take is counted, so the budget still closes */
    snprintf(text, sizeof text,
             "%s[sink]\nmin = -1 0.6\nmax = 0.1 0.75\n[domain]\nmin = -1 0.7\nmax = 1 1.5\n",
             fall);
    s = scene_sim(text, &sc);
    e0 = mechanical(s);
    assert_int_equal(sph_advance(s, 0.3, err, sizeof err), 0);
    print_message("    %ld through the sink, %ld out of the domain: their energy %.6g J/m, "
                  "the budget's change %.3g J/m\n",
                  s->removed_sink, s->removed_domain, s->removed_energy,
                  mechanical(s) + s->removed_energy - e0);
    assert_true(s->removed_sink > 0 && s->removed_domain > 0);
    assert_double_equal(mechanical(s) + s->removed_energy, e0, 1e-9 * ke);
    sph_destroy(s);
}

/* The 2D dam break at 2 cm (0.4 x 0.8 m of water, 800 particles, water's
 * viscosity, no artificial one): over the collapse, before the surge meets
 * the far wall at 0.53 s, the numerics dissipate a few percent of the
 * flow's kinetic energy (measured at 0.5 s: 4.4% here, 2.7% at 1 cm, 1.9%
 * at 5 mm; water's own viscosity, mu (U / L)^2 over the column's area and
 * the time, less than 1e-4 of it), asserted within 6% and above 0 (a
 * solver that made energy would show it). */
static void test_dam_break_dissipation(void **state)
{
    (void)state;
    struct scene sc;
    struct sph *s = scene_sim(
        "[scene]\nname = dam\nkind = sph\ndim = 2\nduration = 1\ngravity = 0 -9.81\n"
        "[fluid]\nsolver = dfsph\nparticle_spacing = 0.02\nkernel_radius = 0.04\n"
        "viscosity = 0.001\nartificial_viscosity = 0\n"
        "[block]\nmin = 0 0\nmax = 0.4 0.8\n"
        "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 2 1\n",
        &sc);
    char err[512];
    double e0 = mechanical(s);
    assert_int_equal(sph_advance(s, 0.5, err, sizeof err), 0);
    struct sph_stats st;
    sph_stats(s, NULL, NULL, &st);
    double lost = (e0 - mechanical(s)) / st.kinetic_energy;
    print_message("    kinetic %.4g J/m at 0.5 s, %.2f%% of it dissipated\n",
                  st.kinetic_energy, 100 * lost);
    assert_true(lost > 0);
    assert_true(lost <= 0.06);
    sph_destroy(s);
}

static void test_momentum_conserved(void **state)
{
    (void)state;
    /* A periodic square without gravity or walls, moving at 0.1 m/s with a
     * Taylor-Green vortex on top: the pressure accelerations m (pr_i + pr_j)
     * grad W_ij are antisymmetric pair terms, so the total momentum stays
     * 0.1 m/s times the mass to round-off (1e-12 of it) after 40 steps, with
     * the one-sided solve (a loose max_density_error: the fluid has no free
     * surface, which it cannot converge on) and with the two-sided one of
     * free_surface = false (conjugate gradients, the default target). */
    const char *modes[] = {"max_density_error = 0.05\n", "free_surface = false\n"};
    for (int k = 0; k < 2; k++) {
        char text[1024];
        snprintf(text, sizeof text,
                 "[scene]\nname = tg\nkind = sph\ndim = 2\nduration = 1\ngravity = 0 0\n"
                 "[domain]\nmin = 0 0\nmax = 0.2 0.2\nperiodic = x y\n"
                 "[fluid]\nsolver = dfsph\nparticle_spacing = 0.01\nkernel_radius = 0.02\n"
                 "viscosity = 0.001\nartificial_viscosity = 0\n%s"
                 "[block]\nmin = 0 0\nmax = 0.2 0.2\nvelocity = 0.1 0\ntaylor_green = 0.5\n",
                 modes[k]);
        struct scene sc;
        struct sph *s = scene_sim(text, &sc);
        char err[512];
        double m = s->prm.mass * s->P.n;
        for (int step = 0; step < 40; step++)
            if (sph_step(s, 1e-3, err, sizeof err)) {
                print_error("step %d: %s\n", step, err);
                fail();
            }
        double px = 0, py = 0;
        for (int i = 0; i < s->P.n; i++)
            px += s->prm.mass * s->P.vx[i], py += s->prm.mass * s->P.vy[i];
        print_message("    %s    momentum %.17g %.3g (expected %.17g 0), %d iterations\n", modes[k],
                      px, py, 0.1 * m, s->dfsph.density_iterations);
        assert_true(s->dfsph.density_iterations + s->dfsph.divergence_iterations >= 2);
        assert_double_equal(px, 0.1 * m, 1e-12 * 0.1 * m);
        assert_double_equal(py, 0.0, 1e-12 * 0.1 * m);
        sph_destroy(s);
    }
}

/* scene (a [fluid] section with "solver = dfsph") with keys (whole lines)
 * added after that line, into out */
static void with_fluid_keys(char *out, size_t cap, const char *scene, const char *keys)
{
    static const char at[] = "solver = dfsph\n";
    assert_true(strlen(scene) + strlen(keys) < cap);
    snprintf(out, cap, "%s", scene);
    char *f = strstr(out, at);
    assert_non_null(f);
    f += strlen(at);
    memmove(f + strlen(keys), f, strlen(f) + 1);
    memcpy(f, keys, strlen(keys));
}

static void test_unconverged_stops(void **state)
{
    (void)state;
    /* One iteration allowed and a target no solve reaches: the run stops
     * after SPH_DFSPH_UNCONVERGED_STEPS steps with the time, step and error. */
    char text[1024];
    with_fluid_keys(text, sizeof text, column, "max_iterations = 1\nmax_density_error = 1e-9\n");
    struct scene sc;
    struct sph *s = scene_sim(text, &sc);
    char err[512] = "";
    int rc = 0, steps = 0;
    while (!rc && steps < 50) {
        rc = sph_step(s, 2e-3, err, sizeof err);
        steps++;
    }
    print_message("    after %d steps: %s\n", steps, err);
    assert_int_not_equal(rc, 0);
    assert_int_equal(steps, SPH_DFSPH_UNCONVERGED_STEPS);
    assert_non_null(strstr(err, "did not converge"));
    assert_non_null(strstr(err, "step 5"));
    assert_non_null(strstr(err, "fluid.max_iterations"));
    sph_destroy(s);
}

/* 1 and 2 threads give bitwise the same run: the plain density solve and
 * the Chebyshev one of the shipped 3D scenes (its extrapolation and its
 * error sums are per particle and in particle order as well). */
static void test_threads_bitwise(void **state)
{
    (void)state;
    int saved = omp_get_max_threads();
    static const char cheb[] = "solve_acceleration = chebyshev\nmax_density_error = 2.5e-4\n";
    for (int v = 0; v < 2; v++) {
        char text[2048];
        with_fluid_keys(text, sizeof text, column, v ? cheb : "");
        struct sph *s[2];
        struct scene sc[2];
        char err[512];
        for (int t = 0; t < 2; t++) {
            omp_set_num_threads(t + 1);
            s[t] = scene_sim(text, &sc[t]);
            assert_int_equal(s[t]->prm.solve_acceleration,
                             v ? SPH_ACCEL_CHEBYSHEV : SPH_ACCEL_NONE);
            assert_int_equal(sph_advance(s[t], 0.1, err, sizeof err), 0);
        }
        omp_set_num_threads(saved);
        assert_sph_bitwise_equal(s[0], s[1]);
        sph_destroy(s[0]);
        sph_destroy(s[1]);
    }
}

static void test_dambreak_comparison(void **state)
{
    (void)state;
    /* A front that is the Koshizuka-Oka data itself (L = 0.146 m) has zero
     * error against it; one 10% further at every time has 10%; Martin and
     * Moyce read at T - lead of a front that is their data moved earlier
     * by the lead has zero error. */
    const double *T, *Z;
    int m = dambreak_points(DAMBREAK_KOSHIZUKA_OKA, &T, &Z);
    double L = 0.146, g = 9.81, sc = sqrt(2 * g / L), t[32], x[32], x2[32];
    for (int k = 0; k < m; k++)
        t[k] = T[k] / sc, x[k] = 1.0 + Z[k] * L, x2[k] = 1.0 + 1.1 * Z[k] * L;
    int used;
    assert_double_equal(dambreak_front_error(DAMBREAK_KOSHIZUKA_OKA, t, x, m, 1.0, L, g, 0,
                                             HUGE_VAL, &used),
                        0.0, 1e-12);
    assert_int_equal(used, m - 1); /* T = 0 is not compared */
    assert_double_equal(dambreak_front_error(DAMBREAK_KOSHIZUKA_OKA, t, x2, m, 1.0, L, g, 0,
                                             HUGE_VAL, &used),
                        0.1, 1e-12);
    /* the far wall: points beyond z_max are left out */
    dambreak_front_error(DAMBREAK_KOSHIZUKA_OKA, t, x, m, 1.0, L, g, 0, 2.0, &used);
    assert_int_equal(used, 4);
    int mm = dambreak_points(DAMBREAK_MARTIN_MOYCE, &T, &Z);
    double tm[32], xm[32];
    tm[0] = 0, xm[0] = 1.0 + L;
    for (int k = 0; k < mm; k++)
        tm[k + 1] = (T[k] - DAMBREAK_MM_LEAD) / sc, xm[k + 1] = 1.0 + Z[k] * L;
    assert_double_equal(dambreak_front_error(DAMBREAK_MARTIN_MOYCE, tm, xm, mm + 1, 1.0, L, g,
                                             DAMBREAK_MM_LEAD, HUGE_VAL, &used),
                        0.0, 1e-12);
    assert_int_equal(used, mm);
    /* The two experiments against each other: that front (Martin and Moyce
     * moved earlier by their lead, as a run that matches them once the lead
     * is removed) read against Koshizuka and Oka, at the 7 of their times
     * inside Martin and Moyce's range (the series without its t = 0 point),
     * is 7.0-19.7% ahead, 12.76% on the mean (computed apart from this code
     * from the two tables, with the same linear interpolation): more than
     * four times issue 10's 3%, so no run can meet both. */
    double e = dambreak_front_error(DAMBREAK_KOSHIZUKA_OKA, tm + 1, xm + 1, mm, 1.0, L, g, 0,
                                    HUGE_VAL, &used);
    assert_int_equal(used, 7);
    assert_double_equal(e, 0.1276, 5e-4);
    /* unshifted, at the 6 times both cover: -5.0% to +7.9%, 4.30% on the mean */
    for (int k = 0; k < mm; k++)
        tm[k + 1] = T[k] / sc;
    e = dambreak_front_error(DAMBREAK_KOSHIZUKA_OKA, tm + 1, xm + 1, mm, 1.0, L, g, 0, HUGE_VAL,
                             &used);
    assert_int_equal(used, 6);
    assert_double_equal(e, 0.0430, 5e-4);
}

/* The Jacobi bound of sph_dfsph_jacobi_bound against the matrix itself: on
 * a periodic lattice (16 x 16 in 2D: its wave numbers are among the ones
 * the bound samples; 12^3 in 3D: they are not, within 1%) the solve's
 * operator, built here from its definition (a_i = -sum_j (pr_i + pr_j) m
 * grad W_ij, then -sum_j (a_i - a_j) . m grad W_ij, times alpha_i), has the
 * bound as its largest eigenvalue (400 power iterations: to 1e-4).  The sweep multiplies that
 * mode by 1 - omega lambda: sph_dfsph_omega's omega must damp it, and 1/2
 * grows it at h = 3 spacings in 3D (the hollow ball of drop_3d). */
struct lattice_op {
    int dim, N, nn;
    double off[2200][3], gw[2200], diag;
};

static int lattice_nb(const struct lattice_op *L, int i, const double *o)
{
    const int N = L->N, x = i % N, y = (i / N) % N, z = i / (N * N);
    return (x + (int)o[0] + N) % N + N * ((y + (int)o[1] + N) % N) +
           (L->dim == 3 ? N * N * ((z + (int)o[2] + N) % N) : 0);
}

/* y = alpha M x on the lattice (a: scratch, 3 per particle) */
static void lattice_apply(const struct lattice_op *L, int n, const double *x, double *a, double *y)
{
    for (int i = 0; i < n; i++) { /* g_ij = gw (x_i - x_j) = -gw off */
        double f[3] = {0, 0, 0};
        for (int j = 0; j < L->nn; j++)
            for (int d = 0; d < 3; d++)
                f[d] += (x[i] + x[lattice_nb(L, i, L->off[j])]) * L->gw[j] * L->off[j][d];
        a[3 * i] = f[0], a[3 * i + 1] = f[1], a[3 * i + 2] = f[2];
    }
    for (int i = 0; i < n; i++) {
        double r = 0;
        for (int j = 0; j < L->nn; j++) {
            int q = lattice_nb(L, i, L->off[j]);
            for (int d = 0; d < 3; d++)
                r += (a[3 * i + d] - a[3 * q + d]) * L->gw[j] * -L->off[j][d];
        }
        y[i] = -r / L->diag;
    }
}

static double lattice_lambda(int dim, int N, double H)
{
    static struct lattice_op L;
    const struct kernel k = kernel_make(dim, H);
    const int n = dim == 3 ? N * N * N : N * N, R = (int)ceil(H);
    L.dim = dim, L.N = N, L.nn = 0, L.diag = 0;
    for (int a = -R; a <= R; a++)
        for (int b = -R; b <= R; b++)
            for (int c = dim == 3 ? -R : 0; c <= (dim == 3 ? R : 0); c++) {
                double r2 = a * a + b * b + c * c;
                if (r2 > 0 && r2 < k.h2) {
                    double *o = L.off[L.nn];
                    o[0] = a, o[1] = b, o[2] = c;
                    L.gw[L.nn] = kernel_cubic_grad_over_r(&k, r2);
                    L.diag += L.gw[L.nn] * L.gw[L.nn] * r2;
                    L.nn++;
                }
            }
    double *x = calloc((size_t)n, sizeof *x), *y = calloc((size_t)n, sizeof *y);
    double *a = calloc(3 * (size_t)n, sizeof *a);
    assert_non_null(x), assert_non_null(y), assert_non_null(a);
    for (int i = 0; i < n; i++)
        x[i] = sin(1.7 * i) + cos(0.3 * i * i); /* every mode present */
    double lam = 0;
    for (int it = 0; it < 400; it++) {
        lattice_apply(&L, n, x, a, y);
        double num = 0, den = 0, norm = 0;
        for (int i = 0; i < n; i++)
            num += x[i] * y[i], den += x[i] * x[i], norm += y[i] * y[i];
        lam = num / den; /* the Rayleigh quotient: alpha M is symmetric here */
        norm = sqrt(norm);
        for (int i = 0; i < n; i++)
            x[i] = y[i] / norm;
    }
    free(x), free(y), free(a);
    return lam;
}

static void test_jacobi_bound(void **state)
{
    (void)state;
    const struct {
        int dim, N;
        double H;
        double tol; /* 2D: the lattice's wave numbers are among the bound's samples */
    } c[] = {{2, 16, 2.0, 1e-4}, {2, 16, 3.0, 1e-4}, {3, 12, 2.0, 0.01}, {3, 12, 3.0, 0.01}};
    for (size_t q = 0; q < sizeof c / sizeof c[0]; q++) {
        double bound = sph_dfsph_jacobi_bound(c[q].dim, 1.0, c[q].H);
        double om = sph_dfsph_omega(c[q].dim, 1.0, c[q].H);
        double lam = lattice_lambda(c[q].dim, c[q].N, c[q].H);
        print_message("    %dD, h = %.0f spacings: lambda %.5f (bound %.5f), omega %.3f: the "
                      "mode's factor per sweep %.3f (%.3f at omega = 1/2)\n",
                      c[q].dim, c[q].H, lam, bound, om, fabs(1 - om * lam), fabs(1 - 0.5 * lam));
        assert_double_equal(lam, bound, c[q].tol * bound);
        assert_true(om <= 0.5 && om * bound <= SPH_DFSPH_OMEGA_MARGIN + 1e-12);
        assert_true(fabs(1 - om * lam) < 1);
    }
    assert_true(0.5 * sph_dfsph_jacobi_bound(3, 1.0, 3.0) > 2); /* 1/2 diverges there */
}

/* A 0.2 m column with a kernel of 3 spacings (as the surface-tension scenes
 * use) under gravity: with omega = 1/2 it blew up at 0.11 s (a particle at
 * 2.4 rho0); it must stand for 1 s, compressed by less than twice the
 * solve's target on average (a single snapshot while it still settles:
 * measured 0.109%, 0.130% before the solve made room for its prediction's
 * gap).  And no two of its particles may come closer
 * than 0.2 spacings (the contact's 0.3 less what a step lets through): the
 * walls cannot hold the first row at this width, which sits on the
 * collision guard's plane, and there the guard set pairs on one point
 * (min_pair_distance 8e-10 m after 1 s; 0.27 spacings with the walls'
 * contact of pair_contact). */
static const char column_wide[] =
    "[scene]\nname = column\nkind = sph\ndim = 2\nduration = 1\ngravity = 0 -9.81\n"
    "[fluid]\nsolver = dfsph\nparticle_spacing = 0.01\nkernel_radius = 0.03\n"
    "viscosity = 0.05\nartificial_viscosity = 0\n"
    "[block]\nmin = 0 0\nmax = 0.2 0.2\n"
    "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 0.2 0.4\n";

static void test_wide_kernel_column(void **state)
{
    (void)state;
    struct scene sc;
    struct sph *s = scene_sim(column_wide, &sc);
    char err[512];
    assert_true(s->dfsph.omega < 0.5);
    assert_int_equal(sph_advance(s, 1.0, err, sizeof err), 0);
    double comp = 0;
    for (int i = 0; i < s->P.n; i++)
        comp += fmax(s->P.rho[i] - s->prm.rho0, 0) / s->prm.rho0;
    comp /= s->P.n;
    print_message("    omega %.3f: mean compression %.3g after 1 s (%ld steps); closest pair "
                  "%.3f spacings\n",
                  s->dfsph.omega, comp, s->steps, s->min_pair_distance / s->prm.spacing);
    assert_true(comp <= 2 * s->prm.max_density_error);
    assert_true(s->min_pair_distance >= 0.2 * s->prm.spacing);
    sph_destroy(s);
}

/* Two lone particles thrown at each other (no gravity, no walls, 1 m/s
 * each): a lone particle has no pressure, so without the contact they pass
 * through each other.  They must stop approaching before they come closer
 * than SPH_DFSPH_CONTACT spacings (less one step's travel of what is left),
 * stay in order, and keep their total momentum (zero) to round-off; the
 * contact is inelastic, so their kinetic energy falls. */
static const char two_particles[] =
    "[scene]\nname = two\nkind = sph\ndim = 2\nduration = 0.1\ngravity = 0 0\n"
    "[fluid]\nsolver = dfsph\nparticle_spacing = 0.01\nkernel_radius = 0.02\n"
    "viscosity = 0.001\nartificial_viscosity = 0\n"
    "[domain]\nmin = -0.2 -0.2\nmax = 0.2 0.2\n"
    "[block]\nmin = -0.03 0\nmax = -0.02 0.01\nvelocity = 1 0\n"
    "[block]\nmin = 0.02 0\nmax = 0.03 0.01\nvelocity = -1 0\n";

/* Runs two thrown particles (a scene like two_particles) to `frames`
 * frame times `every` s apart; checks that the one thrown from the left is
 * still left, that they never came closer than 0.25 spacings and that
 * their momentum is zero to round-off.  Returns their kinetic energy per
 * unit mass at the end. */
static double thrown_pair(const char *text, int frames, double every)
{
    struct scene sc;
    struct sph *s = scene_sim(text, &sc);
    char err[512];
    assert_int_equal(s->P.n, 2);
    double dmin = HUGE_VAL;
    for (int k = 1; k <= frames; k++) {
        assert_int_equal(sph_advance(s, every * k, err, sizeof err), 0);
        dmin = fmin(dmin, hypot(s->P.x[1] - s->P.x[0], s->P.y[1] - s->P.y[0]));
    }
    int a = s->P.x[0] < s->P.x[1] ? 0 : 1, b = 1 - a; /* the left one */
    double px = s->P.vx[0] + s->P.vx[1], ke = 0.5 * (s->P.vx[0] * s->P.vx[0] + s->P.vx[1] * s->P.vx[1]);
    print_message("    closest %.3f spacings; momentum %.2g; kinetic energy %.3g J/kg\n",
                  dmin / 0.01, px, ke);
    assert_true(s->P.id[a] < s->P.id[b]);
    assert_true(dmin >= 0.25 * 0.01);
    assert_double_equal(px, 0.0, 1e-12);
    sph_destroy(s);
    return ke;
}

static void test_contact_keeps_pairs_apart(void **state)
{
    (void)state;
    assert_true(thrown_pair(two_particles, 100, 0.001) < 0.9); /* 1.0 initially */
}

/* The same two particles at 5 m/s each with a fixed dt of 2 ms: they close
 * by two spacings a step, so a step that starts one spacing apart ends one
 * spacing past each other, and its end alone never comes within the
 * contact (before the contact looked along the step: they passed through
 * each other).  They must stay in order, never closer than 0.25 spacings,
 * and keep a zero momentum. */
static const char two_fast[] =
    "[scene]\nname = two\nkind = sph\ndim = 2\nduration = 0.02\ngravity = 0 0\n"
    "[fluid]\nsolver = dfsph\nparticle_spacing = 0.01\nkernel_radius = 0.02\n"
    "viscosity = 0.001\nartificial_viscosity = 0\ndt = 0.002\n"
    "[domain]\nmin = -0.2 -0.2\nmax = 0.2 0.2\n"
    "[block]\nmin = -0.03 0\nmax = -0.02 0.01\nvelocity = 5 0\n"
    "[block]\nmin = 0.02 0\nmax = 0.03 0.01\nvelocity = -5 0\n";

static void test_contact_along_the_step(void **state)
{
    (void)state;
    thrown_pair(two_fast, 10, 0.002);
}

/* A lone particle thrown at a floor of restitution 0.5 (no gravity, 1 m/s):
 * the walls' contact of pair_contact gives it the collision guard's
 * response before it reaches the guard's plane, a quarter spacing above the
 * floor: it leaves at 0.5 m/s (the restitution, to round-off), and the
 * guard never moves it (before, it was set back onto that plane). */
static const char bounce[] =
    "[scene]\nname = bounce\nkind = sph\ndim = 2\nduration = 0.1\ngravity = 0 0\n"
    "[fluid]\nsolver = dfsph\nparticle_spacing = 0.01\nkernel_radius = 0.02\n"
    "viscosity = 0.001\nartificial_viscosity = 0\n"
    "[domain]\nmin = -0.2 -0.2\nmax = 0.2 0.2\n"
    "[block]\nmin = 0 0.04\nmax = 0.01 0.05\nvelocity = 0 -1\n"
    "[collider]\nshape = plane\npoint = 0 0\nnormal = 0 1\nrestitution = 0.5\n";

static void test_wall_bounce(void **state)
{
    (void)state;
    struct scene sc;
    struct sph *s = scene_sim(bounce, &sc);
    char err[512];
    assert_int_equal(s->P.n, 1);
    double ymin = HUGE_VAL;
    for (int k = 1; k <= 100; k++) {
        assert_int_equal(sph_advance(s, 0.001 * k, err, sizeof err), 0);
        ymin = fmin(ymin, s->P.y[0]);
    }
    print_message("    closest %.3f spacings; leaves at %.6f m/s\n", ymin / 0.01, s->P.vy[0]);
    assert_true(ymin > SPH_GUARD_FRACTION * 0.01);
    assert_double_equal(s->P.vy[0], 0.5, 1e-9);
    assert_double_equal(s->P.vx[0], 0.0, 1e-12);
    sph_destroy(s);
}

/* A 0.2 m column at rest with Monaghan's artificial viscosity at alpha = 1
 * (c = 10 m/s, h = 3 spacings, as still_water_2d has it for mueller): dfsph's
 * dt = auto keeps within the viscosity's explicit limit 1 / sph_av_rate,
 * and after 1.5 s the column is still, its fastest particle below 0.01
 * sqrt(g H) (the still-water bound).  Before, dt followed the particle speed
 * alone (2.5 ms, four times that limit): particles were thrown at 1 m/s
 * and the fastest still moved at 0.10 m/s at the end (0.0062 now). */
static const char column_av[] =
    "[scene]\nname = column\nkind = sph\ndim = 2\nduration = 1.5\ngravity = 0 -9.81\n"
    "[fluid]\nsolver = dfsph\nparticle_spacing = 0.01\nkernel_radius = 0.03\n"
    "gas_stiffness = 100\nviscosity = 0.05\nartificial_viscosity = 1\n"
    "[block]\nmin = 0 0\nmax = 0.2 0.2\n"
    "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 0.2 0.4\n";

static void test_artificial_viscosity_limit(void **state)
{
    (void)state;
    struct scene sc;
    struct sph *s = scene_sim(column_av, &sc);
    char err[512];
    assert_true(s->av_rate > 0);
    double cl, fl, vl;
    sph_dt_limits(s, &cl, &fl, &vl);
    assert_true(vl <= 1.0 / s->av_rate);
    assert_int_equal(sph_advance(s, 1.5, err, sizeof err), 0);
    assert_true(s->dt_last <= 1.0 / s->av_rate);
    struct sph_stats st;
    sph_stats(s, NULL, NULL, &st);
    const double bound = 0.01 * sqrt(9.81 * 0.2);
    print_message("    limit %.3g s (CFL %.3g s), %ld steps; fastest %.4f m/s (bound %.4f)\n",
                  1.0 / s->av_rate, cl, s->steps, st.v_max, bound);
    assert_true(st.v_max < bound);
    sph_destroy(s);
}

/* The mean compression (rho - rho0) / rho0 of the particles two kernel
 * radii inside the block [0.05, 0.25]^2 of test_shortened_step_share. */
static double inner_compression(const struct sph *s)
{
    double sum = 0, h = s->prm.h;
    int n = 0;
    for (int i = 0; i < s->P.n; i++) {
        double x = s->P.x[i], y = s->P.y[i];
        if (x < 0.05 + 2 * h || x > 0.25 - 2 * h || y < 0.05 + 2 * h || y > 0.25 - 2 * h)
            continue;
        sum += (s->P.rho[i] - s->prm.rho0) / s->prm.rho0;
        n++;
    }
    assert_true(n > 50);
    return sum / n;
}

/* A step that dt = auto shortened because the solve did not converge
 * (dfsph.dt_scale < 1) removes that share of the compression it starts
 * with, not all of it (compression_share in sph_dfsph.c).  A block of 20 x
 * 20 particles without gravity or walls, squeezed to 0.99 of its spacing (2%
 * compressed inside), takes one step of 2 ms: at dt_scale = 1 the solve
 * removes the compression (the summed density after the step keeps less
 * than a fifth of it: the solve's target is the predicted density, the
 * summed one differs by the step's second-order position error), at 1/2 it
 * keeps half (0.35-0.65: the same second-order error).  Before, a halved
 * step removed all of it in half the time, with twice the velocity: a 0.6 m
 * tank at 6 mm blew up within 0.11 s (test_tall_tank_survives). */
static void test_shortened_step_share(void **state)
{
    (void)state;
    const char text[] =
        "[scene]\nname = squeeze\nkind = sph\ndim = 2\nduration = 1\ngravity = 0 0\n"
        "[domain]\nmin = -0.2 -0.2\nmax = 0.5 0.5\n"
        "[fluid]\nsolver = dfsph\nparticle_spacing = 0.01\nkernel_radius = 0.02\n"
        "viscosity = 0.001\nartificial_viscosity = 0\n"
        "[block]\nmin = 0.05 0.05\nmax = 0.25 0.25\n";
    const double shares[] = {1.0, 0.5}, lo[] = {-0.2, 0.35}, hi[] = {0.2, 0.65};
    for (int k = 0; k < 2; k++) {
        struct scene sc;
        struct sph *s = scene_sim(text, &sc);
        for (int i = 0; i < s->P.n; i++) {
            s->P.x[i] = 0.15 + 0.99 * (s->P.x[i] - 0.15);
            s->P.y[i] = 0.15 + 0.99 * (s->P.y[i] - 0.15);
        }
        s->dfsph.dt_scale = shares[k];
        char err[512];
        assert_int_equal(sph_step(s, 2e-3, err, sizeof err), 0);
        double before = inner_compression(s); /* the densities step 1 started from */
        int iterations = s->dfsph.density_iterations;
        /* a step of 1 ns that removes none of its compression (share 0: all
         * of it in 1 ns would be a kick of 20 km/s): its density pass sums
         * the densities where step 1 left the particles, and it moves them
         * by nothing */
        s->dfsph.dt_scale = 0;
        assert_int_equal(sph_step(s, 1e-9, err, sizeof err), 0);
        double after = inner_compression(s);
        print_message("    dt_scale %.2f: compression %.4f -> %.4f (kept %.3f), %d iterations\n",
                      shares[k], before, after, after / before, iterations);
        assert_true(before > 0.015);
        assert_true(after / before > lo[k] && after / before < hi[k]);
        sph_destroy(s);
    }
}


/* The tower's tank of sph_water_tower_2d (a 0.6 m column, orifice shut) at
 * 6 mm with solver = dfsph, the scene's own viscosities and max_iterations =
 * 100 (SPlisHSPlasH's): the solve ends unconverged every few steps while
 * the column settles, and each time dt = auto halves the next steps.
 * Before compression_share, each halving doubled the kick that removed the
 * floor row's compression, the next solve could not converge either, and
 * the run stopped at t = 0.017-0.019 s (five unconverged steps in a row; with
 * the default 300 iterations and before SPH_DFSPH_DT_DEPTH it blew up at
 * 0.085 s, a particle at 68 m/s).  Now it settles: over five frames (0.17
 * s) no particle moves faster than a fall through the whole column,
 * sqrt(2 g H) = 3.4 m/s (measured 0.87), and the kinetic energy stays under
 * 5% of the column's potential energy rho g H^2 W / 2 = 530 J/m (measured
 * 0.63). */
static void test_tall_tank_survives(void **state)
{
    (void)state;
    const char text[] =
        "[scene]\nname = tall\nkind = sph\ndim = 2\nduration = 0.2\ngravity = 0 -9.81\n"
        "[fluid]\nsolver = dfsph\nparticle_spacing = 0.006\nkernel_radius = 0.012\n"
        "viscosity = 0.05\nartificial_viscosity = 0.05\nmax_iterations = 100\n"
        "[tank]\nopen_at = 0.5\n"
        "[block]\nmin = 0 0.5\nmax = 0.3 1.1\n"
        "[collider]\nshape = tank\nmin = 0 0.5\nmax = 0.3 1.3\norifice_diameter = 0.04\n"
        "orifice_height = 0.05\norifice_wall = +x\n"
        "[domain]\nmin = -0.1 -0.1\nmax = 0.5 1.4\n";
    struct scene sc;
    struct sph *s = scene_sim(text, &sc);
    const double H = 0.6, g = 9.81, pe = s->prm.rho0 * g * H * H * 0.3 / 2;
    char err[512];
    double vmax = 0, kemax = 0;
    int halved = 0;
    for (int k = 1; k <= 5; k++) { /* the frames of the scene's film (30 fps) */
        int rc = sph_advance(s, k / 30.0, err, sizeof err);
        if (rc)
            print_error("%s\n", err);
        assert_int_equal(rc, 0);
        double ke = 0;
        for (int i = 0; i < s->P.n; i++) {
            double v2 = s->P.vx[i] * s->P.vx[i] + s->P.vy[i] * s->P.vy[i];
            ke += 0.5 * s->prm.mass * v2;
            vmax = fmax(vmax, sqrt(v2));
        }
        kemax = fmax(kemax, ke);
        halved += s->dfsph.dt_scale < 1;
    }
    print_message("    fastest %.3g m/s, kinetic energy at most %.3g J/m (%.2f%% of %.0f), "
                  "dt shortened at %d of 5 frames\n",
                  vmax, kemax, 100 * kemax / pe, pe, halved);
    assert_true(halved > 0); /* the case exercises the shortened steps */
    assert_true(vmax < sqrt(2 * g * H));
    assert_true(kemax < 0.05 * pe);
    sph_destroy(s);
}


/* fluid.solve_acceleration = chebyshev on a 2D column (0.2 x 0.3 m at 1
 * cm, h = 2 spacings) settling from the hydrostatic start for 0.3 s at
 * max_density_error = 2.5e-4: the density solve takes under half the plain
 * solve's sweeps (sampled every 0.01 s: measured 37.3 against 120.5 a
 * step), and the interior's mean pressure (two kernel radii from the walls
 * and the surface) is within 3% of rho0 g (H - y) (measured 1.7% low) and
 * no further from it than the plain solve's (5.0% low: still settling),
 * with the mean compression within a quarter of the plain solve's
 * (measured 0.064% and 0.061%).  Without the projection onto pr >= 0
 * the interior read 1206 Pa, with a constant weight of 1.6 instead of
 * Chebyshev's 1191 Pa: both fail. */
static void test_chebyshev_acceleration(void **state)
{
    (void)state;
    double sweeps[2], pressure[2], hydro[2], comp[2];
    for (int a = 0; a < 2; a++) {
        char text[1024];
        snprintf(text, sizeof text,
                 "[scene]\nname = cheb\nkind = sph\ndim = 2\nduration = 0.3\ngravity = 0 -9.81\n"
                 "[fluid]\nsolver = dfsph\nparticle_spacing = 0.01\nkernel_radius = 0.02\n"
                 "viscosity = 0.001\nartificial_viscosity = 0\nmax_density_error = 2.5e-4\n"
                 "solve_acceleration = %s\n"
                 "[block]\nmin = 0 0\nmax = 0.2 0.3\n"
                 "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 0.2 0.5\n",
                 a ? "chebyshev" : "none");
        struct scene sc;
        struct sph *s = scene_sim(text, &sc);
        assert_int_equal(s->prm.solve_acceleration, a ? SPH_ACCEL_CHEBYSHEV : SPH_ACCEL_NONE);
        char err[512];
        long total = 0;
        int samples = 0;
        for (int k = 1; k <= 30; k++) {
            int rc = sph_advance(s, 0.01 * k, err, sizeof err);
            if (rc)
                print_error("%s\n", err);
            assert_int_equal(rc, 0);
            total += s->dfsph.density_iterations;
            samples++;
        }
        struct sph_stats st;
        sph_update_density(s);
        sph_stats(s, NULL, NULL, &st);
        /* the interior, two kernel radii from the walls and the surface */
        double sum = 0, hsum = 0;
        int nb = 0;
        for (int i = 0; i < s->P.n; i++)
            if (s->P.y[i] > 0.04 && s->P.y[i] < 0.26 && s->P.x[i] > 0.04 && s->P.x[i] < 0.16)
                sum += s->P.p[i], hsum += 1000 * 9.81 * (0.3 - s->P.y[i]), nb++;
        assert_true(nb > 100);
        sweeps[a] = (double)total / samples;
        pressure[a] = sum / nb;
        hydro[a] = hsum / nb;
        comp[a] = st.compression_mean;
        sph_destroy(s);
    }
    print_message("    sweeps a step %.1f (plain) / %.1f (chebyshev); interior pressure "
                  "%.1f / %.1f Pa (rho0 g depth %.1f / %.1f); compression %.3g / %.3g\n",
                  sweeps[0], sweeps[1], pressure[0], pressure[1], hydro[0], hydro[1], comp[0],
                  comp[1]);
    assert_true(sweeps[1] < 0.5 * sweeps[0]);
    assert_double_equal(pressure[1], hydro[1], 0.03 * hydro[1]);
    assert_true(fabs(pressure[1] - hydro[1]) < fabs(pressure[0] - hydro[0]) + 0.01 * hydro[1]);
    assert_true(comp[1] < 1.25 * comp[0]);
}

/* dt = auto's cap for a deep fluid (SPH_DFSPH_DT_DEPTH): a column 0.6 m
 * deep at 4 mm (150 spacings) steps at most 0.08 sqrt(50) s / sqrt(g D) =
 * 0.933 ms instead of 0.08 sqrt(s / g) = 1.615 ms (the tower's tank there
 * blew up at the latter and settles at 0.92 ms); one 0.12 m deep (30
 * spacings) keeps 1.615 ms, and so does any fluid whose gravity is not
 * along -y (its depth is 0).  The depth leaves out a particle that is not
 * finite and stays right when one particle is far away. */
static void test_depth_cap(void **state)
{
    (void)state;
    const double tall[] = {0.6, 0.12};
    for (int k = 0; k < 3; k++) {
        char text[1024];
        snprintf(text, sizeof text,
                 "[scene]\nname = deep\nkind = sph\ndim = 2\nduration = 1\ngravity = %s\n"
                 "[fluid]\nsolver = dfsph\nparticle_spacing = 0.004\nkernel_radius = 0.008\n"
                 "[block]\nmin = 0 0\nmax = 0.08 %g\n"
                 "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 0.08 0.8\n",
                 k < 2 ? "0 -9.81" : "9.81 0", tall[k % 2]);
        struct scene sc;
        struct sph *s = scene_sim(text, &sc);
        const double sp = 0.004, g = 9.81, D = sph_fluid_depth(s);
        const double plain = sph_dfsph_dt_max(&s->prm), cap = sph_dfsph_dt_cap(s);
        double cl, fl, vl;
        sph_dt_limits(s, &cl, &fl, &vl);
        print_message("    gravity %s, %.2f m: depth %.4f m, cap %.4g s (plain %.4g s)\n",
                      k < 2 ? "-y" : "+x", tall[k % 2], D, cap, plain);
        assert_double_equal(plain, 0.08 * sqrt(sp / g), 1e-15);
        if (k == 0) {
            assert_double_equal(D, 0.6, 1e-9);
            assert_double_equal(cap, 0.08 * sqrt(50.0) * sp / sqrt(g * D), 1e-15);
        } else {
            assert_double_equal(D, k == 1 ? 0.12 : 0.0, 1e-9);
            assert_true(cap == plain);
        }
        assert_true(cl == cap); /* at rest: the cap is the step */
        if (k == 0) {
            /* a particle that is not finite is left out (the stability
             * check reports it); one 100 m away widens the columns to
             * 100 / 1024 m, which still hold the whole 0.6 m column */
            double x0 = s->P.x[0];
            s->P.x[0] = NAN;
            assert_double_equal(sph_fluid_depth(s), 0.6, 1e-9);
            s->P.x[0] = x0 + 100;
            assert_double_equal(sph_fluid_depth(s), 0.6, 1e-9);
        }
        sph_destroy(s);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_column_at_rest),
        cmocka_unit_test(test_frames_land_in_equal_steps),
        cmocka_unit_test(test_free_fall_energy),
        cmocka_unit_test(test_dam_break_dissipation),
        cmocka_unit_test(test_momentum_conserved),
        cmocka_unit_test(test_unconverged_stops),
        cmocka_unit_test(test_threads_bitwise),
        cmocka_unit_test(test_dambreak_comparison),
        cmocka_unit_test(test_jacobi_bound),
        cmocka_unit_test(test_wide_kernel_column),
        cmocka_unit_test(test_contact_keeps_pairs_apart),
        cmocka_unit_test(test_contact_along_the_step),
        cmocka_unit_test(test_wall_bounce),
        cmocka_unit_test(test_artificial_viscosity_limit),
        cmocka_unit_test(test_shortened_step_share),
        cmocka_unit_test(test_tall_tank_survives),
        cmocka_unit_test(test_chebyshev_acceleration),
        cmocka_unit_test(test_depth_cap),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
