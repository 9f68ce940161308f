/* tri.h - triangles on a screen of Q24.7 corners (private): the edge
 * function (eye_pass.c, shadow_pass.c, izb.c) and the set-up shared by the
 * light buffers' raster (shadow_pass.c) and the alias-free test (izb.c). */
#ifndef ZA_TRI_H
#define ZA_TRI_H

#include <stdint.h>

#include "za_fixed.h"

/* Twice the signed area of (a, b, p): Q24.7 corners give Q.14. */
static inline int64_t za_edge_fn(int32_t ax, int32_t ay, int32_t bx, int32_t by, int32_t px, int32_t py)
{
    return (int64_t)(bx - ax) * (py - ay) - (int64_t)(by - ay) * (px - ax);
}

/* Triangle (i0, *i1, *i2) of the corners x, y: *i1 and *i2 swapped when
 * needed so that its doubled area (returned, Q.14) is positive, and its
 * bounding box lo_x, hi_x, lo_y, hi_y in box[].  Returns 0 for a triangle
 * of no area or wider than max_extent on a side (whose stepped edge values
 * could overflow). */
static inline int64_t za_tri_setup(const int32_t *x, const int32_t *y, int i0, int *i1, int *i2, int64_t max_extent,
                                   int32_t box[4])
{
    int64_t area = za_edge_fn(x[i0], y[i0], x[*i1], y[*i1], x[*i2], y[*i2]);
    if (area == 0)
        return 0;
    if (area < 0) {
        int t = *i1;
        *i1 = *i2;
        *i2 = t;
        area = -area;
    }
    box[0] = za_min32(x[i0], za_min32(x[*i1], x[*i2]));
    box[1] = za_max32(x[i0], za_max32(x[*i1], x[*i2]));
    box[2] = za_min32(y[i0], za_min32(y[*i1], y[*i2]));
    box[3] = za_max32(y[i0], za_max32(y[*i1], y[*i2]));
    if ((int64_t)box[1] - box[0] > max_extent || (int64_t)box[3] - box[2] > max_extent)
        return 0;
    return area;
}

#endif
