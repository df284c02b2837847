/*
 * scene.c - the scene loader.
 *
 * Flow: read the file into memory -> pre-scan lines (length limit, section
 * headers, indentation) -> libinih parses key = value pairs into a raw list
 * -> --set overrides edit the raw list -> the key table below converts and
 * validates every value into struct scene -> cross-field checks.
 *
 * Debian's libinih r55 is built with its defaults, which this file accounts
 * for: '#' starts a comment only at the start of a line (we strip " # ..."
 * from values ourselves), lines of more than INI_MAX_LINE - 2 bytes would be
 * split (we refuse them), an indented line continues the previous value (we
 * refuse it, since scenes never mean that), and the handler gets no line
 * number and no notice of a new section (our reader counts lines and the
 * pre-scan records the section headers, so repeated sections stay apart).
 */
#include "fluid/scene.h"

#include <ctype.h>
#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/record.h"
#include "fluid/util.h"
#include <cjson/cJSON.h>

/* ---- the raw store --------------------------------------------------- */

#define RAW_MAX_ENTRIES 1024
#define RAW_MAX_SECTIONS 128
#define RAW_VALUE_MAX 256
#define LINE_LIMIT (INI_MAX_LINE - 2)

struct raw_section {
    char name[32];
    int line;
    int ordinal; /* 0-based among sections of the same name */
};

struct raw_entry {
    int section; /* index into raw.sections */
    char key[64];
    char value[RAW_VALUE_MAX];
    int line; /* 0 for --set */
    char origin[160]; /* "--set collider.radius=0.1" for overrides */
    int used;
};

struct raw {
    const char *path;
    char *text;
    char **lines; /* lines[i] is line i+1 (without newline) */
    int nlines;
    int *section_of_line; /* raw section index active at each line, -1 before any */
    struct raw_section sections[RAW_MAX_SECTIONS];
    int nsections;
    struct raw_entry *entries;
    int nentries;
    int reader_line; /* lines handed to inih so far */
    struct scene_error *err;
    int failed;
    int last_entry_line;
};

static void set_err(struct scene_error *err, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
static void set_err(struct scene_error *err, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
}

/* "file:line" or "file: --set a.b=c" */
static const char *where(const struct raw *r, const struct raw_entry *e, char *buf, size_t cap)
{
    if (e && e->line > 0)
        snprintf(buf, cap, "%s:%d", r->path, e->line);
    else if (e)
        snprintf(buf, cap, "%s: %s", r->path, e->origin);
    else
        snprintf(buf, cap, "%s", r->path);
    return buf;
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    char *end = s + strlen(s);
    while (end > s && isspace((unsigned char)end[-1]))
        *--end = '\0';
    return s;
}

/* The sections a scene may contain, and which may repeat. */
static const struct {
    const char *name;
    int repeated;
    int max;
} section_names[] = {
    {"scene", 0, 1},    {"tank", 0, 1},   {"fluid", 0, 1},
    {"block", 1, SCENE_MAX_BLOCKS},       {"collider", 1, SCENE_MAX_COLLIDERS},
    {"sink", 1, SCENE_MAX_SINKS},         {"probe", 0, 1},
    {"domain", 0, 1},   {"render", 0, 1}, {"camera", 0, 1},
    {"output", 0, 1},   {"verify", 0, 1},
};
#define NSECTION_NAMES (sizeof section_names / sizeof section_names[0])

static int section_kind(const char *name)
{
    for (size_t i = 0; i < NSECTION_NAMES; i++)
        if (strcmp(section_names[i].name, name) == 0)
            return (int)i;
    return -1;
}

static int add_section(struct raw *r, const char *name, int line)
{
    int k = section_kind(name);
    if (k < 0) {
        char list[256] = "";
        for (size_t i = 0; i < NSECTION_NAMES; i++) {
            strcat(list, i ? ", " : "");
            strcat(list, section_names[i].name);
        }
        set_err(r->err, "%s:%d: [%s]: unknown section (expected one of: %s)", r->path, line, name,
                list);
        return -1;
    }
    int ordinal = 0, first = 0;
    for (int i = 0; i < r->nsections; i++)
        if (strcmp(r->sections[i].name, name) == 0) {
            if (!ordinal)
                first = r->sections[i].line;
            ordinal++;
        }
    if (ordinal > 0 && !section_names[k].repeated) {
        set_err(r->err, "%s:%d: [%s]: section given twice (first on line %d); only [block], "
                        "[collider] and [sink] repeat",
                r->path, line, name, first);
        return -1;
    }
    if (ordinal >= section_names[k].max || r->nsections >= RAW_MAX_SECTIONS) {
        set_err(r->err, "%s:%d: [%s]: too many sections (at most %d)", r->path, line, name,
                section_names[k].max);
        return -1;
    }
    struct raw_section *s = &r->sections[r->nsections++];
    snprintf(s->name, sizeof s->name, "%s", name);
    s->line = line;
    s->ordinal = ordinal;
    return r->nsections - 1;
}

static int find_section(const struct raw *r, const char *name, int ordinal)
{
    for (int i = 0; i < r->nsections; i++)
        if (strcmp(r->sections[i].name, name) == 0 && r->sections[i].ordinal == ordinal)
            return i;
    return -1;
}

static int count_sections(const struct raw *r, const char *name)
{
    int n = 0;
    for (int i = 0; i < r->nsections; i++)
        n += strcmp(r->sections[i].name, name) == 0;
    return n;
}

/* Pre-scan: line lengths, section headers, indentation of key lines. */
static int prescan(struct raw *r)
{
    int cur = -1;
    for (int i = 0; i < r->nlines; i++) {
        char *line = r->lines[i];
        size_t len = strlen(line);
        if (len && line[len - 1] == '\r')
            line[--len] = '\0';
        if (len > LINE_LIMIT) {
            set_err(r->err, "%s:%d: line is %zu bytes long; at most %d are allowed (split it)",
                    r->path, i + 1, len, LINE_LIMIT);
            return -1;
        }
        const char *p = line;
        if (i == 0 && (unsigned char)p[0] == 0xEF && (unsigned char)p[1] == 0xBB &&
            (unsigned char)p[2] == 0xBF)
            p += 3;
        const char *s = p;
        while (isspace((unsigned char)*s))
            s++;
        if (*s == '[') {
            const char *end = strchr(s, ']');
            if (!end) {
                set_err(r->err, "%s:%d: expected \"[section]\", got \"%s\"", r->path, i + 1, s);
                return -1;
            }
            char name[64];
            size_t n = (size_t)(end - s - 1);
            if (n >= sizeof name)
                n = sizeof name - 1;
            memcpy(name, s + 1, n);
            name[n] = '\0';
            cur = add_section(r, trim(name), i + 1);
            if (cur < 0)
                return -1;
        } else if (*s && *s != '#' && *s != ';' && s != p) {
            set_err(r->err,
                    "%s:%d: indented line: libinih would read it as the continuation of the "
                    "previous value; remove the leading white space",
                    r->path, i + 1);
            return -1;
        }
        r->section_of_line[i] = cur;
    }
    return 0;
}

static char *reader(char *buf, int size, void *stream)
{
    struct raw *r = stream;
    if (r->reader_line >= r->nlines)
        return NULL;
    snprintf(buf, (size_t)size, "%s\n", r->lines[r->reader_line]);
    r->reader_line++;
    return buf;
}

/* Strip an inline "# comment": '#' at the start or after white space. */
static void strip_hash_comment(char *v)
{
    for (char *p = v; *p; p++)
        if (*p == '#' && (p == v || isspace((unsigned char)p[-1]))) {
            *p = '\0';
            break;
        }
}

static struct raw_entry *find_entry(struct raw *r, int section, const char *key)
{
    for (int i = 0; i < r->nentries; i++)
        if (r->entries[i].section == section && strcmp(r->entries[i].key, key) == 0)
            return &r->entries[i];
    return NULL;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    struct raw *r = user;
    (void)section;
    if (r->failed)
        return 1;
    int line = r->reader_line;
    int sec = (line >= 1 && line <= r->nlines) ? r->section_of_line[line - 1] : -1;
    if (sec < 0) {
        set_err(r->err, "%s:%d: %s: key outside any section (start with [scene])", r->path, line,
                name);
        r->failed = 1;
        return 0;
    }
    if (r->nentries >= RAW_MAX_ENTRIES) {
        set_err(r->err, "%s:%d: too many keys (at most %d)", r->path, line, RAW_MAX_ENTRIES);
        r->failed = 1;
        return 0;
    }
    char v[RAW_VALUE_MAX];
    if (strlen(value) >= sizeof v) {
        set_err(r->err, "%s:%d: %s.%s: value too long", r->path, line, r->sections[sec].name, name);
        r->failed = 1;
        return 0;
    }
    snprintf(v, sizeof v, "%s", value);
    strip_hash_comment(v);
    struct raw_entry *old = find_entry(r, sec, name);
    if (old) {
        set_err(r->err, "%s:%d: %s.%s: given twice in one section (first on line %d)", r->path,
                line, r->sections[sec].name, name, old->line);
        r->failed = 1;
        return 0;
    }
    struct raw_entry *e = &r->entries[r->nentries++];
    memset(e, 0, sizeof *e);
    e->section = sec;
    snprintf(e->key, sizeof e->key, "%s", name);
    snprintf(e->value, sizeof e->value, "%s", trim(v));
    e->line = line;
    return 1;
}

static void raw_free(struct raw *r)
{
    free(r->text);
    free(r->lines);
    free(r->section_of_line);
    free(r->entries);
}

static int raw_read(struct raw *r, const char *path, struct scene_error *err)
{
    memset(r, 0, sizeof *r);
    r->path = path;
    r->err = err;
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        set_err(err, "%s: cannot open scene: %s", path, strerror(errno));
        return -1;
    }
    size_t cap = 4096, n = 0;
    r->text = malloc(cap);
    for (;;) {
        if (!r->text) {
            fclose(fp);
            set_err(err, "%s: out of memory", path);
            return -1;
        }
        n += fread(r->text + n, 1, cap - n - 1, fp);
        if (n < cap - 1)
            break;
        if (cap > (1u << 24)) {
            fclose(fp);
            set_err(err, "%s: scene file larger than 16 MB", path);
            return -1;
        }
        char *bigger = realloc(r->text, cap *= 2);
        if (!bigger)
            free(r->text);
        r->text = bigger;
    }
    int bad = ferror(fp);
    fclose(fp);
    if (bad) {
        set_err(err, "%s: read error", path);
        return -1;
    }
    r->text[n] = '\0';
    if (memchr(r->text, '\0', n)) {
        set_err(err, "%s: not a text file (contains NUL bytes)", path);
        return -1;
    }
    int nl = 1;
    for (size_t i = 0; i < n; i++)
        nl += r->text[i] == '\n';
    r->lines = fluid_alloc((size_t)nl, sizeof *r->lines, "scene lines");
    r->section_of_line = fluid_alloc((size_t)nl, sizeof(int), "scene lines");
    r->entries = fluid_alloc(RAW_MAX_ENTRIES, sizeof *r->entries, "scene entries");
    if (!r->lines || !r->section_of_line || !r->entries) {
        set_err(err, "%s: out of memory", path);
        return -1;
    }
    char *p = r->text;
    for (;;) {
        r->lines[r->nlines++] = p;
        char *q = strchr(p, '\n');
        if (!q)
            break;
        *q = '\0';
        p = q + 1;
    }
    if (r->nlines > 0 && r->lines[r->nlines - 1][0] == '\0')
        r->nlines--;
    if (prescan(r))
        return -1;
    int rc = ini_parse_stream(reader, r, handler, r);
    if (r->failed)
        return -1;
    if (rc > 0) {
        set_err(err, "%s:%d: expected \"key = value\" or \"[section]\", got \"%s\"", path, rc,
                rc <= r->nlines ? trim(r->lines[rc - 1]) : "");
        return -1;
    }
    if (rc < 0) {
        set_err(err, "%s: parser error %d", path, rc);
        return -1;
    }
    return 0;
}

/* ---- the key table ----------------------------------------------------- */

enum key_type { T_NUM, T_INT, T_VEC, T_RGB, T_STR, T_ENUM, T_BOOL };

#define K_TOWER 1u
#define K_SPH 2u
#define K_ALL 3u

#define F_AUTO 1u     /* accepts "auto" (stored as NAN) */
#define F_LO_OPEN 2u  /* value > lo (else >= lo) */
#define F_HI_OPEN 4u  /* value < hi */
#define F_UNSET 8u    /* default "unset": NAN, not written; shape-specific */
#define F_GROUP 16u   /* one of an exclusive pair; written only when set */

struct key_def {
    const char *section;
    const char *key;
    int type;
    size_t offset;
    const char *def; /* NULL = required */
    double lo, hi;
    unsigned flags;
    unsigned kinds;
    const char *const *names; /* T_ENUM */
    const char *unit;
    const char *help;
};

static const char *const kind_names[] = {"tower", "sph", NULL};
static const char *const eos_names[] = {"gas", "tait", NULL};
static const char *const shape_names[] = {"plane", "sphere", "box", "cylinder", "tank", NULL};
static const char *const wall_names[] = {"+x", "-x", "+z", "-z", NULL};
static const char *const color_names[] = {"speed", "pressure", "density", "none", NULL};
static const char *const style_names[] = {"auto", "surface", "spheres", NULL};
static const char *const proj_names[] = {"auto", "perspective", "orthographic", NULL};
static const char *const boundary_names[] = {"particles", "implicit", NULL};
static const char *const vtk_format_names[] = {"ascii", "binary", NULL};
static const char *const solver_names[] = {"mueller", "dfsph", NULL};
static const char *const block_shape_names[] = {"box", "ball", NULL};
static const char *const visc_method_names[] = {"auto", "explicit", "implicit", NULL};
static const char *const acceleration_names[] = {"none", "chebyshev", NULL};
/* index = bit mask of the axes (x 1, y 2, z 4) */
static const char *const axes_names[] = {"none", "x", "y", "x y", "z", "x z", "y z", "x y z", NULL};
static const char *const verify_names[] = {"none", "hydrostatic", "still_water", "poiseuille",
                                           "taylor_green", "dam_break", "drop", "drop_oscillation",
                                           "standing_wave", "contact_angle", "gravity_current",
                                           NULL};

#define INF HUGE_VAL
#define S_(f) offsetof(struct scene_common, f)
#define TK(f) offsetof(struct scene_tank, f)
#define FL(f) offsetof(struct scene_fluid, f)
#define BL(f) offsetof(struct scene_block, f)
#define CO(f) offsetof(struct scene_collider, f)
#define BX(f) offsetof(struct scene_box, f)
#define RE(f) offsetof(struct scene_render, f)
#define CA(f) offsetof(struct scene_camera, f)
#define OU(f) offsetof(struct scene_output, f)
#define VE(f) offsetof(struct scene_verify, f)

static const struct key_def keys[] = {
    {"scene", "name", T_STR, S_(name), NULL, 0, 0, 0, K_ALL, NULL, "",
     "name of the output folder and the video ([A-Za-z0-9_.-])"},
    {"scene", "kind", T_ENUM, S_(kind), NULL, 0, 0, 0, K_ALL, kind_names, "",
     "tower (perfect fluid) or sph (particles)"},
    {"scene", "dim", T_INT, S_(dim), "3", 2, 3, 0, K_ALL, NULL, "", "2 or 3 dimensions"},
    {"scene", "duration", T_NUM, S_(duration), "auto", 0, 1e9, F_AUTO | F_LO_OPEN, K_ALL, NULL,
     "s", "simulated time; auto = until the tank is empty (tower)"},
    {"scene", "fps", T_NUM, S_(fps), "30", 0, 1000, F_LO_OPEN, K_ALL, NULL, "1/s",
     "video frames (and time-series rows) per second of video"},
    {"scene", "samples", T_INT, S_(samples), "0", 0, 10000000, 0, K_TOWER, NULL, "",
     "time-series rows; 0 = one per video frame"},
    {"scene", "gravity", T_VEC, S_(gravity), "0 -9.81 0", -1e4, 1e4, 0, K_ALL, NULL, "m/s^2",
     "gravity vector; g is its length"},

    {"tank", "side", T_NUM, TK(side), NULL, 0, 1e6, F_LO_OPEN, K_TOWER, NULL, "m",
     "side of the square tank; section S = side^2"},
    {"tank", "water_height", T_NUM, TK(water_height), NULL, 0, 1e6, F_LO_OPEN, K_TOWER, NULL, "m",
     "initial level H above the orifice"},
    {"tank", "orifice_diameter", T_NUM, TK(orifice_diameter), "unset", 0, 1e6,
     F_LO_OPEN | F_UNSET | F_GROUP, K_TOWER, NULL, "m", "orifice diameter (or orifice_area)"},
    {"tank", "orifice_area", T_NUM, TK(orifice_area), "unset", 0, 1e12,
     F_LO_OPEN | F_UNSET | F_GROUP, K_TOWER, NULL, "m^2", "orifice area s (or orifice_diameter)"},
    {"tank", "orifice_height", T_NUM, TK(orifice_height), NULL, 0, 1e6, 0, K_TOWER, NULL, "m",
     "height y0 of the orifice above the ground"},
    {"tank", "pressure", T_NUM, TK(pressure), "0", 0, 1e10, 0, K_TOWER, NULL, "Pa",
     "gauge pressure P on the free surface"},
    {"tank", "density", T_NUM, TK(density), "1000", 0, 1e6, F_LO_OPEN, K_TOWER, NULL, "kg/m^3",
     "density rho of the liquid"},
    {"tank", "discharge_coefficient", T_NUM, TK(discharge_coefficient), "1", 0, 1, F_LO_OPEN,
     K_TOWER, NULL, "", "Cd: Q = Cd s sqrt(2 (P/rho + g h))"},
    {"tank", "velocity_coefficient", T_NUM, TK(velocity_coefficient), "1", 0, 1, F_LO_OPEN,
     K_TOWER, NULL, "", "Cv: v = Cv sqrt(2 (P/rho + g h))"},
    {"tank", "ode_rtol", T_NUM, TK(rtol), "1e-13", 0, 0.1, F_LO_OPEN, K_TOWER, NULL, "",
     "relative tolerance of the GSL rk8pd drain integration"},
    {"tank", "ode_atol", T_NUM, TK(atol), "1e-15", 0, 1, F_LO_OPEN, K_TOWER, NULL, "m",
     "absolute tolerance of the drain integration"},
    {"tank", "open_at", T_NUM, TK(open_at), "0", 0, 1e9, 0, K_SPH, NULL, "s",
     "SPH tanks: the orifice is closed until this time (the column settles)"},
    {"tank", "jet_height", T_NUM, TK(jet_height), "auto", -1e6, 1e6, F_AUTO, K_SPH, NULL, "m",
     "SPH tanks: height where jet_x is measured; auto = halfway down from the orifice"},
    {"tank", "flow_window", T_NUM, TK(flow_window), "0.1", 0, 100, F_LO_OPEN, K_SPH, NULL, "s",
     "SPH tanks: the measured flow q is a centred difference over this window"},

    {"fluid", "particle_spacing", T_NUM, FL(particle_spacing), NULL, 0, 10, F_LO_OPEN, K_SPH,
     NULL, "m", "lattice spacing of the initial blocks"},
    {"fluid", "kernel_radius", T_NUM, FL(kernel_radius), "auto", 0, 100, F_AUTO | F_LO_OPEN,
     K_SPH, NULL, "m", "kernel support h; auto = 2 x particle_spacing"},
    {"fluid", "rest_density", T_NUM, FL(rest_density), "1000", 0, 1e6, F_LO_OPEN, K_SPH, NULL,
     "kg/m^3", "rest density rho0"},
    {"fluid", "eos", T_ENUM, FL(eos), "gas", 0, 0, 0, K_SPH, eos_names, "",
     "gas: p = k (rho - rho0); tait: p = B ((rho/rho0)^7 - 1)"},
    {"fluid", "gas_stiffness", T_NUM, FL(gas_stiffness), "2000", 0, 1e12, F_LO_OPEN, K_SPH, NULL,
     "m^2/s^2", "k of the gas equation of state (c = sqrt(k))"},
    {"fluid", "sound_speed", T_NUM, FL(sound_speed), "40", 0, 1e6, F_LO_OPEN, K_SPH, NULL, "m/s",
     "c of the Tait equation, B = rho0 c^2 / 7"},
    {"fluid", "clamp_negative_pressure", T_BOOL, FL(clamp_negative_pressure), "true", 0, 0, 0,
     K_SPH, NULL, "", "clamp p < 0 to 0: no tension where the kernel is cut off at a free surface"},
    {"fluid", "viscosity", T_NUM, FL(viscosity), "0.05", 0, 1e6, 0, K_SPH, NULL, "Pa s",
     "dynamic viscosity mu"},
    {"fluid", "viscosity_method", T_ENUM, FL(viscosity_method), "auto", 0, 0, 0, K_SPH,
     visc_method_names, "",
     "explicit (a force, dt <= h^2 rho0 / 8 mu) | implicit (Weiler et al. 2018, conjugate "
     "gradients) | auto (implicit where the explicit step would be the smaller)"},
    {"fluid", "surface_tension", T_NUM, FL(surface_tension), "0", 0, 1e3, 0, K_SPH, NULL, "N/m",
     "sigma (water 0.0728): a continuum surface force sigma kappa n, Laplace jump sigma / R "
     "(2D), 2 sigma / R (3D)"},
    {"fluid", "artificial_viscosity", T_NUM, FL(artificial_viscosity), "0.1", 0, 10, 0, K_SPH, NULL,
     "", "Monaghan alpha (a numerical device, 0 = off; dfsph's dt = auto keeps its explicit "
         "step stable)"},
    {"fluid", "solver", T_ENUM, FL(solver), "mueller", 0, 0, 0, K_SPH, solver_names, "",
     "mueller (weakly compressible, Mueller et al. 2003) or dfsph (divergence-free SPH, "
     "incompressible, Bender and Koschier 2017)"},
    {"fluid", "max_density_error", T_NUM, FL(max_density_error), "1e-3", 0, 0.5, F_LO_OPEN, K_SPH,
     NULL, "",
     "dfsph: mean compression the fluid is held within, summed at the moved positions "
     "(fraction of rho0)"},
    {"fluid", "solve_acceleration", T_ENUM, FL(solve_acceleration), "none", 0, 0, 0, K_SPH,
     acceleration_names, "",
     "dfsph: none (the density solve's plain Jacobi sweeps) | chebyshev (Wang 2015: about "
     "half the sweeps, but a smoother pressure error at the same max_density_error: pair it "
     "with max_density_error = 2.5e-4)"},
    {"fluid", "max_divergence_error", T_NUM, FL(max_divergence_error), "1e-3", 0, 0.5, F_LO_OPEN,
     K_SPH, NULL, "", "dfsph: mean drho/dt dt / rho0 the divergence solve stops at"},
    {"fluid", "max_iterations", T_INT, FL(max_iterations), "300", 1, 100000, 0, K_SPH, NULL, "",
     "dfsph: iterations per solve; 5 unconverged steps in a row stop the run"},
    {"fluid", "free_surface", T_BOOL, FL(free_surface), "true", 0, 0, 0, K_SPH, NULL, "",
     "dfsph: false when the liquid fills its closed or periodic domain (no free surface): the "
     "pressure may then pull as well as push (a two-sided solve by conjugate gradients)"},
    {"fluid", "boundary", T_ENUM, FL(boundary), "particles", 0, 0, 0, K_SPH, boundary_names, "",
     "walls: particles (Akinci boundary particles on every collider) | implicit (the seed's "
     "rho0 F(phi) correction)"},
    {"fluid", "background_pressure", T_NUM, FL(background_pressure), "0", 0, 1e12, 0, K_SPH, NULL,
     "Pa", "added to the equation of state (enclosed and periodic flows only)"},
    {"fluid", "xsph", T_NUM, FL(xsph), "0", 0, 1, 0, K_SPH, NULL, "",
     "XSPH velocity smoothing epsilon (0 = off)"},
    {"fluid", "dt", T_NUM, FL(dt), "auto", 0, 10, F_AUTO | F_LO_OPEN, K_SPH, NULL, "s",
     "time step; auto = from the CFL, force and viscous limits"},
    {"fluid", "cfl", T_NUM, FL(cfl), "0.4", 0, 1, F_LO_OPEN, K_SPH, NULL, "",
     "lambda in dt <= lambda h / (c + v_max) (dfsph: lambda spacing / v_max, at most 0.08 "
     "sqrt(spacing / g), times sqrt(50 spacing / depth) for a fluid deeper than 50 spacings, "
     "and 5 ms)"},
    {"fluid", "max_speed", T_NUM, FL(max_speed), "auto", 0, 1e6, F_AUTO | F_LO_OPEN, K_SPH, NULL,
     "m/s", "speed that counts as unstable; auto = c + 2 sqrt(2 g L) + 2 |v0|"},

    {"block", "shape", T_ENUM, BL(shape), "box", 0, 0, 0, K_SPH, block_shape_names, "",
     "box (min, max) or ball (center, radius: a disc in 2D)"},
    {"block", "min", T_VEC, BL(min), "unset", -1e6, 1e6, F_UNSET, K_SPH, NULL, "m",
     "box: lower corner"},
    {"block", "max", T_VEC, BL(max), "unset", -1e6, 1e6, F_UNSET, K_SPH, NULL, "m",
     "box: upper corner"},
    {"block", "center", T_VEC, BL(center), "unset", -1e6, 1e6, F_UNSET, K_SPH, NULL, "m",
     "ball: centre"},
    {"block", "radius", T_NUM, BL(radius), "unset", 0, 1e6, F_UNSET | F_LO_OPEN, K_SPH, NULL, "m",
     "ball: radius"},
    {"block", "viscosity", T_NUM, BL(viscosity), "auto", 0, 1e6, F_AUTO, K_SPH, NULL, "Pa s",
     "this block's liquid's dynamic viscosity; auto = fluid.viscosity (pairs of two liquids use "
     "the mean)"},
    {"block", "velocity", T_VEC, BL(velocity), "0 0 0", -1e4, 1e4, 0, K_SPH, NULL, "m/s",
     "initial velocity"},
    {"block", "taylor_green", T_NUM, BL(taylor_green), "0", 0, 1e4, 0, K_SPH, NULL, "m/s",
     "adds the Taylor-Green vortex u = -U cos(kx) sin(ky), v = U sin(kx) cos(ky) of this "
     "amplitude U, one period over the block"},
    {"block", "strain_rate", T_NUM, BL(strain_rate), "0", -1e4, 1e4, 0, K_SPH, NULL, "1/s",
     "adds the straining flow u = S (x, -y) in 2D, S (x, -y/2, -z/2) in 3D about the block's "
     "centre: a drop's n = 2 mode (S/omega is its amplitude)"},

    {"collider", "shape", T_ENUM, CO(shape), NULL, 0, 0, 0, K_SPH, shape_names, "",
     "plane | sphere | box | cylinder | tank"},
    {"collider", "inside", T_BOOL, CO(inside), "false", 0, 0, 0, K_SPH, NULL, "",
     "true: a container (fluid inside); false: a solid (tank: always a container)"},
    {"collider", "min", T_VEC, CO(min), "unset", -1e6, 1e6, F_UNSET, K_SPH, NULL, "m",
     "box, tank: lower corner"},
    {"collider", "max", T_VEC, CO(max), "unset", -1e6, 1e6, F_UNSET, K_SPH, NULL, "m",
     "box, tank: upper corner"},
    {"collider", "center", T_VEC, CO(center), "unset", -1e6, 1e6, F_UNSET, K_SPH, NULL, "m",
     "sphere: centre; cylinder: centre of its base (axis along y)"},
    {"collider", "radius", T_NUM, CO(radius), "unset", 0, 1e6, F_UNSET | F_LO_OPEN, K_SPH, NULL,
     "m", "sphere, cylinder: radius"},
    {"collider", "height", T_NUM, CO(height), "unset", 0, 1e6, F_UNSET | F_LO_OPEN, K_SPH, NULL,
     "m", "cylinder: height"},
    {"collider", "point", T_VEC, CO(point), "unset", -1e6, 1e6, F_UNSET, K_SPH, NULL, "m",
     "plane: a point of the plane"},
    {"collider", "normal", T_VEC, CO(normal), "unset", -1e6, 1e6, F_UNSET, K_SPH, NULL, "",
     "plane: normal pointing to the fluid side"},
    {"collider", "restitution", T_NUM, CO(restitution), "0", 0, 1, 0, K_SPH, NULL, "",
     "e: normal speed after a contact is -e times before"},
    {"collider", "friction", T_NUM, CO(friction), "0", 0, 1, 0, K_SPH, NULL, "",
     "fraction of the tangential speed removed at a contact"},
    {"collider", "adhesion", T_NUM, CO(adhesion), "0", 0, 1, 0, K_SPH, NULL, "",
     "with surface_tension: 0 the wall is like empty space (non-wetting), 1 like liquid "
     "(wetting)"},
    {"collider", "orifice_diameter", T_NUM, CO(orifice_diameter), "unset", 0, 1e6,
     F_UNSET | F_LO_OPEN, K_SPH, NULL, "m", "tank: orifice diameter (2D: slot height)"},
    {"collider", "orifice_height", T_NUM, CO(orifice_height), "unset", 0, 1e6, F_UNSET, K_SPH,
     NULL, "m", "tank: height of the orifice centre above the tank floor"},
    {"collider", "orifice_wall", T_ENUM, CO(orifice_wall), "+x", 0, 0, 0, K_SPH, wall_names, "",
     "tank: wall of the orifice (+x | -x | +z | -z)"},
    {"collider", "wall_thickness", T_NUM, CO(wall_thickness), "auto", 0, 1e6,
     F_AUTO | F_LO_OPEN, K_SPH, NULL, "m", "tank: wall thickness; auto = 2 x particle_spacing"},

    {"sink", "min", T_VEC, BX(min), NULL, -1e6, 1e6, 0, K_SPH, NULL, "m", "lower corner"},
    {"sink", "max", T_VEC, BX(max), NULL, -1e6, 1e6, 0, K_SPH, NULL, "m", "upper corner"},
    {"probe", "min", T_VEC, BX(min), NULL, -1e6, 1e6, 0, K_SPH, NULL, "m",
     "lower corner of the column where the level is measured"},
    {"probe", "max", T_VEC, BX(max), NULL, -1e6, 1e6, 0, K_SPH, NULL, "m", "upper corner"},
    {"domain", "min", T_VEC, BX(min), NULL, -1e6, 1e6, 0, K_SPH, NULL, "m",
     "lower corner of the simulated region (default: the colliders' bounds)"},
    {"domain", "max", T_VEC, BX(max), NULL, -1e6, 1e6, 0, K_SPH, NULL, "m", "upper corner"},
    {"domain", "periodic", T_ENUM, BX(periodic), "none", 0, 0, 0, K_SPH, axes_names, "",
     "axes along which the domain wraps: none | x | y | z | x y | x z | y z | x y z"},

    {"render", "width", T_INT, RE(width), "1280", 16, 7680, 0, K_ALL, NULL, "px", "frame width"},
    {"render", "height", T_INT, RE(height), "720", 16, 4320, 0, K_ALL, NULL, "px",
     "frame height"},
    {"render", "background", T_RGB, RE(background), "0.93 0.95 0.97", 0, 1, 0, K_ALL, NULL, "",
     "background colour, RGB in 0..1"},
    {"render", "msaa", T_INT, RE(msaa), "4", 1, 16, 0, K_ALL, NULL, "", "samples per pixel"},
    {"render", "video_seconds", T_NUM, RE(video_seconds), "20", 0, 3600, F_LO_OPEN, K_TOWER, NULL,
     "s", "length of the tower film (time lapse)"},
    {"render", "style", T_ENUM, RE(style), "auto", 0, 0, 0, K_SPH, style_names, "",
     "water as a surface (3D: screen-space fluid; 2D: a filled liquid region), spheres, or "
     "auto (surface)"},
    {"render", "color_by", T_ENUM, RE(color_by), "speed", 0, 0, 0, K_SPH, color_names, "",
     "particle colour: speed | pressure | density | none"},
    {"render", "color_min", T_NUM, RE(color_min), "auto", -1e12, 1e12, F_AUTO, K_SPH, NULL, "",
     "value at the start of the colour map"},
    {"render", "color_max", T_NUM, RE(color_max), "auto", -1e12, 1e12, F_AUTO, K_SPH, NULL, "",
     "value at the end of the colour map"},
    {"render", "hud", T_BOOL, RE(hud), "true", 0, 0, 0, K_ALL, NULL, "", "draw the read-out"},

    {"camera", "projection", T_ENUM, CA(projection), "auto", 0, 0, 0, K_ALL, proj_names, "",
     "auto (2D orthographic, 3D perspective) | perspective | orthographic"},
    {"camera", "position", T_VEC, CA(position), "auto", -1e6, 1e6, F_AUTO, K_ALL, NULL, "m",
     "eye position; auto = frame the scene"},
    {"camera", "look_at", T_VEC, CA(look_at), "auto", -1e6, 1e6, F_AUTO, K_ALL, NULL, "m",
     "point looked at; auto = centre of the scene"},
    {"camera", "up", T_VEC, CA(up), "0 1 0", -1, 1, 0, K_ALL, NULL, "", "up direction"},
    {"camera", "fov", T_NUM, CA(fov), "35", 1, 170, 0, K_ALL, NULL, "deg",
     "vertical field of view"},

    {"verify", "case", T_ENUM, VE(kind), "none", 0, 0, 0, K_SPH, verify_names, "",
     "the analytic answer `fluid verify` compares the run with"},
    {"output", "checkpoint", T_NUM, OU(checkpoint), "60", 0, 1e9, 0, K_SPH, NULL, "s",
     "wall seconds between checkpoints (fluid resume DIR); 0 = none"},
    {"output", "vtk", T_BOOL, OU(vtk), "false", 0, 0, 0, K_SPH, NULL, "",
     "write vtk/particles_NNNNN.vtu and particles.pvd"},
    {"output", "vtk_format", T_ENUM, OU(vtk_format), "ascii", 0, 0, 0, K_SPH, vtk_format_names,
     "", "ascii (text) or binary (zlib-compressed appended data, about 4x smaller)"},
};
#define NKEYS (sizeof keys / sizeof keys[0])

static const struct key_def *find_key(const char *section, const char *key)
{
    for (size_t i = 0; i < NKEYS; i++)
        if (strcmp(keys[i].section, section) == 0 && strcmp(keys[i].key, key) == 0)
            return &keys[i];
    return NULL;
}

/* Base address of section instance `ordinal` of `name` in sc. */
static char *section_base(struct scene *sc, const char *name, int ordinal)
{
    if (!strcmp(name, "scene")) return (char *)&sc->scene;
    if (!strcmp(name, "tank")) return (char *)&sc->tank;
    if (!strcmp(name, "fluid")) return (char *)&sc->fluid;
    if (!strcmp(name, "render")) return (char *)&sc->render;
    if (!strcmp(name, "camera")) return (char *)&sc->camera;
    if (!strcmp(name, "output")) return (char *)&sc->output;
    if (!strcmp(name, "verify")) return (char *)&sc->verify;
    if (!strcmp(name, "probe")) return (char *)&sc->probe;
    if (!strcmp(name, "domain")) return (char *)&sc->domain;
    if (!strcmp(name, "block")) return (char *)&sc->blocks[ordinal];
    if (!strcmp(name, "collider")) return (char *)&sc->colliders[ordinal];
    if (!strcmp(name, "sink")) return (char *)&sc->sinks[ordinal];
    return NULL;
}

static const char *const *bool_names(void)
{
    static const char *const b[] = {"false", "true", NULL};
    return b;
}

/* What a key expects; `broke`: the wide bounds that the listing leaves out
 * (a length's 1e6 m) which a value broke, 1 the lower, 2 the upper. */
static void describe_expected(const struct key_def *k, int dim, char *buf, size_t cap, int broke)
{
    char range[128] = "";
    if (k->type == T_NUM || k->type == T_INT || k->type == T_VEC) {
        int has_lo = k->lo > -1e5 || k->type == T_INT || (broke & 1);
        int has_hi = ((k->type == T_INT) ? (k->hi < 1e6) : (k->hi < 1e5)) || (broke & 2);
        if (k->type == T_VEC)
            has_lo = has_hi = 0;
        if (has_lo && has_hi)
            snprintf(range, sizeof range, " %s %g and %s %g", (k->flags & F_LO_OPEN) ? ">" : ">=",
                     k->lo, (k->flags & F_HI_OPEN) ? "<" : "<=", k->hi);
        else if (has_lo)
            snprintf(range, sizeof range, " %s %g", (k->flags & F_LO_OPEN) ? ">" : ">=", k->lo);
    }
    const char *unit = k->unit[0] ? k->unit : NULL;
    switch (k->type) {
    case T_NUM:
        snprintf(buf, cap, "a number%s%s%s%s%s", range, unit ? " (" : "", unit ? unit : "",
                 unit ? ")" : "", (k->flags & F_AUTO) ? " or auto" : "");
        break;
    case T_INT:
        snprintf(buf, cap, "an integer%s", range);
        break;
    case T_VEC:
        /* each component is bounded too (parse_value): say so, or a value
         * out of range reads as a miscount */
        snprintf(buf, cap, "%d numbers (dim = %d)%s%s, each >= %g and <= %g%s", dim, dim,
                 unit ? " in " : "", unit ? unit : "", k->lo, k->hi,
                 (k->flags & F_AUTO) ? ", or auto" : "");
        break;
    case T_RGB:
        snprintf(buf, cap, "3 numbers in 0..1 (red green blue)");
        break;
    case T_STR:
        snprintf(buf, cap, "a name of letters, digits, '_', '-' or '.'");
        break;
    case T_BOOL:
        snprintf(buf, cap, "true or false");
        break;
    case T_ENUM: {
        size_t n = 0;
        buf[0] = '\0';
        n += (size_t)snprintf(buf, cap, "one of ");
        for (int i = 0; k->names[i] && n < cap; i++)
            n += (size_t)snprintf(buf + n, cap - n, "%s%s", i ? " | " : "", k->names[i]);
        break;
    }
    }
}

/* A decimal number: strtod also reads hexadecimal ("0x10" = 16), which no
 * scene means. */
static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end || errno == ERANGE || !isfinite(v) || strpbrk(s, "xX"))
        return -1;
    *out = v;
    return 0;
}

static int in_range(const struct key_def *k, double v)
{
    if ((k->flags & F_LO_OPEN) ? !(v > k->lo) : !(v >= k->lo))
        return 0;
    if ((k->flags & F_HI_OPEN) ? !(v < k->hi) : !(v <= k->hi))
        return 0;
    return 1;
}

static int lower_eq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

/* Convert one value; 0 on success.  kind is needed for the gravity rule. */
static int convert_any(const struct key_def *k, const char *text, char *base, int dim, int kind,
                       int is_default);

static int convert(const struct key_def *k, const char *text, char *base, int dim, int kind)
{
    return convert_any(k, text, base, dim, kind, 0);
}

/* Defaults are written for 3D ("0 -9.81 0"); in 2D their first two
 * components are taken. */
static int convert_default(const struct key_def *k, char *base, int dim, int kind)
{
    return convert_any(k, k->def, base, dim, kind, 1);
}

static int convert_any(const struct key_def *k, const char *text, char *base, int dim, int kind,
                       int is_default)
{
    void *field = base + k->offset;
    if ((k->flags & (F_AUTO | F_UNSET)) && (lower_eq(text, "auto") || lower_eq(text, "unset")) &&
        (lower_eq(text, "auto") ? (k->flags & F_AUTO) != 0 : (k->flags & F_UNSET) != 0)) {
        double *d = field;
        int n = (k->type == T_VEC) ? 3 : 1;
        for (int i = 0; i < n; i++)
            d[i] = NAN;
        return 0;
    }
    switch (k->type) {
    case T_NUM: {
        double v;
        if (parse_double(text, &v) || !in_range(k, v))
            return -1;
        *(double *)field = v;
        return 0;
    }
    case T_INT: {
        char *end;
        errno = 0;
        long v = strtol(text, &end, 10);
        if (end == text || *end || errno || v < (long)k->lo || v > (long)k->hi)
            return -1;
        *(int *)field = (int)v;
        return 0;
    }
    case T_VEC:
    case T_RGB: {
        double v[4] = {0, 0, 0, 0};
        int n = 0;
        char buf[RAW_VALUE_MAX];
        snprintf(buf, sizeof buf, "%s", text);
        for (char *tok = strtok(buf, " \t,"); tok; tok = strtok(NULL, " \t,")) {
            if (n >= 4 || parse_double(tok, &v[n]))
                return -1;
            if (v[n] < k->lo || v[n] > k->hi)
                return -1;
            n++;
        }
        int want = (k->type == T_RGB) ? 3 : dim;
        /* The tower is drawn in 3D but its gravity may be written as x y. */
        int ok = n == want || (k->type == T_VEC && kind == SCENE_TOWER && (n == 2 || n == 3)) ||
                 (is_default && n >= want);
        if (is_default && n > want)
            n = want;
        if (!ok)
            return -1;
        double *d = field;
        for (int i = 0; i < 3; i++)
            d[i] = i < n ? v[i] : 0.0;
        return 0;
    }
    case T_STR: {
        size_t n = strlen(text);
        if (n == 0 || n >= SCENE_NAME_MAX || strstr(text, ".."))
            return -1;
        for (size_t i = 0; i < n; i++)
            if (!isalnum((unsigned char)text[i]) && !strchr("_-.", text[i]))
                return -1;
        memcpy(field, text, n + 1);
        return 0;
    }
    case T_BOOL: {
        static const char *const t[] = {"true", "yes", "on", "1"};
        static const char *const f[] = {"false", "no", "off", "0"};
        for (int i = 0; i < 4; i++) {
            if (lower_eq(text, t[i])) { *(int *)field = 1; return 0; }
            if (lower_eq(text, f[i])) { *(int *)field = 0; return 0; }
        }
        return -1;
    }
    case T_ENUM:
        for (int i = 0; k->names[i]; i++)
            if (strcmp(text, k->names[i]) == 0) {
                *(int *)field = i;
                return 0;
            }
        return -1;
    }
    return -1;
}

/* ---- overrides ----------------------------------------------------------- */

static int apply_set(struct raw *r, const char *assign, struct scene_error *err)
{
    char buf[RAW_VALUE_MAX + 128];
    if (snprintf(buf, sizeof buf, "%s", assign) >= (int)sizeof buf) {
        set_err(err, "%s: --set %.40s...: too long", r->path, assign);
        return -1;
    }
    char *eq = strchr(buf, '=');
    char *dot = strchr(buf, '.');
    if (!eq || !dot || dot > eq) {
        set_err(err, "--set %s: expected SECTION.KEY=VALUE", assign);
        return -1;
    }
    *eq = '\0';
    *dot = '\0';
    char *section = trim(buf), *key = trim(dot + 1), *value = trim(eq + 1);
    int only = -1; /* 0-based instance, from "collider#2" */
    char *hash = strchr(section, '#');
    if (hash) {
        *hash = '\0';
        char *end;
        errno = 0;
        long n = strtol(hash + 1, &end, 10);
        /* Range-checked before the conversion to int: collider#4294967297
         * must not wrap round to collider 1. */
        if (end == hash + 1 || *end || errno == ERANGE || n < 1 || n > 1000000) {
            set_err(err, "--set %s: expected SECTION#N.KEY=VALUE with 1 <= N <= 1000000",
                    assign);
            return -1;
        }
        only = (int)n - 1;
    }
    int k = section_kind(section);
    if (k < 0) {
        set_err(err, "--set %s: [%s]: unknown section", assign, section);
        return -1;
    }
    const struct key_def *def = find_key(section, key);
    if (!def) {
        set_err(err, "--set %s: %s.%s: unknown key", assign, section, key);
        return -1;
    }
    int n = count_sections(r, section);
    if (n == 0) {
        if (section_names[k].repeated) {
            set_err(err, "--set %s: the scene has no [%s] section to change", assign, section);
            return -1;
        }
        if (add_section(r, section, 0) < 0)
            return -1;
        n = 1;
    }
    if (only >= n) {
        set_err(err, "--set %s: the scene has only %d [%s] section(s)", assign, n, section);
        return -1;
    }
    for (int ord = 0; ord < n; ord++) {
        if (only >= 0 && ord != only)
            continue;
        int sec = find_section(r, section, ord);
        /* The two spellings of the orifice replace each other. */
        if (def->flags & F_GROUP)
            for (int i = 0; i < r->nentries; i++) {
                const struct key_def *o = find_key(section, r->entries[i].key);
                if (r->entries[i].section == sec && o && o != def && (o->flags & F_GROUP))
                    r->entries[i].section = -1;
            }
        struct raw_entry *e = find_entry(r, sec, key);
        if (!e) {
            if (r->nentries >= RAW_MAX_ENTRIES) {
                set_err(err, "--set %s: too many keys", assign);
                return -1;
            }
            e = &r->entries[r->nentries++];
            memset(e, 0, sizeof *e);
            e->section = sec;
            snprintf(e->key, sizeof e->key, "%s", key);
        }
        snprintf(e->value, sizeof e->value, "%s", value);
        e->line = 0;
        snprintf(e->origin, sizeof e->origin, "--set %.150s", assign);
    }
    return 0;
}

/* ---- conversion of the whole scene ---------------------------------------- */

static int fill_section(struct raw *r, struct scene *sc, int sec, int kind, int dim,
                        struct scene_error *err)
{
    const char *name = r->sections[sec].name;
    char *base = section_base(sc, name, r->sections[sec].ordinal);
    unsigned kmask = kind == SCENE_TOWER ? K_TOWER : K_SPH;
    char loc[700], expected[256];
    /* Unknown keys first: a typo should be reported as a typo. */
    for (int i = 0; i < r->nentries; i++) {
        struct raw_entry *e = &r->entries[i];
        if (e->section != sec)
            continue;
        const struct key_def *k = find_key(name, e->key);
        if (!k) {
            char list[512] = "";
            size_t n = 0;
            for (size_t j = 0; j < NKEYS; j++)
                if (!strcmp(keys[j].section, name) && (keys[j].kinds & kmask) &&
                    n < sizeof list - 40)
                    n += (size_t)snprintf(list + n, sizeof list - n, "%s%s", n ? ", " : "",
                                          keys[j].key);
            set_err(err, "%s: %s.%s: unknown key (keys of [%s]: %s)",
                    where(r, e, loc, sizeof loc), name, e->key, name, list);
            return -1;
        }
        if (!(k->kinds & kmask)) {
            set_err(err, "%s: %s.%s: not used by kind = %s", where(r, e, loc, sizeof loc), name,
                    e->key, scene_kind_name(kind));
            return -1;
        }
    }
    const struct key_def *group_seen = NULL;
    const struct raw_entry *group_entry = NULL;
    for (size_t j = 0; j < NKEYS; j++) {
        const struct key_def *k = &keys[j];
        if (strcmp(k->section, name) || !(k->kinds & kmask))
            continue;
        struct raw_entry *e = find_entry(r, sec, k->key);
        if (!e) {
            if (!k->def) {
                const struct raw_section *s = &r->sections[sec];
                if (s->line > 0)
                    set_err(err, "%s:%d: %s.%s: missing (required%s%s)", r->path, s->line, name,
                            k->key, k->unit[0] ? ", in " : "", k->unit);
                else
                    set_err(err, "%s: %s.%s: missing (required%s%s)", r->path, name, k->key,
                            k->unit[0] ? ", in " : "", k->unit);
                return -1;
            }
            if (convert_default(k, base, dim, kind) != 0) {
                set_err(err, "internal: bad default for %s.%s", name, k->key);
                return -1;
            }
            continue;
        }
        e->used = 1;
        if (k->flags & F_GROUP) {
            if (group_seen) {
                set_err(err, "%s: %s.%s: give either %s or %s, not both (%s is on %s)",
                        where(r, e, loc, sizeof loc), name, k->key, group_seen->key, k->key,
                        group_seen->key,
                        group_entry->line ? "an earlier line" : "the command line");
                return -1;
            }
            group_seen = k;
            group_entry = e;
        }
        if (convert(k, e->value, base, dim, kind) != 0) {
            double v;
            int num = (k->type == T_NUM || k->type == T_INT) && parse_double(e->value, &v) == 0;
            describe_expected(k, dim, expected, sizeof expected,
                              num ? (v < k->lo) | (v > k->hi) << 1 : 0);
            set_err(err, "%s: %s.%s: expected %s, got \"%s\"", where(r, e, loc, sizeof loc), name,
                    k->key, expected, e->value);
            return -1;
        }
    }
    return 0;
}

const char *scene_kind_name(int kind)
{
    return kind == SCENE_TOWER ? "tower" : "sph";
}

static double vlen(const double *v)
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* "file:line" of a key (its own line, its --set, or its section's line). */
static const char *key_where(struct raw *r, const char *section, int ordinal, const char *key,
                             char *buf, size_t cap)
{
    int sec = find_section(r, section, ordinal);
    struct raw_entry *e = sec >= 0 ? find_entry(r, sec, key) : NULL;
    if (e)
        return where(r, e, buf, cap);
    if (sec >= 0 && r->sections[sec].line > 0)
        snprintf(buf, cap, "%s:%d", r->path, r->sections[sec].line);
    else
        snprintf(buf, cap, "%s", r->path);
    return buf;
}

/* Whether two blocks share a volume (boxes: their intervals overlap on every
 * axis of the scene; a ball: the box point nearest its centre, or the other
 * centre, lies within its radius). */
static int blocks_overlap(const struct scene_block *a, const struct scene_block *b, int dim)
{
    if (a->shape == BLOCK_BALL && b->shape == BLOCK_BALL) {
        double d2 = 0;
        for (int d = 0; d < dim; d++)
            d2 += (a->center[d] - b->center[d]) * (a->center[d] - b->center[d]);
        return d2 < (a->radius + b->radius) * (a->radius + b->radius);
    }
    if (a->shape == BLOCK_BALL || b->shape == BLOCK_BALL) {
        const struct scene_block *ball = a->shape == BLOCK_BALL ? a : b;
        const struct scene_block *box = ball == a ? b : a;
        double d2 = 0;
        for (int d = 0; d < dim; d++) {
            double c = ball->center[d], q = c < box->min[d] ? box->min[d]
                                          : c > box->max[d] ? box->max[d]
                                                            : c;
            d2 += (c - q) * (c - q);
        }
        return d2 < ball->radius * ball->radius;
    }
    for (int d = 0; d < dim; d++)
        if (!(a->min[d] < b->max[d] && b->min[d] < a->max[d]))
            return 0;
    return 1;
}

/* Cross-field validation (after every key converted). */
static int validate(struct raw *r, struct scene *sc, struct scene_error *err)
{
    char at[700];
    const char *f = r->path;
    int dim = sc->scene.dim;
    if (vlen(sc->scene.gravity) == 0 && sc->scene.kind == SCENE_TOWER) {
        set_err(err, "%s: scene.gravity: expected a non-zero vector for a tower, got 0",
                key_where(r, "scene", 0, "gravity", at, sizeof at));
        return -1;
    }
    if (sc->scene.kind == SCENE_TOWER) {
        struct scene_tank *t = &sc->tank;
        double S = t->side * t->side;
        if (isnan(t->orifice_diameter) && isnan(t->orifice_area)) {
            set_err(err, "%s: tank.orifice_diameter: missing (give orifice_diameter in m or "
                         "orifice_area in m^2)",
                    key_where(r, "tank", 0, "orifice_diameter", at, sizeof at));
            return -1;
        }
        if (!isnan(t->orifice_diameter)) {
            if (t->orifice_diameter >= t->side) {
                set_err(err, "%s: tank.orifice_diameter: expected less than the tank side %g m, "
                             "got %g",
                        key_where(r, "tank", 0, "orifice_diameter", at, sizeof at), t->side,
                        t->orifice_diameter);
                return -1;
            }
            t->orifice_area = M_PI * 0.25 * t->orifice_diameter * t->orifice_diameter;
        } else if (t->orifice_area >= S) {
            set_err(err, "%s: tank.orifice_area: expected less than the tank floor %g m^2, got %g",
                    key_where(r, "tank", 0, "orifice_area", at, sizeof at), S, t->orifice_area);
            return -1;
        }
        return 0; /* duration NAN = auto: until empty */
    }
    /* SPH */
    if (isnan(sc->scene.duration)) {
        set_err(err, "%s: scene.duration: expected a number of seconds (auto is only for kind = "
                     "tower)",
                key_where(r, "scene", 0, "duration", at, sizeof at));
        return -1;
    }
    /* One frame and one time-series row per 1/fps: the count must fit the
     * int frame counters (duration = 1e9 at 30 fps would not). */
    double frames = floor(sc->scene.duration * sc->scene.fps + 1e-9) + 1;
    if (!(frames <= SCENE_MAX_FRAMES)) {
        set_err(err, "%s: scene.duration: duration x fps = %.3g frames and time-series rows, at "
                     "most %g: shorten scene.duration or lower scene.fps",
                key_where(r, "scene", 0, "duration", at, sizeof at), frames,
                (double)SCENE_MAX_FRAMES);
        return -1;
    }
    struct scene_fluid *fl = &sc->fluid;
    if (isnan(fl->kernel_radius))
        fl->kernel_radius = 2.0 * fl->particle_spacing;
    if (fl->kernel_radius < fl->particle_spacing || fl->kernel_radius > 6 * fl->particle_spacing) {
        set_err(err, "%s: fluid.kernel_radius: expected between particle_spacing and 6 x "
                     "particle_spacing (%g..%g m), got %g",
                key_where(r, "fluid", 0, "kernel_radius", at, sizeof at), fl->particle_spacing,
                6 * fl->particle_spacing, fl->kernel_radius);
        return -1;
    }
    if (fl->solver == SPH_DFSPH && fl->boundary != SPH_BOUNDARY_PARTICLES) {
        set_err(err, "%s: fluid.boundary: expected particles with solver = dfsph (the pressure "
                     "solve needs the walls as particles), got implicit",
                key_where(r, "fluid", 0, "boundary", at, sizeof at));
        return -1;
    }
    if (sc->nblocks == 0) {
        set_err(err, "%s: [block]: missing (an SPH scene needs at least one block of fluid)", f);
        return -1;
    }
    for (int i = 0; i < sc->nblocks; i++) {
        struct scene_block *b = &sc->blocks[i];
        const char *need = NULL;
        if (b->shape == BLOCK_BALL) {
            if (isnan(b->center[0])) need = "center";
            else if (isnan(b->radius)) need = "radius";
        } else if (isnan(b->min[0])) need = "min";
        else if (isnan(b->max[0])) need = "max";
        if (need) {
            set_err(err, "%s:%d: block.%s: missing (required for shape = %s)", f, b->line, need,
                    block_shape_names[b->shape]);
            return -1;
        }
        if (b->shape == BLOCK_BALL) /* its bounding box, for everything that needs one */
            for (int d = 0; d < 3; d++) {
                b->min[d] = d < dim ? b->center[d] - b->radius : 0;
                b->max[d] = d < dim ? b->center[d] + b->radius : 0;
            }
        for (int d = 0; d < dim; d++)
            if (!(b->max[d] > b->min[d])) {
                set_err(err, "%s:%d: block.max: expected each component above block.min", f,
                        b->line);
                return -1;
            }
    }
    for (int i = 0; i < sc->ncolliders; i++) {
        struct scene_collider *c = &sc->colliders[i];
        const char *need = NULL;
        switch (c->shape) {
        case SHAPE_PLANE:
            if (isnan(c->point[0])) need = "point";
            else if (isnan(c->normal[0])) need = "normal";
            else if (vlen(c->normal) == 0) {
                set_err(err, "%s:%d: collider.normal: expected a non-zero vector", f, c->line);
                return -1;
            }
            break;
        case SHAPE_SPHERE:
            if (isnan(c->center[0])) need = "center";
            else if (isnan(c->radius)) need = "radius";
            break;
        case SHAPE_CYLINDER:
            if (isnan(c->center[0])) need = "center";
            else if (isnan(c->radius)) need = "radius";
            else if (isnan(c->height)) need = "height";
            break;
        case SHAPE_TANK:
            if (isnan(c->orifice_diameter)) need = "orifice_diameter";
            else if (isnan(c->orifice_height)) need = "orifice_height";
            /* fall through */
        case SHAPE_BOX:
            if (!need && isnan(c->min[0])) need = "min";
            else if (!need && isnan(c->max[0])) need = "max";
            break;
        }
        if (need) {
            set_err(err, "%s:%d: collider.%s: missing (required for shape = %s)", f, c->line, need,
                    shape_names[c->shape]);
            return -1;
        }
        if (c->shape == SHAPE_BOX || c->shape == SHAPE_TANK)
            for (int d = 0; d < dim; d++)
                if (!(c->max[d] > c->min[d])) {
                    set_err(err, "%s:%d: collider.max: expected each component above "
                                 "collider.min",
                            f, c->line);
                    return -1;
                }
        if (c->shape == SHAPE_TANK) {
            c->inside = 1;
            if (isnan(c->wall_thickness))
                c->wall_thickness = 2.0 * fl->particle_spacing;
            if (dim == 2 && c->orifice_wall > WALL_NX) {
                set_err(err, "%s:%d: collider.orifice_wall: expected +x or -x in 2D", f, c->line);
                return -1;
            }
            double top = c->max[1] - c->min[1];
            if (c->orifice_height + 0.5 * c->orifice_diameter > top) {
                set_err(err, "%s:%d: collider.orifice_height: expected the orifice inside the "
                             "wall (below %g m), got %g",
                        f, c->line, top - 0.5 * c->orifice_diameter, c->orifice_height);
                return -1;
            }
            if (c->orifice_height < 0.5 * c->orifice_diameter) {
                set_err(err, "%s:%d: collider.orifice_height: expected the orifice above the "
                             "floor (its centre at least half its diameter, %g m, up), got %g",
                        f, c->line, 0.5 * c->orifice_diameter, c->orifice_height);
                return -1;
            }
            /* 3D: the hole must fit across its wall (x walls span z, z walls x) */
            int across = c->orifice_wall == WALL_PX || c->orifice_wall == WALL_NX ? 2 : 0;
            double width = c->max[across] - c->min[across];
            if (dim == 3 && !(c->orifice_diameter < width)) {
                set_err(err, "%s:%d: collider.orifice_diameter: expected less than the width of "
                             "its wall (%g m), got %g",
                        f, c->line, width, c->orifice_diameter);
                return -1;
            }
        }
    }
    /* two blocks in one place would put particles on top of each other */
    for (int i = 0; i < sc->nblocks; i++)
        for (int j = 0; j < i; j++)
            if (blocks_overlap(&sc->blocks[i], &sc->blocks[j], dim)) {
                set_err(err, "%s:%d: block: expected no overlap with the block of line %d (one "
                             "place holds one liquid: set them side by side)",
                        f, sc->blocks[i].line, sc->blocks[j].line);
                return -1;
            }
    if (sc->domain.present) {
        if (dim == 2 && (sc->domain.periodic & 4)) {
            set_err(err, "%s: domain.periodic: expected axes of a 2D scene (x, y), got \"%s\"",
                    key_where(r, "domain", 0, "periodic", at, sizeof at),
                    axes_names[sc->domain.periodic]);
            return -1;
        }
        for (int d = 0; d < dim; d++)
            if (!(sc->domain.max[d] > sc->domain.min[d])) {
                set_err(err, "%s:%d: domain.max: expected each component above domain.min", f,
                        sc->domain.line);
                return -1;
            }
        /* a period must hold a particle's neighbours without meeting them twice
         * (the grid wraps 3 cells of one kernel radius) */
        for (int d = 0; d < dim; d++)
            if ((sc->domain.periodic >> d & 1) &&
                sc->domain.max[d] - sc->domain.min[d] < 3 * fl->kernel_radius) {
                set_err(err, "%s: domain.periodic: expected the periodic axis %c at least 3 "
                             "kernel radii long (%g m), got %g m",
                        key_where(r, "domain", 0, "periodic", at, sizeof at), "xyz"[d],
                        3 * fl->kernel_radius, sc->domain.max[d] - sc->domain.min[d]);
                return -1;
            }
        for (int i = 0; i < sc->nblocks; i++)
            for (int d = 0; d < dim; d++)
                if (sc->blocks[i].min[d] < sc->domain.min[d] ||
                    sc->blocks[i].max[d] > sc->domain.max[d]) {
                    set_err(err, "%s:%d: block: expected inside the domain [%g..%g] along axis "
                                 "%d, got [%g..%g]",
                            f, sc->blocks[i].line, sc->domain.min[d], sc->domain.max[d], d,
                            sc->blocks[i].min[d], sc->blocks[i].max[d]);
                    return -1;
                }
    }
    return 0;
}

int scene_load(struct scene *sc, const char *path, const char *const *sets, int nsets,
               struct scene_error *err)
{
    struct raw r;
    memset(sc, 0, sizeof *sc);
    err->msg[0] = '\0';
    snprintf(sc->path, sizeof sc->path, "%s", path);
    int rc = -1;
    if (raw_read(&r, path, err))
        goto done;
    for (int i = 0; i < nsets; i++)
        if (apply_set(&r, sets[i], err))
            goto done;
    /* [scene] first: kind and dim decide how the rest is read. */
    int s0 = find_section(&r, "scene", 0);
    if (s0 < 0) {
        set_err(err, "%s: [scene]: missing section (it names the scene and its kind)", path);
        goto done;
    }
    struct raw_entry *ke = find_entry(&r, s0, "kind");
    int kind = SCENE_SPH;
    if (ke && strcmp(ke->value, "tower") == 0)
        kind = SCENE_TOWER;
    struct raw_entry *de = find_entry(&r, s0, "dim");
    int dim = (de && strcmp(de->value, "2") == 0) ? 2 : 3;
    if (fill_section(&r, sc, s0, kind, dim, err))
        goto done;
    kind = sc->scene.kind;
    dim = sc->scene.dim;
    /* Defaults of the single sections that are absent. */
    static const char *const singles[] = {"tank", "fluid", "render", "camera", "output", "verify"};
    for (size_t i = 0; i < sizeof singles / sizeof singles[0]; i++)
        if (find_section(&r, singles[i], 0) < 0) {
            if (kind == SCENE_TOWER && !strcmp(singles[i], "tank")) {
                set_err(err, "%s: [tank]: missing section (required for kind = tower)", path);
                goto done;
            }
            if (kind == SCENE_SPH && !strcmp(singles[i], "fluid")) {
                set_err(err, "%s: [fluid]: missing section (required for kind = sph)", path);
                goto done;
            }
            if (kind == SCENE_TOWER && (!strcmp(singles[i], "fluid") || !strcmp(singles[i], "output") ||
                                        !strcmp(singles[i], "verify")))
                continue;
            if (add_section(&r, singles[i], 0) < 0)
                goto done;
        }
    for (int i = 0; i < r.nsections; i++) {
        const char *name = r.sections[i].name;
        if (i == s0)
            continue;
        unsigned kmask = kind == SCENE_TOWER ? K_TOWER : K_SPH;
        int any = 0;
        for (size_t j = 0; j < NKEYS; j++)
            any |= !strcmp(keys[j].section, name) && (keys[j].kinds & kmask);
        if (!any) {
            set_err(err, "%s:%d: [%s]: section not used by kind = %s", path, r.sections[i].line,
                    name, scene_kind_name(kind));
            goto done;
        }
        if (fill_section(&r, sc, i, kind, dim, err))
            goto done;
        int ord = r.sections[i].ordinal, line = r.sections[i].line;
        if (!strcmp(name, "block")) { sc->nblocks = ord + 1; sc->blocks[ord].line = line; }
        if (!strcmp(name, "collider")) { sc->ncolliders = ord + 1; sc->colliders[ord].line = line; }
        if (!strcmp(name, "sink")) { sc->nsinks = ord + 1; sc->sinks[ord].line = line; }
        if (!strcmp(name, "probe")) { sc->probe.present = 1; sc->probe.line = line; }
        if (!strcmp(name, "domain")) { sc->domain.present = 1; sc->domain.line = line; }
    }
    rc = validate(&r, sc, err);
done:
    raw_free(&r);
    return rc;
}

/* ---- writing ---------------------------------------------------------------- */

static int g_digits = 0; /* 0: shortest round-trip (scene.resolved); 10 for humans */

static void format_number(char *buf, size_t cap, double v)
{
    if (g_digits)
        snprintf(buf, cap, "%.*g", g_digits, v == 0.0 ? 0.0 : v);
    else
        util_fmt_double(buf, cap, v);
}

static void format_value(const struct key_def *k, const char *base, int dim, char *buf,
                         size_t cap)
{
    const void *field = base + k->offset;
    switch (k->type) {
    case T_NUM: {
        double v = *(const double *)field;
        if (isnan(v))
            snprintf(buf, cap, "%s", (k->flags & F_AUTO) ? "auto" : "unset");
        else
            format_number(buf, cap, v);
        break;
    }
    case T_INT:
        snprintf(buf, cap, "%d", *(const int *)field);
        break;
    case T_VEC:
    case T_RGB: {
        const double *v = field;
        int n = k->type == T_RGB ? 3 : dim;
        if (isnan(v[0])) {
            snprintf(buf, cap, "%s", (k->flags & F_AUTO) ? "auto" : "unset");
            break;
        }
        size_t m = 0;
        for (int i = 0; i < n && m < cap; i++) {
            char num[UTIL_DOUBLE_CHARS];
            format_number(num, sizeof num, v[i]);
            m += (size_t)snprintf(buf + m, cap - m, "%s%s", i ? " " : "", num);
        }
        break;
    }
    case T_STR:
        snprintf(buf, cap, "%s", (const char *)field);
        break;
    case T_BOOL:
        snprintf(buf, cap, "%s", bool_names()[*(const int *)field ? 1 : 0]);
        break;
    case T_ENUM:
        snprintf(buf, cap, "%s", k->names[*(const int *)field]);
        break;
    }
}

static int skip_key(const struct key_def *k, const char *base, unsigned kmask)
{
    if (!(k->kinds & kmask))
        return 1;
    if (k->flags & (F_UNSET | F_GROUP)) {
        const double *v = (const double *)(base + k->offset);
        if (isnan(v[0]))
            return 1;
    }
    return 0;
}

static void write_section(const struct scene *sc, FILE *fp, const char *name, const char *base,
                          int with_units)
{
    unsigned kmask = sc->scene.kind == SCENE_TOWER ? K_TOWER : K_SPH;
    char buf[512];
    fprintf(fp, "[%s]\n", name);
    for (size_t j = 0; j < NKEYS; j++) {
        const struct key_def *k = &keys[j];
        if (strcmp(k->section, name) || skip_key(k, base, kmask))
            continue;
        /* Keep one spelling of the orifice: the area is derived from a diameter. */
        if (!strcmp(name, "tank") && !strcmp(k->key, "orifice_area") &&
            !isnan(sc->tank.orifice_diameter) && !with_units)
            continue;
        format_value(k, base, sc->scene.dim, buf, sizeof buf);
        if (with_units)
            fprintf(fp, "  %-24s %-28s %s\n", k->key, buf, k->unit);
        else
            fprintf(fp, "%s = %s\n", k->key, buf);
    }
    fprintf(fp, "\n");
}

static void write_all(const struct scene *sc, FILE *fp, int with_units)
{
    write_section(sc, fp, "scene", (const char *)&sc->scene, with_units);
    if (sc->scene.kind == SCENE_TOWER) {
        write_section(sc, fp, "tank", (const char *)&sc->tank, with_units);
    } else {
        write_section(sc, fp, "fluid", (const char *)&sc->fluid, with_units);
        write_section(sc, fp, "tank", (const char *)&sc->tank, with_units);
        for (int i = 0; i < sc->nblocks; i++)
            write_section(sc, fp, "block", (const char *)&sc->blocks[i], with_units);
        for (int i = 0; i < sc->ncolliders; i++)
            write_section(sc, fp, "collider", (const char *)&sc->colliders[i], with_units);
        for (int i = 0; i < sc->nsinks; i++)
            write_section(sc, fp, "sink", (const char *)&sc->sinks[i], with_units);
        if (sc->probe.present)
            write_section(sc, fp, "probe", (const char *)&sc->probe, with_units);
        if (sc->domain.present)
            write_section(sc, fp, "domain", (const char *)&sc->domain, with_units);
        write_section(sc, fp, "output", (const char *)&sc->output, with_units);
        if (sc->verify.kind)
            write_section(sc, fp, "verify", (const char *)&sc->verify, with_units);
    }
    write_section(sc, fp, "render", (const char *)&sc->render, with_units);
    write_section(sc, fp, "camera", (const char *)&sc->camera, with_units);
}

void scene_write_resolved(const struct scene *sc, FILE *fp)
{
    fprintf(fp, "# Resolved from %s by fluid %s: every key, defaults included.\n"
                "# This file is itself a scene: `fluid run` on it repeats the run.\n\n",
            sc->path, FLUID_VERSION);
    write_all(sc, fp, 0);
}

void scene_print(const struct scene *sc, FILE *fp)
{
    fprintf(fp, "%s: ok (kind = %s, dim = %d)\n\n", sc->path, scene_kind_name(sc->scene.kind),
            sc->scene.dim);
    g_digits = 10;
    write_all(sc, fp, 1);
    g_digits = 0;
}

/* Text for a roff line: backslashes escaped, a leading '.' or '\'' guarded. */
static void roff_put(FILE *fp, const char *s)
{
    if (*s == '.' || *s == '\'')
        fputs("\\&", fp);
    for (; *s; s++) {
        if (*s == '\\')
            fputs("\\e", fp);
        else if (*s == '-')
            fputs("\\-", fp);
        else
            fputc(*s, fp);
    }
}

void scene_print_keys(FILE *fp, enum scene_keys_format format)
{
    char exp[256];
    const char *last = "";
    for (size_t j = 0; j < NKEYS; j++) {
        const struct key_def *k = &keys[j];
        if (strcmp(k->section, last)) {
            if (format == KEYS_MARKDOWN)
                fprintf(fp, "\n**[%s]**\n\n| key | unit | default | kinds | meaning |\n"
                            "| --- | --- | --- | --- | --- |\n",
                        k->section);
            else if (format == KEYS_MAN)
                fprintf(fp, ".SS [%s]\n", k->section);
            else
                fprintf(fp, "\n[%s]\n", k->section);
            last = k->section;
        }
        describe_expected(k, 3, exp, sizeof exp, 0);
        const char *kinds = k->kinds == K_ALL ? "all" : (k->kinds == K_TOWER ? "tower" : "sph");
        if (format == KEYS_MARKDOWN) {
            fprintf(fp, "| `%s` | %s | %s | %s | %s |\n", k->key, k->unit[0] ? k->unit : "-",
                    k->def ? (strcmp(k->def, "unset") ? k->def : "-") : "**required**", kinds,
                    k->help);
        } else if (format == KEYS_MAN) {
            fputs(".TP\n.B ", fp);
            roff_put(fp, k->key);
            fputs("\n", fp);
            roff_put(fp, k->help);
            fputs(".\nUnit: ", fp);
            roff_put(fp, k->unit[0] ? k->unit : "none");
            fputs("; default: ", fp);
            roff_put(fp, k->def ? k->def : "required");
            fputs("; scene kinds: ", fp);
            roff_put(fp, kinds);
            fputs("; expects ", fp);
            roff_put(fp, exp);
            fputs(".\n", fp);
        } else {
            fprintf(fp, "  %-24s %-8s %-14s %s (%s; %s)\n", k->key, k->unit[0] ? k->unit : "-",
                    k->def ? k->def : "required", k->help, kinds, exp);
        }
    }
}

/* ---- JSON ---------------------------------------------------------------------- */

static void section_json(const struct scene *sc, cJSON *obj, const char *name, const char *base)
{
    unsigned kmask = sc->scene.kind == SCENE_TOWER ? K_TOWER : K_SPH;
    for (size_t j = 0; j < NKEYS; j++) {
        const struct key_def *k = &keys[j];
        if (strcmp(k->section, name) || skip_key(k, base, kmask))
            continue;
        const void *field = base + k->offset;
        switch (k->type) {
        case T_NUM: {
            double v = *(const double *)field;
            if (isnan(v))
                cJSON_AddStringToObject(obj, k->key, (k->flags & F_AUTO) ? "auto" : "unset");
            else
                record_json_add(obj, k->key, v);
            break;
        }
        case T_INT:
            record_json_add(obj, k->key, *(const int *)field);
            break;
        case T_VEC:
        case T_RGB: {
            const double *v = field;
            if (isnan(v[0])) {
                cJSON_AddStringToObject(obj, k->key, "auto");
                break;
            }
            cJSON *a = cJSON_AddArrayToObject(obj, k->key);
            int n = k->type == T_RGB ? 3 : sc->scene.dim;
            for (int i = 0; i < n; i++) {
                char buf[40];
                util_fmt_double(buf, sizeof buf, v[i]);
                cJSON_AddItemToArray(a, cJSON_CreateRaw(buf));
            }
            break;
        }
        case T_STR:
            cJSON_AddStringToObject(obj, k->key, (const char *)field);
            break;
        case T_BOOL:
            cJSON_AddBoolToObject(obj, k->key, *(const int *)field);
            break;
        case T_ENUM:
            cJSON_AddStringToObject(obj, k->key, k->names[*(const int *)field]);
            break;
        }
    }
}

void scene_to_json(const struct scene *sc, struct cJSON *root)
{
    cJSON *p = cJSON_AddObjectToObject(root, "parameters");
    section_json(sc, cJSON_AddObjectToObject(p, "scene"), "scene", (const char *)&sc->scene);
    if (sc->scene.kind == SCENE_TOWER) {
        section_json(sc, cJSON_AddObjectToObject(p, "tank"), "tank", (const char *)&sc->tank);
    } else {
        section_json(sc, cJSON_AddObjectToObject(p, "fluid"), "fluid", (const char *)&sc->fluid);
        section_json(sc, cJSON_AddObjectToObject(p, "tank"), "tank", (const char *)&sc->tank);
        cJSON *a = cJSON_AddArrayToObject(p, "block");
        for (int i = 0; i < sc->nblocks; i++) {
            cJSON *o = cJSON_CreateObject();
            section_json(sc, o, "block", (const char *)&sc->blocks[i]);
            cJSON_AddItemToArray(a, o);
        }
        a = cJSON_AddArrayToObject(p, "collider");
        for (int i = 0; i < sc->ncolliders; i++) {
            cJSON *o = cJSON_CreateObject();
            section_json(sc, o, "collider", (const char *)&sc->colliders[i]);
            cJSON_AddItemToArray(a, o);
        }
        a = cJSON_AddArrayToObject(p, "sink");
        for (int i = 0; i < sc->nsinks; i++) {
            cJSON *o = cJSON_CreateObject();
            section_json(sc, o, "sink", (const char *)&sc->sinks[i]);
            cJSON_AddItemToArray(a, o);
        }
        if (sc->probe.present)
            section_json(sc, cJSON_AddObjectToObject(p, "probe"), "probe",
                         (const char *)&sc->probe);
        if (sc->domain.present)
            section_json(sc, cJSON_AddObjectToObject(p, "domain"), "domain",
                         (const char *)&sc->domain);
        if (sc->verify.kind)
            section_json(sc, cJSON_AddObjectToObject(p, "verify"), "verify",
                         (const char *)&sc->verify);
    }
    section_json(sc, cJSON_AddObjectToObject(p, "render"), "render", (const char *)&sc->render);
    section_json(sc, cJSON_AddObjectToObject(p, "camera"), "camera", (const char *)&sc->camera);
}
