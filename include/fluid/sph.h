/*
 * sph.h - the Lagrangian SPH fluid: two solvers over one particle state,
 * grid, neighbour lists and boundary module (sph.c).
 *
 * fluid.solver = mueller (sph_mueller.c): the weakly compressible fluid of
 * Mueller, Charypar and Gross (SCA 2003): poly6 density, a gas (or Tait)
 * equation of state, spiky pressure gradient, viscosity Laplacian, gravity,
 * optional Monaghan artificial viscosity and XSPH, symplectic Euler time
 * stepping, colliders, sinks.  One step, in this fixed order:
 *   time step (CFL) -> neighbours (grid build, particles reordered into cell
 *   order, particles outside the domain removed) -> density -> pressure ->
 *   forces -> integrate (v += a dt, then x += v dt) -> instability check ->
 *   collide -> sinks.
 * fluid.solver = dfsph (sph_dfsph.c): Bender and Koschier's divergence-free
 * solver, its step described there.
 *
 * Walls: by default (boundary = particles) every collider's surface carries
 * static boundary particles (boundary.h, Akinci et al. 2012) that enter the
 * density, the pressure force (mirrored pressure) and, scaled by the
 * collider's friction, the viscous force; the collision response stays as a
 * last guard.  boundary = implicit keeps the seed's wall correction rho0 F(phi)
 * from the nearest surface of each collider, for comparison.
 *
 * Periodic axes wrap the domain [lo, hi) for neighbours and positions.
 *
 * Every pass is gather-style: particle i sums over its own neighbours in a
 * fixed order and writes only its own entries, so the result does not
 * depend on the number of OpenMP threads (bitwise).
 *
 * Units: SI.  mu (viscosity) is the dynamic viscosity in Pa s.
 */
#ifndef FLUID_SPH_H
#define FLUID_SPH_H

#include <stddef.h>

#include "fluid/boundary.h"
#include "fluid/collider.h"
#include "fluid/grid.h"
#include "fluid/kernels.h"

/* Particle state, a struct of arrays owned by struct sph.  Arrays hold cap
 * entries; the first n are live, stored in cell order after each step. */
struct sph_particles {
    int n, cap;
    double *x, *y, *z;    /* m, position (z = 0 in 2D) */
    double *vx, *vy, *vz; /* m/s, velocity */
    double *ax, *ay, *az; /* m/s^2, acceleration: written by each force pass */
    double *rho;          /* kg/m^3, density: written by each density pass */
    double *p;            /* Pa, pressure: from rho by the equation of state */
    int *nnb;             /* fluid neighbours (self excluded) found by the density pass */
    int *bnb;             /* boundary neighbours found by the density pass */
    double *rho_wall;     /* kg/m^3, the walls' part of rho (boundary particles or
                             implicit): written by each density pass */
    int *id;              /* stable particle number, for messages */
    double *mu;           /* Pa s, the particle's dynamic viscosity (pairs: the mean) */
};

enum sph_eos { EOS_GAS = 0, EOS_TAIT = 1 };
enum sph_solver { SPH_MUELLER = 0, SPH_DFSPH = 1 };
enum sph_boundary_mode { SPH_BOUNDARY_PARTICLES = 0, SPH_BOUNDARY_IMPLICIT = 1 };
/* auto: implicit where the explicit term's step, h^2 rho0 / (8 mu), is below
 * the step the pressure side takes (sph_viscosity.c) */
enum sph_visc_method { SPH_VISC_AUTO = 0, SPH_VISC_EXPLICIT = 1, SPH_VISC_IMPLICIT = 2 };
enum sph_acceleration { SPH_ACCEL_NONE = 0, SPH_ACCEL_CHEBYSHEV = 1 };

enum sph_phase { PH_GRID, PH_DENSITY, PH_FORCES, PH_INTEGRATE, PH_COLLIDE, PH_COUNT };

struct sph_params {
    int dim;
    double spacing;    /* m, initial lattice spacing */
    double h;          /* m, kernel support */
    double rho0;       /* kg/m^3 */
    int eos;           /* enum sph_eos */
    double k;          /* m^2/s^2, gas stiffness */
    double c;          /* m/s, speed of sound: sqrt(k) (gas) or given (tait) */
    double tait_B;     /* Pa, rho0 c^2 / gamma */
    int clamp_negative;
    double mu;         /* Pa s */
    double alpha;      /* Monaghan artificial viscosity */
    double xsph;       /* XSPH epsilon */
    double g[3];       /* m/s^2 */
    double dt_fixed;   /* s; NAN = adaptive */
    double cfl;
    double max_speed;  /* m/s, instability bound */
    double radius;     /* m, contact radius of a particle (spacing / 2) */
    double mass;       /* kg, per particle: makes a full lattice have rho0 */
    int boundary;      /* enum sph_boundary_mode */
    double p_background; /* Pa, added to the equation of state (0 = none) */
    int periodic[3];   /* axes that wrap */
    int solver;        /* enum sph_solver */
    double max_density_error;    /* dfsph: mean compression target, fraction of rho0 */
    double max_divergence_error; /* dfsph: mean drho/dt dt / rho0 target */
    int solve_acceleration;      /* dfsph: enum sph_acceleration (the density solve) */
    int max_iterations;          /* dfsph: per solve */
    int closed;                  /* dfsph: the fluid fills its domain (no free surface): the
                                  * solves are two-sided (sph_dfsph.c) */
    int viscosity_method;        /* enum sph_visc_method */
    double sigma;                /* N/m, surface tension (0 = none) */
};

/* DFSPH's per-particle state and per-step statistics (sph_dfsph.c). */
struct sph_dfsph {
    double *alpha;   /* 1 / (|sum m grad W|^2 + sum |m grad W|^2), per density pass */
    double *kappa;   /* p / rho^2 of the density solve (its warm start) */
    double *kappa_v; /* p / rho^2 of the divergence solve */
    double *src;     /* scratch: the solve's source term */
    double *ap;      /* scratch: the density rate of the pressure accelerations */
    double *res;     /* scratch: the compression left per particle */
    double *a3;      /* scratch: the pressure accelerations, x y z side by side */
    double *dir;     /* closed: the conjugate gradients' direction (sph_dfsph.c) */
    /* the step's pairs: particle i's fluid neighbours nj[off[i] .. off[i] +
     * cnt[i]) with g = m grad W_ij (3 floats per pair), bsum_i = sum_b psi_b
     * grad W_ib */
    size_t *off;
    int *cnt, *nj;
    float *g;
    double *bsum;
    size_t pcap;
    int cap;
    int density_iterations, divergence_iterations; /* of the last step */
    double density_error, divergence_error;        /* final, of the last step */
    double prediction_gap; /* the density the positions' update adds to the solve's
                              prediction, averaged (see SPH_DFSPH_GAP_STEPS) */
    int unconverged_steps; /* consecutive steps that hit max_iterations */
    double omega;          /* the Jacobi sweeps' relaxation (sph_dfsph_omega) */
    double dt_scale;       /* dt = auto: the CFL step times this (halved when unconverged;
                              also the share of its compression a step removes) */
};

/* The implicit viscosity solve (sph_viscosity.c, Weiler et al. 2018): its
 * pairs and conjugate-gradient vectors; its last figures. */
struct sph_visc {
    size_t *off;
    int *cnt, *nj;
    float *kx;    /* per pair: k_ij, x_ij (4 floats) */
    double *blk;  /* per particle: sum_j k_ij x x^T + walls (6) */
    double *pinv; /* the preconditioner: the inverse diagonal block (6) */
    double *u, *r, *z, *d, *ad, *dot;
    size_t pcap;
    int cap;
    /* kept by sph_visc_free: */
    int implicit;   /* the viscosity is implicit (resolved from the method) */
    double lattice; /* c_lat: the Laplacian exact on the lattice */
    int iterations; /* of the last step */
    double residual; /* final |r| / |v*| of the last step */
};
/* the solve stops at |r| <= SPH_VISC_TOLERANCE |v*| (all particles' velocities
 * as one vector) or after SPH_VISC_MAX_ITERATIONS */
#define SPH_VISC_TOLERANCE 1e-4
#define SPH_VISC_MAX_ITERATIONS 500

/* Surface tension (sph_surface.c): the colour gradient n (3 per particle)
 * and the curvature of the last force pass. */
struct sph_surface {
    double *n;     /* the colour gradient */
    double *u, *w;      /* the unit normals; scratch */
    double *kappa, *ks; /* the curvature; scratch */
    double *near_wall;  /* 1: a boundary particle within h (the band is smoothed there) */
    double *facing;     /* 1: n agrees with its band neighbours' mean; 0: it points against it */
    int cap;
    double *band; /* the band's integral of |n| through the surface (sph_surface.c) */
};
/* the surface band: particles with |n| >= SPH_SURFACE_BAND / h */
#define SPH_SURFACE_BAND 0.2
#define SPH_SURFACE_KAPPA_MAX 1.0
/* The surface force needs viscous damping at the particle scale: below a
 * particle-scale Ohnesorge number mu / sqrt(rho0 sigma dx) of this, its
 * curvature noise feeds motion faster than the viscosity takes it out
 * (measured at 3 spacings, docs/NOTES.md "Stop 34": a 2D drop at rest,
 * 24 across, breaks up at 0.004 (water) and 0.041, sheds 8 of 448
 * particles at 0.081 and holds at 0.12 and above; a square pulling itself
 * round, 31 across, sheds at 0.10 and 0.25 and holds at 0.50).  A run
 * below it is told so when it starts. */
#define SPH_SURFACE_OH_MIN 0.06

#define SPH_MAX_COLLIDERS 16
#define SPH_WALL_TABLE 256
#define SPH_TAIT_GAMMA 7.0
/* boundary = particles: the collision guard acts within this many spacings
 * of a surface (implicit walls: half a spacing, the particle radius) */
#define SPH_GUARD_FRACTION 0.25
/* dfsph with dt = auto: the CFL step (cfl spacing / v_max) is capped at
 * SPH_DFSPH_DT_GRAVITY sqrt(spacing / |g|) and at SPH_DFSPH_DT_MAX (s).  The
 * Jacobi solve needs iterations growing as dt^2 (measured on a 0.4 m column
 * at 1 cm: 10 at 1 ms, 40 at 2 ms, 85 at 3 ms, > 100 and chaos at 5 ms); the
 * gravity cap, 2.6 ms at 1 cm, keeps a still column near 50. */
#define SPH_DFSPH_DT_GRAVITY 0.08
#define SPH_DFSPH_DT_MAX 0.005
/* ... and, for a fluid deeper than SPH_DFSPH_DT_DEPTH spacings (D, its
 * deepest column: sph_fluid_depth), at that cap times sqrt(DEPTH spacing /
 * D), i.e. SPH_DFSPH_DT_GRAVITY sqrt(DEPTH) spacing / sqrt(g D): the
 * sweeps the halved warm start needs grow as dt^2 g D / spacing^2 (the
 * pressure of a column D deep, rebuilt a kernel radius a sweep), and a 0.6
 * m tank at 4 mm (150 spacings) blew up at 1.6 ms and settles at 0.92 and
 * 1.1 ms.  Columns up to DEPTH spacings (the 0.4 m tanks of make verify at
 * 1 cm: 40) keep the cap above. */
#define SPH_DFSPH_DT_DEPTH 50.0
/* dfsph with solve_acceleration = chebyshev: the spectral radius of the
 * density solve's Jacobi sweep that Chebyshev's semi-iteration assumes
 * (sph_dfsph.c).  Sweeps a step measured on hydrostatic_2d_dfsph (54.2
 * plain): 24.5 at 0.9, 17.6 at 0.95, 11.6 at 0.98, 12.9 at 0.99, 10.7 at
 * 0.995 (with 19% more compression); on the 3D dam break's first 0.3 s
 * (8.9 plain): 5.1, 4.8 and 5.0 at 0.9, 0.95 and 0.98. */
#define SPH_DFSPH_CHEBYSHEV 0.95
/* dfsph: the density solve stops on the compression it predicts linearly,
 * rho + dt D rho / Dt; the density summed at the moved positions is larger
 * by the kernel's curvature over the step (second order in dt v / h) and
 * by the contact step and the collision guard.  Each step measures that
 * gap (the mean compression at its start less the last solve's final
 * figure), averages it over about this many steps (an exponential mean:
 * single steps of a settled 3D tank scatter it from 3.5e-5 to 1.6e-4 of
 * rho0), and the solve stops that much below fluid.max_density_error, so
 * that the tolerance bounds the fluid's compression, not its prediction's.
 * Measured at the default 1e-3 (make verify): hydrostatic_3d [dfsph]
 * 0.107% before, 0.0996% after, hydrostatic_2d_dfsph 0.1002% and 0.0999%;
 * in a trial on the step's own gap instead of the mean, the 3D tank's
 * pressure slope read 2.19% (0.18% before, 0.31% with the mean). */
#define SPH_DFSPH_GAP_STEPS 50
/* ... and at most this share of the tolerance.  The gap does not shrink
 * with the tolerance (8e-5 of rho0 in hydrostatic_3d's tank at 1e-3; the 3D
 * dam break at 2.5e-4 compresses 2.2e-4 beyond it), so a tight one cannot
 * absorb it: at 2.5e-4 (the 3D DFSPH scenes' Chebyshev solve) the first
 * 0.3 s of dam_break_3d_dfsph took 10% longer with this share (0.041%
 * compression instead of 0.047%) and 17% longer with half (0.037%). */
#define SPH_DFSPH_GAP_SHARE 0.25
/* dfsph: this many consecutive unconverged steps stop the run */
#define SPH_DFSPH_UNCONVERGED_STEPS 5
#define SPH_MAX_SINKS 8

struct sph {
    struct sph_params prm;
    struct kernel kern;
    struct sph_particles P;
    struct grid grid;
    double dom_lo[3], dom_hi[3];
    int grid_bounded; /* the grid covers the fluid's bounding box, not the domain */
    int grid_placed;  /* a bounded grid has been placed over the particles */
    struct collider col[SPH_MAX_COLLIDERS];
    int ncol;
    double sink_lo[SPH_MAX_SINKS][3], sink_hi[SPH_MAX_SINKS][3];
    int nsinks;
    double open_at; /* s: tanks' orifices open at this time */
    int brute;      /* reference O(N^2) neighbour search */
    int auto_max_speed; /* the instability bound was derived, not given */
    int walls;      /* implicit walls: colliders act as continuous fluid at rest */
    struct sph_boundary B; /* boundary particles (boundary = particles) */
    int boundary_dirty;    /* colliders changed: B is rebuilt before the next pass */
    int *bnl;              /* boundary neighbour lists: bnbcap per particle */
    int bnbcap;
    double min_pair_distance; /* m, smallest fluid-fluid distance seen by a density pass */
    double visc_lattice;      /* lattice factor of the viscosity Laplacian (see below) */
    double av_rate;           /* 1/s, the artificial viscosity's damping rate on the lattice */
    double mu_max;            /* Pa s, the largest particle viscosity */
    int pressure_forces;      /* the force pass applies the pressure terms (mueller) */
    struct sph_dfsph dfsph;
    struct sph_visc visc;
    struct sph_surface surf;
    double wall_F[SPH_WALL_TABLE + 1]; /* F(d): kernel fraction beyond a wall at d */
    /* evolution */
    double t;
    long steps;
    double dt_last;
    double v_max, a_max; /* of the last step */
    long removed_domain, removed_sink;
    double outflow_volume; /* m^3 (2D: m^2), volume of the particles the sinks took */
    double removed_energy; /* J (2D: J/m), kinetic + potential (sph_energy) of the removed */
    double lattice_neighbours; /* neighbours of a particle in a full lattice */
    double phase_seconds[PH_COUNT];
    double *spare; /* scratch: the reorder buffer, then 1/rho for the force pass */
    int *nbl;      /* neighbour lists: nbcap per particle, written by the density pass */
    int nbcap;
    int *ispare;
    double *xs[3]; /* XSPH velocity corrections (allocated when xsph > 0) */
    /* Polled before every step of sph_advance (NULL: never): non-zero stops
     * the advance between two steps with SPH_STOPPED (a signal, say). */
    int (*should_stop)(void);
};

/* A domain of more grid cells than this gets a grid over the fluid's
 * bounding box, moved with it, instead of one over the whole domain. */
#define SPH_BOUNDED_GRID_CELLS 4000000.0

/* The most particles a simulation holds (sizes stay ints). */
#define SPH_MAX_PARTICLES 50000000
/* sph_advance's return when should_stop asked it to stop. */
#define SPH_STOPPED 1

/* An empty simulation over the domain [lo, hi]; particles are added with
 * sph_add_block / sph_add_particle.  NULL on failure with err set. */
struct sph *sph_create(const struct sph_params *prm, const double lo[3], const double hi[3],
                       char *err, size_t cap);
void sph_destroy(struct sph *s);

int sph_add_collider(struct sph *s, const struct collider *c);
int sph_add_particle(struct sph *s, const double x[3], const double v[3]);
/* Fill [lo, hi] with a lattice of the parameters' spacing, offset by half a
 * spacing from the faces.  Returns the number added, -1 on failure. */
int sph_add_block(struct sph *s, const double lo[3], const double hi[3], const double v[3]);
/* The lattice points of the block around the ball (disc) of centre c and
 * radius R that lie inside it. */
int sph_add_ball(struct sph *s, const double c[3], double R, const double v[3]);
/* Add to the velocities of particles first..n-1 the irrotational straining
 * flow of a drop's n = 2 mode about c: S (x - c) along x and -S (y - c)
 * along y in 2D; S (x, -y/2, -z/2) about c in 3D. */
void sph_add_strain(struct sph *s, int first, const double c[3], double S);
/* Particles [first, last) get the viscosity mu (Pa s; a block of its own
 * liquid); the explicit or implicit choice follows the largest. */
void sph_set_viscosity(struct sph *s, int first, int last, double mu);

/* DFSPH's Jacobi sweep pr <- pr - omega alpha r / dt^k converges only for
 * omega < 2 / lambda, lambda the largest eigenvalue of alpha_i times the
 * solve's matrix (the divergence of the pressure accelerations).  On a full
 * lattice of spacing s with the cubic spline of support h, a pressure wave
 * exp(i k.x) has eigenvalue |sum_j sin(k.x_ij) m grad W_ij|^2 / sum_j |m
 * grad W_ij|^2; sph_dfsph_jacobi_bound is its largest value over the
 * Brillouin zone (sampled 33^2 / 17^3 times, h / s up to 6).  Measured: 2.15
 * in 2D and 2.81 in 3D at h = 2 s, 3.77 and 7.45 at 3 s. */
double sph_dfsph_jacobi_bound(int dim, double spacing, double h);

/* The relaxation used: omega = min(1/2, SPH_DFSPH_OMEGA_MARGIN / lambda).  The
 * paper's and IISPH's omega = 1/2 diverges once lambda > 4 (3D, h = 3 s: a
 * ball of water with surface tension went hollow, 3.3 Pa inside against
 * 14.5; 2D, h = 3 s: a sloshing tank blew up), and a settled, disordered
 * fluid has a larger lambda than the lattice: 1/2 at 2D's 3.77 (omega
 * lambda = 1.89) blew up, 0.4 (1.51) ran; so the margin 1.5 keeps omega
 * lambda 25% under the bound, and leaves omega = 1/2 at h = 2 s. */
#define SPH_DFSPH_OMEGA_MARGIN 1.5

/* DFSPH's contact: a pair of particles whose separation after the step
 * would fall below SPH_DFSPH_CONTACT spacings stops approaching (the
 * approaching part of their relative velocity along the line between them
 * is removed, half from each: inelastic, momentum kept to the last bit).  A
 * free surface has no pressure to keep its particles apart, and the cubic
 * kernel's gradient vanishes at r = 0: measured, the surface of a 3D tank
 * paired up to 0.023 spacings and a 3D drop put two particles on one point
 * (3e-14 m); with the contact, 0.30 and 0.28.  A fluid at rest keeps its
 * pairs beyond 0.3 spacings (the 2D tank and dam break: 0.35, unchanged to
 * the bit). */
#define SPH_DFSPH_CONTACT 0.3
double sph_dfsph_omega(int dim, double spacing, double h);

/* The mass that gives a full lattice of spacing s density rho0 with the
 * poly6 kernel of support h (the lattice sum, self included). */
double sph_lattice_mass(int dim, double spacing, double h, double rho0, double *neighbours);

/* The factor that makes the viscosity Laplacian of Mueller's eq. 14,
 * sum_j V_j (v_j - v_i) lap W_visc, exact on the initial lattice: 2 dim over
 * the lattice's second moment sum_j V_j r_j^2 lap W_visc (V_j = m / rho0),
 * whose continuum value int r^2 lap W dV is 2 dim.  The lattice sum falls
 * short by 14% (2D, h = 2 s), 4.7% (2D, h = 3 s) and 1-4% in 3D, and a
 * Poiseuille channel then runs that much too fast.  Like the lattice mass it
 * depends only on dim and h / s, never on the scene's physics. */
double sph_viscosity_lattice_factor(int dim, double spacing, double h, double mass, double rho0);

/* The damping rate (1/s) of the artificial viscosity on the lattice of
 * spacing s: the force pass's pair term is a_i = -sum_j D_ij (v_ij . e_ij)
 * e_ij over approaching pairs, D_ij = m alpha c h_s |grad W_spiky(r)| r /
 * (rho0 (r^2 + 0.01 h_s^2)), h_s = h / 2, and this is sum_j D_ij.  The
 * operator's largest eigenvalue is at most 2 sum_j D_ij (Gershgorin), so
 * the explicit step is stable (|1 - dt lambda| <= 1 for every mode) when dt
 * sum_j D_ij <= 1.  dfsph's dt = auto keeps within it (sph_dt_limits); its
 * particle-speed CFL alone did not: measured, a 2D column at alpha = 1, c =
 * 10 m/s threw particles at 1-3 m/s from dt = 2.0 ms at h = 3 spacings
 * (3.1 / sum_j D_ij; 161 times in 3 s) and 2.5 ms at h = 2 (3.7 /), never
 * at 1.75 ms.  mueller's dt (the speed of sound) is left as it is: at a
 * fixed 0.6 ms, within this limit, hydrostatic_2d read no better. */
double sph_av_rate(int dim, double spacing, double h, double mass, double rho0, double alpha,
                   double c);

/* The three dt limits (s) at the current state; returns the smallest
 * (times cfl where it applies).  visc_limit is the viscosity's, and for
 * dfsph also the artificial viscosity's (sph_av_rate). */
double sph_dt_limits(const struct sph *s, double *cfl_limit, double *force_limit,
                     double *visc_limit);

/* One step of dt.  0 ok; -1 unstable (err names time, step, particle,
 * quantity and a hint); -2 out of memory. */
int sph_step(struct sph *s, double dt, char *err, size_t cap);
/* dfsph: the largest step dt = auto takes at any depth (see
 * SPH_DFSPH_DT_GRAVITY), and for the fluid as it is (SPH_DFSPH_DT_DEPTH). */
double sph_dfsph_dt_max(const struct sph_params *q);
double sph_dfsph_dt_cap(const struct sph *s);
/* The deepest column of fluid along gravity (the highest particle of a
 * column one spacing wide along x and z, wider over a spread of more than
 * 1024 spacings, above its lowest, plus a spacing), in m; 0 unless gravity
 * points along -y and y does not wrap. */
double sph_fluid_depth(const struct sph *s);
/* Steps (adaptive or fixed dt) until t reaches t_end exactly; 0 ok,
 * SPH_STOPPED when should_stop asked, < 0 as sph_step. */
int sph_advance(struct sph *s, double t_end, char *err, size_t cap);

/* Particle i's neighbours as the last density pass saw them, the walls'
 * share of its kernel counted as the lattice neighbours it stands for: a
 * full lattice's count (lattice_neighbours) at a wall or in a corner too. */
static inline double sph_support(const struct sph *s, int i)
{
    return s->P.nnb[i] + s->lattice_neighbours * s->P.rho_wall[i] / s->prm.rho0;
}

/* Checkpoint the evolving state / restore it into a simulation created
 * from the same scene (checkpoint.h).  0 ok. */
struct ckpt;
int sph_save(const struct sph *s, struct ckpt *c);
int sph_load(struct sph *s, struct ckpt *c);

/* Neighbours + density + pressure only (for diagnostics and tests). */
int sph_update_density(struct sph *s);

struct sph_stats {
    double kinetic_energy;      /* J (2D: J/m) */
    double potential_energy;    /* J (2D: J/m), sum m (-g . (x - v dt_last / 2)) over the
                                   fluid (the positions in step with the velocities);
                                   NAN when gravity points along an axis that wraps */
    double density_error_max;   /* |rho - rho0| / rho0 over full-support particles (fluid
                                   neighbours plus the walls' share of the kernel) */
    double density_error_mean;
    /* max(rho - rho0, 0) / rho0 over every fluid particle: the compression
     * alone, the measure DFSPH's solves stop on (Bender and Koschier 2017)
     * and what an incompressible solver is judged by; density_error also
     * counts a liquid pulled apart (a splash's particles spread over the
     * kernel with a lattice's count of neighbours, below rho0) */
    double compression_max;
    double compression_mean;
    double v_max;
    double front_x;             /* m, largest x of the liquid: of the particles with at
                                   least half a lattice's support (spray excluded) */
    double spray_fraction;      /* of the fluid particles, those with less than half a
                                   lattice's support (fluid neighbours plus the walls'
                                   share): the liquid scattered as spray (0 before the
                                   first step) */
    double level;               /* m, probe level (NAN without a probe) */
    double mean_neighbours;     /* fluid neighbours per particle */
    double mean_boundary_neighbours; /* boundary particles per fluid particle */
    double momentum[3];         /* kg m/s */
    double min_pair_distance;   /* m, smallest fluid-fluid distance any density pass saw */
    int particles;
};
/* Particle i's kinetic plus potential energy, the potential -m g . (x - v
 * dt_last / 2) (where symplectic Euler's positions are in step with its
 * velocities: see sph_stats). */
double sph_energy(const struct sph *s, int i);
/* The mean over every fluid particle of max(rho - rho0, 0) / rho0 (the
 * compression DFSPH's max_density_error bounds); *max, if not NULL, its
 * largest.  Summed in particle order: the same for any number of threads. */
double sph_compression(const struct sph *s, double *max);
/* Diagnostics of the current state; probe may be NULL. */
void sph_stats(const struct sph *s, const double *probe_lo, const double *probe_hi,
               struct sph_stats *st);

/* Remove the particles from `first` on for which keep(s, x, ctx) is 0
 * (before the first step); returns how many are left from `first` on. */
int sph_filter(struct sph *s, int first,
               int (*keep)(const struct sph *, const double x[3], const void *), const void *ctx);

/* 1 + the index of the first sink that holds x (the sinks' boxes, edges
 * included), 0 if none. */
int sph_in_sink(const struct sph *s, const double x[3]);

/* Bytes of heap per particle capacity (particle arrays + grid). */
double sph_bytes_per_particle(const struct sph *s);

#endif
