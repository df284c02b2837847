/*
 * sph_film.h - SPH scenes on film: particles as shaded sphere impostors of
 * the particle radius (discs under the orthographic camera of 2D scenes),
 * coloured by speed, pressure or density through a colour map; the colliders
 * (containers and tanks as glass, solids shaded, planes as floors), sinks,
 * the perfect-fluid prediction over a tank, and the HUD with a colour bar.
 */
#ifndef FLUID_SPH_FILM_H
#define FLUID_SPH_FILM_H

struct scene;
struct sph;
struct sph_tank;
struct render;
struct frame_hud;
struct sph_film;

struct sph_film *sph_film_create(const struct scene *sc, const struct sph *s);
void sph_film_destroy(struct sph_film *f);
int sph_film_draw(struct sph_film *f, struct render *r, struct frame_hud *hud,
                  const struct sph *s, const struct sph_tank *tank);

/* The colour-map range used for a field (auto from the scene's scales when
 * the [render] keys are auto). */
void sph_film_color_range(const struct scene *sc, const struct sph *s, double *lo, double *hi);

/* The style a scene's water is drawn in (render.style, auto resolved):
 * STYLE_SURFACE or STYLE_SPHERES. */
int sph_film_style(const struct scene *sc);

#endif
