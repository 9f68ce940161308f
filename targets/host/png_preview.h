/* png_preview.h - an 8-bit sRGB PNG preview of the render (libpng).
 *
 * The image is composited over black: the core's colour is premultiplied,
 * so premultiplied RGB already is "over black".  Each channel is clamped to
 * [0,1] and encoded to the nearest 8-bit sRGB code by the core's za_srgb8
 * (integer thresholds of the exact transfer function), the same bytes a
 * board's 24- or 32-bit framebuffer gets.  The file carries an sRGB chunk (with gAMA and cHRM for older readers).
 *
 * Written row by row from the scanline sink to "PATH.tmp.PID" and renamed
 * to PATH only when complete; on failure the temporary file is removed.
 * Errors are printed on stderr as "zalpha: PATH: message".
 */
#ifndef ZX_PNG_PREVIEW_H
#define ZX_PNG_PREVIEW_H

#include <stdint.h>

#include "zalpha.h"

typedef struct pngp pngp; /* a preview being written (opaque) */

/* Start PATH (width x height).  NULL on failure (message printed). */
pngp *pngp_open(const char *path, int width, int height);

/* A za_scanline_sink: ctx is the pngp; lines top row first. */
int pngp_sink(void *ctx, const za_scanline *line);

/* Finish the temporary file; 0 on success (on failure it is removed). */
int pngp_close(pngp *p);

/* Rename the closed temporary file to PATH and free; 0 on success. */
int pngp_commit(pngp *p);

/* Remove the temporary file (at any stage) and free. */
void pngp_discard(pngp *p);

#endif
