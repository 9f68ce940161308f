/* coverage.h - exact area coverage of a quadrilateral piece over pixels.
 *
 * Corners are Q24.7 pixels.  Each edge is walked top to bottom (whichever
 * way the polygon runs it), cut at pixel rows and then at pixel columns with
 * floor-rounded cut points computed from the edge's upper end, and each cut
 * segment adds its signed "cover" (dy) and "area" (dy * (fx_a + fx_b)) to the
 * cell it lies in, as in FreeType's and font-rs's accumulation rasterisers.
 * A cell's coverage is then 2*128*(cover summed from the left) - area, an
 * integer in units of 2^-15 of a pixel: Q1.15 with no rounding at all.
 *
 * Because an edge is cut the same way whichever polygon it belongs to,
 * pieces sharing an edge add exactly complementary amounts: pieces that tile
 * a pixel sum to exactly 32768 (1.0).  Orientation is normalised (a
 * clockwise piece counts as much as a counter-clockwise one); cells where a
 * folded piece cancels itself are clamped at 0.
 */
#ifndef ZA_COVERAGE_H
#define ZA_COVERAGE_H

#include <stdint.h>

#include "subdivide.h"

#define ZA_COVER_CELLS 8 /* largest piece, in pixels per side of its box */

typedef struct {
    int32_t x0, y0; /* pixel of cell [0][0] */
    int nx, ny;     /* cells used */
    int orient;     /* +1 when the corners run counter-clockwise on screen (y down), else -1 */
    int32_t lo[2], hi[2]; /* the polygon's box: its least and greatest x, y (Q24.7) */
    int32_t c[ZA_COVER_CELLS][ZA_COVER_CELLS]; /* [row][column] coverage, Q1.15 (0..65536) */
} za_cover;

/* Coverage of the closed polygon sx/sy (n corners, Q24.7; n <=
 * ZA_LEAF_MAX_VERTS = 128 keeps every cell's sums far inside int32).
 * Returns 0 when the piece is empty (zero area), larger than
 * ZA_COVER_CELLS or of more corners. */
int za_cover_polygon(const int32_t *sx, const int32_t *sy, int n, za_cover *out);

/* The cells za_cover_polygon would use for that polygon: pixel x0, y0 of
 * cell [0][0], nx by ny of them; returns 0 when they exceed
 * ZA_COVER_CELLS either way (za_cover_polygon returns 0 then too). */
int za_cover_box(const int32_t *sx, const int32_t *sy, int n, int32_t *x0, int32_t *y0, int *nx, int *ny);

#endif
