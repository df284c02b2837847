/*
 * kernels.h - the SPH smoothing kernels of Mueller, Charypar and Gross,
 * "Particle-based fluid simulation for interactive applications" (SCA 2003),
 * in 2D and 3D, as static inline functions.
 *
 * h is the support radius: every kernel is 0 for r >= h.  With r = |x_i - x_j|:
 *
 *   W_poly6(r)      = C6 (h^2 - r^2)^3           density         (eq. 20)
 *   grad W_spiky    = -Cs (h - r)^2 r_hat         pressure force  (eq. 21)
 *   lap W_visc(r)   = Cv (h - r)                  viscosity force (eq. 22)
 *
 * with the normalisation constants (int W dV = 1 over the support):
 *
 *              3D                 2D
 *   C6   315 / (64 pi h^9)    4 / (pi h^8)
 *   Cs    45 / (pi h^6)      30 / (pi h^5)     (spiky: 15/(pi h^6), 10/(pi h^5)
 *                                                times its exponent 3)
 *   Cv    45 / (pi h^6)      40 / (pi h^5)
 *
 * The 2D constants follow from the same profiles normalised over a disc.
 * The spiky kernel itself, W_spiky = (Cs/3) (h - r)^3, is kept for tests of
 * its gradient.
 */
#ifndef FLUID_KERNELS_H
#define FLUID_KERNELS_H

#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

struct kernel {
    int dim;
    double h, h2;
    double c_cubic;      /* sigma of the cubic spline (support h) */
    double c_poly6; /* C6 */
    double c_spiky; /* Cs: magnitude factor of grad W_spiky */
    double c_visc;  /* Cv */
};

static inline struct kernel kernel_make(int dim, double h)
{
    struct kernel k;
    k.dim = dim;
    k.h = h;
    k.h2 = h * h;
    k.c_cubic = dim == 3 ? 8.0 / (M_PI * h * h * h) : 40.0 / (7.0 * M_PI * h * h);
    if (dim == 3) {
        k.c_poly6 = 315.0 / (64.0 * M_PI * pow(h, 9));
        k.c_spiky = 45.0 / (M_PI * pow(h, 6));
        k.c_visc = 45.0 / (M_PI * pow(h, 6));
    } else {
        k.c_poly6 = 4.0 / (M_PI * pow(h, 8));
        k.c_spiky = 30.0 / (M_PI * pow(h, 5));
        k.c_visc = 40.0 / (M_PI * pow(h, 5));
    }
    return k;
}

/* W_poly6 from r^2 (no square root needed). */
static inline double kernel_poly6(const struct kernel *k, double r2)
{
    if (r2 >= k->h2)
        return 0.0;
    double d = k->h2 - r2;
    return k->c_poly6 * d * d * d;
}

/* |grad W_poly6| / r from r^2: multiply by x_i - x_j to get grad W_poly6 =
 * -6 C6 (h^2 - r^2)^2 (x_i - x_j).  The gradient of the density kernel: the
 * walls' push and DFSPH's pressure solve use it, so that they move the
 * density that is summed. */
static inline double kernel_poly6_grad_over_r(const struct kernel *k, double r2)
{
    if (r2 >= k->h2)
        return 0.0;
    double d = k->h2 - r2;
    return -6.0 * k->c_poly6 * d * d;
}

/* The cubic spline of Monaghan ("Smoothed particle hydrodynamics", Annu.
 * Rev. Astron. Astrophys. 30, 1992) with support h, q = r / h, as written by
 * Koschier et al. ("Smoothed particle hydrodynamics techniques for the
 * physics based simulation of fluids and solids", Eurographics tutorial
 * 2019, eq. 4):
 *   W = sigma (6 q^3 - 6 q^2 + 1)   q <= 1/2
 *   W = sigma 2 (1 - q)^3           1/2 < q <= 1
 * sigma = 8 / (pi h^3) in 3D, 40 / (7 pi h^2) in 2D.  Its gradient does not
 * vanish near r = 0 like poly6's, so particles do not pair: DFSPH uses it
 * for its density and its pressure. */
static inline double kernel_cubic_unit(const struct kernel *k, double r2)
{
    if (r2 >= k->h2)
        return 0.0;
    double q = sqrt(r2) / k->h;
    if (q <= 0.5)
        return 6.0 * q * q * (q - 1.0) + 1.0;
    double u = 1.0 - q;
    return 2.0 * u * u * u;
}

static inline double kernel_cubic(const struct kernel *k, double r2)
{
    return k->c_cubic * kernel_cubic_unit(k, r2);
}

/* |grad W_cubic| / r (negative): times x_i - x_j gives the gradient; 0 at r = 0. */
static inline double kernel_cubic_grad_over_r(const struct kernel *k, double r2)
{
    if (r2 >= k->h2 || r2 <= 0)
        return 0.0;
    double r = sqrt(r2), q = r / k->h, d;
    if (q <= 0.5)
        d = q * (18.0 * q - 12.0);
    else
        d = -6.0 * (1.0 - q) * (1.0 - q);
    return k->c_cubic * d / (k->h * r);
}

/* The spiky kernel W_spiky(r) = (Cs / 3) (h - r)^3. */
static inline double kernel_spiky(const struct kernel *k, double r)
{
    if (r >= k->h)
        return 0.0;
    double d = k->h - r;
    return k->c_spiky / 3.0 * d * d * d;
}

/* |grad W_spiky| / r: multiply by the vector x_i - x_j to get the gradient
 * -Cs (h - r)^2 r_hat.  0 at r = 0 (the gradient direction is undefined
 * there; coincident particles exert no pressure force on each other). */
static inline double kernel_spiky_grad_over_r(const struct kernel *k, double r)
{
    if (r >= k->h || r <= 0.0)
        return 0.0;
    double d = k->h - r;
    return -k->c_spiky * d * d / r;
}

/* Laplacian of the viscosity kernel, Cv (h - r): positive inside the support. */
static inline double kernel_visc_lap(const struct kernel *k, double r)
{
    if (r >= k->h)
        return 0.0;
    return k->c_visc * (k->h - r);
}

#endif
