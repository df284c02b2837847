/*
 * helpers.h - small helpers shared by the cmocka test programs (header-only,
 * static functions): temporary scene files, running the fluid binary.
 */
#ifndef FLUID_TEST_HELPERS_H
#define FLUID_TEST_HELPERS_H

#include <fcntl.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>
#include <math.h>

/* cmocka 1.1.5 (Debian 12) has no assert_double_equal: |a - b| <= eps, with
 * both values printed on failure. */
#ifndef assert_double_equal
static inline void fluid_assert_double(double a, double b, double eps, const char *ea,
                                       const char *file, int line)
{
    if (!(fabs(a - b) <= eps)) {
        print_error("%s:%d: %s = %.17g, expected %.17g (tolerance %.3g)\n", file, line, ea, a, b,
                    eps);
        fail();
    }
}
#define assert_double_equal(a, b, eps)                                                            \
    fluid_assert_double((double)(a), (double)(b), (double)(eps), #a, __FILE__, __LINE__)
#endif

/* Write text to a fresh temporary file; the path is returned in buf. */
static inline void write_temp(char *buf, size_t cap, const char *suffix, const char *text)
{
    snprintf(buf, cap, "/tmp/fluid-test-XXXXXX%s", suffix);
    int fd = mkstemps(buf, (int)strlen(suffix));
    assert_true(fd >= 0);
    size_t n = strlen(text);
    assert_int_equal(write(fd, text, n), (ssize_t)n);
    close(fd);
}

/* A temporary directory (created). */
static inline void temp_dir(char *buf, size_t cap)
{
    snprintf(buf, cap, "/tmp/fluid-test-dir-XXXXXX");
    assert_non_null(mkdtemp(buf));
}

static inline int path_exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

/* Run the fluid binary (FLUID_BIN, default build/fluid) with the given
 * arguments (NULL-terminated); stderr is captured into err (if not NULL).
 * Returns the exit status. */
static inline int run_fluid(char *err, size_t cap, ...)
{
    const char *bin = getenv("FLUID_BIN");
    if (!bin)
        bin = "build/fluid";
    char *argv[64];
    int n = 0;
    argv[n++] = strdup(bin);
    va_list ap;
    va_start(ap, cap);
    const char *a;
    while ((a = va_arg(ap, const char *)) && n < 63)
        argv[n++] = strdup(a);
    va_end(ap);
    argv[n] = NULL;
    char tmpl[] = "/tmp/fluid-stderr-XXXXXX";
    int fd = mkstemp(tmpl);
    assert_true(fd >= 0);
    pid_t pid = fork();
    if (pid == 0) {
        int null = open("/dev/null", O_WRONLY);
        dup2(null, 1);
        dup2(fd, 2);
        execv(argv[0], argv);
        _exit(127);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    if (err) {
        lseek(fd, 0, SEEK_SET);
        ssize_t got = read(fd, err, cap - 1);
        err[got > 0 ? got : 0] = '\0';
    }
    close(fd);
    remove(tmpl);
    for (int i = 0; i < n; i++)
        free(argv[i]);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

/* Read a whole file (malloc'd, NUL-terminated; binary files too, with their
 * size in *len when len is not NULL) or NULL. */
static inline char *read_all_len(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return NULL;
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    char *buf = n >= 0 ? malloc((size_t)n + 1) : NULL;
    size_t got = buf ? fread(buf, 1, (size_t)n, fp) : 0;
    if (buf)
        buf[got] = '\0';
    fclose(fp);
    if (len)
        *len = got;
    return buf;
}

static inline char *read_all(const char *path)
{
    return read_all_len(path, NULL);
}

#endif
