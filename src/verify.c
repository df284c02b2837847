/*
 * verify.c - the verification cases (see verify.h) and `fluid verify`.
 *
 * Each case reads its geometry from the scene itself, so a user's variant
 * (another height, spacing, viscosity) is checked against its own answer:
 *
 *   hydrostatic  a column at rest in a box container (gravity along -y):
 *                the slope of p(y) against rho0 g, the bottom pressure (the
 *                fit extrapolated to the floor; within 2%, 1% with DFSPH:
 *                TANK_BOTTOM) against rho0 g H with H =
 *                N s^d / floor area, the density of the particles within 1.5
 *                spacings of every submerged corner and edge of the box
 *                against rho0, the smallest fluid-fluid distance, and the
 *                mean compression max(rho - rho0, 0) / rho0 over every
 *                particle against 0.1% (TANK_COMPRESSION).
 *                The pressure is fitted over the particles two kernel radii
 *                from the walls, the floor and the surface (fit_pressure),
 *                and the slope is compared with rho g, rho those particles'
 *                mean density (a weakly compressible column is denser than
 *                rho0).  Pressures and densities are averaged over the last
 *                20% of the run (100 samples, TANK_SAMPLES): single
 *                particles of a weakly compressible fluid carry pressure
 *                noise of k |drho|, single steps of the divergence-free
 *                solver the breathing of the column within its tolerance.
 *   still_water  the same tank: its largest particle speed at the end
 *                against 0.01 sqrt(g H) (spurious currents).
 *   poiseuille   a channel between two parallel planes, periodic along the
 *                flow, driven by gravity g_x: the centre-line speed against
 *                g_x H^2 / (8 nu), nu = mu / rho0 (plane Poiseuille flow).
 *   taylor_green the vortex of a [block] taylor_green = U in a box periodic
 *                in x and y: the kinetic energy decays as exp(-16 pi^2 nu
 *                t / L^2); the rate fitted to ln E(t) gives the effective
 *                viscosity, compared with the set one.
 *   drop         a block of liquid without gravity, with surface tension,
 *                becomes a disc (a ball): the inward traction of the surface
 *                force per area of the disc (the curvature and the surface's
 *                delta function of sph_surface.c) and the mean pressure of
 *                the particles within R/2 of its centre, averaged over the
 *                last 20%, against Laplace's sigma / R (2D) or 2 sigma / R
 *                (3D), R the radius of the liquid's volume N m / rho0; and the ratio of
 *                the largest to the smallest distance of its surface
 *                particles (the band of sph_surface.c) from the centre.
 *   drop_oscillation  a drop without gravity ([block] with strain_rate S)
 *                settles at rest for DROP_SETTLE capillary times, then
 *                starts its n = 2 mode with the straining flow S (x, -y)
 *                (S (x, -y/2, -z/2) in 3D) about its centre: the period of
 *                its second moment I_xx - I_yy (I_xx - (I_yy + I_zz) / 2;
 *                verify_swings) against Rayleigh's 2 pi / omega, omega^2 =
 *                n (n - 1) (n + 2) sigma / (rho0 R^3) for a ball and its 2D
 *                counterpart n (n^2 - 1) sigma / (rho0 R^3) for a disc (a
 *                liquid cylinder); its decay rate as an effective viscosity
 *                against Lamb's damping of the mode.
 *   standing_wave  the first sloshing mode of a tank: the case gives the
 *                first block (length L, depth H, in a box container) the free
 *                surface y = H + A cos(pi x / L), A = H / 12, by removing the
 *                particles above it; the horizontal centre of mass then
 *                swings with the mode.  Its period (zero crossings) against
 *                linear theory, 2 pi / sqrt(g k tanh(k H)), k = pi / L; its
 *                decay rate gamma (a line through the log of the swings'
 *                extremes) as an effective viscosity gamma / (2 k^2), the
 *                bulk damping of a standing wave between free-slip walls
 *                (Lamb, Hydrodynamics, 1932, sec. 348), against the set one:
 *                the numerical viscosity of a free-surface flow.
 *   contact_angle  a 2D square of liquid on a plate ([collider] plane, normal
 *                +y) with surface tension and no gravity spreads or rounds:
 *                the angle of the circular cap with its area A and height H
 *                (cap_shape) over the last 20% of the run (180 degrees once it
 *                has left the plate), against Young's cos theta = 2 a - 1,
 *                the angle the colour model implies for adhesion a (a wall
 *                counted as a liquid fraction a), within 15 degrees.
 *   gravity_current  a 2D column of a viscous liquid (the first block,
 *                standing on the floor against the left wall of a box
 *                container whose friction is 1: no slip) spreads along the
 *                floor: its front at every frame, fitted over the second
 *                half of the run (verify_current_viscosity), as an
 *                effective viscosity against the block's, and the front at
 *                the end against Huppert's x_N (1982), A the liquid's area N
 *                m / rho0.
 *   dam_break    a column (the first block, twice as high as wide) collapses:
 *                its front at every frame against the experiments of
 *                Koshizuka and Oka and of Martin and Moyce (dambreak.h), the
 *                mean relative error of Z = front / L, as an absolute row.
 */
#include "fluid/verify.h"

#include <dirent.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_sf_gamma.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/dambreak.h"
#include "fluid/datadir.h"
#include "fluid/scene.h"
#include "fluid/sph.h"
#include "fluid/sph_scene.h"
#include "fluid/util.h"

#define SNAPSHOTS 10     /* averaged over the last 20% of the run */
/* the tanks' pressure fit: about one sample every three steps of the last
 * 20% (measured on hydrostatic_3d_dfsph: single steps of the divergence-
 * free solver scatter the interior pressure by 31% (standard deviation) as
 * the column breathes within max_density_error; ten snapshots then left the
 * bottom pressure 38% off where the average over 300 steps is 4% off) */
#define TANK_SAMPLES 100
/* the tanks' bottom pressure against rho0 g H: Mueller's weakly
 * compressible fluid within 2%, the divergence-free solver's within 1% */
#define TANK_BOTTOM 0.02
#define TANK_BOTTOM_DFSPH 0.01
/* the tanks' mean compression bound: DFSPH's default max_density_error */
#define TANK_COMPRESSION 1e-3
#define SAMPLES 100      /* kinetic energy samples (Taylor-Green) */
#define MIN_PAIR_FRACTION 0.25 /* documented bound: min_pair_distance / spacing */

/* How a row's error is taken (verify_row.absolute): relative to the
 * analytic value; as measured - analytic against an upper bound; as
 * |measured - analytic| in the quantity's own unit; as analytic - measured
 * against a lower bound (the analytic value is then the bound). */
enum { ROW_RELATIVE = 0, ROW_BOUND = 1, ROW_ABSOLUTE = 2, ROW_FLOOR = 3 };

static void row(struct verify_row *r, const char *name, const char *quantity, double measured,
                double analytic, double tol, int absolute)
{
    snprintf(r->name, sizeof r->name, "%s", name);
    snprintf(r->quantity, sizeof r->quantity, "%s", quantity);
    r->measured = measured;
    r->analytic = analytic;
    r->absolute = absolute;
    r->error = absolute == ROW_RELATIVE ? fabs(measured - analytic) / fabs(analytic)
               : absolute == ROW_BOUND  ? measured - analytic
               : absolute == ROW_FLOOR  ? analytic - measured
                                        : fabs(measured - analytic);
    r->tolerance = tol;
    r->pass = isfinite(r->error) && r->error <= tol;
}

static const struct collider *container(const struct sph *s)
{
    for (int c = 0; c < s->ncol; c++)
        if (s->col[c].shape == SHAPE_BOX && s->col[c].inside)
            return &s->col[c];
    return NULL;
}

/* Least squares p = a + b y over the interior particles of a tank: two
 * kernel radii from the side walls, the floor and the nominal free surface
 * H, where the kernel is whole.  (The rows next to a wall carry the
 * boundary's truncation error: measured on hydrostatic_2d_dfsph averaged
 * over 600 steps, the first row 1.73 times rho0 g depth and the second 0.85
 * times, with the rows above within 1.4%; the bottom pressure is the fit
 * extrapolated to the floor, as a wall pressure is in Adami et al. 2012.) */
static int fit_pressure(const struct sph *s, const struct collider *box, double H, double *a,
                        double *b, double *rho)
{
    const struct sph_particles *P = &s->P;
    double h = s->prm.h, sy = 0, sp = 0, syy = 0, syp = 0, sr = 0;
    int m = 0, dim = s->prm.dim;
    for (int i = 0; i < P->n; i++) {
        double x[3] = {P->x[i], P->y[i], P->z[i]};
        int in = x[1] < box->lo[1] + H - 2 * h && x[1] > box->lo[1] + 2 * h;
        for (int d = 0; d < dim; d++)
            if (d != 1)
                in &= x[d] > box->lo[d] + 2 * h && x[d] < box->hi[d] - 2 * h;
        if (!in)
            continue;
        sy += x[1], sp += P->p[i], syy += x[1] * x[1], syp += x[1] * P->p[i];
        sr += P->rho[i];
        m++;
    }
    if (m < 10)
        return -1;
    *b = (m * syp - sy * sp) / (m * syy - sy * sy);
    *a = (sp - *b * sy) / m;
    *rho = sr / m;
    return 0;
}

/* Worst over the submerged corners and edges (particles within 1.5 spacings
 * of two or more of the floor and side faces) of |mean rho / rho_hyd - 1|,
 * rho_hyd the density of the equation of state at the hydrostatic pressure
 * of the particle's depth (a weakly compressible column is denser at the
 * bottom by design: g H / c^2 of rho0). */
static double corner_error(const struct sph *s, const struct collider *box, double H, int *count)
{
    const struct sph_particles *P = &s->P;
    double band = 1.5 * s->prm.spacing, sum[64] = {0};
    int n[64] = {0}, dim = s->prm.dim;
    *count = 0;
    for (int i = 0; i < P->n; i++) {
        double x[3] = {P->x[i], P->y[i], P->z[i]};
        if (x[1] > box->lo[1] + H - 2 * s->prm.h)
            continue;
        unsigned mask = 0; /* faces: bit 2d (low) and 2d+1 (high); no top */
        int faces = 0;
        for (int d = 0; d < dim; d++) {
            if (x[d] - box->lo[d] < band)
                mask |= 1u << (2 * d), faces++;
            if (d != 1 && box->hi[d] - x[d] < band)
                mask |= 1u << (2 * d + 1), faces++;
        }
        if (faces < 2)
            continue;
        double p = s->prm.rho0 * fabs(s->prm.g[1]) * (box->lo[1] + H - x[1]);
        double rho_hyd = s->prm.solver == SPH_DFSPH ? s->prm.rho0 /* incompressible */
                         : s->prm.eos == EOS_GAS
                             ? s->prm.rho0 + p / s->prm.k
                             : s->prm.rho0 * pow(1 + p / s->prm.tait_B, 1 / SPH_TAIT_GAMMA);
        sum[mask] += P->rho[i] / rho_hyd;
        n[mask]++;
        (*count)++;
    }
    double worst = 0;
    for (int k = 0; k < 64; k++)
        if (n[k])
            worst = fmax(worst, fabs(sum[k] / n[k] - 1));
    return *count ? worst : NAN;
}

static int run_to(struct sph *s, double t, char *err, size_t cap)
{
    return sph_advance(s, t, err, cap) ? -1 : 0;
}

static int case_tank(const struct scene *sc, struct sph *s, int kind, struct verify_row *rows,
                     char *err, size_t cap)
{
    const char *name = sc->scene.name;
    const struct collider *box = container(s);
    if (!box) {
        snprintf(err, cap, "%s: [verify] case = %s needs a box container ([collider] shape = "
                           "box, inside = true)",
                 sc->path, kind == VERIFY_HYDROSTATIC ? "hydrostatic" : "still_water");
        return -2;
    }
    int dim = s->prm.dim;
    double area = 1, g = fabs(s->prm.g[1]), rho0 = s->prm.rho0;
    for (int d = 0; d < dim; d++)
        if (d != 1)
            area *= box->hi[d] - box->lo[d];
    double H = s->P.n * pow(s->prm.spacing, dim) / area;
    double T = sc->scene.duration, t0 = 0.8 * T;
    char q[96];
    if (kind == VERIFY_STILL_WATER) {
        if (run_to(s, T, err, cap))
            return -1;
        struct sph_stats st;
        sph_stats(s, NULL, NULL, &st);
        snprintf(q, sizeof q, "max speed after %g s (m/s), bound 0.01 sqrt(g H)", T);
        row(&rows[0], name, q, st.v_max, 0.0, 0.01 * sqrt(g * H), ROW_BOUND);
        return 1;
    }
    if (run_to(s, t0, err, cap))
        return -1;
    double sa = 0, sb = 0, srho = 0, corner = 0, comp = 0;
    int ncorner = 0, fits = 0;
    const int ns = TANK_SAMPLES;
    for (int k = 1; k <= ns; k++) {
        if (run_to(s, t0 + (T - t0) * k / ns, err, cap))
            return -1;
        sph_update_density(s);
        struct sph_stats st;
        sph_stats(s, NULL, NULL, &st);
        comp += st.compression_mean;
        double a, b, rho;
        if (fit_pressure(s, box, H, &a, &b, &rho) == 0) {
            sa += a + b * box->lo[1];
            sb += -b;
            srho += rho;
            fits++;
        }
        int c;
        double e = corner_error(s, box, H, &c);
        corner += isnan(e) ? 0 : e;
        ncorner = c;
    }
    /* dp/depth = rho g with the fitted particles' own density: a weakly
     * compressible column is denser than rho0 (by 2% on average at c = 10
     * m/s); the bottom pressure is the column's weight per area, rho0 g H,
     * whatever the compression */
    double rho_fit = fits ? srho / fits : rho0;
    snprintf(q, sizeof q, "slope of p(depth) (Pa/m) vs rho g, rho = %.5g (fitted particles)",
             rho_fit);
    row(&rows[0], name, q, fits ? sb / fits : NAN, rho_fit * g, 0.01, 0);
    snprintf(q, sizeof q, "bottom pressure (Pa) vs rho0 g H, H = %.4g m", H);
    /* issue 9's 2% for the weakly compressible fluid; the incompressible
     * solver's target is 1% (issue 10) */
    row(&rows[1], name, q, fits ? sa / fits : NAN, rho0 * g * H,
        s->prm.solver == SPH_DFSPH ? TANK_BOTTOM_DFSPH : TANK_BOTTOM, 0);
    snprintf(q, sizeof q, "corner/edge density / hydrostatic (kg/m^3, %d particles)", ncorner);
    row(&rows[2], name, q, rho0 * (1 + corner / ns), rho0, 0.02, 0);
    snprintf(q, sizeof q, "min_pair_distance / spacing (bound %.2f)", MIN_PAIR_FRACTION);
    double mp = s->min_pair_distance / s->prm.spacing;
    row(&rows[3], name, q, mp, MIN_PAIR_FRACTION, 0, ROW_FLOOR);
    /* how incompressible the column is (DFSPH: the solve's target), against
     * the 0.1% of a divergence-free solver at its default tolerance; a
     * weakly compressible column is compressed by about g H / (2 c^2) */
    snprintf(q, sizeof q, "mean compression max(rho - rho0, 0) / rho0, bound %g",
             TANK_COMPRESSION);
    row(&rows[4], name, q, comp / ns, 0.0, TANK_COMPRESSION, ROW_BOUND);
    return 5;
}

/* The liquid's front (sph_stats' front_x) at every frame of the run, t_k =
 * k / fps, into t and x (n of them, allocated; the caller frees both, also
 * on failure).  0, or -1 with err set when the run fails or memory runs out. */
static int sample_front(const struct scene *sc, struct sph *s, double **t, double **x, int *n,
                        char *err, size_t cap)
{
    *n = (int)floor(sc->scene.duration * sc->scene.fps + 1e-9) + 1;
    *t = fluid_alloc((size_t)*n, sizeof **t, "front");
    *x = fluid_alloc((size_t)*n, sizeof **x, "front");
    if (!*t || !*x) {
        snprintf(err, cap, "out of memory");
        return -1;
    }
    for (int k = 0; k < *n; k++) {
        (*t)[k] = k / sc->scene.fps;
        if (k && run_to(s, (*t)[k], err, cap))
            return -1;
        struct sph_stats st;
        sph_stats(s, NULL, NULL, &st);
        (*x)[k] = st.front_x;
    }
    return 0;
}

/* The dam break: the front sampled at the scene's frame rate against the
 * experiments (dambreak.h). */
static int case_dam_break(const struct scene *sc, struct sph *s, struct verify_row *rows,
                          char *err, size_t cap)
{
    struct dambreak_geometry geo;
    if (dambreak_geometry(sc, &geo, err, cap))
        return -2;
    if (fabs(geo.H / geo.L - 2) > 0.02) {
        snprintf(err, cap, "%s: [verify] case = dam_break: expected a column twice as high as "
                           "wide (the experiments' n^2 = 2), got %g x %g m",
                 sc->path, geo.L, geo.H);
        return -2;
    }
    double *t = NULL, *x = NULL;
    int n, rc = -1;
    if (sample_front(sc, s, &t, &x, &n, err, cap))
        goto done;
    int used[3];
    double e[3];
    dambreak_front_errors(&geo, t, x, n, e, used);
    char q[100];
    snprintf(q, sizeof q, "front vs Koshizuka and Oka 1996, mean of %d points", used[0]);
    row(&rows[0], sc->scene.name, q, e[0], 0.0, 0.03, ROW_BOUND);
    snprintf(q, sizeof q, "front vs Martin and Moyce 1952, %d points, raw", used[1]);
    row(&rows[1], sc->scene.name, q, e[1], 0.0, 0.03, ROW_BOUND);
    snprintf(q, sizeof q, "front vs Martin and Moyce 1952, %d points, their lead removed", used[2]);
    row(&rows[2], sc->scene.name, q, e[2], 0.0, 0.03, ROW_BOUND);
    rc = 3;
done:
    free(t);
    free(x);
    return rc;
}

static int case_poiseuille(const struct scene *sc, struct sph *s, struct verify_row *rows,
                           char *err, size_t cap)
{
    const struct collider *a = NULL, *b = NULL;
    for (int c = 0; c < s->ncol; c++)
        if (s->col[c].shape == SHAPE_PLANE && fabs(s->col[c].n[1]) == 1.0) {
            if (!a)
                a = &s->col[c];
            else if (!b && s->col[c].n[1] == -a->n[1])
                b = &s->col[c];
        }
    if (!a || !b || !s->prm.periodic[0]) {
        snprintf(err, cap, "%s: [verify] case = poiseuille needs two planes with normals +y and "
                           "-y and domain.periodic = x",
                 sc->path);
        return -2;
    }
    double y0 = a->n[1] > 0 ? a->d : b->d, y1 = a->n[1] > 0 ? -b->d : -a->d;
    double H = y1 - y0, yc = 0.5 * (y0 + y1), nu = s->prm.mu / s->prm.rho0, gx = s->prm.g[0];
    double T = sc->scene.duration, t0 = 0.8 * T, sum = 0;
    if (run_to(s, t0, err, cap))
        return -1;
    for (int k = 1; k <= SNAPSHOTS; k++) {
        if (run_to(s, t0 + (T - t0) * k / SNAPSHOTS, err, cap))
            return -1;
        double u = 0;
        int m = 0;
        for (int i = 0; i < s->P.n; i++)
            if (fabs(s->P.y[i] - yc) < s->prm.spacing) {
                u += s->P.vx[i];
                m++;
            }
        sum += m ? u / m : NAN;
    }
    char q[96];
    snprintf(q, sizeof q, "centre-line speed (m/s) vs g H^2 / (8 nu), nu = %g m^2/s", nu);
    row(&rows[0], sc->scene.name, q, sum / SNAPSHOTS, gx * H * H / (8 * nu), 0.03, 0);
    return 1;
}

/* The liquid's centre of mass and the radius of its volume. */
static void drop_centre(const struct sph *s, double c[3], double *R)
{
    const struct sph_particles *P = &s->P;
    c[0] = c[1] = c[2] = 0;
    for (int i = 0; i < P->n; i++)
        c[0] += P->x[i], c[1] += P->y[i], c[2] += P->z[i];
    for (int d = 0; d < 3; d++)
        c[d] /= P->n > 0 ? P->n : 1;
    double V = P->n * s->prm.mass / s->prm.rho0;
    *R = s->prm.dim == 3 ? cbrt(3 * V / (4 * M_PI)) : sqrt(V / M_PI);
}

static int drop_checks(const struct scene *sc, const struct sph *s, const char *name, char *err,
                       size_t cap)
{
    double g = sqrt(s->prm.g[0] * s->prm.g[0] + s->prm.g[1] * s->prm.g[1] +
                    s->prm.g[2] * s->prm.g[2]);
    if (!(s->prm.sigma > 0) || g != 0 || s->P.n < 10) {
        snprintf(err, cap, "%s: [verify] case = %s needs fluid.surface_tension > 0, scene.gravity "
                           "= 0 and a block of liquid",
                 sc->path, name);
        return -2;
    }
    return 0;
}

/* A drop that lost a tenth of its n0 particles (they left the domain) is
 * not one drop: say so in err (-1), else 0. */
static int drop_shed(const struct sph *s, int n0, const char *what, char *err, size_t cap)
{
    if (s->P.n >= n0 - n0 / 10)
        return 0;
    snprintf(err, cap, "the drop shed %d of its %d particles by t = %.3g s (they left the "
                       "domain): no %s to measure",
             n0 - s->P.n, n0, s->t, what);
    return -1;
}

/* The surface force's inward traction on a drop centred at c, from the last
 * force pass: sum_i m a_i . (c - x_i) / |c - x_i| over the band (N/m in
 * 2D, N in 3D; per area of the circle or sphere of radius R it is the jump
 * the force supports). */
static double surface_traction(const struct sph *s, const double c[3])
{
    const struct sph_particles *P = &s->P;
    const int dim = s->prm.dim;
    double F = 0;
    for (int i = 0; i < P->n; i++) {
        const double *n = s->surf.n + 3 * i;
        if (!(s->surf.band[i] > 0))
            continue;
        double dx = c[0] - P->x[i], dy = c[1] - P->y[i], dz = dim == 3 ? c[2] - P->z[i] : 0;
        double r = sqrt(dx * dx + dy * dy + dz * dz), a = s->prm.sigma * s->surf.kappa[i] /
                                                            (P->rho[i] * s->surf.band[i]);
        if (r > 0)
            F += s->prm.mass * a * (n[0] * dx + n[1] * dy + n[2] * dz) / r;
    }
    return F;
}

static int case_drop(const struct scene *sc, struct sph *s, struct verify_row *rows, char *err,
                     size_t cap)
{
    if (drop_checks(sc, s, "drop", err, cap))
        return -2;
    const struct sph_particles *P = &s->P;
    const int dim = s->prm.dim, n0 = P->n;
    double T = sc->scene.duration, t0 = 0.8 * T, psum = 0, fsum = 0, c[3], R = 0;
    if (run_to(s, t0, err, cap))
        return -1;
    for (int k = 1; k <= SNAPSHOTS; k++) {
        if (run_to(s, t0 + (T - t0) * k / SNAPSHOTS, err, cap) ||
            drop_shed(s, n0, "drop at rest", err, cap))
            return -1;
        drop_centre(s, c, &R);
        double p = 0;
        int m = 0;
        for (int i = 0; i < P->n; i++) {
            double dx = P->x[i] - c[0], dy = P->y[i] - c[1], dz = dim == 3 ? P->z[i] - c[2] : 0;
            if (dx * dx + dy * dy + dz * dz < 0.25 * R * R)
                p += P->p[i], m++;
        }
        psum += m ? p / m : NAN;
        fsum += surface_traction(s, c);
    }
    /* the surface: the outer particles of the band of the last force pass */
    double rmin = HUGE_VAL, rmax = 0;
    for (int i = 0; i < P->n; i++) {
        if (!(s->surf.band[i] > 0)) /* band[i] > 0: in the band */
            continue;
        /* the outermost layer: its normal points away from the centre */
        double dx = P->x[i] - c[0], dy = P->y[i] - c[1], dz = dim == 3 ? P->z[i] - c[2] : 0;
        double r = sqrt(dx * dx + dy * dy + dz * dz);
        if (r < R - 1.5 * s->prm.spacing)
            continue;
        rmin = fmin(rmin, r), rmax = fmax(rmax, r);
    }
    double area = dim == 3 ? 4 * M_PI * R * R : 2 * M_PI * R;
    double jump = (dim - 1) * s->prm.sigma / R;
    char q[128];
    snprintf(q, sizeof q, "surface force per area (Pa) vs %ssigma / R, R = %.4g m, sigma = %g N/m",
             dim == 3 ? "2 " : "", R, s->prm.sigma);
    row(&rows[0], sc->scene.name, q, fsum / SNAPSHOTS / area, jump, 0.15, 0);
    snprintf(q, sizeof q, "Laplace pressure: mean p within R / 2 (Pa) vs %ssigma / R",
             dim == 3 ? "2 " : "");
    row(&rows[1], sc->scene.name, q, psum / SNAPSHOTS, jump, 0.15, 0);
    row(&rows[2], sc->scene.name, "roundness: largest / smallest surface radius - 1",
        rmax > 0 ? rmax / rmin - 1 : NAN, 0, 0.1, ROW_BOUND);
    return 3;
}

/* capillary times an oscillating drop settles at rest before its mode starts */
#define DROP_SETTLE 4

struct verify_swings verify_swings(const double *t, const double *d, int n)
{
    struct verify_swings w = {0, 0, NAN, NAN};
    double amax = 0;
    for (int k = 0; k < n; k++)
        amax = fmax(amax, fabs(d[k]));
    const double th = VERIFY_SWING_HYSTERESIS * amax;
    double t_first = NAN, t_last = NAN, tz = NAN, ext = 0, t_ext = 0;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int side = 0; /* +1 / -1: the side the signal has last gone past th on */
    for (int k = 0; k < n; k++) {
        if (k && (d[k] > 0) != (d[k - 1] > 0)) /* the latest zero, interpolated */
            tz = t[k] - (t[k] - t[k - 1]) * d[k] / (d[k] - d[k - 1]);
        int now = d[k] > th ? 1 : d[k] < -th ? -1 : 0;
        if (now && now != side) {
            if (side) { /* a swing ended at tz: its extreme joins the fit */
                if (w.crossings) {
                    double y = log(fabs(ext));
                    sx += t_ext, sy += y, sxx += t_ext * t_ext, sxy += t_ext * y;
                    w.extremes++;
                } else {
                    t_first = tz;
                }
                t_last = tz;
                w.crossings++;
            }
            side = now, ext = 0;
        }
        if (side && fabs(d[k]) > fabs(ext))
            ext = d[k], t_ext = t[k];
    }
    if (w.crossings >= 3)
        w.period = 2 * (t_last - t_first) / (w.crossings - 1);
    if (w.extremes >= 2)
        w.gamma = -(w.extremes * sxy - sx * sy) / (w.extremes * sxx - sx * sx);
    return w;
}

/* the velocities of every particle to 0 */
static void stop_all(struct sph *s)
{
    struct sph_particles *P = &s->P;
    memset(P->vx, 0, (size_t)P->n * sizeof *P->vx);
    memset(P->vy, 0, (size_t)P->n * sizeof *P->vy);
    memset(P->vz, 0, (size_t)P->n * sizeof *P->vz);
}

static int case_drop_oscillation(const struct scene *sc, struct sph *s, struct verify_row *rows,
                                 char *err, size_t cap)
{
    if (drop_checks(sc, s, "drop_oscillation", err, cap))
        return -2;
    const double S = sc->blocks[0].strain_rate;
    if (!(S != 0) || sc->nblocks != 1) {
        snprintf(err, cap, "%s: [verify] case = drop_oscillation needs one [block] with "
                           "strain_rate != 0 (the n = 2 mode it starts)",
                 sc->path);
        return -2;
    }
    struct sph_particles *P = &s->P;
    const int dim = s->prm.dim;
    double T = sc->scene.duration, c[3], R = 0;
    drop_centre(s, c, &R);
    const double tc = sqrt(s->prm.rho0 * R * R * R / s->prm.sigma); /* the capillary time */
    /* The lattice's staircase surface holds about a hundred times the mode's
     * energy (its excess perimeter times sigma): let it relax at rest first,
     * stopping every particle 50 times a capillary time, then start the mode
     * with the block's straining flow about the drop's centre. */
    const int settle = 50 * DROP_SETTLE;
    stop_all(s);
    for (int k = 1; k <= settle; k++) {
        if (run_to(s, DROP_SETTLE * tc * k / settle, err, cap))
            return -1;
        stop_all(s);
    }
    const double t0 = DROP_SETTLE * tc;
    drop_centre(s, c, &R);
    sph_add_strain(s, 0, c, S); /* onto the stopped particles */
    const int samples = 50 * (int)ceil(T / tc), n0 = P->n;
    double *t = fluid_alloc(2 * (size_t)(samples + 1), sizeof *t, "the drop's moment series");
    if (!t) {
        snprintf(err, cap, "out of memory");
        return -1;
    }
    double *d = t + samples + 1;
    for (int k = 0; k <= samples; k++) {
        t[k] = T * k / samples;
        if (k && run_to(s, t0 + t[k], err, cap)) {
            free(t);
            return -1;
        }
        if (drop_shed(s, n0, "oscillation", err, cap)) {
            free(t);
            return -1;
        }
        drop_centre(s, c, &R);
        /* the n = 2 moment about x: I_xx - I_yy in 2D, I_xx - (I_yy + I_zz) / 2 in 3D */
        double ixx = 0, iyz = 0;
        for (int i = 0; i < P->n; i++) {
            double dy = P->y[i] - c[1], dz = dim == 3 ? P->z[i] - c[2] : 0;
            ixx += (P->x[i] - c[0]) * (P->x[i] - c[0]);
            iyz += dim == 3 ? 0.5 * (dy * dy + dz * dz) : dy * dy;
        }
        d[k] = (ixx - iyz) / P->n;
    }
    struct verify_swings w = verify_swings(t, d, samples + 1);
    free(t);
    double n = 2, w2 = dim == 3 ? n * (n - 1) * (n + 2) : n * (n * n - 1);
    double period = 2 * M_PI / sqrt(w2 * s->prm.sigma / (s->prm.rho0 * R * R * R));
    char q[128];
    snprintf(q, sizeof q, "n = 2 period (s) vs Rayleigh's, R = %.4g m, %d zero crossings", R,
             w.crossings);
    row(&rows[0], sc->scene.name, q, w.period, period, 0.10, 0);
    /* The viscous damping of the mode's amplitude, for a weak viscosity
     * (Lamb, Hydrodynamics, 1932, sec. 355): gamma = (n - 1)(2 n + 1) nu / R^2
     * for a ball, 2 n (n - 1) nu / R^2 for a liquid cylinder; so the fitted
     * decay is an effective viscosity, the numerics' beside the set one. */
    double nu = s->prm.mu / s->prm.rho0, per = dim == 3 ? (n - 1) * (2 * n + 1) : 2 * n * (n - 1);
    snprintf(q, sizeof q, "effective viscosity gamma R^2 / %g (m^2/s) vs set nu, %d swings", per,
             w.extremes);
    row(&rows[1], sc->scene.name, q, w.gamma * R * R / per, nu, 0.10, 0);
    return 2;
}

/* standing_wave (see the top): the surface the case cuts */
struct wave_cut {
    double x0, L, top, A;
};

static int below_wave(const struct sph *s, const double x[3], const void *ctx)
{
    (void)s;
    const struct wave_cut *w = ctx;
    return x[1] < w->top + w->A * cos(M_PI * (x[0] - w->x0) / w->L);
}

static int case_standing_wave(const struct scene *sc, struct sph *s, struct verify_row *rows,
                              char *err, size_t cap)
{
    const struct collider *box = container(s);
    if (!box || sc->nblocks < 1 || !(s->prm.g[1] < 0) || s->prm.g[0] != 0) {
        snprintf(err, cap, "%s: [verify] case = standing_wave needs a [block] in a box container "
                           "([collider] shape = box, inside = true) and gravity along -y",
                 sc->path);
        return -2;
    }
    const double *lo = sc->blocks[0].min, *hi = sc->blocks[0].max;
    const double L = hi[0] - lo[0], H = hi[1] - box->lo[1], g = -s->prm.g[1];
    if (!(L > 0) || !(H > 0) || fabs(lo[0] - box->lo[0]) > s->prm.spacing ||
        fabs(hi[0] - box->hi[0]) > s->prm.spacing) {
        snprintf(err, cap, "%s: [verify] case = standing_wave: expected the first block to span "
                           "the box along x (the tank's length) and stand on its floor",
                 sc->path);
        return -2;
    }
    const struct wave_cut cut = {lo[0], L, hi[1], H / 12};
    sph_filter(s, 0, below_wave, &cut);
    const struct sph_particles *P = &s->P;
    const double k = M_PI / L, omega = sqrt(g * k * tanh(k * H)), period = 2 * M_PI / omega;
    const double T = sc->scene.duration, xm = lo[0] + 0.5 * L;
    const int samples = (int)ceil(100 * T / period); /* 100 a period */
    double *t = fluid_alloc(2 * (size_t)(samples + 1), sizeof *t, "the wave's series");
    if (!t) {
        snprintf(err, cap, "out of memory");
        return -1;
    }
    double *d = t + samples + 1;
    for (int j = 0; j <= samples; j++) {
        t[j] = T * j / samples;
        if (j && run_to(s, t[j], err, cap)) {
            free(t);
            return -1;
        }
        double xc = 0;
        for (int i = 0; i < P->n; i++)
            xc += P->x[i];
        d[j] = P->n ? xc / P->n - xm : 0;
    }
    struct verify_swings w = verify_swings(t, d, samples + 1);
    free(t);
    char q[128];
    snprintf(q, sizeof q, "mode 1 period (s) vs 2 pi / sqrt(g k tanh(k H)), L = %.3g m, H = %.3g m, "
                          "%d zero crossings",
             L, H, w.crossings);
    row(&rows[0], sc->scene.name, q, w.period, period, 0.03, 0);
    double nu = s->prm.mu / s->prm.rho0;
    snprintf(q, sizeof q, "effective viscosity gamma / (2 k^2) (m^2/s) vs set nu, %d swings",
             w.extremes);
    row(&rows[1], sc->scene.name, q, w.gamma / (2 * k * k), nu, 0.10, 0);
    return 2;
}

/* A circular cap of contact angle theta (through the liquid), radius R:
 * height H = R (1 - cos theta), area A = R^2 (theta - sin theta cos theta),
 * so A / H^2 = (theta - sin theta cos theta) / (1 - cos theta)^2, falling
 * from infinity (theta -> 0) to pi / 4 (a disc, theta = pi). */
static double cap_shape(double theta, void *p)
{
    double c = cos(theta), q = *(const double *)p;
    return (theta - sin(theta) * c) / ((1 - c) * (1 - c)) - q;
}

/* Some liquid within 1.5 spacings of the plate (a plane y = d). */
static int touching_plate(const struct sph *s, const struct collider *plate)
{
    for (int i = 0; i < s->P.n; i++)
        if (s->P.y[i] - plate->d < 1.5 * s->prm.spacing)
            return 1;
    return 0;
}

/* contact_angle (see the top): the angle of the circular cap with the
 * liquid's area A (particles times spacing^2) and height H above the plate
 * (the highest particle plus half a spacing), the drop-shape reading that
 * needs no contact width (which the particles resolve only to a spacing,
 * and which a cap near 180 degrees hardly has); 180 degrees once the
 * liquid has left the plate (no particle within 1.5 spacings of it) or is
 * as tall as a disc of its area. */
static double cap_angle(const struct sph *s, const struct collider *plate)
{
    const struct sph_particles *P = &s->P;
    const double sp = s->prm.spacing, y0 = plate->d;
    double top = -HUGE_VAL;
    for (int i = 0; i < P->n; i++)
        top = fmax(top, P->y[i]);
    if (!touching_plate(s, plate))
        return 180.0;
    double H = top + 0.5 * sp - y0, q = P->n * sp * sp / (H * H);
    if (!(q > M_PI / 4))
        return 180.0;
    gsl_function F = {cap_shape, &q};
    const double lo = 1e-3, hi = M_PI;
    if (cap_shape(lo, &q) <= 0)
        return lo * 180.0 / M_PI;
    double theta;
    if (util_root_brent(&F, lo, hi, 0, 1e-10, 100, &theta))
        return NAN;
    return theta * 180.0 / M_PI;
}

static int case_contact_angle(const struct scene *sc, struct sph *s, struct verify_row *rows,
                              char *err, size_t cap)
{
    const struct collider *plate = NULL;
    for (int c = 0; c < s->ncol && !plate; c++)
        if (s->col[c].shape == SHAPE_PLANE && s->col[c].n[1] > 0.999999)
            plate = &s->col[c];
    if (drop_checks(sc, s, "contact_angle", err, cap))
        return -2;
    if (!plate || s->prm.dim != 2) {
        snprintf(err, cap, "%s: [verify] case = contact_angle needs dim = 2 and a [collider] "
                           "shape = plane with normal = 0 1 (the plate)",
                 sc->path);
        return -2;
    }
    const double T = sc->scene.duration, t0 = 0.8 * T, a = plate->adhesion;
    const int n0 = s->P.n;
    if (run_to(s, t0, err, cap))
        return -1;
    double sum = 0;
    for (int k = 1; k <= SNAPSHOTS; k++) {
        if (run_to(s, t0 + (T - t0) * k / SNAPSHOTS, err, cap))
            return -1;
        /* the cap's area is its particles': a drop on the plate that lost
         * some (a film that ran off its end, a splash) has no angle to
         * read; one that left the plate reads 180 degrees, wherever it went */
        if (touching_plate(s, plate) && drop_shed(s, n0, "contact angle", err, cap))
            return -1;
        sum += cap_angle(s, plate);
    }
    /* the colour model's Young: a wall of adhesion a counts as a liquid
     * fraction a, so sigma_sv - sigma_sl = sigma (2 a - 1) */
    double young = acos(fmax(-1.0, fmin(1.0, 2 * a - 1))) * 180.0 / M_PI;
    char q[128];
    snprintf(q, sizeof q, "contact angle (deg), adhesion %g, vs Young's cos theta = 2 a - 1", a);
    row(&rows[0], sc->scene.name, q, sum / SNAPSHOTS, young, 15.0, ROW_ABSOLUTE);
    return 1;
}

double verify_huppert_eta(void)
{
    double I = 0.5 * sqrt(M_PI) * gsl_sf_gamma(4.0 / 3.0) / gsl_sf_gamma(11.0 / 6.0);
    return pow(cbrt(10.0 / 3.0) / I, 0.6);
}

double verify_current_viscosity(const double *t, const double *x, int n, double A, double g,
                                double t_from, double *t_origin)
{
    double st_ = 0, sy = 0, stt = 0, sty = 0;
    int m = 0;
    for (int k = 0; k < n; k++) {
        if (!(t[k] >= t_from) || !isfinite(x[k]))
            continue;
        double y = pow(x[k], 5);
        st_ += t[k], sy += y, stt += t[k] * t[k], sty += t[k] * y;
        m++;
    }
    double det = m * stt - st_ * st_;
    if (m < 3 || !(det > 0))
        return NAN;
    double slope = (m * sty - st_ * sy) / det, icpt = (sy - slope * st_) / m;
    if (t_origin)
        *t_origin = -icpt / slope;
    return pow(verify_huppert_eta(), 5) * g * A * A * A / (3 * slope);
}

static int case_gravity_current(const struct scene *sc, struct sph *s, struct verify_row *rows,
                                char *err, size_t cap)
{
    const struct collider *box = container(s);
    if (s->prm.dim != 2 || sc->nblocks < 1 || !box || !(sc->scene.gravity[1] < 0) ||
        sc->scene.gravity[0] != 0 || fabs(sc->blocks[0].min[0] - box->lo[0]) > 1e-9 ||
        fabs(sc->blocks[0].min[1] - box->lo[1]) > 1e-9 || !(box->friction == 1)) {
        snprintf(err, cap, "%s: [verify] case = gravity_current needs dim = 2, gravity along "
                           "-y, a box container with friction = 1 (no slip) and a [block] in "
                           "its lower left corner",
                 sc->path);
        return -2;
    }
    const struct scene_block *b = &sc->blocks[0];
    double mu = isnan(b->viscosity) ? s->prm.mu : b->viscosity, nu = mu / s->prm.rho0;
    double A = s->P.n * s->prm.mass / s->prm.rho0, g = -sc->scene.gravity[1], x0 = box->lo[0];
    double *t = NULL, *x = NULL;
    int n, rc = -1;
    if (sample_front(sc, s, &t, &x, &n, err, cap))
        goto done;
    for (int k = 0; k < n; k++)
        x[k] -= x0; /* from the wall */
    if (!(x0 + x[n - 1] < box->hi[0] - 2 * s->prm.h)) {
        snprintf(err, cap, "the current reached the far wall by t = %g s: no free front to "
                           "measure (a longer tank or a shorter run)",
                 t[n - 1]);
        goto done;
    }
    double nu_eff = verify_current_viscosity(t, x, n, A, g, 0.5 * t[n - 1], NULL);
    double xN = verify_huppert_eta() * pow(g * A * A * A * t[n - 1] / (3 * nu), 0.2);
    char q[128];
    snprintf(q, sizeof q, "effective viscosity (m^2/s) from x_N^5 vs t over t >= %g s, vs "
                          "set nu (Huppert 1982)", 0.5 * t[n - 1]);
    row(&rows[0], sc->scene.name, q, nu_eff, nu, 0.10, ROW_RELATIVE);
    snprintf(q, sizeof q, "front at t = %g s (m) vs Huppert's 1.411 (g A^3 t / 3 nu)^(1/5), "
                          "A = %.3g m^2", t[n - 1], A);
    row(&rows[1], sc->scene.name, q, x[n - 1], xN, 0.02, ROW_RELATIVE);
    rc = 2;
done:
    free(t);
    free(x);
    return rc;
}

static int case_taylor_green(const struct scene *sc, struct sph *s, struct verify_row *rows,
                             char *err, size_t cap)
{
    if (!s->prm.periodic[0] || !s->prm.periodic[1] || sc->nblocks < 1 ||
        !(sc->blocks[0].taylor_green > 0)) {
        snprintf(err, cap, "%s: [verify] case = taylor_green needs domain.periodic = x y and a "
                           "[block] with taylor_green > 0",
                 sc->path);
        return -2;
    }
    double L = sc->blocks[0].max[0] - sc->blocks[0].min[0], nu = s->prm.mu / s->prm.rho0;
    double T = sc->scene.duration, st_ = 0, sl = 0, stt = 0, stl = 0;
    int m = 0;
    for (int k = 0; k <= SAMPLES; k++) {
        double t = T * k / SAMPLES;
        if (k && run_to(s, t, err, cap))
            return -1;
        struct sph_stats st;
        sph_stats(s, NULL, NULL, &st);
        if (!(st.kinetic_energy > 0))
            break;
        double l = log(st.kinetic_energy);
        st_ += t, sl += l, stt += t * t, stl += t * l;
        m++;
    }
    double rate = -(m * stl - st_ * sl) / (m * stt - st_ * st_);
    double nu_eff = rate * L * L / (16 * M_PI * M_PI);
    char q[96];
    snprintf(q, sizeof q, "effective viscosity / set (nu = %g m^2/s, alpha = %g)", nu,
             s->prm.alpha);
    row(&rows[0], sc->scene.name, q, nu_eff / nu, 1.0, 0.10, 0);
    return 1;
}

int verify_scene(const char *path, const char *const *sets, int nsets, struct verify_row *rows,
                 int cap, char *err, size_t errcap)
{
    if (cap < VERIFY_MAX_ROWS) {
        snprintf(err, errcap, "verify_scene: room for %d rows needed", VERIFY_MAX_ROWS);
        return -2;
    }
    struct scene *sc = fluid_alloc(1, sizeof *sc, "scene");
    if (!sc) {
        snprintf(err, errcap, "out of memory");
        return -1;
    }
    struct scene_error se;
    int rc = -2;
    struct sph *s = NULL;
    if (scene_load(sc, path, sets, nsets, &se)) {
        snprintf(err, errcap, "%s", se.msg);
        goto done;
    }
    if (sc->scene.kind != SCENE_SPH || sc->verify.kind == VERIFY_NONE) {
        snprintf(err, errcap, "%s: [verify] case: expected a verification case (hydrostatic | "
                              "still_water | poiseuille | taylor_green | dam_break | drop | "
                              "drop_oscillation | standing_wave | contact_angle | "
                              "gravity_current), got none",
                 path);
        goto done;
    }
    int bad_scene;
    s = sph_create_from_scene(sc, err, errcap, &bad_scene);
    if (!s) {
        rc = bad_scene ? -2 : -1;
        goto done;
    }
    switch (sc->verify.kind) {
    case VERIFY_HYDROSTATIC:
    case VERIFY_STILL_WATER:
        rc = case_tank(sc, s, sc->verify.kind, rows, err, errcap);
        break;
    case VERIFY_POISEUILLE:
        rc = case_poiseuille(sc, s, rows, err, errcap);
        break;
    case VERIFY_TAYLOR_GREEN:
        rc = case_taylor_green(sc, s, rows, err, errcap);
        break;
    case VERIFY_DAM_BREAK:
        rc = case_dam_break(sc, s, rows, err, errcap);
        break;
    case VERIFY_DROP:
        rc = case_drop(sc, s, rows, err, errcap);
        break;
    case VERIFY_DROP_OSCILLATION:
        rc = case_drop_oscillation(sc, s, rows, err, errcap);
        break;
    case VERIFY_STANDING_WAVE:
        rc = case_standing_wave(sc, s, rows, err, errcap);
        break;
    case VERIFY_CONTACT_ANGLE:
        rc = case_contact_angle(sc, s, rows, err, errcap);
        break;
    case VERIFY_GRAVITY_CURRENT:
        rc = case_gravity_current(sc, s, rows, err, errcap);
        break;
    }
done:
    sph_destroy(s);
    free(sc);
    return rc;
}

void verify_print(FILE *fp, const struct verify_row *rows, int n)
{
    fprintf(fp, "| case | quantity | measured | analytic | error | tolerance | pass |\n"
                "| --- | --- | --- | --- | --- | --- | --- |\n");
    for (int i = 0; i < n; i++) {
        const struct verify_row *r = &rows[i];
        char e[32], t[32];
        if (isnan(r->measured) && isnan(r->analytic)) { /* a run that failed */
            fprintf(fp, "| %s | %s | - | - | - | - | FAIL |\n", r->name, r->quantity);
            continue;
        }
        if (r->absolute) {
            snprintf(e, sizeof e, "%.3g", r->error);
            snprintf(t, sizeof t, "<= %.3g", r->tolerance);
        } else {
            snprintf(e, sizeof e, "%.2f%%", 100 * r->error);
            snprintf(t, sizeof t, "%.3g%%", 100 * r->tolerance);
        }
        fprintf(fp, "| %s | %s | %.5g | %.5g | %s | %s | %s |\n", r->name, r->quantity,
                r->measured, r->analytic, e, t, r->pass ? "pass" : "FAIL");
    }
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int verify_main(int argc, char **argv)
{
    const char *sets[65], *files[64];
    int nsets = 0, nfiles = 0;
    char *owned[64];
    int nowned = 0;
    /* --solver: each case with the scene's own solver (none), one, or both */
    const char *solvers[2] = {NULL, NULL};
    int nsolvers = 1;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--set") && i + 1 < argc && nsets < 64)
            sets[nsets++] = argv[++i];
        else if (!strcmp(argv[i], "--solver") && i + 1 < argc) {
            const char *v = argv[++i];
            if (!strcmp(v, "both")) {
                solvers[0] = "mueller", solvers[1] = "dfsph", nsolvers = 2;
            } else if (!strcmp(v, "mueller") || !strcmp(v, "dfsph")) {
                solvers[0] = v, nsolvers = 1;
            } else {
                fprintf(stderr, "fluid verify: --solver: expected mueller, dfsph or both, got "
                                "\"%s\"\n",
                        v);
                for (int k = 0; k < nowned; k++)
                    free(owned[k]);
                return 2;
            }
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "fluid verify: unknown option %s\n(see fluid --help)\n", argv[i]);
            return 2;
        } else if (nowned < 64) {
            char found[1024];
            if (datadir_find(DATADIR_SCENE, argv[i], found, sizeof found) ||
                !(owned[nowned] = strdup(found))) {
                for (int k = 0; k < nowned; k++)
                    free(owned[k]);
                return 2;
            }
            files[nfiles++] = owned[nowned++];
        }
    }
    if (nfiles == 0) {
        char dir[1100];
        DIR *d = NULL;
        if (util_path(dir, sizeof dir, "%s/scenes/verification", datadir_path()) == 0)
            d = opendir(dir);
        if (!d) {
            fprintf(stderr, "fluid verify: cannot open %s (set FLUID_DATADIR, or name the "
                            "scenes)\n",
                    dir);
            return 2;
        }
        struct dirent *e;
        while ((e = readdir(d)) && nowned < 64) {
            size_t l = strlen(e->d_name);
            if (l > 6 && !strcmp(e->d_name + l - 6, ".scene")) {
                char *p = malloc(strlen(dir) + l + 2);
                if (!p)
                    break;
                sprintf(p, "%s/%s", dir, e->d_name);
                owned[nowned++] = p;
            }
        }
        closedir(d);
        qsort(owned, (size_t)nowned, sizeof *owned, cmp_str);
        for (int i = 0; i < nowned; i++)
            files[nfiles++] = owned[i];
    }
    struct verify_row *all =
        fluid_alloc((size_t)nfiles * (size_t)nsolvers * VERIFY_MAX_ROWS, sizeof *all, "rows");
    int nrows = 0, status = 0, passed[2] = {0, 0}, counted[2] = {0, 0};
    for (int f = 0; f < nfiles && all; f++)
        for (int v = 0; v < nsolvers; v++) {
            char err[768], solver_set[32];
            double t0 = util_now();
            int ns = nsets;
            if (solvers[v]) {
                snprintf(solver_set, sizeof solver_set, "fluid.solver=%s", solvers[v]);
                sets[ns++] = solver_set;
            }
            fprintf(stderr, "fluid verify: %s%s%s ...\n", files[f], solvers[v] ? " with " : "",
                    solvers[v] ? solvers[v] : "");
            struct verify_row *r = all + nrows;
            int n = verify_scene(files[f], sets, ns, r, VERIFY_MAX_ROWS, err, sizeof err);
            if (n == -1) {
                /* a run that failed is a row that failed, shown, not left out */
                fprintf(stderr, "%s\n", err);
                memset(r, 0, sizeof *r);
                const char *base = strrchr(files[f], '/');
                snprintf(r->name, sizeof r->name, "%.40s", base ? base + 1 : files[f]);
                char *dot = strstr(r->name, ".scene");
                if (dot)
                    *dot = '\0';
                snprintf(r->quantity, sizeof r->quantity, "the run failed: %.110s", err);
                r->measured = r->analytic = r->error = NAN;
                n = 1;
            } else if (n < 0) {
                fprintf(stderr, "%s\n", err);
                status = 2;
                continue;
            } else {
                fprintf(stderr, "fluid verify: %s: %.1f s\n", files[f], util_now() - t0);
            }
            for (int k = 0; k < n && solvers[v]; k++) {
                size_t l = strlen(r[k].name);
                snprintf(r[k].name + l, sizeof r[k].name - l, " [%s]", solvers[v]);
            }
            for (int k = 0; k < n; k++) {
                status = r[k].pass || status == 2 ? status : 1;
                passed[v] += r[k].pass;
            }
            counted[v] += n;
            nrows += n;
        }
    if (all)
        verify_print(stdout, all, nrows);
    fflush(stdout); /* the table, then its count */
    if (all && nsolvers == 2)
        fprintf(stderr, "fluid verify: %d of %d rows pass (mueller %d of %d, dfsph %d of %d)\n",
                passed[0] + passed[1], nrows, passed[0], counted[0], passed[1], counted[1]);
    else if (all)
        fprintf(stderr, "fluid verify: %d of %d rows pass\n", passed[0], nrows);
    free(all);
    for (int i = 0; i < nowned; i++)
        free(owned[i]);
    return status;
}
