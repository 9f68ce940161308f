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

za_q2_30 za_dot30(const za_q2_30 a[3], const za_q2_30 b[3])
{
    return (za_q2_30)za_round_shift64((int64_t)a[0] * b[0] + (int64_t)a[1] * b[1] + (int64_t)a[2] * b[2], 30);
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

/* |x| (x > INT64_MIN). */
static uint64_t magnitude(int64_t x) { return x < 0 ? (uint64_t)0 - (uint64_t)x : (uint64_t)x; }

/* The right shift that brings the n 3-vectors at v below 2^30: the bit length of
 * their components' OR is the largest's (za_fit_shift3 over all of them). */
static unsigned fit_shift30(const int64_t *v, int n)
{
    uint64_t m = 0;
    unsigned b;
    for (int i = 0; i < 3 * n; i++)
        m |= magnitude(v[i]);
    b = za_bit_length64(m);
    return b > 30 ? b - 30 : 0;
}

int za_shade_corner_normals(const za_hpatch *leaf, int flat, int32_t out[4][3])
{
    int64_t t[10][3] = {{0}}, c[5][3] = {{0}}, facing = 0;
    unsigned sh;
    /* flat: every corner the mid-edge normal (the others stay 0) */
    if (!flat) {
        tangent(leaf, 1, 1, 0, 0, t[0]), tangent(leaf, 4, 4, 0, 0, t[1]);
        tangent(leaf, 3, 3, 2, 2, t[2]), tangent(leaf, 7, 7, 3, 3, t[3]);
        tangent(leaf, 15, 15, 14, 14, t[4]), tangent(leaf, 15, 15, 11, 11, t[5]);
        tangent(leaf, 13, 13, 12, 12, t[6]), tangent(leaf, 12, 12, 8, 8, t[7]);
    }
    tangent(leaf, 3, 15, 0, 12, t[8]), tangent(leaf, 12, 15, 0, 3, t[9]);
    sh = fit_shift30(t[0], 10); /* one scale for all (the largest pair's): the corners' lengths compare */
    for (int i = flat ? 4 : 0; i < 5; i++) {
        const int64_t du[3] = {za_asr64(t[2 * i][0], sh), za_asr64(t[2 * i][1], sh), za_asr64(t[2 * i][2], sh)};
        const int64_t dv[3] = {za_asr64(t[2 * i + 1][0], sh), za_asr64(t[2 * i + 1][1], sh),
                               za_asr64(t[2 * i + 1][2], sh)};
        c[i][0] = du[1] * dv[2] - du[2] * dv[1];
        c[i][1] = du[2] * dv[0] - du[0] * dv[2];
        c[i][2] = du[0] * dv[1] - du[1] * dv[0];
    }
    sh = fit_shift30(c[0], 5);
    for (int i = flat ? 4 : 0; i < 5; i++)
        for (int k = 0; k < 3; k++)
            c[i][k] = za_asr64(c[i][k], sh); /* < 2^30: dot products fit */
    if (!c[4][0] && !c[4][1] && !c[4][2])
        return 0;
    for (int k = 0; k < 3; k++) /* away from the eye (the origin): c[4] . (corners' sum) > 0 (|sum| < 2^34) */
        facing += c[4][k] * za_asr64((int64_t)leaf->c[k][0] + leaf->c[k][3] + leaf->c[k][12] + leaf->c[k][15], 4);
    for (int i = 0; i < 4; i++) {
        int flip;
        if (!c[i][0] && !c[i][1] && !c[i][2]) /* a collapsed edge: the mid-edge normal, at the */
            for (int k = 0; k < 3; k++)        /* corners' scale (tangents 3x as long) */
                c[i][k] = c[4][k] / 9;
        /* on the piece's side, then towards the eye */
        flip = (c[4][0] * c[i][0] + c[4][1] * c[i][1] + c[4][2] * c[i][2] < 0) != (facing > 0);
        for (int k = 0; k < 3; k++)
            out[i][k] = (int32_t)(flip ? -c[i][k] : c[i][k]);
    }
    return 1;
}

za_q1_15 za_shade_lit(const za_vec3 *p, const za_q2_30 n[3], const za_vec3 *towards, za_q1_15 vis)
{
    int64_t d[3] = {(int64_t)towards->x - p->x, (int64_t)towards->y - p->y, (int64_t)towards->z - p->z};
    za_q2_30 ln[3], cs;
    if (vis == 0 || !za_normalize3_fast(d, ln) || (cs = za_dot30(n, ln)) <= 0)
        return 0;
    /* Q2.30 * Q1.15 -> Q1.15, rounded to nearest */
    return (za_q1_15)(((int64_t)cs * vis + (1 << 29)) >> 30);
}
