/* oracle.h - zalpha-oracle: an independent ray-traced truth for zalpha's
 * images (host only, double precision, Embree 3 for the rays).
 *
 * Conventions are zalpha's, read from src/view.c and src/render.c:
 *  - camera: forward f = look - eye, right r = f x up, true up u = r x f
 *    (all normalised); focal = (H/2) / tan(fov/2) pixels; a point at eye
 *    space (x, y, w) lands at pixel (W/2 + focal x/w, H/2 - focal y/w),
 *    pixel centres at +0.5.  Z = w, the depth along the view axis.
 *  - patches: Bezier, or uniform B-spline converted to Bezier by the
 *    matrix (1 4 1 0; 0 4 2 0; 0 2 4 0; 0 1 4 1) / 6 on rows and columns;
 *    control points row-major, rows along v, columns along u; two-sided.
 *  - lights: point; sphere (the disc of its radius facing the point);
 *    rect (centre, full edges u and v); segment (two ends).  Shading uses
 *    the light's centre (a segment's midpoint):
 *      RGB = ambient kd + sum kd colour intensity max(0, N.L) vis,
 *    premultiplied by coverage, as README "Scene files" states.
 */
#ifndef ZO_ORACLE_H
#define ZO_ORACLE_H

#include <stdint.h>

#include "zalpha.h"

typedef struct {
    double x, y, z;
} zo_vec;

/* Sampling: eye rays per pixel (a square: sqrt x sqrt strata) and light
 * samples per pixel (a square), shared out over the pixel's eye rays. */
typedef struct {
    int spp;            /* default 16 */
    int light_samples;  /* default 256 */
    uint64_t seed;      /* default 1 */
    int threads;        /* default 2 */
} zo_options;

void zo_options_default(zo_options *o);

/* One render's planes, W x H each, row-major, top row first.  vis[l] and
 * ndl[l] are per light. */
typedef struct {
    int width, height, n_lights;
    float *r, *g, *b, *a, *z;
    float *vis[ZA_MAX_LIGHTS], *ndl[ZA_MAX_LIGHTS];
} zo_image;

/* Render the scene.  0 on success; -1 with a message on stderr. */
int zo_render(const za_scene *s, const zo_options *o, zo_image *img);
void zo_image_free(zo_image *img);

/* ---- pieces, exposed for the unit tests ---- */

/* A patch's Bezier control points in world coordinates, double. */
void zo_patch_bezier(const za_patch *p, zo_vec out[16]);
/* Point and partial derivatives of a Bezier patch at (u, v) in [0,1]^2. */
void zo_patch_eval(const zo_vec b[16], double u, double v, zo_vec *pt, zo_vec *du, zo_vec *dv);
/* Grid steps per direction so that the tessellation's chord error is below
 * 1/8 pixel on screen (see patch.c for the rule). */
int zo_patch_steps(const zo_vec b[16], double px_per_unit);
/* The ray org + t dir's crossing of the patch, refined from (u, v, t) by
 * Newton's method (patch.c): 1 when it converges to within tol (world
 * units) with (u, v) inside [-slack, 1 + slack]^2, else 0. */
#define ZO_NEWTON_STEPS 12
int zo_patch_ray(const zo_vec b[16], zo_vec org, zo_vec dir, double slack, double tol, double *u, double *v,
                 double *t);

typedef struct {
    zo_vec eye, right, up, fwd; /* unit axes */
    double focal, cx, cy;       /* pixels */
} zo_camera;

void zo_camera_set(const za_scene *s, zo_camera *c);
/* Direction through pixel position (px, py) with forward component 1, so
 * that a hit's distance along it is its depth w. */
zo_vec zo_camera_ray(const zo_camera *c, double px, double py);

/* The light's centre (shading), and sample k of the stratum (ka, kb) of an
 * n x n grid (n*n strata; a segment uses ka + n kb of n*n along its length)
 * with jitter (ja, jb) in [0,1)^2, seen from point p. */
zo_vec zo_light_centre(const za_light *l);
zo_vec zo_light_sample(const za_light *l, zo_vec p, int n, int ka, int kb, double ja, double jb);
int zo_light_is_point(const za_light *l);

#define ZO_PI 3.14159265358979323846

static inline zo_vec zo_v(double x, double y, double z)
{
    zo_vec v = {x, y, z};
    return v;
}
static inline zo_vec zo_add(zo_vec a, zo_vec b) { return zo_v(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline zo_vec zo_sub(zo_vec a, zo_vec b) { return zo_v(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline zo_vec zo_scale(zo_vec a, double s) { return zo_v(a.x * s, a.y * s, a.z * s); }
static inline double zo_dot(zo_vec a, zo_vec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline zo_vec zo_cross(zo_vec a, zo_vec b)
{
    return zo_v(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
zo_vec zo_norm(zo_vec a); /* a / |a|; the zero vector stays zero */
zo_vec zo_q16_vec(const za_vec3 *v);
double zo_q16(za_q16 v);

#endif
