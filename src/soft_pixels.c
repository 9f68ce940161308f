/* soft_pixels.c - the soft shadow pass, adaptive on screen (see soft_pixels.h). */
#include "soft_pixels.h"

#define MIN_COS (ZA_Q2_30_ONE / 64) /* the bias of a point edge-on to a light's centre */
#define AGREE_COS (ZA_Q2_30_ONE / 10 * 9) /* normals within ~25 degrees */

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

/* An evaluated pixel, as its neighbours see it. */
typedef struct {
    za_vec3 aim;    /* the centre of the part of the light it sees, Q16.16 world */
    za_q2_30 n[3];  /* its normal */
    uint32_t tag;   /* its patch (za_eye_patch_tag) */
    za_q1_15 vis;
    int ok;         /* it has a surface that holds its centre */
} corner;

/* Evaluate pixel (x, y) with the mask; c (when not NULL) records it. */
static void evaluate_at(za_light_obj *L, const za_view *eye, const za_vec3 *from, za_bias_mode bias, int x, int y,
                        corner *c)
{
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    za_surface sf;
    za_vec3 aim;
    L->vis[i] = L->lit[i] = 0;
    if (c)
        c->ok = 0;
    if (!za_eye_surface(eye, x, y, &sf))
        return;
    za_soft_pixel(L, &sf, from, bias, &L->vis[i], &L->lit[i], &aim);
    if (c) {
        c->aim = aim;
        for (int j = 0; j < 3; j++)
            c->n[j] = sf.n[j];
        c->tag = za_eye_patch_tag(x, y);
        c->vis = L->vis[i];
        c->ok = za_eye_centre_held(x, y);
    }
}

/* Whether the n evaluated pixels cs around (x, y), whose surface is sf,
 * agree with it and with each other: all fully lit or all fully hidden
 * (soft_pixels.h). */
static int agree(const corner *const *cs, int n, int x, int y, const za_surface *sf)
{
    uint32_t tag = za_eye_patch_tag(x, y);
    za_q1_15 v = cs[0]->vis;
    if (!za_eye_centre_held(x, y))
        return 0;
    for (int j = 0; j < n; j++) {
        if (!cs[j]->ok || cs[j]->tag != tag || za_dot30(cs[j]->n, sf->n) < AGREE_COS || cs[j]->vis != v)
            return 0;
    }
    return v == 0 || v == ZA_Q1_15_ONE;
}

/* Pixel (x, y) from the n (2 or 4) evaluated pixels cs around it: their
 * visibility and mean aim where they agree, else evaluated. */
static void fill(za_light_obj *L, const za_view *eye, const za_vec3 *from, za_bias_mode bias, int x, int y,
                 const corner *const *cs, int n)
{
    const int sh = n == 4 ? 2 : 1;
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    za_surface sf;
    int64_t a[3] = {0, 0, 0};
    za_vec3 aim;
    L->vis[i] = L->lit[i] = 0;
    if (!za_eye_surface(eye, x, y, &sf))
        return;
    if (!agree(cs, n, x, y, &sf)) {
        za_soft_pixel(L, &sf, from, bias, &L->vis[i], &L->lit[i], NULL);
        return;
    }
    for (int j = 0; j < n; j++)
        a[0] += cs[j]->aim.x, a[1] += cs[j]->aim.y, a[2] += cs[j]->aim.z;
    /* the mean aim, rounded to nearest, halves up */
    aim.x = (za_q16)za_asr64(a[0] + n / 2, sh);
    aim.y = (za_q16)za_asr64(a[1] + n / 2, sh);
    aim.z = (za_q16)za_asr64(a[2] + n / 2, sh);
    L->vis[i] = cs[0]->vis;
    L->lit[i] = za_shade_lit(&sf.p, sf.n, &aim, L->vis[i]);
}

void za_soft_pixels(za_light_obj *L, const za_view *eye, const za_vec3 *from, za_bias_mode bias)
{
    /* the evaluated pixels of rows y - 2 and y, pixel x at [x / 2] */
    static corner rows[2][ZA_MAX_W / 2 + 1];
    int w, h;
    za_eye_size(&w, &h);
    for (int y = 0; y < h; y += 2) {
        corner *cur = rows[(y / 2) & 1], *up = rows[(y / 2 + 1) & 1];
        for (int x = 0; x < w; x += 2)
            evaluate_at(L, eye, from, bias, x, y, &cur[x / 2]);
        for (int x = 1; x < w; x += 2) {
            const corner *ch[2] = {&cur[x / 2], &cur[x / 2 + 1]}; /* its left and right */
            if (x + 1 < w)
                fill(L, eye, from, bias, x, y, ch, 2);
            else
                evaluate_at(L, eye, from, bias, x, y, NULL); /* the last column, none to its right */
        }
        if (y == 0)
            continue;
        for (int x = 0; x < w; x++) {
            /* row y - 1, between rows y - 2 and y */
            const corner *cs[4] = {&cur[x / 2], &cur[x / 2 + 1], &up[x / 2], &up[x / 2 + 1]};
            const corner *cv[2] = {&up[x / 2], &cur[x / 2]};
            if (x % 2 == 0)
                fill(L, eye, from, bias, x, y - 1, cv, 2);
            else if (x + 1 < w)
                fill(L, eye, from, bias, x, y - 1, cs, 4);
            else
                evaluate_at(L, eye, from, bias, x, y - 1, NULL);
        }
    }
    if (h % 2 == 0) /* the last row, none below it */
        for (int x = 0; x < w; x++)
            evaluate_at(L, eye, from, bias, x, h - 1, NULL);
}
