/*
 * checkpoint.h - the state of a run in one file, to resume it.
 *
 * Layout: a header (magic "FLUIDCKP", format number, fluid version, a hash
 * of the binary, a hash of the scene.resolved text), then the payload the
 * runner and the scene kind write in a fixed order with ckpt_put, then a
 * 64-bit FNV-1a checksum of the payload.  Values are raw host bytes: a
 * checkpoint resumes on the machine and binary that wrote it (the binary
 * hash refuses any other), which is what makes a resumed run bitwise equal
 * to an uninterrupted one.  The file is written atomically (util_file,
 * fsynced with its folder), so a kill -9 at any instant leaves the previous
 * checkpoint or the new one, never half of one.
 */
#ifndef FLUID_CHECKPOINT_H
#define FLUID_CHECKPOINT_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "fluid/util.h"

#define CKPT_FILE "checkpoint.fluid"

struct ckpt {
    FILE *fp;
    struct util_file file; /* writing */
    uint64_t sum;          /* FNV-1a of the payload so far */
    int bad;               /* a short read or write happened */
    char why[256];         /* reading: why the file was refused */
};

/* FNV-1a 64 of a buffer, continuing from h (start with CKPT_FNV_SEED). */
#define CKPT_FNV_SEED 14695981039346656037ULL
uint64_t ckpt_fnv(uint64_t h, const void *p, size_t n);

/* Hash of the running binary (/proc/self/exe), computed once. */
uint64_t ckpt_binary_hash(void);

/* Start writing path (atomically); 0 ok. */
int ckpt_write_begin(struct ckpt *c, const char *path, uint64_t scene_hash);
/* Finish: checksum, fsync, rename.  0 ok; on failure the old file stays. */
int ckpt_write_end(struct ckpt *c);

/* Open path and check its header against this binary and scene_hash; on
 * refusal returns -1 with c->why set ("written by fluid 0.2.0", ...). */
int ckpt_read_begin(struct ckpt *c, const char *path, uint64_t scene_hash);
/* Check the checksum and close.  0 ok. */
int ckpt_read_end(struct ckpt *c);

/* Raw payload bytes; errors latch in c->bad. */
void ckpt_put(struct ckpt *c, const void *p, size_t n);
void ckpt_get(struct ckpt *c, void *p, size_t n);

/* A length-prefixed array (n elements of size bytes); get allocates with
 * malloc (NULL for 0) and checks the length against max. */
void ckpt_put_array(struct ckpt *c, const void *p, size_t n, size_t size);
void *ckpt_get_array(struct ckpt *c, size_t *n, size_t size, size_t max);

#define CKPT_PUT(c, v) ckpt_put((c), &(v), sizeof(v))
#define CKPT_GET(c, v) ckpt_get((c), &(v), sizeof(v))

#endif
