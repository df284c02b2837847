/*
 * vtk.c - VTK XML particle files and the .pvd collection.
 *
 * Both formats write the same arrays through one emitter: ASCII (the
 * default; Float64 printed with 9 significant digits) or binary, with every
 * array in one raw <AppendedData> block after the XML, compressed with zlib
 * (VTK's "appended raw" encoding with vtkZLibDataCompressor: per array a
 * UInt64 header [blocks = 1, block size, last block size, compressed size],
 * then the deflated values in the host's byte order, declared in
 * byte_order).  Binary floats are Float32: %.9g, which the ASCII file
 * prints, round-trips a float exactly, so both carry the same values.
 */
#include "fluid/vtk.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <zlib.h>

#include "fluid/util.h"

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
#define VTK_BYTE_ORDER "BigEndian"
#else
#define VTK_BYTE_ORDER "LittleEndian"
#endif

struct vtk_series {
    char dir[700], pvd[760];
    int binary;
    int frames, cap;
    double *times;
};

struct vtk_series *vtk_series_open(const char *outdir, enum vtk_format format)
{
    struct vtk_series *v = fluid_alloc(1, sizeof *v, "vtk series");
    if (!v)
        return NULL;
    v->binary = format == VTK_BINARY;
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
                  "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"" VTK_BYTE_ORDER "\">\n"
                  "  <Collection>\n");
    for (int i = 0; i < v->frames; i++) {
        char t[UTIL_DOUBLE_CHARS];
        fprintf(f.fp, "    <DataSet timestep=\"%s\" group=\"\" part=\"0\" "
                      "file=\"vtk/particles_%05d.vtu\"/>\n",
                util_fmt_double(t, sizeof t, v->times[i]), i);
    }
    fprintf(f.fp, "  </Collection>\n</VTKFile>\n");
    return util_file_commit(&f);
}

/* One array of a frame: count tuples of ncomp values, as doubles or ints. */
enum col_type { COL_REAL, COL_INT32, COL_UINT8 };
struct column {
    const char *name; /* NULL: no Name attribute */
    enum col_type type;
    int ncomp;
    double *d;  /* COL_REAL */
    int32_t *i; /* COL_INT32, COL_UINT8 */
    unsigned char *blob; /* binary: header + deflated values */
    size_t blob_len;
};

#define VTK_MAX_COLUMNS 12
struct writer {
    FILE *fp;
    int binary;
    size_t count; /* tuples per array */
    size_t offset;
    const struct column *appended[VTK_MAX_COLUMNS];
    int nappended;
};

static size_t elem_bytes(const struct writer *w, enum col_type t)
{
    return t == COL_REAL ? (w->binary ? 4 : 8) : t == COL_INT32 ? 4 : 1;
}

static const char *type_name(const struct writer *w, enum col_type t)
{
    return t == COL_REAL ? (w->binary ? "Float32" : "Float64") : t == COL_INT32 ? "Int32" : "UInt8";
}

static void emit(struct writer *w, const struct column *c, const char *indent)
{
    fprintf(w->fp, "%s<DataArray type=\"%s\"", indent, type_name(w, c->type));
    if (c->name)
        fprintf(w->fp, " Name=\"%s\"", c->name);
    if (c->ncomp > 1)
        fprintf(w->fp, " NumberOfComponents=\"%d\"", c->ncomp);
    if (w->binary) {
        fprintf(w->fp, " format=\"appended\" offset=\"%zu\"/>\n", w->offset);
        w->offset += c->blob_len;
        w->appended[w->nappended++] = c;
        return;
    }
    fprintf(w->fp, " format=\"ascii\">\n");
    for (size_t t = 0; t < w->count; t++) {
        for (int k = 0; k < c->ncomp; k++) {
            size_t j = t * (size_t)c->ncomp + (size_t)k;
            if (c->type == COL_REAL)
                fprintf(w->fp, "%s%.9g", k ? " " : "", c->d[j]);
            else
                fprintf(w->fp, "%s%d", k ? " " : "", (int)c->i[j]);
        }
        fputc('\n', w->fp);
    }
    fprintf(w->fp, "%s</DataArray>\n", indent);
}

/* Binary: pack a column into its appended block (header + deflated values). */
static int pack(const struct writer *w, struct column *c)
{
    size_t n = w->count * (size_t)c->ncomp, eb = elem_bytes(w, c->type), bytes = n * eb;
    unsigned char *raw = fluid_alloc(bytes, 1, "vtk array");
    uLongf zlen = compressBound((uLong)bytes);
    const size_t head = 4 * sizeof(uint64_t);
    c->blob = raw ? fluid_alloc(head + zlen, 1, "vtk array") : NULL;
    if (!c->blob) {
        free(raw);
        return -1;
    }
    for (size_t j = 0; j < n; j++) {
        if (c->type == COL_REAL) {
            float f = (float)c->d[j];
            memcpy(raw + 4 * j, &f, 4);
        } else if (c->type == COL_INT32) {
            memcpy(raw + 4 * j, &c->i[j], 4);
        } else {
            raw[j] = (unsigned char)c->i[j];
        }
    }
    int zrc = compress2(c->blob + head, &zlen, raw, (uLong)bytes, 6);
    free(raw);
    if (zrc != Z_OK) {
        fprintf(stderr, "fluid: zlib could not compress a VTK array (%d)\n", zrc);
        return -1;
    }
    uint64_t h[4] = {1, bytes, bytes, zlen};
    memcpy(c->blob, h, sizeof h);
    c->blob_len = head + zlen;
    return 0;
}

static void write_appended(struct writer *w)
{
    if (!w->binary)
        return;
    fputs("  <AppendedData encoding=\"raw\">\n   _", w->fp);
    for (int a = 0; a < w->nappended; a++)
        fwrite(w->appended[a]->blob, 1, w->appended[a]->blob_len, w->fp);
    fputs("\n  </AppendedData>\n", w->fp);
}

/* Fill the columns of a frame: fluid particles, then boundary particles. */
static int frame_columns(const struct vtk_frame *fr, struct column *c)
{
    size_t n = (size_t)fr->n, nb = fr->nb > 0 ? (size_t)fr->nb : 0, all = n + nb;
    double *d = fluid_alloc(all * 8, sizeof *d, "vtk frame");
    int32_t *i = fluid_alloc(all * 5, sizeof *i, "vtk frame");
    if (!d || !i) {
        free(d);
        free(i);
        return -1;
    }
    c[0] = (struct column){NULL, COL_REAL, 3, d, NULL, NULL, 0}; /* points */
    c[1] = (struct column){"connectivity", COL_INT32, 1, NULL, i, NULL, 0};
    c[2] = (struct column){"offsets", COL_INT32, 1, NULL, i + all, NULL, 0};
    c[3] = (struct column){"types", COL_UINT8, 1, NULL, i + 2 * all, NULL, 0};
    c[4] = (struct column){"velocity", COL_REAL, 3, d + 3 * all, NULL, NULL, 0};
    c[5] = (struct column){"density", COL_REAL, 1, d + 6 * all, NULL, NULL, 0};
    c[6] = (struct column){"pressure", COL_REAL, 1, d + 7 * all, NULL, NULL, 0};
    c[7] = (struct column){"id", COL_INT32, 1, NULL, i + 3 * all, NULL, 0};
    c[8] = (struct column){"boundary", COL_UINT8, 1, NULL, i + 4 * all, NULL, 0};
    for (size_t j = 0; j < all; j++) {
        int fluid = j < n;
        size_t b = j - n;
        c[0].d[3 * j] = fluid ? fr->x[j] : fr->bx[b];
        c[0].d[3 * j + 1] = fluid ? fr->y[j] : fr->by[b];
        c[0].d[3 * j + 2] = fluid ? fr->z[j] : fr->bz[b];
        c[4].d[3 * j] = fluid ? fr->vx[j] : 0.0;
        c[4].d[3 * j + 1] = fluid ? fr->vy[j] : 0.0;
        c[4].d[3 * j + 2] = fluid ? fr->vz[j] : 0.0;
        c[5].d[j] = fluid ? fr->rho[j] : 0.0;
        c[6].d[j] = fluid ? fr->p[j] : 0.0;
        c[1].i[j] = (int32_t)j;
        c[2].i[j] = (int32_t)j + 1;
        c[3].i[j] = 1; /* VTK_VERTEX */
        c[7].i[j] = fluid ? fr->id[j] : -1;
        c[8].i[j] = fluid ? 0 : 1;
    }
    return 0;
}

static void free_columns(struct column *c, int n)
{
    free(c[0].d);
    free(c[1].i);
    for (int k = 0; k < n; k++)
        free(c[k].blob);
}

int vtk_series_write(struct vtk_series *v, const struct vtk_frame *fr)
{
    enum { NCOL = 9 };
    char path[800];
    if (util_path(path, sizeof path, "%s/particles_%05d.vtu", v->dir, v->frames))
        return -1;
    struct column c[NCOL];
    if (frame_columns(fr, c))
        return -1;
    size_t all = (size_t)fr->n + (size_t)(fr->nb > 0 ? fr->nb : 0);
    struct writer w = {.binary = v->binary, .count = all};
    for (int k = 0; k < NCOL && v->binary; k++)
        if (pack(&w, &c[k])) {
            free_columns(c, NCOL);
            return -1;
        }
    struct util_file f;
    if (util_file_open(&f, path)) {
        free_columns(c, NCOL);
        return -1;
    }
    w.fp = f.fp;
    const char *in = "        ";
    fprintf(w.fp, "<?xml version=\"1.0\"?>\n"
                  "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"" VTK_BYTE_ORDER
                  "\" header_type=\"UInt64\"%s>\n"
                  "  <UnstructuredGrid>\n"
                  "    <Piece NumberOfPoints=\"%zu\" NumberOfCells=\"%zu\">\n"
                  "      <Points>\n",
            v->binary ? " compressor=\"vtkZLibDataCompressor\"" : "", all, all);
    emit(&w, &c[0], in);
    fprintf(w.fp, "      </Points>\n      <Cells>\n");
    for (int k = 1; k <= 3; k++)
        emit(&w, &c[k], in);
    fprintf(w.fp, "      </Cells>\n"
                  "      <PointData Scalars=\"density\" Vectors=\"velocity\">\n");
    for (int k = 4; k < NCOL; k++)
        emit(&w, &c[k], in);
    fprintf(w.fp, "      </PointData>\n    </Piece>\n  </UnstructuredGrid>\n");
    write_appended(&w);
    fprintf(w.fp, "</VTKFile>\n");
    free_columns(c, NCOL);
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

int vtk_series_frames(const struct vtk_series *v, const double **times)
{
    *times = v ? v->times : NULL;
    return v ? v->frames : 0;
}

int vtk_series_restore(struct vtk_series *v, int frames, const double *times)
{
    if (frames < 0)
        return -1;
    double *t = frames ? malloc((size_t)frames * sizeof *t) : NULL;
    if (frames && !t)
        return -1;
    if (frames)
        memcpy(t, times, (size_t)frames * sizeof *t);
    free(v->times);
    v->times = t;
    v->frames = v->cap = frames;
    return 0;
}
