/*
 * record.h - the run's record files: timeseries.csv and summary.json.
 *
 * Numbers are written in the shortest text that reads back to the same
 * double (util_fmt_double: 9.81, not 9.8100000000000005), so a reader gets
 * the exact doubles back and a person can read them.  Both files are written under a temporary name and
 * renamed when complete (util_file_*).  summary.json is built with cJSON.
 */
#ifndef FLUID_RECORD_H
#define FLUID_RECORD_H

#include <stdio.h>

struct cJSON;

/* A column-major time series: ncols named columns, rows appended. */
struct record_series {
    int ncols;
    const char **names; /* borrowed, static strings */
    double *data;       /* rows * ncols, row major */
    int rows, cap;
};

struct record_series *record_series_create(int ncols, const char *const *names);
void record_series_destroy(struct record_series *ts);
/* Append one row of ncols values; -1 on allocation failure. */
int record_series_add(struct record_series *ts, const double *row);
/* Column index by name, -1 if absent. */
int record_series_column(const struct record_series *ts, const char *name);
double record_series_get(const struct record_series *ts, int row, int col);
/* Write header + rows as CSV (atomically). 0 on success. */
int record_series_write_csv(const struct record_series *ts, const char *path);

/* Add a number to a cJSON object as its shortest round-trip text (cJSON's
 * own printer accepts 15 digits when they match within one ulp, which is
 * not exact);
 * non-finite values become null.  Returns the item or NULL. */
struct cJSON *record_json_add(struct cJSON *obj, const char *name, double v);

/* Write a cJSON tree as pretty JSON (atomically).  Non-finite numbers are
 * written as null. 0 on success. */
int record_write_json(const struct cJSON *root, const char *path);

#endif
