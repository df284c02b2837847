/*
 * sph_helpers.h - an SPH simulation from scene text, for the cmocka tests
 * of the solvers (test_sph.c, test_dfsph.c).
 */
#ifndef FLUID_TEST_SPH_HELPERS_H
#define FLUID_TEST_SPH_HELPERS_H

#include "helpers.h"

#include <math.h>

#include "fluid/scene.h"
#include "fluid/sph.h"
#include "fluid/sph_scene.h"

/* Load scene text through a temporary file and create its simulation
 * (the caller destroys it); a scene error fails the test. */
static inline struct sph *scene_sim(const char *text, struct scene *sc)
{
    char path[256];
    write_temp(path, sizeof path, ".scene", text);
    struct scene_error err;
    int rc = scene_load(sc, path, NULL, 0, &err);
    remove(path);
    if (rc) {
        print_error("%s\n", err.msg);
        fail();
    }
    char e2[512];
    struct sph *s = sph_create_from_scene(sc, e2, sizeof e2, NULL);
    if (!s)
        print_error("%s\n", e2);
    assert_non_null(s);
    return s;
}

/* Water-like parameters for a solver built by hand (sph_create): rho0 =
 * 1000, a soft gas (k = 100, c = 10 m/s), the default cfl, dt and speed
 * bound derived, particles drawn at half a spacing, the lattice's mass.
 * Tests override what they vary. */
static inline struct sph_params test_params(int dim, double spacing, double h)
{
    struct sph_params p = {0};
    p.dim = dim;
    p.spacing = spacing;
    p.h = h;
    p.rho0 = 1000;
    p.k = 100;
    p.c = 10;
    p.cfl = 0.4;
    p.dt_fixed = NAN;
    p.max_speed = NAN;
    p.radius = 0.5 * spacing;
    p.mass = sph_lattice_mass(dim, spacing, h, p.rho0, NULL);
    return p;
}

/* Two runs of the same scene are bitwise the same: particle count, steps,
 * and every particle's position, velocity, density and pressure. */
static inline void assert_sph_bitwise_equal(const struct sph *a, const struct sph *b)
{
    assert_int_equal(a->P.n, b->P.n);
    assert_int_equal(a->steps, b->steps);
    const size_t bytes = (size_t)a->P.n * sizeof(double);
    const double *const pa[] = {a->P.x, a->P.y, a->P.z, a->P.vx, a->P.vy, a->P.vz,
                                a->P.rho, a->P.p};
    const double *const pb[] = {b->P.x, b->P.y, b->P.z, b->P.vx, b->P.vy, b->P.vz,
                                b->P.rho, b->P.p};
    for (size_t k = 0; k < sizeof pa / sizeof pa[0]; k++)
        assert_memory_equal(pa[k], pb[k], bytes);
}

#endif
