/*
 * util.c - checked allocation, wall-clock time, atomic output files.
 */
#define _GNU_SOURCE /* mkostemps */
#include "fluid/util.h"

#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "fluid/signals.h"

void *fluid_alloc(size_t n, size_t size, const char *what)
{
    if (n == 0 || size == 0)
        n = size = 1;
    if (n > SIZE_MAX / size) {
        fprintf(stderr, "fluid: size overflow allocating %s (%zu x %zu bytes)\n", what, n, size);
        return NULL;
    }
    void *p = calloc(n, size);
    if (!p)
        fprintf(stderr, "fluid: out of memory allocating %s (%zu bytes)\n", what, n * size);
    return p;
}

double util_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int util_path(char *dst, size_t cap, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(dst, cap, fmt, ap);
    va_end(ap);
    return (n < 0 || (size_t)n >= cap) ? -1 : 0;
}

/* The temporary sits next to the target (same file system, so rename is
 * atomic), is hidden and ends in ".tmp" so it never looks like a finished
 * output, and has a unique name created with O_EXCL | O_NOFOLLOW: a symlink
 * planted in the output folder cannot redirect it, and two runs sharing a
 * folder do not write into each other's temporaries. */
int util_temp_next_to(const char *path, char *tmp, size_t cap, int *slot)
{
    const char *slash = strrchr(path, '/');
    int dirlen = slash ? (int)(slash - path + 1) : 0;
    const char *base = slash ? slash + 1 : path;
    *slot = -1;
    if (util_path(tmp, cap, "%.*s.%s.XXXXXX.tmp", dirlen, path, base)) {
        fprintf(stderr, "fluid: path too long: %s\n", path);
        tmp[0] = '\0';
        return -1;
    }
    int fd = mkostemps(tmp, 4, O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) {
        fprintf(stderr, "fluid: cannot write %s: %s\n", path, strerror(errno));
        tmp[0] = '\0';
        return -1;
    }
    (void)fchmod(fd, 0644); /* mkstemp makes 0600; outputs are for sharing */
    *slot = signals_track(tmp);
    return fd;
}

void util_sync_dir(const char *path)
{
    char dir[1100];
    const char *slash = strrchr(path, '/');
    if (util_path(dir, sizeof dir, "%.*s", slash ? (int)(slash - path) : 1,
                  slash ? path : "."))
        return;
    if (!dir[0])
        snprintf(dir, sizeof dir, "/");
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
        (void)fsync(fd);
        close(fd);
    }
}

int util_file_open(struct util_file *f, const char *path)
{
    memset(f, 0, sizeof *f);
    f->slot = -1;
    if (util_path(f->path, sizeof f->path, "%s", path)) {
        fprintf(stderr, "fluid: path too long: %s\n", path);
        return -1;
    }
    int fd = util_temp_next_to(path, f->tmp, sizeof f->tmp, &f->slot);
    if (fd < 0)
        return -1;
    f->fp = fdopen(fd, "wb");
    if (!f->fp) {
        fprintf(stderr, "fluid: cannot write %s: %s\n", path, strerror(errno));
        close(fd);
        remove(f->tmp);
        signals_untrack(f->slot);
        f->tmp[0] = '\0';
        return -1;
    }
    return 0;
}

int util_file_commit(struct util_file *f)
{
    int bad = ferror(f->fp);
    if (fflush(f->fp) != 0)
        bad = 1;
    int err = bad ? EIO : 0;
    if (!bad && f->durable && fsync(fileno(f->fp)) != 0) {
        bad = 1;
        err = errno;
    }
    if (fclose(f->fp) != 0 && !bad) {
        bad = 1;
        err = errno;
    }
    f->fp = NULL;
    if (bad) {
        fprintf(stderr, "fluid: error writing %s: %s\n", f->path, strerror(err ? err : EIO));
        remove(f->tmp);
        signals_untrack(f->slot);
        f->tmp[0] = '\0';
        return -1;
    }
    if (rename(f->tmp, f->path) != 0) {
        fprintf(stderr, "fluid: cannot rename %s to %s: %s\n", f->tmp, f->path, strerror(errno));
        remove(f->tmp);
        signals_untrack(f->slot);
        f->tmp[0] = '\0';
        return -1;
    }
    signals_untrack(f->slot);
    f->tmp[0] = '\0';
    if (f->durable)
        util_sync_dir(f->path);
    return 0;
}

void util_file_abort(struct util_file *f)
{
    if (f->fp)
        fclose(f->fp);
    f->fp = NULL;
    if (f->tmp[0])
        remove(f->tmp);
    signals_untrack(f->slot);
    f->tmp[0] = '\0';
}

char *util_fmt_double(char *buf, size_t cap, double v)
{
    char text[UTIL_DOUBLE_CHARS];
    if (v == 0.0) /* also -0: "-0" is noise in a results file */
        v = 0.0;
    if (!isfinite(v)) {
        snprintf(text, sizeof text, "%s", isnan(v) ? "nan" : v > 0 ? "inf" : "-inf");
    } else {
        /* A normal double carries 53 bits, so every decimal of at most 15
         * significant digits reads back to a unique double and %.15g is the
         * shortest form whenever any form of <= 15 digits round-trips;
         * otherwise 16, and 17 always does.  Subnormals carry fewer bits:
         * search them all. */
        for (int digits = fabs(v) < DBL_MIN ? 1 : 15; digits <= 17; digits++) {
            snprintf(text, sizeof text, "%.*g", digits, v);
            if (digits == 17 || strtod(text, NULL) == v)
                break;
        }
    }
    if (buf && cap)
        snprintf(buf, cap, "%s", text);
    return buf;
}

int util_mkdirs(const char *path)
{
    char buf[1024];
    if (util_path(buf, sizeof buf, "%s", path))
        return -1;
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        if (mkdir(buf, 0777) != 0 && errno != EEXIST)
            return -1;
        *p = '/';
    }
    if (mkdir(buf, 0777) != 0 && errno != EEXIST)
        return -1;
    return 0;
}

int util_root_brent(struct gsl_function_struct *f, double lo, double hi, double epsabs,
                    double epsrel, int maxit, double *root)
{
    *root = NAN;
    double flo = GSL_FN_EVAL(f, lo), fhi = GSL_FN_EVAL(f, hi);
    if (!(flo * fhi <= 0))
        return GSL_EINVAL;
    gsl_root_fsolver *rs = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!rs)
        return GSL_ENOMEM;
    int st = gsl_root_fsolver_set(rs, f, lo, hi), converged = 0;
    for (int it = 0; st == GSL_SUCCESS && it < maxit && !converged; it++) {
        st = gsl_root_fsolver_iterate(rs);
        *root = gsl_root_fsolver_root(rs);
        lo = gsl_root_fsolver_x_lower(rs);
        hi = gsl_root_fsolver_x_upper(rs);
        converged = gsl_root_test_interval(lo, hi, epsabs, epsrel) == GSL_SUCCESS;
    }
    gsl_root_fsolver_free(rs);
    return converged ? GSL_SUCCESS : st != GSL_SUCCESS ? st : GSL_EMAXITER;
}
