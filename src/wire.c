/* wire.c - the anaglyph wire frame of section 3.2 (see za_testbed.h).
 *
 * Curves are sampled on a 32 x 32 grid of (u, v) with exact integer basis
 * weights, transformed to the camera's eye space, clipped to a near plane,
 * projected for each eye and drawn with Bresenham lines into a byte mask.
 */
#include "za_testbed.h"
#include "view.h"

#define GRID ZA_WIRE_STEPS        /* u, v = a / GRID, a = 0..GRID */
#define CURVE_STRIDE (GRID / (ZA_WIRE_CURVES - 1))
#define TAN_MAX_Q16 ((int64_t)1 << 28) /* |x / w| is clamped to 4096 */
#define PIXEL_MAX ((int64_t)1 << 29)   /* segments past this many pixels are dropped */

static uint8_t mask[ZA_MAX_W * ZA_MAX_H];
static int mask_w, mask_h;

const uint8_t *za_wire_row(int y)
{
    return &mask[(size_t)y * (size_t)mask_w];
}

void za_wire_size(int *w, int *h)
{
    *w = mask_w, *h = mask_h;
}

/* Basis weights at t = a / GRID, scaled by the denominator:
 * Bezier (N-a)^3, 3a(N-a)^2, 3a^2(N-a), a^3 over N^3;
 * uniform B-spline (N-a)^3, 3a^3-6a^2N+4N^3, -3a^3+3a^2N+3aN^2+N^3, a^3 over 6N^3. */
static int64_t weights(za_basis basis, int a, int64_t w[4])
{
    int64_t n = GRID, b = n - a, t = a;
    if (basis == ZA_BASIS_BEZIER) {
        w[0] = b * b * b, w[1] = 3 * t * b * b, w[2] = 3 * t * t * b, w[3] = t * t * t;
        return n * n * n;
    }
    w[0] = b * b * b;
    w[1] = 3 * t * t * t - 6 * t * t * n + 4 * n * n * n;
    w[2] = -3 * t * t * t + 3 * t * t * n + 3 * t * n * n + n * n * n;
    w[3] = t * t * t;
    return 6 * n * n * n;
}

/* The patch's point at (u, v) = (a, b) / GRID, Q16.16 world, rounded to
 * nearest once per direction.  The weights are non-negative and sum to the
 * denominator, so every partial sum stays below 2^31 * 2^18. */
static void patch_point(const za_patch *p, int a, int b, za_vec3 *out)
{
    int64_t wu[4], wv[4], du = weights(p->basis, a, wu), dv = weights(p->basis, b, wv);
    int64_t acc[3] = {0, 0, 0};
    for (int r = 0; r < 4; r++) {
        int64_t row[3] = {0, 0, 0};
        for (int c = 0; c < 4; c++) {
            const za_vec3 *q = &p->cp[4 * r + c];
            row[0] += wu[c] * q->x, row[1] += wu[c] * q->y, row[2] += wu[c] * q->z;
        }
        for (int k = 0; k < 3; k++)
            acc[k] += wv[r] * za_div_round64(row[k], du);
    }
    out->x = (za_q16)za_div_round64(acc[0], dv);
    out->y = (za_q16)za_div_round64(acc[1], dv);
    out->z = (za_q16)za_div_round64(acc[2], dv);
}

typedef struct {
    const za_view *view;
    int64_t near_q16;      /* eye-space depth of the near plane */
    int64_t offset[2];     /* each eye's offset along the right axis, Q16.16 */
    int64_t shift_q16[2];  /* each eye's frustum shift, Q16.16 pixels */
} stereo;

static int64_t clamp_tan(int64_t t)
{
    return za_max64(-TAN_MAX_Q16, za_min64(TAN_MAX_Q16, t));
}

/* Eye-space point (Q16.16, w >= near) to whole pixels for one eye. */
static void project(const stereo *st, int eye, const int64_t e[3], int64_t *px, int64_t *py)
{
    int64_t tx = clamp_tan(((e[0] - st->offset[eye]) * 65536) / e[2]);
    int64_t ty = clamp_tan((e[1] * 65536) / e[2]);
    int64_t fx = st->view->cx_q16 + st->shift_q16[eye] + za_asr64(st->view->focal_q16 * tx, 16);
    int64_t fy = st->view->cy_q16 - za_asr64(st->view->focal_q16 * ty, 16);
    *px = za_asr64(fx, 16); /* the pixel the point falls in */
    *py = za_asr64(fy, 16);
}

static void plot(int64_t x, int64_t y, uint8_t bit)
{
    mask[(size_t)y * (size_t)mask_w + (size_t)x] |= bit;
}

enum { LEFT = 1, RIGHT = 2, TOP = 4, BOTTOM = 8 };

static int outcode(int64_t x, int64_t y)
{
    return (x < 0 ? LEFT : x >= mask_w ? RIGHT : 0) | (y < 0 ? TOP : y >= mask_h ? BOTTOM : 0);
}

/* Cohen-Sutherland against the mask, then Bresenham.  Coordinates are below
 * 2^29, so every product below fits in 64 bits. */
static void line(int64_t x0, int64_t y0, int64_t x1, int64_t y1, uint8_t bit)
{
    int c0 = outcode(x0, y0), c1 = outcode(x1, y1);
    while (c0 | c1) {
        int c = c0 ? c0 : c1;
        int64_t x, y;
        if (c0 & c1)
            return;
        if (c & TOP)
            x = x0 + (x1 - x0) * (0 - y0) / (y1 - y0), y = 0;
        else if (c & BOTTOM)
            x = x0 + (x1 - x0) * (mask_h - 1 - y0) / (y1 - y0), y = mask_h - 1;
        else if (c & LEFT)
            y = y0 + (y1 - y0) * (0 - x0) / (x1 - x0), x = 0;
        else
            y = y0 + (y1 - y0) * (mask_w - 1 - x0) / (x1 - x0), x = mask_w - 1;
        if (c == c0)
            x0 = x, y0 = y, c0 = outcode(x0, y0);
        else
            x1 = x, y1 = y, c1 = outcode(x1, y1);
    }
    int64_t dx = x1 > x0 ? x1 - x0 : x0 - x1, sx = x0 < x1 ? 1 : -1;
    int64_t dy = y1 > y0 ? y0 - y1 : y1 - y0, sy = y0 < y1 ? 1 : -1;
    int64_t err = dx + dy;
    for (;;) {
        plot(x0, y0, bit);
        if (x0 == x1 && y0 == y1)
            return;
        int64_t e2 = 2 * err;
        if (e2 >= dy)
            err += dy, x0 += sx;
        if (e2 <= dx)
            err += dx, y0 += sy;
    }
}

/* Clip the eye-space segment a-b to w >= near, then draw it for both eyes. */
static void segment(const stereo *st, const int64_t a[3], const int64_t b[3])
{
    int64_t p[3], q[3], n = st->near_q16;
    if (a[2] < n && b[2] < n)
        return;
    for (int k = 0; k < 3; k++)
        p[k] = a[k], q[k] = b[k];
    if (p[2] < n || q[2] < n) {
        int64_t *m = p[2] < n ? p : q; /* the end in front of the near plane */
        const int64_t *o = m == p ? q : p;
        int64_t num = n - m[2], den = o[2] - m[2];
        for (int k = 0; k < 2; k++)
            m[k] += (o[k] - m[k]) * num / den;
        m[2] = n;
    }
    for (int eye = 0; eye < 2; eye++) {
        int64_t x0, y0, x1, y1;
        project(st, eye, p, &x0, &y0);
        project(st, eye, q, &x1, &y1);
        if (za_max64(za_max64(x0 < 0 ? -x0 : x0, y0 < 0 ? -y0 : y0),
                     za_max64(x1 < 0 ? -x1 : x1, y1 < 0 ? -y1 : y1)) >= PIXEL_MAX)
            continue;
        line(x0, y0, x1, y1, eye == 0 ? ZA_WIRE_LEFT : ZA_WIRE_RIGHT);
    }
}

static void eye_point(const za_view *v, const za_patch *p, int a, int b, int64_t e[3])
{
    za_vec3 w;
    za_q16 q[3];
    patch_point(p, a, b, &w);
    za_view_eye_q16(v, &w, q);
    e[0] = q[0], e[1] = q[1], e[2] = q[2];
}

za_status za_wire_draw(const za_scene *s, za_q16 eye_sep)
{
    za_view v;
    stereo st;
    za_q16 look[3];
    za_status status = za_view_camera(&v, s);
    int64_t dist, sep;
    if (status != ZA_OK)
        return status;
    za_view_eye_q16(&v, &s->look, look);
    dist = za_max64(look[2], 1); /* the distance to `look` along the view axis */
    sep = eye_sep > 0 ? eye_sep : dist / 30;
    st.view = &v;
    st.near_q16 = za_max64(dist / 64, 1);
    for (int eye = 0; eye < 2; eye++) {
        int64_t o = eye == 0 ? -sep / 2 : sep - sep / 2;
        /* the shift that brings a point at depth dist to the same pixel for both eyes */
        st.offset[eye] = o;
        st.shift_q16[eye] = za_asr64(v.focal_q16 * clamp_tan(o * 65536 / dist), 16);
    }
    mask_w = s->width, mask_h = s->height;
    for (size_t i = 0; i < (size_t)mask_w * (size_t)mask_h; i++)
        mask[i] = 0;
    for (int pi = 0; pi < s->n_patches; pi++) {
        const za_patch *p = &s->patches[pi];
        for (int dir = 0; dir < 2; dir++)
            for (int c = 0; c <= GRID; c += CURVE_STRIDE) {
                int64_t prev[3], cur[3];
                for (int j = 0; j <= GRID; j++) {
                    if (dir == 0)
                        eye_point(&v, p, c, j, cur); /* iso-u: u fixed, v runs */
                    else
                        eye_point(&v, p, j, c, cur);
                    if (j > 0)
                        segment(&st, prev, cur);
                    for (int k = 0; k < 3; k++)
                        prev[k] = cur[k];
                }
            }
    }
    return ZA_OK;
}
