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

/* Eye-space vector (any units, 64-bit) to world orientation: R^T v, keeping
 * the scale; inputs are shifted so that the products fit. */
static ZA_ALWAYS_INLINE void to_world_dir(const za_view *v, const int64_t e[3], int64_t w[3])
{
    unsigned sh = za_fit_shift3(e, NULL, 30);
    int64_t s[3];
    for (int i = 0; i < 3; i++)
        s[i] = za_asr64(e[i], sh);
    for (int k = 0; k < 3; k++)
        w[k] = s[0] * v->axis[0][k] + s[1] * v->axis[1][k] + s[2] * v->axis[2][k];
}

/* Shift both vectors down together until every component is below 2^30, so
 * that cross products fit in 63 bits. */
static void shrink_pair(int64_t a[3], int64_t b[3])
{
    unsigned sh = za_fit_shift3(a, b, 30);
    for (int i = 0; i < 3; i++) {
        a[i] = za_asr64(a[i], sh);
        b[i] = za_asr64(b[i], sh);
    }
}

za_q2_30 za_dot30(const za_q2_30 a[3], const za_q2_30 b[3])
{
    return (za_q2_30)za_round_shift64((int64_t)a[0] * b[0] + (int64_t)a[1] * b[1] + (int64_t)a[2] * b[2], 30);
}

int za_shade_normal(const za_view *v, const za_hpatch *leaf, za_q2_30 nn[3])
{
    int64_t du_e[3], dv_e[3], du[3], dv[3], n[3], toeye[3];
    za_q16 eq[3];
    za_vec3 p;
    for (int k = 0; k < 3; k++) {
        const int32_t *q = leaf->c[k];
        du_e[k] = ((int64_t)q[3] + q[15]) - ((int64_t)q[0] + q[12]);
        dv_e[k] = ((int64_t)q[12] + q[15]) - ((int64_t)q[0] + q[3]);
        eq[k] = za_view_h_to_q16(v, ((int64_t)q[0] + q[3] + q[12] + q[15]) / 4);
    }
    za_view_world_q16(v, eq, &p);
    to_world_dir(v, du_e, du);
    to_world_dir(v, dv_e, dv);
    shrink_pair(du, dv);
    n[0] = du[1] * dv[2] - du[2] * dv[1];
    n[1] = du[2] * dv[0] - du[0] * dv[2];
    n[2] = du[0] * dv[1] - du[1] * dv[0];
    /* shading needs no correctly rounded unit vector: the fast one is
     * within 2 LSB of Q2.30, far below a colour code (main's speed work) */
    if (!za_normalize3_fast(n, nn))
        return 0;
    /* two-sided: face the eye (only the sign of n . toeye matters;
     * |toeye| < 2^33 and |nn| <= 2^30 keep the dot product in 64 bits) */
    toeye[0] = (int64_t)v->origin.x - p.x;
    toeye[1] = (int64_t)v->origin.y - p.y;
    toeye[2] = (int64_t)v->origin.z - p.z;
    if (toeye[0] * nn[0] + toeye[1] * nn[1] + toeye[2] * nn[2] < 0)
        for (int k = 0; k < 3; k++)
            nn[k] = -nn[k];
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
