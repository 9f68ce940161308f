/* shade.h - a piece's normal and diffuse shading.
 *
 *   colour = ambient*kd + sum over lights of kd*colour*intensity*lit
 *   lit    = max(0, N.L) * vis  (the shadow pass, per pixel and light)
 *
 * with no distance falloff.  A piece's normal is the cross product of its
 * two mid-edge tangents ((P03 + P33) - (P00 + P30) and (P30 + P33) -
 * (P00 + P03)), which stays defined at a corner where a patch edge
 * collapses to a point; a point's, its corners' normals interpolated.
 * Patches are two-sided: the normal is turned towards the eye.  Nothing
 * here knows how a visibility was found.
 */
#ifndef ZA_SHADE_H
#define ZA_SHADE_H

#include "view.h"

/* A patch's shading constants: ambient * kd and kd * colour * intensity
 * of each light, Q16.16 (64-bit, saturated at 2^31). */
typedef struct {
    int n_lights;
    int64_t ambient[3];
    int64_t light[ZA_MAX_LIGHTS][3];
} za_shade_patch;

void za_shade_patch_setup(za_shade_patch *k, const za_scene *s, const za_vec3 *kd);

/* Colour (Q3.13, saturated at 8) of a point whose lights' lit values
 * (Q1.15) are lit[0..n_lights-1]; inline: the paint calls it for every
 * pixel of every piece. */
static inline void za_shade_colour(const za_shade_patch *k, const za_q1_15 *lit, int32_t col[3])
{
    int64_t r = k->ambient[0], g = k->ambient[1], b = k->ambient[2];
    /* light (kd x colour x intensity, Q16.16) and lit are >= 0: >> is exact */
    for (int l = 0; l < k->n_lights; l++) {
        r += k->light[l][0] * lit[l] >> 15;
        g += k->light[l][1] * lit[l] >> 15;
        b += k->light[l][2] * lit[l] >> 15;
    }
    /* Q16.16 to Q3.13, rounded, saturated at 8 */
    col[0] = za_min32((int32_t)za_round_shift64(za_min64(r, INT32_MAX), 3), 0xFFFF);
    col[1] = za_min32((int32_t)za_round_shift64(za_min64(g, INT32_MAX), 3), 0xFFFF);
    col[2] = za_min32((int32_t)za_round_shift64(za_min64(b, INT32_MAX), 3), 0xFFFF);
}

/* The normals (eye space) at the piece's corners P00, P03, P33, P30 (a
 * leaf's order): the cross products of its net's tangents there, all at one
 * scale (components below 2^30, not unit: their lengths vary as the
 * surface's parametric speed, smoothly, so that a weighted mean of them is
 * the mean of the directions to second order), on the side of its normal
 * (from its mid-edge tangents) and turned towards the eye; a corner without one (a
 * collapsed edge) takes that normal.  Interpolated over the piece they
 * follow the surface's curvature within it; `flat` (a planar patch): every
 * corner takes the piece's normal.  Returns 0 (out unset) when the piece
 * has no normal. */
int za_shade_corner_normals(const za_hpatch *piece, int flat, int32_t out[4][3]);

/* n . m, Q2.30, rounded (inline: a few instructions, called per pixel
 * and neighbour). */
static inline za_q2_30 za_dot30(const za_q2_30 a[3], const za_q2_30 b[3])
{
    return (za_q2_30)za_round_shift64((int64_t)a[0] * b[0] + (int64_t)a[1] * b[1] + (int64_t)a[2] * b[2], 30);
}

/* cos(n, the direction from p to `towards`) * vis, Q1.15: 0 when the
 * point faces away (inline: the soft pass's fill calls it per pixel). */
static ZA_ALWAYS_INLINE za_q1_15 za_shade_lit(const za_vec3 *p, const za_q2_30 n[3], const za_vec3 *towards, za_q1_15 vis)
{
    int64_t d[3] = {(int64_t)towards->x - p->x, (int64_t)towards->y - p->y, (int64_t)towards->z - p->z};
    za_q2_30 cs;
    if (vis == 0 || !za_unit_cos_fast(n, d, &cs) || cs <= 0)
        return 0;
    /* Q2.30 * Q1.15 -> Q1.15, rounded to nearest */
    return (za_q1_15)(((int64_t)cs * vis + (1 << 29)) >> 30);
}

#endif
