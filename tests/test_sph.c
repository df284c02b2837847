/*
 * test_sph.c - the SPH core against physics: kernel normalisation and
 * support, grid search equal to brute force, momentum conservation,
 * hydrostatic pressure, collider responses, thread-count independence and
 * the instability detector.
 */
#include "sph_helpers.h"

#include <omp.h>

#include "fluid/collider.h"
#include "fluid/grid.h"
#include "fluid/kernels.h"
#include "fluid/scene.h"
#include "fluid/sph.h"
#include "fluid/sph_scene.h"

/* Simpson on [0, h] of f(r) * (2 pi r | 4 pi r^2). */
static double radial_integral(const struct kernel *k, double (*f)(const struct kernel *, double))
{
    int n = 20000;
    double h = k->h, st = h / n, sum = 0;
    for (int i = 0; i <= n; i++) {
        double r = i * st, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
        double shell = k->dim == 3 ? 4 * M_PI * r * r : 2 * M_PI * r;
        sum += w * f(k, r) * shell;
    }
    return sum * st / 3;
}

static double poly6_r(const struct kernel *k, double r)
{
    return kernel_poly6(k, r * r);
}

static double spiky_r(const struct kernel *k, double r)
{
    return kernel_spiky(k, r);
}

/* r^2 lap W_visc: the second moment that makes sum_j V_j (v_j - v_i) lap W a
 * Laplacian (Taylor expansion: (1/2) int r^2 lap W dV / dim times lap v). */
static double r2_visc_lap(const struct kernel *k, double r)
{
    return r * r * kernel_visc_lap(k, r);
}

static void test_kernels(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++)
        for (double h = 0.01; h < 2; h *= 4.7) {
            struct kernel k = kernel_make(dim, h);
            /* normalisation: the integral over the support is 1 (Simpson with
             * 2e4 intervals on a polynomial: error far below 1e-4) */
            assert_double_equal(radial_integral(&k, poly6_r), 1.0, 1e-4);
            assert_double_equal(radial_integral(&k, spiky_r), 1.0, 1e-4);
            /* the viscosity constant: int r^2 lap W dV = 2 dim (halving Cv
             * would make it dim) */
            assert_double_equal(radial_integral(&k, r2_visc_lap), 2.0 * dim, 1e-4);
            /* non-negative, compact support */
            for (int i = 0; i <= 100; i++) {
                double r = 1.2 * h * i / 100;
                assert_true(kernel_poly6(&k, r * r) >= 0);
                if (r >= h) {
                    assert_true(kernel_poly6(&k, r * r) == 0);
                    assert_true(kernel_spiky_grad_over_r(&k, r) == 0);
                    assert_true(kernel_visc_lap(&k, r) == 0);
                }
            }
            /* spiky gradient = numeric derivative of the spiky kernel
             * (central difference, step 1e-6 h: truncation ~1e-12 relative) */
            for (int i = 1; i < 50; i++) {
                double r = h * i / 50, e = 1e-6 * h;
                double num = (kernel_spiky(&k, r + e) - kernel_spiky(&k, r - e)) / (2 * e);
                double ana = kernel_spiky_grad_over_r(&k, r) * r;
                assert_double_equal(ana, num, 1e-6 * fabs(num) + 1e-9 * k.c_spiky * h * h);
                /* the viscosity Laplacian is positive inside the support */
                assert_true(kernel_visc_lap(&k, r) > 0);
            }
        }
}

/* The lattice factor of the viscosity is 2 dim over the lattice's second
 * moment: 1 within the lattice sum's few percent, and exactly what the force
 * pass multiplies mu by. */
static void test_viscosity_lattice_factor(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++)
        for (int q = 2; q <= 3; q++) {
            double s = 0.01, h = q * s, m = sph_lattice_mass(dim, s, h, 1000, NULL);
            double f = sph_viscosity_lattice_factor(dim, s, h, m, 1000);
            /* measured: 2D h = 2s 1.16, h = 3s 1.05; 3D 1.01-1.05 */
            assert_true(f > 0.95 && f < 1.2);
            struct kernel k = kernel_make(dim, h);
            double moment = 0;
            for (int a = -4; a <= 4; a++)
                for (int b = -4; b <= 4; b++)
                    for (int c = (dim == 3 ? -4 : 0); c <= (dim == 3 ? 4 : 0); c++) {
                        double r2 = s * s * (a * a + b * b + c * c);
                        moment += m / 1000 * r2 * kernel_visc_lap(&k, sqrt(r2));
                    }
            assert_double_equal(f * moment, 2.0 * dim, 1e-9);
        }
}

/* A block at rest in free space (the domain [-1, 1]^dim, no walls), its
 * densities summed; *n its particles. */
static struct sph *free_block(int dim, double spacing, double h, const double blo[3],
                              const double bhi[3], int *n)
{
    struct sph_params p = test_params(dim, spacing, h);
    p.k = 1000;
    p.c = sqrt(p.k);
    double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1}, v[3] = {0, 0, 0};
    char err[256];
    struct sph *s = sph_create(&p, lo, hi, err, sizeof err);
    assert_non_null(s);
    *n = sph_add_block(s, blo, bhi, v);
    assert_int_equal(sph_update_density(s), 0);
    return s;
}

/* spray_fraction counts the particles with less than half a lattice's
 * support: a compact block has none but its corners (a quarter of a
 * support each), the same particles scattered three kernel radii apart are
 * all spray. */
static void test_spray_fraction(void **state)
{
    (void)state;
    char err[256];
    double v[3] = {0, 0, 0};
    struct sph_stats st;
    /* 10 x 10 particles at 0.02 in a block */
    double blo[3] = {-0.1, -0.1, 0}, bhi[3] = {0.1, 0.1, 0};
    int n;
    struct sph *s = free_block(2, 0.02, 0.04, blo, bhi, &n);
    assert_int_equal(n, 100);
    assert_int_equal(sph_step(s, 1e-5, err, sizeof err), 0);
    sph_stats(s, NULL, NULL, &st);
    assert_true(st.spray_fraction <= 4.0 / 100 + 1e-12);
    sph_destroy(s);
    /* the same 100 particles, each alone */
    struct sph_params p = test_params(2, 0.02, 0.04);
    double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    s = sph_create(&p, lo, hi, err, sizeof err);
    assert_non_null(s);
    for (int i = 0; i < 10; i++)
        for (int j = 0; j < 10; j++) {
            double a[3] = {-0.9 + 0.12 * i, -0.9 + 0.12 * j, 0};
            double b[3] = {a[0] + 0.02, a[1] + 0.02, 0};
            assert_int_equal(sph_add_block(s, a, b, v), 1);
        }
    assert_int_equal(sph_step(s, 1e-5, err, sizeof err), 0);
    sph_stats(s, NULL, NULL, &st);
    assert_int_equal(st.particles, 100);
    assert_double_equal(st.spray_fraction, 1.0, 0);
    sph_destroy(s);
}

static void test_lattice_mass(void **state)
{
    (void)state;
    /* The mass makes an interior lattice particle have exactly rho0. */
    for (int dim = 2; dim <= 3; dim++) {
        double blo[3] = {-0.2, -0.2, -0.2}, bhi[3] = {0.2, 0.2, 0.2};
        int n;
        struct sph *s = free_block(dim, 0.02, 0.04, blo, bhi, &n);
        const struct sph_params p = s->prm;
        assert_true(n > 0);
        int checked = 0;
        for (int i = 0; i < s->P.n; i++) {
            double r = fmax(fabs(s->P.x[i]), fabs(s->P.y[i]));
            if (dim == 3)
                r = fmax(r, fabs(s->P.z[i]));
            if (r < 0.2 - p.h - 1e-9) {
                assert_double_equal(s->P.rho[i], 1000, 1e-9);
                checked++;
            }
        }
        assert_true(checked > 10);
        sph_destroy(s);
    }
}

/* The density statistics of sph_stats on densities set by hand on a
 * 20 x 20 block: every even particle 2% compressed, every odd one 3%
 * expanded.  The compression counts every particle and no expansion: mean
 * exactly 1% (half the particles at 2%), max 2%; the density error counts
 * both signs over the full-support particles: max 3%, mean 2.5% to within
 * the parity of the interior's count. */
static void test_density_statistics(void **state)
{
    (void)state;
    double blo[3] = {0, 0, 0}, bhi[3] = {0.2, 0.2, 0};
    int n;
    struct sph *s = free_block(2, 0.01, 0.02, blo, bhi, &n);
    const struct sph_params p = s->prm;
    assert_int_equal(n, 400);
    for (int i = 0; i < s->P.n; i++)
        s->P.rho[i] = p.rho0 * (i % 2 ? 0.97 : 1.02);
    struct sph_stats st;
    sph_stats(s, NULL, NULL, &st);
    assert_double_equal(st.compression_mean, 0.01, 1e-12);
    assert_double_equal(st.compression_max, 0.02, 1e-12);
    assert_double_equal(st.density_error_max, 0.03, 1e-12);
    assert_double_equal(st.density_error_mean, 0.025, 0.0015);
    sph_destroy(s);
}

static int cmp_int_test(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

static unsigned lcg(unsigned *st)
{
    *st = *st * 1664525u + 1013904223u;
    return *st >> 8;
}

static void test_grid_equals_brute(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        double lo[3] = {0, 0, 0}, hi[3] = {1, 0.6, 0.8}, h = 0.1;
        struct grid g;
        assert_int_equal(grid_init(&g, dim, lo, hi, h, NULL), 0);
        int n = 1500;
        double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y), *z = malloc(n * sizeof *z);
        unsigned st = 12345u + (unsigned)dim;
        for (int i = 0; i < n; i++) {
            double u[3];
            for (int d = 0; d < 3; d++)
                u[d] = (lcg(&st) % 100000) / 100000.0 * (hi[d] - lo[d]);
            /* a third on cell faces, some exactly on the domain edges */
            if (i % 3 == 0)
                u[i % dim] = floor(u[i % dim] / h) * h;
            if (i % 50 == 0)
                u[0] = hi[0];
            if (i % 50 == 1)
                u[1] = 0;
            x[i] = u[0];
            y[i] = u[1];
            z[i] = dim == 3 ? u[2] : 0;
        }
        assert_int_equal(grid_build(&g, x, y, z, n), n);
        int a[2000], b[2000];
        long total = 0;
        for (int i = 0; i < n; i++) {
            int na = grid_neighbours(&g, x, y, z, n, i, h, a, 2000);
            int nb = grid_neighbours_brute(dim, NULL, x, y, z, n, i, h, b, 2000);
            assert_int_equal(na, nb);
            for (int k = 0; k < na; k++)
                assert_int_equal(a[k], b[k]);
            total += na;
        }
        assert_true(total > n); /* the test is not vacuous */
        /* outside the domain: counted out, never indexed */
        x[0] = -0.5;
        y[1] = NAN;
        assert_int_equal(grid_build(&g, x, y, z, n), n - 2);
        assert_int_equal(g.cell_of[0], -1);
        assert_int_equal(g.cell_of[1], -1);
        free(x), free(y), free(z);
        grid_free(&g);
    }
}

/* Particles on the cell faces of grids of several cell sizes: the
 * neighbour lists and densities of the path sph_step runs (grid, cell
 * order) equal brute force over every pair.  Positions are written as
 * k * cell and as the doubles just below and above, where a cell index
 * computed as (x - min) / cell and as (x - min) * (1 / cell) can differ;
 * then the same with every axis periodic (positions on 0 and just below it
 * wrap to the top of the domain, and pairs across the wrap are neighbours). */
/* A domain of far more cells than the fluid fills gets a grid over the
 * fluid (SPH_BOUNDED_GRID_CELLS): the same neighbours, so the same physics
 * as the small domain, to round-off (the sums run in another order), also
 * after the fluid has moved the grid: a block thrown across 1 m. */
static void test_bounded_grid(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        struct sph *s[2];
        for (int big = 0; big < 2; big++) {
            struct sph_params p = test_params(dim, 0.02, 0.04);
            p.k = 400;
            p.c = 20;
            p.mu = 0.1;
            p.alpha = 0.1;
            p.clamp_negative = 1;
            p.dt_fixed = 2e-4;
            p.max_speed = 100;
            double L = big ? 300 : 2;
            double lo[3] = {-L, -L, -L}, hi[3] = {L, L, L};
            char err[256];
            s[big] = sph_create(&p, lo, hi, err, sizeof err);
            assert_non_null(s[big]);
            assert_int_equal(s[big]->grid_bounded, big);
            double blo[3] = {-0.1, -0.1, -0.1}, bhi[3] = {0.1, 0.1, 0.1}, v[3] = {5, 1, 0};
            assert_true(sph_add_block(s[big], blo, bhi, v) > 0);
            int rc = sph_advance(s[big], 0.2, err, sizeof err);
            if (rc)
                print_error("%s\n", err);
            assert_int_equal(rc, 0); /* 1 m along x */
        }
        const struct sph_particles *A = &s[0]->P, *B = &s[1]->P;
        assert_int_equal(A->n, B->n);
        assert_true(B->x[0] > 0.5 || B->x[B->n - 1] > 0.5); /* it left the first grid */
        /* match by id: the two grids sort the particles differently */
        double *xa = calloc((size_t)A->n * 3, sizeof *xa), err_max = 0, rho_max = 0;
        for (int i = 0; i < A->n; i++) {
            xa[3 * A->id[i]] = A->x[i], xa[3 * A->id[i] + 1] = A->y[i], xa[3 * A->id[i] + 2] = A->z[i];
            rho_max = fmax(rho_max, fabs(A->rho[i]));
        }
        for (int i = 0; i < B->n; i++) {
            const double *a = xa + 3 * B->id[i];
            err_max = fmax(err_max, fabs(a[0] - B->x[i]) + fabs(a[1] - B->y[i]) + fabs(a[2] - B->z[i]));
        }
        print_message("bounded grid, %dD: %d particles, %.3g cells instead of %.3g; positions agree "
                      "to %.2g m after 1000 steps\n",
                      dim, B->n, (double)s[1]->grid.ncells,
                      pow(600 / 0.04, dim), err_max);
        assert_true(s[1]->grid.ncells < 100000);
        /* only the order of the sums differs: measured 3e-15 (2D) and 1e-14 m
         * (3D) after 1000 steps; 1e-12 m leaves room for other compilers */
        assert_true(err_max < 1e-12);
        free(xa);
        sph_destroy(s[0]);
        sph_destroy(s[1]);
    }
}

static void test_cell_faces(void **state)
{
    (void)state;
    const double cells[] = {0.04, 0.1, 1.0 / 3.0};
    for (int per = 0; per <= 1; per++)
    for (int dim = 2; dim <= 3; dim++)
        for (size_t c = 0; c < sizeof cells / sizeof cells[0]; c++) {
            double h = cells[c];
            /* the spacing only sizes the neighbour lists here */
            struct sph_params p = test_params(dim, h / 4, h);
            p.radius = h / 4;
            p.mass = 1;
            /* periodic: every axis wraps, and pairs across the wrap count */
            p.periodic[0] = p.periodic[1] = p.periodic[2] = per;
            double lo[3] = {0, 0, 0}, hi[3] = {8 * h, 8 * h, 8 * h};
            char err[256];
            struct sph *s[2];
            unsigned st = 99u + (unsigned)(10 * dim + c);
            for (int v = 0; v < 2; v++) {
                s[v] = sph_create(&p, lo, hi, err, sizeof err);
                assert_non_null(s[v]);
                s[v]->brute = v;
            }
            for (int k = 0; k < (dim == 2 ? 150 : 600); k++) {
                double x[3], vel[3] = {0, 0, 0};
                for (int d = 0; d < 3; d++) {
                    int cell = per ? (int)(lcg(&st) % 8) : 1 + (int)(lcg(&st) % 6);
                    double face = cell * h; /* on a face: k * cell */
                    unsigned r = lcg(&st) % 4;
                    x[d] = r == 0 ? face : r == 1 ? nextafter(face, 0) : r == 2 ? nextafter(face, 1e9)
                                                                      : face + (lcg(&st) % 1000) * 1e-3 * h;
                }
                for (int v = 0; v < 2; v++)
                    assert_int_equal(sph_add_particle(s[v], x, vel), 0);
            }
            for (int v = 0; v < 2; v++)
                assert_int_equal(sph_update_density(s[v]), 0);
            struct sph *g = s[0], *b = s[1];
            assert_int_equal(g->P.n, b->P.n);
            /* map stable ids to the brute-force (insertion) order */
            int n = g->P.n, *where = malloc((size_t)n * sizeof *where);
            for (int i = 0; i < n; i++)
                where[b->P.id[i]] = i;
            int *ref = malloc((size_t)n * sizeof *ref), *got = malloc((size_t)n * sizeof *got);
            long pairs = 0;
            for (int i = 0; i < n; i++) {
                int bi = where[g->P.id[i]];
                int nr = grid_neighbours_brute(dim, g->grid.period, b->P.x, b->P.y, b->P.z, n, bi, h, ref, n);
                int ng = g->P.nnb[i];
                assert_true(ng <= g->nbcap);
                const int *list = g->nbl + (size_t)i * (size_t)g->nbcap;
                for (int k = 0; k < ng; k++)
                    got[k] = where[g->P.id[list[k]]];
                qsort(got, (size_t)ng, sizeof *got, cmp_int_test);
                if (ng != nr) {
                    print_error("dim %d cell %g: particle %d (%.17g %.17g %.17g) has %d "
                                "neighbours, brute force %d\n",
                                dim, h, g->P.id[i], g->P.x[i], g->P.y[i], g->P.z[i], ng, nr);
                    fail();
                }
                for (int k = 0; k < nr; k++)
                    assert_int_equal(got[k], ref[k]);
                /* same terms, another order: round-off only */
                assert_double_equal(g->P.rho[i], b->P.rho[bi], 1e-12 * b->P.rho[bi]);
                pairs += nr;
            }
            assert_true(pairs > 2 * n); /* not vacuous */
            free(where), free(ref), free(got);
            sph_destroy(g);
            sph_destroy(b);
        }
}

/* A simulation with no gravity over a large domain. */
static struct sph *blob(int dim, int with_box, double alpha)
{
    struct sph_params p = test_params(dim, 0.02, dim == 2 ? 0.06 : 0.04);
    p.k = 400;
    p.c = 20;
    p.mu = 0.2;
    p.alpha = alpha;
    p.clamp_negative = 1;
    double lo[3] = {-2, -2, -2}, hi[3] = {2, 2, 2};
    char err[256];
    struct sph *s = sph_create(&p, lo, hi, err, sizeof err);
    assert_non_null(s);
    if (with_box) {
        struct collider c = {0};
        c.shape = SHAPE_BOX;
        c.inside = 1;
        c.dim = dim;
        for (int d = 0; d < 3; d++) {
            c.lo[d] = -0.3;
            c.hi[d] = 0.3;
        }
        sph_add_collider(s, &c);
    }
    unsigned st = 777;
    double blo[3] = {-0.12, -0.12, -0.12}, bhi[3] = {0.12, 0.12, 0.12}, v[3] = {0, 0, 0};
    assert_true(sph_add_block(s, blo, bhi, v) > 0);
    for (int i = 0; i < s->P.n; i++) {
        s->P.vx[i] = ((int)(lcg(&st) % 2001) - 1000) * 1e-3;
        s->P.vy[i] = ((int)(lcg(&st) % 2001) - 1000) * 1e-3;
        s->P.vz[i] = dim == 3 ? ((int)(lcg(&st) % 2001) - 1000) * 1e-3 : 0;
        s->P.x[i] += ((int)(lcg(&st) % 201) - 100) * 1e-5; /* break the lattice */
    }
    return s;
}

static void test_momentum_conserved(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        struct sph *s = blob(dim, 0, 0.1);
        struct sph_stats a, b;
        sph_stats(s, NULL, NULL, &a);
        char err[512];
        double scale = 0; /* sum of m |v|: the size of the momenta that cancel */
        for (int i = 0; i < s->P.n; i++)
            scale += s->prm.mass * sqrt(s->P.vx[i] * s->P.vx[i] + s->P.vy[i] * s->P.vy[i] +
                                        s->P.vz[i] * s->P.vz[i]);
        for (int k = 0; k < 100; k++)
            assert_int_equal(sph_step(s, 2e-4, err, sizeof err), 0);
        sph_stats(s, NULL, NULL, &b);
        assert_int_equal(b.particles, a.particles);
        for (int d = 0; d < 3; d++) {
            /* round-off: 100 steps x ~30 pair terms of relative size 1e-16 */
            double tol = 1e-12 * scale;
            if (!(fabs(b.momentum[d] - a.momentum[d]) <= tol)) {
                print_error("dim %d axis %d: momentum %.6g -> %.6g (tolerance %.3g)\n", dim, d,
                            a.momentum[d], b.momentum[d], tol);
                fail();
            }
        }
        /* and the flow did change: forces acted */
        assert_true(fabs(b.kinetic_energy - a.kinetic_energy) > 1e-6 * a.kinetic_energy);
        sph_destroy(s);
    }
}

static void test_brute_equals_grid_density(void **state)
{
    (void)state;
    struct sph *g = blob(3, 1, 0), *b = blob(3, 1, 0);
    b->brute = 1;
    assert_int_equal(sph_update_density(g), 0);
    assert_int_equal(sph_update_density(b), 0);
    assert_int_equal(g->P.n, b->P.n);
    for (int i = 0; i < g->P.n; i++) {
        /* same particles in the same order; sums in a different order */
        assert_true(g->P.id[i] == b->P.id[i]);
        assert_double_equal(g->P.rho[i], b->P.rho[i], 1e-12 * g->P.rho[i]);
        assert_int_equal(g->P.nnb[i], b->P.nnb[i]);
    }
    sph_destroy(g);
    sph_destroy(b);
}

static void test_threads_bitwise(void **state)
{
    (void)state;
    int saved = omp_get_max_threads();
    struct sph *s[2];
    char err[512];
    for (int t = 0; t < 2; t++) {
        omp_set_num_threads(t + 1);
        s[t] = blob(3, 1, 0.05);
        s[t]->prm.g[1] = -9.81;
        for (int k = 0; k < 50; k++)
            if (sph_step(s[t], 2e-4, err, sizeof err)) {
                print_error("%s\n", err);
                fail();
            }
    }
    omp_set_num_threads(saved);
    assert_sph_bitwise_equal(s[0], s[1]);
    sph_destroy(s[0]);
    sph_destroy(s[1]);
}

static void test_collider_responses(void **state)
{
    (void)state;
    /* plane y = 0, normal +y: v_n' = -e v_n, tangential damped by friction */
    struct scene_collider sp = {0};
    sp.shape = SHAPE_PLANE;
    sp.point[0] = sp.point[1] = sp.point[2] = 0;
    sp.normal[1] = 1;
    sp.restitution = 0.4;
    sp.friction = 0.25;
    struct collider c;
    collider_from_scene(&c, &sp, 3);
    double x[3] = {0.3, 0.001, 0.2}, v[3] = {1.0, -2.0, 0.5};
    assert_int_equal(collider_resolve(&c, x, v, 0.005), 1);
    assert_double_equal(v[1], 0.8, 1e-12);  /* -0.4 * -2 */
    assert_double_equal(v[0], 0.75, 1e-12); /* (1 - 0.25) * 1 */
    assert_double_equal(v[2], 0.375, 1e-12);
    assert_double_equal(x[1], 0.005, 1e-12); /* back on the offset surface */
    /* moving away: untouched */
    double v2[3] = {0, 1, 0}, x2[3] = {0, 0.001, 0};
    collider_resolve(&c, x2, v2, 0.005);
    assert_double_equal(v2[1], 1, 0);
    /* a particle inside a solid sphere is pushed out along the normal */
    struct scene_collider ss = {0};
    ss.shape = SHAPE_SPHERE;
    ss.center[0] = 1;
    ss.center[1] = 2;
    ss.center[2] = 3;
    ss.radius = 0.5;
    collider_from_scene(&c, &ss, 3);
    double y[3] = {1.1, 2.2, 2.9}, w[3] = {0, 0, 0};
    double dir[3] = {0.1, 0.2, -0.1}, l = sqrt(0.06);
    assert_int_equal(collider_resolve(&c, y, w, 0.01), 1);
    double dist = sqrt((y[0] - 1) * (y[0] - 1) + (y[1] - 2) * (y[1] - 2) + (y[2] - 3) * (y[2] - 3));
    assert_double_equal(dist, 0.51, 1e-6);
    for (int d = 0; d < 3; d++)
        assert_double_equal((y[d] - ss.center[d]) / dist, dir[d] / l, 1e-6);
    /* box container: inside positive, outside negative */
    struct scene_collider sb = {0};
    sb.shape = SHAPE_BOX;
    sb.inside = 1;
    sb.max[0] = 2;
    sb.max[1] = 1;
    collider_from_scene(&c, &sb, 2);
    double in[3] = {0.5, 0.5, 0}, out[3] = {2.5, 0.5, 0};
    assert_double_equal(collider_phi(&c, in), 0.5, 1e-12);
    assert_true(collider_phi(&c, out) < 0);
}


static void test_hydrostatic_column(void **state)
{
    (void)state;
    /* A 2D column 0.4 m high settles in a box (strong artificial viscosity,
     * alpha = 1, to reach the equilibrium quickly: the test is about the
     * equilibrium, not the approach) and a soft k = 100 m^2/s^2: the
     * pressure noise k |drho| of a disordered particle set grows with k
     * while the hydrostatic pressure does not, and the clamp of negative
     * pressures turns that noise into a positive bias.  Then p(depth) is
     * linear with slope rho0 g, and the bottom pressure is rho0 g H, both
     * within 5% (the fluid is 4% denser at the bottom than at the top; 5%
     * covers the noise of a coarse column of 20 x 20 particles). */
    struct scene sc;
    struct sph *s = scene_sim("[scene]\nname = hydro\nkind = sph\ndim = 2\nduration = 2\n"
                              "gravity = 0 -9.81\n"
                              "[fluid]\nparticle_spacing = 0.02\nkernel_radius = 0.06\n"
                              "gas_stiffness = 100\nviscosity = 0.5\nartificial_viscosity = 1\n"
                              "[block]\nmin = 0 0\nmax = 0.4 0.4\n"
                              "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 0.4 0.8\n",
                              &sc);
    int n0 = s->P.n;
    char err[512];
    assert_int_equal(sph_advance(s, 3.0, err, sizeof err), 0);
    assert_int_equal(s->P.n, n0); /* nothing leaked */
    for (int i = 0; i < s->P.n; i++) {
        assert_true(s->P.x[i] > -1e-9 && s->P.x[i] < 0.4 + 1e-9);
        assert_true(s->P.y[i] > -1e-9 && s->P.y[i] < 0.8);
    }
    assert_int_equal(sph_update_density(s), 0);
    double area = 0.4, H = n0 * s->prm.mass / s->prm.rho0 / area; /* volume / width */
    /* least squares p = a + b y over particles away from the side walls and
     * the free surface */
    double sy = 0, sp = 0, syy = 0, syp = 0;
    int m = 0;
    for (int i = 0; i < s->P.n; i++) {
        double x = s->P.x[i], y = s->P.y[i];
        if (x < 0.1 || x > 0.3 || y > H - 0.08)
            continue;
        sy += y, sp += s->P.p[i], syy += y * y, syp += y * s->P.p[i];
        m++;
    }
    double b = (m * syp - sy * sp) / (m * syy - sy * sy), a = (sp - b * sy) / m;
    double rg = s->prm.rho0 * 9.81;
    print_message("    %d particles fitted: slope %.1f Pa/m (rho0 g = %.1f), p(0) = %.1f Pa "
                  "(rho0 g H = %.1f, H = %.4f m)\n",
                  m, -b, rg, a, rg * H, H);
    assert_true(m > 50);
    assert_double_equal(-b, rg, 0.05 * rg);
    assert_double_equal(a, rg * H, 0.05 * rg * H);
    sph_destroy(s);
}

static void test_sloshing_loses_nothing(void **state)
{
    (void)state;
    struct scene sc;
    struct sph *s = scene_sim("[scene]\nname = slosh\nkind = sph\ndim = 2\nduration = 1\n"
                              "[fluid]\nparticle_spacing = 0.02\nkernel_radius = 0.06\n"
                              "gas_stiffness = 2000\n"
                              "[block]\nmin = 0 0\nmax = 0.5 0.3\nvelocity = 1.5 0\n"
                              "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 1 0.6\n"
                              "restitution = 0.3\n",
                              &sc);
    int n0 = s->P.n;
    char err[512];
    assert_int_equal(sph_advance(s, 0.5, err, sizeof err), 0);
    assert_int_equal(s->P.n, n0);
    assert_int_equal(s->removed_domain, 0);
    for (int i = 0; i < s->P.n; i++)
        assert_true(s->P.x[i] >= 0 && s->P.x[i] <= 1 && s->P.y[i] >= 0);
    sph_destroy(s);
}

static const char *tank_scene =
    "[scene]\nname = tank\nkind = sph\ndim = 2\nduration = 1\n"
    "[fluid]\nparticle_spacing = 0.02\nkernel_radius = 0.06\ngas_stiffness = 1000\n"
    "artificial_viscosity = 0.02\n"
    "[tank]\nopen_at = %s\n"
    "[block]\nmin = 0 0\nmax = 0.3 0.4\n"
    "[collider]\nshape = tank\nmin = 0 0\nmax = 0.3 0.6\norifice_diameter = 0.08\n"
    "orifice_height = 0.06\norifice_wall = +x\n"
    "[domain]\nmin = -0.1 -0.3\nmax = 1.5 0.7\n";

static void test_tank_orifice(void **state)
{
    (void)state;
    char text[2048];
    char err[512];
    struct scene sc;
    /* Orifice closed the whole time: nothing leaves. */
    snprintf(text, sizeof text, tank_scene, "10");
    struct sph *s = scene_sim(text, &sc);
    int n0 = s->P.n;
    int rc = sph_advance(s, 0.3, err, sizeof err);
    if (rc)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
    for (int i = 0; i < s->P.n; i++)
        if (!(s->P.x[i] < 0.3 + 1e-9)) {
            print_error("particle %d at (%.6g, %.6g) outside the closed tank\n", s->P.id[i],
                        s->P.x[i], s->P.y[i]);
            fail();
        }
    assert_int_equal(s->P.n, n0);
    sph_destroy(s);
    /* Open: particles leave, and only through the orifice: every particle
     * outside the cavity is beyond the +x wall, and was at the orifice's
     * height when it crossed the wall. */
    snprintf(text, sizeof text, tank_scene, "0");
    s = scene_sim(text, &sc);
    const struct collider *c = &s->col[0];
    int out = 0;
    for (int k = 0; k < 40; k++) {
        assert_int_equal(sph_advance(s, 0.01 * (k + 1), err, sizeof err), 0);
        for (int i = 0; i < s->P.n; i++) {
            double x = s->P.x[i], y = s->P.y[i];
            assert_true(x > -1e-9);       /* never through the -x wall */
            assert_true(y > -c->wall - 1e-9 || x > 0.3 + c->wall); /* nor the floor */
            if (x > 0.3 && x < 0.3 + c->wall) /* inside the wall: in the hole */
                assert_true(fabs(y - c->orifice_y) < c->orifice_r + s->prm.radius + 1e-9);
        }
    }
    for (int i = 0; i < s->P.n; i++)
        out += s->P.x[i] > 0.3 + c->wall;
    print_message("    %d of %d particles left through the orifice in 0.4 s\n", out, n0);
    assert_true(out > 10);
    sph_destroy(s);
}

static void test_instability_detected(void **state)
{
    (void)state;
    struct scene sc;
    struct sph *s = scene_sim("[scene]\nname = boom\nkind = sph\ndim = 2\nduration = 1\n"
                              "[fluid]\nparticle_spacing = 0.01\nkernel_radius = 0.03\n"
                              "gas_stiffness = 20000\ndt = 0.01\n"
                              "[block]\nmin = 0 0\nmax = 0.3 0.3\n"
                              "[collider]\nshape = box\ninside = true\nmin = 0 0\nmax = 1 1\n",
                              &sc);
    char err[512] = "";
    int rc = sph_advance(s, 1.0, err, sizeof err);
    print_message("    %s\n", err);
    assert_int_equal(rc, -1);
    assert_non_null(strstr(err, "unstable at t = "));
    assert_non_null(strstr(err, "step "));
    assert_non_null(strstr(err, "particle "));
    assert_non_null(strstr(err, "fixed dt = 0.01 s exceeds the CFL limit"));
    sph_destroy(s);
}

static void expect_scene_error(const char *text, const char *frag)
{
    char path[256];
    write_temp(path, sizeof path, ".scene", text);
    struct scene sc;
    struct scene_error err;
    int rc = scene_load(&sc, path, NULL, 0, &err);
    remove(path);
    if (rc == 0 || !strstr(err.msg, frag)) {
        print_error("expected \"%s\", got \"%s\"\n", frag, rc ? err.msg : "(no error)");
        fail();
    }
}

static void test_scene_errors(void **state)
{
    (void)state;
    const char *head = "[scene]\nname = e\nkind = sph\ndim = 2\nduration = 1\n"
                       "[fluid]\nparticle_spacing = 0.01\n"
                       "[block]\nmin = 0 0\nmax = 0.3 0.3\n";
    char t[2048];
    snprintf(t, sizeof t, "%s[collider]\nshape = cube\n", head);
    expect_scene_error(t, ":12: collider.shape: expected one of plane | sphere | box | cylinder "
                          "| tank, got \"cube\"");
    snprintf(t, sizeof t, "%s[collider]\nshape = sphere\ncenter = 0 0\n", head);
    expect_scene_error(t, ":11: collider.radius: missing (required for shape = sphere)");
    snprintf(t, sizeof t, "%s[domain]\nmin = 0 0\nmax = 0.2 1\n", head);
    expect_scene_error(t, ":8: block: expected inside the domain");
    snprintf(t, sizeof t, "%s[collider]\nshape = box\nmin = 0 0 0\nmax = 1 1\n", head);
    expect_scene_error(t, ":13: collider.min: expected 2 numbers (dim = 2)");
    /* a component out of range is said as such, not as a miscount */
    snprintf(t, sizeof t, "%svelocity = 1e6 0\n", head);
    expect_scene_error(t, ":11: block.velocity: expected 2 numbers (dim = 2) in m/s, each >= "
                          "-10000 and <= 10000, got \"1e6 0\"");
    snprintf(t, sizeof t, "[scene]\nname = e\nkind = sph\nduration = 1\n[block]\nmin = 0 0 0\n"
                          "max = 1 1 1\n");
    expect_scene_error(t, "[fluid]: missing section");
    snprintf(t, sizeof t, "%s[block]\nmin = 0 0\nmax = 0.3 -0.3\n", head);
    expect_scene_error(t, ":11: block.max: expected each component above block.min");
    snprintf(t, sizeof t, "%s[fluid]\nviscosity = 1\n", head);
    expect_scene_error(t, "[fluid]: section given twice");
    snprintf(t, sizeof t, "%s[tank]\nside = 1\n", head);
    expect_scene_error(t, "tank.side: not used by kind = sph");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kernels),
        cmocka_unit_test(test_lattice_mass),
        cmocka_unit_test(test_density_statistics),
        cmocka_unit_test(test_viscosity_lattice_factor),
        cmocka_unit_test(test_grid_equals_brute),
        cmocka_unit_test(test_cell_faces),
        cmocka_unit_test(test_bounded_grid),
        cmocka_unit_test(test_momentum_conserved),
        cmocka_unit_test(test_brute_equals_grid_density),
        cmocka_unit_test(test_threads_bitwise),
        cmocka_unit_test(test_collider_responses),
        cmocka_unit_test(test_hydrostatic_column),
        cmocka_unit_test(test_sloshing_loses_nothing),
        cmocka_unit_test(test_tank_orifice),
        cmocka_unit_test(test_instability_detected),
        cmocka_unit_test(test_scene_errors),
        cmocka_unit_test(test_spray_fraction),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
