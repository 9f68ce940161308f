/* trace.c - the oracle's render: Embree triangles from the patches, eye
 * rays, shadow rays, one pixel at a time (rows shared out to threads).
 *
 * Per pixel (see oracle.h for the conventions):
 *  - spp eye rays, one per cell of a sqrt(spp)^2 grid, jittered in it;
 *    A = hits / spp;  Z = the mean depth w of the rays that hit the patch
 *    of the nearest hit (the front surface, as zalpha's front layer).
 *  - each hit: the tessellation's hit refined onto the bicubic surface by
 *    Newton's method on the ray-surface equations (zo_patch_ray, from the
 *    triangle's (u, v, w); the triangle's point if it does not converge),
 *    the exact surface normal there (two-sided:
 *    turned to face the eye), ndl = N . (centre - P) / |centre - P|, and
 *    the fraction of the light visible from P: a point light one shadow
 *    ray (0 when N . L <= 0); an area light takes light_samples / spp of the
 *    pixel's light_samples strata (an n x n grid over the light, shuffled
 *    per pixel, so the pixel's rays together use every stratum once),
 *    each jittered in its cell, a sample behind the tangent plane at P
 *    (N . (S - P) <= 0) counting as hidden.  vis and ndl are averaged
 *    over the pixel's hits, RGB summed over its rays / spp (premultiplied).
 *  - Shadow rays: from P + eps N with eps = 1e-5 of the scene's control-point
 *    box diagonal (about 1/100 pixel for the shipped scenes), below every
 *    gap between surfaces the test scenes hold; to the light sample
 *    (tfar = 1 along S - origin).  A tessellation hit blocks the ray only
 *    when Newton's method takes it to a crossing of the surface itself
 *    (occluded): where the light grazes, the chords' normals (off by up to
 *    ~0.04 rad at 1/8-pixel chords) would decide the terminator instead.
 *  - Randomness: splitmix64 of (seed, pixel index): the image does not
 *    depend on the number of threads.
 *
 * Every patch is tessellated with the same n (the largest any patch needs,
 * patch.c), so patches sharing an edge share its vertices: no cracks for
 * rays to leak through.
 */
#include <embree3/rtcore.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "oracle.h"

#define STEPS_CAP 256 /* triangles per patch: 2 * 256^2 */
#define SPP_MAX 256
#define OCCLUDE_HITS_MAX 64 /* tessellation hits a shadow ray may pass */

void zo_options_default(zo_options *o)
{
    o->spp = 16;
    o->light_samples = 256;
    o->seed = 1;
    o->threads = 2;
}

typedef struct {
    const za_scene *s;
    const zo_options *o;
    zo_image *img;
    RTCScene scn;
    zo_camera cam;
    zo_vec (*bez)[16];
    int steps, spp_n, ls_n, next_row;
    double eps, tol; /* shadow-ray offset; Newton's tolerance (world units) */
    pthread_mutex_t lock;
} job;

static uint64_t splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double uniform(uint64_t *s) { return (double)(splitmix64(s) >> 11) * (1.0 / 9007199254740992.0); }

static void on_embree_error(void *ctx, enum RTCError code, const char *msg)
{
    (void)ctx;
    fprintf(stderr, "zalpha-oracle: embree error %d: %s\n", (int)code, msg ? msg : "");
}

/* The finest n any patch needs for 1/8-pixel chords (patch.c). */
static int grid_steps(job *j)
{
    const za_scene *s = j->s;
    double tx = s->width / 2.0 / j->cam.focal, ty = s->height / 2.0 / j->cam.focal, wmax = 0;
    int n = 2;
    for (int p = 0; p < s->n_patches; p++)
        for (int i = 0; i < 16; i++)
            wmax = fmax(wmax, zo_dot(zo_sub(j->bez[p][i], j->cam.eye), j->cam.fwd));
    for (int p = 0; p < s->n_patches; p++) {
        double wmin = INFINITY;
        for (int i = 0; i < 16; i++)
            wmin = fmin(wmin, zo_dot(zo_sub(j->bez[p][i], j->cam.eye), j->cam.fwd));
        wmin = fmax(wmin, wmax / 4096); /* zalpha's near plane */
        n = za_max32(n, zo_patch_steps(j->bez[p], j->cam.focal * sqrt(1 + tx * tx + ty * ty) / wmin));
    }
    if (n > STEPS_CAP) {
        fprintf(stderr, "zalpha-oracle: warning: patches need %d steps, capped at %d\n", n, STEPS_CAP);
        n = STEPS_CAP;
    }
    return n;
}

static int build_scene(job *j, RTCDevice dev)
{
    const int n = j->steps, nv = (n + 1) * (n + 1);
    j->scn = rtcNewScene(dev);
    for (int p = 0; p < j->s->n_patches; p++) {
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
        float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), (size_t)nv);
        unsigned *t = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                              (size_t)2 * n * n);
        if (!v || !t) {
            rtcReleaseGeometry(g);
            return -1;
        }
        for (int b = 0; b <= n; b++)
            for (int a = 0; a <= n; a++) {
                zo_vec pt, du, dv;
                zo_patch_eval(j->bez[p], (double)a / n, (double)b / n, &pt, &du, &dv);
                v[3 * (b * (n + 1) + a) + 0] = (float)pt.x;
                v[3 * (b * (n + 1) + a) + 1] = (float)pt.y;
                v[3 * (b * (n + 1) + a) + 2] = (float)pt.z;
            }
        /* cell (a, b): triangles (a,b)(a+1,b)(a+1,b+1) and (a,b)(a+1,b+1)(a,b+1) */
        for (int b = 0; b < n; b++)
            for (int a = 0; a < n; a++) {
                unsigned i00 = (unsigned)(b * (n + 1) + a), i10 = i00 + 1, i01 = i00 + (unsigned)(n + 1), i11 = i01 + 1;
                unsigned *q = t + 6 * (b * n + a);
                q[0] = i00, q[1] = i10, q[2] = i11;
                q[3] = i00, q[4] = i11, q[5] = i01;
            }
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(j->scn, g, (unsigned)p);
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(j->scn);
    return rtcGetDeviceError(dev) == RTC_ERROR_NONE ? 0 : -1;
}

/* The patch parameters of a hit on the grid's triangle prim (see above). */
static void hit_uv(int n, unsigned prim, float bu, float bv, double *u, double *v)
{
    unsigned cell = prim / 2;
    double a = cell % (unsigned)n, b = cell / (unsigned)n;
    if (prim % 2 == 0)
        *u = (a + bu + bv) / n, *v = (b + bv) / n;
    else
        *u = (a + bu) / n, *v = (b + bu + bv) / n;
}

/* Whether the bicubic surfaces (not their tessellation) cross the segment
 * org -> to: every tessellation hit along it, nearest first, refined on its
 * patch by Newton's method (zo_patch_ray); a hit that does not converge to
 * a crossing inside the segment is the tessellation's alone (its chords stand
 * off the surface where it bends toward the ray, as where a light grazes a
 * saddle) and the ray goes on past it. */
static int occluded(const job *j, zo_vec org, zo_vec to)
{
    zo_vec d = zo_sub(to, org);
    float tn = 0;
    for (int k = 0; k < OCCLUDE_HITS_MAX; k++) {
        struct RTCIntersectContext ctx;
        struct RTCRayHit rh;
        double u, v, t;
        memset(&rh, 0, sizeof rh);
        rtcInitIntersectContext(&ctx);
        rh.ray.org_x = (float)org.x, rh.ray.org_y = (float)org.y, rh.ray.org_z = (float)org.z;
        rh.ray.dir_x = (float)d.x, rh.ray.dir_y = (float)d.y, rh.ray.dir_z = (float)d.z;
        rh.ray.tnear = tn, rh.ray.tfar = 1, rh.ray.mask = 0xFFFFFFFFu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(j->scn, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
            return 0;
        hit_uv(j->steps, rh.hit.primID, rh.hit.u, rh.hit.v, &u, &v);
        t = rh.ray.tfar;
        if (zo_patch_ray(j->bez[rh.hit.geomID], org, d, 0.5 / j->steps, j->tol, &u, &v, &t) && t > 0 && t < 1)
            return 1;
        /* past it by more than Embree's rounding of t (near the origin a
         * one-ulp step met the same triangle again) */
        tn = rh.ray.tfar + fmaxf(rh.ray.tfar * 1e-4f, 1e-7f);
    }
    return 1; /* a ray through so many surfaces: take it as blocked */
}

/* One eye ray's hit: its light visibilities, cosines and colour. */
typedef struct {
    double w, vis[ZA_MAX_LIGHTS], ndl[ZA_MAX_LIGHTS], rgb[3];
    unsigned patch;
} ray_hit;

static void shade_hit(const job *j, zo_vec p, zo_vec n, zo_vec org, const int *strata, int ns, uint64_t *rng,
                      unsigned patch, ray_hit *h)
{
    const za_scene *s = j->s;
    const za_vec3 *kd = &s->patches[patch].kd;
    const double kdv[3] = {zo_q16(kd->x), zo_q16(kd->y), zo_q16(kd->z)};
    const double amb[3] = {zo_q16(s->ambient.x), zo_q16(s->ambient.y), zo_q16(s->ambient.z)};
    for (int k = 0; k < 3; k++)
        h->rgb[k] = amb[k] * kdv[k];
    for (int l = 0; l < s->n_lights; l++) {
        const za_light *li = &s->lights[l];
        zo_vec c = zo_light_centre(li);
        double cs = zo_dot(n, zo_norm(zo_sub(c, p))), vis = 0;
        if (zo_light_is_point(li)) {
            vis = cs > 0 && !occluded(j, org, c);
        } else {
            int seen = 0;
            for (int i = 0; i < ns; i++) {
                zo_vec q = zo_light_sample(li, p, j->ls_n, strata[i] % j->ls_n, strata[i] / j->ls_n, uniform(rng),
                                           uniform(rng));
                seen += zo_dot(n, zo_sub(q, p)) > 0 && !occluded(j, org, q);
            }
            vis = (double)seen / ns;
        }
        h->vis[l] = vis;
        h->ndl[l] = cs;
        {
            const double col[3] = {zo_q16(li->color.x), zo_q16(li->color.y), zo_q16(li->color.z)};
            for (int k = 0; k < 3; k++)
                h->rgb[k] += kdv[k] * col[k] * zo_q16(li->intensity) * fmax(cs, 0) * vis;
        }
    }
}

static void render_pixel(const job *j, int x, int y, int *perm)
{
    const int spp = j->o->spp, sn = j->spp_n, per = j->o->light_samples / spp, W = j->s->width;
    const size_t idx = (size_t)y * (size_t)W + (size_t)x;
    uint64_t rng = j->o->seed * 0x100000001B3ull ^ (idx * 0x9E3779B97F4A7C15ull);
    ray_hit hits[SPP_MAX];
    int nh = 0, front = -1;
    struct RTCIntersectContext ctx;
    zo_image *img = j->img;
    splitmix64(&rng);
    for (int i = j->o->light_samples - 1; i > 0; i--) { /* shuffle the light's strata */
        int k = (int)(splitmix64(&rng) % (uint64_t)(i + 1)), t = perm[i];
        perm[i] = perm[k], perm[k] = t;
    }
    rtcInitIntersectContext(&ctx);
    for (int i = 0; i < spp; i++) {
        struct RTCRayHit rh;
        zo_vec d = zo_camera_ray(&j->cam, x + (i % sn + uniform(&rng)) / sn, y + (i / sn + uniform(&rng)) / sn);
        zo_vec p, pu, pv, n, ng, org;
        double u, v, w;
        memset(&rh, 0, sizeof rh);
        rh.ray.org_x = (float)j->cam.eye.x, rh.ray.org_y = (float)j->cam.eye.y, rh.ray.org_z = (float)j->cam.eye.z;
        rh.ray.dir_x = (float)d.x, rh.ray.dir_y = (float)d.y, rh.ray.dir_z = (float)d.z;
        rh.ray.tnear = 0, rh.ray.tfar = INFINITY, rh.ray.mask = 0xFFFFFFFFu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(j->scn, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
            continue;
        hit_uv(j->steps, rh.hit.primID, rh.hit.u, rh.hit.v, &u, &v);
        w = rh.ray.tfar;
        ng = zo_norm(zo_v(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
        if (zo_dot(ng, d) > 0)
            ng = zo_scale(ng, -1);
        {
            /* the surface's own point: Newton from the triangle's (u, v, w),
             * kept within a grid cell of it (the crossing the triangle
             * stands for, not another sheet of the patch at a contour);
             * else the triangle's point */
            double ur = u, vr = v, wr = w, cell = 1.0 / j->steps;
            if (zo_patch_ray(j->bez[rh.hit.geomID], j->cam.eye, d, 0.5 / j->steps, j->tol, &ur, &vr, &wr) && wr > 0 &&
                fabs(ur - u) <= cell && fabs(vr - v) <= cell)
                u = ur, v = vr, w = wr;
        }
        p = zo_add(j->cam.eye, zo_scale(d, w));
        hits[nh].w = w;
        hits[nh].patch = rh.hit.geomID;
        {
            zo_vec q;
            zo_patch_eval(j->bez[rh.hit.geomID], u, v, &q, &pu, &pv);
        }
        n = zo_norm(zo_cross(pu, pv));
        if (zo_dot(n, n) == 0) /* a degenerate point (a patch's pole): the triangle's */
            n = ng;
        if (zo_dot(n, d) > 0)
            n = zo_scale(n, -1);
        org = zo_add(p, zo_scale(n, j->eps));
        shade_hit(j, p, n, org, perm + i * per, per, &rng, rh.hit.geomID, &hits[nh]);
        if (front < 0 || hits[nh].w < hits[front].w)
            front = nh;
        nh++;
    }
    {
        double rgb[3] = {0, 0, 0}, zs = 0;
        int zn = 0;
        for (int l = 0; l < j->s->n_lights; l++) {
            double vs = 0, cs = 0;
            for (int i = 0; i < nh; i++)
                vs += hits[i].vis[l], cs += hits[i].ndl[l];
            img->vis[l][idx] = nh ? (float)(vs / nh) : 0;
            img->ndl[l][idx] = nh ? (float)(cs / nh) : 0;
        }
        for (int i = 0; i < nh; i++) {
            for (int k = 0; k < 3; k++)
                rgb[k] += hits[i].rgb[k];
            if (hits[i].patch == hits[front].patch)
                zs += hits[i].w, zn++;
        }
        img->r[idx] = (float)(rgb[0] / spp);
        img->g[idx] = (float)(rgb[1] / spp);
        img->b[idx] = (float)(rgb[2] / spp);
        img->a[idx] = (float)nh / spp;
        img->z[idx] = zn ? (float)(zs / zn) : 0;
    }
}

static void *worker(void *arg)
{
    job *j = arg;
    int *perm = malloc(sizeof *perm * (size_t)j->o->light_samples);
    if (!perm)
        return arg; /* non-NULL: failed */
    for (;;) {
        int y;
        pthread_mutex_lock(&j->lock);
        y = j->next_row++;
        pthread_mutex_unlock(&j->lock);
        if (y >= j->s->height)
            break;
        for (int x = 0; x < j->s->width; x++) {
            for (int i = 0; i < j->o->light_samples; i++)
                perm[i] = i;
            render_pixel(j, x, y, perm);
        }
    }
    free(perm);
    return NULL;
}

void zo_image_free(zo_image *img)
{
    free(img->r), free(img->g), free(img->b), free(img->a), free(img->z);
    for (int l = 0; l < ZA_MAX_LIGHTS; l++)
        free(img->vis[l]), free(img->ndl[l]);
    memset(img, 0, sizeof *img);
}

static int alloc_image(zo_image *img, const za_scene *s)
{
    size_t n = (size_t)s->width * (size_t)s->height;
    int ok = 1;
    memset(img, 0, sizeof *img);
    img->width = s->width, img->height = s->height, img->n_lights = s->n_lights;
    ok &= (img->r = calloc(n, sizeof(float))) != NULL;
    ok &= (img->g = calloc(n, sizeof(float))) != NULL;
    ok &= (img->b = calloc(n, sizeof(float))) != NULL;
    ok &= (img->a = calloc(n, sizeof(float))) != NULL;
    ok &= (img->z = calloc(n, sizeof(float))) != NULL;
    for (int l = 0; l < s->n_lights; l++) {
        ok &= (img->vis[l] = calloc(n, sizeof(float))) != NULL;
        ok &= (img->ndl[l] = calloc(n, sizeof(float))) != NULL;
    }
    if (!ok)
        zo_image_free(img);
    return ok ? 0 : -1;
}

/* n if n = k*k for some k <= 64, else 0. */
static int square_side(int n)
{
    for (int k = 1; k <= 64; k++)
        if (k * k == n)
            return k;
    return 0;
}

int zo_render(const za_scene *s, const zo_options *o, zo_image *img)
{
    job j;
    RTCDevice dev;
    pthread_t th[64];
    int nt = za_clamp32(o->threads, 1, 64), ok = 1, started = 0;
    zo_vec lo = zo_v(INFINITY, INFINITY, INFINITY), hi = zo_scale(lo, -1);
    memset(&j, 0, sizeof j);
    j.s = s, j.o = o, j.img = img;
    j.spp_n = square_side(o->spp);
    j.ls_n = square_side(o->light_samples);
    if (!j.spp_n || o->spp > SPP_MAX || !j.ls_n || o->light_samples % o->spp != 0) {
        fprintf(stderr, "zalpha-oracle: --spp (at most %d) and --light-samples (at most 64^2) must be "
                        "squares, the second a multiple of the first\n", SPP_MAX);
        return -1;
    }
    if (alloc_image(img, s) != 0 || !(j.bez = malloc(sizeof *j.bez * (size_t)s->n_patches))) {
        fprintf(stderr, "zalpha-oracle: out of memory\n");
        zo_image_free(img);
        return -1;
    }
    zo_camera_set(s, &j.cam);
    for (int p = 0; p < s->n_patches; p++) {
        zo_patch_bezier(&s->patches[p], j.bez[p]);
        for (int i = 0; i < 16; i++) {
            zo_vec q = j.bez[p][i];
            lo = zo_v(fmin(lo.x, q.x), fmin(lo.y, q.y), fmin(lo.z, q.z));
            hi = zo_v(fmax(hi.x, q.x), fmax(hi.y, q.y), fmax(hi.z, q.z));
        }
    }
    j.eps = 1e-5 * sqrt(zo_dot(zo_sub(hi, lo), zo_sub(hi, lo)));
    j.tol = 1e-3 * j.eps;
    j.steps = grid_steps(&j);
    dev = rtcNewDevice(NULL);
    if (!dev) {
        fprintf(stderr, "zalpha-oracle: cannot start Embree\n");
        free(j.bez);
        zo_image_free(img);
        return -1;
    }
    rtcSetDeviceErrorFunction(dev, on_embree_error, NULL);
    ok = build_scene(&j, dev) == 0;
    pthread_mutex_init(&j.lock, NULL);
    for (int t = 0; ok && t < nt; t++, started++)
        ok = pthread_create(&th[t], NULL, worker, &j) == 0;
    for (int t = 0; t < started; t++) {
        void *r;
        pthread_join(th[t], &r);
        ok &= r == NULL;
    }
    pthread_mutex_destroy(&j.lock);
    if (j.scn)
        rtcReleaseScene(j.scn);
    rtcReleaseDevice(dev);
    free(j.bez);
    if (!ok) {
        fprintf(stderr, "zalpha-oracle: render failed\n");
        zo_image_free(img);
        return -1;
    }
    return 0;
}
