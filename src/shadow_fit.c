/* shadow_fit.c - a light's frustum fitted to where shadows can fall (see shadow_fit.h). */
#include "shadow_fit.h"

#define TOL 8 /* Q16.16: control points this near a plane lie in it (the scene's rounding) */
#define UNBOUNDED ((int64_t)1 << 62) /* a screen box of a patch reaching behind the light */

/* One patch as the fit sees it. */
typedef struct {
    int64_t x0, y0, x1, y1; /* box of its control points on the light's screen, Q16.16 pixels */
    int64_t w0, w1;         /* their nearest and farthest depth, Q16.16 */
    int64_t n[3];           /* flat: its plane's normal (world, |component| < 2^29), n1 = |n|_1 */
    int64_t n1;
    int side;               /* flat, the whole light off its plane: the light's side (+-1); else 0 */
} fit_patch;

static fit_patch fp[ZA_MAX_PATCHES];

static int64_t abs64(int64_t a) { return a < 0 ? -a : a; }

/* The plane of p's control points when they are flat, and the light's side
 * of it when no point of the light (within reach of its centre) is on it. */
static void plane_of(const za_patch *p, const za_vec3 *light, int64_t reach, fit_patch *f)
{
    int64_t a[3] = {(int64_t)p->cp[3].x - p->cp[0].x, (int64_t)p->cp[3].y - p->cp[0].y, (int64_t)p->cp[3].z - p->cp[0].z};
    int64_t b[3] = {(int64_t)p->cp[12].x - p->cp[0].x, (int64_t)p->cp[12].y - p->cp[0].y,
                    (int64_t)p->cp[12].z - p->cp[0].z};
    int64_t dl;
    int sh = 0;
    f->side = 0;
    while (za_max64(za_max64(abs64(a[0]), abs64(a[1])), za_max64(abs64(a[2]), za_max64(abs64(b[0]), za_max64(abs64(b[1]), abs64(b[2]))))) >>
               sh >= ((int64_t)1 << 20))
        sh++;
    for (int k = 0; k < 3; k++)
        a[k] >>= sh, b[k] >>= sh; /* < 2^20: the cross product < 2^41 */
    f->n[0] = a[1] * b[2] - a[2] * b[1];
    f->n[1] = a[2] * b[0] - a[0] * b[2];
    f->n[2] = a[0] * b[1] - a[1] * b[0];
    while (za_max64(abs64(f->n[0]), za_max64(abs64(f->n[1]), abs64(f->n[2]))) >= ((int64_t)1 << 29))
        for (int k = 0; k < 3; k++)
            f->n[k] /= 2;
    f->n1 = abs64(f->n[0]) + abs64(f->n[1]) + abs64(f->n[2]);
    if (f->n1 == 0)
        return; /* a degenerate net: taken as curved */
    for (int i = 1; i < 16; i++) {
        /* n < 2^29, differences <= 2^32: the dot product < 3 * 2^61 */
        int64_t d = f->n[0] * ((int64_t)p->cp[i].x - p->cp[0].x) + f->n[1] * ((int64_t)p->cp[i].y - p->cp[0].y) +
                    f->n[2] * ((int64_t)p->cp[i].z - p->cp[0].z);
        if (abs64(d) > TOL * f->n1) {
            f->n1 = 0; /* curved */
            return;
        }
    }
    dl = f->n[0] * ((int64_t)light->x - p->cp[0].x) + f->n[1] * ((int64_t)light->y - p->cp[0].y) +
         f->n[2] * ((int64_t)light->z - p->cp[0].z);
    if (abs64(dl) / f->n1 > reach + TOL) /* |n|_1 >= |n|_2: the light's distance exceeds that */
        f->side = dl > 0 ? 1 : -1;
}

/* Whether flat patch f leaves all of q on the light's side (or on its plane). */
static int beside(const fit_patch *f, const za_patch *pf, const za_patch *q)
{
    if (!f->side)
        return 0;
    for (int i = 0; i < 16; i++) {
        int64_t d = f->n[0] * ((int64_t)q->cp[i].x - pf->cp[0].x) + f->n[1] * ((int64_t)q->cp[i].y - pf->cp[0].y) +
                    f->n[2] * ((int64_t)q->cp[i].z - pf->cp[0].z);
        if (f->side * d < -TOL * f->n1)
            return 0;
    }
    return 4;
}

/* A point of the light's eye space (Q16.16) on its screen, Q16.16 pixels. */
static void screen(const za_view *v, const za_q16 e[3], int64_t *px, int64_t *py)
{
    *px = v->cx_q16 + v->focal_q16 * e[0] / e[2];
    *py = v->cy_q16 - v->focal_q16 * e[1] / e[2];
}

int za_shadow_fit(const za_view *v, const za_scene *s, const za_vec3 *light, int64_t reach_q16, int centred,
                  const za_vec3 seen[8], za_vec3 out[4])
{
    int64_t ex0 = INT64_MAX, ey0 = INT64_MAX, ex1 = INT64_MIN, ey1 = INT64_MIN, ew1 = 0;
    int64_t wx0 = INT64_MAX, wy0 = INT64_MAX, wx1 = INT64_MIN, wy1 = INT64_MIN, grow = 0;
    if (reach_q16 >= ((int64_t)1 << 30))
        return 0; /* a light 16384 units wide reaches everything */
    for (int i = 0; i < 8; i++) {
        za_q16 e[3];
        int64_t px, py;
        za_view_eye_q16(v, &seen[i], e);
        if (e[2] <= ZA_Q16_ONE / 64) { /* at or behind the light: the buffer's edges bound the box */
            ex0 = ey0 = INT64_MIN, ex1 = ey1 = INT64_MAX;
            continue;
        }
        screen(v, e, &px, &py);
        ex0 = za_min64(ex0, px), ex1 = za_max64(ex1, px), ey0 = za_min64(ey0, py), ey1 = za_max64(ey1, py);
        ew1 = za_max64(ew1, e[2]);
    }
    /* the buffer holds no more of it (its field of view may be capped) */
    ex0 = za_max64(ex0, 0), ex1 = za_min64(ex1, (int64_t)v->width << 16);
    ey0 = za_max64(ey0, 0), ey1 = za_min64(ey1, (int64_t)v->height << 16);
    if (ex0 > ex1 || ey0 > ey1 || ew1 == 0)
        return 0;
    for (int p = 0; p < s->n_patches; p++) {
        za_hpatch hp;
        fit_patch *f = &fp[p];
        za_view_patch(v, &s->patches[p], &hp);
        f->x0 = f->y0 = f->w0 = INT64_MAX;
        f->x1 = f->y1 = f->w1 = INT64_MIN;
        for (int i = 0; i < 16; i++) {
            int64_t px, py;
            f->w1 = za_max64(f->w1, za_view_h_to_q16(v, hp.c[2][i]));
            if (hp.c[2][i] <= v->w_near) { /* at or behind the light's centre: the whole screen */
                f->x0 = f->y0 = -UNBOUNDED, f->x1 = f->y1 = UNBOUNDED, f->w0 = 1;
                continue;
            }
            za_view_project(v, hp.c[0][i], hp.c[1][i], hp.c[2][i], &px, &py);
            f->x0 = za_min64(f->x0, px), f->x1 = za_max64(f->x1, px);
            f->y0 = za_min64(f->y0, py), f->y1 = za_max64(f->y1, py);
            f->w0 = za_max64(za_min64(f->w0, za_view_h_to_q16(v, hp.c[2][i])), 1);
        }
        if (f->w0 == 1)
            f->x0 = f->y0 = -UNBOUNDED, f->x1 = f->y1 = UNBOUNDED;
        plane_of(&s->patches[p], light, reach_q16, f);
    }
    for (int q = 0; q < s->n_patches; q++)
        for (int p = 0; p < s->n_patches; p++) {
            const fit_patch *fq = &fp[q], *fc = &fp[p];
            int64_t m, x0, y0, x1, y1;
            if ((p == q && fc->n1) || fc->w0 >= fq->w1 || beside(fc, &s->patches[p], &s->patches[q]))
                continue;
            /* the light's reach at the caster's nearest depth, Q16.16 pixels
             * (reach < 2^30, focal <= 2^32: the product fits), at most 2^40
             * (16 M pixels: the eye's box then bounds it anyway) */
            m = za_min64(reach_q16 * v->focal_q16 / fc->w0, (int64_t)1 << 40);
            x0 = za_max64(za_max64(fq->x0, fc->x0 - m), ex0);
            x1 = za_min64(za_min64(fq->x1, fc->x1 + m), ex1);
            y0 = za_max64(za_max64(fq->y0, fc->y0 - m), ey0);
            y1 = za_min64(za_min64(fq->y1, fc->y1 + m), ey1);
            if (x0 > x1 || y0 > y1)
                continue;
            wx0 = za_min64(wx0, x0), wx1 = za_max64(wx1, x1), wy0 = za_min64(wy0, y0), wy1 = za_max64(wy1, y1);
            grow = za_max64(grow, m);
        }
    if (wx0 > wx1)
        return 0;
    /* widened for the blockers of the window's receivers; never beyond what the eye sees */
    wx0 = za_max64(wx0 - grow, ex0), wx1 = za_min64(wx1 + grow, ex1);
    wy0 = za_max64(wy0 - grow, ey0), wy1 = za_min64(wy1 + grow, ey1);
    /* a window about as wide as the eye's box would only move the texel
     * grid (a square buffer: its wider side sets the texel) */
    if (10 * za_max64(wx1 - wx0, wy1 - wy0) >= 9 * za_max64(ex1 - ex0, ey1 - ey0))
        return 0;
    /* and, for an area light, never below 1/ZA_FIT_FINEST of it, grown
     * about its middle (the bound on the soft search, shadow_fit.h) */
    if (reach_q16 > 0) {
        int64_t least = za_max64(ex1 - ex0, ey1 - ey0) / ZA_FIT_FINEST;
        if (za_max64(wx1 - wx0, wy1 - wy0) < least) {
            int64_t gx = (least - (wx1 - wx0) + 1) / 2, gy = (least - (wy1 - wy0) + 1) / 2;
            wx0 -= gx, wx1 += gx, wy0 -= gy, wy1 += gy;
        }
    }
    if (centred) { /* the same axis: a window symmetric about its centre */
        int64_t a = za_max64(v->cx_q16 - wx0, wx1 - v->cx_q16), b = za_max64(v->cy_q16 - wy0, wy1 - v->cy_q16);
        wx0 = v->cx_q16 - a, wx1 = v->cx_q16 + a, wy0 = v->cy_q16 - b, wy1 = v->cy_q16 + b;
    }
    /* the window's corners at one depth: their frustum is the window's,
     * aimed at its middle (two depths would widen the box it is aimed at) */
    for (int i = 0; i < 4; i++) {
        int64_t px = i & 1 ? wx1 : wx0, py = i & 2 ? wy1 : wy0, w = ew1;
        za_q16 e[3];
        e[0] = (za_q16)((px - v->cx_q16) * w / v->focal_q16);
        e[1] = (za_q16)((v->cy_q16 - py) * w / v->focal_q16);
        e[2] = (za_q16)w;
        za_view_world_q16(v, e, &out[i]);
    }
    return 4;
}
