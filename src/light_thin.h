/* light_thin.h - a light buffer's thin records (private): the texels that
 * light pieces narrower than a texel cross, with each piece's depth span.
 *
 * A surface seen edge-on from the light's centre (a wall in a plane
 * through it, a silhouette) has next to no area in the buffer: sampled at
 * texel centres (shadow_pass.c) it leaves no texel, or texels at one depth
 * each, though from a receiver beside it it hides part of an area light.
 * Its pieces are kept here too: a piece is thin when its area is at most
 * a texel times its longest side (narrower than a texel on average) and
 * it takes no sample in the layers (else its surface shows there; a
 * surface at a grazing angle is mostly such pieces: testbed_soft's saddle
 * built 37 M instructions of records, all dropped below), and each texel
 * one of its two triangles touches (a conservative raster: the
 * triangle's and the texel square's projections overlap on both axes and
 * on each edge's normal) and its spine (the segment between its two
 * corners farthest apart) crosses records the spine's part in the texel
 * (its ends in 1/15 texel) and the piece's nearest and farthest corner
 * codes.  Thin pieces of one surface (tag) crossing a texel share one
 * record: the span's union, the longest of the spines' end pairs.  Only
 * records of a surface that the layers show neither at the texel nor at
 * its eight neighbours, nor beside a surface about as near, are kept: a
 * surface with area there (cut into slivers by the quadrant split, or
 * merely steep, or at its rim) is its texels, whose squares and bridges
 * follow it more closely.  The soft test (soft_shadow.c, thin_blockers)
 * sweeps each record's spine over its depth span (a surface edge-on from
 * the light's centre is, in each texel, a segment at every depth of its
 * span); the layers are drawn as before, so the
 * hard test, fossum and the reference see no change.
 *
 * The records sit in an open-addressed table per light (ZA_THIN_SLOTS,
 * hashed by texel and tag while the light is drawn), then sorted by 16x16
 * tile, with each tile's first record and nearest code, so that a receiver
 * visits only the tiles in its reach.  A table 7/8 full takes no new
 * texel (counted in `lost`): deterministic, the same on every machine.
 * Pieces wider than ZA_THIN_EXTENT texels (only where the budget caps the
 * depth) are not recorded.
 */
#ifndef ZA_LIGHT_THIN_H
#define ZA_LIGHT_THIN_H

#include <stdint.h>

#include "zalpha.h"

#ifndef ZA_THIN_SLOTS
#define ZA_THIN_SLOTS 16384 /* records a light (a power of 2, <= 65536), 12 bytes each */
#endif
#if ZA_THIN_SLOTS < 16 || ZA_THIN_SLOTS > 65536 || (ZA_THIN_SLOTS & (ZA_THIN_SLOTS - 1)) != 0
#error "ZA_THIN_SLOTS must be a power of 2 in 16..65536"
#endif
#define ZA_THIN_TILE 16 /* texels a side of the records' tiles */
#define ZA_THIN_TILES (ZA_LIGHT_MAP_SIZE / ZA_THIN_TILE)
#define ZA_THIN_EXTENT 4 /* the widest piece recorded, texels (drawn pieces are within 3) */

/* One texel's record (formats.h, "a thin record"); near == 0: an empty slot. */
typedef struct {
    uint32_t pos, near, far;
} za_thin;

typedef struct {
    za_thin rec[ZA_THIN_SLOTS]; /* after za_thin_finish: n records sorted by tile, then texel and tag */
    uint32_t n, lost;
    uint32_t taken; /* records the table took since its last clear (0: every slot is empty) */
    uint32_t unshown; /* pieces in a row whose box's neighbours the layers did not show them at */
    uint32_t start[ZA_THIN_TILES * ZA_THIN_TILES + 1]; /* tile t's records: [start[t], start[t + 1]) */
    int32_t tile_near[ZA_THIN_TILES * ZA_THIN_TILES];  /* their nearest code (0: none) */
    int32_t max_near;                                  /* the nearest of all */
} za_thin_set;

void za_thin_clear(za_thin_set *t);

/* Whether a light piece of corners x, y (Q24.7 texels, za_leaf's order)
 * is thin and within ZA_THIN_EXTENT texels, near the buffer. */
int za_thin_is(const int32_t x[4], const int32_t y[4]);

/* Record such a piece, its corner codes z, its tag `tag`, where the
 * layers drawn so far (upper, lower) do not stand for it (za_thin_finish). */
void za_thin_piece(za_thin_set *t, const uint32_t *upper, const uint32_t *lower, const int32_t x[4], const int32_t y[4],
                   const int32_t z[4], uint32_t tag);

/* After the last piece: drop the records of a surface the layers (upper,
 * lower: the light's, drawn) show at the texel or a neighbour of it, sort
 * the rest by tile, index the tiles. */
void za_thin_finish(za_thin_set *t, const uint32_t *upper, const uint32_t *lower);

#endif
