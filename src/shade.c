/* shade.c - normals and diffuse shading of pieces. */
#include "shade.h"
#include "shadow_pass.h"
#include "soft_shadow.h"

static void set_light(za_shade_ctx *c, int l, const za_vec3 *pos, int32_t weight)
{
    const za_light *li = &c->scene->lights[l];
    const za_q16 col[3] = {li->color.x, li->color.y, li->color.z};
    c->light_pos[l] = *pos;
    c->weight[l] = weight;
    for (int k = 0; k < 3; k++) /* colour and intensity are >= 0: no overflow in 64 bits */
        c->light_rgb[l][k] = (((int64_t)col[k] * li->intensity) >> 16) * weight >> 15;
}

void za_shade_setup(za_shade_ctx *c, const za_scene *s, const za_view *eye, za_bias_mode bias,
                    int soft, const za_vec3 *light_pos)
{
    c->scene = s;
    c->eye = eye;
    c->bias = bias;
    c->soft = soft;
    c->ambient = 1;
    for (int l = 0; l < s->n_lights; l++)
        set_light(c, l, &light_pos[l], ZA_Q1_15_ONE);
}

void za_shade_only(za_shade_ctx *c, int l, const za_vec3 *pos, int32_t weight)
{
    c->ambient = 0;
    for (int i = 0; i < c->scene->n_lights; i++)
        c->weight[i] = 0;
    set_light(c, l, pos, weight);
}

/* Eye-space vector (any units, 64-bit) to world orientation: R^T v, keeping
 * the scale; inputs are shifted so that the products fit. */
static void to_world_dir(const za_view *v, const int64_t e[3], int64_t w[3])
{
    unsigned sh = za_fit_shift3(e, NULL, 30);
    int64_t s[3];
    for (int i = 0; i < 3; i++)
        s[i] = za_asr64(e[i], sh);
    for (int k = 0; k < 3; k++)
        w[k] = s[0] * v->axis[0][k] + s[1] * v->axis[1][k] + s[2] * v->axis[2][k];
}

static void cross(const int64_t a[3], const int64_t b[3], int64_t out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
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

#define MIN_COS (ZA_Q2_30_ONE / 64) /* the bias of a point edge-on to a light's centre */

static za_q2_30 dot30(const za_q2_30 a[3], const za_q2_30 b[3])
{
    return (za_q2_30)za_round_shift64((int64_t)a[0] * b[0] + (int64_t)a[1] * b[1] + (int64_t)a[2] * b[2], 30);
}

void za_shade_piece(const za_shade_ctx *c, const za_hpatch *leaf, int patch, const za_vec3 *kd,
                    za_q16 rgb[3], za_q1_15 vis[ZA_MAX_LIGHTS])
{
    const za_view *v = c->eye;
    const za_scene *s = c->scene;
    int64_t du_e[3], dv_e[3], du[3], dv[3], n[3], pe[3], toeye[3];
    za_q2_30 nn[3];
    za_vec3 p;
    za_q16 eq[3];
    for (int k = 0; k < 3; k++) {
        const int32_t *q = leaf->c[k];
        du_e[k] = ((int64_t)q[3] + q[15]) - ((int64_t)q[0] + q[12]);
        dv_e[k] = ((int64_t)q[12] + q[15]) - ((int64_t)q[0] + q[3]);
        pe[k] = ((int64_t)q[0] + q[3] + q[12] + q[15]) / 4;
        eq[k] = za_view_h_to_q16(v, pe[k]);
    }
    za_view_world_q16(v, eq, &p);
    to_world_dir(v, du_e, du);
    to_world_dir(v, dv_e, dv);
    shrink_pair(du, dv);
    cross(du, dv, n);
    toeye[0] = (int64_t)v->origin.x - p.x;
    toeye[1] = (int64_t)v->origin.y - p.y;
    toeye[2] = (int64_t)v->origin.z - p.z;

    {
        const za_q16 amb[3] = {s->ambient.x, s->ambient.y, s->ambient.z};
        const za_q16 kdv[3] = {kd->x, kd->y, kd->z};
        /* shading needs no correctly rounded unit vector: the fast one is
         * within 2 LSB of Q2.30, far below a colour code */
        int have_n = za_normalize3_fast(n, nn);
        /* two-sided: face the eye (only the sign of n . toeye matters;
         * |toeye| < 2^33 and |nn| <= 2^30 keep the dot product in 64 bits) */
        if (have_n && toeye[0] * nn[0] + toeye[1] * nn[1] + toeye[2] * nn[2] < 0)
            for (int k = 0; k < 3; k++)
                nn[k] = -nn[k];
        int64_t sum[3];
        for (int k = 0; k < 3; k++)
            sum[k] = c->ambient ? ((int64_t)amb[k] * kdv[k]) >> 16 : 0;
        for (int l = 0; l < s->n_lights; l++) {
            int64_t L[3] = {(int64_t)c->light_pos[l].x - p.x, (int64_t)c->light_pos[l].y - p.y,
                            (int64_t)c->light_pos[l].z - p.z};
            za_q2_30 ln[3], cs;
            vis[l] = 0;
            if (c->weight[l] == 0 || !have_n || !za_normalize3_fast(L, ln))
                continue;
            cs = dot30(nn, ln);
            if (c->soft && za_soft_direct(l)) {
                /* an area light: part of it may be in front of the surface
                 * even when its centre is not; shade towards the centre of
                 * the part that is seen */
                za_vec3 aim = c->light_pos[l];
                int64_t La[3];
                vis[l] = za_soft_test(l, patch, &p, nn, cs > MIN_COS ? cs : MIN_COS, c->bias, &aim);
                La[0] = (int64_t)aim.x - p.x, La[1] = (int64_t)aim.y - p.y, La[2] = (int64_t)aim.z - p.z;
                if (vis[l] == 0 || !za_normalize3_fast(La, ln) || (cs = dot30(nn, ln)) <= 0) {
                    vis[l] = (za_q1_15)(((int32_t)vis[l] * c->weight[l] + (1 << 14)) >> 15);
                    continue;
                }
            } else {
                if (cs <= 0)
                    continue; /* facing away: the surface itself hides the light */
                vis[l] = c->soft ? za_soft_test(l, patch, &p, nn, cs, c->bias, NULL) : za_shadow_test(l, &p, cs, c->bias);
                if (vis[l] == 0)
                    continue;
            }
            for (int k = 0; k < 3; k++) {
                /* kd * light * cos * vis, all non-negative, Q16.16, each
                 * product truncated; saturated at 2^15 before the multiply */
                int64_t t = ((int64_t)kdv[k] * za_min64(c->light_rgb[l][k], (int64_t)1 << 31)) >> 16;
                t = za_min64(t, (int64_t)1 << 31) * cs >> 30;
                sum[k] += t * vis[l] >> 15;
            }
            vis[l] = (za_q1_15)(((int32_t)vis[l] * c->weight[l] + (1 << 14)) >> 15);
        }
        for (int k = 0; k < 3; k++)
            rgb[k] = (za_q16)za_min64(sum[k], INT32_MAX);
    }
}
