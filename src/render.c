/* render.c - one frame: the lights' buffers, the eye's visibility pass,
 * the shadow pass, the paint; then the resolve. */
#include <string.h>

#include "eye_pass.h"
#include "izb.h"
#include "screen_walk.h"
#include "shadow_fit.h"
#include "shadow_pixels.h"

static za_view frame_eye;
static int frame_lights;
static za_shadow_mode frame_shadow;
static int frame_maps; /* the alias-free test's lights have layers too */
static int frame_ready;
static int8_t patch_depth[ZA_MAX_PATCHES]; /* eye subdivision depth per patch, -1 hidden */
static za_light_obj light_objs[ZA_MAX_LIGHTS]; /* the frame's lights */
#define EYE_PASSES 2 /* visibility, paint (the shadow pass cuts no leaves) */

const za_light_obj *za_frame_light(int li) { return &light_objs[li]; }

void za_options_default(za_options *o)
{
    o->bias = ZA_BIAS_TAN;
    o->shadow = ZA_SHADOW_SOFT;
    o->reference_samples = ZA_REFERENCE_DEFAULT;
    o->six_buffers = 0;
    o->light_maps = 0;
    o->max_leaves = ZA_MAX_LEAVES;
}

/* A light's frame: where its buffer is rendered from, how the buffer is
 * oriented, and its half extents along the buffer's axes. */
typedef struct {
    za_vec3 centre;
    int64_t axis_u[3], normal[3];
    int has_axis, has_normal;
    za_vec3 half_u, half_v; /* half edges (rect), half segment (segment, in half_u) */
    za_vec3 fit[8];         /* what its frustum is fitted to (shadow_fit.h), n_fit points */
    int n_fit;
} light_frame;

static int64_t dot3(const int64_t a[3], const int64_t b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static light_frame frame_of(const za_light *l, const za_vec3 *seen_centre)
{
    light_frame f;
    memset(&f, 0, sizeof f);
    f.centre = l->pos;
    if (l->kind == ZA_LIGHT_SEGMENT) {
        f.centre.x = (za_q16)(((int64_t)l->pos.x + l->end.x) / 2);
        f.centre.y = (za_q16)(((int64_t)l->pos.y + l->end.y) / 2);
        f.centre.z = (za_q16)(((int64_t)l->pos.z + l->end.z) / 2);
        f.half_u.x = (za_q16)(((int64_t)l->end.x - l->pos.x) / 2);
        f.half_u.y = (za_q16)(((int64_t)l->end.y - l->pos.y) / 2);
        f.half_u.z = (za_q16)(((int64_t)l->end.z - l->pos.z) / 2);
        f.axis_u[0] = f.half_u.x, f.axis_u[1] = f.half_u.y, f.axis_u[2] = f.half_u.z;
        f.has_axis = f.axis_u[0] || f.axis_u[1] || f.axis_u[2];
    } else if (l->kind == ZA_LIGHT_RECT) {
        const int64_t u[3] = {l->edge_u.x, l->edge_u.y, l->edge_u.z}, v[3] = {l->edge_v.x, l->edge_v.y, l->edge_v.z};
        int64_t to[3] = {(int64_t)seen_centre->x - f.centre.x, (int64_t)seen_centre->y - f.centre.y,
                         (int64_t)seen_centre->z - f.centre.z};
        int64_t su[3], sv[3];
        unsigned sh;
        f.half_u.x = l->edge_u.x / 2, f.half_u.y = l->edge_u.y / 2, f.half_u.z = l->edge_u.z / 2;
        f.half_v.x = l->edge_v.x / 2, f.half_v.y = l->edge_v.y / 2, f.half_v.z = l->edge_v.z / 2;
        for (int k = 0; k < 3; k++)
            f.axis_u[k] = u[k];
        f.has_axis = u[0] || u[1] || u[2];
        /* the panel looks along its normal, towards what the eye sees; the
         * edges are shifted down first so the cross product fits */
        sh = za_fit_shift3(u, v, 30);
        for (int k = 0; k < 3; k++) {
            su[k] = za_asr64(u[k], sh);
            sv[k] = za_asr64(v[k], sh);
        }
        f.normal[0] = su[1] * sv[2] - su[2] * sv[1];
        f.normal[1] = su[2] * sv[0] - su[0] * sv[2];
        f.normal[2] = su[0] * sv[1] - su[1] * sv[0];
        f.has_normal = f.normal[0] || f.normal[1] || f.normal[2];
        if (f.has_normal) {
            int64_t n30[3];
            za_q2_30 nn[3];
            za_normalize3(f.normal, nn);
            for (int k = 0; k < 3; k++)
                n30[k] = nn[k];
            if (dot3(n30, to) < 0)
                for (int k = 0; k < 3; k++)
                    f.normal[k] = -f.normal[k];
        }
    }
    return f;
}

/* Whether a light has an extent (else it is a point light). */
static int has_area(const za_light *l, const light_frame *f)
{
    if (l->kind == ZA_LIGHT_SPHERE)
        return l->radius > 0;
    return l->kind != ZA_LIGHT_POINT &&
           (f->half_u.x || f->half_u.y || f->half_u.z || f->half_v.x || f->half_v.y || f->half_v.z);
}

/* |v . axis| for a Q16.16 vector and a Q2.30 unit axis, Q16.16. */
static int64_t along(const za_vec3 *v, const za_q2_30 *axis)
{
    int64_t d = za_asr64((int64_t)v->x * axis[0] + (int64_t)v->y * axis[1] + (int64_t)v->z * axis[2], 30);
    return d < 0 ? -d : d;
}

/* Half extents of a light along its buffer's axes (Q16.16): the extents of
 * its edges (rect) or half segment projected on the buffer's x and y. */
static void half_extents(const za_light *l, const light_frame *f, const za_view *v, int64_t *hx, int64_t *hy)
{
    if (l->kind == ZA_LIGHT_SPHERE) {
        *hx = *hy = l->radius;
        return;
    }
    *hx = along(&f->half_u, v->axis[0]) + along(&f->half_v, v->axis[0]);
    *hy = along(&f->half_u, v->axis[1]) + along(&f->half_v, v->axis[1]);
}

/* The k-th of n sample points spread over a light (stratified). */
static za_vec3 light_sample(const za_light *l, const light_frame *f, const za_view *v, int k, int n)
{
    za_vec3 p = f->centre;
    int64_t a, b; /* Q16.16 in [-1, 1] */
    if (l->kind == ZA_LIGHT_SEGMENT) {
        a = (int64_t)(2 * k + 1 - n) * 65536 / n;
        p.x = (za_q16)(p.x + za_asr64((int64_t)f->half_u.x * a, 16));
        p.y = (za_q16)(p.y + za_asr64((int64_t)f->half_u.y * a, 16));
        p.z = (za_q16)(p.z + za_asr64((int64_t)f->half_u.z * a, 16));
        return p;
    }
    {
        int m = 1;
        while ((m + 1) * (m + 1) <= n)
            m++;
        if (l->kind == ZA_LIGHT_RECT) { /* an m x ceil(n/m) grid of cell centres */
            int cols = (n + m - 1) / m, r = k / cols, c = k % cols;
            a = (int64_t)(2 * c + 1 - cols) * 65536 / cols;
            b = (int64_t)(2 * r + 1 - m) * 65536 / m;
            p.x = (za_q16)(p.x + za_asr64((int64_t)f->half_u.x * a, 16) + za_asr64((int64_t)f->half_v.x * b, 16));
            p.y = (za_q16)(p.y + za_asr64((int64_t)f->half_u.y * a, 16) + za_asr64((int64_t)f->half_v.y * b, 16));
            p.z = (za_q16)(p.z + za_asr64((int64_t)f->half_u.z * a, 16) + za_asr64((int64_t)f->half_v.z * b, 16));
            return p;
        }
        { /* sphere: the disc facing the scene, in rings of equal area */
            int rings = m, per = (n + rings - 1) / rings, ring = k / per, j = k % per;
            za_q2_30 sn, cs;
            int64_t rad = (int64_t)za_isqrt64((uint64_t)(((2 * ring + 1) << 16) / (2 * rings)) << 16);
            za_sincos_deg((za_q16)(((int64_t)360 << 16) * (2 * j + 1 + ring) / (2 * per)), &sn, &cs);
            a = (int64_t)l->radius * rad >> 16; /* radius * sqrt((ring + 0.5) / rings) */
            for (int q = 0; q < 3; q++) {
                int64_t d = za_asr64(za_asr64(a * cs, 30) * v->axis[0][q] + za_asr64(a * sn, 30) * v->axis[1][q], 30);
                if (q == 0)
                    p.x = (za_q16)(p.x + d);
                else if (q == 1)
                    p.y = (za_q16)(p.y + d);
                else
                    p.z = (za_q16)(p.z + d);
            }
            return p;
        }
    }
}

/* A paint pass's leaves go through here: it reports progress every
 * 1/ZA_PROGRESS_PER_PATCH of a patch's 4^depth leaves (a bound: the walk
 * cuts far fewer, and the patch's end then catches up one step at a time,
 * so that a progress bar never jumps) and skips the remaining leaves once
 * the callback asks to stop. */
typedef struct {
    za_leaf_fn fn;
    void *ctx;
    za_progress_fn progress;
    void *pctx;
    int *done, total;
    uint32_t count, every, walked;
    int tick, stopped;
} ticker;

static int report(ticker *t, int done)
{
    *t->done = done;
    if (t->progress && !t->stopped && t->progress(t->pctx, ZA_PHASE_PAINT, done, t->total))
        t->stopped = 1;
    return t->stopped;
}

static void ticked_leaf(void *ctx, const za_leaf *leaf)
{
    ticker *t = ctx;
    if (t->stopped)
        return;
    t->walked++;
    t->fn(t->ctx, leaf);
    if (++t->count == t->every && t->tick < ZA_PROGRESS_PER_PATCH - 1) {
        t->count = 0;
        report(t, *t->done + 1);
        t->tick++;
    }
}

static za_status paint_pass(const za_scene *s, za_eye_ctx *ec, za_leaf_fn fn, za_stats *st,
                            za_progress_fn progress, void *pctx, int *done, int total)
{
    ticker t;
    t.fn = fn, t.ctx = ec, t.progress = progress, t.pctx = pctx;
    t.done = done, t.total = total, t.stopped = 0, t.walked = 0;
    for (int p = 0; p < s->n_patches; p++) {
        za_hpatch hp;
        int start = *done;
        za_view_patch(&frame_eye, &s->patches[p], &hp);
        za_shade_patch_setup(&ec->shade, s, &s->patches[p].kd);
        ec->patch = p;
        ec->plane_sn = za_patch_planar(&s->patches[p]) ? za_eye_plane_normal(&frame_eye, &hp) : 0;
        t.count = 0, t.tick = 0;
        t.every = patch_depth[p] < 0 ? 1 : /* hidden: no leaves */
                      (uint32_t)za_max64(1, za_min64(((int64_t)1 << (2 * patch_depth[p])) / ZA_PROGRESS_PER_PATCH,
                                                     INT32_MAX));
        if (fn != za_eye_paint_leaf || !za_eye_paint_stored(ec)) /* the paint reads the visibility pass's pieces */
            za_screen_walk(&frame_eye, &hp, patch_depth[p], ticked_leaf, &t, &st->dropped);
        st->leaves_walked += t.walked;
        t.walked = 0;
        while (*done < start + ZA_PROGRESS_PER_PATCH)
            if (report(&t, *done + 1))
                return ZA_ERR_STOPPED;
    }
    return ZA_OK;
}

/* The frame's budget: two eye passes and one build per light (and the
 * six-buffer coverage walk, and the alias-free test's second walk of a
 * point light), whatever the shadow mode, so that the eye's depths never
 * depend on it; REFERENCE's sample builds and passes each repeat one
 * build's and one pass's allowance. */
typedef struct {
    uint64_t builds;     /* light walks; area lights counted before they are known */
    uint64_t light_left; /* leaves left for them */
} budget;

static budget budget_of(const za_scene *s, const za_options *opt)
{
    budget b;
    b.builds = (uint64_t)s->n_lights;
    if (opt->shadow != ZA_SHADOW_HARD && opt->shadow != ZA_SHADOW_REFERENCE && opt->six_buffers)
        for (int l = 0; l < s->n_lights; l++)
            b.builds += s->lights[l].kind != ZA_LIGHT_POINT;
    if (opt->shadow == ZA_SHADOW_SOFT || opt->shadow == ZA_SHADOW_HARD) /* the alias-free test's second walk */
        for (int l = 0; l < s->n_lights; l++)
            b.builds += opt->shadow == ZA_SHADOW_HARD || s->lights[l].kind == ZA_LIGHT_POINT;
    b.light_left = 0;
    return b;
}

/* Plan light l's view from pos within its share of what the eye left. */
static za_status light_plan(int l, const za_scene *s, const za_vec3 *pos, const za_vec3 *seen, int n_seen,
                            const light_frame *f, const budget *b, za_stats *stats)
{
    za_plan pl;
    za_status st = za_shadow_plan(&light_objs[l].buf, s, pos, seen, n_seen, f && f->has_axis ? f->axis_u : NULL,
                                  f && f->has_normal ? f->normal : NULL,
                                  light_objs[l].method == ZA_METHOD_IZB ? ZA_IZB_VIEW : ZA_LIGHT_SIZE,
                                  b->light_left / b->builds, light_objs[l].method != ZA_METHOD_IZB, l, &pl);
    if (st == ZA_OK)
        za_plan_note(stats, &pl, l, 1);
    return st;
}

/* Corners of a world box that holds everything the eye sees: the world
 * bounds of the eye-space box of the visible pieces, intersected with the
 * bounds of all control points (each alone can be loose). */
static int seen_corners(const za_scene *s, const za_hbox *b, za_vec3 out[8])
{
    za_q16 lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, hi[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
    za_q16 slo[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, shi[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
    if (b->empty)
        return 0;
    for (int i = 0; i < 8; i++) {
        za_q16 e[3];
        za_vec3 w;
        for (int k = 0; k < 3; k++)
            e[k] = za_view_h_to_q16(&frame_eye, (i >> k) & 1 ? b->hi[k] : b->lo[k]);
        za_view_world_q16(&frame_eye, e, &w);
        lo[0] = za_min32(lo[0], w.x), hi[0] = za_max32(hi[0], w.x);
        lo[1] = za_min32(lo[1], w.y), hi[1] = za_max32(hi[1], w.y);
        lo[2] = za_min32(lo[2], w.z), hi[2] = za_max32(hi[2], w.z);
    }
    for (int p = 0; p < s->n_patches; p++)
        for (int i = 0; i < 16; i++) {
            const za_vec3 *c = &s->patches[p].cp[i];
            slo[0] = za_min32(slo[0], c->x), shi[0] = za_max32(shi[0], c->x);
            slo[1] = za_min32(slo[1], c->y), shi[1] = za_max32(shi[1], c->y);
            slo[2] = za_min32(slo[2], c->z), shi[2] = za_max32(shi[2], c->z);
        }
    for (int k = 0; k < 3; k++) {
        lo[k] = za_max32(lo[k], slo[k]);
        hi[k] = za_min32(hi[k], shi[k]);
        if (lo[k] > hi[k]) /* rounding: keep a valid box */
            lo[k] = hi[k] = (za_q16)(((int64_t)slo[k] + shi[k]) / 2);
    }
    for (int i = 0; i < 8; i++) {
        out[i].x = i & 1 ? hi[0] : lo[0];
        out[i].y = i & 2 ? hi[1] : lo[1];
        out[i].z = i & 4 ? hi[2] : lo[2];
    }
    return 8;
}

/* Eye subdivision depths, planned first to cut at most 3/4 of the budget
 * over the EYE_PASSES passes, less what any mode's light builds need at
 * the least; they also bound what the eye sees, which the light frusta
 * are fitted to.  Sets what the budget leaves for the lights. */
static za_status eye_depths(const za_scene *s, const za_options *opt, za_hbox *box, budget *bud, za_stats *stats)
{
    za_plan pl;
    uint64_t least = 2 * (uint64_t)s->n_lights * (uint64_t)s->n_patches;
    za_status st;
    stats->budget = opt->max_leaves ? opt->max_leaves : (uint32_t)ZA_MAX_LEAVES;
    stats->coarser_patch = -1;
    stats->coarser_light = -1;
    *bud = budget_of(s, opt);
    za_hbox_clear(box);
    if (least >= stats->budget)
        return ZA_ERR_BUDGET;
    st = za_plan_depths(&frame_eye, s,
                        za_min64(stats->budget - stats->budget / 4, stats->budget - least) / EYE_PASSES,
                        patch_depth, box, &pl);
    if (st != ZA_OK)
        return st;
    za_plan_note(stats, &pl, -1, EYE_PASSES);
    bud->light_left = stats->budget - stats->leaves_planned;
    for (int p = 0; p < s->n_patches; p++)
        stats->max_depth = za_max32(stats->max_depth, patch_depth[p]);
    return ZA_OK;
}

/* The farthest any point of light l is from its centre (bounded), Q16.16. */
static int64_t light_reach(const za_light *l, const light_frame *f)
{
    const za_q16 c[6] = {f->half_u.x, f->half_u.y, f->half_u.z, f->half_v.x, f->half_v.y, f->half_v.z};
    int64_t r = 0;
    if (l->kind == ZA_LIGHT_SPHERE)
        return l->radius;
    if (l->kind == ZA_LIGHT_POINT)
        return 0;
    for (int k = 0; k < 6; k++) /* |u|_1 + |v|_1 >= |a u + b v| for |a|, |b| <= 1 */
        r += c[k] < 0 ? -(int64_t)c[k] : c[k];
    return r;
}

/* The points light l's frustum is fitted to: the part of what the eye sees
 * where its shadows can fall (shadow_fit.h), else all that the eye sees. */
static void fit_frame(const za_scene *s, const za_light *li, light_frame *f, const za_vec3 *seen, int n_seen)
{
    za_view v;
    za_vec3 w[4];
    f->n_fit = n_seen;
    for (int i = 0; i < n_seen; i++)
        f->fit[i] = seen[i];
    if (n_seen == 8 &&
        za_view_light(&v, s, &f->centre, ZA_LIGHT_SIZE, seen, n_seen, f->has_axis ? f->axis_u : NULL,
                      f->has_normal ? f->normal : NULL) == ZA_OK &&
        za_shadow_fit(&v, s, &f->centre, light_reach(li, f), li->kind == ZA_LIGHT_SEGMENT, seen, w)) {
        f->n_fit = 4;
        for (int i = 0; i < 4; i++)
            f->fit[i] = w[i];
    }
}

static int reference_samples(const za_options *opt) { return za_clamp32(opt->reference_samples, 1, ZA_REFERENCE_MAX); }

/* The lights: each one's buffers from its centre and its method; returns
 * through area[] which lights have an area (and, with REFERENCE, samples). */
static za_status build_lights(const za_scene *s, const za_options *opt, const za_vec3 *seen, int n_seen,
                              light_frame *frames, int *area, const budget *bud, za_stats *stats,
                              za_progress_fn progress, void *pctx)
{
    int done = 0, total = s->n_lights * s->n_patches;
    for (int l = 0; l < s->n_lights; l++) {
        za_light_obj *L = &light_objs[l];
        const za_light *li = &s->lights[l];
        light_frame *f = &frames[l];
        za_status st;
        int64_t hx, hy;
        uint64_t planned_before = stats->leaves_planned;
        za_vec3 mid = li->pos; /* a panel faces the middle of what the eye sees */
        if (n_seen) {
            mid.x = (za_q16)(((int64_t)seen[0].x + seen[7].x) / 2);
            mid.y = (za_q16)(((int64_t)seen[0].y + seen[7].y) / 2);
            mid.z = (za_q16)(((int64_t)seen[0].z + seen[7].z) / 2);
        }
        *f = frame_of(li, &mid);
        L->centre = f->centre;
        /* a point (or --shadow hard) takes the alias-free test, which needs
         * no layers, but for fossum (the report's depth test as written) and
         * the reference (the depth test of each sample point) */
        area[l] = opt->shadow != ZA_SHADOW_HARD && has_area(li, f);
        L->method = opt->shadow == ZA_SHADOW_REFERENCE || (!area[l] && opt->shadow == ZA_SHADOW_FOSSUM)
                        ? ZA_METHOD_HARD
                    : !area[l]                         ? ZA_METHOD_IZB
                    : opt->shadow == ZA_SHADOW_FOSSUM ? ZA_METHOD_FOSSUM
                                                      : ZA_METHOD_SOFT;
        fit_frame(s, li, f, seen, n_seen);
        st = light_plan(l, s, &f->centre, f->fit, f->n_fit, f, bud, stats);
        if (st != ZA_OK)
            return st;
        half_extents(li, f, &L->buf.view, &hx, &hy);
        if (L->method != ZA_METHOD_IZB)
            st = za_shadow_draw(&L->buf, s, stats, progress, pctx, &done, total);
        else /* its pieces are walked in the shadow pass */
            for (int p = 0; st == ZA_OK && p < s->n_patches; p++)
                if (progress && progress(pctx, ZA_PHASE_LIGHTS, ++done, total))
                    st = ZA_ERR_STOPPED;
        if (st != ZA_OK)
            return st;
        area[l] = area[l] && za_soft_setup(&L->buf, &L->soft, li->kind, hx, hy,
                                           opt->shadow == ZA_SHADOW_REFERENCE ? ZA_SHADOW_SOFT : opt->shadow);
        if (!area[l] && L->method != ZA_METHOD_IZB) /* too small to show in its buffer: the depth test */
            L->method = ZA_METHOD_HARD;
        if ((L->method == ZA_METHOD_SOFT || L->method == ZA_METHOD_FOSSUM) && opt->six_buffers) { /* the build's walk again */
            za_shadow_coverage(&L->buf, s, stats);
            stats->leaves_planned += stats->leaves_planned - planned_before;
        }
        if (L->method == ZA_METHOD_FOSSUM)
            za_soft_prepare(&L->buf, &L->soft);
    }
    return ZA_OK;
}

/* The shadow pass: every light once for every pixel; with REFERENCE each
 * area light is K points, its one buffer rebuilt from each within one
 * build's allowance (a paint pass's worth of progress each). */
static za_status shadow_pass(const za_scene *s, const za_options *opt, const light_frame *frames, const int *area,
                             const budget *bud, za_stats *stats,
                             za_progress_fn progress, void *pctx, int *done, int total)
{
    za_shadow_pixels_izb(light_objs, s->n_lights, s, &frame_eye, opt->bias, stats); /* all at once */
    za_shadow_pixels_soft(light_objs, s->n_lights, &frame_eye, opt->bias);           /* likewise */
    for (int l = 0; l < s->n_lights; l++) {
        za_light_obj *L = &light_objs[l];
        int k_n = reference_samples(opt);
        if (L->method == ZA_METHOD_IZB || L->method == ZA_METHOD_SOFT)
            continue;
        if (opt->shadow != ZA_SHADOW_REFERENCE || !area[l]) {
            za_shadow_pixels(L, &frame_eye, &L->centre, opt->bias, ZA_Q1_15_ONE, 1);
            continue;
        }
        for (int k = 0; k < k_n; k++) {
            za_vec3 q = light_sample(&s->lights[l], &frames[l], &L->buf.view, k, k_n);
            int d2 = 0;
            za_status st = light_plan(l, s, &q, frames[l].fit, frames[l].n_fit, NULL, bud, stats);
            if (st == ZA_OK)
                st = za_shadow_draw(&L->buf, s, stats, NULL, NULL, &d2, 0);
            if (st != ZA_OK)
                return st;
            /* the weights of the K samples sum to exactly 1 */
            za_shadow_pixels(L, &frame_eye, &q, opt->bias,
                             (int32_t)(((int64_t)(k + 1) << 15) / k_n - ((int64_t)k << 15) / k_n), k == 0);
            *done += s->n_patches * ZA_PROGRESS_PER_PATCH;
            if (progress && progress(pctx, ZA_PHASE_PAINT, *done, total))
                return ZA_ERR_STOPPED;
        }
    }
    return ZA_OK;
}

za_status za_render(const za_scene *s, const za_options *opt, za_progress_fn progress,
                    void *pctx, za_stats *stats)
{
    za_stats local;
    za_status st;
    za_vec3 seen[8];
    light_frame frames[ZA_MAX_LIGHTS];
    int area[ZA_MAX_LIGHTS] = {0}; /* each set in the light loop; zeroed as gcc (arm-none-eabi) cannot tell */
    za_hbox box;
    budget bud;
    za_eye_ctx ec;
    int done = 0, total, n_seen, passes = EYE_PASSES;
    if (!stats)
        stats = &local;
    memset(stats, 0, sizeof *stats);
    frame_ready = 0;
    if (s->n_patches <= 0)
        return ZA_ERR_NO_PATCHES;
    st = za_view_camera(&frame_eye, s);
    if (st == ZA_OK)
        st = eye_depths(s, opt, &box, &bud, stats);
    if (st != ZA_OK)
        return st;
    n_seen = seen_corners(s, &box, seen);
    st = build_lights(s, opt, seen, n_seen, frames, area, &bud, stats, progress, pctx);
    if (st != ZA_OK)
        return st;
    for (int l = 0; l < s->n_lights; l++)
        if (opt->shadow == ZA_SHADOW_REFERENCE && area[l])
            passes += reference_samples(opt);
    total = passes * s->n_patches * ZA_PROGRESS_PER_PATCH;
    za_eye_clear(s->width, s->height);
    ec.eye = &frame_eye;
    ec.n_lights = s->n_lights;
    ec.lights = light_objs;
    ec.leaves = 0;
    za_screen_memo(ZA_WALK_MEMO_RECORD); /* the paint replays the visibility pass's walk */
    st = paint_pass(s, &ec, za_eye_visibility_leaf, stats, progress, pctx, &done, total);
    if (st != ZA_OK)
        return st;
    za_eye_back_sources();
    st = shadow_pass(s, opt, frames, area, &bud, stats, progress, pctx, &done, total);
    for (int l = 0; st == ZA_OK && opt->light_maps && l < s->n_lights; l++)
        if (light_objs[l].method == ZA_METHOD_IZB) { /* its layers held the receivers: drawn now */
            int d2 = 0;
            st = za_shadow_draw(&light_objs[l].buf, s, stats, NULL, NULL, &d2, 0);
            stats->leaves_planned += light_objs[l].buf.planned;
        }
    ec.leaves = 0;
    za_screen_memo(ZA_WALK_MEMO_REPLAY);
    if (st == ZA_OK)
        st = paint_pass(s, &ec, za_eye_paint_leaf, stats, progress, pctx, &done, total);
    za_screen_memo(ZA_WALK_MEMO_OFF);
    if (st != ZA_OK)
        return st;
    stats->leaves_eye = ec.leaves;
    for (int l = 0; l < s->n_lights; l++) {
        stats->soft_receivers += light_objs[l].soft.receivers;
        stats->soft_texels += light_objs[l].soft.texels;
    }
    frame_lights = s->n_lights;
    frame_shadow = opt->shadow;
    frame_maps = opt->light_maps;
    frame_ready = 1;
    return ZA_OK;
}

za_status za_resolve(za_scanline_sink sink, void *ctx)
{
    if (!frame_ready)
        return ZA_ERR_NO_PATCHES;
    return za_eye_resolve(&frame_eye, frame_lights, light_objs, sink, ctx);
}

za_status za_light_map_row(int light, int layer, int y, za_q16 *depth, za_q1_15 *alpha,
                           za_light_map_info *info)
{
    const za_light_buf *b;
    const uint32_t *row;
    if (!frame_ready || light < 0 || light >= frame_lights || layer < 0 || layer > 1 || y < 0 ||
        y >= ZA_LIGHT_SIZE || (light_objs[light].method == ZA_METHOD_IZB && !frame_maps))
        return ZA_ERR_RANGE;
    b = &light_objs[light].buf;
    if (y >= b->view.height) /* the alias-free test's view is smaller */
        return ZA_ERR_RANGE;
    row = (layer ? b->lower : b->upper) + y * ZA_LIGHT_SIZE;
    for (int x = 0; x < b->view.width; x++) {
        int32_t c = za_layer_code(row[x]);
        if (depth)
            depth[x] = c ? za_shadow_depth(b, c) : 0;
        /* fossum: the layer's visibility (8 bits to Q1.15); otherwise the
         * point-sampled coverage: 1 where the layer holds a surface */
        if (alpha)
            alpha[x] = !c ? 0 : frame_shadow == ZA_SHADOW_FOSSUM ? (za_q1_15)(((row[x] & ZA_TAG_BITS) * ZA_Q1_15_ONE + 127) / 255)
                                                               : ZA_Q1_15_ONE;
    }
    if (info) {
        info->width = b->view.width;
        info->height = b->view.height;
    }
    return ZA_OK;
}
