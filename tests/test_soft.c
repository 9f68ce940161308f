/* test_soft.c - soft shadows from the two-z, two-alpha light buffers
 * (Fossum TR-86-23, sections 1.2 and 2.2-2.3), measured on scenes built in
 * code, from the resolved vis channel of each light.
 *
 * a. Accuracy against the brute-force reference (ZA_SHADOW_REFERENCE, 256
 *    hard shadows from points spread over the light), 160 x 120, on
 *      (i)   the floating sheet of scenes/floating.scn over a floor under a
 *            sphere light (radius 0.45, about 5 away);
 *      (ii)  two patches at heights 0.5 and 2.0 under a 1.5 x 1.5 panel;
 *      (iii) a wall nearly edge-on to a segment light: the tube (2.5 long,
 *            3.5 up) runs across the wall, whose plane passes 0.2 to 0.3
 *            from the tube's centre, so from the centre (the light buffers'
 *            eye) the wall is a sliver about ten texels wide, while from the
 *            tube's ends it hides up to half of the tube from the floor on
 *            either side: a wide penumbra, and no umbra at all.
 *    Pixels counted: coverage A == 1 and "facing the light", which is
 *    defined here as: the pixel sees the floor (its depth is within 1% of
 *    the depth of the floor plane y = 0 along the pixel's ray; the floor
 *    faces every light of these scenes, which are all above it), or its
 *    reference vis is > 0 (the blockers' faces: the renderer gives vis 0
 *    exactly where a surface faces away from the light; none of the
 *    blockers is shadowed in these scenes, so an umbra is never left out
 *    there).  Penumbra pixels: of those, the reference vis strictly between
 *    0.02 and 0.98.
 *    Asserted for SOFT: RMS error <= 0.05 over the penumbra, <= 0.02 over
 *    all counted pixels.  FOSSUM's figures are printed, not asserted.
 * b. Penumbra width grows with the blocker's height: a flat square blocker
 *    at h = 0.75 and 2.0 under a light of size L = 1.5 (a 1.5 x 1.5 panel,
 *    and a sphere of radius 0.75) at H = 5, its edge straight, 1.0 from
 *    the light's centre (past the light's half-size, so the whole penumbra
 *    falls beyond the blocker's foot and a camera straight above it sees
 *    it).  The 10%-90% width along image rows across the edge, mapped to
 *    floor units through the camera, against w = L h / (H - h): the ratio
 *    w(2.0) / w(0.75) within 20% of the predicted 3.78, and each width
 *    within 3% (panel) or 8% (sphere) of the prediction itself.
 * c. A sphere light of radius 0 with SOFT gives byte for byte the image
 *    (every channel) of a point light at its centre (which HARD gives too);
 *    one of radius 0.002 takes the soft path and gives the point light's
 *    shadow but along its one-pixel edge.
 * d. Pixels just inside the hard shadow's edge (HARD vis 0 there, a lit
 *    pixel within 3 pixels): hidden from the light's centre, they see part
 *    of the light, and SOFT gives 0 < vis < 1.
 * e. Both layers matter: see test_lower_layer.
 *
 * ZA_SOFT_SCENES=DIR writes each accuracy scene as DIR/soft_NAME.scn (the
 * scene writer's exact text), for zalpha-oracle: tests/oracle_scenes/soft_*.scn
 * are those files, measured by make oracle-check (docs/truth.md).
 * ZA_SOFT_ONLY=PATTERN runs only the tests whose names match (and
 * ZA_TEST_SKIP, tests/select.h, leaves some out); ZA_SOFT_TIME=1
 * prints each render's time.
 * ZA_SOFT_DUMP=DIR writes DIR/soft_NAME_{ref,soft,fossum}.ppm (vis in grey)
 * and DIR/soft_NAME_err.ppm (SOFT - reference: red where SOFT is brighter,
 * blue where darker, full at an error of 0.25; counted penumbra pixels
 * tinted green).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include "scene_kit.h"
#include "select.h"
#include "zalpha.h"

#define Q(x) ((za_q16)floor((x) * 65536.0 + 0.5))
#define PI 3.14159265358979323846
#define ONE 32768.0 /* Q1.15 */
#define REF_SAMPLES 256
static int ref_samples = REF_SAMPLES; /* what render() asks of the reference */

#define PEN_LO 0.02
#define PEN_HI 0.98
#define RMS_PEN_MAX 0.05
#define RMS_ALL_MAX 0.02

/* ------------------------------------------------------------ scenes */

static za_scene sc;

static za_vec3 v3(double x, double y, double z)
{
    za_vec3 v = {Q(x), Q(y), Q(z)};
    return v;
}

static void scene_begin(int w, int h, const double eye[3], const double look[3], const double up[3], double fov)
{
    memset(&sc, 0, sizeof sc);
    sc.width = w;
    sc.height = h;
    sc.has_camera = 1;
    sc.eye = v3(eye[0], eye[1], eye[2]);
    sc.look = v3(look[0], look[1], look[2]);
    sc.up = v3(up[0], up[1], up[2]);
    sc.fov_deg = Q(fov);
    sc.ambient = v3(0.05, 0.05, 0.05);
}

static za_light *add_light(const char *name, za_light_kind kind, double x, double y, double z)
{
    return kit_light(&sc, name, kind, x, y, z);
}

static void add_sphere(double x, double y, double z, double r)
{
    add_light("key", ZA_LIGHT_SPHERE, x, y, z)->radius = Q(r);
}

/* A patch from 16 control points (row-major, r along v, c along u). */
static void add_patch(double (*cp)[3], double kr, double kg, double kb)
{
    const double kd[3] = {kr, kg, kb};
    kit_patch(&sc, ZA_BASIS_BEZIER, (const double(*)[3])cp, kd);
}

/* A flat patch of four corners (see kit_quad), kd 0.8. */
static void add_quad(const double a[3], const double b[3], const double c[3], const double d[3])
{
    const double kd[3] = {0.8, 0.8, 0.8};
    kit_quad(&sc, a, b, c, d, kd);
}

/* A horizontal rectangle x in [x0, x1], z in [z0, z1] at height y, du x dv
 * pointing up. */
static void add_flat(double x0, double x1, double z0, double z1, double y)
{
    const double a[3] = {x0, y, z1}, b[3] = {x1, y, z1}, c[3] = {x0, y, z0}, d[3] = {x1, y, z0};
    add_quad(a, b, c, d);
}

/* The straight-down camera of tests b, d and e: at (xc, hc, 0) looking at
 * (xc, 0, 0) with up -z, so image x runs along world +x and image y along
 * +z; fov chosen so that the image spans `half` units either side of xc. */
static void scene_down(int w, int h, double xc, double hc, double half)
{
    const double eye[3] = {xc, hc, 0}, look[3] = {xc, 0, 0}, up[3] = {0, 0, -1};
    double focal = (w / 2.0) * hc / half; /* pixels per unit of x / w */
    scene_begin(w, h, eye, look, up, 2 * atan((h / 2.0) / focal) * 180 / PI);
}

/* the floating sheet of scenes/floating.scn, about y = 1.1 */
static double sheet[16][3] = {
    {-1.2, 1.35, 1}, {-0.4, 1, 1.08},     {0.4, 1.45, 1.08},   {1.2, 1.15, 1},
    {-1.2, 0.95, 0.35}, {-0.4, 1.55, 0.43}, {0.4, 1.1, 0.43},  {1.2, 0.8, 0.35},
    {-1.2, 1.4, -0.35}, {-0.4, 0.9, -0.43}, {0.4, 1.6, -0.43}, {1.2, 1.2, -0.35},
    {-1.2, 1.1, -1},  {-0.4, 1.45, -1.08},  {0.4, 0.85, -1.08}, {1.2, 1.5, -1},
};

/* (i) and test c: the sheet over the floor [-4, 4]^2, seen from the front
 * and above as in scenes/soft_sphere.scn. */
static void build_sphere_scene(double radius, int point)
{
    const double eye[3] = {-0.2, 5.2, 6.6}, look[3] = {-1.0, 0.2, 0.2}, up[3] = {0, 1, 0};
    scene_begin(160, 120, eye, look, up, 44);
    if (point)
        add_light("key", ZA_LIGHT_POINT, 3.2, 4.6, -1.2);
    else
        add_sphere(3.2, 4.6, -1.2, radius);
    add_flat(-4, 4, -4, 4, 0);
    add_patch(sheet, 0.85, 0.45, 0.25);
}

/* A gently curved 1.2 x 1.2 patch centred at (x, y, 0): a dome of `crown`
 * above its rim. */
static void add_dome(double x, double y, double crown)
{
    double cp[16][3];
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            int inner = (r == 1 || r == 2) + (c == 1 || c == 2);
            cp[r * 4 + c][0] = x - 0.6 + 0.4 * c;
            cp[r * 4 + c][1] = y + crown * inner * 0.5 * 4.0 / 3.0;
            cp[r * 4 + c][2] = 0.6 - 0.4 * r;
        }
    add_patch(cp, 0.4, 0.6, 0.8);
}

/* (ii): the panel 1.5 x 1.5 facing down at (0, 5, -0.8), patches at 0.5
 * (x in [-2.4, -1.2]) and 2.0 (x in [0.4, 1.6]), as in scenes/soft_panel.scn. */
static void build_panel_scene(void)
{
    const double eye[3] = {-0.3, 8, 5.5}, look[3] = {-0.3, 0, 0.6}, up[3] = {0, 1, 0};
    za_light *l;
    scene_begin(160, 120, eye, look, up, 44);
    l = add_light("panel", ZA_LIGHT_RECT, 0, 5, -0.8);
    l->edge_u = v3(1.5, 0, 0);
    l->edge_v = v3(0, 0, 1.5);
    add_flat(-4, 4, -4, 4, 0);
    add_dome(-1.8, 0.47, 0.08);
    add_dome(1.0, 1.97, 0.06);
}

/* (iii): the tube from (-1.25, 3.5, 0) to (1.25, 3.5, 0); the wall a
 * vertical patch 1.8 high over z in [-2, 2], bowed from x = 0.2 at its
 * ends to 0.3 in the middle, so its plane passes within 0.3 of the tube's
 * centre (seen from there, 3 to 6 degrees off edge-on). */
static void build_tube_scene(void)
{
    const double eye[3] = {0.4, 7.5, 4.5}, look[3] = {0.2, 0, -0.2}, up[3] = {0, 1, 0};
    double cp[16][3];
    za_light *l;
    scene_begin(160, 120, eye, look, up, 48);
    l = add_light("tube", ZA_LIGHT_SEGMENT, -1.25, 3.5, 0);
    l->end = v3(1.25, 3.5, 0);
    add_flat(-4, 4, -4, 4, 0);
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            cp[r * 4 + c][0] = 0.2 + ((c == 1 || c == 2) ? 0.1 * 4.0 / 3.0 : 0);
            cp[r * 4 + c][1] = 1.8 * r / 3.0;
            cp[r * 4 + c][2] = -2 + 4.0 * c / 3.0;
        }
    add_patch(cp, 0.8, 0.75, 0.6);
}

/* ------------------------------------------------------------ rendering */

typedef struct {
    int w, h;
    za_q1_15 *a, *vis;
    za_q16 *z;
    za_q3_13 *rgb;
    int n_vis;
} image;

static void image_free(image *im)
{
    free(im->a);
    free(im->vis);
    free(im->z);
    free(im->rgb);
    memset(im, 0, sizeof *im);
}

static int sink(void *ctx, const za_scanline *l)
{
    image *im = ctx;
    size_t o = (size_t)l->y * (size_t)im->w;
    if (l->width != im->w || l->y < 0 || l->y >= im->h)
        return 1;
    im->n_vis = l->n_vis;
    memcpy(im->a + o, l->a, (size_t)im->w * sizeof *im->a);
    memcpy(im->z + o, l->z, (size_t)im->w * sizeof *im->z);
    if (l->n_vis > 0)
        memcpy(im->vis + o, l->vis[0], (size_t)im->w * sizeof *im->vis);
    for (int x = 0; x < im->w; x++) {
        im->rgb[(o + (size_t)x) * 3 + 0] = l->r[x];
        im->rgb[(o + (size_t)x) * 3 + 1] = l->g[x];
        im->rgb[(o + (size_t)x) * 3 + 2] = l->b[x];
    }
    return 0;
}

static za_stats last_stats; /* of the last render() */

/* Render sc with the given shadow mode; vis is light 0's. */
static void render(za_shadow_mode mode, image *im)
{
    za_options o;
    size_t n = (size_t)sc.width * (size_t)sc.height;
    clock_t t0;
    za_options_default(&o);
    o.shadow = mode;
    o.reference_samples = ref_samples;
    image_free(im);
    im->w = sc.width;
    im->h = sc.height;
    im->a = calloc(n, sizeof *im->a);
    im->vis = calloc(n, sizeof *im->vis);
    im->z = calloc(n, sizeof *im->z);
    im->rgb = calloc(3 * n, sizeof *im->rgb);
    assert_non_null(im->a);
    assert_non_null(im->vis);
    assert_non_null(im->z);
    assert_non_null(im->rgb);
    t0 = clock();
    assert_int_equal(za_render(&sc, &o, NULL, NULL, &last_stats), ZA_OK);
    assert_int_equal(za_resolve(sink, im), ZA_OK);
    if (getenv("ZA_SOFT_TIME"))
        printf("  render %dx%d mode %d: %.2f s\n", sc.width, sc.height, (int)mode,
               (double)(clock() - t0) / CLOCKS_PER_SEC);
}

static double visf(const image *im, int x, int y) { return im->vis[(size_t)y * (size_t)im->w + (size_t)x] / ONE; }

/* The depth along the view axis at which the ray through pixel (x, y)'s
 * centre meets the floor plane y = 0 (0 when it does not), in double, with
 * the core's camera: right = forward x up, true up = right x forward,
 * pixel x = W/2 + f x/w, pixel y = H/2 - f y/w, f = (H/2) / tan(fov/2). */
static double floor_depth(int x, int y)
{
    double e[3] = {sc.eye.x / 65536.0, sc.eye.y / 65536.0, sc.eye.z / 65536.0};
    double f[3] = {sc.look.x / 65536.0 - e[0], sc.look.y / 65536.0 - e[1], sc.look.z / 65536.0 - e[2]};
    double up[3] = {sc.up.x / 65536.0, sc.up.y / 65536.0, sc.up.z / 65536.0}, r[3], u[3], d[3], n;
    double focal = (sc.height / 2.0) / tan(sc.fov_deg / 65536.0 / 2 * PI / 180);
    n = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int k = 0; k < 3; k++)
        f[k] /= n;
    r[0] = f[1] * up[2] - f[2] * up[1];
    r[1] = f[2] * up[0] - f[0] * up[2];
    r[2] = f[0] * up[1] - f[1] * up[0];
    n = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    for (int k = 0; k < 3; k++)
        r[k] /= n;
    u[0] = r[1] * f[2] - r[2] * f[1];
    u[1] = r[2] * f[0] - r[0] * f[2];
    u[2] = r[0] * f[1] - r[1] * f[0];
    for (int k = 0; k < 3; k++)
        d[k] = f[k] + r[k] * (x + 0.5 - sc.width / 2.0) / focal + u[k] * (sc.height / 2.0 - (y + 0.5)) / focal;
    if (d[1] >= 0)
        return 0;
    return -e[1] / d[1]; /* d has unit component along f: t is the view depth */
}

static int is_floor(const image *im, int x, int y)
{
    double t = floor_depth(x, y), z = im->z[(size_t)y * (size_t)im->w + (size_t)x] / 65536.0;
    return t > 0 && fabs(z - t) < 0.01 * t;
}

/* The straight-down camera's floor x at a (fractional) pixel column
 * (px + 0.5 is the position in pixels from the image's left edge). */
static double col_to_x(double px)
{
    double hc = sc.eye.y / 65536.0, focal = (sc.height / 2.0) / tan(sc.fov_deg / 65536.0 / 2 * PI / 180);
    return sc.eye.x / 65536.0 + (px + 0.5 - sc.width / 2.0) * hc / focal;
}

/* ------------------------------------------------------------ pictures */

static void dump_vis(const char *name, const char *what, const image *im)
{
    const char *dir = getenv("ZA_SOFT_DUMP");
    char path[512];
    FILE *f;
    if (!dir)
        return;
    snprintf(path, sizeof path, "%s/soft_%s_%s.ppm", dir, name, what);
    if ((f = fopen(path, "wb")) == NULL)
        return;
    fprintf(f, "P6 %d %d 255\n", im->w, im->h);
    for (int i = 0; i < im->w * im->h; i++) {
        int g = (im->vis[i] * 255 + 16384) / 32768;
        fputc(g, f), fputc(g, f), fputc(g, f);
    }
    fclose(f);
}

static int write_text(void *ctx, const char *text, size_t len) { return fwrite(text, 1, len, ctx) != len; }

static void dump_scene(const char *name)
{
    const char *dir = getenv("ZA_SOFT_SCENES");
    char path[512];
    FILE *f;
    if (!dir)
        return;
    snprintf(path, sizeof path, "%s/soft_%s.scn", dir, name);
    assert_non_null(f = fopen(path, "wb"));
    assert_int_equal(za_scene_write(&sc, write_text, f), ZA_OK);
    assert_int_equal(fclose(f), 0);
}

static void dump_err(const char *name, const image *ref, const image *s, const unsigned char *pen)
{
    const char *dir = getenv("ZA_SOFT_DUMP");
    char path[512];
    FILE *f;
    if (!dir)
        return;
    snprintf(path, sizeof path, "%s/soft_%s_err.ppm", dir, name);
    if ((f = fopen(path, "wb")) == NULL)
        return;
    fprintf(f, "P6 %d %d 255\n", ref->w, ref->h);
    for (int i = 0; i < ref->w * ref->h; i++) {
        double e = (s->vis[i] - ref->vis[i]) / ONE * 4;
        int m = (int)(fmin(fabs(e), 1) * 255 + 0.5), base = (ref->vis[i] * 96 + 16384) / 32768;
        int c[3] = {base, base, base};
        if (pen && pen[i] == 2)
            c[1] += 40;
        if (e > 0)
            c[0] = base + m > 255 ? 255 : base + m;
        else
            c[2] = base + m > 255 ? 255 : base + m;
        fputc(c[0], f), fputc(c[1] > 255 ? 255 : c[1], f), fputc(c[2], f);
    }
    fclose(f);
}

/* ------------------------------------------------------------ a. accuracy */

typedef struct {
    int n_all, n_pen;
    double rms_all, rms_pen, max_all, max_pen;
    int max_x, max_y; /* the largest error's pixel */
    double max_ref, max_got;
} errors;

/* counted[i]: 1 facing, 2 facing and penumbra (from the reference) */
static void classify(const image *ref, unsigned char *counted)
{
    for (int y = 0; y < ref->h; y++)
        for (int x = 0; x < ref->w; x++) {
            size_t i = (size_t)y * (size_t)ref->w + (size_t)x;
            double v = ref->vis[i] / ONE;
            counted[i] = 0;
            if (ref->a[i] != ZA_Q1_15_ONE || !(is_floor(ref, x, y) || ref->vis[i] > 0))
                continue;
            counted[i] = (unsigned char)(v > PEN_LO && v < PEN_HI ? 2 : 1);
        }
}

static errors compare(const image *ref, const image *s, const unsigned char *counted)
{
    errors e;
    double s_all = 0, s_pen = 0;
    memset(&e, 0, sizeof e);
    for (int y = 0; y < ref->h; y++)
        for (int x = 0; x < ref->w; x++) {
            size_t i = (size_t)y * (size_t)ref->w + (size_t)x;
            double d;
            if (!counted[i])
                continue;
            assert_int_equal(s->a[i], ref->a[i]); /* the eye pass does not depend on the shadow mode */
            d = (s->vis[i] - ref->vis[i]) / ONE;
            e.n_all++;
            s_all += d * d;
            if (fabs(d) > e.max_all) {
                e.max_all = fabs(d);
                e.max_x = x, e.max_y = y, e.max_ref = ref->vis[i] / ONE, e.max_got = s->vis[i] / ONE;
            }
            if (counted[i] == 2) {
                e.n_pen++;
                s_pen += d * d;
                e.max_pen = fmax(e.max_pen, fabs(d));
            }
        }
    e.rms_all = e.n_all ? sqrt(s_all / e.n_all) : 0;
    e.rms_pen = e.n_pen ? sqrt(s_pen / e.n_pen) : 0;
    return e;
}

static void print_errors(const char *scene, const char *mode, const errors *e)
{
    printf("soft %-6s %-6s: penumbra %5d px RMS %.4f max %.4f | all facing %5d px RMS %.4f max %.4f "
           "(at %d,%d: ref %.4f got %.4f)\n",
           scene, mode, e->n_pen, e->rms_pen, e->max_pen, e->n_all, e->rms_all, e->max_all, e->max_x, e->max_y,
           e->max_ref, e->max_got);
}

static void accuracy(const char *name, void (*build)(void))
{
    image ref = {0}, s = {0}, fo = {0};
    unsigned char *counted;
    errors es, ef;
    build();
    dump_scene(name);
    render(ZA_SHADOW_REFERENCE, &ref);
    render(ZA_SHADOW_SOFT, &s);
    render(ZA_SHADOW_FOSSUM, &fo);
    counted = calloc((size_t)ref.w * (size_t)ref.h, 1);
    assert_non_null(counted);
    classify(&ref, counted);
    es = compare(&ref, &s, counted);
    ef = compare(&ref, &fo, counted);
    print_errors(name, "SOFT", &es);
    print_errors(name, "FOSSUM", &ef);
    dump_vis(name, "ref", &ref);
    dump_vis(name, "soft", &s);
    dump_vis(name, "fossum", &fo);
    dump_err(name, &ref, &s, counted);
    free(counted);
    image_free(&ref);
    image_free(&s);
    image_free(&fo);
    /* the scene shows a penumbra worth measuring */
    assert_true(es.n_pen >= 300);
    assert_true(es.n_all >= 5000);
    assert_true(es.rms_pen <= RMS_PEN_MAX);
    assert_true(es.rms_all <= RMS_ALL_MAX);
}

static void build_sphere_default(void) { build_sphere_scene(0.45, 0); }

static void test_accuracy_sphere(void **state)
{
    (void)state;
    accuracy("sphere", build_sphere_default);
}

static void test_accuracy_panel(void **state)
{
    (void)state;
    accuracy("panel", build_panel_scene);
}

static void test_accuracy_tube(void **state)
{
    (void)state;
    accuracy("tube", build_tube_scene);
}

/* ------------------------------------------------------------ b. width */

#define B_H 5.0     /* light height */
#define B_L 1.5     /* light size across the edge: the panel's edge, the sphere's diameter */
#define B_EDGE 1.0  /* the blocker's edge, x = 1.0; the blocker spans x in [-2, 1], z in [-1.5, 1.5] */
#define B_W 320
#define B_HT 24
#define B_XC 1.65   /* camera above x = 1.65, y = 7, seeing x in [0.65, 2.65] */
#define B_CAM 7.0
#define B_HALF 1.0
#define B_ROWS 8    /* rows measured either side of the middle (z within +-0.05; 16 of 24) */

static void build_width_scene(int sphere, double h)
{
    scene_down(B_W, B_HT, B_XC, B_CAM, B_HALF);
    if (sphere)
        add_sphere(0, B_H, 0, B_L / 2);
    else {
        za_light *l = add_light("panel", ZA_LIGHT_RECT, 0, B_H, 0);
        l->edge_u = v3(B_L, 0, 0);
        l->edge_v = v3(0, 0, B_L);
    }
    add_flat(-3, 4, -3, 3, 0);
    add_flat(-2, B_EDGE, -1.5, 1.5, h);
}

/* Along one row, from column x0 on, the floor x where vis first reaches
 * `level` (columns ascending: x grows away from the blocker), linearly
 * interpolated between pixel centres; -1 when it never does. */
static double crossing(const image *im, int y, int x0, double level)
{
    for (int x = x0 + 1; x < im->w; x++) {
        double v0 = visf(im, x - 1, y), v1 = visf(im, x, y);
        if (v0 < level && v1 >= level)
            return col_to_x(x - 1 + (level - v0) / (v1 - v0));
    }
    return -1;
}

typedef struct {
    double w1090, x50; /* mean 10%-90% width and 50% point, floor units */
} width;

/* Over the rows near the middle: from the first column past which the
 * camera sees only the floor (the blocker's top is seen at the left), vis
 * must start in the umbra and rise through 0.1, 0.5 and 0.9 once. */
static width measure_width(const image *im)
{
    width wd = {0, 0};
    int n = 0;
    for (int y = im->h / 2 - B_ROWS; y < im->h / 2 + B_ROWS; y++) {
        int x0 = im->w - 1;
        double a, b, c;
        while (x0 > 0 && is_floor(im, x0 - 1, y))
            x0--;
        a = crossing(im, y, x0, 0.1), b = crossing(im, y, x0, 0.9), c = crossing(im, y, x0, 0.5);
        if (!(x0 < im->w / 4 && visf(im, x0, y) < 0.1 && a > 0 && b > a && c > a && c < b))
            fail_msg("row %d: floor from column %d (x %.4f, vis %.4f), crossings 0.1 %.4f, 0.5 %.4f, 0.9 %.4f", y,
                     x0, col_to_x(x0), visf(im, x0, y), a, c, b);
        wd.w1090 += b - a;
        wd.x50 += c;
        n++;
    }
    wd.w1090 /= n;
    wd.x50 /= n;
    return wd;
}

static double predicted(double h) { return B_L * h / (B_H - h); }

static void width_ratio(int sphere)
{
    static const double hs[2] = {0.75, 2.0};
    const char *name = sphere ? "sphere" : "panel";
    /* the 10%-90% part of a full penumbra w: linear across a square seen
     * edge-on (0.8 w); a disc's area cut by a chord, 10% at 0.687 of the
     * radius from the centre (0.687 w) */
    const double part = sphere ? 0.6870 : 0.8;
    width wd[2];
    image im = {0};
    for (int i = 0; i < 2; i++) {
        double edge50 = B_EDGE * B_H / (B_H - hs[i]); /* the edge's shadow from the centre */
        build_width_scene(sphere, hs[i]);
        render(ZA_SHADOW_SOFT, &im);
        wd[i] = measure_width(&im);
        printf("width %-6s h %.2f: 10-90%% %.4f units (predicted %.4f = %.3f x L h / (H - h) = %.4f), "
               "50%% at x %.4f (edge's shadow from the centre %.4f)\n",
               name, hs[i], wd[i].w1090, part * predicted(hs[i]), part, predicted(hs[i]), wd[i].x50, edge50);
        assert_true(fabs(wd[i].x50 - edge50) < 0.25 * predicted(hs[i]));
        /* and the width itself (measured: panel within 0.1%, sphere 3.3%
         * and 6.8% wider than the flat disc's chord model) */
        assert_true(fabs(wd[i].w1090 / (part * predicted(hs[i])) - 1) <= (sphere ? 0.08 : 0.03));
    }
    image_free(&im);
    {
        double got = wd[1].w1090 / wd[0].w1090, want = predicted(hs[1]) / predicted(hs[0]);
        printf("width %-6s ratio w(2.0) / w(0.75): %.3f, predicted %.3f (%+.1f%%)\n", name, got, want,
               100 * (got / want - 1));
        assert_true(fabs(got / want - 1) <= 0.20);
    }
}

static void test_width_panel(void **state)
{
    (void)state;
    width_ratio(0);
}

static void test_width_sphere(void **state)
{
    (void)state;
    width_ratio(1);
}

/* ------------------------------------------------------------ c. zero size */

static void test_zero_size(void **state)
{
    image s = {0}, p = {0}, hp = {0};
    size_t n;
    (void)state;
    build_sphere_scene(0, 0);
    render(ZA_SHADOW_SOFT, &s);
    build_sphere_scene(0, 1);
    render(ZA_SHADOW_SOFT, &p);
    render(ZA_SHADOW_HARD, &hp);
    n = (size_t)s.w * (size_t)s.h;
    assert_memory_equal(s.a, p.a, n * sizeof *s.a);
    assert_memory_equal(s.z, p.z, n * sizeof *s.z);
    assert_memory_equal(s.rgb, p.rgb, 3 * n * sizeof *s.rgb);
    assert_memory_equal(s.vis, p.vis, n * sizeof *s.vis);
    assert_memory_equal(hp.vis, p.vis, n * sizeof *s.vis);
    assert_memory_equal(hp.rgb, p.rgb, 3 * n * sizeof *s.rgb);
    {
        /* and the shadow is there: a hard one */
        size_t dark = 0, part = 0;
        for (size_t i = 0; i < n; i++)
            dark += s.a[i] == ZA_Q1_15_ONE && s.vis[i] == 0, part += s.vis[i] > 0 && s.vis[i] < ZA_Q1_15_ONE;
        printf("zero size: %zu shadowed pixels, %zu partly lit (the hard edge's filter), identical to the point light\n",
               dark, part);
        assert_true(dark > 500);
    }
    {
        /* The soft path itself on a light too small to show: a sphere of
         * radius 0.002 casts a penumbra 2 r h / (H - h) ~ 0.001 wide on
         * the floor, a tenth of a pixel, so SOFT must give the point
         * light's hard shadow from the same light buffer (the depth test
         * of --shadow fossum's point light, not the alias-free one) but at
         * its edge (where the hard test filters over the texels and SOFT
         * sees the light's disc), and nowhere light where it is dark or
         * dark where it is lit. */
        size_t off = 0, flipped = 0, edge = 0;
        double sum = 0;
        render(ZA_SHADOW_FOSSUM, &p);
        build_sphere_scene(0.002, 0);
        render(ZA_SHADOW_SOFT, &s);
        /* the soft path was taken: at least every pixel of x and y
         * multiples of 4 (soft_pixels.h), most of the image showing the
         * floor */
        assert_true(last_stats.soft_receivers > n / 32);
        for (size_t i = 0; i < n; i++) {
            double d = fabs((double)s.vis[i] - p.vis[i]) / ONE;
            sum += d;
            off += d > 0.02;
            edge += p.vis[i] > 0 && p.vis[i] < ZA_Q1_15_ONE;
            flipped += (p.vis[i] == 0 && s.vis[i] > ZA_Q1_15_ONE / 2) ||
                       (p.vis[i] == ZA_Q1_15_ONE && s.vis[i] < ZA_Q1_15_ONE / 2);
        }
        printf("zero size: a sphere of radius 0.002 with SOFT (%u receivers) against the point light: mean |dvis| "
               "%.5f, %zu pixels off by > 0.02 (the point light's filtered edge: %zu), %zu lit <-> dark\n",
               last_stats.soft_receivers, sum / n, off, edge, flipped);
        assert_true(off <= edge);
        assert_true(flipped <= edge / 20);
        assert_true(sum / n <= 0.005);
    }
    image_free(&s);
    image_free(&p);
    image_free(&hp);
}

/* ------------------------------------------------------------ d. inside */

static void test_inside_hard_edge(void **state)
{
    image hard = {0}, soft = {0};
    (void)state;
    for (int sphere = 0; sphere < 2; sphere++) {
        int n = 0, bad = 0;
        double lo = 1, hi = 0;
        build_width_scene(sphere, 2.0);
        render(ZA_SHADOW_HARD, &hard);
        render(ZA_SHADOW_SOFT, &soft);
        for (int y = hard.h / 2 - B_ROWS; y < hard.h / 2 + B_ROWS; y++)
            for (int x = 0; x < hard.w; x++) {
                int near_lit = 0;
                double v;
                if (hard.vis[(size_t)y * (size_t)hard.w + (size_t)x] != 0 || !is_floor(&hard, x, y))
                    continue;
                for (int k = 1; k <= 3; k++)
                    near_lit |= x + k < hard.w && hard.vis[(size_t)y * (size_t)hard.w + (size_t)(x + k)] > 0;
                if (!near_lit)
                    continue;
                v = visf(&soft, x, y);
                n++;
                bad += !(v > 0 && v < 1);
                lo = fmin(lo, v), hi = fmax(hi, v);
                if (!(v > 0 && v < 1))
                    printf("inside %s: pixel (%d, %d) floor x %.4f: HARD 0, SOFT %.5f\n",
                           sphere ? "sphere" : "panel", x, y, col_to_x(x), v);
            }
        printf("inside %-6s: %d floor pixels just inside the hard shadow (HARD vis 0, lit within 3 px): "
               "SOFT vis in [%.4f, %.4f]\n",
               sphere ? "sphere" : "panel", n, lo, hi);
        assert_true(n >= 2 * B_ROWS);
        assert_int_equal(bad, 0);
    }
    image_free(&hard);
    image_free(&soft);
}

/* ------------------------------------------------------------ e. layers */

/* Two strips stacked under a sphere light of radius R = 0.5 at (0, 5, 0):
 * the upper U at hU = 3, x in [-0.5, 0.5]; the lower B at hB = 1,
 * x in [-0.97, 0.97]; both z in [-3, 3].  From the light's centre U's edge
 * x = 0.5 covers the lower height out to 0.5 (5 - 1) / (5 - 3) = 1.0, so
 * U hides B entirely: B is only in the lower layer of the light's buffers.
 * Yet from the sphere's off-centre points B's edge blocks more than U's for
 * floor points short of x* = (0.97 hU - 0.5 hB) / (hU - hB) = 1.205, where
 * both edges line up with the same point of the light: there B decides the
 * answer.  At B's umbra edge, x = (0.97 H - R hB) / (H - hB) = 1.09, the
 * truth is 0 and U alone would let about a third of the light through;
 * nearer in, B's umbra runs on under U's penumbra.  The region measured:
 * floor pixels where B hides at least 5% of the light more than U alone
 * would (the sphere taken as its disc in the plane y = H).  A method that took its blockers from the upper layer
 * only would see nothing but U in the texels around such a floor point
 * (B's texels there all lie under U), and give that third: the lower layer
 * ("either z buffer", section 2.2) is needed exactly here.  The test
 * measures SOFT against the reference there, and shows the size of the
 * lower layer's part with the reference of the scene without B (what an
 * upper-layer-only method converges to), which must be brighter than the
 * truth by more than 0.1 on average over the region (64 samples are
 * enough for that one).  (A test hook that
 * switched the lower layer off would show it in SOFT itself; the core has
 * none.) */
#define E_R 0.5
#define E_HU 3.0
#define E_HB 1.0
#define E_AU 0.5
#define E_BB 0.97

/* the fraction of a disc of radius R centred at 0 with x > c */
static double disc_beyond(double c)
{
    double t = c / E_R;
    if (t <= -1)
        return 1;
    if (t >= 1)
        return 0;
    return (acos(t) - t * sqrt(1 - t * t)) / PI;
}

/* the light's x below which an edge (e, h) hides it from floor point X, in
 * the light's plane y = H (the sphere taken as its disc there) */
static double cut(double X, double e, double h) { return X + (e - X) * B_H / h; }

static void build_layer_scene(int with_b)
{
    /* the camera sees x in [0.15, 2.15], z within +-0.08; every patch
     * stays small (the light buffers are fitted to what the eye sees, and
     * the reference subdivides each patch for each of its 256 passes), but
     * reaches well past what the measured floor points see of the light
     * (within 0.3 of z = 0 at the blockers' heights) */
    scene_down(B_W, B_HT, 1.15, 9.0, 1.0);
    add_sphere(0, B_H, 0, E_R);
    add_flat(-1.5, 2.5, -1, 1, 0);
    add_flat(-E_AU, E_AU, -1, 1, E_HU);
    if (with_b)
        add_flat(-E_BB, E_BB, -1, 1, E_HB);
}

/* Texels of each layer of light 0's buffers whose depth is within lo..hi. */
static void count_depths(double lo, double hi, int n[2])
{
    static za_q16 depth[ZA_LIGHT_MAP_SIZE];
    static za_q1_15 alpha[ZA_LIGHT_MAP_SIZE];
    za_light_map_info info;
    n[0] = n[1] = 0;
    for (int layer = 0; layer < 2; layer++)
        for (int y = 0; y < ZA_LIGHT_MAP_SIZE; y++) {
            assert_int_equal(za_light_map_row(0, layer, y, depth, alpha, &info), ZA_OK);
            for (int x = 0; x < info.width; x++)
                n[layer] += depth[x] > 0 && depth[x] / 65536.0 >= lo && depth[x] / 65536.0 <= hi;
        }
}

static void test_lower_layer(void **state)
{
    image ref = {0}, refu = {0}, s = {0};
    int n = 0, at_u[2], at_b[2], at_floor[2];
    double se = 0, su = 0, sa = 0, mx = 0, x_lo = 1e9, x_hi = -1e9;
    (void)state;
    build_layer_scene(1);
    render(ZA_SHADOW_SOFT, &s);
    /* depths along the light's axis (which leans a little: the light's
     * frustum is aimed at what the eye sees) group by height: U's about 2
     * below the light, B's about 4, the floor's 5 and more; the bins split
     * halfway.  B never shows in the upper layer, and does in the lower. */
    count_depths(0, 3.0, at_u);
    count_depths(3.0, 4.6, at_b);
    count_depths(4.6, 100, at_floor);
    printf("layers: texels at U's, B's and the floor's depth: upper layer %d, %d, %d; lower layer %d, %d, %d\n",
           at_u[0], at_b[0], at_floor[0], at_u[1], at_b[1], at_floor[1]);
    assert_true(at_u[0] > 1000);
    assert_int_equal(at_b[0], 0);
    assert_true(at_b[1] > 1000);
    render(ZA_SHADOW_REFERENCE, &ref);
    build_layer_scene(0);
    ref_samples = 64; /* it only has to show a difference of about 0.3 */
    render(ZA_SHADOW_REFERENCE, &refu);
    ref_samples = REF_SAMPLES;
    for (int y = ref.h / 2 - B_ROWS; y < ref.h / 2 + B_ROWS; y++)
        for (int x = 0; x < ref.w; x++) {
            double X = col_to_x(x), cu = cut(X, E_AU, E_HU), cb = cut(X, E_BB, E_HB);
            double truth = disc_beyond(fmax(cu, cb)), upper_only = disc_beyond(cu), r, d;
            if (!is_floor(&ref, x, y) || upper_only - truth < 0.05)
                continue; /* B's part: where B hides at least 5% of the light more than U */
            r = visf(&ref, x, y);
            d = visf(&s, x, y) - r;
            n++;
            se += d * d;
            mx = fmax(mx, fabs(d));
            su += visf(&refu, x, y) - r;
            sa += (r - truth) * (r - truth);
            x_lo = fmin(x_lo, X), x_hi = fmax(x_hi, X);
        }
    printf("layers: %d floor pixels where the lower blocker decides (x in [%.3f, %.3f]): SOFT RMS %.4f max %.4f; "
           "the upper blocker alone (reference without B) is brighter by %.4f on average; reference vs the disc "
           "model RMS %.4f\n",
           n, x_lo, x_hi, n ? sqrt(se / n) : 0, mx, n ? su / n : 0, n ? sqrt(sa / n) : 0);
    dump_vis("layers", "ref", &ref);
    dump_vis("layers", "ref_upper_only", &refu);
    dump_vis("layers", "soft", &s);
    dump_err("layers", &ref, &s, NULL);
    image_free(&ref);
    image_free(&refu);
    image_free(&s);
    assert_true(n >= 2 * B_ROWS * 10);
    assert_true(su / n > 0.1);
    assert_true(sqrt(se / n) <= RMS_PEN_MAX);
    /* the reference against the independent disc model (measured 0.040: the
     * reference samples the sphere's disc facing each floor point, the
     * model a disc in the plane y = H) */
    assert_true(sqrt(sa / n) <= RMS_PEN_MAX);
}

int main(void)
{
    struct CMUnitTest tests[] = {
        cmocka_unit_test(test_zero_size),
        cmocka_unit_test(test_inside_hard_edge),
        cmocka_unit_test(test_width_panel),
        cmocka_unit_test(test_width_sphere),
        cmocka_unit_test(test_lower_layer),
        cmocka_unit_test(test_accuracy_sphere),
        cmocka_unit_test(test_accuracy_panel),
        cmocka_unit_test(test_accuracy_tube),
    };
    if (getenv("ZA_SOFT_ONLY")) /* a test name, * and ? allowed */
        cmocka_set_test_filter(getenv("ZA_SOFT_ONLY"));
    return zt_run_group_tests("test_soft", tests);
}
