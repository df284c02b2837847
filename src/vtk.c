/*
 * vtk.c - VTK XML particle files and the .pvd collection.
 */
#include "fluid/vtk.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/util.h"

struct vtk_series {
    char dir[700], pvd[760];
    int frames, cap;
    double *times;
};

struct vtk_series *vtk_series_open(const char *outdir)
{
    struct vtk_series *v = fluid_alloc(1, sizeof *v, "vtk series");
    if (!v)
        return NULL;
    if (util_path(v->dir, sizeof v->dir, "%s/vtk", outdir) ||
        util_path(v->pvd, sizeof v->pvd, "%s/particles.pvd", outdir) || util_mkdirs(v->dir)) {
        fprintf(stderr, "fluid: cannot create %s/vtk\n", outdir);
        free(v);
        return NULL;
    }
    return v;
}

static int write_pvd(const struct vtk_series *v)
{
    struct util_file f;
    if (util_file_open(&f, v->pvd))
        return -1;
    fprintf(f.fp, "<?xml version=\"1.0\"?>\n"
                  "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                  "  <Collection>\n");
    for (int i = 0; i < v->frames; i++)
        fprintf(f.fp, "    <DataSet timestep=\"%.17g\" group=\"\" part=\"0\" "
                      "file=\"vtk/particles_%05d.vtu\"/>\n",
                v->times[i], i);
    fprintf(f.fp, "  </Collection>\n</VTKFile>\n");
    return util_file_commit(&f);
}

/* One named array: the fluid's n values of a (or zeros), then nb zeros. */
static void scalar_array(FILE *fp, const char *name, const double *a, int n, int nb)
{
    fprintf(fp, "        <DataArray type=\"Float64\" Name=\"%s\" format=\"ascii\">\n", name);
    for (int i = 0; i < n; i++)
        fprintf(fp, "%.9g\n", a[i]);
    for (int i = 0; i < nb; i++)
        fputs("0\n", fp);
    fprintf(fp, "        </DataArray>\n");
}

int vtk_series_write(struct vtk_series *v, const struct vtk_frame *fr)
{
    char path[800];
    if (util_path(path, sizeof path, "%s/particles_%05d.vtu", v->dir, v->frames))
        return -1;
    struct util_file f;
    if (util_file_open(&f, path))
        return -1;
    FILE *fp = f.fp;
    int n = fr->n, nb = fr->nb > 0 ? fr->nb : 0, all = n + nb;
    fprintf(fp, "<?xml version=\"1.0\"?>\n"
                "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                "  <UnstructuredGrid>\n"
                "    <Piece NumberOfPoints=\"%d\" NumberOfCells=\"%d\">\n"
                "      <Points>\n"
                "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
            all, all);
    for (int i = 0; i < n; i++)
        fprintf(fp, "%.9g %.9g %.9g\n", fr->x[i], fr->y[i], fr->z[i]);
    for (int i = 0; i < nb; i++)
        fprintf(fp, "%.9g %.9g %.9g\n", fr->bx[i], fr->by[i], fr->bz[i]);
    fprintf(fp, "        </DataArray>\n      </Points>\n      <Cells>\n"
                "        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n");
    for (int i = 0; i < all; i++)
        fprintf(fp, "%d\n", i);
    fprintf(fp, "        </DataArray>\n"
                "        <DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n");
    for (int i = 0; i < all; i++)
        fprintf(fp, "%d\n", i + 1);
    fprintf(fp, "        </DataArray>\n"
                "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for (int i = 0; i < all; i++)
        fputs("1\n", fp); /* VTK_VERTEX */
    fprintf(fp, "        </DataArray>\n      </Cells>\n"
                "      <PointData Scalars=\"density\" Vectors=\"velocity\">\n"
                "        <DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" "
                "format=\"ascii\">\n");
    for (int i = 0; i < n; i++)
        fprintf(fp, "%.9g %.9g %.9g\n", fr->vx[i], fr->vy[i], fr->vz[i]);
    for (int i = 0; i < nb; i++)
        fputs("0 0 0\n", fp);
    fprintf(fp, "        </DataArray>\n");
    scalar_array(fp, "density", fr->rho, n, nb);
    scalar_array(fp, "pressure", fr->p, n, nb);
    fprintf(fp, "        <DataArray type=\"Int32\" Name=\"id\" format=\"ascii\">\n");
    for (int i = 0; i < n; i++)
        fprintf(fp, "%d\n", fr->id[i]);
    for (int i = 0; i < nb; i++)
        fputs("-1\n", fp);
    fprintf(fp, "        </DataArray>\n"
                "        <DataArray type=\"UInt8\" Name=\"boundary\" format=\"ascii\">\n");
    for (int i = 0; i < all; i++)
        fputs(i < n ? "0\n" : "1\n", fp);
    fprintf(fp, "        </DataArray>\n      </PointData>\n    </Piece>\n"
                "  </UnstructuredGrid>\n</VTKFile>\n");
    if (util_file_commit(&f))
        return -1;
    if (v->frames == v->cap) {
        int cap = v->cap ? 2 * v->cap : 64;
        double *t = realloc(v->times, (size_t)cap * sizeof *t);
        if (!t)
            return -1;
        v->times = t;
        v->cap = cap;
    }
    v->times[v->frames++] = fr->t;
    return write_pvd(v);
}

void vtk_series_close(struct vtk_series *v)
{
    if (!v)
        return;
    free(v->times);
    free(v);
}
