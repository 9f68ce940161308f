/* view.c - view set-up (camera, light frusta fitted to the scene) and the
 * per-patch transform into homogeneous coordinates. */
#include "view.h"

#define FOCAL_MAX_PX 65536 /* bound on the focal length so focal * x fits in 64 bits */

static int64_t sub64(za_q16 a, za_q16 b) { return (int64_t)a - b; }

/* Eye-space coordinates of a world point, Q16.46 (64-bit).  |p - origin| < 2^33
 * raw and each axis row is a unit vector, so every partial sum stays below
 * 2^63 (Cauchy-Schwarz). */
static void eye_q16_46(const za_view *v, const za_vec3 *p, int64_t out[3])
{
    int64_t d[3] = {sub64(p->x, v->origin.x), sub64(p->y, v->origin.y), sub64(p->z, v->origin.z)};
    for (int i = 0; i < 3; i++)
        out[i] = d[0] * v->axis[i][0] + d[1] * v->axis[i][1] + d[2] * v->axis[i][2];
}

void za_view_eye_q16(const za_view *v, const za_vec3 *p, za_q16 out[3])
{
    int64_t e[3];
    eye_q16_46(v, p, e);
    for (int i = 0; i < 3; i++)
        out[i] = (za_q16)za_round_shift64(e[i], 30);
}

/* Each sum is below 2^62: |e| < 2^31 sqrt(3) and an axis column is a unit
 * vector (Q2.30) as the rows are.  Written out per component, e read once
 * (the loop's overhead cost as much as its work). */
static int64_t world_axis(const za_view *v, int64_t e0, int64_t e1, int64_t e2, int k)
{
    return za_round_shift64_b62(e0 * v->axis[0][k] + e1 * v->axis[1][k] + e2 * v->axis[2][k], 30);
}

void za_view_world_q16(const za_view *v, const za_q16 e[3], za_vec3 *out)
{
    int64_t e0 = e[0], e1 = e[1], e2 = e[2];
    out->x = (za_q16)(v->origin.x + world_axis(v, e0, e1, e2, 0));
    out->y = (za_q16)(v->origin.y + world_axis(v, e0, e1, e2, 1));
    out->z = (za_q16)(v->origin.z + world_axis(v, e0, e1, e2, 2));
}

za_q16 za_view_h_to_q16(const za_view *v, int64_t h)
{
    int sh = v->hbits - 16;
    return sh >= 0 ? (za_q16)za_round_shift64(h, (unsigned)sh) : (za_q16)(h * ((int64_t)1 << -sh));
}

/* x * 2^-n rounded to nearest, n may be negative (then an exact left shift). */
static int64_t scale_pow2(int64_t x, int n)
{
    return n >= 0 ? za_round_shift64(x, (unsigned)n) : x * ((int64_t)1 << -n);
}

/* axis rows from a forward direction and an up hint (world, any scale). */
static za_status set_axes(za_view *v, const int64_t fwd[3], const int64_t up[3])
{
    za_q2_30 f[3], r[3], u[3];
    int64_t rr[3], uu[3];
    if (!za_normalize3(fwd, f))
        return ZA_ERR_BAD_CAMERA;
    /* right = forward x up; true up = right x forward */
    rr[0] = (int64_t)f[1] * up[2] - (int64_t)f[2] * up[1];
    rr[1] = (int64_t)f[2] * up[0] - (int64_t)f[0] * up[2];
    rr[2] = (int64_t)f[0] * up[1] - (int64_t)f[1] * up[0];
    if (!za_normalize3(rr, r))
        return ZA_ERR_BAD_CAMERA;
    uu[0] = (int64_t)r[1] * f[2] - (int64_t)r[2] * f[1];
    uu[1] = (int64_t)r[2] * f[0] - (int64_t)r[0] * f[2];
    uu[2] = (int64_t)r[0] * f[1] - (int64_t)r[1] * f[0];
    if (!za_normalize3(uu, u))
        return ZA_ERR_BAD_CAMERA;
    for (int i = 0; i < 3; i++) {
        v->axis[0][i] = r[i];
        v->axis[1][i] = u[i];
        v->axis[2][i] = f[i];
    }
    return ZA_OK;
}

static int bitlen64(uint64_t x)
{
    int n = 0;
    while (x) {
        n++;
        x >>= 1;
    }
    return n;
}

/* hbits and the depth range from every control point of the scene. */
static za_status fit_depth(za_view *v, const za_scene *s)
{
    uint64_t max_abs = 1;
    int64_t wmin = INT64_MAX, wmax = INT64_MIN;
    for (int p = 0; p < s->n_patches; p++)
        for (int i = 0; i < 16; i++) {
            int64_t e[3];
            eye_q16_46(v, &s->patches[p].cp[i], e);
            for (int k = 0; k < 3; k++) {
                uint64_t a = e[k] < 0 ? (uint64_t)0 - (uint64_t)e[k] : (uint64_t)e[k];
                if (a > max_abs)
                    max_abs = a;
            }
            if (e[2] < wmin)
                wmin = e[2];
            if (e[2] > wmax)
                wmax = e[2];
        }
    /* max_abs < 2^bitlen; h = e * 2^(hbits - 46) <= 2^29 */
    v->hbits = 75 - bitlen64(max_abs);
    if (v->hbits > 46)
        v->hbits = 46;
    if (v->hbits < 0)
        return ZA_ERR_SCENE_RANGE;
    if (wmax <= 0)
        wmax = 1; /* everything behind the view: all pieces are clipped */
    {
        int32_t hi = (int32_t)scale_pow2(wmax, 46 - v->hbits);
        int32_t lo = (int32_t)scale_pow2(wmin, 46 - v->hbits);
        /* Near plane: 1/4096 of the farthest depth, so depth ratios stay bounded. */
        int32_t near = hi / 4096 > 0 ? hi / 4096 : 1;
        v->w_near = near;
        v->w_lo = lo > near ? lo : near;
        v->w_hi = hi > v->w_lo ? hi : v->w_lo + 1;
    }
    return ZA_OK;
}

za_status za_view_camera(za_view *v, const za_scene *s)
{
    int64_t fwd[3] = {sub64(s->look.x, s->eye.x), sub64(s->look.y, s->eye.y), sub64(s->look.z, s->eye.z)};
    int64_t up[3] = {s->up.x, s->up.y, s->up.z};
    za_q2_30 sn, cs;
    za_status st;
    v->origin = s->eye;
    v->width = s->width;
    v->height = s->height;
    st = set_axes(v, fwd, up);
    if (st != ZA_OK)
        return st;
    za_sincos_deg(s->fov_deg / 2, &sn, &cs);
    /* focal = (H / 2) / tan(fov / 2) = (H / 2) * cos / sin, Q16.16 pixels */
    if (sn <= 0)
        return ZA_ERR_RANGE;
    v->focal_q16 = ((int64_t)s->height << 15) * cs / sn;
    if (v->focal_q16 > ((int64_t)FOCAL_MAX_PX << 16) || v->focal_q16 <= 0)
        return ZA_ERR_RANGE;
    v->cx_q16 = (int64_t)s->width << 15;
    v->cy_q16 = (int64_t)s->height << 15;
    return fit_depth(v, s);
}

/* The j-th point a light's frustum is fitted to. */
static const za_vec3 *fit_point(const za_scene *s, const za_vec3 *fit, int n, int j)
{
    return n ? &fit[j] : &s->patches[j / 16].cp[j % 16];
}

/* A segment light's view (an axis_u, no normal) looks square to the
 * segment: forward less its part along axis_u, so that right = forward x
 * up lies along the segment itself and the segment at depth 0 of the
 * buffer, as soft_shadow.h's model has it (a forward at angle t off the
 * segment's normal puts its ends at depths +-h sin t and slants the
 * buffer's rows across it: contact_segment's was 12.7 degrees off).  Kept
 * only where every fit point stays within 75.5 degrees of the new axis
 * (cos > 1/4), else forward stays on their box's centre. */
static void square_to_axis(const za_scene *s, const za_vec3 *pos, const za_vec3 *fit, int n, int count,
                           const int64_t *axis_u, int64_t fwd[3])
{
    int64_t a[3], f[3], p[3], uu, fu;
    za_q2_30 pn[3];
    /* each shifted on its own (p's direction does not depend on either's
     * length), so a short segment keeps 15 bits: the products below stay
     * under 2^49 */
    unsigned sa = za_fit_shift3(axis_u, NULL, 15), sf = za_fit_shift3(fwd, NULL, 15);
    for (int k = 0; k < 3; k++) {
        a[k] = za_asr64(axis_u[k], sa);
        f[k] = za_asr64(fwd[k], sf);
    }
    uu = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
    fu = f[0] * a[0] + f[1] * a[1] + f[2] * a[2];
    for (int k = 0; k < 3; k++)
        p[k] = f[k] * uu - a[k] * fu;
    if (uu == 0 || !za_normalize3(p, pn))
        return;
    for (int j = 0; j < count; j++) {
        const za_vec3 *c = fit_point(s, fit, n, j);
        int64_t q[3] = {(int64_t)c->x - pos->x, (int64_t)c->y - pos->y, (int64_t)c->z - pos->z}, d;
        unsigned qs = za_fit_shift3(q, NULL, 29);
        for (int k = 0; k < 3; k++)
            q[k] = za_asr64(q[k], qs);
        d = q[0] * pn[0] + q[1] * pn[1] + q[2] * pn[2]; /* |q| cos, times 2^30 */
        if (4 * d <= (int64_t)za_isqrt64((uint64_t)(q[0] * q[0] + q[1] * q[1] + q[2] * q[2])) << 30)
            return;
    }
    for (int k = 0; k < 3; k++)
        fwd[k] = p[k];
}

za_status za_view_light(za_view *v, const za_scene *s, const za_vec3 *pos, int size,
                        const za_vec3 *fit, int n, const int64_t *axis_u, const int64_t *normal)
{
    int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    int64_t fwd[3], up[3] = {0, 65536, 0};
    int count = n ? n : 16 * s->n_patches;
    uint64_t tan_q16 = 0; /* max |x| / w and |y| / w over the points, Q16.16 */
    za_status st;
    for (int j = 0; j < count; j++) {
        const za_vec3 *c = fit_point(s, fit, n, j);
        int64_t q[3] = {c->x, c->y, c->z};
        for (int k = 0; k < 3; k++) {
            lo[k] = q[k] < lo[k] ? q[k] : lo[k];
            hi[k] = q[k] > hi[k] ? q[k] : hi[k];
        }
    }
    /* aim at the centre of their bounding box */
    fwd[0] = (lo[0] + hi[0]) / 2 - pos->x;
    fwd[1] = (lo[1] + hi[1]) / 2 - pos->y;
    fwd[2] = (lo[2] + hi[2]) / 2 - pos->z;
    if (fwd[0] == 0 && fwd[1] == 0 && fwd[2] == 0)
        fwd[1] = -65536; /* light at the centre: look down */
    if (normal)
        for (int k = 0; k < 3; k++)
            fwd[k] = normal[k];
    else if (axis_u)
        square_to_axis(s, pos, fit, n, count, axis_u, fwd);
    if (axis_u) {
        /* up = axis_u x forward makes right = forward x up lie along axis_u;
         * shift both down first so the products fit */
        int64_t a[3], f[3];
        unsigned sh = za_fit_shift3(axis_u, fwd, 30);
        for (int k = 0; k < 3; k++) {
            a[k] = za_asr64(axis_u[k], sh);
            f[k] = za_asr64(fwd[k], sh);
        }
        up[0] = a[1] * f[2] - a[2] * f[1];
        up[1] = a[2] * f[0] - a[0] * f[2];
        up[2] = a[0] * f[1] - a[1] * f[0];
        if (up[0] == 0 && up[1] == 0 && up[2] == 0)
            up[1] = 65536; /* axis_u along the view: any up will do */
        /* set_axes multiplies the hint by Q2.30: keep it below 2^31 */
        sh = za_fit_shift3(up, NULL, 31);
        for (int k = 0; k < 3; k++)
            up[k] = za_asr64(up[k], sh);
    } else {
        /* up hint: world y, unless the axis is nearly vertical */
        int64_t ax = fwd[0] < 0 ? -fwd[0] : fwd[0], ay = fwd[1] < 0 ? -fwd[1] : fwd[1];
        int64_t az = fwd[2] < 0 ? -fwd[2] : fwd[2];
        if (ay > 8 * (ax > az ? ax : az)) {
            up[1] = 0;
            up[2] = 65536;
        }
    }
    v->origin = *pos;
    v->width = v->height = size;
    st = set_axes(v, fwd, up);
    if (st != ZA_OK)
        return st;
    for (int j = 0; j < count; j++) {
        za_q16 e[3];
        uint64_t ax, ay, t;
        za_view_eye_q16(v, fit_point(s, fit, n, j), e);
        ax = (uint64_t)(e[0] < 0 ? -(int64_t)e[0] : e[0]);
        ay = (uint64_t)(e[1] < 0 ? -(int64_t)e[1] : e[1]);
        if (ay > ax)
            ax = ay;
        if (e[2] <= 0 || ax >= (uint64_t)ZA_LIGHT_TAN_MAX * (uint64_t)e[2])
            t = (uint64_t)ZA_LIGHT_TAN_MAX << 16;
        else
            t = (ax << 16) / (uint64_t)e[2] + 1;
        tan_q16 = t > tan_q16 ? t : tan_q16;
    }
    /* a little margin so the outermost points land inside the buffer */
    tan_q16 += tan_q16 / 64 + 1;
    v->focal_q16 = (((int64_t)size << 15) << 16) / (int64_t)tan_q16;
    if (v->focal_q16 > ((int64_t)FOCAL_MAX_PX << 16))
        v->focal_q16 = (int64_t)FOCAL_MAX_PX << 16;
    v->cx_q16 = v->cy_q16 = (int64_t)size << 15;
    return fit_depth(v, s);
}

/* Uniform cubic B-spline to Bezier, one direction, integer weights / 6:
 * b0 = (p0 + 4p1 + p2)/6, b1 = (4p1 + 2p2)/6, b2 = (2p1 + 4p2)/6, b3 = (p1 + 4p2 + p3)/6. */
static const int bspline_to_bezier6[4][4] = {{1, 4, 1, 0}, {0, 4, 2, 0}, {0, 2, 4, 0}, {0, 1, 4, 1}};

#define SETUP_GUARD 16 /* extra fraction bits kept through the basis change */

void za_view_patch(const za_view *v, const za_patch *p, za_hpatch *out)
{
    int64_t h[3][16]; /* homogeneous with SETUP_GUARD extra bits: |h| <= 2^45 */
    int sh = 46 - v->hbits - SETUP_GUARD;
    for (int i = 0; i < 16; i++) {
        int64_t e[3];
        eye_q16_46(v, &p->cp[i], e);
        for (int k = 0; k < 3; k++)
            h[k][i] = scale_pow2(e[k], sh);
    }
    for (int k = 0; k < 3; k++) {
        if (p->basis == ZA_BASIS_BEZIER) {
            for (int i = 0; i < 16; i++)
                out->c[k][i] = (int32_t)za_round_shift64(h[k][i], SETUP_GUARD);
            continue;
        }
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++) {
                int64_t acc = 0; /* <= 36 * 2^45 */
                for (int a = 0; a < 4; a++)
                    for (int b = 0; b < 4; b++)
                        acc += (int64_t)bspline_to_bezier6[r][a] * bspline_to_bezier6[c][b] * h[k][a * 4 + b];
                out->c[k][r * 4 + c] = (int32_t)za_div_round64(acc, (int64_t)36 << SETUP_GUARD);
            }
    }
}
