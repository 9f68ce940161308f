/* eye_pass.c - the only file that writes the eye's pixels (see eye_pass.h). */
#include <string.h>

#include "coverage.h"
#include "eye_pass.h"

#define PIX (ZA_MAX_W * ZA_MAX_H)
#define ONE15 32768
#define SAME_SURFACE_EPS ((uint32_t)1 << 20) /* 1/4096 of the depth range, Q0.32 */
#define SAME_SURFACE_PX 4                    /* pixels of depth slope one surface may span */
#define SAME_SURFACE_MAX ((int64_t)1 << 30)  /* cap: 1/4 of the depth range */

static uint32_t eye_zf[PIX];
static uint16_t eye_zb[PIX];
static za_q1_15 eye_af[PIX], eye_ab[PIX];
static za_q3_13 eye_rgb[3][PIX];
static za_q1_15 eye_vis[ZA_MAX_LIGHTS][PIX];
static int eye_w, eye_h;

void za_eye_clear(int width, int height)
{
    eye_w = width;
    eye_h = height;
    memset(eye_af, 0, sizeof eye_af);
    memset(eye_ab, 0, sizeof eye_ab);
    memset(eye_rgb, 0, sizeof eye_rgb);
    memset(eye_vis, 0, sizeof eye_vis);
}

za_q1_15 za_eye_front_coverage(int x, int y) { return eye_af[y * ZA_MAX_W + x]; }

/* Depth code (Q0.32 of [w_lo, w_hi]) of homogeneous w, clamped. */
static uint32_t depth_code(const za_view *v, int64_t w)
{
    int64_t t = w - v->w_lo, range = (int64_t)v->w_hi - v->w_lo;
    if (t <= 0)
        return 0;
    if (t >= range)
        return UINT32_MAX;
    return (uint32_t)(((uint64_t)t << 32) / (uint64_t)range);
}

/* A piece's depth (mean of its corners) and same-surface tolerance: how
 * much the surface's depth changes over SAME_SURFACE_PX pixels, from the
 * planes of its two triangles (exact for foreshortened pieces, whose depth
 * extent alone says little), plus a floor for numerical noise. */
static void piece_depth(const za_view *v, const za_leaf *l, uint32_t *code, uint32_t *tol)
{
    int64_t sum = 0, t;
    uint32_t c[4];
    int32_t c8[4]; /* the codes' top 24 bits, for the slope */
    for (int i = 0; i < 4; i++) {
        int32_t w = l->hp->c[2][za_corner_index[i]];
        c[i] = depth_code(v, w);
        c8[i] = (int32_t)(c[i] >> 8);
        sum += w;
    }
    *code = depth_code(v, sum / 4);
    t = za_leaf_slope(l, c8);
    if (t >= 0) {
        t = za_min64(t * 256 * SAME_SURFACE_PX, SAME_SURFACE_MAX);
    } else { /* both triangles degenerate: the depth extent */
        uint32_t lo = c[0], hi = c[0];
        for (int i = 1; i < 4; i++) {
            lo = c[i] < lo ? c[i] : lo;
            hi = c[i] > hi ? c[i] : hi;
        }
        t = 2 * (int64_t)(hi - lo);
    }
    *tol = (uint32_t)za_min64(t + SAME_SURFACE_EPS, UINT32_MAX);
}

static int near32(uint32_t a, uint32_t b, uint32_t tol) { return (a > b ? a - b : b - a) <= tol; }

static za_q1_15 add_sat(za_q1_15 a, int32_t b)
{
    int32_t s = a + b;
    return (za_q1_15)(s > 0xFFFF ? 0xFFFF : s);
}

#define TAG_BITS 0xFFu /* low bits of zf: patch tag and orientation */

static uint32_t piece_tag(const za_eye_ctx *e, const za_cover *cv)
{
    return ((uint32_t)(e->patch & 0x7F) << 1) | (cv->orient > 0);
}

/* The far side of a fold of the front layer's own patch (see eye_pass.h). */
static int fold_far_side(uint32_t zf, uint32_t tag)
{
    return (zf & TAG_BITS) == (tag ^ 1u);
}

void za_eye_visibility_leaf(void *ctx, const za_leaf *l)
{
    za_eye_ctx *e = ctx;
    za_cover cv;
    uint32_t code, tol, tag;
    uint16_t code16, tol16;
    if (!za_cover_polygon(l->sx, l->sy, 4, &cv))
        return;
    piece_depth(e->eye, l, &code, &tol);
    tag = piece_tag(e, &cv);
    code &= ~TAG_BITS;
    code16 = (uint16_t)(code >> 16);
    tol16 = (uint16_t)((tol >> 16) + 1);
    e->leaves++;
    for (int r = 0; r < cv.ny; r++) {
        int32_t y = cv.y0 + r;
        if (y < 0 || y >= eye_h)
            continue;
        for (int c = 0; c < cv.nx; c++) {
            int32_t x = cv.x0 + c, cov = cv.c[r][c];
            size_t i;
            uint32_t zf;
            if (x < 0 || x >= eye_w || cov == 0)
                continue;
            i = (size_t)y * ZA_MAX_W + (size_t)x;
            zf = eye_zf[i] & ~TAG_BITS;
            if (eye_af[i] == 0) {
                eye_zf[i] = code | tag;
                eye_af[i] = add_sat(0, cov);
            } else if (near32(code, zf, tol)) {
                eye_af[i] = add_sat(eye_af[i], cov);
            } else if (code < zf) { /* a nearer surface: front becomes back */
                eye_zb[i] = (uint16_t)(zf >> 16);
                eye_ab[i] = eye_af[i];
                eye_zf[i] = code | tag;
                eye_af[i] = add_sat(0, cov);
            } else if (fold_far_side(eye_zf[i], tag)) {
                continue;
            } else if (eye_ab[i] == 0 || code16 < eye_zb[i] - tol16) {
                eye_zb[i] = code16;
                eye_ab[i] = add_sat(0, cov);
            } else if (near32(code16, eye_zb[i], tol16)) {
                eye_ab[i] = add_sat(eye_ab[i], cov);
            }
        }
    }
}

void za_eye_paint_leaf(void *ctx, const za_leaf *l)
{
    za_eye_ctx *e = ctx;
    za_cover cv;
    uint32_t code, tol;
    uint16_t code16, tol16;
    int32_t weight[ZA_COVER_CELLS][ZA_COVER_CELLS];
    int any = 0;
    za_q16 rgb[3];
    za_q1_15 vis[ZA_MAX_LIGHTS];
    if (!za_cover_polygon(l->sx, l->sy, 4, &cv))
        return;
    piece_depth(e->eye, l, &code, &tol);
    code &= ~TAG_BITS;
    code16 = (uint16_t)(code >> 16);
    tol16 = (uint16_t)((tol >> 16) + 1);
    for (int r = 0; r < cv.ny; r++)
        for (int c = 0; c < cv.nx; c++) {
            int32_t x = cv.x0 + c, y = cv.y0 + r, cov = cv.c[r][c];
            size_t i;
            int32_t af, ab;
            weight[r][c] = 0;
            if (x < 0 || x >= eye_w || y < 0 || y >= eye_h || cov == 0)
                continue;
            i = (size_t)y * ZA_MAX_W + (size_t)x;
            af = eye_af[i];
            ab = eye_ab[i];
            if (af > 0 && near32(code, eye_zf[i] & ~TAG_BITS, tol))
                weight[r][c] = (int32_t)(((int64_t)cov * ONE15) / za_max32(af, ONE15));
            else if (ab > 0 && near32(code16, eye_zb[i], tol16))
                weight[r][c] = (int32_t)(((int64_t)cov * (ONE15 - za_min32(af, ONE15))) / za_max32(ab, ONE15));
            any |= weight[r][c] != 0;
        }
    if (!any)
        return; /* hidden: not worth shading */
    e->leaves++;
    za_shade_piece(e->shade, l->hp, e->patch, e->kd, rgb, vis);
    {
        int32_t col[3]; /* the piece's colour, Q3.13, saturated at 8 */
        for (int k = 0; k < 3; k++)
            col[k] = za_min32((int32_t)za_round_shift64(rgb[k], 3), 0xFFFF);
        for (int r = 0; r < cv.ny; r++)
            for (int c = 0; c < cv.nx; c++) {
                int32_t w = weight[r][c];
                size_t i;
                if (w == 0)
                    continue;
                i = (size_t)(cv.y0 + r) * ZA_MAX_W + (size_t)(cv.x0 + c);
                /* weight Q1.15 * value, rounded to nearest */
                for (int k = 0; k < 3; k++)
                    eye_rgb[k][i] = add_sat(eye_rgb[k][i], (int32_t)(((int64_t)w * col[k] + (ONE15 / 2)) >> 15));
                for (int li = 0; li < e->n_lights; li++)
                    eye_vis[li][i] = add_sat(eye_vis[li][i], (int32_t)(((int64_t)w * vis[li] + (ONE15 / 2)) >> 15));
            }
    }
}

static za_q16 depth_q16(const za_view *v, uint64_t code)
{
    int64_t w = v->w_lo + (int64_t)((code * (uint64_t)((int64_t)v->w_hi - v->w_lo)) >> 32);
    return za_view_h_to_q16(v, w);
}

za_status za_eye_resolve(const za_view *eye, int n_lights, za_scanline_sink sink, void *ctx)
{
    static za_q3_13 r[ZA_MAX_W], g[ZA_MAX_W], b[ZA_MAX_W];
    static za_q1_15 a[ZA_MAX_W], vis[ZA_MAX_LIGHTS][ZA_MAX_W];
    static za_q16 z[ZA_MAX_W];
    za_scanline line;
    line.width = eye_w;
    line.r = r;
    line.g = g;
    line.b = b;
    line.a = a;
    line.z = z;
    line.n_vis = n_lights;
    for (int l = 0; l < ZA_MAX_LIGHTS; l++)
        line.vis[l] = vis[l];
    for (int y = 0; y < eye_h; y++) {
        for (int x = 0; x < eye_w; x++) {
            size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
            int32_t af = za_min32(eye_af[i], ONE15), ab = za_min32(eye_ab[i], ONE15);
            int32_t alpha = af + (int32_t)(((int64_t)(ONE15 - af) * ab + ONE15 / 2) >> 15);
            r[x] = eye_rgb[0][i];
            g[x] = eye_rgb[1][i];
            b[x] = eye_rgb[2][i];
            a[x] = (za_q1_15)alpha;
            z[x] = eye_af[i] ? depth_q16(eye, eye_zf[i] & ~TAG_BITS)
                             : eye_ab[i] ? depth_q16(eye, (uint64_t)eye_zb[i] << 16) : 0;
            /* visibility of the surface seen, not premultiplied */
            for (int l = 0; l < n_lights; l++)
                vis[l][x] = alpha ? (za_q1_15)za_min32(
                                        (int32_t)(((int64_t)eye_vis[l][i] * ONE15 + alpha / 2) / alpha), ONE15)
                                  : 0;
        }
        line.y = y;
        if (sink(ctx, &line))
            return ZA_ERR_SINK;
    }
    return ZA_OK;
}
