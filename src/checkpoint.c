/*
 * checkpoint.c - the checkpoint file: header, payload, checksum.
 */
#include "fluid/checkpoint.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#define CKPT_MAGIC "FLUIDCKP"
#define CKPT_FORMAT 1u

struct ckpt_header {
    char magic[8];
    uint32_t format;
    uint32_t pad;
    char version[32];
    uint64_t binary_hash;
    uint64_t scene_hash;
};

uint64_t ckpt_fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) {
        h ^= b[i];
        h *= 1099511628211ULL;
    }
    return h;
}

uint64_t ckpt_binary_hash(void)
{
    static uint64_t h;
    static int done;
    if (done)
        return h;
    done = 1;
    h = CKPT_FNV_SEED;
    FILE *fp = fopen("/proc/self/exe", "rb");
    if (!fp)
        return h;
    unsigned char buf[1 << 16];
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, fp)) > 0)
        h = ckpt_fnv(h, buf, got);
    fclose(fp);
    return h;
}

static void header_fill(struct ckpt_header *hd, uint64_t scene_hash)
{
    memset(hd, 0, sizeof *hd);
    memcpy(hd->magic, CKPT_MAGIC, 8);
    hd->format = CKPT_FORMAT;
    snprintf(hd->version, sizeof hd->version, "%s", FLUID_VERSION);
    hd->binary_hash = ckpt_binary_hash();
    hd->scene_hash = scene_hash;
}

int ckpt_write_begin(struct ckpt *c, const char *path, uint64_t scene_hash)
{
    memset(c, 0, sizeof *c);
    if (util_file_open(&c->file, path))
        return -1;
    c->file.durable = 1;
    c->fp = c->file.fp;
    struct ckpt_header hd;
    header_fill(&hd, scene_hash);
    if (fwrite(&hd, sizeof hd, 1, c->fp) != 1)
        c->bad = 1;
    c->sum = CKPT_FNV_SEED;
    return 0;
}

int ckpt_write_end(struct ckpt *c)
{
    uint64_t sum = c->sum;
    if (fwrite(&sum, sizeof sum, 1, c->fp) != 1)
        c->bad = 1;
    if (c->bad) {
        util_file_abort(&c->file);
        return -1;
    }
    return util_file_commit(&c->file);
}

int ckpt_read_begin(struct ckpt *c, const char *path, uint64_t scene_hash)
{
    memset(c, 0, sizeof *c);
    c->fp = fopen(path, "rb");
    if (!c->fp) {
        snprintf(c->why, sizeof c->why, "cannot open %s: %s", path, strerror(errno));
        return -1;
    }
    struct ckpt_header hd, want;
    header_fill(&want, scene_hash);
    if (fread(&hd, sizeof hd, 1, c->fp) != 1 || memcmp(hd.magic, CKPT_MAGIC, 8) ||
        hd.format != CKPT_FORMAT) {
        snprintf(c->why, sizeof c->why, "%s is not a fluid checkpoint (or of another format)",
                 path);
    } else if (memcmp(hd.version, want.version, sizeof hd.version)) {
        hd.version[sizeof hd.version - 1] = '\0';
        snprintf(c->why, sizeof c->why,
                 "%s was written by fluid %s; this is fluid %s: run the scene again", path,
                 hd.version, FLUID_VERSION);
    } else if (hd.binary_hash != want.binary_hash) {
        snprintf(c->why, sizeof c->why,
                 "%s was written by another build of fluid %s (a resumed run is only bitwise "
                 "equal with the same binary): run the scene again",
                 path, FLUID_VERSION);
    } else if (hd.scene_hash != want.scene_hash) {
        snprintf(c->why, sizeof c->why,
                 "the scene.resolved next to %s changed since the checkpoint: run the scene "
                 "again",
                 path);
    } else {
        c->sum = CKPT_FNV_SEED;
        return 0;
    }
    fclose(c->fp);
    c->fp = NULL;
    return -1;
}

int ckpt_read_end(struct ckpt *c)
{
    uint64_t sum = 0, want = c->sum;
    if (fread(&sum, sizeof sum, 1, c->fp) != 1 || sum != want)
        c->bad = 1;
    if (!c->bad && fgetc(c->fp) != EOF)
        c->bad = 1; /* trailing bytes: not the file we wrote */
    fclose(c->fp);
    c->fp = NULL;
    if (c->bad)
        snprintf(c->why, sizeof c->why, "the checkpoint is truncated or corrupt");
    return c->bad ? -1 : 0;
}

void ckpt_put(struct ckpt *c, const void *p, size_t n)
{
    if (c->bad || n == 0)
        return;
    if (fwrite(p, 1, n, c->fp) != n)
        c->bad = 1;
    c->sum = ckpt_fnv(c->sum, p, n);
}

void ckpt_get(struct ckpt *c, void *p, size_t n)
{
    if (n == 0)
        return;
    if (c->bad || fread(p, 1, n, c->fp) != n) {
        c->bad = 1;
        memset(p, 0, n);
        return;
    }
    c->sum = ckpt_fnv(c->sum, p, n);
}

void ckpt_put_array(struct ckpt *c, const void *p, size_t n, size_t size)
{
    uint64_t len = n;
    CKPT_PUT(c, len);
    ckpt_put(c, p, n * size);
}

void *ckpt_get_array(struct ckpt *c, size_t *n, size_t size, size_t max)
{
    uint64_t len = 0;
    CKPT_GET(c, len);
    *n = 0;
    if (c->bad || len > max) {
        c->bad = 1;
        return NULL;
    }
    if (len == 0)
        return NULL;
    void *p = malloc((size_t)len * size);
    if (!p) {
        c->bad = 1;
        return NULL;
    }
    ckpt_get(c, p, (size_t)len * size);
    if (c->bad) {
        free(p);
        return NULL;
    }
    *n = (size_t)len;
    return p;
}
