/* exr_reader.h - read a scanline OpenEXR file back with OpenEXRCore's own
 * reader, every channel converted to float, for the tests and for checking
 * renders.  Only single-part scanline files with unsampled channels are
 * accepted (what exr_writer.c writes), of at most EXRR_MAX_SAMPLES samples
 * (pixels times channels).
 *
 * This header does not include <openexr.h>: C99 users may include it.
 */
#ifndef ZX_EXR_READER_H
#define ZX_EXR_READER_H

#include <stddef.h>

/* 2^26 samples, 256 MiB as floats: a 4096 x 4096 RGBA screen, far more than
 * any test reads (a 512 x 512 render with four lights has 9 channels). */
#define EXRR_MAX_SAMPLES ((long long)1 << 26)

/* The file's own pixel types (same values as OpenEXR's exr_pixel_type_t). */
typedef enum { EXRR_UINT = 0, EXRR_HALF = 1, EXRR_FLOAT = 2 } exrr_type;

typedef struct {
    char *name;
    exrr_type type;
    float *data; /* width * height values, row-major, top row first */
} exrr_channel;

typedef struct {
    int width, height;      /* of the data window */
    int x_min, y_min;       /* data window origin */
    int n_channels;
    exrr_channel *channels; /* in the file's order (sorted by name) */
    char compression[16];   /* "zip", "none", ... */
} exrr_image;

/* Load PATH into *img (zeroed first).  0 on success; otherwise -1 with a
 * message in err (always NUL-terminated) and *img empty. */
int exrr_load(const char *path, exrr_image *img, char *err, size_t errlen);

/* The channel with this name, or NULL. */
const exrr_channel *exrr_find(const exrr_image *img, const char *name);

void exrr_free(exrr_image *img);

#endif
