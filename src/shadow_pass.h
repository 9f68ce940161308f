/* shadow_pass.h - light buffers (Williams 1978, Fossum TR-86-23 section 2.2)
 * and the hard shadow test with Fossum's angle-dependent bias (section 1.2).
 *
 * Each light renders the scene from its centre into two static 512x512
 * layers: the upper (the closest surface at each texel) and the lower (the
 * next surface: a different one, not another piece of the same).  A layer
 * texel is 32 bits: a 24-bit depth code and an 8-bit alpha.  The depth code
 * is 1/z, affine over [1/far, 1/near] of the light's depth range (0 = empty,
 * larger = nearer): 1/z interpolates exactly across a plane on screen, and
 * the soft-shadow geometry needs 1/z_blocker - 1/z_receiver.  The alpha holds
 * a 7-bit tag of the patch seen and 1 bit of its orientation (so the soft
 * pass knows which neighbouring texels belong to one surface); the fossum
 * method overwrites it with the layer's visibility.
 *
 * The frustum is fitted to the points it is given (section 3.3 fits the
 * scene's bounds): render.c passes the window where shadows can fall
 * (shadow_fit.h), else the box of what the eye sees; every point whose
 * shadow is looked up is in it, and every blocker of such a point lies on
 * a segment from the light into it, so inside the same frustum: nothing is
 * lost, and texels go where they are looked up.  A rectangle light looks along its normal with its edges
 * as axes, a segment light has its segment along the buffer's x axis, so
 * that each light is axis-aligned in its own buffer.  Patches are split
 * adaptively to pieces within ZA_DRAWN_PIECE_TEXELS (3x3) texels,
 * point-sampled at texel centres as two triangles with a top-left rule.
 * Within 3 texels a piece's chord strays from a surface of radius R by
 * (3 t)^2 / 8R, under a tenth of a texel t for R > 11 t; against 2x2
 * pieces the light walks cut 2.8 times fewer (testbed_soft 92,411 ->
 * 32,768 leaves) and the oracle's figures move by at most 0.0002 (4x4:
 * testbed_soft's green penumbra RMSE 0.0976 -> 0.0990).  The alias-free
 * test's pieces (izb.h) stay within ZA_LEAF_PX.
 *
 * The hard test: a point at light depth w, looked up around texel t, is lit
 * when w - bias <= depth[t]; the four texels around the point are tested and
 * their results interpolated bilinearly (percentage-closer filtering).  The
 * bias is measured in texels at the point's depth (s = w / focal):
 *   tan:   bias = s * (ZA_BIAS_K0 + min(tan(theta), ZA_BIAS_TAN_MAX))
 *          theta = angle between the normal and the direction to the light;
 *          one texel's footprint tilted by theta spans s * tan(theta) in depth.
 *   const: bias = ZA_BIAS_CONST_TEXELS texels at the middle of the light's
 *          depth range, the same everywhere (the classic constant bias).
 */
#ifndef ZA_SHADOW_PASS_H
#define ZA_SHADOW_PASS_H

#include "budget.h"
#include "light_thin.h"

#define ZA_LIGHT_SIZE ZA_LIGHT_MAP_SIZE
#define ZA_BIAS_K0_Q16 (ZA_Q16_ONE / 2)               /* 0.5 texel */
#define ZA_BIAS_TAN_MAX_Q16 (16 * ZA_Q16_ONE)         /* tan cut-off: theta ~ 86.4 degrees */
#define ZA_BIAS_CONST_TEXELS_Q16 (3 * ZA_Q16_ONE / 2) /* 1.5 texels */
#define ZA_DRAWN_PIECE_TEXELS 3 /* a drawn buffer's pieces fall within 3x3 texels */

#define ZA_LIGHT_TEXELS (ZA_LIGHT_SIZE * ZA_LIGHT_SIZE)

/* One light's buffers and the constants to read them. */
typedef struct {
    za_view view;
    int64_t inv_far, inv_near; /* 2^48 / depth (Q16.16): 1/z in units of 2^-32 */
    uint32_t upper[ZA_LIGHT_TEXELS], lower[ZA_LIGHT_TEXELS]; /* texels (formats.h) */
    uint8_t cover[2][ZA_LIGHT_TEXELS]; /* six-buffer variant: the layers' area coverage (255 = 1) */
    int has_cover;                     /* cover holds this frame's coverage */
    int8_t cap[ZA_MAX_PATCHES];        /* each patch's depth cap in the last build (the coverage walk's too) */
    int piece_px;                      /* its pieces' size: ZA_DRAWN_PIECE_TEXELS drawn, else ZA_LEAF_PX */
    uint64_t planned;                  /* the leaves of one walk with those caps */
    int lazy;                          /* cap[] is the first level's, not sized yet (za_shadow_plan_exact) */
    uint64_t allowance;                /* the allowance za_shadow_plan_exact sizes within */
    int index;                         /* its light's index (the statistics' coarser_light) */
    int drawn;                         /* the plan drew the layers: za_shadow_draw need not walk again */
    uint32_t drawn_leaves, drawn_dropped; /* what that walk cut and dropped, for the draw's stats */
    int drawn_depth;                   /* its deepest leaf */
    int32_t drawn_box[4];              /* x0, x1, y0, y1: the layers' texels outside are empty (x0 > x1: all), and
                                          the next drawing clears inside only */
    za_thin_set thin;                  /* the texels of pieces thinner than a texel, with their depth spans */
} za_light_buf;

/* Light b's view from `pos` (size x size texels, <= ZA_LIGHT_SIZE), its
 * frustum fitted to the n points `fit` (see za_view_light), its depth range
 * and its patches' depths planned to cut at most `allowance` leaves (*plan
 * says how); `axis_u`, when not NULL, is a direction the buffer's x axis is
 * aligned with; `normal`, when not NULL, is the view axis (a rectangle's
 * normal, towards the scene).  Then, where the layers are needed (not the
 * alias-free test, izb.h, which walks the pieces itself), za_shadow_draw
 * renders them (progress per patch).
 *
 * `draw` says that they will be (pieces within ZA_DRAWN_PIECE_TEXELS, else
 * ZA_LEAF_PX): then the plan's sizing walk at the first
 * level (budget.h) cuts and draws its leaves as it counts them, and when
 * no patch is left open there (the budget is not reached: every patch's
 * depth is that walk's) that is the plan and the layers, bit for bit those
 * of a plan and a draw, in one walk instead of two; else the layers are
 * drawn again by za_shadow_draw after za_plan_light.
 *
 * Not drawn (the alias-free test, whose walks cut only the pieces over its
 * receivers): no sizing walk; every patch gets the first level for half
 * the allowance (b->lazy), deepened level by level where
 * za_subdiv_depth_guess asks while the bound sum(4^cap) stays within that
 * half, *plan that bound.  A walk at those caps that meets no piece left
 * open at them (za_sizing.open) cuts what it would cut at za_plan_light's
 * depths (when the budget does not cut those short), piece for piece; one
 * that does has the plan sized by
 * za_shadow_plan_exact within the other half, and walks again.  `index`
 * is the light's, for the statistics. */
za_status za_shadow_plan(za_light_buf *b, const za_scene *s, const za_vec3 *pos, const za_vec3 *fit, int n,
                         const int64_t *axis_u, const int64_t *normal, int size, uint64_t allowance, int draw,
                         int index, za_plan *plan);
/* b's depths sized by za_plan_light when they are the first level's
 * (b->lazy; else nothing), its coarser patches noted in stats; b->planned
 * its leaves (of one walk, the caller's to count). */
void za_shadow_plan_exact(za_light_buf *b, const za_scene *s, za_stats *stats);
/* (b's depths sized first when they are the first level's.) */
za_status za_shadow_draw(za_light_buf *b, const za_scene *s, za_stats *stats, za_progress_fn progress, void *pctx,
                         int *done, int total);

/* The six-buffer variant (section 2.3): a second walk of light li's pieces
 * (the same as its last build's)
 * sums each one's exact area coverage of its texels into the layer its
 * depth matches, so that a blocker covering part of its texel can block
 * only that part. */
void za_shadow_coverage(za_light_buf *b, const za_scene *s, za_stats *stats);

/* b's layers hold something else now (the alias-free test's receivers):
 * the next drawing clears them whole, not only its last drawn_box. */
void za_shadow_layers_used(za_light_buf *b);

/* A light piece's corner codes z[] (in za_leaf's order). */
void za_shadow_corner_codes(const za_light_buf *b, const za_leaf *l, int32_t z[4]);

/* Depth code of a depth along the light's axis (Q16.16), and back. */
int32_t za_shadow_code(const za_light_buf *b, int64_t z_q16);
za_q16 za_shadow_depth(const za_light_buf *b, int32_t code);

/* The bias (Q16.16 scene units) at light depth z for cos(theta) = cos_nl. */
int64_t za_shadow_bias(const za_light_buf *b, int64_t z_q16, za_q2_30 cos_nl, za_bias_mode mode);

/* Hard visibility (0..1 in Q1.15, filtered) of world point p whose unit
 * normal gives cos_nl = N.L (Q2.30, > 0) towards the light of b. */
za_q1_15 za_shadow_test(const za_light_buf *b, const za_vec3 *p, za_q2_30 cos_nl, za_bias_mode mode);

#endif
