/* shade.h - a piece's position, normal and diffuse colour.
 *
 *   colour = ambient*kd + sum over lights of kd*colour*intensity*max(0, N.L)*vis
 *
 * with no distance falloff.  The piece's point is the mean of its four
 * corners; its normal the cross product of its two mid-edge tangents
 * ((P03 + P33) - (P00 + P30) and (P30 + P33) - (P00 + P03)), which stays
 * defined at a corner where a patch edge collapses to a point.  Patches are
 * two-sided: the normal is turned towards the eye.
 */
#ifndef ZA_SHADE_H
#define ZA_SHADE_H

#include "view.h"

typedef struct {
    const za_scene *scene;
    const za_view *eye;
    za_bias_mode bias;
    int soft;                            /* area lights through za_soft_test */
    int ambient;                         /* add ambient * kd */
    za_vec3 light_pos[ZA_MAX_LIGHTS];    /* where each light shades from, Q16.16 world */
    int64_t light_rgb[ZA_MAX_LIGHTS][3]; /* colour * intensity * weight, Q16.16 in 64 bits */
    int32_t weight[ZA_MAX_LIGHTS];       /* share of the light in this pass, Q1.15 (0 = off) */
} za_shade_ctx;

/* Every light at full weight, ambient on. */
void za_shade_setup(za_shade_ctx *c, const za_scene *s, const za_view *eye, za_bias_mode bias,
                    int soft, const za_vec3 *light_pos);
/* Only light l, from pos, at weight (Q1.15), no ambient: one sample of a
 * light spread over its area. */
void za_shade_only(za_shade_ctx *c, int l, const za_vec3 *pos, int32_t weight);

/* Colour (Q16.16 linear, >= 0) and per-light visibility of a leaf, both
 * scaled by the lights' weights. */
void za_shade_piece(const za_shade_ctx *c, const za_hpatch *leaf, int patch, const za_vec3 *kd,
                    za_q16 rgb[3], za_q1_15 vis[ZA_MAX_LIGHTS]);

#endif
