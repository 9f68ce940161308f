/* patch.c - bicubic patches in double: basis change, evaluation, and how
 * finely to tessellate them.
 *
 * Tessellation rule.  A patch is cut into an n x n grid of (u, v) cells,
 * two triangles each.  For a C2 surface S(u, v), linear interpolation over
 * a triangle of such a cell with steps h = 1/n deviates from S by at most
 *     e <= (h^2 / 8) (M_uu + 2 M_uv + M_vv)
 * (the second-derivative bound of Filip, Magedson and Markot, 1986), where
 * M_xx bounds |S_xx| over the patch; for a Bezier patch
 *     M_uu <= 6 max |b[r][c+2] - 2 b[r][c+1] + b[r][c]|,
 *     M_vv <= 6 max |b[r+2][c] - 2 b[r+1][c] + b[r][c]|,
 *     M_uv <= 9 max |b[r+1][c+1] - b[r+1][c] - b[r][c+1] + b[r][c]|.
 * A world distance e shows on screen as at most e * px_per_unit pixels,
 * px_per_unit = focal * sqrt(1 + tan_x^2 + tan_y^2) / w_min (w_min the
 * patch's nearest control-point depth: the convex hull holds the surface;
 * the square root covers displacements along the ray at the image's
 * corners).  So e < 1/8 pixel needs
 *     n > sqrt((M_uu + 2 M_uv + M_vv) * px_per_unit).
 */
#include <math.h>

#include "oracle.h"

zo_vec zo_norm(zo_vec a)
{
    double l = sqrt(zo_dot(a, a));
    return l > 0 ? zo_scale(a, 1 / l) : a;
}

double zo_q16(za_q16 v) { return (double)v / 65536.0; }

zo_vec zo_q16_vec(const za_vec3 *v) { return zo_v(zo_q16(v->x), zo_q16(v->y), zo_q16(v->z)); }

/* Uniform cubic B-spline to Bezier, one direction, weights / 6 (src/view.c). */
static const double bspline_to_bezier6[4][4] = {{1, 4, 1, 0}, {0, 4, 2, 0}, {0, 2, 4, 0}, {0, 1, 4, 1}};

void zo_patch_bezier(const za_patch *p, zo_vec out[16])
{
    zo_vec cp[16];
    for (int i = 0; i < 16; i++)
        cp[i] = zo_q16_vec(&p->cp[i]);
    if (p->basis == ZA_BASIS_BEZIER) {
        for (int i = 0; i < 16; i++)
            out[i] = cp[i];
        return;
    }
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            zo_vec acc = zo_v(0, 0, 0);
            for (int a = 0; a < 4; a++)
                for (int b = 0; b < 4; b++)
                    acc = zo_add(acc, zo_scale(cp[a * 4 + b], bspline_to_bezier6[r][a] * bspline_to_bezier6[c][b] / 36.0));
            out[r * 4 + c] = acc;
        }
}

/* Bernstein cubic basis and its derivative at t. */
static void bernstein(double t, double b[4], double d[4])
{
    double s = 1 - t;
    b[0] = s * s * s, b[1] = 3 * t * s * s, b[2] = 3 * t * t * s, b[3] = t * t * t;
    d[0] = -3 * s * s, d[1] = 3 * s * s - 6 * t * s, d[2] = 6 * t * s - 3 * t * t, d[3] = 3 * t * t;
}

void zo_patch_eval(const zo_vec b[16], double u, double v, zo_vec *pt, zo_vec *du, zo_vec *dv)
{
    double bu[4], du_[4], bv[4], dv_[4];
    zo_vec p = zo_v(0, 0, 0), pu = p, pv = p;
    bernstein(u, bu, du_);
    bernstein(v, bv, dv_);
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            const zo_vec q = b[r * 4 + c];
            p = zo_add(p, zo_scale(q, bv[r] * bu[c]));
            pu = zo_add(pu, zo_scale(q, bv[r] * du_[c]));
            pv = zo_add(pv, zo_scale(q, dv_[r] * bu[c]));
        }
    *pt = p, *du = pu, *dv = pv;
}

static double len3(zo_vec a, zo_vec b, zo_vec c, zo_vec d)
{
    zo_vec e = zo_add(zo_sub(a, b), zo_sub(d, c)); /* a - b - c + d */
    return sqrt(zo_dot(e, e));
}

#define STEPS_MIN 2
#define STEPS_MAX 512

int zo_patch_steps(const zo_vec b[16], double px_per_unit)
{
    double muu = 0, mvv = 0, muv = 0, n;
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 2; c++) {
            /* second differences: along u in row r, along v in column r */
            zo_vec su = zo_add(zo_sub(b[r * 4 + c + 2], zo_scale(b[r * 4 + c + 1], 2)), b[r * 4 + c]);
            zo_vec sv = zo_add(zo_sub(b[(c + 2) * 4 + r], zo_scale(b[(c + 1) * 4 + r], 2)), b[c * 4 + r]);
            muu = fmax(muu, 6 * sqrt(zo_dot(su, su)));
            mvv = fmax(mvv, 6 * sqrt(zo_dot(sv, sv)));
        }
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            muv = fmax(muv, 9 * len3(b[(r + 1) * 4 + c + 1], b[(r + 1) * 4 + c], b[r * 4 + c + 1], b[r * 4 + c]));
    n = ceil(sqrt((muu + 2 * muv + mvv) * px_per_unit)) + 1;
    return n < STEPS_MIN ? STEPS_MIN : n > STEPS_MAX ? STEPS_MAX : (int)n;
}

/* Newton's method on S(u, v) - org - t dir = 0, from the tessellation's
 * hit: its Jacobian's columns are S_u, S_v and -dir, solved by Cramer's
 * rule (triple products).  Converged when the residual |S - org - t dir|
 * is below tol; (u, v) may leave [0,1]^2 by slack (the seam to a
 * neighbouring patch, which the polynomial continues smoothly). */
int zo_patch_ray(const zo_vec b[16], zo_vec org, zo_vec dir, double slack, double tol, double *u, double *v,
                 double *t)
{
    for (int it = 0; it < ZO_NEWTON_STEPS; it++) {
        zo_vec pt, su, sv, nd = zo_scale(dir, -1);
        zo_patch_eval(b, *u, *v, &pt, &su, &sv);
        {
            zo_vec f = zo_sub(zo_add(pt, zo_scale(nd, *t)), org);
            double det = zo_dot(su, zo_cross(sv, nd)), du, dv, dt;
            if (det == 0 || !isfinite(det))
                return 0;
            du = -zo_dot(f, zo_cross(sv, nd)) / det;
            dv = -zo_dot(su, zo_cross(f, nd)) / det;
            dt = -zo_dot(su, zo_cross(sv, f)) / det;
            *u += du, *v += dv, *t += dt;
            if (!(*u >= -slack && *u <= 1 + slack && *v >= -slack && *v <= 1 + slack))
                return 0;
            if (sqrt(zo_dot(f, f)) < tol)
                return 1;
        }
    }
    return 0;
}
