/*
 * image.c - PNG writing and reading with libpng.
 */
#include "fluid/image.h"

#include <png.h>
#include <stdio.h>
#include <stdlib.h>

#include "fluid/util.h"

int image_write_png(const char *path, const uint8_t *bgra, int w, int h, int stride)
{
    struct util_file f;
    if (util_file_open(&f, path))
        return -1;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    png_bytep *rows = fluid_alloc((size_t)h, sizeof *rows, "png rows");
    if (!png || !info || !rows) {
        png_destroy_write_struct(&png, &info);
        free(rows);
        util_file_abort(&f);
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        free(rows);
        util_file_abort(&f);
        fprintf(stderr, "fluid: libpng failed writing %s\n", path);
        return -1;
    }
    png_init_io(png, f.fp);
    png_set_compression_level(png, 1);
    png_set_filter(png, 0, PNG_FILTER_NONE);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    png_set_bgr(png);                       /* input is B G R */
    png_set_filler(png, 0, PNG_FILLER_AFTER); /* and a fourth byte to drop */
    for (int y = 0; y < h; y++)
        png_write_row(png, bgra + (size_t)y * (size_t)stride);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    free(rows);
    return util_file_commit(&f);
}

int image_read_png(const char *path, uint8_t **pixels, int *w, int *h)
{
    png_image img = {0};
    img.version = PNG_IMAGE_VERSION;
    *pixels = NULL;
    if (!png_image_begin_read_from_file(&img, path))
        return -1;
    img.format = PNG_FORMAT_RGBA;
    uint8_t *buf = fluid_alloc(PNG_IMAGE_SIZE(img), 1, "png image");
    if (!buf) {
        png_image_free(&img);
        return -1;
    }
    if (!png_image_finish_read(&img, NULL, buf, 0, NULL)) {
        free(buf);
        png_image_free(&img);
        return -1;
    }
    *pixels = buf;
    *w = (int)img.width;
    *h = (int)img.height;
    return 0;
}
