/*
 * sph_tank.h - an SPH tank with an orifice measured against the perfect
 * fluid: the level, the flow and the jet of the particles next to the
 * Torricelli drain of the same tank (see sph_scene.c for the definitions).
 */
#ifndef FLUID_SPH_TANK_H
#define FLUID_SPH_TANK_H

#include "fluid/tower.h"

struct scene;
struct sph;
struct cJSON;
struct record_series;

#define SPH_TANK_HISTORY 4096

struct sph_tank {
    int present;
    int collider; /* index in sph->col */
    int dim, axis, side;
    double lo[3], hi[3]; /* cavity */
    double probe_lo[3], probe_hi[3];
    double wall_out;     /* coordinate of the outer face of the orifice wall */
    double orifice_y, orifice_r, orifice_mid, jet_y, flow_window, open_at, g;
    double S, s;         /* m^2 and m^2 (2D: m and m) */
    struct tower_model m; /* set at the opening */
    int opened;
    double h0; /* head above the orifice centre at the opening */
    /* causal history of the tank volume for the HUD's flow read-out */
    double hist_t[SPH_TANK_HISTORY], hist_v[SPH_TANK_HISTORY];
    int nhist;
    double level, volume; /* last sample */
    double jet_speed_now, jet_angle_now; /* last sample: m/s, degrees down (NAN: no jet) */
    /* results */
    double cd_measured, t0, t1;
    double jet_speed_ratio; /* the jet's speed where it leaves / sqrt(2 g h): Cv */
    double jet_range_ratio; /* from its range at jet_y, launched horizontally */
    double jet_angle;       /* degrees below the horizontal where it leaves */
    int cd_rows, jet_rows;
};

void sph_tank_init(struct sph_tank *t, const struct scene *sc, const struct sph *s);
/* After each advance: opening, history. */
void sph_tank_track(struct sph_tank *t, const struct sph *s);
/* Time-series values at the time of the last sph_tank_track (which measured
 * the level and the tank volume). */
void sph_tank_sample(const struct sph_tank *t, const struct sph *s, double *tank_volume,
                     double *h_tor, double *q_tor, double *jet_x, double *jet_speed,
                     double *jet_angle);
/* Level and flow of the Torricelli tank at time t (absolute level). */
double sph_tank_torricelli_level(const struct sph_tank *t, double time);
/* Flow over the last flow_window (causal), for the HUD. */
double sph_tank_recent_flow(const struct sph_tank *t);
/* Fill the q column (centred difference of tank_volume over flow_window)
 * and compute Cd and the jet speed ratio. */
void sph_tank_finalize(struct sph_tank *t, struct record_series *ts, int ct, int cvol, int cq,
                       int clevel, double fps);
void sph_tank_summary(const struct sph_tank *t, struct cJSON *root);

/* The measured discharge coefficient of a series: mean over rows r with
 * t0 <= t[r] <= t1 and head h[r] > 0 of q[r] / (s sqrt(2 g h[r])).  Returns
 * NAN when no row qualifies; *rows gets the count. */
double sph_tank_discharge_coefficient(const double *t, const double *q, const double *h, int n,
                                      double s, double g, double t0, double t1, int *rows);

#endif
