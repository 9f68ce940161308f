/* shadow_pass.h - light depth buffers (Williams 1978) and the shadow test
 * with Fossum's angle-dependent bias (TR-86-23, section 1.2).
 *
 * Each light renders the scene from its position into a static 512x512
 * buffer of depths along the light's axis (Q16.16 scene units), its frustum
 * fitted to the box of what the eye sees (section 3.3 fits the scene's
 * bounds; every point whose shadow is looked up is in that box, and every
 * blocker of such a point lies on a segment from the light into it, so
 * inside the same frustum: nothing is lost, and texels are spent only where
 * they are looked up).  Leaves (within 2x2 texels) are
 * point-sampled at texel centres as two triangles with a top-left fill rule,
 * so neighbouring pieces leave no holes, and depth is interpolated at each
 * texel centre.
 *
 * The test: a point at light depth w, looked up in texel t, is lit when
 * w - bias <= depth[t]; the four texels around the point are tested and
 * their results interpolated bilinearly (percentage-closer filtering), so a
 * hard shadow's edge is one texel wide instead of a staircase.  The bias is measured in texels of the light's
 * buffer at the point's depth (s = w / focal):
 *   tan:   bias = s * (ZA_BIAS_K0 + min(tan(theta), ZA_BIAS_TAN_MAX))
 *          theta = angle between the normal and the direction to the light;
 *          one texel's footprint tilted by theta spans s * tan(theta) in depth.
 *   const: bias = ZA_BIAS_CONST_TEXELS texels at the middle of the light's
 *          depth range, the same everywhere (the classic constant bias).
 */
#ifndef ZA_SHADOW_PASS_H
#define ZA_SHADOW_PASS_H

#include "subdivide.h"

#define ZA_LIGHT_SIZE 512
#define ZA_BIAS_K0_Q16 (ZA_Q16_ONE / 2)      /* 0.5 texel */
#define ZA_BIAS_TAN_MAX_Q16 (16 * ZA_Q16_ONE) /* tan cut-off: theta ~ 86.4 degrees */
#define ZA_BIAS_CONST_TEXELS_Q16 (3 * ZA_Q16_ONE / 2) /* 1.5 texels */
#define ZA_DEPTH_EMPTY INT32_MAX

/* Render light `li`'s depth buffer from `pos`, its frustum fitted to the n
 * points `fit` (see za_view_light). */
za_status za_shadow_build(int li, const za_scene *s, const za_vec3 *pos, const za_vec3 *fit, int n,
                          za_stats *stats, za_progress_fn progress, void *pctx, int *done, int total);

const za_view *za_shadow_view(int li);

/* Visibility (0..1 in Q1.15) of world point p whose unit normal gives
 * cos_nl = N.L (Q2.30, > 0) towards light li. */
za_q1_15 za_shadow_test(int li, const za_vec3 *p, za_q2_30 cos_nl, za_bias_mode mode);

/* Row y of light li's depth buffer (ZA_DEPTH_EMPTY where nothing was seen). */
const za_q16 *za_shadow_row(int li, int y);

#endif
