/* izb.h - the alias-free hard shadow test of a point light: an irregular
 * z-buffer (Aila & Laine 2004; Johnson, Lee, Burns & Mark 2005).
 *
 * The receivers (points on the surfaces the eye sees, known after the eye's
 * visibility pass) are projected into the light's view and binned into a
 * grid of cells over the light's image; then the light's blocker pieces (the
 * same pieces a light buffer would be built from, za_subdiv_walk_adaptive in
 * the light's view) are walked once, and each receiver in a cell a piece's
 * triangle touches is tested exactly: at its own position in the light's
 * image (integer edge functions, Q.7 light texels, edges inclusive so no
 * receiver falls between two triangles), and at its own depth, against the
 * triangle's plane (1/z codes, affine on the light's image: exact).  No
 * texel, no filter: the only approximations left are the pieces' flatness
 * and the receivers' rounding.
 *
 * A receiver at light depth z, its normal at theta to the light, is
 * shadowed by a triangle whose plane at the receiver's position is nearer
 * than code(z - bias) by more than the triangle's tolerance, where
 *   bias = za_shadow_bias(z, theta) / ZA_IZB_BIAS_DIV (the depth map's bias
 *          scaled down: no texel footprint to cover, only the receiver's
 *          own piece, which is flat within a fraction of it), or /
 *          ZA_IZB_BIAS_DIV_PLANAR on a planar patch (its pieces are its
 *          surface: only rounding to cover; a smaller bias leaks less where
 *          a blocker stands on it), and
 *   tolerance = the piece's same-surface tolerance (its depth slope over two
 *          texels, shadow_pass.c) for a piece of the receiver's own patch (a
 *          smooth surface does not shadow itself), else the piece's
 *          flatness: how far its control points stray from the bilinear
 *          patch of its corners, plus the twist of its two triangles (the
 *          surface lies within that distance of them: convex hull).
 *
 * Storage: the receivers live in the light's own layers, which a point
 * light under this test never fills (upper[j]: position, lower[j]: biased
 * depth code, patch, result; its two coverage bytes, unused as well: the
 * caller's note), their count in the light's za_izb_list, so that every
 * light's list fills in one pass over the pixels; the cells and the
 * receivers' order are static, shared by the lights (one walk at a time):
 * per cell (one texel, ZA_IZB_CELL_BITS)
 * the end of its receivers and their least code, 3 bytes each,
 * ZA_IZB_VIEW^2 cells; the order 3 bytes a receiver slot, ZA_LIGHT_TEXELS
 * slots (ZA_LIGHT_SIZE 512: 192 + 192 KiB + 768 KiB).
 *
 * Work: one walk of the light's pieces per batch of ZA_IZB_SLOTS
 * receivers; a branch over no unshadowed receiver, or behind every
 * unshadowed receiver under it (no code of it nearer than theirs by the
 * least tolerance: each cell keeps the least code of those not shadowed
 * yet), or below every unshadowed receiver under it (the plane bound of
 * its control points' images in light x, y and code: the surface lies in
 * their hull, the map to x / w, y / w, 1 / w being projective; tried per
 * patch and node size while it clears often enough to pay), is dropped
 * before the walk sets it up; each piece left tests the receivers of the
 * cells its box touches against its two triangles, set up at the first
 * receiver left in its box (pieces within about 2x2 texels: a receiver
 * meets a few pieces per surface over it).  The
 * pieces' depth caps are the light's guessed ones (za_shadow_plan, not
 * sized): a walk that meets a piece they leave open stops, has them sized
 * (za_shadow_plan_exact) and walks again from its start. */
#ifndef ZA_IZB_H
#define ZA_IZB_H

#include "light.h"

/* The light's view for the test: pieces within 2x2 of its texels. */
#ifndef ZA_IZB_VIEW
#define ZA_IZB_VIEW (ZA_LIGHT_SIZE / 2)
#endif
#define ZA_IZB_SLOTS (ZA_LIGHT_TEXELS < (1 << 24) ? ZA_LIGHT_TEXELS : (1 << 24) - 1)
#ifndef ZA_IZB_BIAS_DIV
#define ZA_IZB_BIAS_DIV 8
#endif
#ifndef ZA_IZB_BIAS_DIV_PLANAR
#define ZA_IZB_BIAS_DIV_PLANAR 32
#endif

/* A light's receiver list (the receivers themselves in its buffer): how
 * many, and the rows of cells they lie in (none when rows_lo > rows_hi).
 * One per light, so that the lights' lists fill together. */
typedef struct {
    uint32_t n;
    int32_t rows_lo, rows_hi;
} za_izb_list;

/* Empty receiver list r (for scene s). */
void za_izb_begin(za_izb_list *r, const za_scene *s);
/* Receivers left before r is full. */
uint32_t za_izb_room(const za_izb_list *r);
/* Add world point p of patch `patch` (cos_nl = N.L > 0, Q2.30) as the next
 * receiver of r, kept in light buffer b (r must have room), with 16 bits
 * of the caller's, `note`. */
void za_izb_add(za_izb_list *r, za_light_buf *b, const za_vec3 *p, int patch, za_q2_30 cos_nl, za_bias_mode bias,
                uint16_t note);
/* Bin r's receivers and walk the scene's pieces in b's view (b's last
 * plan), marking every shadowed receiver. */
void za_izb_run(const za_izb_list *r, za_light_buf *b, const za_scene *s, za_stats *stats);
/* Whether receiver j (in the order added) is shadowed. */
int za_izb_shadowed(const za_light_buf *b, uint32_t j);
/* Receiver j's note. */
uint16_t za_izb_note(const za_light_buf *b, uint32_t j);

/* Whether the patch's 16 control points lie within 4 LSB (Q16.16) of the
 * plane of its corners P00 P03 P30: its pieces are its surface exactly,
 * one normal. */
int za_patch_planar(const za_patch *pt);

#endif
