/* light.c - where a light is, and stratified points over its area.
 *
 * Shapes (include/zalpha.h, src/scene_parse.c): a sphere is sampled as the
 * disc of its radius through its centre, facing the point that looks at it
 * (what a point sees of a sphere far away compared to its radius); a rect
 * is centre + a edge_u + b edge_v, a, b in [-1/2, 1/2]; a segment runs from
 * pos to end.  Zero-size lights are points. */
#include <math.h>

#include "oracle.h"

zo_vec zo_light_centre(const za_light *l)
{
    zo_vec p = zo_q16_vec(&l->pos);
    if (l->kind == ZA_LIGHT_SEGMENT)
        return zo_scale(zo_add(p, zo_q16_vec(&l->end)), 0.5);
    return p;
}

int zo_light_is_point(const za_light *l)
{
    switch (l->kind) {
    case ZA_LIGHT_SPHERE:
        return l->radius == 0;
    case ZA_LIGHT_RECT:
        return l->edge_u.x == 0 && l->edge_u.y == 0 && l->edge_u.z == 0 && l->edge_v.x == 0 &&
               l->edge_v.y == 0 && l->edge_v.z == 0;
    case ZA_LIGHT_SEGMENT:
        return l->pos.x == l->end.x && l->pos.y == l->end.y && l->pos.z == l->end.z;
    default:
        return 1;
    }
}

/* Shirley and Chiu's concentric map of [0,1)^2 onto the unit disc: equal
 * areas to equal areas, so strata of the square stay strata of the disc. */
static void concentric(double a, double b, double *x, double *y)
{
    double sx = 2 * a - 1, sy = 2 * b - 1, r, phi;
    if (sx == 0 && sy == 0) {
        *x = *y = 0;
        return;
    }
    if (fabs(sx) > fabs(sy))
        r = sx, phi = ZO_PI / 4 * (sy / sx);
    else
        r = sy, phi = ZO_PI / 2 - ZO_PI / 4 * (sx / sy);
    *x = r * cos(phi);
    *y = r * sin(phi);
}

zo_vec zo_light_sample(const za_light *l, zo_vec p, int n, int ka, int kb, double ja, double jb)
{
    zo_vec c = zo_light_centre(l);
    double a = (ka + ja) / n, b = (kb + jb) / n;
    if (zo_light_is_point(l))
        return c;
    if (l->kind == ZA_LIGHT_SEGMENT) {
        zo_vec p0 = zo_q16_vec(&l->pos), p1 = zo_q16_vec(&l->end);
        double t = (ka + n * kb + ja) / ((double)n * n);
        return zo_add(p0, zo_scale(zo_sub(p1, p0), t));
    }
    if (l->kind == ZA_LIGHT_RECT)
        return zo_add(c, zo_add(zo_scale(zo_q16_vec(&l->edge_u), a - 0.5), zo_scale(zo_q16_vec(&l->edge_v), b - 0.5)));
    {
        /* sphere: a disc facing p, spanned by any two axes across c - p */
        zo_vec w = zo_norm(zo_sub(c, p)), t, e1, e2;
        double x, y, rad = zo_q16(l->radius);
        t = fabs(w.x) < 0.6 ? zo_v(1, 0, 0) : zo_v(0, 1, 0);
        e1 = zo_norm(zo_cross(w, t));
        e2 = zo_cross(w, e1);
        concentric(a, b, &x, &y);
        return zo_add(c, zo_add(zo_scale(e1, rad * x), zo_scale(e2, rad * y)));
    }
}
