/*
 * vtk.h - particle files for ParaView: one VTK XML UnstructuredGrid
 * (vtk/particles_NNNNN.vtu: points as VTK_VERTEX cells, with velocity,
 * density and pressure) per frame, and a particles.pvd collection naming
 * each file with its simulated time, so ParaView opens the run as one time
 * series.  Files are ASCII and written atomically; the .pvd is rewritten
 * after every frame so it is complete even if the run stops.
 */
#ifndef FLUID_VTK_H
#define FLUID_VTK_H

struct sph;
struct vtk_series;

/* Create <outdir>/vtk/ and start a series. NULL on failure. */
struct vtk_series *vtk_series_open(const char *outdir);
/* Write the current particles as the next frame. 0 on success. */
int vtk_series_write(struct vtk_series *v, const struct sph *s);
void vtk_series_close(struct vtk_series *v);

#endif
