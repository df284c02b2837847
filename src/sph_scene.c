/*
 * sph_scene.c - SPH scenes as a kind of the runner: the solver advanced
 * frame by frame, its diagnostics as the time series, its film, and for
 * tanks with an orifice the comparison with the perfect fluid (tower model).
 *
 * Real tank vs perfect tank: at the opening time the SPH level h0 above the
 * orifice centre starts the Torricelli drain of a tank of the same section
 * S and orifice area s (2D: per unit depth, S = width, s = slot height), Cd
 * = Cv = 1.  The measured flow is q = -dV/dt of the water still in the tank
 * (centred difference over flow_window), and the measured discharge
 * coefficient is the mean of q / (s sqrt(2 g h)) over the steady part of the
 * drain: from 3 windows after the opening until the head has fallen to 30%
 * of h0 (or the end of the run).
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/checkpoint.h"
#include "fluid/dambreak.h"
#include "fluid/film.h"
#include "fluid/overlay.h"
#include "fluid/plot.h"
#include "fluid/record.h"
#include "fluid/render.h"
#include "fluid/runner.h"
#include "fluid/scene.h"
#include "fluid/signals.h"
#include "fluid/sph.h"
#include "fluid/sph_film.h"
#include "fluid/sph_scene.h"
#include "fluid/sph_tank.h"
#include "fluid/tower.h"
#include "fluid/util.h"
#include "fluid/vtk.h"

enum {
    C_T, C_DT, C_STEPS, C_KE, C_DERR_MAX, C_DERR_MEAN, C_VMAX, C_FRONT, C_LEVEL, C_OUTFLOW,
    C_PARTICLES, C_REMOVED, C_TANK_VOLUME, C_Q, C_H_TOR, C_Q_TOR, C_JET_X, C_JET_SPEED,
    C_JET_ANGLE, C_DENS_IT, C_DIV_IT, C_DENS_ERR, C_DIV_ERR, C_DENS_GAP, C_VISC_IT, C_COMP_MAX,
    C_COMP_MEAN, C_MECH, C_SPRAY, C_NCOLS
};

static const char *const sph_columns[C_NCOLS] = {
    "t", "dt", "steps", "kinetic_energy", "density_error_max", "density_error_mean", "v_max",
    "front_x", "level", "outflow_volume", "particles", "removed", "tank_volume", "q",
    "h_torricelli", "q_torricelli", "jet_x", "jet_speed", "jet_angle", "density_iterations",
    "divergence_iterations", "density_solve_error", "divergence_solve_error",
    "density_solve_gap", "viscosity_iterations", "compression_max", "compression_mean",
    "mechanical_energy", "spray_fraction"};

/* ---- scene -> solver ------------------------------------------------------- */

static double vlen3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

void collider_from_scene(struct collider *c, const struct scene_collider *s, int dim)
{
    memset(c, 0, sizeof *c);
    c->shape = s->shape;
    c->inside = s->inside;
    c->dim = dim;
    c->e = s->restitution;
    c->friction = s->friction;
    c->adhesion = s->adhesion;
    for (int d = 0; d < 3; d++) {
        c->lo[d] = s->min[d];
        c->hi[d] = s->max[d];
        c->c[d] = s->center[d];
    }
    c->radius = s->radius;
    c->height = s->height;
    if (s->shape == SHAPE_PLANE) {
        double l = 0;
        for (int d = 0; d < dim; d++)
            l += s->normal[d] * s->normal[d];
        l = sqrt(l);
        for (int d = 0; d < dim; d++) {
            c->n[d] = s->normal[d] / l;
            c->d += c->n[d] * s->point[d];
        }
    }
    if (s->shape == SHAPE_TANK) {
        c->inside = 1;
        c->wall = s->wall_thickness;
        c->orifice_r = 0.5 * s->orifice_diameter;
        c->orifice_y = s->min[1] + s->orifice_height;
        c->orifice_axis = (s->orifice_wall == WALL_PX || s->orifice_wall == WALL_NX) ? 0 : 2;
        c->orifice_side = (s->orifice_wall == WALL_PX || s->orifice_wall == WALL_PZ) ? 1 : -1;
        c->open = 1;
    }
}


void sph_params_from_scene(struct sph_params *p, const struct scene *sc)
{
    const struct scene_fluid *f = &sc->fluid;
    memset(p, 0, sizeof *p);
    p->dim = sc->scene.dim;
    p->spacing = f->particle_spacing;
    p->h = f->kernel_radius;
    p->rho0 = f->rest_density;
    p->eos = f->eos;
    p->k = f->gas_stiffness;
    p->c = f->eos == EOS_GAS ? sqrt(f->gas_stiffness) : f->sound_speed;
    p->tait_B = f->rest_density * f->sound_speed * f->sound_speed / SPH_TAIT_GAMMA;
    p->clamp_negative = f->clamp_negative_pressure;
    p->mu = f->viscosity;
    p->viscosity_method = f->viscosity_method;
    p->sigma = f->surface_tension;
    p->alpha = f->artificial_viscosity;
    p->xsph = f->xsph;
    for (int d = 0; d < 3; d++)
        p->g[d] = d < p->dim ? sc->scene.gravity[d] : 0;
    p->dt_fixed = f->dt;
    p->cfl = f->cfl;
    p->max_speed = f->max_speed;
    p->radius = 0.5 * f->particle_spacing;
    p->mass = sph_lattice_mass(p->dim, p->spacing, p->h, p->rho0, NULL);
    p->boundary = f->boundary;
    p->solver = f->solver;
    p->max_density_error = f->max_density_error;
    p->max_divergence_error = f->max_divergence_error;
    p->solve_acceleration = f->solve_acceleration;
    p->max_iterations = f->max_iterations;
    p->closed = !f->free_surface;
    p->p_background = f->background_pressure;
    for (int d = 0; d < 3; d++)
        p->periodic[d] = sc->domain.present && d < p->dim && (sc->domain.periodic >> d & 1);
}


/* Lattice points inside a solid collider are not fluid. */
static int outside_solids(const struct sph *s, const double x[3], const void *ctx)
{
    (void)ctx;
    for (int c = 0; c < s->ncol; c++)
        if (!(collider_phi(&s->col[c], x) > 0))
            return 0;
    return 1;
}

/* The Taylor-Green vortex of amplitude U with one period L over the block
 * (Taylor and Green, Proc. R. Soc. A 158, 1937), k = 2 pi / L:
 *   u = -U cos(k x') sin(k y'),  v = U sin(k x') cos(k y'),
 * x' = x - block min.  It is divergence-free; its kinetic energy decays as
 * exp(-2 nu k^2 t (1 + 1)) = exp(-16 pi^2 nu t / L^2) for a square block. */
static void add_taylor_green(struct sph *s, int first, const struct scene_block *b)
{
    double U = b->taylor_green;
    double kx = 2 * M_PI / (b->max[0] - b->min[0]), ky = 2 * M_PI / (b->max[1] - b->min[1]);
    for (int i = first; i < s->P.n; i++) {
        double x = s->P.x[i] - b->min[0], y = s->P.y[i] - b->min[1];
        s->P.vx[i] += -U * cos(kx * x) * sin(ky * y);
        s->P.vy[i] += U * sin(kx * x) * cos(ky * y);
        s->v_max = fmax(s->v_max, U + vlen3(b->velocity));
    }
}

/* The simulation's domain: [domain], or the bounds of everything finite
 * with a margin of 2 h. */
static void scene_domain(const struct scene *sc, const struct sph_params *prm, double lo[3],
                         double hi[3])
{
    int dim = prm->dim;
    if (sc->domain.present) {
        memcpy(lo, sc->domain.min, 3 * sizeof *lo);
        memcpy(hi, sc->domain.max, 3 * sizeof *hi);
    } else {
        /* The bounds of everything finite, with a margin of 2 h. */
        for (int d = 0; d < 3; d++) {
            lo[d] = HUGE_VAL;
            hi[d] = -HUGE_VAL;
        }
        struct collider c;
        for (int i = 0; i < sc->ncolliders; i++) {
            double a[3], b[3];
            collider_from_scene(&c, &sc->colliders[i], dim);
            if (!collider_bounds(&c, a, b))
                continue;
            for (int d = 0; d < dim; d++) {
                lo[d] = fmin(lo[d], a[d]);
                hi[d] = fmax(hi[d], b[d]);
            }
        }
        for (int i = 0; i < sc->nblocks + sc->nsinks; i++) {
            const double *a = i < sc->nblocks ? sc->blocks[i].min : sc->sinks[i - sc->nblocks].min;
            const double *b = i < sc->nblocks ? sc->blocks[i].max : sc->sinks[i - sc->nblocks].max;
            for (int d = 0; d < dim; d++) {
                lo[d] = fmin(lo[d], a[d]);
                hi[d] = fmax(hi[d], b[d]);
            }
        }
        for (int d = 0; d < dim; d++) {
            lo[d] -= 2 * prm->h;
            hi[d] += 2 * prm->h;
        }
    }
}

struct sph *sph_create_from_scene(const struct scene *sc, char *err, size_t cap,
                                  int *bad_scene)
{
    if (bad_scene)
        *bad_scene = 0;
    struct sph_params prm;
    sph_params_from_scene(&prm, sc);
    int dim = prm.dim;
    double lo[3], hi[3];
    scene_domain(sc, &prm, lo, hi);
    struct sph *s = sph_create(&prm, lo, hi, err, cap);
    if (!s)
        return NULL;
    for (int i = 0; i < sc->ncolliders; i++) {
        struct collider c;
        collider_from_scene(&c, &sc->colliders[i], dim);
        sph_add_collider(s, &c);
    }
    for (int i = 0; i < sc->nsinks && i < SPH_MAX_SINKS; i++) {
        memcpy(s->sink_lo[i], sc->sinks[i].min, sizeof s->sink_lo[i]);
        memcpy(s->sink_hi[i], sc->sinks[i].max, sizeof s->sink_hi[i]);
        s->nsinks++;
    }
    s->open_at = sc->tank.open_at;
    for (int i = 0; i < sc->nblocks; i++) {
        const struct scene_block *b = &sc->blocks[i];
        int first = s->P.n;
        if ((b->shape == BLOCK_BALL ? sph_add_ball(s, b->center, b->radius, b->velocity)
                                    : sph_add_block(s, b->min, b->max, b->velocity)) < 0) {
            snprintf(err, cap, "out of memory filling block %d", i + 1);
            sph_destroy(s);
            return NULL;
        }
        /* Lattice points inside a solid collider are not fluid; a block
         * with none left is a mistake in the scene (a container's inside
         * and outside swapped, a block in a wall, a ball smaller than the
         * spacing), not a run to make. */
        int lattice = s->P.n - first;
        if ((lattice > 0 ? sph_filter(s, first, outside_solids, NULL) : 0) == 0) {
            if (lattice > 0)
                snprintf(err, cap,
                         "%s:%d: block: expected some of its %d lattice points in the fluid, got "
                         "every one inside a collider's solid (is the block inside the walls, "
                         "and a container's collider.inside = true?)",
                         sc->path, b->line, lattice);
            else
                snprintf(err, cap,
                         "%s:%d: block.radius: expected a ball that holds a lattice point "
                         "(about half of fluid.particle_spacing, %g m, or more), got %g m",
                         sc->path, b->line, 0.5 * prm.spacing, b->radius);
            if (bad_scene)
                *bad_scene = 1;
            sph_destroy(s);
            return NULL;
        }
        /* ... and so is one that lies wholly in a sink: the first step
         * would take it all */
        int sink = 0, in_sinks = 0;
        for (int k = first; k < s->P.n; k++) {
            const double x[3] = {s->P.x[k], s->P.y[k], s->P.z[k]};
            int q = sph_in_sink(s, x);
            in_sinks += q > 0;
            sink = q ? q : sink;
        }
        if (in_sinks == s->P.n - first) {
            snprintf(err, cap,
                     "%s:%d: block: expected some of its %d fluid particles outside the sinks, "
                     "got every one inside the [sink] of line %d (the first step would remove "
                     "them all)",
                     sc->path, b->line, s->P.n - first, sc->sinks[sink - 1].line);
            if (bad_scene)
                *bad_scene = 1;
            sph_destroy(s);
            return NULL;
        }
        if (b->taylor_green > 0)
            add_taylor_green(s, first, b);
        if (b->strain_rate != 0) {
            double c[3];
            for (int d = 0; d < 3; d++)
                c[d] = b->shape == BLOCK_BALL ? b->center[d] : 0.5 * (b->min[d] + b->max[d]);
            sph_add_strain(s, first, c, b->strain_rate);
        }
        if (!isnan(b->viscosity))
            sph_set_viscosity(s, first, s->P.n, b->viscosity);
    }
    return s; /* every block left some fluid, and the scene has one (scene.c) */
}

/* ---- the scene kind --------------------------------------------------------- */

struct sph_scene {
    const struct scene *sc;
    const struct run_options *opt;
    struct sph *s;
    int nframes;
    int particles0;
    double wall0;
    double derr_max_run; /* over the samples */
    double derr_mean_sum; /* sum over the samples of the mean density error */
    double comp_max_run, comp_mean_sum; /* the same of the compression */
    double spray_max_run;               /* the largest spray_fraction of the samples */
    /* J (2D: J/m): the potential energy of the first sample (NAN before it,
     * or where it is not defined), and the mechanical energy of the last */
    double pe0, mech0, mech_last;
    double mean_nb_sum;
    int nsamples_taken;
    double dens_it_sum, div_it_sum; /* dfsph iterations over the samples */
    int dfsph_samples;
    double visc_it_sum; /* implicit viscosity: CG iterations over the samples */
    int visc_samples;
    struct sph_tank tank; /* the orifice comparison (tank.present) */
    double t_front_far;   /* s, first time the front is within 2% of its furthest */
    /* [verify] case = dam_break: the front's mean relative error against
     * the experiments (dambreak.h); NAN otherwise */
    double front_err[3]; /* Koshizuka-Oka, Martin-Moyce, Martin-Moyce shifted */
    int front_used[3];
    struct sph_film *film;
    struct vtk_series *vtk;
    char vtk_dir[600];
};

static void *sph_scene_create(const struct scene *sc, const struct run_options *o, char *err,
                              size_t cap)
{
    struct sph_scene *ss = fluid_alloc(1, sizeof *ss, "sph scene");
    if (!ss) {
        snprintf(err, cap, "out of memory");
        return NULL;
    }
    ss->sc = sc;
    ss->opt = o;
    ss->s = sph_create_from_scene(sc, err, cap, NULL);
    if (!ss->s) {
        free(ss);
        return NULL;
    }
    ss->s->brute = o->brute_neighbours;
    ss->s->should_stop = signals_pending;
    ss->particles0 = ss->s->P.n;
    ss->nframes = (int)floor(sc->scene.duration * sc->scene.fps + 1e-9) + 1;
    ss->wall0 = util_now();
    sph_tank_init(&ss->tank, sc, ss->s);
    /* The time step limits, before running; warn when a fixed dt exceeds them. */
    double cl, fl, vl;
    sph_dt_limits(ss->s, &cl, &fl, &vl);
    const struct sph_params *p = &ss->s->prm;
    if (!o->quiet) {
        fprintf(stderr,
                "fluid: %d particles, h = %g m, mass %.4g kg, c = %.3g m/s; dt limits: CFL %.3g "
                "s, force %.3g s, viscous %.3g s; dt = %s\n",
                ss->s->P.n, p->h, p->mass, p->c, cl, fl, vl,
                isnan(p->dt_fixed) ? "auto" : "fixed");
        if (p->solver == SPH_DFSPH && isnan(p->dt_fixed)) {
            const double D = sph_fluid_depth(ss->s), dt_cap = sph_dfsph_dt_cap(ss->s);
            if (D > SPH_DFSPH_DT_DEPTH * p->spacing)
                fprintf(stderr,
                        "fluid: the fluid is %.3g m deep (%.0f spacings): dt = auto takes at "
                        "most %.3g s (%.3g s at %g spacings or less)\n",
                        D, D / p->spacing, dt_cap, sph_dfsph_dt_max(p), SPH_DFSPH_DT_DEPTH);
            const double av_dt = ss->s->av_rate > 0 ? 1.0 / ss->s->av_rate : HUGE_VAL;
            if (av_dt < dt_cap)
                fprintf(stderr,
                        "fluid: artificial_viscosity = %g (with c = %.3g m/s) keeps dt = auto "
                        "at or below %.3g s, %.2g of dfsph's own cap %.3g s: dfsph needs no "
                        "artificial viscosity (fluid.artificial_viscosity = 0)\n",
                        p->alpha, p->c, av_dt, av_dt / dt_cap, dt_cap);
        }
    }
    if (!isnan(p->dt_fixed) && p->dt_fixed > fmin(cl, fmin(fl, vl)))
        fprintf(stderr, "fluid: warning: the fixed dt = %g s exceeds the %s limit %.3g s\n",
                p->dt_fixed, p->dt_fixed > cl ? "CFL" : p->dt_fixed > fl ? "force" : "viscous",
                p->dt_fixed > cl ? cl : p->dt_fixed > fl ? fl : vl);
    /* surface tension is measured only where its curvature is resolved
     * (README, "Fluid properties") */
    if (p->sigma > 0 && (p->solver != SPH_DFSPH || p->h < 2.5 * p->spacing))
        fprintf(stderr,
                "fluid: warning: fluid.surface_tension is verified with solver = dfsph and "
                "kernel_radius = 3 x particle_spacing (here %s, %.3g spacings): expect a "
                "noisy surface\n",
                p->solver == SPH_DFSPH ? "dfsph" : "mueller", p->h / p->spacing);
    if (p->sigma > 0) {
        double mu = HUGE_VAL; /* the least viscous liquid of the scene */
        for (int i = 0; i < ss->s->P.n; i++)
            mu = fmin(mu, ss->s->P.mu[i]);
        const double mu_scale = sqrt(p->rho0 * p->sigma * p->spacing), oh = mu / mu_scale;
        if (ss->s->P.n > 0 && oh < SPH_SURFACE_OH_MIN)
            fprintf(stderr,
                    "fluid: warning: surface tension %g N/m on a liquid of %g Pa s at %g m "
                    "spacing: the particle-scale Ohnesorge number mu / sqrt(rho0 sigma dx) is "
                    "%.2g, below the %g it needs to stay stable (measured: a drop of water at "
                    "rest breaks up within 0.3 s); expect its surface to shed particles, or "
                    "raise the viscosity to %.2g Pa s\n",
                    p->sigma, mu, p->spacing, oh, SPH_SURFACE_OH_MIN,
                    SPH_SURFACE_OH_MIN * mu_scale);
    }
    return ss;
}

static void sph_scene_destroy(void *self)
{
    struct sph_scene *ss = self;
    if (!ss)
        return;
    vtk_series_close(ss->vtk);
    sph_film_destroy(ss->film);
    sph_destroy(ss->s);
    free(ss);
}

static double sph_scene_end_time(void *self)
{
    return ((struct sph_scene *)self)->sc->scene.duration;
}

static int sph_scene_nframes(void *self)
{
    return ((struct sph_scene *)self)->nframes;
}

static double sph_scene_frame_time(void *self, int k)
{
    struct sph_scene *ss = self;
    return k / ss->sc->scene.fps;
}

static int sph_scene_advance(void *self, double t, char *err, size_t cap)
{
    struct sph_scene *ss = self;
    int rc = sph_advance(ss->s, t, err, cap);
    if (rc == SPH_STOPPED)
        return RUN_STOPPED; /* a signal: resumes from here */
    if (rc == 0)
        sph_tank_track(&ss->tank, ss->s);
    return rc;
}

static int sph_scene_sample(void *self, double *row, char *err, size_t cap)
{
    struct sph_scene *ss = self;
    const struct scene *sc = ss->sc;
    struct sph_stats st;
    sph_stats(ss->s, sc->probe.present ? sc->probe.min : NULL,
              sc->probe.present ? sc->probe.max : NULL, &st);
    row[C_T] = ss->s->t;
    row[C_DT] = ss->s->dt_last;
    row[C_STEPS] = (double)ss->s->steps;
    row[C_KE] = st.kinetic_energy;
    row[C_DERR_MAX] = st.density_error_max;
    row[C_DERR_MEAN] = st.density_error_mean;
    row[C_COMP_MAX] = st.compression_max;
    row[C_COMP_MEAN] = st.compression_mean;
    if (ss->nsamples_taken == 0)
        ss->pe0 = st.potential_energy;
    /* kinetic plus potential relative to the start, with what the removed
     * particles took: what viscosity and the numerics dissipate is what it
     * loses */
    row[C_MECH] = ss->mech_last =
        st.kinetic_energy + (st.potential_energy - ss->pe0) + ss->s->removed_energy;
    if (ss->nsamples_taken == 0)
        ss->mech0 = ss->mech_last;
    row[C_VMAX] = st.v_max;
    row[C_FRONT] = st.front_x;
    row[C_SPRAY] = st.spray_fraction;
    row[C_LEVEL] = st.level;
    row[C_OUTFLOW] = ss->s->outflow_volume;
    row[C_PARTICLES] = st.particles;
    row[C_REMOVED] = (double)(ss->s->removed_domain + ss->s->removed_sink);
    sph_tank_sample(&ss->tank, ss->s, &row[C_TANK_VOLUME], &row[C_H_TOR], &row[C_Q_TOR],
                    &row[C_JET_X], &row[C_JET_SPEED], &row[C_JET_ANGLE]);
    if (!sc->probe.present && ss->tank.present)
        row[C_LEVEL] = ss->tank.level; /* the tank's cavity is the probe */
    row[C_Q] = NAN; /* filled by finalize (centred difference) */
    /* dfsph: the last step's solves (NAN for mueller) */
    int df = ss->s->prm.solver == SPH_DFSPH;
    const struct sph_dfsph *d = &ss->s->dfsph;
    row[C_DENS_IT] = df ? d->density_iterations : NAN;
    row[C_DIV_IT] = df ? d->divergence_iterations : NAN;
    row[C_DENS_ERR] = df ? d->density_error : NAN;
    row[C_DIV_ERR] = df ? d->divergence_error : NAN;
    row[C_DENS_GAP] = df ? d->prediction_gap : NAN;
    /* implicit viscosity: the last step's conjugate-gradient iterations */
    int vi = ss->s->visc.implicit;
    row[C_VISC_IT] = vi ? ss->s->visc.iterations : NAN;
    if (vi && ss->s->steps > 0) {
        ss->visc_it_sum += ss->s->visc.iterations;
        ss->visc_samples++;
    }
    if (df && ss->s->steps > 0) {
        ss->dens_it_sum += d->density_iterations;
        ss->div_it_sum += d->divergence_iterations;
        ss->dfsph_samples++;
    }
    if (ss->s->t > 0) {
        ss->derr_max_run = fmax(ss->derr_max_run, st.density_error_max);
        ss->comp_max_run = fmax(ss->comp_max_run, st.compression_max);
        ss->spray_max_run = fmax(ss->spray_max_run, st.spray_fraction);
    }
    ss->derr_mean_sum += st.density_error_mean;
    ss->comp_mean_sum += st.compression_mean;
    ss->mean_nb_sum += st.mean_neighbours;
    ss->nsamples_taken++;
    if (ss->opt->vtk && ss->opt->outdir_resolved) {
        if (!ss->vtk)
            ss->vtk = vtk_series_open(ss->opt->outdir_resolved,
                                      ss->sc->output.vtk_format ? VTK_BINARY : VTK_ASCII);
        const struct sph_particles *P = &ss->s->P;
        const struct sph_boundary *B = &ss->s->B;
        struct vtk_frame f = {ss->s->t, P->n,  P->x,  P->y,  P->z,  P->vx, P->vy, P->vz,
                              P->rho,   P->p,  P->id, B->n, B->x, B->y, B->z};
        if (!ss->vtk || vtk_series_write(ss->vtk, &f)) {
            snprintf(err, cap, "writing the VTK file of t = %g s into %s/vtk failed", ss->s->t,
                     ss->opt->outdir_resolved);
            return -1;
        }
    }
    return 0;
}

static int sph_scene_draw(void *self, struct render *r, struct frame_hud *hud)
{
    struct sph_scene *ss = self;
    if (!ss->film) {
        ss->film = sph_film_create(ss->sc, ss->s);
        if (!ss->film)
            return -1;
    }
    return sph_film_draw(ss->film, r, hud, ss->s, &ss->tank);
}

static void sph_scene_finalize(void *self, struct record_series *ts)
{
    struct sph_scene *ss = self;
    /* When the front arrives: the first sample within 2% (of the distance
     * travelled) of the furthest front position; for a dam break, when the
     * surge reaches the far wall. */
    ss->t_front_far = NAN;
    if (ts->rows > 1) {
        double x0 = record_series_get(ts, 0, C_FRONT), xmax = -HUGE_VAL;
        for (int r = 0; r < ts->rows; r++)
            xmax = fmax(xmax, record_series_get(ts, r, C_FRONT));
        for (int r = 0; r < ts->rows; r++)
            if (record_series_get(ts, r, C_FRONT) >= xmax - 0.02 * (xmax - x0)) {
                ss->t_front_far = record_series_get(ts, r, C_T);
                break;
            }
    }
    sph_tank_finalize(&ss->tank, ts, C_T, C_TANK_VOLUME, C_Q, C_LEVEL, ss->sc->scene.fps);
    for (int k = 0; k < 3; k++)
        ss->front_err[k] = NAN, ss->front_used[k] = 0;
    struct dambreak_geometry geo;
    char e[256];
    if (ss->sc->verify.kind == VERIFY_DAM_BREAK && ts->rows > 1 &&
        dambreak_geometry(ss->sc, &geo, e, sizeof e) == 0) {
        int n = ts->rows;
        double *t = fluid_alloc((size_t)n, sizeof *t, "front"),
               *x = fluid_alloc((size_t)n, sizeof *x, "front");
        if (t && x) {
            for (int r = 0; r < n; r++)
                t[r] = record_series_get(ts, r, C_T), x[r] = record_series_get(ts, r, C_FRONT);
            dambreak_front_errors(&geo, t, x, n, ss->front_err, ss->front_used);
        }
        free(t);
        free(x);
    }
}

static void sph_scene_summary(void *self, cJSON *root)
{
    struct sph_scene *ss = self;
    struct sph *s = ss->s;
    const struct sph_params *p = &s->prm;
    record_json_add(root, "dim", p->dim);
    record_json_add(root, "particles", ss->particles0);
    record_json_add(root, "particles_final", s->P.n);
    record_json_add(root, "steps", (double)s->steps);
    record_json_add(root, "sim_time", s->t);
    double sim_wall = 0;
    for (int i = 0; i < PH_COUNT; i++)
        sim_wall += s->phase_seconds[i];
    /* particle-steps summed over the steps as they ran is n0 * steps to within
     * the removed particles; use the initial count, as benchmarks do */
    record_json_add(root, "particle_steps_per_second",
                    sim_wall > 0 ? (double)ss->particles0 * s->steps / sim_wall : NAN);
    record_json_add(root, "mean_neighbours",
                    ss->nsamples_taken ? ss->mean_nb_sum / ss->nsamples_taken : NAN);
    record_json_add(root, "density_error_max", ss->derr_max_run);
    /* the time average of the mean over the particles: the compressibility */
    record_json_add(root, "density_error_mean",
                    ss->nsamples_taken ? ss->derr_mean_sum / ss->nsamples_taken : NAN);
    record_json_add(root, "compression_max", ss->comp_max_run);
    record_json_add(root, "compression_mean",
                    ss->nsamples_taken ? ss->comp_mean_sum / ss->nsamples_taken : NAN);
    record_json_add(root, "spray_fraction_max", ss->spray_max_run);
    /* the mechanical energy the run lost: viscosity's and the numerics'
     * dissipation; not where a surface's energy is part of the budget
     * (surface tension) */
    record_json_add(root, "energy_dissipated",
                    ss->nsamples_taken && !(p->sigma > 0) ? ss->mech0 - ss->mech_last : NAN);
    record_json_add(root, "t_front_far", ss->t_front_far);
    if (ss->sc->verify.kind == VERIFY_DAM_BREAK) {
        record_json_add(root, "front_error_koshizuka_oka", ss->front_err[0]);
        record_json_add(root, "front_error_martin_moyce", ss->front_err[1]);
        record_json_add(root, "front_error_martin_moyce_shifted", ss->front_err[2]);
    }
    /* m: the smallest fluid-fluid distance any density pass saw */
    record_json_add(root, "min_pair_distance", s->min_pair_distance);
    record_json_add(root, "boundary_particles", s->B.n);
    record_json_add(root, "viscosity_lattice_factor", s->visc_lattice);
    record_json_add(root, "density_iterations_mean",
                    ss->dfsph_samples ? ss->dens_it_sum / ss->dfsph_samples : NAN);
    record_json_add(root, "divergence_iterations_mean",
                    ss->dfsph_samples ? ss->div_it_sum / ss->dfsph_samples : NAN);
    cJSON_AddStringToObject(root, "viscosity_method", s->visc.implicit ? "implicit" : "explicit");
    record_json_add(root, "viscosity_iterations_mean",
                    ss->visc_samples ? ss->visc_it_sum / ss->visc_samples : NAN);
    record_json_add(root, "removed", (double)(s->removed_domain + s->removed_sink));
    record_json_add(root, "removed_domain", (double)s->removed_domain);
    record_json_add(root, "removed_sink", (double)s->removed_sink);
    record_json_add(root, "outflow_volume", s->outflow_volume);
    record_json_add(root, "particle_mass", p->mass);
    record_json_add(root, "kernel_radius", p->h);
    record_json_add(root, "sound_speed", p->c);
    record_json_add(root, "bytes_per_particle", sph_bytes_per_particle(s));
    cJSON *ph = cJSON_AddObjectToObject(root, "phase_seconds");
    static const char *const names[PH_COUNT] = {"grid", "density", "forces", "integrate",
                                                "collide"};
    for (int i = 0; i < PH_COUNT; i++)
        record_json_add(ph, names[i], s->phase_seconds[i]);
    sph_tank_summary(&ss->tank, root);
}

static int plot_columns(const struct record_series *ts, int cy, const char *title,
                        const char *ylabel, const char *path, int cy2, const char *label1,
                        const char *label2)
{
    int n = ts->rows;
    double *x = fluid_alloc((size_t)n, sizeof *x, "plot");
    double *y = fluid_alloc((size_t)n, sizeof *y, "plot");
    double *y2 = fluid_alloc((size_t)n, sizeof *y2, "plot");
    int rc = -1;
    if (x && y && y2) {
        for (int i = 0; i < n; i++) {
            x[i] = record_series_get(ts, i, C_T);
            y[i] = record_series_get(ts, i, cy);
            y2[i] = cy2 >= 0 ? record_series_get(ts, i, cy2) : NAN;
        }
        struct plot_series s[2] = {
            {x, y, n, label1, {0.0, 0.447, 0.698}, 0, 2.5},
            {x, y2, n, label2, {0.835, 0.369, 0.0}, 1, 2},
        };
        struct plot_spec p = {title, "t (s)", ylabel, s, cy2 >= 0 ? 2 : 1, 0, x[n - 1],
                              NAN, NAN, 0, 0, 0, 0};
        rc = plot_write_png(&p, 1000, 620, path);
    }
    free(x);
    free(y);
    free(y2);
    return rc;
}

/* The front against the experiments (dambreak.h), in the scene's metres and
 * seconds: x = x0 + Z L at t = T / sqrt(2 g / L); Martin and Moyce also
 * shifted by their gate-opening lead. */
static int plot_front_vs_experiments(const struct sph_scene *ss, const struct record_series *ts,
                                     const char *title, const char *path)
{
    struct dambreak_geometry geo;
    char e[256];
    if (dambreak_geometry(ss->sc, &geo, e, sizeof e))
        return plot_columns(ts, C_FRONT, title, "front x (m)", path, -1, NULL, NULL);
    int n = ts->rows, rc = -1;
    double *x = fluid_alloc((size_t)n, sizeof *x, "plot");
    double *y = fluid_alloc((size_t)n, sizeof *y, "plot");
    double ex[3][32], ey[3][32];
    int en[3] = {0, 0, 0};
    double scale = sqrt(2 * geo.g / geo.L), tend = n ? record_series_get(ts, n - 1, C_T) : 0;
    for (int k = 0; k < 3; k++) {
        const double *T, *Z;
        int m = dambreak_points(k == 0 ? DAMBREAK_KOSHIZUKA_OKA : DAMBREAK_MARTIN_MOYCE, &T, &Z);
        for (int j = 0; j < m && en[k] < 32; j++) {
            double t = (T[j] - (k == 2 ? DAMBREAK_MM_LEAD : 0.0)) / scale;
            if (Z[j] > geo.z_max / 0.95 || t > tend)
                continue;
            ex[k][en[k]] = t, ey[k][en[k]] = geo.x0 + Z[j] * geo.L;
            en[k]++;
        }
    }
    if (x && y) {
        for (int i = 0; i < n; i++)
            x[i] = record_series_get(ts, i, C_T), y[i] = record_series_get(ts, i, C_FRONT);
        char l0[96], l1[96], l2[96], l3[96];
        snprintf(l0, sizeof l0, "fluid (%s)", ss->s->prm.solver == SPH_DFSPH ? "dfsph" : "mueller");
        snprintf(l1, sizeof l1, "%s, mean error %.1f%%", dambreak_name(0), 100 * ss->front_err[0]);
        snprintf(l2, sizeof l2, "%s, %.1f%%", dambreak_name(1), 100 * ss->front_err[1]);
        snprintf(l3, sizeof l3, "Martin and Moyce shifted by their gate lead, %.1f%%",
                 100 * ss->front_err[2]);
        struct plot_series s[4] = {
            {x, y, n, l0, {0.0, 0.447, 0.698}, 0, 2.5},
            {ex[0], ey[0], en[0], l1, {0.835, 0.369, 0.0}, 1, 2},
            {ex[1], ey[1], en[1], l2, {0.0, 0.62, 0.451}, 1, 2},
            {ex[2], ey[2], en[2], l3, {0.8, 0.475, 0.655}, 1, 1.5},
        };
        struct plot_spec p = {title, "t (s)", "front x (m)", s, 4, 0, x[n - 1], NAN, NAN,
                              0, 0, 0, 0};
        rc = plot_write_png(&p, 1000, 620, path);
    }
    free(x);
    free(y);
    return rc;
}

static int sph_scene_plots(void *self, const struct record_series *ts, const char *dir)
{
    struct sph_scene *ss = self;
    char path[1100], title[200];
    const char *name = ss->sc->scene.name;
    int rc = 0;
    snprintf(path, sizeof path, "%s/front.png", dir);
    snprintf(title, sizeof title, "%s: front position (largest x of the liquid, spray excluded)", name);
    rc |= ss->sc->verify.kind == VERIFY_DAM_BREAK
              ? plot_front_vs_experiments(ss, ts, title, path)
              : plot_columns(ts, C_FRONT, title, "front x (m)", path, -1, NULL, NULL);
    snprintf(path, sizeof path, "%s/energy.png", dir);
    /* with the mechanical energy where the potential one is defined: how far
     * it falls below the kinetic energy's start is what was dissipated */
    int mech = isfinite(ss->pe0);
    snprintf(title, sizeof title, "%s: %s", name,
             mech ? "kinetic energy, and kinetic + potential from the start's" : "kinetic energy");
    rc |= plot_columns(ts, C_KE, title, ss->s->prm.dim == 3 ? "E (J)" : "E (J/m)", path,
                       mech ? C_MECH : -1, mech ? "kinetic" : NULL,
                       mech ? "kinetic + potential, the removed particles' too (lost: dissipated)"
                            : NULL);
    snprintf(path, sizeof path, "%s/density_error.png", dir);
    snprintf(title, sizeof title, "%s: density error |rho - rho0| / rho0", name);
    rc |= plot_columns(ts, C_DERR_MAX, title, "density error", path, C_DERR_MEAN, "max",
                       "mean");
    if (ss->sc->probe.present) {
        snprintf(path, sizeof path, "%s/level.png", dir);
        snprintf(title, sizeof title, "%s: level in the probe column", name);
        rc |= plot_columns(ts, C_LEVEL, title, "level (m)", path, -1, NULL, NULL);
    }
    if (ss->tank.present) {
        snprintf(path, sizeof path, "%s/level_vs_torricelli.png", dir);
        snprintf(title, sizeof title, "%s: level, SPH and perfect fluid (Torricelli)", name);
        rc |= plot_columns(ts, C_LEVEL, title, "level (m)", path, C_H_TOR, "SPH",
                           "Torricelli, Cd = 1");
        snprintf(path, sizeof path, "%s/flow_vs_torricelli.png", dir);
        snprintf(title, sizeof title, "%s: flow through the orifice, SPH and perfect fluid", name);
        rc |= plot_columns(ts, C_Q, title, ss->s->prm.dim == 3 ? "Q (m^3/s)" : "Q (m^2/s)",
                           path, C_Q_TOR, "SPH (smoothed)", "Torricelli, Cd = 1");
    }
    return rc ? -1 : 0;
}

static int sph_scene_nsamples(void *self)
{
    return ((struct sph_scene *)self)->nframes;
}

/* The sim_ops validate hook: build the fluid and throw it away; 2 when the
 * scene is at fault (sph_create_from_scene's bad_scene), 0 otherwise (a
 * lack of memory is for the run itself to report). */
static int sph_scene_validate(const struct scene *sc, char *err, size_t cap, double *particles)
{
    int bad_scene;
    struct sph *s = sph_create_from_scene(sc, err, cap, &bad_scene);
    if (particles)
        *particles = s ? s->P.n : -1;
    sph_destroy(s);
    return bad_scene ? 2 : 0;
}

/* Before anything is allocated: the particles the blocks make, the cells
 * of the grid over the domain, the boundary particles of the colliders'
 * surfaces (layers down to h), and the bytes of all three. */
static void sph_scene_estimate(const struct scene *sc, struct run_estimate *e)
{
    struct sph_params prm;
    sph_params_from_scene(&prm, sc);
    int dim = prm.dim;
    double sp = prm.spacing, h = prm.h;
    memset(e, 0, sizeof *e);
    for (int i = 0; i < sc->nblocks; i++) {
        double n = 1;
        for (int d = 0; d < dim; d++)
            n *= fmax(1, floor((sc->blocks[i].max[d] - sc->blocks[i].min[d]) / sp + 1e-9));
        e->particles += n;
    }
    double lo[3], hi[3];
    scene_domain(sc, &prm, lo, hi);
    e->cells = 1;
    for (int d = 0; d < dim; d++)
        e->cells *= floor((hi[d] - lo[d]) / h) + 1;
    if (e->cells > SPH_BOUNDED_GRID_CELLS) {
        /* A bounded grid (sph.h): over the fluid's box with its margins; the
         * fluid stays within its blocks and the finite colliders, or leaves
         * the domain. */
        double blo[3], bhi[3];
        for (int d = 0; d < dim; d++)
            blo[d] = HUGE_VAL, bhi[d] = -HUGE_VAL;
        for (int i = 0; i < sc->nblocks + sc->ncolliders; i++) {
            double a[3], b[3];
            if (i < sc->nblocks) {
                memcpy(a, sc->blocks[i].min, sizeof a);
                memcpy(b, sc->blocks[i].max, sizeof b);
            } else {
                struct collider c;
                collider_from_scene(&c, &sc->colliders[i - sc->nblocks], dim);
                if (!collider_bounds(&c, a, b))
                    continue;
            }
            for (int d = 0; d < dim; d++)
                blo[d] = fmin(blo[d], a[d]), bhi[d] = fmax(bhi[d], b[d]);
        }
        double cells = 1;
        for (int d = 0; d < dim; d++) {
            double L = fmin(hi[d], bhi[d]) - fmax(lo[d], blo[d]);
            cells *= floor((2 * fmax(L, 0) + 8 * h) / h) + 1;
        }
        e->cells = fmin(e->cells, cells);
    }
    if (prm.boundary == SPH_BOUNDARY_PARTICLES) {
        double layers = ceil(h / sp) + 1;
        for (int i = 0; i < sc->ncolliders; i++) {
            struct collider c;
            collider_from_scene(&c, &sc->colliders[i], dim);
            double a[3], b[3], area = 0;
            if (!collider_bounds(&c, a, b)) { /* a plane: its section of the domain */
                memcpy(a, lo, sizeof a);
                memcpy(b, hi, sizeof b);
                area = 1;
                double big = 0;
                for (int d = 0; d < dim; d++)
                    big = fmax(big, b[d] - a[d]);
                for (int d = 0; d < dim - 1; d++)
                    area *= big;
            } else { /* the surface of its bounding box, both sides of a tank's walls */
                double L[3] = {1, 1, 1};
                for (int d = 0; d < dim; d++)
                    L[d] = b[d] - a[d];
                area = dim == 2 ? 2 * (L[0] + L[1]) : 2 * (L[0] * L[1] + L[1] * L[2] + L[0] * L[2]);
                if (c.shape == SHAPE_TANK)
                    area *= 2;
            }
            e->boundary_particles += area / pow(sp, dim - 1) * layers;
        }
    }
    double nb = 0;
    sph_lattice_mass(dim, sp, h, prm.rho0, &nb);
    double lists = (ceil(1.4 * nb) + 1 + ceil(0.75 * nb) + 4) * sizeof(int);
    /* 16 double arrays, 4 int arrays and the lists per particle, allocated
     * in powers of two (up to 2x); 2 ints per cell (+1 with boundary
     * particles); 4 doubles and an int per boundary particle. */
    double cap = e->particles > 1024 ? pow(2, ceil(log2(e->particles))) : 1024;
    e->bytes = cap * (16 * sizeof(double) + 4 * sizeof(int) + lists) +
               e->cells * (e->boundary_particles > 0 ? 3 : 2) * sizeof(int) +
               e->boundary_particles * (4 * sizeof(double) + sizeof(int));
}

/* Particles that leave the domain are deleted (sinks take theirs on
 * purpose): losing more than RUN_LOST_FRACTION of the fluid that way is a
 * result to distrust. */
static int sph_scene_warning(void *self, char *msg, size_t cap)
{
    struct sph_scene *ss = self;
    long lost = ss->s->removed_domain;
    if (ss->particles0 <= 0 || (double)lost <= RUN_LOST_FRACTION * ss->particles0)
        return 0;
    snprintf(msg, cap,
             "%ld of %d particles (%.1f%%) left the domain and were deleted (more than %g%%): "
             "enlarge [domain] or close the walls",
             lost, ss->particles0, 100.0 * (double)lost / ss->particles0,
             100 * RUN_LOST_FRACTION);
    return 1;
}

static int sph_scene_save(void *self, struct ckpt *c)
{
    struct sph_scene *ss = self;
    CKPT_PUT(c, ss->particles0);
    CKPT_PUT(c, ss->derr_max_run);
    CKPT_PUT(c, ss->derr_mean_sum);
    CKPT_PUT(c, ss->comp_max_run);
    CKPT_PUT(c, ss->comp_mean_sum);
    CKPT_PUT(c, ss->spray_max_run);
    CKPT_PUT(c, ss->pe0);
    CKPT_PUT(c, ss->mech0);
    CKPT_PUT(c, ss->mech_last);
    CKPT_PUT(c, ss->mean_nb_sum);
    CKPT_PUT(c, ss->nsamples_taken);
    CKPT_PUT(c, ss->t_front_far);
    CKPT_PUT(c, ss->dens_it_sum);
    CKPT_PUT(c, ss->div_it_sum);
    CKPT_PUT(c, ss->dfsph_samples);
    CKPT_PUT(c, ss->visc_it_sum);
    CKPT_PUT(c, ss->visc_samples);
    CKPT_PUT(c, ss->tank); /* plain data */
    const double *times;
    int frames = vtk_series_frames(ss->vtk, &times);
    ckpt_put_array(c, times, (size_t)frames, sizeof *times);
    return sph_save(ss->s, c);
}

static int sph_scene_load(void *self, struct ckpt *c)
{
    struct sph_scene *ss = self;
    CKPT_GET(c, ss->particles0);
    CKPT_GET(c, ss->derr_max_run);
    CKPT_GET(c, ss->derr_mean_sum);
    CKPT_GET(c, ss->comp_max_run);
    CKPT_GET(c, ss->comp_mean_sum);
    CKPT_GET(c, ss->spray_max_run);
    CKPT_GET(c, ss->pe0);
    CKPT_GET(c, ss->mech0);
    CKPT_GET(c, ss->mech_last);
    CKPT_GET(c, ss->mean_nb_sum);
    CKPT_GET(c, ss->nsamples_taken);
    CKPT_GET(c, ss->t_front_far);
    CKPT_GET(c, ss->dens_it_sum);
    CKPT_GET(c, ss->div_it_sum);
    CKPT_GET(c, ss->dfsph_samples);
    CKPT_GET(c, ss->visc_it_sum);
    CKPT_GET(c, ss->visc_samples);
    CKPT_GET(c, ss->tank);
    size_t frames = 0;
    double *times = ckpt_get_array(c, &frames, sizeof *times, 100000000);
    int rc = c->bad ? -1 : 0;
    if (!rc && frames > 0) {
        ss->vtk = vtk_series_open(ss->opt->outdir_resolved,
                                  ss->sc->output.vtk_format ? VTK_BINARY : VTK_ASCII);
        rc = !ss->vtk || vtk_series_restore(ss->vtk, (int)frames, times) ? -1 : 0;
    }
    free(times);
    return rc ? rc : sph_load(ss->s, c);
}

const struct sim_ops sph_scene_ops = {
    .kind = "sph",
    .create = sph_scene_create,
    .destroy = sph_scene_destroy,
    .end_time = sph_scene_end_time,
    .nsamples = sph_scene_nsamples,
    .sample_time = sph_scene_frame_time,
    .nframes = sph_scene_nframes,
    .frame_time = sph_scene_frame_time,
    .advance = sph_scene_advance,
    .ncols = C_NCOLS,
    .columns = sph_columns,
    .sample = sph_scene_sample,
    .draw = sph_scene_draw,
    .finalize = sph_scene_finalize,
    .summary = sph_scene_summary,
    .plots = sph_scene_plots,
    .warning = sph_scene_warning,
    .estimate = sph_scene_estimate,
    .validate = sph_scene_validate,
    .save = sph_scene_save,
    .load = sph_scene_load,
};
