/*
 * tower_film.h - the water tower on film: ground with distance marks, the
 * tower, the glass tank, the water at h(t), and the jet as shaded drops on
 * their ballistic paths, with the HUD read-out and an inset plot of h(t).
 */
#ifndef FLUID_TOWER_FILM_H
#define FLUID_TOWER_FILM_H

struct scene;
struct tower_model;
struct tower_solution;
struct render;
struct frame_hud;
struct tower_film;

struct tower_film *tower_film_create(const struct scene *sc, const struct tower_model *m,
                                     double t_end, const struct tower_solution *sol);
void tower_film_destroy(struct tower_film *f);
/* Draw the instant t, level h (m above the orifice). 0 on success. */
int tower_film_draw(struct tower_film *f, struct render *r, struct frame_hud *hud, double t,
                    double h);

#endif
