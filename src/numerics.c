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

/* the verification case and the spacing its tank is drawn for */
#define WAVE_SCENE "scenes/verification/standing_wave_2d.scene"
#define WAVE_SPACING 0.01  /* m */
#define WAVE_DURATION 5.0  /* s at WAVE_SPACING: 4.2 periods */
#define WAVE_LENGTH 80.0   /* spacings */
#define WAVE_DEPTH 24.0    /* spacings */
#define WAVE_BOX 60.0      /* spacings: the box's height */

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
    const double dx = sc->fluid.particle_spacing, scale = dx / WAVE_SPACING;
    r->spacing = dx;
    char path[1024];
    /* found as the shipped studies find their scenes */
    if (datadir_find(DATADIR_SCENE, WAVE_SCENE, path, sizeof path)) {
        snprintf(r->why, sizeof r->why, "the verification case %s was not found", WAVE_SCENE);
        return -1;
    }
    char sets[48][128];
    int n = numerics_sets(sc, sets, 40);
    snprintf(sets[n++], 128, "scene.duration=%.6g", WAVE_DURATION * sqrt(scale));
    snprintf(sets[n++], 128, "block.min=0 0");
    snprintf(sets[n++], 128, "block.max=%.6g %.6g", WAVE_LENGTH * dx, WAVE_DEPTH * dx);
    snprintf(sets[n++], 128, "collider.min=0 0");
    snprintf(sets[n++], 128, "collider.max=%.6g %.6g", WAVE_LENGTH * dx, WAVE_BOX * dx);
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
