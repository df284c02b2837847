/*
 * image.h - PNG frames with libpng.
 *
 * Frames are written fast (zlib level 1, no row filters: ~13 ms per 720p
 * frame instead of ~46 ms with the defaults) and atomically.
 */
#ifndef FLUID_IMAGE_H
#define FLUID_IMAGE_H

#include <stdint.h>

/* Write a BGRA (alpha ignored) image with rows top-down as an RGB PNG. */
int image_write_png(const char *path, const uint8_t *bgra, int w, int h, int stride);

/* Read a PNG as 8-bit RGBA, rows top-down; *pixels is malloc'd. */
int image_read_png(const char *path, uint8_t **pixels, int *w, int *h);

#endif
