/* soft_pixels.c - the soft shadow pass, adaptive on screen (see soft_pixels.h). */
#include "soft_pixels.h"
#include "shadow_pixels.h"

#define MIN_COS (ZA_Q2_30_ONE / 64) /* the bias of a point edge-on to a light's centre */
#define AGREE_COS (ZA_Q2_30_ONE / 10 * 9) /* normals within ~25 degrees */
#ifndef ZA_SOFT_SPREAD
#define ZA_SOFT_SPREAD (ZA_Q1_15_ONE / 16) /* the widest spread of visibilities interpolated (soft_pixels.h) */
#endif

void za_soft_pixel(za_light_obj *L, const za_surface *sf, const za_vec3 *from, za_bias_mode bias, za_q1_15 *vis,
                   za_q1_15 *lit, za_vec3 *aim)
{
    int64_t d[3] = {(int64_t)from->x - sf->p.x, (int64_t)from->y - sf->p.y, (int64_t)from->z - sf->p.z};
    za_q2_30 ln[3], cs;
    za_vec3 seen = *from;
    *vis = *lit = 0;
    if (za_normalize3_fast(d, ln)) { /* within 2 LSB of Q2.30: enough for N.L and the bias */
        /* part of the light may be in front of the surface even when its
         * centre is not: shade towards the centre of the part that is seen */
        cs = za_dot30(sf->n, ln);
        *vis = za_soft_test(&L->buf, &L->soft, sf->patch, &sf->p, sf->n, cs > MIN_COS ? cs : MIN_COS, bias, &seen);
        *lit = za_shade_lit(&sf->p, sf->n, &seen, *vis);
    }
    if (aim)
        *aim = seen;
}

/* An evaluated pixel, as its neighbours see it (44 bytes; four rows of
 * them are kept). */
typedef struct {
    za_vec3 aim;          /* the centre of the part of the light it sees, Q16.16 world */
    za_q2_30 n[3];        /* its normal */
    int32_t pos_x, pos_y; /* its position in the light's buffer (za_soft_seen), Q.8 texels */
    int32_t reach_q8;     /* its reach (za_soft_seen), at most INT32_MAX: a smaller one only agrees less */
    int32_t search_q8;    /* lattice pixels: za_soft_search, at most the buffer's width (else 0: unknown) */
    za_q1_15 vis;
    uint8_t tag;          /* its patch (za_eye_patch_tag's patch bits) */
    uint8_t ok;           /* it has a surface that holds its centre, within POS_MAX of the buffer's origin */
} corner;

/* A receiver seen farther out in the light's buffer (Q.8 texels) is not
 * recorded: its neighbours are evaluated. */
#define POS_MAX ((int64_t)1 << 30)

/* Record c's position and reach from what the mask saw, s; 0 when the
 * position lies beyond POS_MAX. */
static int take_seen(corner *c, const za_soft_seen *s)
{
    if (s->pos_x < -POS_MAX || s->pos_x > POS_MAX || s->pos_y < -POS_MAX || s->pos_y > POS_MAX)
        return 0;
    c->pos_x = (int32_t)s->pos_x, c->pos_y = (int32_t)s->pos_y;
    c->reach_q8 = (int32_t)za_max64(za_min64(s->reach_q8, INT32_MAX), INT32_MIN);
    return 1;
}

/* One light's pass over a frame: the light (shaded from its centre), its
 * records (rows: the even pixels of four rows, row_at), the eye and bias,
 * and whether other lights share its pixels' surfaces (surface). */
typedef struct {
    za_light_obj *L;
    corner (*rows)[ZA_MAX_W / 2 + 1];
    const za_view *eye;
    za_bias_mode bias;
    int x0, w; /* its columns [x0, w) (covered_box) */
    int shared;
} pass;

/* The surfaces of one row's pixels as the last light's pass met them (row
 * key y + 1; 0: none yet this frame): with several lights, each step of
 * the lattice (one row's pixels) is taken by every light in turn, the
 * first decoding each pixel's surface (za_eye_surface: ~330 instructions)
 * and the others reading it here. */
static struct {
    za_surface sf;
    int32_t key;
    int has;
} seen_row[ZA_MAX_W];

/* Pixel (x, y)'s surface (in *sf or the shared row), NULL when it has
 * none. */
static ZA_ALWAYS_INLINE const za_surface *surface(const pass *p, int x, int y, za_surface *sf)
{
    if (!p->shared)
        return za_eye_surface(p->eye, x, y, sf) ? sf : NULL;
    if (seen_row[x].key != y + 1) {
        seen_row[x].has = za_eye_surface(p->eye, x, y, &seen_row[x].sf);
        seen_row[x].key = y + 1;
    }
    return seen_row[x].has ? &seen_row[x].sf : NULL;
}

/* Evaluate pixel (x, y), whose surface is sf (NULL: none), with the
 * mask; c (when not NULL) records it.  A silhouette pixel that takes a
 * neighbour's vis and lit at the end of the pass (shadow_pixels.c
 * borrow_silhouettes) is not evaluated for itself (nothing reads its own
 * before: the smoothing, the edges and the creases read only pixels that
 * hold their centre), but, when recorded, at that neighbour's surface:
 * the value it will show, and a record its neighbours can be
 * interpolated from. */
static void evaluate_surface(const pass *p, const za_surface *sf, int x, int y, corner *c)
{
    za_light_obj *L = p->L;
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    za_surface source;
    za_vec3 aim;
    L->vis[i] = L->lit[i] = 0;
    if (c)
        c->ok = 0;
    if (!sf)
        return;
    if (!za_eye_centre_held(x, y)) {
        int w, h;
        size_t j;
        za_eye_size(&w, &h);
        j = za_borrow_source(x, y, w, h);
        if (j != i && (!c || !za_eye_surface(p->eye, (int)(j % ZA_MAX_W), (int)(j / ZA_MAX_W), &source)))
            return;
        if (j != i)
            sf = &source;
    }
    za_soft_pixel(L, sf, &L->centre, p->bias, &L->vis[i], &L->lit[i], &aim);
    if (c) {
        c->search_q8 = 0;
        c->aim = aim;
        for (int j = 0; j < 3; j++)
            c->n[j] = sf->n[j];
        c->tag = (uint8_t)za_eye_patch_tag(x, y);
        c->vis = L->vis[i];
        c->ok = (sf == &source || za_eye_centre_held(x, y)) && take_seen(c, &L->soft.seen);
    }
}

/* Evaluate pixel (x, y) with the mask; c (when not NULL) records it. */
static void evaluate_at(const pass *p, int x, int y, corner *c)
{
    za_surface sf;
    evaluate_surface(p, surface(p, x, y, &sf), x, y, c);
}

/* The mean of the n (2 or 4) pixels' positions in the light's buffer
 * (Q.8 texels, rounded down). */
static void mean_pos(const corner *const *cs, int n, int64_t *mx, int64_t *my)
{
    int64_t sx = 0, sy = 0;
    for (int j = 0; j < n; j++)
        sx += cs[j]->pos_x, sy += cs[j]->pos_y;
    *mx = za_asr64(sx, n == 4 ? 2 : 1), *my = za_asr64(sy, n == 4 ? 2 : 1);
}

/* Whether layer bound t holds nothing or patch tag alone. */
static int alone(uint32_t t, uint32_t tag) { return za_layer_code(t) == 0 || (t & ZA_TAG_BITS) == tag; }

/* Whether the light's buffer holds no texel of a patch other than tag
 * (either layer) within twice the widest search of the n pixels cs
 * around the box of their positions (the pyramid's bounds of its tiles,
 * or of its squares of 64 or 256 where that box spans 8 tiles or more):
 * then no pixel between them has a blocker of another patch. */
static int patch_alone(const za_soft_state *sl, const corner *const *cs, int n, uint32_t tag)
{
    static const int side[3] = {ZA_SOFT_TILE, 64, 256}; /* levels 1, 2, 3 */
    const za_soft_bound *bounds[3] = {sl->tile, sl->sq64, sl->sq256};
    int64_t x0 = INT64_MAX, x1 = INT64_MIN, y0 = INT64_MAX, y1 = INT64_MIN, r = 0;
    int tx0, tx1, ty0, ty1, k = 0;
    for (int j = 0; j < n; j++) {
        if (cs[j]->search_q8 <= 0)
            return 0; /* unknown */
        x0 = za_min64(x0, cs[j]->pos_x), x1 = za_max64(x1, cs[j]->pos_x);
        y0 = za_min64(y0, cs[j]->pos_y), y1 = za_max64(y1, cs[j]->pos_y);
        r = za_max64(r, cs[j]->search_q8);
    }
    r = 2 * r + ZA_TEXEL_ONE; /* (scan's square grows by a texel) */
    tx0 = (int)za_max64(za_asr64(x0 - r, ZA_TEXEL_BITS), 0), tx1 = (int)za_min64(za_asr64(x1 + r, ZA_TEXEL_BITS), ZA_LIGHT_SIZE - 1);
    ty0 = (int)za_max64(za_asr64(y0 - r, ZA_TEXEL_BITS), 0), ty1 = (int)za_min64(za_asr64(y1 + r, ZA_TEXEL_BITS), ZA_LIGHT_SIZE - 1);
    if (tx0 > tx1 || ty0 > ty1)
        return 1; /* off the buffer: nothing there */
    while (k < 2 && za_max32(tx1 - tx0, ty1 - ty0) >= 8 * side[k])
        k++;
    for (int ty = ty0 / side[k]; ty <= ty1 / side[k]; ty++)
        for (int tx = tx0 / side[k]; tx <= tx1 / side[k]; tx++) {
            const za_soft_bound *b = &bounds[k][ty * ZA_SOFT_NODES(k + 1) + tx];
            if (!alone(b->up, tag) || !alone(b->lo, tag))
                return 0;
        }
    return 1;
}

/* Whether normals a and b (unit within 2 LSB: their dot product is then
 * above AGREE_COS) are the same: one planar piece's pixels share one. */
static int same_normal(const za_q2_30 a[3], const za_q2_30 b[3]) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; }

/* Whether the n evaluated pixels cs around (x, y), s pixels apart, whose
 * surface is sf and patch tag (za_eye_patch_tag), agree with it and with
 * each other: one smooth surface, visibilities within ZA_SOFT_SPREAD of
 * each other; at 4 pixels apart every fully lit one's reach at least twice
 * its distance in the light's buffer from their mean; at 8, all fully lit
 * or all fully hidden, and no other patch near them in the light's buffer
 * (patch_alone) (soft_pixels.h). */
static ZA_ALWAYS_INLINE int agree(const za_soft_state *sl, const corner *const *cs, int n, int x, int y, uint32_t tag,
                                  const za_surface *sf, int s)
{
    za_q1_15 lo = cs[0]->vis, hi = cs[0]->vis;
    int64_t mx = 0, my = 0;
    if (!za_eye_centre_held(x, y))
        return 0;
    if (s >= 4)
        mean_pos(cs, n, &mx, &my);
    for (int j = 0; j < n; j++) {
        if (!cs[j]->ok || cs[j]->tag != tag || (!same_normal(cs[j]->n, sf->n) && za_dot30(cs[j]->n, sf->n) < AGREE_COS))
            return 0;
        if (s >= 4 && cs[j]->vis == ZA_Q1_15_ONE) {
            int64_t dx = cs[j]->pos_x - mx, dy = cs[j]->pos_y - my;
            if (cs[j]->reach_q8 / 2 < za_max64(dx < 0 ? -dx : dx, dy < 0 ? -dy : dy)) /* Q.8 texels */
                return 0;
        }
        lo = cs[j]->vis < lo ? cs[j]->vis : lo, hi = cs[j]->vis > hi ? cs[j]->vis : hi;
    }
    if (s == 8)
        return (lo == ZA_Q1_15_ONE || hi == 0) && patch_alone(sl, cs, n, tag);
    return hi - lo <= ZA_SOFT_SPREAD;
}

/* Pixel (x, y) from the n (2 or 4) pixels cs around it: their mean
 * visibility and mean aim where they agree, else evaluated; c, at the
 * coarse level only (else NULL), records it for the next level.  Inline
 * with agree at each call: n and c are then constants, and s too at the
 * finest level (a call per pixel and light, its loops and branches on
 * them, cost testbed_soft 3.3 M instructions). */
static ZA_ALWAYS_INLINE void fill(const pass *p, int x, int y, const corner *const *cs, int n, int s,
                                   corner *c)
{
    za_light_obj *L = p->L;
    const int sh = n == 4 ? 2 : 1;
    const uint32_t tag = za_eye_patch_tag(x, y); /* (read once: the stores below may alias the eye's arrays) */
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    za_surface own;
    const za_surface *sf = surface(p, x, y, &own);
    int64_t a[3] = {0, 0, 0}, v = 0;
    za_vec3 aim;
    if (!sf || !agree(&L->soft, cs, n, x, y, tag, sf, s)) {
        evaluate_surface(p, sf, x, y, c);
        return;
    }
    for (int j = 0; j < n; j++)
        a[0] += cs[j]->aim.x, a[1] += cs[j]->aim.y, a[2] += cs[j]->aim.z, v += cs[j]->vis;
    /* the means, rounded to nearest, halves up */
    aim.x = (za_q16)za_asr64(a[0] + n / 2, sh);
    aim.y = (za_q16)za_asr64(a[1] + n / 2, sh);
    aim.z = (za_q16)za_asr64(a[2] + n / 2, sh);
    L->vis[i] = (za_q1_15)((v + n / 2) >> sh);
    L->lit[i] = za_shade_lit(&sf->p, sf->n, &aim, L->vis[i]);
    if (c) {
        c->aim = aim;
        for (int j = 0; j < 3; j++)
            c->n[j] = sf->n[j];
        int64_t mx, my;
        c->tag = (uint8_t)tag;
        c->vis = L->vis[i];
        c->ok = 1; /* agree: its centre is held */
        mean_pos(cs, n, &mx, &my);
        c->pos_x = (int32_t)mx, c->pos_y = (int32_t)my; /* (between theirs) */
        c->reach_q8 = INT32_MAX;
        for (int j = 0; j < n; j++)
            c->reach_q8 = za_min32(c->reach_q8, cs[j]->reach_q8);
        c->search_q8 = 0;
    }
}

/* Whether pixel (x, y) shows nothing; then its vis and lit are 0 and c
 * (when not NULL) records no surface, as evaluate_surface has them, at
 * no call (half the covered box's pixels are empty on testbed_soft). */
static ZA_ALWAYS_INLINE int blank(const pass *p, int x, int y, corner *c)
{
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    if (za_eye_patch_tag(x, y) != UINT32_MAX)
        return 0;
    p->L->vis[i] = p->L->lit[i] = 0;
    if (c)
        c->ok = 0;
    return 1;
}

/* Row y's lattice pixels, x % s == 0 (s = 8, or 4 in the last rows),
 * evaluated (records r, pixel x at [x / 2]). */
static void lattice_row(const pass *p, int y, int s, int up, int dn, int ri)
{
    corner *r = p->rows[ri];
    (void)up, (void)dn;
    for (int x = p->x0; x < p->w; x += s) {
        evaluate_at(p, x, y, &r[x / 2]);
        if (s == 8 && r[x / 2].ok) /* (only the widest level asks) */
            r[x / 2].search_q8 = (int32_t)za_min64(za_soft_search(&p->L->soft), (int64_t)ZA_LIGHT_SIZE * ZA_TEXEL_ONE);
    }
}

/* Row y's pixels of x % s == s / 2 (records r, whose x % s == 0 are
 * recorded) filled from those at x +- s / 2 (at the last column,
 * evaluated). */
static void halve_row(const pass *p, int y, int s, int up, int dn, int ri)
{
    const int d = s / 2;
    corner *r = p->rows[ri];
    (void)up, (void)dn;
    for (int x = p->x0 + d; x < p->w; x += s) {
        if (blank(p, x, y, &r[x / 2]))
            continue;
        if (x + d < p->w) {
            const corner *ch[2] = {&r[(x - d) / 2], &r[(x + d) / 2]};
            fill(p, x, y, ch, 2, s, &r[x / 2]);
        } else
            evaluate_at(p, x, y, &r[x / 2]);
    }
}

/* Row y's pixels of x % (s / 2) == 0 (records r) between rows y - s / 2
 * and y + s / 2 (up, dn, recorded there): x % s == 0 from the two above
 * and below, x % s == s / 2 from the four diagonal ones (at the last
 * column, the two above and below). */
static void between_row(const pass *p, int y, int s, int ui, int di, int ri)
{
    const int d = s / 2;
    const corner *up = p->rows[ui], *dn = p->rows[di];
    corner *r = p->rows[ri];
    for (int x = p->x0; x < p->w; x += d) {
        if (blank(p, x, y, &r[x / 2]))
            continue;
        if (x % s == d && x + d < p->w) {
            const corner *cs[4] = {&up[(x - d) / 2], &up[(x + d) / 2], &dn[(x - d) / 2], &dn[(x + d) / 2]};
            fill(p, x, y, cs, 4, s, &r[x / 2]);
        } else {
            const corner *cv[2] = {&up[x / 2], &dn[x / 2]};
            fill(p, x, y, cv, 2, s, &r[x / 2]);
        }
    }
}

/* Row y's pixels of odd x from those at x +- 1 (records r). */
static void odd_columns(const pass *p, int y, int s, int up, int dn, int ri)
{
    const corner *r = p->rows[ri];
    (void)s, (void)up, (void)dn;
    for (int x = p->x0 + 1; x < p->w; x += 2) {
        if (blank(p, x, y, NULL))
            continue;
        if (x + 1 < p->w) {
            const corner *ch[2] = {&r[x / 2], &r[x / 2 + 1]}; /* its left and right */
            fill(p, x, y, ch, 2, 2, NULL);
        } else
            evaluate_at(p, x, y, NULL); /* the last column, none to its right */
    }
}

/* Row y, between rows y - 1 and y + 1 whose even pixels are recorded (up,
 * dn): even x from the two above and below, odd x from the four diagonal
 * ones. */
static void odd_row(const pass *p, int y, int s, int ui, int di, int r)
{
    const corner *up = p->rows[ui], *dn = p->rows[di];
    (void)s, (void)r;
    for (int x = p->x0; x < p->w; x++) {
        if (blank(p, x, y, NULL))
            continue;
        if (x % 2 == 0) {
            const corner *cv[2] = {&up[x / 2], &dn[x / 2]};
            fill(p, x, y, cv, 2, 2, NULL);
        } else if (x + 1 < p->w) {
            const corner *cs[4] = {&dn[x / 2], &dn[x / 2 + 1], &up[x / 2], &up[x / 2 + 1]};
            fill(p, x, y, cs, 4, 2, NULL);
        } else
            evaluate_at(p, x, y, NULL);
    }
}

/* Every pixel of row y evaluated (the last rows, none below them). */
static void evaluated_row(const pass *p, int y, int s, int up, int dn, int r)
{
    (void)s, (void)up, (void)dn, (void)r;
    for (int x = p->x0; x < p->w; x++)
        evaluate_at(p, x, y, NULL);
}

/* The part of the w x h image the pass walks: columns [*x0, *x1) and
 * rows [*y0, *y1) holding every pixel that shows a surface (shown, as
 * za_soft_pixels has it), from lattice columns and rows (multiples of 8)
 * to the first lattice column and row past them (or the image's edge):
 * the pass outside it would evaluate empty pixels only.  Returns 0 when
 * nothing is seen. */
static int covered_box(const int shown[4], int w, int h, int *x0, int *x1, int *y0, int *y1)
{
    if (shown[0] >= shown[1] || shown[2] >= shown[3])
        return 0;
    *x0 = shown[0] & ~7, *x1 = za_min32(w, ((shown[1] - 1) & ~7) + 9);
    *y0 = shown[2] & ~7, *y1 = za_min32(h, ((shown[3] - 1) & ~7) + 9);
    return 1;
}

/* Each light's records of the even pixels of four rows: the lattice rows
 * y0 and y0 + 8 (multiples of 8, alternately), y0 + 4, and y0 + 2 then
 * y0 + 6 (band takes them in that order): row_at's index. */
static corner rows[ZA_MAX_LIGHTS][4][ZA_MAX_W / 2 + 1];
static int row_at(int y) { return y % 8 == 0 ? (y / 8) % 2 : y % 8 == 4 ? 2 : 3; }

/* One step of the lattice: row y's pixels of one kind, from and into the
 * records of rows up, dn and r (row_at's indices; those a step has no use
 * for are ignored). */
typedef void step(const pass *p, int y, int s, int up, int dn, int r);

/* The step for each of the n lights' passes ps in turn (surface). */
static void each(const pass *ps, int n, step *f, int y, int s, int up, int dn, int r)
{
    for (int l = 0; l < n; l++)
        f(&ps[l], y, s, up, dn, r);
}

/* Rows y0 + 1 .. y0 + s between lattice rows y0 and y0 + s (s = 8 or 4),
 * the records of row y0's even pixels made: row y0 + s's lattice (and at
 * s = 8 row y0 + 4's pixels of multiples of 4), then by bands of 4 rows
 * their even pixels at 2 and their odd pixels (so that row y0 + 2's
 * records are done with before row y0 + 6's are made); each step for the
 * n lights ps. */
static void band(const pass *ps, int n, int y0, int s)
{
    each(ps, n, lattice_row, y0 + s, s, 0, 0, row_at(y0 + s));
    if (s == 8) {
        each(ps, n, halve_row, y0 + 8, 8, 0, 0, row_at(y0 + 8));
        each(ps, n, between_row, y0 + 4, 8, row_at(y0), row_at(y0 + 8), row_at(y0 + 4));
    }
    for (int y = y0; y < y0 + s; y += 4) {
        each(ps, n, halve_row, y + 4, 4, 0, 0, row_at(y + 4));
        each(ps, n, between_row, y + 2, 4, row_at(y), row_at(y + 4), row_at(y + 2));
        each(ps, n, odd_columns, y + 2, 2, 0, 0, row_at(y + 2));
        each(ps, n, odd_columns, y + 4, 2, 0, 0, row_at(y + 4));
        each(ps, n, odd_row, y + 1, 2, row_at(y), row_at(y + 2), 0);
        each(ps, n, odd_row, y + 3, 2, row_at(y + 2), row_at(y + 4), 0);
    }
}

void za_soft_pixels(za_light_obj *const *L, int n, const za_view *eye, za_bias_mode bias, const int shown[4],
                    int box[4])
{
    pass ps[ZA_MAX_LIGHTS];
    int w, h, y0, x0, x1;
    za_eye_size(&w, &h);
    box[0] = box[1] = box[2] = box[3] = 0;
    if (!covered_box(shown, w, h, &x0, &x1, &y0, &h))
        return;
    box[0] = x0, box[1] = x1, box[2] = y0, box[3] = h;
    for (int l = 0; l < n; l++) {
        pass p = {L[l], rows[l], eye, bias, x0, x1, n > 1};
        ps[l] = p;
    }
    for (int x = 0; n > 1 && x < w; x++)
        seen_row[x].key = 0; /* (another frame's) */
    each(ps, n, lattice_row, y0, 8, 0, 0, row_at(y0));
    each(ps, n, halve_row, y0, 8, 0, 0, row_at(y0));
    each(ps, n, halve_row, y0, 4, 0, 0, row_at(y0));
    each(ps, n, odd_columns, y0, 2, 0, 0, row_at(y0));
    for (; y0 + 8 < h; y0 += 8)
        band(ps, n, y0, 8);
    if (y0 + 4 < h) { /* 4 to 7 rows below the last lattice row y0 (at the image's edge) */
        band(ps, n, y0, 4);
        y0 += 4;
    }
    /* the last 1 to 3 rows below the last lattice row y0 */
    if (y0 + 2 < h) {
        int r0 = row_at(y0), r2 = row_at(y0 + 2);
        each(ps, n, lattice_row, y0 + 2, 4, 0, 0, r2);
        each(ps, n, halve_row, y0 + 2, 4, 0, 0, r2);
        each(ps, n, odd_columns, y0 + 2, 2, 0, 0, r2);
        each(ps, n, odd_row, y0 + 1, 2, r0, r2, 0);
        if (y0 + 3 < h)
            each(ps, n, evaluated_row, y0 + 3, 2, 0, 0, 0);
    } else if (y0 + 1 < h) {
        each(ps, n, evaluated_row, y0 + 1, 2, 0, 0, 0);
    }
}
