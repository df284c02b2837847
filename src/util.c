/*
 * util.c - checked allocation, wall-clock time, atomic output files.
 */
#include "fluid/util.h"

#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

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

int util_file_open(struct util_file *f, const char *path)
{
    memset(f, 0, sizeof *f);
    if (util_path(f->path, sizeof f->path, "%s", path) ||
        util_path(f->tmp, sizeof f->tmp, "%s.tmp", path)) {
        fprintf(stderr, "fluid: path too long: %s\n", path);
        return -1;
    }
    f->fp = fopen(f->tmp, "wb");
    if (!f->fp) {
        fprintf(stderr, "fluid: cannot write %s: %s\n", f->tmp, strerror(errno));
        return -1;
    }
    return 0;
}

int util_file_commit(struct util_file *f)
{
    int bad = ferror(f->fp);
    if (fclose(f->fp) != 0)
        bad = 1;
    f->fp = NULL;
    if (bad) {
        fprintf(stderr, "fluid: error writing %s\n", f->tmp);
        remove(f->tmp);
        return -1;
    }
    if (rename(f->tmp, f->path) != 0) {
        fprintf(stderr, "fluid: cannot rename %s to %s: %s\n", f->tmp, f->path, strerror(errno));
        remove(f->tmp);
        return -1;
    }
    return 0;
}

void util_file_abort(struct util_file *f)
{
    if (f->fp)
        fclose(f->fp);
    f->fp = NULL;
    if (f->tmp[0])
        remove(f->tmp);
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
