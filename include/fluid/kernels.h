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
