/*
 * record.c - CSV time series and JSON summaries.
 */
#include "fluid/record.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/util.h"

struct record_series *record_series_create(int ncols, const char *const *names)
{
    struct record_series *ts = fluid_alloc(1, sizeof *ts, "time series");
    if (!ts)
        return NULL;
    ts->ncols = ncols;
    ts->names = fluid_alloc((size_t)ncols, sizeof *ts->names, "time series names");
    if (!ts->names) {
        free(ts);
        return NULL;
    }
    for (int i = 0; i < ncols; i++)
        ts->names[i] = names[i];
    return ts;
}

void record_series_destroy(struct record_series *ts)
{
    if (!ts)
        return;
    free(ts->names);
    free(ts->data);
    free(ts);
}

int record_series_add(struct record_series *ts, const double *row)
{
    if (ts->rows == ts->cap) {
        int cap = ts->cap ? 2 * ts->cap : 256;
        double *d = realloc(ts->data, (size_t)cap * (size_t)ts->ncols * sizeof *d);
        if (!d) {
            fprintf(stderr, "fluid: out of memory growing the time series\n");
            return -1;
        }
        ts->data = d;
        ts->cap = cap;
    }
    memcpy(ts->data + (size_t)ts->rows * (size_t)ts->ncols, row, (size_t)ts->ncols * sizeof *row);
    ts->rows++;
    return 0;
}

int record_series_column(const struct record_series *ts, const char *name)
{
    for (int i = 0; i < ts->ncols; i++)
        if (strcmp(ts->names[i], name) == 0)
            return i;
    return -1;
}

double record_series_get(const struct record_series *ts, int row, int col)
{
    return ts->data[(size_t)row * (size_t)ts->ncols + (size_t)col];
}

int record_series_write_csv(const struct record_series *ts, const char *path)
{
    struct util_file f;
    if (util_file_open(&f, path))
        return -1;
    for (int c = 0; c < ts->ncols; c++)
        fprintf(f.fp, "%s%s", c ? "," : "", ts->names[c]);
    fputc('\n', f.fp);
    for (int r = 0; r < ts->rows; r++) {
        for (int c = 0; c < ts->ncols; c++) {
            double v = record_series_get(ts, r, c);
            char num[UTIL_DOUBLE_CHARS];
            if (isfinite(v))
                fprintf(f.fp, "%s%s", c ? "," : "", util_fmt_double(num, sizeof num, v));
            else
                fprintf(f.fp, "%s", c ? "," : ""); /* empty field: no value */
        }
        fputc('\n', f.fp);
    }
    return util_file_commit(&f);
}

int record_write_json(const cJSON *root, const char *path)
{
    /* Numbers were added as shortest round-trip text by record_json_add. */
    char *text = cJSON_Print(root);
    if (!text) {
        fprintf(stderr, "fluid: out of memory printing %s\n", path);
        return -1;
    }
    struct util_file f;
    if (util_file_open(&f, path)) {
        free(text);
        return -1;
    }
    f.durable = 1; /* the summary says how the run ended: it must survive a crash */
    fputs(text, f.fp);
    fputc('\n', f.fp);
    free(text);
    return util_file_commit(&f);
}

cJSON *record_json_add(cJSON *obj, const char *name, double v)
{
    if (!isfinite(v))
        return cJSON_AddNullToObject(obj, name);
    char buf[UTIL_DOUBLE_CHARS];
    return cJSON_AddRawToObject(obj, name, util_fmt_double(buf, sizeof buf, v));
}
