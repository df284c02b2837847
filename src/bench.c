/*
 * bench.c - `fluid bench`: throughput of the SPH core.
 *
 * The case: a dam-break block of N particles at rest spacing (s = 1 cm,
 * h = 2 s) at the left of a box container twice as long, under gravity, gas
 * EOS k = 2000 m^2/s^2, artificial viscosity 0.1 (the scenes' default), fixed dt = 0.25 h / c.  Two warm-up steps are not
 * timed.  Reported: particle-steps per second (N x steps / the time of the
 * timed steps), mean neighbours per particle, ms per step of each phase,
 * heap bytes per particle.
 */
#include "fluid/bench.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/scene.h"
#include "fluid/sph.h"
#include "fluid/util.h"

static int arg_int(const char *opt, const char *v, int lo, int hi, int *out)
{
    char *end;
    long x = strtol(v, &end, 10);
    if (!*v || *end || x < lo || x > hi) {
        fprintf(stderr, "fluid bench: %s: expected an integer in %d..%d, got \"%s\"\n", opt, lo,
                hi, v);
        return -1;
    }
    *out = (int)x;
    return 0;
}

int bench_main(int argc, char **argv)
{
    int dim = 3, particles = 100000, steps = 50, threads = 0, brute = 0, json = 0, dfsph = 0;
    int cheb = 0, solve_opts = 0; /* dfsph: the density solve's options given */
    double tol = 1e-3;            /* dfsph: max_density_error, the key's default */
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--json")) {
            json = 1;
            continue;
        }
        if (!v) {
            fprintf(stderr, "fluid bench: unknown option or missing value: %s\n", a);
            return 2;
        }
        int rc = 0;
        if (!strcmp(a, "--dim")) rc = arg_int(a, v, 2, 3, &dim);
        else if (!strcmp(a, "--particles")) rc = arg_int(a, v, 8, 20000000, &particles);
        else if (!strcmp(a, "--steps")) rc = arg_int(a, v, 1, 1000000, &steps);
        else if (!strcmp(a, "--threads")) rc = arg_int(a, v, 1, 1024, &threads);
        else if (!strcmp(a, "--solver")) {
            if (!strcmp(v, "dfsph")) dfsph = 1;
            else if (strcmp(v, "mueller")) rc = -1, fprintf(stderr, "fluid bench: --solver: expected mueller or dfsph, got %s\n", v);
        } else if (!strcmp(a, "--solve-acceleration")) {
            solve_opts = 1;
            if (!strcmp(v, "chebyshev")) cheb = 1;
            else if (strcmp(v, "none")) rc = -1, fprintf(stderr, "fluid bench: --solve-acceleration: expected none or chebyshev, got %s\n", v);
        } else if (!strcmp(a, "--max-density-error")) {
            char *end;
            solve_opts = 1;
            tol = strtod(v, &end);
            if (!*v || *end || !(tol > 0 && tol <= 0.5))
                rc = -1, fprintf(stderr, "fluid bench: --max-density-error: expected a number > 0 and <= 0.5, got \"%s\"\n", v);
        } else if (!strcmp(a, "--neighbours")) {
            if (!strcmp(v, "brute")) brute = 1;
            else if (strcmp(v, "grid")) rc = -1, fprintf(stderr, "fluid bench: --neighbours: expected grid or brute\n");
        } else {
            fprintf(stderr, "fluid bench: unknown option %s (see fluid --help)\n", a);
            return 2;
        }
        if (rc)
            return 2;
        i++;
    }
    if (solve_opts && !dfsph) {
        fprintf(stderr, "fluid bench: --solve-acceleration and --max-density-error are "
                        "dfsph's (add --solver dfsph)\n");
        return 2;
    }
    if (threads > 0)
        omp_set_num_threads(threads);
    threads = omp_get_max_threads();

    struct sph_params p;
    memset(&p, 0, sizeof p);
    p.dim = dim;
    p.spacing = 0.01;
    p.h = 2 * p.spacing;
    p.rho0 = 1000;
    p.eos = EOS_GAS;
    p.k = 2000;
    p.c = sqrt(p.k);
    p.mu = 0.05;
    p.g[1] = -9.81;
    p.cfl = 0.4;
    p.dt_fixed = 0.25 * p.h / p.c;
    p.alpha = 0.1; /* the scenes' default: Mueller 2003 plus Monaghan alpha */
    p.max_speed = NAN;
    p.radius = 0.5 * p.spacing;
    p.mass = sph_lattice_mass(dim, p.spacing, p.h, p.rho0, NULL);
    if (dfsph) { /* water: its viscosity, no artificial one, the dt = auto cap */
        p.solver = SPH_DFSPH;
        p.mu = 0.001;
        p.alpha = 0;
        p.max_density_error = tol;
        p.solve_acceleration = cheb ? SPH_ACCEL_CHEBYSHEV : SPH_ACCEL_NONE;
        p.max_divergence_error = 1e-3;
        p.max_iterations = 300;
        p.dt_fixed = sph_dfsph_dt_max(&p);
    }
    int side = (int)lround(pow(particles, 1.0 / dim));
    if (side < 2)
        side = 2;
    /* Keep the count close to the request: x gets the remainder. */
    int nx = (int)lround((double)particles / pow(side, dim - 1));
    double blk_lo[3] = {0, 0, 0};
    double blk_hi[3] = {nx * p.spacing, side * p.spacing, dim == 3 ? side * p.spacing : 0};
    double box_lo[3] = {-0.5 * p.spacing, -0.5 * p.spacing, dim == 3 ? -0.5 * p.spacing : 0};
    double box_hi[3] = {2 * blk_hi[0] + 0.5 * p.spacing, 1.3 * blk_hi[1],
                        dim == 3 ? blk_hi[2] + 0.5 * p.spacing : 0};
    double dlo[3], dhi[3];
    for (int d = 0; d < 3; d++) {
        dlo[d] = box_lo[d] - 2 * p.h;
        dhi[d] = box_hi[d] + 2 * p.h;
    }
    char err[512];
    struct sph *s = sph_create(&p, dlo, dhi, err, sizeof err);
    if (!s) {
        fprintf(stderr, "fluid bench: %s\n", err);
        return 1;
    }
    s->brute = brute;
    struct collider box;
    memset(&box, 0, sizeof box);
    box.shape = SHAPE_BOX;
    box.inside = 1;
    box.dim = dim;
    memcpy(box.lo, box_lo, sizeof box.lo);
    memcpy(box.hi, box_hi, sizeof box.hi);
    sph_add_collider(s, &box);
    double v0[3] = {0, 0, 0};
    if (sph_add_block(s, blk_lo, blk_hi, v0) < 0) {
        fprintf(stderr, "fluid bench: out of memory for %d particles\n", particles);
        sph_destroy(s);
        return 1;
    }
    int n = s->P.n;
    /* dfsph steps as dt = auto does (the cap, shortened by the CFL on the
     * particle speed and halved after an unconverged solve): at the fixed
     * cap a 2D block blew up at step 40 */
    double cl, fl, vl;
#define BENCH_DT() (dfsph ? (sph_dt_limits(s, &cl, &fl, &vl), fmin(cl, p.dt_fixed)) : p.dt_fixed)
    for (int k = 0; k < 2; k++)
        if (sph_step(s, BENCH_DT(), err, sizeof err)) {
            fprintf(stderr, "fluid bench: %s\n", err);
            sph_destroy(s);
            return 1;
        }
    memset(s->phase_seconds, 0, sizeof s->phase_seconds);
    double t0 = util_now(), its = 0, sim = 0;
    for (int k = 0; k < steps; k++) {
        double dt = BENCH_DT();
        sim += dt;
        if (sph_step(s, dt, err, sizeof err)) {
            fprintf(stderr, "fluid bench: %s\n", err);
            sph_destroy(s);
            return 1;
        }
        its += s->dfsph.density_iterations + s->dfsph.divergence_iterations;
    }
#undef BENCH_DT
    double wall = util_now() - t0;
    /* time to solution: wall seconds per simulated second at these steps */
    double per_sim = wall / sim, dt_mean = sim / steps;
    struct sph_stats st;
    sph_stats(s, NULL, NULL, &st);
    double pss = (double)n * steps / wall;
    static const char *const names[PH_COUNT] = {"grid", "density", "forces", "integrate",
                                                "collide"};
    if (json) {
        char tol_json[32] = "null"; /* mueller: no pressure solve */
        if (dfsph)
            snprintf(tol_json, sizeof tol_json, "%.6g", tol);
        printf("{\"particles\": %d, \"steps\": %d, \"threads\": %d, \"dim\": %d, "
               "\"neighbours\": \"%s\", \"particle_steps_per_second\": %.6g, "
               "\"mean_neighbours\": %.4g, \"boundary_particles\": %d, "
               "\"mean_boundary_neighbours\": %.4g, \"ms_per_step\": %.4g, "
               "\"bytes_per_particle\": %.4g, \"solver\": \"%s\", \"solve_acceleration\": "
               "%s, \"max_density_error\": %s, \"dt\": %.6g, "
               "\"wall_seconds_per_simulated_second\": %.6g, \"iterations_per_step\": %.4g, "
               "\"phase_ms\": {",
               n, steps, threads, dim, brute ? "brute" : "grid", pss, st.mean_neighbours,
               s->B.n, st.mean_boundary_neighbours,
               1e3 * wall / steps, sph_bytes_per_particle(s), dfsph ? "dfsph" : "mueller",
               !dfsph ? "null" : cheb ? "\"chebyshev\"" : "\"none\"", tol_json, dt_mean, per_sim,
               dfsph ? its / steps : 0.0);
        for (int i = 0; i < PH_COUNT; i++)
            printf("%s\"%s\": %.4g", i ? ", " : "", names[i], 1e3 * s->phase_seconds[i] / steps);
        printf("}}\n");
    } else {
        printf("fluid bench: %dD dam-break block, %d particles, %d steps, %d thread%s, %s "
               "neighbours, solver %s",
               dim, n, steps, threads, threads > 1 ? "s" : "", brute ? "brute-force" : "grid",
               dfsph ? "dfsph" : "mueller");
        if (dfsph)
            printf(" (%s sweeps to max_density_error %g)", cheb ? "Chebyshev" : "Jacobi", tol);
        printf("\n");
        printf("  particle-steps per second  %.3g\n", pss);
        printf("  dt                         %.3g ms (%s)\n", 1e3 * dt_mean,
               dfsph ? "mean of dt = auto: at most 0.08 sqrt(s / g)" : "0.25 h / c");
        printf("  wall s per simulated s     %.1f\n", per_sim);
        if (dfsph)
            printf("  solver iterations per step %.2f (density + divergence)\n", its / steps);
        printf("  ms per step                %.2f\n", 1e3 * wall / steps);
        printf("  mean neighbours            %.1f fluid + %.1f boundary (%d boundary particles, "
               "not counted in particle-steps)\n",
               st.mean_neighbours, st.mean_boundary_neighbours, s->B.n);
        printf("  heap bytes per particle    %.0f\n", sph_bytes_per_particle(s));
        printf("  ms per step by phase      ");
        for (int i = 0; i < PH_COUNT; i++)
            printf(" %s %.2f", names[i], 1e3 * s->phase_seconds[i] / steps);
        printf("\n");
    }
    sph_destroy(s);
    return 0;
}
