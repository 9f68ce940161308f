/* scene_kit.c - scenes built in code, rendered into memory, the camera in
 * double (see scene_kit.h). */
#include "scene_kit.h"
#include "za_pixel.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define KIT_PI 3.14159265358979323846

za_q16 kit_q(double x) { return (za_q16)floor(x * 65536.0 + 0.5); }

za_vec3 kit_v3(double x, double y, double z)
{
    za_vec3 v = {kit_q(x), kit_q(y), kit_q(z)};
    return v;
}

void kit_begin(za_scene *s, int w, int h, const double eye[3], const double look[3], const double up[3],
               double fov_deg)
{
    memset(s, 0, sizeof *s);
    s->width = w;
    s->height = h;
    s->has_camera = 1;
    s->eye = kit_v3(eye[0], eye[1], eye[2]);
    s->look = kit_v3(look[0], look[1], look[2]);
    s->up = kit_v3(up[0], up[1], up[2]);
    s->fov_deg = kit_q(fov_deg);
}

void kit_begin_down(za_scene *s, int w, int h, double xc, double zc, double height, double half,
                    const double right[3])
{
    const double eye[3] = {xc, height, zc}, look[3] = {xc, 0, zc};
    /* right = forward x up with forward -y: up = right x forward */
    const double up[3] = {right[2], 0, -right[0]};
    kit_begin(s, w, h, eye, look, up, 2 * atan(half / height) * 180 / KIT_PI);
}

za_light *kit_light(za_scene *s, const char *name, za_light_kind kind, double x, double y, double z)
{
    za_light *l = &s->lights[s->n_lights++];
    memset(l, 0, sizeof *l);
    snprintf(l->name, sizeof l->name, "%s", name);
    l->kind = kind;
    l->pos = kit_v3(x, y, z);
    l->color = kit_v3(1, 1, 1);
    l->intensity = kit_q(1);
    return l;
}

za_patch *kit_patch(za_scene *s, za_basis basis, const double cp[16][3], const double kd[3])
{
    za_patch *p = &s->patches[s->n_patches++];
    p->basis = basis;
    p->kd = kit_v3(kd[0], kd[1], kd[2]);
    for (int i = 0; i < 16; i++)
        p->cp[i] = kit_v3(cp[i][0], cp[i][1], cp[i][2]);
    return p;
}

za_patch *kit_quad(za_scene *s, const double a[3], const double b[3], const double c[3], const double d[3],
                   const double kd[3])
{
    double cp[16][3];
    for (int r = 0; r < 4; r++)
        for (int col = 0; col < 4; col++) {
            double u = col / 3.0, v = r / 3.0;
            for (int k = 0; k < 3; k++)
                cp[r * 4 + col][k] =
                    (1 - u) * (1 - v) * a[k] + u * (1 - v) * b[k] + (1 - u) * v * c[k] + u * v * d[k];
        }
    return kit_patch(s, ZA_BASIS_BEZIER, (const double(*)[3])cp, kd);
}

za_patch *kit_flat(za_scene *s, double x0, double x1, double z0, double z1, double y, const double kd[3])
{
    const double a[3] = {x0, y, z1}, b[3] = {x1, y, z1}, c[3] = {x0, y, z0}, d[3] = {x1, y, z0};
    return kit_quad(s, a, b, c, d, kd);
}

/* ------------------------------------------------------------ rendering */

static int sink(void *ctx, const za_scanline *l)
{
    kit_image *im = ctx;
    size_t o = (size_t)l->y * (size_t)im->w;
    int lo, hi;
    if (l->width != im->w || l->y < 0 || l->y >= im->h || l->n_vis != im->n_vis)
        return 1;
    za_scanline_span(l, &lo, &hi); /* every channel 0 outside, as the line promises */
    for (int x = 0; x < l->width; x++) {
        uint32_t set = (uint32_t)l->r[x] | l->g[x] | l->b[x] | l->a[x] | (uint32_t)l->z[x];
        for (int i = 0; i < l->n_vis; i++)
            set |= l->vis[i][x];
        if (set && (x < lo || x >= hi))
            return 1;
    }
    memcpy(im->a + o, l->a, (size_t)im->w * sizeof *im->a);
    memcpy(im->z + o, l->z, (size_t)im->w * sizeof *im->z);
    for (int i = 0; i < l->n_vis; i++)
        memcpy(im->vis[i] + o, l->vis[i], (size_t)im->w * sizeof *im->vis[i]);
    for (int x = 0; x < im->w; x++) {
        im->rgb[(o + (size_t)x) * 3 + 0] = l->r[x];
        im->rgb[(o + (size_t)x) * 3 + 1] = l->g[x];
        im->rgb[(o + (size_t)x) * 3 + 2] = l->b[x];
    }
    return 0;
}

void kit_free(kit_image *im)
{
    free(im->a);
    free(im->z);
    free(im->rgb);
    for (int i = 0; i < ZA_MAX_LIGHTS; i++)
        free(im->vis[i]);
    memset(im, 0, sizeof *im);
}

za_status kit_render(const za_scene *s, za_shadow_mode mode, kit_image *im)
{
    za_options o;
    za_status st;
    size_t n = (size_t)s->width * (size_t)s->height;
    int ok;
    kit_free(im);
    im->w = s->width;
    im->h = s->height;
    im->n_vis = s->n_lights;
    im->a = calloc(n, sizeof *im->a);
    im->z = calloc(n, sizeof *im->z);
    im->rgb = calloc(3 * n, sizeof *im->rgb);
    ok = im->a && im->z && im->rgb;
    for (int i = 0; i < s->n_lights; i++)
        ok &= (im->vis[i] = calloc(n, sizeof *im->vis[i])) != NULL;
    if (!ok)
        return ZA_ERR_SINK;
    za_options_default(&o);
    o.shadow = mode;
    st = za_render(s, &o, NULL, NULL, &im->stats);
    return st != ZA_OK ? st : za_resolve(sink, im);
}

static size_t at(const kit_image *im, int x, int y) { return (size_t)y * (size_t)im->w + (size_t)x; }
double kit_a(const kit_image *im, int x, int y) { return im->a[at(im, x, y)] / 32768.0; }
double kit_z(const kit_image *im, int x, int y) { return im->z[at(im, x, y)] / 65536.0; }
double kit_rgb(const kit_image *im, int x, int y, int k) { return im->rgb[at(im, x, y) * 3 + (size_t)k] / 8192.0; }
double kit_vis(const kit_image *im, int l, int x, int y) { return im->vis[l][at(im, x, y)] / 32768.0; }

/* ------------------------------------------------------------ the camera */

static void unit3(double a[3])
{
    double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (int k = 0; k < 3; k++)
        a[k] /= n;
}

static void cross3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

void kit_camera_of(const za_scene *s, kit_camera *c)
{
    const double up[3] = {s->up.x / 65536.0, s->up.y / 65536.0, s->up.z / 65536.0};
    c->o[0] = s->eye.x / 65536.0, c->o[1] = s->eye.y / 65536.0, c->o[2] = s->eye.z / 65536.0;
    c->f[0] = s->look.x / 65536.0 - c->o[0];
    c->f[1] = s->look.y / 65536.0 - c->o[1];
    c->f[2] = s->look.z / 65536.0 - c->o[2];
    unit3(c->f);
    cross3(c->f, up, c->r);
    unit3(c->r);
    cross3(c->r, c->f, c->u);
    unit3(c->u);
    c->w = s->width;
    c->h = s->height;
    c->focal = (s->height / 2.0) / tan(s->fov_deg / 65536.0 / 2 * KIT_PI / 180);
}

void kit_ray(const kit_camera *c, double px, double py, double d[3])
{
    for (int k = 0; k < 3; k++)
        d[k] = c->f[k] + c->r[k] * (px - c->w / 2.0) / c->focal + c->u[k] * (c->h / 2.0 - py) / c->focal;
}

void kit_project(const kit_camera *c, const double p[3], double *px, double *py, double *depth)
{
    double e[3] = {p[0] - c->o[0], p[1] - c->o[1], p[2] - c->o[2]};
    double x = e[0] * c->r[0] + e[1] * c->r[1] + e[2] * c->r[2];
    double y = e[0] * c->u[0] + e[1] * c->u[1] + e[2] * c->u[2];
    double w = e[0] * c->f[0] + e[1] * c->f[1] + e[2] * c->f[2];
    *px = c->w / 2.0 + c->focal * x / w;
    *py = c->h / 2.0 - c->focal * y / w;
    *depth = w;
}

double kit_hit_y(const kit_camera *c, double px, double py, double h, double p[3])
{
    double d[3], t;
    kit_ray(c, px, py, d);
    if (d[1] == 0)
        return 0;
    t = (h - c->o[1]) / d[1];
    if (t <= 0)
        return 0;
    for (int k = 0; k < 3; k++)
        p[k] = c->o[k] + t * d[k];
    return t;
}

/* ------------------------------------------------------------ areas */

double kit_polygon_area(const double *x, const double *y, int n)
{
    double a = 0;
    for (int i = 0; i < n; i++) {
        int j = i + 1 == n ? 0 : i + 1;
        a += x[i] * y[j] - x[j] * y[i];
    }
    return a / 2;
}

#define CLIP_MAX 64

/* Sutherland-Hodgman against the half-plane s * (coordinate axis) >= s * bound. */
static int clip(const double *x, const double *y, int n, int axis, double bound, double s, double *ox, double *oy)
{
    int m = 0;
    for (int i = 0; i < n; i++) {
        int j = i + 1 == n ? 0 : i + 1;
        double ci = s * ((axis ? y[i] : x[i]) - bound), cj = s * ((axis ? y[j] : x[j]) - bound);
        if (ci >= 0 && m < CLIP_MAX)
            ox[m] = x[i], oy[m++] = y[i];
        if ((ci >= 0) != (cj >= 0) && m < CLIP_MAX) {
            double t = ci / (ci - cj);
            ox[m] = x[i] + t * (x[j] - x[i]), oy[m++] = y[i] + t * (y[j] - y[i]);
        }
    }
    return m;
}

double kit_pixel_overlap(const double *x, const double *y, int n, int px, int py)
{
    double ax[CLIP_MAX], ay[CLIP_MAX], bx[CLIP_MAX], by[CLIP_MAX];
    n = clip(x, y, n, 0, px, 1, ax, ay);
    n = clip(ax, ay, n, 0, px + 1, -1, bx, by);
    n = clip(bx, by, n, 1, py, 1, ax, ay);
    n = clip(ax, ay, n, 1, py + 1, -1, bx, by);
    return fabs(kit_polygon_area(bx, by, n));
}
