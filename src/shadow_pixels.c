/* shadow_pixels.c - the shadow pass (see shadow_pixels.h). */
#include <string.h>

#include "shadow_pixels.h"
#include "soft_pixels.h"

/* Visibility and lit value of L (hard or fossum; soft: soft_pixels.c) from
 * surface sf, its light at `from`. */
static void evaluate(za_light_obj *L, const za_surface *sf, const za_vec3 *from, za_bias_mode bias, za_q1_15 *vis,
                     za_q1_15 *lit)
{
    int64_t d[3] = {(int64_t)from->x - sf->p.x, (int64_t)from->y - sf->p.y, (int64_t)from->z - sf->p.z};
    za_q2_30 ln[3], cs;
    *vis = *lit = 0;
    if (!za_normalize3_fast(d, ln)) /* within 2 LSB of Q2.30: enough for N.L and the bias */
        return;
    cs = za_dot30(sf->n, ln);
    if (cs <= 0)
        return; /* facing away: the surface itself hides the light */
    *vis = L->method == ZA_METHOD_FOSSUM ? za_soft_test(&L->buf, &L->soft, sf->patch, &sf->p, sf->n, cs, bias, NULL)
                                         : za_shadow_test(&L->buf, &sf->p, cs, bias);
    *lit = (za_q1_15)(((int64_t)cs * *vis + (1 << 29)) >> 30); /* Q2.30 * Q1.15, rounded */
}

static za_q1_15 weighted(za_q1_15 v, int32_t weight) { return (za_q1_15)(((int32_t)v * weight + (1 << 14)) >> 15); }

/* The soft method's visibility is a count of light samples on a grid
 * shifted per receiver (soft_shadow.c): in a penumbra neighbouring pixels
 * carry independent rounding noise of about 1/16 of the light's extent
 * across the edge.  A 3x3 tent (1 2 1) over the neighbours that show
 * the same patch takes most of it out; only penumbra pixels (0 < vis < 1)
 * are filtered, so umbrae, lit surfaces and every hard shadow stay exact
 * (a 5x5 tent over-blurred the 160x120 oracle scenes: test_soft_panel
 * penumbra RMSE 0.0263 -> 0.0377). */
#define SMOOTH_R 1
static void smooth_penumbra(za_light_obj *L, int w, int h)
{
    /* the unfiltered rows y - SMOOTH_R .. y, row r in [r % (SMOOTH_R + 1)] */
    static za_q1_15 row_vis[SMOOTH_R + 1][ZA_MAX_W], row_lit[SMOOTH_R + 1][ZA_MAX_W];
    for (int y = 0; y < h; y++) {
        za_q1_15 *cv = row_vis[y % (SMOOTH_R + 1)], *cl = row_lit[y % (SMOOTH_R + 1)];
        memcpy(cv, &L->vis[(size_t)y * ZA_MAX_W], (size_t)w * sizeof *cv);
        memcpy(cl, &L->lit[(size_t)y * ZA_MAX_W], (size_t)w * sizeof *cl);
        for (int x = 0; x < w; x++) {
            uint32_t tag = za_eye_patch_tag(x, y);
            int64_t sv = 0, sl = 0, sw = 0;
            if (cv[x] == 0 || cv[x] >= ZA_Q1_15_ONE || tag == UINT32_MAX)
                continue;
            for (int dy = -SMOOTH_R; dy <= SMOOTH_R; dy++)
                for (int dx = -SMOOTH_R; dx <= SMOOTH_R; dx++) {
                    int nx = x + dx, ny = y + dy;
                    int wt = (SMOOTH_R + 1 - (dx < 0 ? -dx : dx)) * (SMOOTH_R + 1 - (dy < 0 ? -dy : dy));
                    za_q1_15 v, l;
                    if (nx < 0 || ny < 0 || nx >= w || ny >= h || za_eye_patch_tag(nx, ny) != tag)
                        continue;
                    if (dy <= 0)
                        v = row_vis[ny % (SMOOTH_R + 1)][nx], l = row_lit[ny % (SMOOTH_R + 1)][nx];
                    else
                        v = L->vis[(size_t)ny * ZA_MAX_W + (size_t)nx], l = L->lit[(size_t)ny * ZA_MAX_W + (size_t)nx];
                    sv += wt * v, sl += wt * l, sw += wt;
                }
            /* sw >= (SMOOTH_R + 1)^2 (the pixel itself); rounded to nearest */
            L->vis[(size_t)y * ZA_MAX_W + (size_t)x] = (za_q1_15)((sv + sw / 2) / sw);
            L->lit[(size_t)y * ZA_MAX_W + (size_t)x] = (za_q1_15)((sl + sw / 2) / sw);
        }
    }
}

/* The hard test at one point a pixel steps from lit to shadowed where the
 * per-leaf path averaged the pixel's 1-4 pieces: a pixel whose filtered
 * result is strictly between 0 and 1, or differs from a 4-neighbour's that
 * shows a surface, is evaluated again at its 2x2 sub-positions (+-1/4
 * pixel) on its tangent plane, and takes their mean (rounded to nearest).
 * Where the diagonal neighbour's normal is over 60 degrees from the pixel's
 * (two faces of a crease in one front layer, as the per-leaf path saw) a
 * sub-position takes half of each face, the neighbour's on its own plane. */
#define SUB_Q16 (ZA_Q16_ONE / 4)
#define CREASE_COS (ZA_Q2_30_ONE / 2) /* normals 60 degrees apart */
static int differs(const za_q1_15 *row, int x, int y, za_q1_15 v)
{
    return za_eye_patch_tag(x, y) != UINT32_MAX && row[x] != v;
}

/* The normal a quarter pixel from (x, y)'s centre towards its neighbours
 * at (x + sx, y) and (x, y + sy): moved a quarter of the way to each of
 * theirs (of the same patch), so a terminator falls within the pixel. */
static void sub_normal(const za_view *eye, int x, int y, int sx, int sy, za_surface *sf)
{
    int64_t m[3] = {4 * (int64_t)sf->n[0], 4 * (int64_t)sf->n[1], 4 * (int64_t)sf->n[2]};
    za_q2_30 t[3];
    int w, h;
    za_eye_size(&w, &h);
    for (int a = 0; a < 2; a++) {
        int nx = x + (a ? 0 : sx), ny = y + (a ? sy : 0);
        za_surface nb;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h || za_eye_patch_tag(nx, ny) != za_eye_patch_tag(x, y) ||
            !za_eye_surface(eye, nx, ny, &nb))
            continue;
        for (int j = 0; j < 3; j++)
            m[j] += (int64_t)nb.n[j] - sf->n[j];
    }
    if (za_normalize3_fast(m, t)) /* else the centre's */
        for (int j = 0; j < 3; j++)
            sf->n[j] = t[j];
}

static void refine_edges(za_light_obj *L, const za_view *eye, const za_vec3 *from, za_bias_mode bias, int w, int h)
{
    static za_q1_15 prev[ZA_MAX_W], cur[ZA_MAX_W]; /* rows y - 1 and y before refining */
    for (int y = 0; y < h; y++) {
        const za_q1_15 *next = &L->vis[(size_t)(y + 1) * ZA_MAX_W];
        memcpy(cur, &L->vis[(size_t)y * ZA_MAX_W], (size_t)w * sizeof *cur);
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
            za_q1_15 v = cur[x];
            int32_t sv = 0, sl = 0;
            int edge;
            if (za_eye_patch_tag(x, y) == UINT32_MAX)
                continue;
            edge = (v > 0 && v < ZA_Q1_15_ONE) || (x > 0 && differs(cur, x - 1, y, v)) ||
                   (x + 1 < w && differs(cur, x + 1, y, v)) || (y > 0 && differs(prev, x, y - 1, v)) ||
                   (y + 1 < h && differs(next, x, y + 1, v));
            if (!edge)
                continue;
            for (int k = 0; k < 4; k++) {
                za_surface sf;
                za_q1_15 vis = 0, lit = 0;
                int sx = k & 1 ? 1 : -1, sy = k & 2 ? 1 : -1;
                if (za_eye_surface_at(eye, x, y, sx * SUB_Q16, sy * SUB_Q16, &sf)) {
                    za_surface nb;
                    int nx = x + sx, ny = y + sy;
                    if (nx >= 0 && ny >= 0 && nx < w && ny < h &&
                        za_eye_surface_at(eye, nx, ny, -sx * 3 * SUB_Q16, -sy * 3 * SUB_Q16, &nb) &&
                        za_dot30(sf.n, nb.n) < CREASE_COS) {
                        /* a crease within the front layer: both faces, half each */
                        za_q1_15 v2 = 0, l2 = 0;
                        evaluate(L, &sf, from, bias, &vis, &lit);
                        evaluate(L, &nb, from, bias, &v2, &l2);
                        vis = (za_q1_15)((vis + v2 + 1) >> 1), lit = (za_q1_15)((lit + l2 + 1) >> 1);
                    } else {
                        sub_normal(eye, x, y, sx, sy, &sf);
                        evaluate(L, &sf, from, bias, &vis, &lit);
                    }
                }
                sv += vis, sl += lit;
            }
            L->vis[i] = (za_q1_15)((sv + 2) >> 2);
            L->lit[i] = (za_q1_15)((sl + 2) >> 2);
        }
        memcpy(prev, cur, (size_t)w * sizeof *prev);
    }
}

/* A silhouette pixel's front surface is a piece that does not hold its
 * centre, its point on the pixel's ray off that piece, its normal often a
 * sliver's (or a fold's far side): it takes vis and lit from the
 * 8-neighbour of the same patch whose front layer holds its centre and is
 * nearest in depth, when there is one (those are never changed here, so
 * one pass in place). */
static void borrow_silhouettes(za_light_obj *L, int w, int h)
{
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint32_t tag = za_eye_patch_tag(x, y), code, best = UINT32_MAX;
            size_t i = (size_t)y * ZA_MAX_W + (size_t)x, pick = i;
            if (tag == UINT32_MAX || za_eye_centre_held(x, y))
                continue;
            code = za_eye_front_code(x, y);
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    int nx = x + dx, ny = y + dy;
                    uint32_t d;
                    if (nx < 0 || ny < 0 || nx >= w || ny >= h || za_eye_patch_tag(nx, ny) != tag ||
                        !za_eye_centre_held(nx, ny))
                        continue;
                    d = za_eye_front_code(nx, ny);
                    d = d > code ? d - code : code - d;
                    if (d < best)
                        best = d, pick = (size_t)ny * ZA_MAX_W + (size_t)nx;
                }
            L->vis[i] = L->vis[pick];
            L->lit[i] = L->lit[pick];
        }
}

void za_shadow_pixels(za_light_obj *L, const za_view *eye, const za_vec3 *from, za_bias_mode bias, int32_t weight,
                      int first)
{
    int w, h;
    za_eye_size(&w, &h);
    if (first) {
        memset(L->vis, 0, sizeof L->vis);
        memset(L->lit, 0, sizeof L->lit);
    }
    if (L->method == ZA_METHOD_SOFT) {
        za_soft_pixels(L, eye, from, bias);
        smooth_penumbra(L, w, h);
        return;
    }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
            za_surface sf;
            za_q1_15 vis, lit;
            if (!za_eye_surface(eye, x, y, &sf))
                continue;
            evaluate(L, &sf, from, bias, &vis, &lit);
            L->vis[i] = (za_q1_15)(L->vis[i] + weighted(vis, weight));
            L->lit[i] = (za_q1_15)(L->lit[i] + weighted(lit, weight));
        }
    if (L->method == ZA_METHOD_HARD && first && weight == ZA_Q1_15_ONE)
        refine_edges(L, eye, from, bias, w, h); /* not the reference's samples: their sum is the filter */
    if (L->method == ZA_METHOD_HARD && first && weight == ZA_Q1_15_ONE)
        borrow_silhouettes(L, w, h);
}
