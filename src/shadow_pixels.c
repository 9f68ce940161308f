/* shadow_pixels.c - the shadow pass (see shadow_pixels.h). */
#include <string.h>

#include "izb.h"
#include "shadow_pixels.h"
#include "soft_pixels.h"

/* N.L of surface sf towards `from` (Q2.30); 0 when the light is at the
 * surface (no direction). */
static int light_cos(const za_surface *sf, const za_vec3 *from, za_q2_30 *cs)
{
    int64_t d[3] = {(int64_t)from->x - sf->p.x, (int64_t)from->y - sf->p.y, (int64_t)from->z - sf->p.z};
    za_q2_30 ln[3];
    if (!za_normalize3_fast(d, ln)) /* within 2 LSB of Q2.30: enough for N.L and the bias */
        return 0;
    *cs = za_dot30(sf->n, ln);
    return 1;
}

/* vis * cos for a hard test: Q2.30 * Q1.15, rounded. */
static za_q1_15 lit_of(za_q2_30 cs, za_q1_15 vis) { return (za_q1_15)(((int64_t)cs * vis + (1 << 29)) >> 30); }

/* Visibility and lit value of L (hard or fossum; soft: soft_pixels.c) from
 * surface sf, its light at `from`. */
static void evaluate(za_light_obj *L, const za_surface *sf, const za_vec3 *from, za_bias_mode bias, za_q1_15 *vis,
                     za_q1_15 *lit)
{
    za_q2_30 cs;
    *vis = *lit = 0;
    if (!light_cos(sf, from, &cs))
        return;
    if (cs <= 0)
        return; /* facing away: the surface itself hides the light */
    *vis = L->method == ZA_METHOD_FOSSUM ? za_soft_test(&L->buf, &L->soft, sf->patch, &sf->p, sf->n, cs, bias, NULL)
                                         : za_shadow_test(&L->buf, &sf->p, cs, bias);
    *lit = lit_of(cs, *vis);
}

static za_q1_15 weighted(za_q1_15 v, int32_t weight) { return (za_q1_15)(((int32_t)v * weight + (1 << 14)) >> 15); }

/* The soft method's visibility is a count of light samples on a grid
 * shifted per receiver (soft_shadow.c): in a penumbra neighbouring pixels
 * carry independent rounding noise of about 1/16 of the light's extent
 * across the edge.  A 3x3 tent (1 2 1) over the neighbours that show
 * the same patch takes most of it out; only penumbra pixels (0 < vis < 1)
 * are filtered, so umbrae, lit surfaces and every hard shadow stay exact
 * (a 5x5 tent over-blurred the 160x120 oracle scenes: test_soft_panel
 * penumbra RMSE 0.0263 -> 0.0377).  Silhouette neighbours (no piece holds
 * their centre: borrow_silhouettes gives them a neighbour's values after)
 * are left out (contact_rect penumbra RMSE 0.0607 -> 0.0597), and opposite
 * neighbours count in pairs, both or neither: a tent that is one-sided at
 * another patch's edge shifts a ramp towards the side it keeps (the floor
 * by a panel's silhouette in test_soft_panel: penumbra RMSE 0.0255 ->
 * 0.0213).  Only the pixels in box (x0, x1, y0, y1: za_soft_pixels', all
 * it sees). */
#define SMOOTH_R 1
static ZA_ALWAYS_INLINE int tent_neighbour(int x, int y, int w, int h, uint32_t tag)
{
    return x >= 0 && y >= 0 && x < w && y < h && za_eye_patch_tag(x, y) == tag && za_eye_centre_held(x, y);
}
static void smooth_penumbra(za_light_obj *L, const int box[4], int w, int h)
{
    /* the unfiltered rows y - SMOOTH_R .. y, row r in [r % (SMOOTH_R + 1)] */
    static za_q1_15 row_vis[SMOOTH_R + 1][ZA_MAX_W], row_lit[SMOOTH_R + 1][ZA_MAX_W];
    for (int y = box[2]; y < box[3]; y++) {
        za_q1_15 *cv = row_vis[y % (SMOOTH_R + 1)], *cl = row_lit[y % (SMOOTH_R + 1)];
        memcpy(cv + box[0], &L->vis[(size_t)y * ZA_MAX_W + (size_t)box[0]], (size_t)(box[1] - box[0]) * sizeof *cv);
        memcpy(cl + box[0], &L->lit[(size_t)y * ZA_MAX_W + (size_t)box[0]], (size_t)(box[1] - box[0]) * sizeof *cl);
        for (int x = box[0]; x < box[1]; x++) {
            uint32_t tag = za_eye_patch_tag(x, y);
            const int self = (SMOOTH_R + 1) * (SMOOTH_R + 1);
            int64_t sv = (int64_t)self * cv[x], sl = (int64_t)self * cl[x], sw = self;
            if (cv[x] == 0 || cv[x] >= ZA_Q1_15_ONE || tag == UINT32_MAX)
                continue;
            /* the neighbours by opposite pairs, both or neither: (x + dx, y + dy)
             * on or below row y (dy > 0, or dy = 0 < dx), as they stand below
             * it, and (x - dx, y - dy) on or above it, unfiltered */
            for (int dy = 0; dy <= SMOOTH_R; dy++)
                for (int dx = dy ? -SMOOTH_R : 1; dx <= SMOOTH_R; dx++) {
                    int wt = (SMOOTH_R + 1 - (dx < 0 ? -dx : dx)) * (SMOOTH_R + 1 - dy);
                    const za_q1_15 *av, *al;
                    size_t j;
                    if (!tent_neighbour(x + dx, y + dy, w, h, tag) || !tent_neighbour(x - dx, y - dy, w, h, tag))
                        continue;
                    av = row_vis[(y - dy) % (SMOOTH_R + 1)], al = row_lit[(y - dy) % (SMOOTH_R + 1)];
                    j = (size_t)(y + dy) * ZA_MAX_W + (size_t)(x + dx);
                    sv += wt * ((int64_t)(dy ? L->vis[j] : cv[x + dx]) + av[x - dx]);
                    sl += wt * ((int64_t)(dy ? L->lit[j] : cl[x + dx]) + al[x - dx]);
                    sw += 2 * wt;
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
 * and its plane is a little nearer the eye at the sub-position (two faces
 * of a convex crease, as the per-leaf path saw; at a concave one the other
 * face's plane lies behind, at a silhouette far in front) a
 * sub-position takes half of each face, the neighbour's on its own plane. */
#define SUB_Q16 (ZA_Q16_ONE / 4)
#define CREASE_COS (ZA_Q2_30_ONE / 2) /* normals 60 degrees apart */
static ZA_ALWAYS_INLINE int differs(const za_q1_15 *row, int x, int y, za_q1_15 v)
{
    return za_eye_patch_tag(x, y) != UINT32_MAX && row[x] != v;
}

/* The normal a quarter pixel from (x, y)'s centre towards its neighbours
 * at (x + sx, y) and (x, y + sy): moved a quarter of the way to each of
 * theirs (of the same patch: the surfaces', since a pixel whose front tag
 * names a patch over another's surface would bend it towards the wrong
 * one), so a terminator falls within the pixel. */
static void sub_normal(const za_view *eye, int x, int y, int sx, int sy, za_surface *sf)
{
    int64_t m[3] = {4 * (int64_t)sf->n[0], 4 * (int64_t)sf->n[1], 4 * (int64_t)sf->n[2]};
    za_q2_30 t[3];
    int w, h;
    za_eye_size(&w, &h);
    for (int a = 0; a < 2; a++) {
        int nx = x + (a ? 0 : sx), ny = y + (a ? sy : 0);
        za_surface nb;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h ||
            (int)(za_eye_surface_patch((size_t)ny * ZA_MAX_W + (size_t)nx) >> 1) != sf->patch ||
            !za_eye_surface(eye, nx, ny, &nb))
            continue;
        for (int j = 0; j < 3; j++)
            m[j] += (int64_t)nb.n[j] - sf->n[j];
    }
    if (za_normalize3_fast(m, t)) /* else the centre's */
        for (int j = 0; j < 3; j++)
            sf->n[j] = t[j];
}

/* |a| * focal <= px * depth: a (Q16.16) within px pixels' footprint at
 * that view depth (Q16.16). */
static int within_px(const za_view *eye, int64_t a, za_q16 depth, int px)
{
    return (a < 0 ? -a : a) * eye->focal_q16 <= (int64_t)px * depth * ZA_Q16_ONE;
}

/* Whether a neighbour's surface a, seen at the sub-position of surface b,
 * is the other face of a convex crease with b: nearer the eye (along the
 * view axis), by at most CREASE_PX pixels' footprint there (not a
 * silhouette over something farther). */
#define CREASE_PX 4
static int convex_crease(const za_view *eye, const za_surface *a, const za_surface *b)
{
    za_q16 ea[3], eb[3];
    za_view_eye_q16(eye, &a->p, ea);
    za_view_eye_q16(eye, &b->p, eb);
    return ea[2] < eb[2] && within_px(eye, (int64_t)eb[2] - ea[2], eb[2], CREASE_PX);
}

/* (q - s.p) . s.n, on the normal's upper 16 bits (Q16.16 times Q2.16:
 * Q.32, the plane's side and distance). */
static int64_t plane_offset(const za_vec3 *q, const za_surface *s)
{
    return ((int64_t)q->x - s->p.x) * za_asr32(s->n[0], 14) + ((int64_t)q->y - s->p.y) * za_asr32(s->n[1], 14) +
           ((int64_t)q->z - s->p.z) * za_asr32(s->n[2], 14);
}

/* Whether q lies behind (not on the eye's side of) the plane of surface s. */
static int behind(const za_vec3 *q, const za_surface *s) { return plane_offset(q, s) < 0; }

/* Whether a neighbour's surface a (pixel (nx, ny)), seen at the
 * sub-position of surface b (pixel (x, y)), is the face seen there: the two
 * meet at a convex crease (each pixel's centre point behind the other's
 * plane) and a's plane is the farther along the ray, where the ray enters
 * the solid the two faces bound (a face seen edge-on beside a lit one: the
 * pixel is the lit one's where the ray meets it). */
static int far_face(const za_view *eye, int x, int y, int nx, int ny, const za_surface *a, const za_surface *b)
{
    za_surface ca, cb;
    za_q16 ea[3], eb[3];
    za_view_eye_q16(eye, &a->p, ea);
    za_view_eye_q16(eye, &b->p, eb);
    return ea[2] > eb[2] && za_eye_surface(eye, x, y, &cb) && za_eye_surface(eye, nx, ny, &ca) && behind(&ca.p, b) &&
           behind(&cb.p, a);
}

/* The points a pixel is evaluated at again: per sub-position k, its
 * surface or, past a convex crease, the other face's (nk[k] = 1), or the
 * two faces of a crease (nk[k] = 2), or none (0, nothing seen there);
 * returns how many (<= 8) are in pts. */
static int sub_points(const za_view *eye, int x, int y, int w, int h, za_surface pts[8], int nk[4])
{
    int n = 0;
    for (int k = 0; k < 4; k++) {
        int sx = k & 1 ? 1 : -1, sy = k & 2 ? 1 : -1, nx = x + sx, ny = y + sy, crease;
        za_q2_30 nn[3];
        nk[k] = 0;
        if (!za_eye_surface_at(eye, x, y, sx * SUB_Q16, sy * SUB_Q16, &pts[n]))
            continue;
        /* the diagonal neighbour's surface there, when it turns away from
         * this one (its normal first: most neighbours' do not) */
        crease = nx >= 0 && ny >= 0 && nx < w && ny < h && za_eye_normal(nx, ny, nn) &&
                 za_dot30(pts[n].n, nn) < CREASE_COS &&
                 za_eye_surface_at(eye, nx, ny, -sx * 3 * SUB_Q16, -sy * 3 * SUB_Q16, &pts[n + 1]);
        if (crease && convex_crease(eye, &pts[n + 1], &pts[n])) {
            nk[k] = 2; /* a crease within the front layer: both faces, half each */
        } else if (crease && far_face(eye, x, y, nx, ny, &pts[n + 1], &pts[n])) {
            pts[n] = pts[n + 1];
            nk[k] = 1;
        } else {
            sub_normal(eye, x, y, sx, sy, &pts[n]);
            nk[k] = 1;
        }
        n += nk[k];
    }
    return n;
}

/* The mean of the sub-positions' results v[], l[] (in sub_points' order),
 * each rounded to nearest. */
static void sub_mean(const int nk[4], const za_q1_15 *v, const za_q1_15 *l, za_q1_15 *vis, za_q1_15 *lit)
{
    int32_t sv = 0, sl = 0;
    for (int k = 0, q = 0; k < 4; q += nk[k], k++)
        if (nk[k] == 2)
            sv += (v[q] + v[q + 1] + 1) >> 1, sl += (l[q] + l[q + 1] + 1) >> 1;
        else if (nk[k] == 1)
            sv += v[q], sl += l[q];
    *vis = (za_q1_15)((sv + 2) >> 2);
    *lit = (za_q1_15)((sl + 2) >> 2);
}

/* A soft shadow's edge narrower than a pixel (a plate just above the
 * floor): the mask at the pixel centre gives one side of it, the truth the
 * pixel's mean.  Where a pixel's vis differs from a 4-neighbour's of the
 * same patch (its centre held) by more than half the light, the pixel is
 * evaluated again at its 2x2 sub-positions on its own face (as
 * refine_edges, without its crease rule: soft_creases does that after)
 * and takes their mean (near_touch penumbra RMSE 0.267 -> 0.219). */
#define SHARP (ZA_Q1_15_ONE / 2)

/* Whether a neighbour's value a and pixel value v can make an edge: soft,
 * over SHARP apart; else different.  (Inline with soft constant: it is
 * refine_edges' test of every pixel.) */
static ZA_ALWAYS_INLINE int values_apart(int soft, za_q1_15 a, za_q1_15 v)
{
    return soft ? (a > v ? a - v : v - a) > SHARP : a != v;
}

static ZA_ALWAYS_INLINE int sharp(const za_q1_15 *row, int x, int y, uint32_t tag, za_q1_15 v)
{
    return values_apart(1, row[x], v) && za_eye_patch_tag(x, y) == tag && za_eye_centre_held(x, y);
}

/* Pixel (x, y)'s 4-neighbour on row `row` as an edge of pixel value v:
 * soft, sharp; else it differs. */
static ZA_ALWAYS_INLINE int edge_with(int soft, const za_q1_15 *row, int x, int y, uint32_t tag, za_q1_15 v)
{
    return soft ? sharp(row, x, y, tag, v) : differs(row, x, y, v);
}

/* The hard test's pixel (x, y) from sub_points: its crease's faces half each. */
static void refine_hard(za_light_obj *L, const za_view *eye, const za_vec3 *from, za_bias_mode bias, int x, int y,
                        int w, int h)
{
    za_q1_15 pv[8], pl[8];
    za_surface pts[8];
    int nk[4], n = sub_points(eye, x, y, w, h, pts, nk);
    for (int q = 0; q < n; q++)
        evaluate(L, &pts[q], from, bias, &pv[q], &pl[q]);
    sub_mean(nk, pv, pl, &L->vis[(size_t)y * ZA_MAX_W + (size_t)x], &L->lit[(size_t)y * ZA_MAX_W + (size_t)x]);
}

/* The soft mask's pixel (x, y) at its sub-positions on its own face. */
static void refine_soft(za_light_obj *L, const za_view *eye, const za_vec3 *from, za_bias_mode bias, int x, int y)
{
    int32_t sv = 0, sl = 0, n = 0;
    for (int k = 0; k < 4; k++) {
        int sx = k & 1 ? 1 : -1, sy = k & 2 ? 1 : -1;
        za_surface pt;
        za_q1_15 pv, pl;
        if (!za_eye_surface_at(eye, x, y, sx * SUB_Q16, sy * SUB_Q16, &pt))
            continue;
        sub_normal(eye, x, y, sx, sy, &pt);
        za_soft_pixel(L, &pt, from, bias, &pv, &pl, NULL);
        sv += pv, sl += pl, n++;
    }
    if (n) { /* the mean, rounded to nearest */
        L->vis[(size_t)y * ZA_MAX_W + (size_t)x] = (za_q1_15)((sv + n / 2) / n);
        L->lit[(size_t)y * ZA_MAX_W + (size_t)x] = (za_q1_15)((sl + n / 2) / n);
    }
}

/* Row y's pixels that show a surface lie in [row_lo[y], row_hi[y]) (both
 * 0: none), found once a pass: the loops after it skip the empty rest
 * (most of the image on a small object). */
static uint16_t row_lo[ZA_MAX_H], row_hi[ZA_MAX_H];
static void find_spans(int h)
{
    for (int y = 0; y < h; y++) {
        int lo, hi;
        za_eye_row_span(y, &lo, &hi); /* nothing is seen outside it */
        while (lo < hi && za_eye_patch_tag(lo, y) == UINT32_MAX)
            lo++;
        while (hi > lo && za_eye_patch_tag(hi - 1, y) == UINT32_MAX)
            hi--;
        if (lo == hi)
            lo = hi = 0;
        row_lo[y] = (uint16_t)lo, row_hi[y] = (uint16_t)hi;
    }
}

/* The columns [*lo, *hi) of rows y0 .. y1's spans (those on the image),
 * each widened by m either way, within [0, w) (*lo >= *hi: none): the
 * part of a row the passes below read, all their row copies take. */
static void spans_around(int y0, int y1, int m, int w, int h, int *lo, int *hi)
{
    *lo = w, *hi = 0;
    for (int r = za_max32(y0, 0); r <= y1 && r < h; r++)
        if (row_lo[r] < row_hi[r])
            *lo = za_min32(*lo, row_lo[r] - m), *hi = za_max32(*hi, row_hi[r] + m);
    *lo = za_max32(*lo, 0), *hi = za_min32(*hi, w);
}

/* The edges' pixels evaluated again at their sub-positions: the hard
 * test's (soft = 0) or the soft mask's sharp ones (soft = 1).  Inline at
 * both calls, soft constant; the neighbours' values are compared first
 * (values_apart, edge_with's necessary condition: most pixels stop
 * there, before any look at the eye's store). */
static ZA_ALWAYS_INLINE void refine_edges(za_light_obj *L, const za_view *eye, const za_vec3 *from,
                                          za_bias_mode bias, int w, int h, int soft)
{
    /* rows y - 1 and y before refining, row y from [1] with its ends
     * repeated beside it (a pixel is never apart from itself) */
    static za_q1_15 prev[ZA_MAX_W], row[ZA_MAX_W + 2];
    static uint8_t open[ZA_MAX_W]; /* row y's pixels some 4-neighbour's value is apart from */
    const za_q1_15 *cur = row + 1;
    for (int y = 0; y < h; y++) {
        const za_q1_15 *next = &L->vis[(size_t)(y + 1) * ZA_MAX_W];
        const za_q1_15 *up = y > 0 ? prev : cur, *dn = y + 1 < h ? next : cur; /* (likewise off the image) */
        int lo, hi; /* what rows y (its neighbours) and y + 1 (up) read of row y */
        spans_around(y, y + 1, 1, w, h, &lo, &hi);
        if (lo < hi)
            memcpy(row + 1 + lo, &L->vis[(size_t)y * ZA_MAX_W + (size_t)lo], (size_t)(hi - lo) * sizeof *row);
        row[0] = row[1], row[w + 1] = row[w];
        for (int x = row_lo[y]; x < row_hi[y]; x++) { /* without a branch */
            za_q1_15 v = cur[x];
            open[x] = (uint8_t)((!soft & (v > 0) & (v < ZA_Q1_15_ONE)) | values_apart(soft, cur[x - 1], v) |
                                values_apart(soft, cur[x + 1], v) | values_apart(soft, up[x], v) |
                                values_apart(soft, dn[x], v));
        }
        for (int x = row_lo[y]; x < row_hi[y]; x++) {
            za_q1_15 v = cur[x];
            uint32_t tag;
            if (!open[x])
                continue;
            tag = za_eye_patch_tag(x, y);
            if (tag == UINT32_MAX)
                continue;
            if (!((!soft && v > 0 && v < ZA_Q1_15_ONE) || (x > 0 && edge_with(soft, cur, x - 1, y, tag, v)) ||
                  (x + 1 < w && edge_with(soft, cur, x + 1, y, tag, v)) ||
                  (y > 0 && edge_with(soft, prev, x, y - 1, tag, v)) ||
                  (y + 1 < h && edge_with(soft, next, x, y + 1, tag, v))))
                continue;
            if (!soft)
                refine_hard(L, eye, from, bias, x, y, w, h);
            else if (za_eye_centre_held(x, y))
                refine_soft(L, eye, from, bias, x, y);
        }
        if (lo < hi)
            memcpy(prev + lo, cur + lo, (size_t)(hi - lo) * sizeof *prev);
    }
}

/* The soft mask's pixels at a crease (two faces of a box, or a wall and
 * the floor it stands on, meeting within the pixel): the per-leaf path
 * averaged both faces' results over the pixel, the pixel's one surface
 * gives its own face's alone (contact_rect's penumbra RMSE 0.0511 at
 * db85401, 0.0605 so).  Each of the pixel's 2x2 sub-positions (+-1/4
 * pixel) takes the face it lies on: its own face's vis and lit are the
 * pixel's, its diagonal neighbour's face's that neighbour's (a soft shadow
 * changes little within a pixel; the faces are what differ), so no mask
 * is evaluated again.  Only where that neighbour's vis or lit differs
 * from the pixel's by more than CREASE_DIFF. */
#define CREASE_DIFF (ZA_Q1_15_ONE / 32)
#define CONTACT_PX 2 /* a diagonal neighbour at the edge lies within 1.5 pixels' footprint of it */

/* |a - b| > CREASE_DIFF without a branch: a - b + CREASE_DIFF outside [0, 2 CREASE_DIFF] */
static int far_apart(za_q1_15 a, za_q1_15 b) { return (unsigned)((int)a - b + CREASE_DIFF) > 2u * CREASE_DIFF; }

/* Whether the ray through sub-position (sx, sy) (+-1: a quarter pixel
 * each way) of pixel (x, y) meets its diagonal neighbour's face rather
 * than its own: normals over 60 degrees apart, the two planes met within
 * CREASE_PX pixels' footprint of each other along the ray, the
 * neighbour's centre within CONTACT_PX of the pixel's plane (the faces
 * meet there: not a silhouette over a surface behind), and the
 * neighbour's plane the one a solid shows there: at a convex crease (that
 * centre behind the pixel's plane) the farther of the two, at a concave
 * one the nearer. */
static int on_other_face(const za_view *eye, int x, int y, int sx, int sy)
{
    za_surface own, nb, nc;
    za_q16 eo[3], en[3];
    za_q2_30 n0[3], n1[3];
    int64_t side, d;
    /* the normals first (a surface's normal is the same at every offset):
     * most pairs are not a crease, and their points are not needed */
    if (!za_eye_normal(x, y, n0) || !za_eye_normal(x + sx, y + sy, n1) || za_dot30(n0, n1) >= CREASE_COS ||
        !za_eye_surface_at(eye, x, y, sx * SUB_Q16, sy * SUB_Q16, &own) ||
        !za_eye_surface_at(eye, x + sx, y + sy, -sx * 3 * SUB_Q16, -sy * 3 * SUB_Q16, &nb) ||
        !za_eye_surface(eye, x + sx, y + sy, &nc))
        return 0;
    za_view_eye_q16(eye, &own.p, eo);
    za_view_eye_q16(eye, &nb.p, en);
    d = (int64_t)en[2] - eo[2];
    side = za_asr64(((int64_t)nc.p.x - own.p.x) * own.n[0], 30) + za_asr64(((int64_t)nc.p.y - own.p.y) * own.n[1], 30) +
           za_asr64(((int64_t)nc.p.z - own.p.z) * own.n[2], 30); /* Q16.16 */
    if (!within_px(eye, d, eo[2], CREASE_PX) || !within_px(eye, side, eo[2], CONTACT_PX))
        return 0;
    return side < 0 ? d > 0 : d < 0;
}

/* Which diagonal pairs of rows y and y + 1 (their vis and lit v0, l0 and
 * v1, l1) differ by more than CREASE_DIFF in vis or lit, for the pixels
 * x of row y around both rows' spans: dr[x + 1] with (x + 1, y + 1),
 * dl[x + 1] with (x - 1, y + 1) (0 where that is off the image).  Each
 * pair is tested once, for both its pixels. */
static void diagonal_pairs(const za_q1_15 *v0, const za_q1_15 *l0, const za_q1_15 *v1, const za_q1_15 *l1, int y,
                           int w, uint8_t *dr, uint8_t *dl)
{
    int lo, hi;
    spans_around(y, y + 1, 1, w, y + 2, &lo, &hi);
    for (int x = lo; x < hi; x++) {
        dr[x + 1] = (uint8_t)(x + 1 < w && (far_apart(v0[x], v1[x + 1]) | far_apart(l0[x], l1[x + 1])));
        dl[x + 1] = (uint8_t)(x > 0 && (far_apart(v0[x], v1[x - 1]) | far_apart(l0[x], l1[x - 1])));
    }
}

static void soft_creases(za_light_obj *L, const za_view *eye, int w, int h)
{
    /* rows y - 1, y, y + 1 before this pass, row r at [r % 3] */
    static za_q1_15 vr[3][ZA_MAX_W], lr[3][ZA_MAX_W];
    /* diagonal_pairs of rows r and r + 1 at [r & 1] (rows y - 1 and y) */
    static uint8_t dr[2][ZA_MAX_W + 2], dl[2][ZA_MAX_W + 2];
    for (int y = 0; y < h; y++) {
        for (int r = y == 0 ? 0 : y + 1; r <= y + 1 && r < h; r++) {
            int lo, hi; /* what rows r - 1 .. r + 1 read of row r (diagonal_pairs: 2 beside the spans) */
            spans_around(r - 1, r + 1, 2, w, h, &lo, &hi);
            if (lo >= hi)
                continue;
            memcpy(vr[r % 3] + lo, &L->vis[(size_t)r * ZA_MAX_W + (size_t)lo], (size_t)(hi - lo) * sizeof vr[0][0]);
            memcpy(lr[r % 3] + lo, &L->lit[(size_t)r * ZA_MAX_W + (size_t)lo], (size_t)(hi - lo) * sizeof lr[0][0]);
        }
        if (y + 1 < h)
            diagonal_pairs(vr[y % 3], lr[y % 3], vr[(y + 1) % 3], lr[(y + 1) % 3], y, w, dr[y & 1], dl[y & 1]);
        /* rows y - 1 and y + 1 (k >> 1: 0 above, 1 below) */
        const za_q1_15 *nv[2] = {vr[(y + 2) % 3], vr[(y + 1) % 3]};
        const za_q1_15 *nl[2] = {lr[(y + 2) % 3], lr[(y + 1) % 3]};
        const uint8_t *ur = dr[(y + 1) & 1], *ul = dl[(y + 1) & 1], *cr = dr[y & 1], *cl = dl[y & 1];
        const int rows_in = (y > 0 ? 3 : 0) | (y + 1 < h ? 12 : 0); /* the diagonal neighbours k on the image's rows */
        for (int x = row_lo[y]; x < row_hi[y]; x++) {
            const za_q1_15 v = vr[y % 3][x], l = lr[y % 3][x];
            const int in = rows_in & (x > 0 ? 15 : 10) & (x + 1 < w ? 15 : 5); /* and columns */
            int32_t sv = 0, sl = 0;
            /* first the diagonal neighbours that differ: k = 0 (x - 1, y - 1)
             * is that pixel's dr pair, 1 (x + 1, y - 1) its dl pair */
            int apart = (ur[x] | ul[x + 2] << 1 | cl[x + 1] << 2 | cr[x + 1] << 3) & in, moved = 0;
            if (!apart || !za_eye_centre_held(x, y))
                continue;
            for (int k = 0; k < 4; k++) {
                int sx = k & 1 ? 1 : -1, sy = k & 2 ? 1 : -1;
                if (apart >> k & 1 && za_eye_centre_held(x + sx, y + sy) && on_other_face(eye, x, y, sx, sy))
                    sv += nv[k >> 1][x + sx], sl += nl[k >> 1][x + sx], moved = 1;
                else
                    sv += v, sl += l;
            }
            if (moved) { /* the mean, rounded to nearest */
                L->vis[(size_t)y * ZA_MAX_W + (size_t)x] = (za_q1_15)((sv + 2) >> 2);
                L->lit[(size_t)y * ZA_MAX_W + (size_t)x] = (za_q1_15)((sl + 2) >> 2);
            }
        }
    }
}

/* A silhouette pixel's front surface is a piece that does not hold its
 * centre, its point on the pixel's ray off that piece, its normal often a
 * sliver's, a fold's far side, or a hidden face's that meets the visible
 * one at an edge (eye_pass.h's known limit: the box's back face behind its
 * top's far edge, facing the other way): it takes vis and lit from the
 * 8-neighbour of the same patch whose front layer holds its centre and is
 * nearest in depth, when there is one (those are never changed here, so
 * one pass in place).  Every method's pass ends with it (the soft mask's
 * after its smoothing: contact_rect.scn's acne 10 -> 0). */
size_t za_borrow_source(int x, int y, int w, int h)
{
    uint32_t tag = za_eye_patch_tag(x, y), code, best = UINT32_MAX;
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x, pick = i;
    if (tag == UINT32_MAX || za_eye_centre_held(x, y))
        return i;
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
    return pick;
}

/* For the n lights L at once: the source is the eye's alone.  Inline in
 * the soft pass (borrow_silhouettes is the call the others make: inline
 * there too it cost teapot 1.4 M instructions, a call in the soft pass
 * soft_panel 0.5 M, by the code around them). */
static ZA_ALWAYS_INLINE void borrow_inline(za_light_obj *const *L, int n, int w, int h)
{
    for (int y = 0; y < h; y++)
        for (int x = row_lo[y]; x < row_hi[y]; x++) {
            size_t i = (size_t)y * ZA_MAX_W + (size_t)x, pick;
            if (za_eye_patch_tag(x, y) == UINT32_MAX || za_eye_centre_held(x, y))
                continue; /* (the common case, without the call) */
            pick = za_borrow_source(x, y, w, h);
            for (int l = 0; l < n; l++) {
                L[l]->vis[i] = L[l]->vis[pick];
                L[l]->lit[i] = L[l]->lit[pick];
            }
        }
}
static void borrow_silhouettes(za_light_obj *const *L, int n, int w, int h) { borrow_inline(L, n, w, h); }

/* Two sheets of the front layer in one pixel: pieces within the layer's
 * same-surface tolerance join it whatever their patch (eye_pass.h), so a
 * plate a hair above the floor, seen obliquely, is one layer with the
 * floor beneath it, and at the plate's rim the pixel's one surface (the
 * centre's) stands for both: vis 0 or 1 where the truth is a mean
 * (near_touch.scn: penumbra RMSE 0.2189).  Where the front layer covers
 * the pixel more than once (af > 1) and a 4-neighbour's surface, holding
 * its centre, is another sheet of it (another patch facing the same way,
 * normals within ~25 degrees, its depth within the layer's tolerance:
 * stacked sheets, the farther going on under the nearer across the
 * pixel), the nearer sheet covers
 * min(af - 1, 1) of the pixel and the farther the rest: the pixel's vis
 * and lit become that mean of its own and the neighbour's (of such, the
 * nearest in depth), rounded to nearest, from the values before this
 * pass.  Sheets meeting at an angle (a box's faces, a wall's foot) keep
 * theirs: there the overlap is not the nearer's share (with them,
 * contact_sphere's penumbra RMSE 0.0412 -> 0.0648).  The layer's
 * tolerance is the largest of its pieces' (an edge-on sliver's can span
 * the scene: a box's hidden side joins its top to the floor 0.8 below),
 * so the sheets' gap is also bounded by twice the pixel's own surface's
 * tolerance (the other sheet's pieces may be the steeper: 1.01 to 1.26
 * times it for test_analytic's plate over the floor). */
#define SHEET_COS (ZA_Q2_30_ONE / 10 * 9)

/* Pixel i's surface's depth code at 4-neighbour (x + dx, y + dy) when
 * that shows the same patch holding its centre: 1 and *c, else 0. */
static int sheet_code(int x, int y, int dx, int dy, int w, int h, size_t i, int64_t *c)
{
    int nx = x + dx, ny = y + dy;
    size_t j = (size_t)ny * ZA_MAX_W + (size_t)nx;
    if (nx < 0 || ny < 0 || nx >= w || ny >= h || za_eye_patch_tag(nx, ny) == UINT32_MAX ||
        !za_eye_centre_held(nx, ny) || za_eye_surface_patch(j) != za_eye_surface_patch(i))
        return 0;
    *c = za_eye_surface_code(j);
    return 1;
}

/* The eye's same-surface tolerance (eye_pass.h) of pixel (x, y)'s own
 * surface: its depth step a pixel along x plus along y (central where
 * both neighbours show it, else one-sided, else 0) over
 * ZA_SAME_SURFACE_PX pixels, plus ZA_SAME_SURFACE_EPS; codes. */
static int64_t sheet_tolerance(int x, int y, int w, int h, size_t i)
{
    int64_t c = za_eye_surface_code(i), step = 0;
    for (int k = 0; k < 2; k++) {
        int64_t a, b;
        int ha = sheet_code(x, y, -(k == 0), -(k == 1), w, h, i, &a), hb = sheet_code(x, y, k == 0, k == 1, w, h, i, &b);
        int64_t d = ha && hb ? (b - a) / 2 : ha ? c - a : hb ? b - c : 0;
        step += d < 0 ? -d : d;
    }
    return ZA_SAME_SURFACE_PX * step + ZA_SAME_SURFACE_EPS;
}

/* Whether 4-neighbour (nx, ny), of another patch holding its centre
 * (other_patch_held), shows another sheet of pixel (x, y)'s front layer
 * (above), the pixel's surface `own`, tolerance tol. */
static int other_sheet(const za_view *eye, const za_surface *own, int64_t tol, int x, int y, int nx, int ny)
{
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x, j = (size_t)ny * ZA_MAX_W + (size_t)nx;
    int64_t d = (int64_t)za_eye_surface_code(j) - za_eye_surface_code(i);
    za_surface nb;
    return za_eye_in_front_layer(x, y, za_eye_surface_code(j)) && (d < 0 ? -d : d) <= 2 * tol &&
           za_eye_surface(eye, nx, ny, &nb) && za_dot30(own->n, nb.n) >= SHEET_COS;
}

/* Whether 4-neighbour (nx, ny) shows a surface of another patch than
 * pixel i's that holds its centre (other_sheet's first test, the cheap one). */
static int other_patch_held(size_t i, int nx, int ny, int w, int h)
{
    return nx >= 0 && ny >= 0 && nx < w && ny < h && za_eye_patch_tag(nx, ny) != UINT32_MAX &&
           za_eye_centre_held(nx, ny) &&
           za_eye_surface_patch((size_t)ny * ZA_MAX_W + (size_t)nx) != za_eye_surface_patch(i);
}

/* The n lights L side by side: which neighbour is the other sheet, and
 * the shares, are the eye's alone, found once a pixel for all of them. */
static void blend_sheets(za_light_obj *const *L, int n, const za_view *eye, int w, int h)
{
    /* per light, rows y - 1 and y as they were, row r in [r & 1] */
    static za_q1_15 row_vis[ZA_MAX_LIGHTS][2][ZA_MAX_W], row_lit[ZA_MAX_LIGHTS][2][ZA_MAX_W];
    static const int ox[4] = {-1, 1, 0, 0}, oy[4] = {0, 0, -1, 1};
    for (int y = 0; y < h; y++) {
        size_t r0 = (size_t)y * ZA_MAX_W, len = (size_t)(row_hi[y] - row_lo[y]);
        for (int l = 0; l < n; l++) {
            memcpy(row_vis[l][y & 1] + row_lo[y], &L[l]->vis[r0 + row_lo[y]], len * sizeof row_vis[0][0][0]);
            memcpy(row_lit[l][y & 1] + row_lo[y], &L[l]->lit[r0 + row_lo[y]], len * sizeof row_lit[0][0][0]);
        }
        for (int x = row_lo[y]; x < row_hi[y]; x++) {
            size_t i = r0 + (size_t)x;
            int32_t e = (int32_t)za_eye_front_coverage(x, y) - ZA_Q1_15_ONE, share;
            uint32_t code = za_eye_surface_code(i), best = UINT32_MAX;
            int pick = -1, cand = 0;
            int64_t tol;
            za_surface own;
            if (e <= 0 || !za_eye_centre_held(x, y))
                continue;
            for (int k = 0; k < 4; k++)
                cand |= other_patch_held(i, x + ox[k], y + oy[k], w, h) << k;
            if (!cand || !za_eye_surface(eye, x, y, &own))
                continue;
            tol = sheet_tolerance(x, y, w, h, i);
            for (int k = 0; k < 4; k++) {
                int nx = x + ox[k], ny = y + oy[k];
                uint32_t d;
                if (!(cand >> k & 1) || !other_sheet(eye, &own, tol, x, y, nx, ny))
                    continue;
                d = za_eye_surface_code((size_t)ny * ZA_MAX_W + (size_t)nx);
                d = d > code ? d - code : code - d;
                if (d < best)
                    best = d, pick = k;
            }
            if (pick < 0)
                continue;
            int nx = x + ox[pick], ny = y + oy[pick];
            size_t j = (size_t)ny * ZA_MAX_W + (size_t)nx;
            e = za_min32(e, ZA_Q1_15_ONE);
            share = code < za_eye_surface_code(j) ? e : ZA_Q1_15_ONE - e; /* this pixel's sheet's */
            for (int l = 0; l < n; l++) {
                za_q1_15 nv = ny > y ? L[l]->vis[j] : row_vis[l][ny & 1][nx];
                za_q1_15 nl = ny > y ? L[l]->lit[j] : row_lit[l][ny & 1][nx];
                L[l]->vis[i] = (za_q1_15)(((int64_t)share * row_vis[l][y & 1][x] + (int64_t)(ZA_Q1_15_ONE - share) * nv +
                                           (1 << 14)) >> 15);
                L[l]->lit[i] = (za_q1_15)(((int64_t)share * row_lit[l][y & 1][x] + (int64_t)(ZA_Q1_15_ONE - share) * nl +
                                           (1 << 14)) >> 15);
            }
        }
    }
}

/* L's vis and lit all 0 for a frame of h rows, which writes rows < h
 * only: the rows the frames since the last clear wrote are cleared (none
 * at the first, the static arrays starting 0: a frame of testbed_soft
 * touches 1 MiB less a light). */
static void clear_pixels(za_light_obj *L, int h)
{
    size_t n = (size_t)L->pixel_rows * ZA_MAX_W;
    memset(L->vis, 0, n * sizeof L->vis[0]);
    memset(L->lit, 0, n * sizeof L->lit[0]);
    L->pixel_rows = h;
}

void za_shadow_pixels(za_light_obj *L, const za_view *eye, const za_vec3 *from, za_bias_mode bias, int32_t weight,
                      int first)
{
    int w, h;
    za_eye_size(&w, &h);
    if (first)
        clear_pixels(L, h);
    find_spans(h);
    for (int y = 0; y < h; y++)
        for (int x = row_lo[y]; x < row_hi[y]; x++) {
            size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
            za_surface sf;
            za_q1_15 vis, lit;
            if (!za_eye_surface(eye, x, y, &sf))
                continue;
            evaluate(L, &sf, from, bias, &vis, &lit);
            L->vis[i] = (za_q1_15)(L->vis[i] + weighted(vis, weight));
            L->lit[i] = (za_q1_15)(L->lit[i] + weighted(lit, weight));
        }
    if (L->method == ZA_METHOD_HARD && first && weight == ZA_Q1_15_ONE) {
        refine_edges(L, eye, from, bias, w, h, 0); /* not the reference's samples: their sum is the filter */
        borrow_silhouettes(&L, 1, w, h);
    }
}

/* The lights of lights[0..n_lights) whose method is m, into L (returns
 * how many), their vis and lit cleared for a frame of h rows. */
static int lights_of(za_light_obj *lights, int n_lights, za_light_method m, int h, za_light_obj **L)
{
    int n = 0;
    for (int l = 0; l < n_lights; l++)
        if (lights[l].method == m) {
            L[n++] = &lights[l];
            clear_pixels(&lights[l], h);
        }
    return n;
}

void za_shadow_pixels_soft(za_light_obj *lights, int n_lights, const za_view *eye, za_bias_mode bias)
{
    za_light_obj *L[ZA_MAX_LIGHTS];
    int w, h, n, shown[4], box[4];
    za_eye_size(&w, &h);
    n = lights_of(lights, n_lights, ZA_METHOD_SOFT, h, L);
    if (!n)
        return;
    find_spans(h);
    shown[0] = w, shown[1] = 0, shown[2] = h, shown[3] = 0; /* the spans' box */
    for (int y = 0; y < h; y++)
        if (row_lo[y] < row_hi[y]) {
            shown[0] = za_min32(shown[0], row_lo[y]), shown[1] = za_max32(shown[1], row_hi[y]);
            shown[2] = za_min32(shown[2], y), shown[3] = y + 1;
        }
    za_soft_pixels(L, n, eye, bias, shown, box);
    for (int l = 0; l < n; l++) {
        refine_edges(L[l], eye, &L[l]->centre, bias, w, h, 1);
        smooth_penumbra(L[l], box, w, h);
        soft_creases(L[l], eye, w, h);
    }
    borrow_inline(L, n, w, h);
    blend_sheets(L, n, eye, w, h);
}

/* What a pixel's centre showed in the alias-free test's first pass, read
 * back from the light's vis and lit as that pass leaves them: vis 1 lit,
 * else lit DARK shadowed (set by the first pass, cleared at the end), else
 * a surface not facing the light or nothing seen. */
enum { ST_NONE, ST_AWAY, ST_DARK, ST_LIT };
#define DARK 0xFFFEu    /* above any lit value (<= 1 + a rounding) */
#define WAITING 0xFFFFu /* likewise */
static int st_of(const za_light_obj *L, int x, int y)
{
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    if (L->vis[i])
        return ST_LIT;
    if (L->lit[i] == DARK)
        return ST_DARK;
    return za_eye_patch_tag(x, y) != UINT32_MAX ? ST_AWAY : ST_NONE;
}

/* The first pass's states of rows y - 1 and y ([y & 1], ST_NONE off the
 * row's span), taken as the second pass enters row y, before it changes
 * any of them (it changes only pixels it has passed; row y + 1 is read as
 * it stands). */
static uint8_t row_st[2][ZA_MAX_W];
static void take_row(const za_light_obj *L, int y, int w)
{
    uint8_t *r = row_st[y & 1];
    memset(r, ST_NONE, (size_t)w);
    for (int x = row_lo[y]; x < row_hi[y]; x++)
        r[x] = (uint8_t)st_of(L, x, y);
}

/* Whether pixel (nx, ny) shows another surface than (x, y)'s: its centre's
 * point lies off (x, y)'s tangent plane by over a pixel's footprint there
 * (a surface behind a contour, not the next patch of the same one). */
static int apart(const za_view *eye, int x, int y, int nx, int ny)
{
    za_surface a, b;
    za_q16 e[3];
    if (!za_eye_surface(eye, x, y, &b) || !za_eye_surface(eye, nx, ny, &a))
        return 0;
    za_view_eye_q16(eye, &b.p, e);
    return !within_px(eye, plane_offset(&a.p, &b) >> 16, e[2], 1); /* Q.32 to Q16.16, floored */
}

/* Pixel (x, y) as an edge for the second pass: 0 none (as refine_edges:
 * it shows a surface, and whether its centre is lit differs from a
 * 4-neighbour's that shows one); 1 at the terminator alone (no shadowed
 * centre in or beside it: its sub-positions are taken as lit); 2 at a
 * shadow's edge (they are tested), or shadowed beside another surface
 * (apart): that neighbour's centre says nothing of this surface, whose
 * part of the pixel by its contour may be lit between the centres
 * (teapot's lid below its contour over the shadowed rim). */
static int edge_kind(const za_light_obj *L, const za_view *eye, int x, int y, int w, int h)
{
    static const int8_t dx[4] = {-1, 1, 0, 0}, dy[4] = {0, 0, -1, 1};
    const uint8_t *cur = row_st[y & 1], *up = row_st[(y + 1) & 1];
    uint32_t tag = za_eye_patch_tag(x, y);
    int sc = cur[x], nb[4], edge = 0, dark = sc == ST_DARK;
    if (sc == ST_NONE)
        return 0;
    nb[0] = x > 0 ? cur[x - 1] : ST_NONE;
    nb[1] = x + 1 < w ? cur[x + 1] : ST_NONE;
    nb[2] = y > 0 ? up[x] : ST_NONE;
    nb[3] = y + 1 < h ? st_of(L, x, y + 1) : ST_NONE;
    for (int k = 0; k < 4; k++)
        if (nb[k] != ST_NONE) {
            edge |= (nb[k] == ST_LIT) != (sc == ST_LIT);
            dark |= nb[k] == ST_DARK;
        }
    if (edge)
        return dark ? 2 : 1;
    /* a shadowed pixel beside a surface past a contour (apart: two surfaces
     * decoded, so only once the cheap tests leave it open) */
    if (sc == ST_DARK)
        for (int k = 0; k < 4; k++)
            if (nb[k] != ST_NONE && za_eye_patch_tag(x + dx[k], y + dy[k]) != tag &&
                apart(eye, x, y, x + dx[k], y + dy[k]))
                return 2;
    return 0;
}

/* One walk of L's pieces over list r; every walk after the first is
 * counted into the plan, as the coverage walk is. */
static void izb_walk(za_light_obj *L, const za_izb_list *r, const za_scene *s, za_stats *stats, int *walks)
{
    za_izb_run(r, &L->buf, s, stats);
    if ((*walks)++)
        stats->leaves_planned += L->buf.planned;
}

/* A terminator's pixel: the share of the pixel that faces the light and
 * its mean lit value, with N.L taken as the plane (in x, y on screen)
 * through the sub-positions' cosines cs[k] (at +-1/4 pixel, k's bit 0 x,
 * bit 1 y), on a TERM_N x TERM_N grid over the pixel: where a smooth
 * surface turns away from the light is known within the pixel from those
 * cosines, better than by counting four of them (0.25 steps). */
#define TERM_N 16
#define SMOOTH_COS (ZA_Q2_30_ONE / 10 * 9)
static void terminator_mean(const za_q2_30 cs[4], za_q1_15 *vis, za_q1_15 *lit)
{
    /* at (x, y) = ((2i + 1 - N) / 2N, (2j + 1 - N) / 2N) pixels the cosine
     * times 2N is a 2N + gx (2i + 1 - N) + gy (2j + 1 - N): per pixel,
     * gx = cs1 + cs3 - cs0 - cs2 (the mean right minus left over 1/2) */
    int64_t a = ((int64_t)cs[0] + cs[1] + cs[2] + cs[3]) * (TERM_N / 2); /* 2N times the mean */
    int64_t gx = (int64_t)cs[1] + cs[3] - cs[0] - cs[2], gy = (int64_t)cs[2] + cs[3] - cs[0] - cs[1], sum = 0;
    int32_t facing = 0;
    for (int j = 0; j < TERM_N; j++)
        for (int i = 0; i < TERM_N; i++) {
            int64_t c = a + gx * (2 * i + 1 - TERM_N) + gy * (2 * j + 1 - TERM_N);
            if (c > 0)
                facing++, sum += c;
        }
    *vis = (za_q1_15)((facing * ZA_Q1_15_ONE + TERM_N * TERM_N / 2) / (TERM_N * TERM_N));
    /* the mean cosine, Q2.30 times 2N^3, to Q1.15, rounded */
    *lit = (za_q1_15)((sum + ((int64_t)TERM_N * TERM_N * TERM_N << 15)) / ((int64_t)TERM_N * TERM_N * TERM_N << 16));
}

/* The sub-positions of pixel (x, y) that face the light.  SUB_LIT takes
 * them as lit, into the pixel's vis and lit.  SUB_ADD adds them to r, each
 * noting its lit value, and keeps in the pixel's vis which sub_points gave
 * (nk[k] in bits 2k, 2k + 1) and which of those face the light (point q:
 * bit 8 + q), its lit WAITING, for izb_read. */
enum { SUB_ADD, SUB_LIT };
static void izb_sub(za_light_obj *L, za_izb_list *r, const za_view *eye, za_bias_mode bias, int x, int y, int w,
                    int h, int how)
{
    za_surface pts[8];
    za_q1_15 pv[8], pl[8];
    za_q2_30 cq[8];
    int nk[4], n = sub_points(eye, x, y, w, h, pts, nk);
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    unsigned shape = (unsigned)(nk[0] | nk[1] << 2 | nk[2] << 4 | nk[3] << 6);
    int plain = shape == 0x55; /* one surface at each sub-position */
    for (int q = 0; q < n; q++) {
        za_q2_30 cs = 0;
        int has = light_cos(&pts[q], &L->centre, &cs);
        cq[q] = cs;
        pv[q] = pl[q] = 0;
        plain &= has;
        if (!has || cs <= 0)
            continue;
        pv[q] = ZA_Q1_15_ONE;
        pl[q] = lit_of(cs, ZA_Q1_15_ONE);
        if (how == SUB_ADD) {
            za_izb_add(r, &L->buf, &pts[q].p, pts[q].patch, cs, bias, pl[q]);
            shape |= 1u << (8 + q);
        }
    }
    for (int q = 0; plain && q < 4; q++) /* and a smooth one: no crease across the pixel */
        plain = za_dot30(pts[q].n, pts[3 - q].n) >= SMOOTH_COS && za_dot30(pts[q].n, pts[q ^ 1].n) >= SMOOTH_COS;
    if (how == SUB_ADD)
        L->vis[i] = (za_q1_15)shape, L->lit[i] = (za_q1_15)WAITING;
    else if (plain)
        terminator_mean(cq, &L->vis[i], &L->lit[i]);
    else
        sub_mean(nk, pv, pl, &L->vis[i], &L->lit[i]);
}

/* The results of pixel i's sub-positions, added by izb_sub from receiver
 * *j on, into its vis and lit. */
static void izb_read(za_light_obj *L, size_t i, uint32_t *j)
{
    unsigned shape = L->vis[i];
    za_q1_15 pv[8], pl[8];
    int nk[4], n = 0;
    for (int k = 0; k < 4; k++)
        n += nk[k] = (int)(shape >> (2 * k) & 3);
    for (int q = 0; q < n; q++) {
        pv[q] = pl[q] = 0;
        if (!(shape >> (8 + q) & 1))
            continue;
        if (!za_izb_shadowed(&L->buf, *j))
            pv[q] = ZA_Q1_15_ONE, pl[q] = za_izb_note(&L->buf, *j);
        ++*j;
    }
    sub_mean(nk, pv, pl, &L->vis[i], &L->lit[i]);
}

/* A position in row order over the rows' spans (find_spans); y == h past
 * the last. */
typedef struct {
    int x, y;
} cursor;

static void skip_empty(cursor *c, int h)
{
    while (c->y < h && row_lo[c->y] == row_hi[c->y])
        c->y++;
    if (c->y < h)
        c->x = row_lo[c->y];
}

static cursor first_px(int h)
{
    cursor c = {0, 0};
    skip_empty(&c, h);
    return c;
}

static void next_px(cursor *c, int h)
{
    if (++c->x < row_hi[c->y])
        return;
    c->y++;
    skip_empty(c, h);
}

static int same_px(const cursor *a, const cursor *b) { return a->x == b->x && a->y == b->y; }

/* Whether every list of r[0..n) has room for `need` more. */
static int room_all(const za_izb_list *r, int n, uint32_t need)
{
    for (int i = 0; i < n; i++)
        if (za_izb_room(&r[i]) < need)
            return 0;
    return 1;
}

/* The first pass of lights L[0..n): every pixel's centre, its surface
 * found once for all of them, added to the list of each light it faces,
 * in batches of the receivers a list holds (one batch up to
 * ZA_IZB_SLOTS); each light then walked and its results read back. */
static void izb_centres(za_light_obj *const *L, int n, const za_scene *s, const za_view *eye, za_bias_mode bias,
                        za_stats *stats, int *walks)
{
    za_izb_list r[ZA_MAX_LIGHTS];
    int h, w;
    cursor c;
    za_eye_size(&w, &h);
    c = first_px(h);
    for (cursor start = c; start.y < h; start = c) {
        for (int l = 0; l < n; l++)
            za_izb_begin(&r[l], s);
        for (; c.y < h && room_all(r, n, 1); next_px(&c, h)) {
            size_t k = (size_t)c.y * ZA_MAX_W + (size_t)c.x;
            za_surface sf;
            if (!za_eye_surface(eye, c.x, c.y, &sf))
                continue; /* nothing seen, or no normal */
            for (int l = 0; l < n; l++) {
                za_q2_30 cs;
                if (!light_cos(&sf, &L[l]->centre, &cs) || cs <= 0)
                    continue;
                za_izb_add(&r[l], &L[l]->buf, &sf.p, sf.patch, cs, bias, 0);
                L[l]->vis[k] = ZA_Q1_15_ONE;
                L[l]->lit[k] = lit_of(cs, ZA_Q1_15_ONE);
            }
        }
        for (int l = 0; l < n; l++) {
            uint32_t j = 0;
            if (!r[l].n)
                continue;
            izb_walk(L[l], &r[l], s, stats, &walks[l]);
            for (cursor q = start; !same_px(&q, &c); next_px(&q, h)) {
                size_t k = (size_t)q.y * ZA_MAX_W + (size_t)q.x;
                if (L[l]->vis[k] && za_izb_shadowed(&L[l]->buf, j++))
                    L[l]->vis[k] = 0, L[l]->lit[k] = (za_q1_15)DARK;
            }
        }
    }
}

/* The second pass of light L: the 2x2 sub-positions of the edges, in
 * batches of whole pixels (at most 8 receivers each); then no pixel is
 * left DARK. */
static void izb_edges(za_light_obj *L, const za_scene *s, const za_view *eye, za_bias_mode bias, za_stats *stats,
                      int *walks)
{
    za_izb_list r;
    int h, w, taken = -1; /* the last row whose states row_st holds */
    cursor c;
    za_eye_size(&w, &h);
    c = first_px(h);
    for (cursor start = c; start.y < h; start = c) {
        uint32_t j = 0;
        za_izb_begin(&r, s);
        for (; c.y < h && za_izb_room(&r) >= 8; next_px(&c, h)) {
            int kind;
            if (taken != c.y) {
                if (taken != c.y - 1 && c.y > 0)
                    memset(row_st[(c.y + 1) & 1], ST_NONE, (size_t)w); /* row y - 1 shows nothing */
                take_row(L, c.y, w);
                taken = c.y;
            }
            kind = edge_kind(L, eye, c.x, c.y, w, h);
            if (kind)
                izb_sub(L, &r, eye, bias, c.x, c.y, w, h, kind == 2 ? SUB_ADD : SUB_LIT);
        }
        if (r.n)
            izb_walk(L, &r, s, stats, walks);
        for (cursor q = start; !same_px(&q, &c); next_px(&q, h)) {
            size_t k = (size_t)q.y * ZA_MAX_W + (size_t)q.x;
            if (L->lit[k] == WAITING)
                izb_read(L, k, &j);
        }
    }
    for (cursor q = first_px(h); q.y < h; next_px(&q, h)) {
        size_t k = (size_t)q.y * ZA_MAX_W + (size_t)q.x;
        if (L->lit[k] == DARK)
            L->lit[k] = 0;
    }
}

void za_shadow_pixels_izb(za_light_obj *lights, int n_lights, const za_scene *s, const za_view *eye,
                          za_bias_mode bias, za_stats *stats)
{
    za_light_obj *L[ZA_MAX_LIGHTS];
    int w, h, n, walks[ZA_MAX_LIGHTS] = {0};
    za_eye_size(&w, &h);
    n = lights_of(lights, n_lights, ZA_METHOD_IZB, h, L);
    if (!n)
        return;
    find_spans(h);
    izb_centres(L, n, s, eye, bias, stats, walks);
    for (int l = 0; l < n; l++)
        izb_edges(L[l], s, eye, bias, stats, &walks[l]);
    borrow_silhouettes(L, n, w, h);
}
