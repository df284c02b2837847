/*
 * dambreak.c - the surge front of a collapsing column against experiments
 * (see dambreak.h).
 *
 * Data (Z = front / L against T = t sqrt(2 g / L), column height 2L):
 *   J. C. Martin and W. J. Moyce, "An experimental study of the collapse of
 *   liquid columns on a rigid horizontal plane", Phil. Trans. R. Soc.
 *   London A 244 (1952) 312-324, fig. 3, n^2 = 2, a = 2.25 in;
 *   S. Koshizuka and Y. Oka, "Moving-particle semi-implicit method for
 *   fragmentation of incompressible fluid", Nucl. Sci. Eng. 123 (1996)
 *   421-434, the experiment of their fig. 4 (L = 0.146 m).
 * Both as digitised for PySPH (pysph/examples/db_exp_data.py, BSD
 * licence), not re-digitised here.
 */
#include "fluid/dambreak.h"

#include <math.h>
#include <stdio.h>

#include "fluid/collider.h"
#include "fluid/scene.h"

static const double ko_T[] = {0.0, 0.381, 0.769, 1.153, 1.537, 1.935, 2.323, 2.719, 3.096};
static const double ko_Z[] = {1.000, 1.111, 1.252, 1.505, 1.892, 2.241, 2.615, 3.003, 3.624};

static const double mm_T[] = {0.832, 1.219, 1.997, 2.547, 3.345, 4.034, 4.418, 5.091,
                              5.685, 6.306, 6.822, 7.439, 8.031, 8.633, 9.237};
static const double mm_Z[] = {1.217, 1.474, 2.292, 2.995, 4.134, 4.944,  5.881,  6.980,
                              7.945, 8.966, 9.986, 10.963, 11.977, 13.005, 13.970};

int dambreak_points(int which, const double **T, const double **Z)
{
    if (which == DAMBREAK_KOSHIZUKA_OKA) {
        *T = ko_T, *Z = ko_Z;
        return (int)(sizeof ko_T / sizeof ko_T[0]);
    }
    *T = mm_T, *Z = mm_Z;
    return (int)(sizeof mm_T / sizeof mm_T[0]);
}

const char *dambreak_name(int which)
{
    return which == DAMBREAK_KOSHIZUKA_OKA ? "Koshizuka and Oka (1996)" : "Martin and Moyce (1952)";
}

/* Linear interpolation of y(x) at xq (x ascending); NAN outside. */
static double interp(const double *x, const double *y, int n, double xq)
{
    if (n < 2 || xq < x[0] || xq > x[n - 1])
        return NAN;
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (x[mid] <= xq)
            lo = mid;
        else
            hi = mid;
    }
    double w = x[hi] > x[lo] ? (xq - x[lo]) / (x[hi] - x[lo]) : 0.0;
    return y[lo] + w * (y[hi] - y[lo]);
}

double dambreak_front_error(int which, const double *t, const double *front, int n, double x0,
                            double L, double g, double shift, double z_max, int *used)
{
    const double *T, *Z;
    int m = dambreak_points(which, &T, &Z);
    double scale = sqrt(2 * g / L), sum = 0;
    *used = 0;
    for (int k = 0; k < m; k++) {
        if (!(T[k] > 0) || Z[k] > z_max)
            continue;
        double ts = (T[k] - shift) / scale; /* the simulation's time for this point */
        double f = interp(t, front, n, ts);
        if (isnan(f))
            continue;
        double zs = (f - x0) / L;
        sum += fabs(zs - Z[k]) / Z[k];
        (*used)++;
    }
    return *used ? sum / *used : NAN;
}

int dambreak_geometry(const struct scene *sc, struct dambreak_geometry *geo, char *err,
                      size_t cap)
{
    if (sc->nblocks < 1 || !(sc->scene.gravity[1] < 0)) {
        snprintf(err, cap, "%s: [verify] case = dam_break: expected a [block] (the column) and "
                           "gravity along -y",
                 sc->path);
        return -1;
    }
    const struct scene_block *b = &sc->blocks[0];
    geo->x0 = b->min[0];
    geo->L = b->max[0] - b->min[0];
    geo->H = b->max[1] - b->min[1];
    geo->g = -sc->scene.gravity[1];
    geo->z_max = HUGE_VAL;
    for (int c = 0; c < sc->ncolliders; c++) {
        const struct scene_collider *k = &sc->colliders[c];
        if (k->shape == SHAPE_BOX && k->inside)
            geo->z_max = 0.95 * (k->max[0] - geo->x0) / geo->L;
    }
    return 0;
}

void dambreak_front_errors(const struct dambreak_geometry *geo, const double *t,
                           const double *front, int n, double err[3], int used[3])
{
    for (int k = 0; k < 3; k++)
        err[k] = dambreak_front_error(k == 0 ? DAMBREAK_KOSHIZUKA_OKA : DAMBREAK_MARTIN_MOYCE, t,
                                      front, n, geo->x0, geo->L, geo->g,
                                      k == 2 ? DAMBREAK_MM_LEAD : 0.0, geo->z_max, &used[k]);
}
