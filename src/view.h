/* view.h - a pinhole view (the eye, or a light) and a patch in its
 * homogeneous coordinates.
 *
 * A view's eye space has x to the right, y up, w forward (the depth along
 * the view axis).  Homogeneous coordinates are eye-space coordinates scaled
 * by 2^hbits, hbits chosen per view so that every control point of the
 * scene has |x|, |y|, |w| <= 2^29: the Catmull split (a + b) >> 1 then never
 * overflows.  The perspective divide happens only at the pieces:
 *     pixel x = cx + focal * x / w,   pixel y = cy - focal * y / w.
 */
#ifndef ZA_VIEW_H
#define ZA_VIEW_H

#include "zalpha.h"

#define ZA_H_LIMIT ((int32_t)1 << 29) /* bound on |homogeneous coordinate| */

typedef struct {
    za_q2_30 axis[3][3]; /* rows: right, up, forward, as world unit vectors */
    za_vec3 origin;      /* the view's centre of projection, Q16.16 world */
    int hbits;           /* homogeneous = eye space * 2^hbits (0..46) */
    int width, height;   /* image or buffer size in pixels */
    int64_t focal_q16;   /* pixels per unit of x/w, Q16.16 */
    int64_t cx_q16, cy_q16; /* principal point, Q16.16 pixels */
    int32_t w_near;      /* pieces must have w > w_near (homogeneous units) */
    int32_t w_lo, w_hi;  /* depth range of the scene's control points, clamped to w_near */
} za_view;

/* A patch's 16 control points in a view's homogeneous coordinates, Bezier
 * basis, one array per coordinate: c[0] = x, c[1] = y, c[2] = w. */
typedef struct {
    int32_t c[3][16];
} za_hpatch;

/* The camera of the scene. */
za_status za_view_camera(za_view *v, const za_scene *s);
/* A square light view of `size` pixels from `pos`, aimed at the centre of
 * the box of the n points `fit`, its field of view fitted to contain them
 * (half-angle tangent capped at ZA_LIGHT_TAN_MAX); n == 0 fits the scene's
 * control points.  Its depth range and hbits always cover the whole scene. */
#define ZA_LIGHT_TAN_MAX 4
/* When `normal` is not NULL the view looks along it instead (any scale);
 * when `axis_u` is not NULL the view's x axis is aligned with it. */
za_status za_view_light(za_view *v, const za_scene *s, const za_vec3 *pos, int size,
                        const za_vec3 *fit, int n, const int64_t *axis_u, const int64_t *normal);

/* Control points of a patch in the view's homogeneous coordinates, in the
 * Bezier basis (a B-spline patch is converted exactly in 64-bit and rounded
 * once to nearest). */
void za_view_patch(const za_view *v, const za_patch *p, za_hpatch *out);

/* A world point (Q16.16) in the view's eye space, Q16.16. */
void za_view_eye_q16(const za_view *v, const za_vec3 *p, za_q16 out[3]);
/* An eye-space point (Q16.16) back in world coordinates. */
void za_view_world_q16(const za_view *v, const za_q16 e[3], za_vec3 *out);
/* Homogeneous units to Q16.16 scene units (rounded to nearest). */
za_q16 za_view_h_to_q16(const za_view *v, int64_t h);

/* Project a homogeneous point with w > 0 to Q16.16 pixels (64-bit: far
 * off-screen points do not wrap). */
static inline void za_view_project(const za_view *v, int32_t x, int32_t y, int32_t w,
                                   int64_t *px, int64_t *py)
{
    *px = v->cx_q16 + v->focal_q16 * x / w;
    *py = v->cy_q16 - v->focal_q16 * y / w;
}

#endif
