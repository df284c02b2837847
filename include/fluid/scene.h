/*
 * scene.h - scene files: INI text (libinih) and --set overrides turned into
 * plain, validated structs.
 *
 * A scene is data.  Every key the program understands is one row of a table
 * in scene.c (section, key, type, unit, default, range, which scene kinds use
 * it); the same table parses, validates, prints (`fluid check`), writes
 * `scene.resolved` and documents the keys (`fluid keys`).  Unknown sections
 * and keys are errors.  Errors read "file:line: section.key: expected X, got
 * "Y"" and are returned, never printed here.
 *
 * Units are SI throughout.  Vectors have `dim` components; unused components
 * of the 3-vectors below are 0.
 */
#ifndef FLUID_SCENE_H
#define FLUID_SCENE_H

#include <stdio.h>

#include "fluid/sph.h" /* enum sph_eos, enum collider_shape, enum sph_boundary_mode */

enum scene_kind { SCENE_TOWER = 0, SCENE_SPH = 1 };
enum scene_wall { WALL_PX, WALL_NX, WALL_PZ, WALL_NZ };
enum scene_color_by { COLOR_SPEED, COLOR_PRESSURE, COLOR_DENSITY, COLOR_NONE };
/* How SPH water is drawn: auto = surface. */
enum scene_style { STYLE_AUTO, STYLE_SURFACE, STYLE_SPHERES };
enum scene_projection { PROJ_AUTO, PROJ_PERSPECTIVE, PROJ_ORTHOGRAPHIC };

#define SCENE_MAX_BLOCKS 16
#define SCENE_MAX_COLLIDERS 16
#define SCENE_MAX_SINKS 8
#define SCENE_NAME_MAX 64

/* [scene] */
struct scene_common {
    char name[SCENE_NAME_MAX]; /* output folder and video name: [A-Za-z0-9_.-] */
    int kind;                  /* enum scene_kind */
    int dim;                   /* 2 or 3 */
    double duration;           /* s simulated; NAN = auto (tower: until empty) */
    double fps;                /* frames (and time-series rows) per video second */
    int samples;               /* tower: time-series rows; 0 = one per frame */
    double gravity[3];         /* m/s^2 */
};

/* [tank]: the perfect-fluid water tower (kind = tower), and open_at for the
 * SPH tanks. */
struct scene_tank {
    double side;             /* m, square tank: section S = side^2 */
    double water_height;     /* m, initial level H above the orifice */
    double orifice_diameter; /* m (NAN when given as an area) */
    double orifice_area;     /* m^2; always resolved after loading */
    double orifice_height;   /* m, orifice above the ground (jet) */
    double pressure;         /* Pa, gauge pressure on the free surface */
    double density;          /* kg/m^3 */
    double discharge_coefficient; /* Cd, Q = Cd s u */
    double velocity_coefficient;  /* Cv, v = Cv u */
    double rtol, atol;            /* ODE tolerances (relative; absolute in m) */
    double open_at;               /* s, SPH: time the orifice opens */
    double jet_height;            /* m, SPH: height where jet_x is measured; NAN = auto */
    double flow_window;           /* s, SPH: smoothing window of the measured flow */
};

/* [fluid] (kind = sph) */
struct scene_fluid {
    double particle_spacing;     /* m */
    double kernel_radius;        /* m, support h; NAN = 2 x spacing */
    double rest_density;         /* kg/m^3 */
    int eos;                     /* enum sph_eos */
    double gas_stiffness;        /* m^2/s^2 */
    double sound_speed;          /* m/s (tait) */
    int clamp_negative_pressure; /* bool */
    double viscosity;            /* Pa s, dynamic */
    int viscosity_method;        /* enum sph_visc_method */
    double surface_tension;      /* N/m */
    double artificial_viscosity; /* Monaghan alpha */
    double xsph;                 /* XSPH epsilon, 0 = off */
    int boundary;                /* enum sph_boundary_mode */
    int solver;                  /* enum sph_solver */
    double max_density_error;    /* dfsph, fraction */
    double max_divergence_error; /* dfsph, fraction */
    int solve_acceleration;      /* enum sph_acceleration, dfsph */
    int max_iterations;          /* dfsph */
    int free_surface;            /* bool, dfsph: false = the fluid fills a closed or periodic domain */
    double background_pressure;  /* Pa */
    double dt;                   /* s; NAN = auto */
    double cfl;                  /* lambda in lambda h / (c + v_max) */
    double max_speed;            /* m/s instability bound; NAN = derived */
};

enum scene_block_shape { BLOCK_BOX = 0, BLOCK_BALL = 1 };

struct scene_block {
    int shape;             /* enum scene_block_shape */
    double min[3], max[3]; /* m; a ball: its bounding box */
    double center[3];      /* m, ball */
    double radius;         /* m, ball */
    double viscosity;      /* Pa s; NAN = fluid.viscosity */
    double velocity[3];    /* m/s initial velocity */
    double taylor_green;   /* m/s, amplitude of an added Taylor-Green vortex */
    double strain_rate;    /* 1/s, an added straining flow about the centre */
    int line;
};

struct scene_collider {
    int shape;              /* enum collider_shape */
    int inside;             /* bool: container (fluid inside) */
    double min[3], max[3];  /* box, tank: m */
    double center[3];       /* sphere: centre; cylinder: centre of the base */
    double radius;          /* m */
    double height;          /* m, cylinder */
    double point[3];        /* plane: a point on it */
    double normal[3];       /* plane: towards the fluid */
    double restitution;     /* e: v_n' = -e v_n */
    double friction;        /* fraction of tangential speed removed per contact */
    double adhesion;        /* surface tension at the wall: 0 none .. 1 fully wetting */
    double orifice_diameter; /* tank: m (2D: slot height) */
    double orifice_height;   /* tank: m, centre above the tank floor */
    int orifice_wall;        /* enum scene_wall */
    double wall_thickness;   /* tank: m */
    int line;
};

struct scene_box {
    double min[3], max[3];
    int periodic; /* domain: bit mask of the wrapping axes (x 1, y 2, z 4) */
    int present;
    int line;
};

/* [render] and [camera] */
struct scene_render {
    int width, height;    /* px */
    double background[3]; /* RGB 0..1 */
    int msaa;             /* samples per pixel, 1 = off */
    double video_seconds; /* tower: length of the film */
    int color_by;         /* enum scene_color_by */
    double color_min, color_max; /* range of the colour map; NAN = auto */
    int hud;                     /* bool */
    int style;                   /* enum scene_style */
};

struct scene_camera {
    int projection;      /* enum scene_projection */
    double position[3];  /* m; NAN in [0] = automatic framing */
    double look_at[3];   /* m */
    double up[3];
    double fov;          /* degrees, vertical (perspective) */
};

/* The most frames (and SPH time-series rows) a scene may ask for. */
#define SCENE_MAX_FRAMES 10000000

struct scene_output {
    int vtk;        /* bool */
    int vtk_format; /* enum vtk_format: 0 ascii, 1 binary */
    double checkpoint; /* wall seconds between checkpoints; 0 = none */
};

enum scene_verify_case { VERIFY_NONE, VERIFY_HYDROSTATIC, VERIFY_STILL_WATER, VERIFY_POISEUILLE,
                         VERIFY_TAYLOR_GREEN, VERIFY_DAM_BREAK, VERIFY_DROP,
                         VERIFY_DROP_OSCILLATION, VERIFY_STANDING_WAVE, VERIFY_CONTACT_ANGLE,
                         VERIFY_GRAVITY_CURRENT };

/* [verify]: the known answer of a verification scene */
struct scene_verify {
    int kind; /* enum scene_verify_case */
};

struct scene {
    char path[512];
    struct scene_common scene;
    struct scene_tank tank;
    struct scene_fluid fluid;
    struct scene_render render;
    struct scene_camera camera;
    struct scene_output output;
    struct scene_verify verify;
    struct scene_box probe, domain;
    int nblocks, ncolliders, nsinks;
    struct scene_block blocks[SCENE_MAX_BLOCKS];
    struct scene_collider colliders[SCENE_MAX_COLLIDERS];
    struct scene_box sinks[SCENE_MAX_SINKS];
};

struct scene_error {
    char msg[768];
};

/* Load `path`, apply the `nsets` overrides "section.key=value" in order, and
 * validate.  0 on success; otherwise -1 with err->msg set.  The override of a
 * repeated section ([block], [collider], [sink]) applies to every instance;
 * "collider#2.radius=..." (1-based) names one. */
int scene_load(struct scene *sc, const char *path, const char *const *sets, int nsets,
               struct scene_error *err);

/* Write the resolved scene (every key, defaults included) as a loadable
 * scene file.  The resolved file reloads to the same struct. */
void scene_write_resolved(const struct scene *sc, FILE *fp);

/* Print the resolved parameters with units, for `fluid check`. */
void scene_print(const struct scene *sc, FILE *fp);

/* Print the key reference (section, key, type, unit, default, meaning), as
 * text, as Markdown tables (for the README) or as roff (for fluid.1). */
enum scene_keys_format { KEYS_TEXT, KEYS_MARKDOWN, KEYS_MAN };
void scene_print_keys(FILE *fp, enum scene_keys_format format);

const char *scene_kind_name(int kind);

struct cJSON;
/* Add "parameters": every resolved key, section by section (repeated
 * sections as arrays), to a summary object. */
void scene_to_json(const struct scene *sc, struct cJSON *root);

#endif
