/* scene_kit.h - scenes built in code, rendered into memory, and the core's
 * pinhole camera redone in double: what tests need to compare an image with
 * an answer computed independently (analytic geometry, shading in double).
 *
 * The camera, as the core defines it (src/view.c): forward f = look - eye,
 * right r = f x up, true up u = r x f (all unit); a point at eye-space
 * (x, y, w) = ((p - eye).r, (p - eye).u, (p - eye).f) lands at pixel
 * (W/2 + F x / w, H/2 - F y / w), F = (H/2) / tan(fov/2); pixel centres at
 * +0.5; Z is w. */
#ifndef SCENE_KIT_H
#define SCENE_KIT_H

#include "zalpha.h"

za_q16 kit_q(double x); /* nearest Q16.16 */
za_vec3 kit_v3(double x, double y, double z);

/* A scene of w x h pixels, no lights, no patches, ambient 0. */
void kit_begin(za_scene *s, int w, int h, const double eye[3], const double look[3], const double up[3],
               double fov_deg);
/* A camera at (xc, height, zc) looking straight down (-y) with the image's
 * x along `right` (a horizontal unit axis, +x or +z); the image spans
 * `half` units either side of its centre at y = 0, across its height. */
void kit_begin_down(za_scene *s, int w, int h, double xc, double zc, double height, double half,
                    const double right[3]);
za_light *kit_light(za_scene *s, const char *name, za_light_kind kind, double x, double y, double z);
/* A patch of 16 control points (row-major, rows along v), diffuse kd. */
za_patch *kit_patch(za_scene *s, za_basis basis, const double cp[16][3], const double kd[3]);
/* A flat patch: the bilinear map of four corners as a bicubic Bezier
 * (control points at thirds): a at (u, v) = (0, 0), b (1, 0), c (0, 1),
 * d (1, 1); its outline is the polygon a b d c. */
za_patch *kit_quad(za_scene *s, const double a[3], const double b[3], const double c[3], const double d[3],
                   const double kd[3]);
/* The horizontal rectangle [x0, x1] x [z0, z1] at height y, du x dv up. */
za_patch *kit_flat(za_scene *s, double x0, double x1, double z0, double z1, double y, const double kd[3]);

/* A resolved image, channels as the scanline sink gives them. */
typedef struct {
    int w, h, n_vis;
    za_q1_15 *a;
    za_q16 *z;
    za_q3_13 *rgb; /* 3 a pixel */
    za_q1_15 *vis[ZA_MAX_LIGHTS];
    za_stats stats;
} kit_image;

/* Render s with the given shadow mode (and default bias) into im (freed
 * first).  Returns ZA_OK, the core's status, or ZA_ERR_SINK when memory
 * ran out. */
za_status kit_render(const za_scene *s, za_shadow_mode mode, kit_image *im);
void kit_free(kit_image *im);
double kit_a(const kit_image *im, int x, int y);               /* coverage, 0..1 */
double kit_z(const kit_image *im, int x, int y);               /* scene units */
double kit_rgb(const kit_image *im, int x, int y, int k);      /* linear */
double kit_vis(const kit_image *im, int l, int x, int y);      /* 0..1 */

typedef struct {
    double o[3], f[3], r[3], u[3], focal;
    int w, h;
} kit_camera;

void kit_camera_of(const za_scene *s, kit_camera *c);
/* The ray through image point (px, py) (pixel (x, y)'s centre is
 * (x + 0.5, y + 0.5)), scaled to unit length along f: o + t d is at view
 * depth t. */
void kit_ray(const kit_camera *c, double px, double py, double d[3]);
/* Image position and view depth of a world point. */
void kit_project(const kit_camera *c, const double p[3], double *px, double *py, double *depth);
/* Where the ray through (px, py) meets the plane y = h: the depth t (0 when
 * it does not, ahead of the eye) and the point. */
double kit_hit_y(const kit_camera *c, double px, double py, double h, double p[3]);

/* The exact area of polygon (x[i], y[i]) (n <= 16 vertices, convex or
 * not, either orientation) inside the unit pixel [px, px+1] x [py, py+1]. */
double kit_pixel_overlap(const double *x, const double *y, int n, int px, int py);
double kit_polygon_area(const double *x, const double *y, int n); /* signed, shoelace */

#endif
