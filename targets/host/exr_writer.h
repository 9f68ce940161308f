/* exr_writer.h - scanline OpenEXR output through OpenEXRCore.
 *
 * The image file holds, for a W x H render (data window = display window =
 * the image):
 *   R G B A   HALF   linear, premultiplied by coverage (as the core resolves)
 *   Z         FLOAT  eye depth along the view axis, scene units, 0 where empty
 *   vis.NAME  HALF   per light, visibility in [0,1]
 * Light maps (exrw_light_map) have their own channels, described there.
 * Compression: one of OpenEXR's lossless codecs (exrw_set_compression),
 * by default ZIP (16 scanlines per chunk, deflated by ISA-L's igzip at its
 * level 1); lines are buffered one chunk at a time and then encoded, so
 * memory is one chunk, not one image.
 *
 * Fixed point becomes half through float: Q3.13 and Q1.15 are exact in
 * float, then rounded to the nearest half, ties to even (Imath's
 * imath_float_to_half, <Imath/half.h>).  Q16.16 depth
 * becomes the nearest float.
 *
 * Every file is written to "PATH.tmp.PID" and renamed to PATH only when it
 * is complete; on any failure the temporary file is removed, so PATH is
 * either the previous file or a whole new one.  Errors are printed on
 * stderr as "zalpha: PATH: message".
 *
 * This header does not include <openexr.h>: C99 users may include it.
 */
#ifndef ZX_EXR_WRITER_H
#define ZX_EXR_WRITER_H

#include "zalpha.h"

typedef struct exrw exrw; /* an image file being written (opaque) */

/* OpenEXR's lossless codecs, as `zalpha render --compression` names them:
 * none, rle, zips (ZIP, one scanline a chunk), zip (16 scanlines a chunk),
 * piz (wavelet + Huffman, 32 scanlines); zip and zips deflated by igzip. */
typedef enum { EXRW_NONE, EXRW_RLE, EXRW_ZIPS, EXRW_ZIP, EXRW_PIZ } exrw_compression;
#define EXRW_COMPRESSION_DEFAULT EXRW_ZIP

/* The codec of every file opened after the call (default
 * EXRW_COMPRESSION_DEFAULT). */
void exrw_set_compression(exrw_compression c);
/* A codec from its name: 0, or -1 for an unknown name. */
int exrw_compression_parse(const char *name, exrw_compression *c);

/* Start the image file PATH (written as PATH.tmp.PID until exrw_commit).
 * light_names[i] names vis channel i ("vis." + name).  NULL on failure
 * (message printed). */
exrw *exrw_open(const char *path, int width, int height, int n_lights,
                const char *const light_names[]);

/* A za_scanline_sink: ctx is the exrw.  Lines must arrive top row first,
 * with the width and vis count given to exrw_open.  Returns non-zero on
 * failure (message printed; the writer then refuses further lines). */
int exrw_sink(void *ctx, const za_scanline *line);

/* Finish the temporary file: all lines must have arrived.  0 on success;
 * on failure the temporary file is already removed.  Either way call
 * exrw_commit or exrw_discard next. */
int exrw_close(exrw *w);

/* Rename the closed temporary file to PATH and free the writer; 0 on
 * success.  If the writer failed or was not closed, this discards. */
int exrw_commit(exrw *w);

/* Remove the temporary file (at any stage) and free the writer. */
void exrw_discard(exrw *w);

/* Write light `light`'s buffers (za_light_map_row, after za_render) into
 * PATH's temporary file, and close it.  A light map is W x H texels
 * (za_light_map_info, at most ZA_LIGHT_MAP_SIZE each), one row of the file
 * per row of the light's buffer, with four channels:
 *   upper.Z  FLOAT  layer 0 (the closest surface): depth along the light's
 *                   axis, scene units, 0 where empty
 *   lower.Z  FLOAT  layer 1 (the next surface): the same
 *   upper.A  HALF   layer 0's alpha in [0,1]: its coverage, or, once soft
 *                   shadows are computed, its visibility of the light
 *   lower.A  HALF   layer 1's alpha, the same
 * with the conversions of the image file (Q16.16 -> nearest float, Q1.15 ->
 * nearest half).  Returns the closed writer for exrw_commit / exrw_discard,
 * or NULL on failure (message printed, nothing left on disk). */
exrw *exrw_light_map(const char *path, int light);

/* A file of nch FLOAT channels named `names` (at most 5 + 2 ZA_MAX_LIGHTS),
 * filled a line at a time by exrw_float_line (y in order, rows[c] holding
 * width floats of channel c), then exrw_close / exrw_commit as above.  Used
 * by zalpha-oracle.  NULL on failure (message printed). */
exrw *exrw_open_float(const char *path, int width, int height, int nch, const char *const names[]);
int exrw_float_line(exrw *w, int y, const float *const rows[]);

#endif
