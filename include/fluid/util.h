/*
 * util.h - the few helpers every module shares: checked allocation, error
 * text, wall-clock time, files that appear only when complete, and a
 * bracketed root.
 *
 * Invariants: fluid_alloc never returns a buffer smaller than n * size (it
 * refuses the overflow instead); an output written through util_file_* is
 * either the complete new file or absent.
 */
#ifndef FLUID_UTIL_H
#define FLUID_UTIL_H

#include <stddef.h>
#include <stdio.h>

#define FLUID_VERSION "0.3.0"

/* Allocate n * size zeroed bytes, refusing n * size overflow.  On failure it
 * prints "fluid: out of memory allocating <what> (N bytes)" and returns NULL;
 * callers return an error status, they never abort. */
void *fluid_alloc(size_t n, size_t size, const char *what);

/* Monotonic wall-clock seconds. */
double util_now(void);

/* A file written under a unique hidden temporary next to <path>
 * (".<name>.XXXXXX.tmp", created O_EXCL | O_NOFOLLOW) and renamed to <path>
 * by util_file_commit; util_file_abort removes the temporary. */
struct util_file {
    FILE *fp;
    char path[1024];
    char tmp[1100];
    int slot;    /* signals_track slot of tmp */
    int durable; /* set before commit: fsync the file and its folder */
};
int util_file_open(struct util_file *f, const char *path);
int util_file_commit(struct util_file *f);
void util_file_abort(struct util_file *f);

/* Create a unique temporary next to path (".<name>.XXXXXX.tmp", O_EXCL |
 * O_NOFOLLOW, mode 0644), registered for removal on an emergency exit.
 * Returns the open descriptor (tmp filled, *slot set) or -1. */
int util_temp_next_to(const char *path, char *tmp, size_t cap, int *slot);

/* fsync the folder that holds path (after a rename into it). */
void util_sync_dir(const char *path);

/* The shortest text that strtod reads back to exactly v (%g style, at most
 * 17 significant digits: 9.81, 0.0004, 0.1 + 0.2 = 0.30000000000000004);
 * -0 is written as 0.  buf needs UTIL_DOUBLE_CHARS bytes.  Returns buf. */
#define UTIL_DOUBLE_CHARS 32
char *util_fmt_double(char *buf, size_t cap, double v);

/* The root of f in [lo, hi] by GSL's Brent solver, to |hi - lo| <= epsabs
 * + epsrel |x|, in at most maxit iterations; *root is its last estimate.
 * Returns a GSL status: GSL_SUCCESS, GSL_EINVAL (f(lo) and f(hi) of the same
 * sign), GSL_EMAXITER, GSL_ENOMEM or the solver's own. */
struct gsl_function_struct;
int util_root_brent(struct gsl_function_struct *f, double lo, double hi, double epsabs,
                    double epsrel, int maxit, double *root);

/* mkdir -p; 0 on success. */
int util_mkdirs(const char *path);

/* snprintf into dst that reports truncation as an error (returns -1). */
int util_path(char *dst, size_t cap, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
