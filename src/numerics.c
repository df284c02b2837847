/*
 * numerics.c - the numerical viscosity of a scene's SPH numerics (see
 * numerics.h): its [fluid] keys applied to the verification standing wave,
 * scaled to its particle spacing.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/datadir.h"
#include "fluid/numerics.h"
#include "fluid/scene.h"
#include "fluid/verify.h"

/* the verification case; its tank, spacing and duration are read from it */
#define WAVE_SCENE "scenes/verification/standing_wave_2d.scene"

/* [fluid] keys that are physics, not numerics: the wave runs without them */
static int physics_key(const char *key)
{
    return !strcmp(key, "viscosity") || !strcmp(key, "surface_tension");
}

int numerics_sets(const struct scene *sc, char (*out)[128], int max)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&buf, &len);
    if (!fp)
        return 0;
    scene_write_resolved(sc, fp);
    fclose(fp);
    int n = 0, in_fluid = 0;
    for (char *line = strtok(buf, "\n"); line; line = strtok(NULL, "\n")) {
        if (line[0] == '[') {
            in_fluid = !strncmp(line, "[fluid]", 7);
            continue;
        }
        char key[64], value[100];
        if (!in_fluid || sscanf(line, " %63[a-z_] = %99[^\n]", key, value) != 2 ||
            physics_key(key) || n >= max - 2)
            continue;
        snprintf(out[n++], 128, "fluid.%.40s=%.80s", key, value);
    }
    free(buf);
    snprintf(out[n++], 128, "fluid.viscosity=0");
    snprintf(out[n++], 128, "fluid.surface_tension=0");
    return n;
}

int numerics_viscosity(const struct scene *sc, struct numerics_result *r)
{
    memset(r, 0, sizeof *r);
    r->nu = r->mu = r->period_error = NAN;
    const double dx = sc->fluid.particle_spacing;
    r->spacing = dx;
    char path[1024];
    /* found as the shipped studies find their scenes */
    struct scene *wave = malloc(sizeof *wave);
    struct scene_error se;
    if (!wave || datadir_find(DATADIR_SCENE, WAVE_SCENE, path, sizeof path) ||
        scene_load(wave, path, NULL, 0, &se)) {
        snprintf(r->why, sizeof r->why, "the verification case %s was not found or not read",
                 WAVE_SCENE);
        free(wave);
        return -1;
    }
    /* the case's tank and duration scaled to dx: the same particles across
     * and the same number of periods (the period goes as sqrt(length)) */
    const double scale = dx / wave->fluid.particle_spacing;
    const double *blo = wave->blocks[0].min, *bhi = wave->blocks[0].max;
    const double *clo = wave->colliders[0].min, *chi = wave->colliders[0].max;
    char sets[48][128];
    int n = numerics_sets(sc, sets, 40);
    snprintf(sets[n++], 128, "scene.duration=%.6g", wave->scene.duration * sqrt(scale));
    snprintf(sets[n++], 128, "block.min=%.6g %.6g", scale * blo[0], scale * blo[1]);
    snprintf(sets[n++], 128, "block.max=%.6g %.6g", scale * bhi[0], scale * bhi[1]);
    snprintf(sets[n++], 128, "collider.min=%.6g %.6g", scale * clo[0], scale * clo[1]);
    snprintf(sets[n++], 128, "collider.max=%.6g %.6g", scale * chi[0], scale * chi[1]);
    free(wave);
    const char *ptr[48];
    for (int i = 0; i < n; i++)
        ptr[i] = sets[i];
    struct verify_row rows[VERIFY_MAX_ROWS];
    char err[512];
    int nr = verify_scene(path, ptr, n, rows, VERIFY_MAX_ROWS, err, sizeof err);
    if (nr < 0) {
        snprintf(r->why, sizeof r->why, "the standing wave did not run: %.200s", err);
        return nr == -1 ? 0 : -1;
    }
    if (nr < 2) {
        snprintf(r->why, sizeof r->why, "the standing wave gave %d rows, expected 2", nr);
        return -1;
    }
    r->period_error = rows[0].error;
    if (!(rows[0].error <= NUMERICS_PERIOD_TOLERANCE) || !isfinite(rows[1].measured)) {
        snprintf(r->why, sizeof r->why,
                 "the wave did not keep its period (%.0f%% off linear theory): the numerics' "
                 "noise swamps it",
                 100 * rows[0].error);
        return 0;
    }
    r->nu = rows[1].measured;
    r->mu = r->nu * sc->fluid.rest_density;
    r->measured = 1;
    return 0;
}
