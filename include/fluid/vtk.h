/*
 * vtk.h - particle files for ParaView: one VTK XML UnstructuredGrid
 * (vtk/particles_NNNNN.vtu: points as VTK_VERTEX cells, with velocity,
 * density and pressure) per frame, and a particles.pvd collection naming
 * each file with its simulated time, so ParaView opens the run as one time
 * series.  Files are ASCII (the default, readable as text) or binary (raw
 * appended data, Float32 values; measured about 2.5x smaller), and written
 * atomically; the .pvd is rewritten after every frame so it is complete even
 * if the run stops.
 *
 * The static boundary particles follow the fluid's points in the same piece,
 * with the array `boundary` = 1 (0 for fluid), zero velocity, density and
 * pressure and id -1, so ParaView can show or threshold them away.
 */
#ifndef FLUID_VTK_H
#define FLUID_VTK_H

struct vtk_series;

/* One frame: plain arrays (the writer does not know the solver). */
struct vtk_frame {
    double t;  /* s */
    int n;     /* fluid particles */
    const double *x, *y, *z, *vx, *vy, *vz, *rho, *p;
    const int *id;
    int nb;    /* boundary particles (may be 0) */
    const double *bx, *by, *bz;
};

enum vtk_format { VTK_ASCII, VTK_BINARY };

/* Create <outdir>/vtk/ and start a series. NULL on failure. */
struct vtk_series *vtk_series_open(const char *outdir, enum vtk_format format);
/* Write a frame as the next file of the series. 0 on success. */
int vtk_series_write(struct vtk_series *v, const struct vtk_frame *f);
void vtk_series_close(struct vtk_series *v);

/* For checkpoints: the frames written so far and their times; restore
 * continues a series after them (the .pvd is rewritten with the next frame). */
int vtk_series_frames(const struct vtk_series *v, const double **times);
int vtk_series_restore(struct vtk_series *v, int frames, const double *times);

#endif
