/*
 * sph_helpers.h - an SPH simulation from scene text, for the cmocka tests
 * of the solvers (test_sph.c, test_dfsph.c).
 */
#ifndef FLUID_TEST_SPH_HELPERS_H
#define FLUID_TEST_SPH_HELPERS_H

#include "helpers.h"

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
    struct sph *s = sph_create_from_scene(sc, e2, sizeof e2);
    if (!s)
        print_error("%s\n", e2);
    assert_non_null(s);
    return s;
}

#endif
