/* shade.c - normals and diffuse shading of pieces (see shade.h). */
#include "shade.h"

void za_shade_patch_setup(za_shade_patch *k, const za_scene *s, const za_vec3 *kd)
{
    const za_q16 amb[3] = {s->ambient.x, s->ambient.y, s->ambient.z};
    const za_q16 kdv[3] = {kd->x, kd->y, kd->z};
    k->n_lights = s->n_lights;
    for (int c = 0; c < 3; c++)
        k->ambient[c] = ((int64_t)amb[c] * kdv[c]) >> 16;
    for (int l = 0; l < s->n_lights; l++) {
        const za_light *li = &s->lights[l];
        const za_q16 col[3] = {li->color.x, li->color.y, li->color.z};
        for (int c = 0; c < 3; c++) {
            /* colour and intensity are >= 0: no overflow in 64 bits; each
             * product truncated, saturated at 2^15 */
            int64_t rgb = za_min64(((int64_t)col[c] * li->intensity) >> 16, (int64_t)1 << 31);
            k->light[l][c] = za_min64(((int64_t)kdv[c] * rgb) >> 16, (int64_t)1 << 31);
        }
    }
}

/* The tangents of the net at corner k (P00, P03, P33, P30), along u and
 * along v: its edges from that corner to the next control points (twice);
 * the mid-edge tangents ((P03 + P33) - (P00 + P30) and (P30 + P33) - (P00 + P03),
 * the piece's normal, defined where a patch edge collapses) as the fifth:
 * q[a] + q[b] - q[c] - q[d] per coordinate (|.| < 2^34).  Inline with
 * constant indices: the loads need no table. */
static ZA_ALWAYS_INLINE void tangent(const za_hpatch *p, int a, int b, int c, int d, int64_t t[3])
{
    t[0] = (int64_t)p->c[0][a] + p->c[0][b] - p->c[0][c] - p->c[0][d];
    t[1] = (int64_t)p->c[1][a] + p->c[1][b] - p->c[1][c] - p->c[1][d];
    t[2] = (int64_t)p->c[2][a] + p->c[2][b] - p->c[2][c] - p->c[2][d];
}

/* The OR of v's magnitudes: its bit length is the largest's (so the OR of
 * several vectors' gives za_fit_shift3's shift over all of them). */
static ZA_ALWAYS_INLINE uint64_t mag3(const int64_t v[3])
{
    return za_magnitude64(v[0]) | za_magnitude64(v[1]) | za_magnitude64(v[2]);
}

/* c = (du >> sh) x (dv >> sh). */
static ZA_ALWAYS_INLINE void cross_shifted(const int64_t du[3], const int64_t dv[3], unsigned sh, int64_t c[3])
{
    const int64_t a0 = za_asr64(du[0], sh), a1 = za_asr64(du[1], sh), a2 = za_asr64(du[2], sh);
    const int64_t b0 = za_asr64(dv[0], sh), b1 = za_asr64(dv[1], sh), b2 = za_asr64(dv[2], sh);
    c[0] = a1 * b2 - a2 * b1;
    c[1] = a2 * b0 - a0 * b2;
    c[2] = a0 * b1 - a1 * b0;
}

static ZA_ALWAYS_INLINE void shift3(int64_t c[3], unsigned sh)
{
    c[0] = za_asr64(c[0], sh);
    c[1] = za_asr64(c[1], sh);
    c[2] = za_asr64(c[2], sh);
}

/* Corner normal c (the mid-edge normal n when c is 0: a collapsed edge,
 * at the corners' scale, tangents 3x as long) on n's side, then towards
 * the eye (facing > 0: n faces away). */
static ZA_ALWAYS_INLINE void corner_out(const int64_t c[3], const int64_t n[3], int facing_away, int32_t out[3])
{
    int64_t d[3] = {c[0], c[1], c[2]};
    int flip;
    if (!d[0] && !d[1] && !d[2])
        d[0] = n[0] / 9, d[1] = n[1] / 9, d[2] = n[2] / 9;
    flip = (n[0] * d[0] + n[1] * d[1] + n[2] * d[2] < 0) != facing_away;
    out[0] = (int32_t)(flip ? -d[0] : d[0]);
    out[1] = (int32_t)(flip ? -d[1] : d[1]);
    out[2] = (int32_t)(flip ? -d[2] : d[2]);
}

int za_shade_corner_normals(const za_hpatch *leaf, int flat, int32_t out[4][3])
{
    int64_t t[10][3], c[5][3] = {{0}}, facing = 0;
    unsigned sh;
    tangent(leaf, 3, 15, 0, 12, t[8]), tangent(leaf, 12, 15, 0, 3, t[9]);
    if (flat) { /* every corner the mid-edge normal (c[0..3] stay 0) */
        sh = za_shift_below(mag3(t[8]) | mag3(t[9]), 30);
        cross_shifted(t[8], t[9], sh, c[4]);
        shift3(c[4], za_shift_below(mag3(c[4]), 30));
    } else {
        tangent(leaf, 1, 1, 0, 0, t[0]), tangent(leaf, 4, 4, 0, 0, t[1]);
        tangent(leaf, 3, 3, 2, 2, t[2]), tangent(leaf, 7, 7, 3, 3, t[3]);
        tangent(leaf, 15, 15, 14, 14, t[4]), tangent(leaf, 15, 15, 11, 11, t[5]);
        tangent(leaf, 13, 13, 12, 12, t[6]), tangent(leaf, 12, 12, 8, 8, t[7]);
        /* one scale for all (the largest pair's): the corners' lengths compare */
        sh = za_shift_below(mag3(t[0]) | mag3(t[1]) | mag3(t[2]) | mag3(t[3]) | mag3(t[4]) | mag3(t[5]) | mag3(t[6]) |
                     mag3(t[7]) | mag3(t[8]) | mag3(t[9]), 30);
        cross_shifted(t[0], t[1], sh, c[0]), cross_shifted(t[2], t[3], sh, c[1]);
        cross_shifted(t[4], t[5], sh, c[2]), cross_shifted(t[6], t[7], sh, c[3]);
        cross_shifted(t[8], t[9], sh, c[4]);
        sh = za_shift_below(mag3(c[0]) | mag3(c[1]) | mag3(c[2]) | mag3(c[3]) | mag3(c[4]), 30);
        shift3(c[0], sh), shift3(c[1], sh), shift3(c[2], sh), shift3(c[3], sh), shift3(c[4], sh); /* < 2^30: dot products fit */
    }
    if (!c[4][0] && !c[4][1] && !c[4][2])
        return 0;
    for (int k = 0; k < 3; k++) /* away from the eye (the origin): c[4] . (corners' sum) > 0 (|sum| < 2^34) */
        facing += c[4][k] * za_asr64((int64_t)leaf->c[k][0] + leaf->c[k][3] + leaf->c[k][12] + leaf->c[k][15], 4);
    corner_out(c[0], c[4], facing > 0, out[0]), corner_out(c[1], c[4], facing > 0, out[1]);
    corner_out(c[2], c[4], facing > 0, out[2]), corner_out(c[3], c[4], facing > 0, out[3]);
    return 1;
}
