/* soft_shadow.h - soft shadows of area lights from the two-layer light
 * buffers (Fossum TR-86-23, sections 1.2 and 2.2).
 *
 * Geometry.  In a light's buffer the light is an axis-aligned disc (sphere),
 * rectangle or segment of half extents hx, hy at depth 0.  A blocker at
 * depth z_b seen from a receiver at depth z_r hides the part of the light
 * around the blocker's offset from the receiver (in texels) scaled by
 * 1 / s, s = focal * h * (1/z_b - 1/z_r): similar triangles, and since the
 * buffers store 1/z, one subtraction and one multiply per blocker.
 *
 * soft (the default for area lights): each blocker texel (upper and lower
 * layers within the neighbourhood that can reach the light) is a square
 * whose image on the light is ORed into a 16x16 (256 along a segment) mask
 * of light samples; the visibility is the unmasked fraction of the light.
 * A disc's or a rectangle's 256 samples are the Hammersley set (one in
 * each of 16x16 cells and in each of the 256 fine columns and rows),
 * digitally shifted per receiver: an edge's steps are 1/256 of the light
 * where a regular 16x16 grid's were 1/16 (oracle, penumbra RMSE, with
 * the images widened by a fine column (or_rect): soft_panel 0.0156 ->
 * 0.0141, soft_sphere 0.0130 -> 0.0116, stacked 0.0146 -> 0.0112).
 * A blocker texel's image reaches to the images of its neighbours' centres
 * when they are blockers of the same patch, so a surface seen nearly edge-on
 * leaves no gaps between its texels' images.
 * A surface with no area in the buffer (edge-on from the light's centre)
 * is its thin records (light_thin.h): each record's spine swept over its
 * depth span, the union of its images on the light (thin_blockers).
 * Every receiver is evaluated directly at its own position and depth.  The
 * neighbourhood is bounded per 16x16 tile by the tile's nearest depth.
 *
 * fossum (the report as written): for each texel and layer, n = the summed
 * overlap of the blocker squares with the light's image, z = their mean
 * depth, m = the light's image area at z in texels; the layer's alpha
 * becomes 1 - min(1, n / m).  A receiver takes the alpha of the layer its
 * depth matches, interpolated bilinearly between the four nearest texels.
 */
#ifndef ZA_SOFT_SHADOW_H
#define ZA_SOFT_SHADOW_H

#include "shadow_pass.h"

#define ZA_SOFT_TILE 16 /* texels per side of a tile of the depth bound */
#define ZA_SOFT_TILES (ZA_LIGHT_SIZE / ZA_SOFT_TILE)
#define ZA_SOFT_N 16    /* light samples per axis of the mask (256 along a segment) */
#if ZA_LIGHT_SIZE % ZA_SOFT_TILE != 0
#error "ZA_LIGHT_MAP_SIZE must be a multiple of ZA_SOFT_TILE (16)"
#endif

#define ZA_SOFT_CELL 4   /* texels per side of a cell of the finer depth bound */

/* Bounded work a receiver: a search square of half-width r > ZA_SOFT_R_MAX
 * texels is read in blocks of side = ceil(r / ZA_SOFT_R_MAX) texels, one
 * texel of each block (at + side / 2) standing for the whole block as one
 * square blocker (Guennebaud et al. 2006's coarser levels for wide
 * searches; point-sampled, so a blocker narrower than a block may be missed
 * or widened).  Worst case a receiver: at most (2 ZA_SOFT_R_MAX + 2)^2
 * blocks x 2 layers (66^2 x 2 = 8,712 layer texels with 32) and one depth
 * bound a 16x16 tile of the square, (ZA_LIGHT_SIZE / 16)^2 at most (1,024
 * at 512); narrower squares are read in full, the same bound on texels,
 * plus their cells' and tiles' bounds.  A segment light's search is one
 * row, at most 2 ZA_LIGHT_SIZE layer texels, never coarser. */
#define ZA_SOFT_R_MAX 32
#define ZA_SOFT_CELLS (ZA_LIGHT_SIZE / ZA_SOFT_CELL)

/* A min/max depth pyramid: levels k = 0..ZA_SOFT_LEVELS-1 of squares of
 * 4^(k+1) texels a side (cells, tiles, then 64 and 256), each the merged
 * bound of its 4x4 children.  A receiver's search descends it from the
 * top, skipping every square that cannot hold a blocker of it; a fully
 * lit receiver stops after a few squares.  Nodes per side of level k: */
#define ZA_SOFT_LEVELS 4
#define ZA_SOFT_NODES(k) ((ZA_LIGHT_SIZE + (4 << (2 * (k))) - 1) / (4 << (2 * (k))))

/* What a square of texels may hold: for each layer (up, lo) the nearest
 * code with, in the tag bits, the patch of every non-empty texel of that
 * layer when one patch holds them all (else 1), as a texel (formats.h);
 * the farthest code of the upper layer (0 when a texel is empty). */
typedef struct {
    uint32_t up, lo;
    int32_t far;
} za_soft_bound;

/* What the last receiver of za_soft_test (soft) saw, for the screen's
 * adaptivity (soft_pixels.c): its position in the buffer (Q.8 texels) and
 * its reach, the light's smaller half-size in texels (Q.8) at the farthest
 * blocker texel it examined (INT64_MAX when none was in reach; 0 when
 * unknown, and along a segment, whose image across it is a fraction of a
 * texel): a blocker hides part of the light from a receiver only within
 * that half-size of it, so a fully lit receiver's neighbours well inside
 * its reach see the same blockers. */
typedef struct {
    int64_t pos_x, pos_y, reach_q8;
    int32_t code, threshold; /* its depth code, and the code a blocker of it must exceed */
} za_soft_seen;

/* One light's soft-shadow state (after its buffers are built). */
typedef struct {
    int active;
    za_shadow_mode mode;
    za_light_kind kind;
    int64_t hx_q16, hy_q16; /* half extents along the buffer's x and y (a segment: hy = 0) */
    int64_t fx_q8, fy_q8;   /* focal (texels per unit of x/w) times half extent, Q.8 */
    int64_t da_q16;         /* 1/z (units of 2^-32) per depth code, Q.16 */
    za_soft_bound cell[ZA_SOFT_CELLS * ZA_SOFT_CELLS]; /* level 0, per cell, 192 KiB */
    za_soft_bound tile[ZA_SOFT_TILES * ZA_SOFT_TILES]; /* level 1, per tile, 12 KiB */
    za_soft_bound sq64[ZA_SOFT_NODES(2) * ZA_SOFT_NODES(2)];   /* level 2, 768 B */
    za_soft_bound sq256[ZA_SOFT_NODES(3) * ZA_SOFT_NODES(3)];  /* level 3, 48 B */
    int32_t max_code;       /* the nearest code of all */
    /* per cell and per tile: whether it holds a solid's rim found sub-texel
     * (soft_shadow.c rim_offset), read texel by texel, and whether its patch
     * rings it (ringed); 17 KiB */
    uint8_t rims[ZA_SOFT_CELLS * ZA_SOFT_CELLS], tile_rims[ZA_SOFT_TILES * ZA_SOFT_TILES];
    /* [hy 16 + hx][row]: which samples belong to the light under each
     * digital shift of the sample pattern (soft_shadow.c), 8 KiB */
    uint16_t shape[ZA_SOFT_N * ZA_SOFT_N][ZA_SOFT_N];
    uint16_t fine_ge[ZA_SOFT_N][ZA_SOFT_N + 1]; /* [hy][f]: the cells whose sample's fine row is >= f (soft_shadow.c) */
    int16_t n_shape[ZA_SOFT_N * ZA_SOFT_N]; /* their counts */
    int64_t full_sa[ZA_SOFT_N * ZA_SOFT_N], full_sb[ZA_SOFT_N * ZA_SOFT_N]; /* their sums (soft_shadow.c mask_sums), 4 KiB */
    int flat;           /* for the tests: search from the tiles, without the pyramid's upper levels */
    int fine;           /* for the tests: every blocker texel by itself, no square taken whole */
    za_soft_seen seen;  /* of the last receiver */
    int32_t seen_code;  /* its farthest blocker code examined so far (ZA_CODE_MAX + 1: none) */
    uint32_t receivers; /* points evaluated this frame */
    uint64_t texels;    /* layer texels examined for them */
} za_soft_state;

/* Prepare the soft state of the light of b (after za_shadow_draw); hx, hy
 * are the light's half extents along the buffer's axes (Q16.16 scene
 * units).  Returns 0 for a light of zero size, which then casts hard
 * shadows. */
int za_soft_setup(const za_light_buf *b, za_soft_state *sl, za_light_kind kind, int64_t hx_q16, int64_t hy_q16,
                  za_shadow_mode mode);

/* The half-width of the last receiver's search (soft: Q.8 texels,
 * along its wider axis; 0 when nothing is nearer the light than it may
 * block, or it is unknown): no texel farther from it can hide any of the
 * light from it. */
int64_t za_soft_search(const za_soft_state *sl);

/* After za_soft_setup: the fossum method's per-texel visibilities, written
 * into the layers' tags. */
void za_soft_prepare(za_light_buf *b, za_soft_state *sl);

/* Visibility (Q1.15) of the light from world point p of patch `patch` with
 * unit normal `normal` (world, Q2.30; cos_nl = N.L to the light's centre,
 * clamped > 0 for the bias).  soft: the part of the light behind the
 * point's tangent plane counts as hidden, and *aim (when not NULL) gets the
 * centre of the part of the light the point sees; fossum: the lookup. */
za_q1_15 za_soft_test(const za_light_buf *b, za_soft_state *sl, int patch, const za_vec3 *p,
                      const za_q2_30 normal[3], za_q2_30 cos_nl, za_bias_mode bias, za_vec3 *aim);

#endif
