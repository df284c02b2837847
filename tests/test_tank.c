/*
 * test_tank.c - the real-vs-perfect tank arithmetic on synthetic series,
 * and the VTK particle files read back.
 */
#include "helpers.h"

#include "fluid/record.h"
#include "fluid/scene.h"
#include "fluid/sph.h"
#include "fluid/sph_tank.h"
#include "fluid/tower.h"
#include "fluid/vtk.h"

static void test_cd_of_synthetic_flow(void **state)
{
    (void)state;
    /* q = 0.61 s sqrt(2 g h) exactly: the measured Cd is 0.61 to round-off. */
    enum { N = 200 };
    double t[N], q[N], h[N], s = 0.004, g = 9.81;
    for (int i = 0; i < N; i++) {
        t[i] = 0.01 * i;
        h[i] = 0.5 - 0.002 * i;
        q[i] = 0.61 * s * sqrt(2 * g * h[i]);
    }
    int rows;
    double cd = sph_tank_discharge_coefficient(t, q, h, N, s, g, 0.2, 1.5, &rows);
    assert_double_equal(cd, 0.61, 1e-14);
    assert_int_equal(rows, 131); /* t = 0.20 .. 1.50 */
    /* no row in the window: NAN, not 0 */
    cd = sph_tank_discharge_coefficient(t, q, h, N, s, g, 5, 6, &rows);
    assert_true(isnan(cd));
    assert_int_equal(rows, 0);
}

static void test_finalize_recovers_cd(void **state)
{
    (void)state;
    /* A tank draining exactly like Torricelli with Cd = 0.6: V(t) = S h(t)
     * sampled at 30 fps.  h(t) is a quadratic in t, so the centred
     * difference of V is exact and finalize must return Cd = 0.6 (to
     * 1e-9: round-off of differences of V ~ 1e-2 over 0.1 s). */
    struct tower_model m = {.S = 0.09, .s = 0.0064, .H = 0.5, .y0 = 0.4, .P = 0, .rho = 1000,
                            .g = 9.81, .cd = 0.6, .cv = 1};
    struct sph_tank tk;
    memset(&tk, 0, sizeof tk);
    tk.present = 1;
    tk.S = m.S;
    tk.s = m.s;
    tk.g = m.g;
    tk.open_at = 0.3;
    tk.flow_window = 0.1;
    tk.orifice_y = 0.46;
    tk.h0 = m.H;
    tk.opened = 1;
    tk.jet_y = 0.2;
    tk.wall_out = 0.33;
    tk.m = m;
    tk.m.cd = 1;
    const char *names[] = {"t", "tank_volume", "q", "level", "jet_x"};
    struct record_series *ts = record_series_create(5, names);
    for (int i = 0; i < 91; i++) {
        double t = i / 30.0;
        double h = t < tk.open_at ? m.H : tower_level_exact(&m, t - tk.open_at);
        double row[5] = {t, m.S * h, NAN, tk.orifice_y + h, NAN};
        record_series_add(ts, row);
    }
    sph_tank_finalize(&tk, ts, 0, 1, 2, 3, 30.0);
    print_message("    Cd measured %.12f over [%.2f, %.2f] s, %d rows\n", tk.cd_measured, tk.t0,
                  tk.t1, tk.cd_rows);
    assert_double_equal(tk.cd_measured, 0.6, 1e-9);
    assert_true(tk.cd_rows > 20);
    assert_double_equal(tk.t0, 0.6, 1e-12); /* 3 windows after the opening */
    /* the q column was filled, and before the opening it is empty */
    assert_true(isnan(record_series_get(ts, 2, 2)));
    assert_double_equal(record_series_get(ts, 40, 2),
                        tower_flow(&m, tower_level_exact(&m, 40 / 30.0 - 0.3)), 1e-9);
    record_series_destroy(ts);
}

/* The text between the first `open` and the next `close` after it. */
static const char *between(const char *s, const char *open)
{
    const char *p = strstr(s, open);
    return p ? p + strlen(open) : NULL;
}

static void test_vtk_files(void **state)
{
    (void)state;
    struct sph_params p = {0};
    p.dim = 3;
    p.spacing = 0.05;
    p.h = 0.1;
    p.rho0 = 1000;
    p.k = 100;
    p.c = 10;
    p.cfl = 0.4;
    p.dt_fixed = NAN;
    p.max_speed = NAN;
    p.radius = 0.025;
    p.mass = sph_lattice_mass(3, p.spacing, p.h, p.rho0, NULL);
    double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1}, blo[3] = {0, 0, 0}, bhi[3] = {0.2, 0.15, 0.1};
    double v[3] = {1, 2, 3};
    char err[256], dir[128];
    struct sph *s = sph_create(&p, lo, hi, err, sizeof err);
    assert_non_null(s);
    assert_int_equal(sph_add_block(s, blo, bhi, v), 4 * 3 * 2);
    assert_int_equal(sph_update_density(s), 0);
    temp_dir(dir, sizeof dir);
    struct vtk_series *vs = vtk_series_open(dir);
    assert_non_null(vs);
    const struct sph_particles *P = &s->P;
    /* two boundary particles after the fluid */
    const double bx[2] = {-0.1, -0.2}, by[2] = {0, 0}, bz[2] = {0, 0};
    struct vtk_frame f = {0, P->n, P->x, P->y, P->z, P->vx, P->vy, P->vz,
                          P->rho, P->p, P->id, 2, bx, by, bz};
    assert_int_equal(vtk_series_write(vs, &f), 0);
    f.t = 0.5;
    assert_int_equal(vtk_series_write(vs, &f), 0);
    vtk_series_close(vs);
    char path[300];
    snprintf(path, sizeof path, "%s/vtk/particles_00001.vtu", dir);
    char *text = read_all(path);
    assert_non_null(text);
    assert_non_null(strstr(text, "<VTKFile type=\"UnstructuredGrid\""));
    const char *np = between(text, "NumberOfPoints=\"");
    assert_non_null(np);
    assert_int_equal(atoi(np), 26);
    /* the points array holds 26 lines of 3 numbers (24 fluid, then 2 boundary), the velocity
     * 24 x (1 2 3) */
    const char *pts = between(text, "<Points>");
    pts = strchr(between(pts, "<DataArray"), '\n') + 1;
    int lines = 0;
    for (const char *q = pts; *q && strncmp(q, "        </DataArray>", 20); q = strchr(q, '\n') + 1) {
        double a, b, c;
        assert_int_equal(sscanf(q, "%lf %lf %lf", &a, &b, &c), 3);
        lines++;
    }
    assert_int_equal(lines, 26);
    /* the boundary flag: 24 zeros, then 2 ones */
    const char *fl = between(text, "Name=\"boundary\"");
    assert_non_null(fl);
    fl = strchr(fl, '\n') + 1;
    int zeros = 0, ones = 0;
    for (const char *q = fl; *q && strncmp(q, "        </DataArray>", 20); q = strchr(q, '\n') + 1) {
        zeros += q[0] == '0';
        ones += q[0] == '1';
        if (q[0] == '1')
            assert_int_equal(zeros, 24); /* after every fluid point */
    }
    assert_int_equal(zeros, 24);
    assert_int_equal(ones, 2);
    const char *vel = between(text, "Name=\"velocity\"");
    vel = strchr(vel, '\n') + 1;
    double a, b, c;
    assert_int_equal(sscanf(vel, "%lf %lf %lf", &a, &b, &c), 3);
    assert_double_equal(a, 1, 0);
    assert_double_equal(b, 2, 0);
    assert_double_equal(c, 3, 0);
    assert_non_null(strstr(text, "Name=\"density\""));
    assert_non_null(strstr(text, "Name=\"pressure\""));
    free(text);
    /* the collection names both frames with their times */
    snprintf(path, sizeof path, "%s/particles.pvd", dir);
    text = read_all(path);
    assert_non_null(text);
    assert_non_null(strstr(text, "timestep=\"0\" group=\"\" part=\"0\" file=\"vtk/particles_00000.vtu\""));
    assert_non_null(strstr(text, "timestep=\"0.5\" group=\"\" part=\"0\" file=\"vtk/particles_00001.vtu\""));
    free(text);
    sph_destroy(s);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cd_of_synthetic_flow),
        cmocka_unit_test(test_finalize_recovers_cd),
        cmocka_unit_test(test_vtk_files),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
