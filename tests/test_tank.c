/*
 * test_tank.c - the real-vs-perfect tank arithmetic on synthetic series,
 * and the VTK particle files read back.
 */
#include "sph_helpers.h"

#include "fluid/record.h"
#include "fluid/scene.h"
#include "fluid/sph.h"
#include "fluid/sph_tank.h"
#include "fluid/tower.h"
#include "fluid/vtk.h"

#include <cjson/cJSON.h>
#include <zlib.h>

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
    const char *names[] = {"t", "tank_volume", "q", "level", "jet_x", "jet_speed", "jet_angle"};
    struct record_series *ts = record_series_create(7, names);
    for (int i = 0; i < 91; i++) {
        double t = i / 30.0;
        double h = t < tk.open_at ? m.H : tower_level_exact(&m, t - tk.open_at);
        /* a jet at 0.97 of Torricelli, leaving 5 degrees down */
        double row[7] = {t, m.S * h, NAN, tk.orifice_y + h, NAN, 0.97 * sqrt(2 * m.g * h), 5};
        record_series_add(ts, row);
    }
    sph_tank_finalize(&tk, ts, 0, 1, 2, 3, 30.0);
    print_message("    Cd measured %.12f over [%.2f, %.2f] s, %d rows\n", tk.cd_measured, tk.t0,
                  tk.t1, tk.cd_rows);
    assert_double_equal(tk.cd_measured, 0.6, 1e-9);
    assert_true(tk.cd_rows > 20);
    assert_double_equal(tk.t0, 0.6, 1e-12); /* 3 windows after the opening */
    assert_double_equal(tk.jet_speed_ratio, 0.97, 1e-12);
    assert_double_equal(tk.jet_angle, 5, 1e-12);
    assert_true(isnan(tk.jet_range_ratio)); /* no jet_x: no range */
    /* the q column was filled, and before the opening it is empty */
    assert_true(isnan(record_series_get(ts, 2, 2)));
    assert_double_equal(record_series_get(ts, 40, 2),
                        tower_flow(&m, tower_level_exact(&m, 40 / 30.0 - 0.3)), 1e-9);
    record_series_destroy(ts);
}

/* The jet's speed and angle where it leaves: the mean over
 * the particles within one diameter outside the wall and within the hole's
 * radius of its axis, and none of the others (measured by sph_tank_track,
 * reported by sph_tank_sample).  A 2D slot of r = 0.02 m at
 * y = 0.5 in a wall whose outer face is x = 0.3: a block of particles moving
 * at (2, -1) m/s over the window and one particle each just outside it
 * (too far out, too high, inside the wall) moving at 50 m/s. */
static void test_jet_sample(void **state)
{
    (void)state;
    struct sph_params p = test_params(2, 0.005, 0.01);
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 0}, v[3] = {2, -1, 0}, fast[3] = {50, 0, 0};
    char err[256];
    struct sph *s = sph_create(&p, lo, hi, err, sizeof err);
    assert_non_null(s);
    double blo[3] = {0.3025, 0.4825, 0}, bhi[3] = {0.338, 0.518, 0};
    assert_true(sph_add_block(s, blo, bhi, v) > 10);
    const double out[3][2] = {{0.345, 0.5}, {0.32, 0.525}, {0.295, 0.5}};
    for (int k = 0; k < 3; k++) {
        double a[3] = {out[k][0], out[k][1], 0}, b[3] = {out[k][0] + 1e-4, out[k][1] + 1e-4, 0};
        assert_int_equal(sph_add_block(s, a, b, fast), 1);
    }
    struct sph_tank tk;
    memset(&tk, 0, sizeof tk);
    tk.present = 1;
    tk.dim = 2;
    tk.axis = 0;
    tk.side = 1;
    tk.wall_out = 0.3;
    tk.orifice_y = 0.5;
    tk.orifice_r = 0.02;
    tk.jet_y = 0.2;
    tk.open_at = 1; /* still closed: tracking only measures */
    double vol, htor, qtor, jx, speed, angle;
    sph_tank_track(&tk, s);
    sph_tank_sample(&tk, s, &vol, &htor, &qtor, &jx, &speed, &angle);
    print_message("    jet speed %.6f m/s (sqrt 5 = 2.236068), angle %.4f deg (26.5651)\n", speed,
                  angle);
    assert_double_equal(speed, sqrt(5.0), 1e-12);
    assert_double_equal(angle, atan(0.5) * 180 / M_PI, 1e-12);
    assert_true(isnan(jx)); /* nothing near jet_y */
    sph_destroy(s);
}

/* The shipped 2D SPH tower with DFSPH and water's viscosity at 1 cm (4
 * particles across the slot), opened at 0.2 s and drained for 0.9 s, end to
 * end through `fluid run`: the discharge coefficient within 15% of a sharp
 * orifice's 0.61 (issue 10's tolerance; measured 0.533) and the jet's speed
 * where it leaves at least 0.9 of Torricelli's (measured 0.934; 0.98 at 12
 * across, the orifice_sph study).  The slot is 3-5 cm above the floor, so the
 * flow reaches it from above and the jet leaves downwards (measured 6.1
 * degrees): its range implies less than its speed (0.840), the shortfall
 * that until this stop was read as a slow jet. */
static void test_sph_tower_drains(void **state)
{
    (void)state;
    char dir[128], out[256], err[4096];
    temp_dir(dir, sizeof dir);
    snprintf(out, sizeof out, "%s/tower", dir);
    int rc = run_fluid(err, sizeof err, "run", "scenes/sph_water_tower_2d.scene", "-o", out,
                       "--no-video", "--quiet", "--set", "fluid.solver=dfsph", "--set",
                       "fluid.kernel_radius=auto", "--set", "fluid.viscosity=0.001", "--set",
                       "fluid.artificial_viscosity=0", "--set", "scene.duration=1.1", "--set",
                       "tank.open_at=0.2", NULL);
    if (rc)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
    char path[300];
    snprintf(path, sizeof path, "%s/summary.json", out);
    char *text = read_all(path);
    assert_non_null(text);
    cJSON *j = cJSON_Parse(text);
    assert_non_null(j);
    const char *names[] = {"discharge_coefficient_measured", "jet_speed_ratio", "jet_range_ratio",
                           "jet_angle"};
    double v[4];
    for (int i = 0; i < 4; i++) {
        const cJSON *it = cJSON_GetObjectItemCaseSensitive(j, names[i]);
        assert_true(cJSON_IsNumber(it));
        v[i] = it->valuedouble;
        print_message("    %s = %.4f\n", names[i], v[i]);
    }
    assert_true(fabs(v[0] - 0.61) <= 0.15 * 0.61);
    assert_true(v[1] >= 0.9 && v[1] <= 1.02);
    assert_true(v[2] < v[1]);
    assert_true(v[3] > 2 && v[3] < 30);
    cJSON_Delete(j);
    free(text);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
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
    struct sph_params p = test_params(3, 0.05, 0.1);
    double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1}, blo[3] = {0, 0, 0}, bhi[3] = {0.2, 0.15, 0.1};
    double v[3] = {1, 2, 3};
    char err[256], dir[128];
    struct sph *s = sph_create(&p, lo, hi, err, sizeof err);
    assert_non_null(s);
    assert_int_equal(sph_add_block(s, blo, bhi, v), 4 * 3 * 2);
    assert_int_equal(sph_update_density(s), 0);
    temp_dir(dir, sizeof dir);
    struct vtk_series *vs = vtk_series_open(dir, VTK_ASCII);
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

/* A reader for VTK's appended raw encoding with vtkZLibDataCompressor,
 * written from the format's description: the array's offset attribute
 * counts bytes after the '_' that opens <AppendedData>; there a header of
 * UInt64 [blocks, block size, last block size, compressed sizes...] precedes
 * the deflated blocks.  Returns the inflated values (malloc'd) and their
 * size in *bytes, or NULL. */
static char *appended_array(const char *file, size_t len, const char *name, const char *type,
                            uint64_t *bytes)
{
    const char *tag = file;
    if (name) {
        char key[80];
        snprintf(key, sizeof key, "Name=\"%s\"", name);
        const char *a = strstr(file, key);
        if (!a)
            return NULL;
        tag = a;
        while (tag > file && strncmp(tag, "<DataArray", 10))
            tag--;
    } else {
        tag = strstr(strstr(file, "<Points>"), "<DataArray");
    }
    char want[80];
    snprintf(want, sizeof want, "type=\"%s\"", type);
    const char *close = strchr(tag, '>');
    const char *t = strstr(tag, want);
    const char *fmt = strstr(tag, "format=\"appended\"");
    const char *off = strstr(tag, "offset=\"");
    const char *data = strstr(file, "<AppendedData encoding=\"raw\">");
    if (!t || t > close || !fmt || fmt > close || !off || off > close || !data ||
        !strstr(file, "compressor=\"vtkZLibDataCompressor\"") ||
        !strstr(file, "header_type=\"UInt64\""))
        return NULL;
    data = strchr(data, '_') + 1;
    size_t o = strtoull(off + 8, NULL, 10);
    uint64_t h[4];
    if ((size_t)(data - file) + o + sizeof h > len)
        return NULL;
    memcpy(h, data + o, sizeof h);
    if (h[0] != 1 || (size_t)(data - file) + o + sizeof h + h[3] > len)
        return NULL;
    char *out = malloc(h[1] + 1);
    uLongf n = (uLongf)h[1];
    if (!out || uncompress((Bytef *)out, &n, (const Bytef *)data + o + sizeof h, (uLong)h[3]) !=
                    Z_OK ||
        n != h[1]) {
        free(out);
        return NULL;
    }
    *bytes = n;
    return out;
}

static void test_vtk_binary(void **state)
{
    (void)state;
    /* 300 fluid particles with varied values, and 4 boundary particles. */
    enum { N = 300, NB = 4 };
    double x[N], y[N], z[N], vx[N], vy[N], vz[N], rho[N], p[N];
    int id[N];
    for (int i = 0; i < N; i++) {
        x[i] = 0.01 * i + 1e-7, y[i] = sin(i), z[i] = -0.5 * i;
        vx[i] = cos(i), vy[i] = 1.0 / (i + 1), vz[i] = -i;
        rho[i] = 1000 + 0.123456789 * i, p[i] = 9810 * sin(0.1 * i);
        id[i] = 7 * i;
    }
    const double bx[NB] = {-1, -2, -3, -4}, by[NB] = {0.5, 0.25, 0, 0}, bz[NB] = {0};
    struct vtk_frame f = {0.25, N, x, y, z, vx, vy, vz, rho, p, id, NB, bx, by, bz};
    char dir[2][128];
    size_t size[2];
    for (int fmt = 0; fmt < 2; fmt++) {
        temp_dir(dir[fmt], sizeof dir[fmt]);
        struct vtk_series *vs = vtk_series_open(dir[fmt], fmt ? VTK_BINARY : VTK_ASCII);
        assert_non_null(vs);
        assert_int_equal(vtk_series_write(vs, &f), 0);
        vtk_series_close(vs);
        char path[300];
        snprintf(path, sizeof path, "%s/vtk/particles_00000.vtu", dir[fmt]);
        char *b = read_all_len(path, &size[fmt]);
        assert_non_null(b);
        free(b);
    }
    char path[300];
    snprintf(path, sizeof path, "%s/vtk/particles_00000.vtu", dir[1]);
    size_t len = 0;
    char *b = read_all_len(path, &len);
    assert_non_null(b);
    assert_non_null(strstr(b, "NumberOfPoints=\"304\""));
    uint64_t bytes;
    char *vel = appended_array(b, len, "velocity", "Float32", &bytes);
    assert_non_null(vel);
    assert_int_equal(bytes, 304 * 3 * sizeof(float));
    char *den = appended_array(b, len, "density", "Float32", &bytes);
    assert_non_null(den);
    assert_int_equal(bytes, 304 * sizeof(float));
    char *ids = appended_array(b, len, "id", "Int32", &bytes);
    assert_non_null(ids);
    char *flag = appended_array(b, len, "boundary", "UInt8", &bytes);
    assert_non_null(flag);
    assert_int_equal(bytes, 304);
    for (int i = 0; i < 304; i++) {
        float v[3], r;
        int32_t k;
        memcpy(v, vel + 12 * i, sizeof v);
        memcpy(&r, den + 4 * i, sizeof r);
        memcpy(&k, ids + 4 * i, sizeof k);
        int fluid = i < N;
        /* exact to float precision: the value cast to float */
        assert_true(v[0] == (fluid ? (float)vx[i] : 0.0f));
        assert_true(v[1] == (fluid ? (float)vy[i] : 0.0f));
        assert_true(v[2] == (fluid ? (float)vz[i] : 0.0f));
        assert_true(r == (fluid ? (float)rho[i] : 0.0f));
        assert_int_equal(k, fluid ? 7 * i : -1);
        assert_int_equal((unsigned char)flag[i], fluid ? 0 : 1);
    }
    /* the points: the unnamed array of <Points> */
    char *pts = appended_array(b, len, NULL, "Float32", &bytes);
    assert_non_null(pts);
    assert_int_equal(bytes, 304 * 3 * sizeof(float));
    float pt[3];
    memcpy(pt, pts + 12 * 301, sizeof pt);
    assert_true(pt[0] == -2.0f && pt[1] == 0.25f && pt[2] == 0.0f);
    memcpy(pt, pts + 12 * 17, sizeof pt);
    assert_true(pt[0] == (float)x[17] && pt[1] == (float)y[17] && pt[2] == (float)z[17]);
    const char tail[] = "\n  </AppendedData>\n</VTKFile>\n";
    assert_true(len > sizeof tail && !memcmp(b + len - (sizeof tail - 1), tail, sizeof tail - 1));
    free(vel), free(den), free(ids), free(flag), free(pts);
    free(b);
    print_message("vtk: ascii %zu bytes, binary %zu bytes (%.2fx smaller)\n", size[0], size[1],
                  (double)size[0] / (double)size[1]);
    assert_true(size[1] * 2 < size[0]);
    for (int fmt = 0; fmt < 2; fmt++) {
        char cmd[300];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir[fmt]);
        assert_int_equal(system(cmd), 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cd_of_synthetic_flow),
        cmocka_unit_test(test_finalize_recovers_cd),
        cmocka_unit_test(test_jet_sample),
        cmocka_unit_test(test_sph_tower_drains),
        cmocka_unit_test(test_vtk_files),
        cmocka_unit_test(test_vtk_binary),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
