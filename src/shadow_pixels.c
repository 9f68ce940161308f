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
 * and its plane is a little nearer the eye at the sub-position (two faces
 * of a convex crease, as the per-leaf path saw; at a concave one the other
 * face's plane lies behind, at a silhouette far in front) a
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
    return ea[2] < eb[2] && ((int64_t)eb[2] - ea[2]) * eye->focal_q16 <= (int64_t)CREASE_PX * eb[2] * ZA_Q16_ONE;
}

/* Whether q lies behind (not on the eye's side of) the plane of surface s:
 * (q - s.p) . s.n < 0, on the normal's upper 16 bits. */
static int behind(const za_vec3 *q, const za_surface *s)
{
    return ((int64_t)q->x - s->p.x) * (s->n[0] >> 14) + ((int64_t)q->y - s->p.y) * (s->n[1] >> 14) +
               ((int64_t)q->z - s->p.z) * (s->n[2] >> 14) <
           0;
}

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
        nk[k] = 0;
        if (!za_eye_surface_at(eye, x, y, sx * SUB_Q16, sy * SUB_Q16, &pts[n]))
            continue;
        /* the diagonal neighbour's surface there, when it turns away from this one */
        crease = nx >= 0 && ny >= 0 && nx < w && ny < h &&
                 za_eye_surface_at(eye, nx, ny, -sx * 3 * SUB_Q16, -sy * 3 * SUB_Q16, &pts[n + 1]) &&
                 za_dot30(pts[n].n, pts[n + 1].n) < CREASE_COS;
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

static void refine_edges(za_light_obj *L, const za_view *eye, const za_vec3 *from, za_bias_mode bias, int w, int h)
{
    static za_q1_15 prev[ZA_MAX_W], cur[ZA_MAX_W]; /* rows y - 1 and y before refining */
    for (int y = 0; y < h; y++) {
        const za_q1_15 *next = &L->vis[(size_t)(y + 1) * ZA_MAX_W];
        memcpy(cur, &L->vis[(size_t)y * ZA_MAX_W], (size_t)w * sizeof *cur);
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
            za_q1_15 v = cur[x], pv[8], pl[8];
            za_surface pts[8];
            int nk[4], n;
            if (za_eye_patch_tag(x, y) == UINT32_MAX)
                continue;
            if (!((v > 0 && v < ZA_Q1_15_ONE) || (x > 0 && differs(cur, x - 1, y, v)) ||
                  (x + 1 < w && differs(cur, x + 1, y, v)) || (y > 0 && differs(prev, x, y - 1, v)) ||
                  (y + 1 < h && differs(next, x, y + 1, v))))
                continue;
            n = sub_points(eye, x, y, w, h, pts, nk);
            for (int q = 0; q < n; q++)
                evaluate(L, &pts[q], from, bias, &pv[q], &pl[q]);
            sub_mean(nk, pv, pl, &L->vis[i], &L->lit[i]);
        }
        memcpy(prev, cur, (size_t)w * sizeof *prev);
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
        borrow_silhouettes(L, w, h);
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

/* The alias-free test's first pass, 2 bits a pixel (row stride ZA_MAX_W):
 * what its centre showed. */
enum { ST_NONE, ST_AWAY, ST_DARK, ST_LIT }; /* nothing; a surface not facing the light; shadowed; lit */
static uint8_t state[(ZA_PIXELS + 3) / 4];

static int st_at(size_t i) { return state[i >> 2] >> (2 * (i & 3)) & 3; }
static void st_set(size_t i, int v)
{
    unsigned sh = 2 * (unsigned)(i & 3);
    state[i >> 2] = (uint8_t)((state[i >> 2] & ~(3u << sh)) | (unsigned)v << sh);
}

/* Pixel (x, y) as an edge for the second pass: 0 none (as refine_edges:
 * it shows a surface, and whether its centre is lit differs from a
 * 4-neighbour's that shows one); 1 at the terminator alone (no shadowed
 * centre in or beside it: its sub-positions are taken as lit); 2 at a
 * shadow's edge (they are tested). */
static int edge_kind(int x, int y, int w, int h)
{
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    int sc = st_at(i), nb[4], edge = 0, dark = sc == ST_DARK;
    if (sc == ST_NONE)
        return 0;
    nb[0] = x > 0 ? st_at(i - 1) : ST_NONE;
    nb[1] = x + 1 < w ? st_at(i + 1) : ST_NONE;
    nb[2] = y > 0 ? st_at(i - ZA_MAX_W) : ST_NONE;
    nb[3] = y + 1 < h ? st_at(i + ZA_MAX_W) : ST_NONE;
    for (int k = 0; k < 4; k++)
        if (nb[k] != ST_NONE) {
            edge |= (nb[k] == ST_LIT) != (sc == ST_LIT);
            dark |= nb[k] == ST_DARK;
        }
    return !edge ? 0 : dark ? 2 : 1;
}

/* One walk of L's pieces over the receivers added; every walk after the
 * first is counted into the plan, as the coverage walk is. */
static void izb_walk(za_light_obj *L, const za_scene *s, za_stats *stats, int *walks)
{
    za_izb_run(&L->buf, s, stats);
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
 * them as lit, into the pixel's vis and lit.  SUB_ADD adds them as
 * receivers, each noting its lit value, and keeps in the pixel's vis which
 * sub_points gave (nk[k] in bits 2k, 2k + 1) and which of those face the
 * light (point q: bit 8 + q), its lit WAITING, for izb_read. */
enum { SUB_ADD, SUB_LIT };
#define WAITING 0xFFFFu /* above any lit value (<= 1 + a rounding) */
static void izb_sub(za_light_obj *L, const za_view *eye, za_bias_mode bias, int x, int y, int w, int h, int how)
{
    za_surface pts[8];
    za_q1_15 pv[8], pl[8];
    za_q2_30 cq[8];
    int nk[4], n = sub_points(eye, x, y, w, h, pts, nk);
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    unsigned shape = (unsigned)(nk[0] | nk[1] << 2 | nk[2] << 4 | nk[3] << 6);
    int plain = shape == 0x55; /* one surface at each sub-position */
    for (int q = 0; q < n; q++) {
        int has = light_cos(&pts[q], &L->centre, &cq[q]);
        za_q2_30 cs = cq[q];
        pv[q] = pl[q] = 0;
        plain &= has;
        if (!has || cs <= 0)
            continue;
        pv[q] = ZA_Q1_15_ONE;
        pl[q] = lit_of(cs, ZA_Q1_15_ONE);
        if (how == SUB_ADD) {
            za_izb_add(&L->buf, &pts[q].p, pts[q].patch, cs, bias, pl[q]);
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

/* The next pixel in row order. */
static void next_px(int *x, int *y, int w)
{
    if (++*x == w)
        *x = 0, ++*y;
}

void za_shadow_pixels_izb(za_light_obj *L, const za_scene *s, const za_view *eye, za_bias_mode bias,
                          za_stats *stats)
{
    int w, h, walks = 0;
    size_t n;
    za_eye_size(&w, &h);
    n = (size_t)w * (size_t)h;
    memset(L->vis, 0, sizeof L->vis);
    memset(L->lit, 0, sizeof L->lit);
    memset(state, 0, sizeof state);
    /* first pass: every pixel's centre that faces the light, in batches
     * of the receivers the list holds (one batch up to ZA_IZB_SLOTS) */
    for (size_t start = 0, i; start < n; start = i) {
        uint32_t j = 0;
        int x0 = (int)(start % (size_t)w), y0 = (int)(start / (size_t)w), x = x0, y = y0;
        za_izb_begin(&L->buf, s);
        for (i = start; i < n && za_izb_room() > 0; i++, next_px(&x, &y, w)) {
            size_t k = (size_t)y * ZA_MAX_W + (size_t)x;
            za_surface sf;
            za_q2_30 cs;
            if (za_eye_patch_tag(x, y) == UINT32_MAX)
                continue; /* nothing seen */
            st_set(k, ST_AWAY);
            if (!za_eye_surface(eye, x, y, &sf) || !light_cos(&sf, &L->centre, &cs) || cs <= 0)
                continue;
            za_izb_add(&L->buf, &sf.p, sf.patch, cs, bias, 0);
            st_set(k, ST_LIT);
            L->vis[k] = ZA_Q1_15_ONE;
            L->lit[k] = lit_of(cs, ZA_Q1_15_ONE);
        }
        if (za_izb_room() == ZA_IZB_SLOTS)
            continue;
        izb_walk(L, s, stats, &walks);
        for (size_t q = start; q < i; q++, next_px(&x0, &y0, w)) {
            size_t k = (size_t)y0 * ZA_MAX_W + (size_t)x0;
            if (L->vis[k] && za_izb_shadowed(&L->buf, j++)) {
                st_set(k, ST_DARK);
                L->vis[k] = L->lit[k] = 0;
            }
        }
    }
    /* second pass: the 2x2 sub-positions of the edges, in batches of
     * whole pixels (at most 8 receivers each) */
    for (size_t start = 0, i; start < n; start = i) {
        uint32_t j = 0;
        int x0 = (int)(start % (size_t)w), y0 = (int)(start / (size_t)w), x = x0, y = y0;
        za_izb_begin(&L->buf, s);
        for (i = start; i < n && za_izb_room() >= 8; i++, next_px(&x, &y, w)) {
            int kind = edge_kind(x, y, w, h);
            if (kind)
                izb_sub(L, eye, bias, x, y, w, h, kind == 2 ? SUB_ADD : SUB_LIT);
        }
        if (za_izb_room() < ZA_IZB_SLOTS)
            izb_walk(L, s, stats, &walks);
        for (size_t q = start; q < i; q++, next_px(&x0, &y0, w)) {
            size_t k = (size_t)y0 * ZA_MAX_W + (size_t)x0;
            if (L->lit[k] == WAITING)
                izb_read(L, k, &j);
        }
    }
    borrow_silhouettes(L, w, h);
}
