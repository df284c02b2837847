/*
 * sph_scene.h - SPH scenes: the adapters from a resolved scene to the
 * solver's plain parameter structs (the solver never reads the scene), and
 * the runner's scene kind (sph_scene_ops in runner.h).
 */
#ifndef FLUID_SPH_SCENE_H
#define FLUID_SPH_SCENE_H

#include <stddef.h>

struct scene;
struct scene_collider;
struct collider;
struct sph;
struct sph_params;

/* Solver parameters from a resolved scene (dim, fluid keys, gravity,
 * periodic axes). */
void sph_params_from_scene(struct sph_params *p, const struct scene *sc);

/* A collider from a resolved [collider]. */
void collider_from_scene(struct collider *c, const struct scene_collider *s, int dim);

/* The whole scene: parameters, colliders, sinks, domain, blocks (with their
 * velocity fields); lattice points inside solids removed.  NULL with err
 * set on failure; *bad_scene (if not NULL) is then 1 when the scene itself
 * is at fault (a [block] with every lattice point inside a solid: exit
 * status 2, like any bad scene), 0 when the machine is (memory). */
struct sph *sph_create_from_scene(const struct scene *sc, char *err, size_t cap,
                                  int *bad_scene);

#endif
