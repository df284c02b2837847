/*
 * fuzz_scene.c - a libFuzzer target for the scene loader and --set.
 *
 * The input is a scene file's text, then (after a NUL byte) up to 8
 * NUL-separated --set assignments.  Whatever the input, scene_load must
 * either refuse it with a message or accept it; an accepted scene's
 * scene.resolved must load again and resolve to the same text (the
 * round-trip the product promises).  Built with clang by `make fuzz`;
 * `make test` replays tests/fuzz/corpus/ and the shipped scenes through the
 * same function (test_fuzz.c).
 */
#define _GNU_SOURCE /* memfd_create */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "fluid/scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Inputs accepted so far (the replay checks the accepting path ran). */
extern int fuzz_scene_accepted;
int fuzz_scene_accepted;

/* Text of scene_write_resolved without its first line (which names the
 * file it came from). */
static char *resolved_body(const struct scene *sc)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&buf, &len);
    if (!m)
        return NULL;
    scene_write_resolved(sc, m);
    fclose(m);
    char *nl = buf ? strchr(buf, '\n') : NULL;
    if (nl)
        memmove(buf, nl + 1, strlen(nl + 1) + 1);
    return buf;
}

static int load_from_memory(struct scene *sc, const char *text, size_t n,
                            const char *const *sets, int nsets, struct scene_error *err)
{
    int fd = memfd_create("fluid-fuzz", MFD_CLOEXEC);
    if (fd < 0)
        return -2;
    if (write(fd, text, n) != (ssize_t)n) {
        close(fd);
        return -2;
    }
    char path[64];
    snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    int rc = scene_load(sc, path, sets, nsets, err);
    close(fd);
    return rc;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 1 << 20)
        return 0;
    char *copy = malloc(size + 1);
    if (!copy)
        return 0;
    memcpy(copy, data, size);
    copy[size] = '\0';
    size_t text_len = strnlen(copy, size);
    const char *sets[8];
    int nsets = 0;
    for (size_t p = text_len + 1; p < size && nsets < 8; p += strlen(copy + p) + 1)
        sets[nsets++] = copy + p;
    struct scene *a = calloc(1, sizeof *a), *b = calloc(1, sizeof *b);
    struct scene_error err;
    if (a && b && load_from_memory(a, copy, text_len, sets, nsets, &err) == 0) {
        fuzz_scene_accepted++;
        char *ra = resolved_body(a);
        if (ra) {
            /* The resolved scene is itself a scene, and a fixed point. */
            if (load_from_memory(b, ra, strlen(ra), NULL, 0, &err) != 0) {
                fprintf(stderr, "fuzz: scene.resolved does not load: %s\n%s\n", err.msg, ra);
                abort();
            }
            char *rb = resolved_body(b);
            if (!rb || strcmp(ra, rb) != 0) {
                fprintf(stderr, "fuzz: scene.resolved is not a fixed point\n");
                abort();
            }
            free(rb);
        }
        free(ra);
    } else if (a && err.msg[0] == '\0') {
        fprintf(stderr, "fuzz: a refused scene without a message\n");
        abort();
    }
    free(a);
    free(b);
    free(copy);
    return 0;
}
