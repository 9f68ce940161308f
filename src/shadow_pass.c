/* shadow_pass.c - light depth buffers and the biased shadow test. */
#include "shadow_pass.h"

#define TEXELS (ZA_LIGHT_SIZE * ZA_LIGHT_SIZE)

static za_view light_view[ZA_MAX_LIGHTS];
static za_q16 light_depth[ZA_MAX_LIGHTS][TEXELS]; /* Q16.16 scene units along the light's axis */

typedef struct {
    za_q16 *buf;
    const za_view *v;
    uint32_t leaves;
    int max_depth;
} build_ctx;

/* Twice the signed area of (a, b, p), Q.14. */
static int64_t edge_fn(int32_t ax, int32_t ay, int32_t bx, int32_t by, int32_t px, int32_t py)
{
    return (int64_t)(bx - ax) * (py - ay) - (int64_t)(by - ay) * (px - ax);
}

/* Top-left rule: a sample exactly on edge a->b belongs to the triangle when
 * the edge points down, or right along a row; the reversed edge of the
 * neighbouring triangle then does not, so no sample is taken twice or lost. */
static int owns_edge(int32_t ax, int32_t ay, int32_t bx, int32_t by)
{
    return by > ay || (by == ay && bx > ax);
}

static void raster_triangle(build_ctx *c, const int32_t *x, const int32_t *y, const za_q16 *z,
                            int i0, int i1, int i2)
{
    int64_t area = edge_fn(x[i0], y[i0], x[i1], y[i1], x[i2], y[i2]);
    int32_t xmin, xmax, ymin, ymax;
    if (area == 0)
        return;
    if (area < 0) { /* make it positive so the fill rule sees one orientation */
        int t = i1;
        i1 = i2;
        i2 = t;
        area = -area;
    }
    xmin = za_max32(za_asr32(za_min32(x[i0], za_min32(x[i1], x[i2])), ZA_SUBPX_BITS), 0);
    xmax = za_min32(za_asr32(za_max32(x[i0], za_max32(x[i1], x[i2])), ZA_SUBPX_BITS), c->v->width - 1);
    ymin = za_max32(za_asr32(za_min32(y[i0], za_min32(y[i1], y[i2])), ZA_SUBPX_BITS), 0);
    ymax = za_min32(za_asr32(za_max32(y[i0], za_max32(y[i1], y[i2])), ZA_SUBPX_BITS), c->v->height - 1);
    for (int32_t ty = ymin; ty <= ymax; ty++)
        for (int32_t tx = xmin; tx <= xmax; tx++) {
            int32_t px = tx * ZA_SUBPX_ONE + ZA_SUBPX_ONE / 2, py = ty * ZA_SUBPX_ONE + ZA_SUBPX_ONE / 2;
            int64_t e0 = edge_fn(x[i1], y[i1], x[i2], y[i2], px, py);
            int64_t e1 = edge_fn(x[i2], y[i2], x[i0], y[i0], px, py);
            int64_t e2 = edge_fn(x[i0], y[i0], x[i1], y[i1], px, py);
            za_q16 d, *t;
            if (e0 < 0 || e1 < 0 || e2 < 0)
                continue;
            if ((e0 == 0 && !owns_edge(x[i1], y[i1], x[i2], y[i2])) ||
                (e1 == 0 && !owns_edge(x[i2], y[i2], x[i0], y[i0])) ||
                (e2 == 0 && !owns_edge(x[i0], y[i0], x[i1], y[i1])))
                continue;
            /* barycentric depth at the texel centre, rounded to nearest */
            d = (za_q16)za_div_round64(e0 * z[i0] + e1 * z[i1] + e2 * z[i2], area);
            t = &c->buf[ty * ZA_LIGHT_SIZE + tx];
            if (d < *t)
                *t = d;
        }
}

static void build_leaf(void *ctx, const za_leaf *l)
{
    build_ctx *c = ctx;
    if (l->depth > c->max_depth)
        c->max_depth = l->depth;
    za_q16 z[4];
    for (int i = 0; i < 4; i++)
        z[i] = za_view_h_to_q16(c->v, l->hp->c[2][za_corner_index[i]]);
    raster_triangle(c, l->sx, l->sy, z, 0, 1, 2);
    raster_triangle(c, l->sx, l->sy, z, 0, 2, 3);
    c->leaves++;
}

za_status za_shadow_build(int li, const za_scene *s, const za_vec3 *pos, const za_vec3 *fit, int n,
                          za_stats *stats, za_progress_fn progress, void *pctx, int *done, int total)
{
    build_ctx c;
    za_status st = za_view_light(&light_view[li], s, pos, ZA_LIGHT_SIZE, fit, n);
    if (st != ZA_OK)
        return st;
    c.buf = light_depth[li];
    c.v = &light_view[li];
    c.leaves = 0;
    c.max_depth = 0;
    for (int i = 0; i < TEXELS; i++)
        c.buf[i] = ZA_DEPTH_EMPTY;
    for (int p = 0; p < s->n_patches; p++) {
        za_hpatch hp;
        za_view_patch(c.v, &s->patches[p], &hp);
        za_subdiv_walk_adaptive(c.v, &hp, build_leaf, &c, &stats->dropped);
        if (progress)
            progress(pctx, ZA_PHASE_LIGHTS, ++*done, total);
    }
    stats->leaves_light += c.leaves;
    if (c.max_depth > stats->max_depth)
        stats->max_depth = c.max_depth;
    return ZA_OK;
}

const za_view *za_shadow_view(int li) { return &light_view[li]; }

const za_q16 *za_shadow_row(int li, int y) { return &light_depth[li][y * ZA_LIGHT_SIZE]; }

/* tan(theta) from cos(theta) (Q2.30, > 0), Q16.16, capped. */
static int64_t tan_q16(za_q2_30 c)
{
    uint64_t cc = (uint64_t)((int64_t)c * c);      /* Q4.60 */
    uint64_t one = (uint64_t)1 << 60;
    uint64_t sn = cc >= one ? 0 : za_isqrt64(one - cc); /* Q2.30 */
    int64_t t;
    if ((int64_t)sn >= ((int64_t)c * (ZA_BIAS_TAN_MAX_Q16 >> 16)))
        return ZA_BIAS_TAN_MAX_Q16;
    t = (int64_t)((sn << 16) / (uint64_t)c);
    return t < ZA_BIAS_TAN_MAX_Q16 ? t : ZA_BIAS_TAN_MAX_Q16;
}

/* Lit (1) or shadowed (0) against texel (tx, ty); outside the buffer is lit. */
static int texel_lit(const za_q16 *buf, int64_t tx, int64_t ty, int64_t w_biased)
{
    if (tx < 0 || ty < 0 || tx >= ZA_LIGHT_SIZE || ty >= ZA_LIGHT_SIZE)
        return 1;
    return w_biased <= buf[ty * ZA_LIGHT_SIZE + tx];
}

za_q1_15 za_shadow_test(int li, const za_vec3 *p, za_q2_30 cos_nl, za_bias_mode mode)
{
    const za_view *v = &light_view[li];
    const za_q16 *buf = light_depth[li];
    za_q16 e[3];
    int64_t px, py, tx, ty, fx, fy, texel_q16, bias, wb;
    int l00, l10, l01, l11;
    za_view_eye_q16(v, p, e);
    if (e[2] <= 0)
        return ZA_Q1_15_ONE;
    if (mode == ZA_BIAS_TAN) {
        /* texel footprint at this depth, Q16.16 scene units */
        texel_q16 = ((int64_t)e[2] << 16) / v->focal_q16;
        bias = texel_q16 * (ZA_BIAS_K0_Q16 + tan_q16(cos_nl)) >> 16;
    } else {
        int64_t mid = za_view_h_to_q16(v, ((int64_t)v->w_lo + v->w_hi) / 2);
        texel_q16 = (mid << 16) / v->focal_q16;
        bias = texel_q16 * ZA_BIAS_CONST_TEXELS_Q16 >> 16;
    }
    wb = (int64_t)e[2] - bias;
    /* bilinear filtering of the four nearest tests (percentage-closer), so a
     * hard shadow's edge is smooth at the texel scale, not a staircase;
     * offsets from texel centres (at +0.5) */
    px = v->cx_q16 + v->focal_q16 * e[0] / e[2] - ZA_Q16_ONE / 2;
    py = v->cy_q16 - v->focal_q16 * e[1] / e[2] - ZA_Q16_ONE / 2;
    tx = za_asr64(px, 16);
    ty = za_asr64(py, 16);
    fx = (px - tx * ZA_Q16_ONE) >> 1; /* Q0.15 */
    fy = (py - ty * ZA_Q16_ONE) >> 1;
    l00 = texel_lit(buf, tx, ty, wb);
    l10 = texel_lit(buf, tx + 1, ty, wb);
    l01 = texel_lit(buf, tx, ty + 1, wb);
    l11 = texel_lit(buf, tx + 1, ty + 1, wb);
    {
        int64_t top = l00 * (32768 - fx) + l10 * fx, bot = l01 * (32768 - fx) + l11 * fx;
        return (za_q1_15)((top * (32768 - fy) + bot * fy + 16384) >> 15);
    }
}
