/* render.c - one frame: light buffers, then the eye's two passes. */
#include <string.h>

#include "eye_pass.h"
#include "shadow_pass.h"

static za_view frame_eye;
static int frame_lights;
static int frame_ready;
static int8_t patch_depth[ZA_MAX_PATCHES]; /* eye subdivision depth per patch, -1 hidden */

void za_options_default(za_options *o) { o->bias = ZA_BIAS_TAN; }

/* Until soft shadows land, every light shades and shadows as a point at its
 * centre (a segment's midpoint). */
static za_vec3 light_centre(const za_light *l)
{
    za_vec3 c = l->pos;
    if (l->kind == ZA_LIGHT_SEGMENT) {
        c.x = (za_q16)(((int64_t)l->pos.x + l->end.x) / 2);
        c.y = (za_q16)(((int64_t)l->pos.y + l->end.y) / 2);
        c.z = (za_q16)(((int64_t)l->pos.z + l->end.z) / 2);
    }
    return c;
}

static void paint_pass(const za_scene *s, za_eye_ctx *ec, za_leaf_fn fn, za_stats *st,
                       za_progress_fn progress, void *pctx, int *done, int total)
{
    for (int p = 0; p < s->n_patches; p++) {
        za_hpatch hp;
        za_view_patch(&frame_eye, &s->patches[p], &hp);
        ec->kd = &s->patches[p].kd;
        ec->patch = p;
        za_subdiv_walk(&frame_eye, &hp, patch_depth[p], fn, ec, &st->dropped);
        if (progress)
            progress(pctx, ZA_PHASE_PAINT, ++*done, total);
    }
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

za_status za_render(const za_scene *s, const za_options *opt, za_progress_fn progress,
                    void *pctx, za_stats *stats)
{
    za_stats local;
    za_status st;
    za_vec3 centre[ZA_MAX_LIGHTS], seen[8];
    za_hbox box;
    za_shade_ctx shade;
    za_eye_ctx ec;
    int done = 0, total, n_seen;
    if (!stats)
        stats = &local;
    memset(stats, 0, sizeof *stats);
    frame_ready = 0;
    if (s->n_patches <= 0)
        return ZA_ERR_NO_PATCHES;
    st = za_view_camera(&frame_eye, s);
    if (st != ZA_OK)
        return st;
    /* eye depths first: they also bound what the eye sees, which the
     * light frusta are fitted to */
    za_hbox_clear(&box);
    for (int p = 0; p < s->n_patches; p++) {
        za_hpatch hp;
        int d;
        za_view_patch(&frame_eye, &s->patches[p], &hp);
        d = za_subdiv_depth(&frame_eye, &hp, &box);
        patch_depth[p] = (int8_t)d;
        if (d > stats->max_depth)
            stats->max_depth = d;
    }
    n_seen = seen_corners(s, &box, seen);
    total = s->n_lights * s->n_patches;
    for (int l = 0; l < s->n_lights; l++) {
        centre[l] = light_centre(&s->lights[l]);
        st = za_shadow_build(l, s, &centre[l], seen, n_seen, stats, progress, pctx, &done, total);
        if (st != ZA_OK)
            return st;
    }
    za_shade_setup(&shade, s, &frame_eye, opt->bias, centre);
    za_eye_clear(s->width, s->height);
    ec.eye = &frame_eye;
    ec.shade = &shade;
    ec.n_lights = s->n_lights;
    ec.leaves = 0;
    done = 0;
    total = 2 * s->n_patches;
    paint_pass(s, &ec, za_eye_visibility_leaf, stats, progress, pctx, &done, total);
    ec.leaves = 0;
    paint_pass(s, &ec, za_eye_paint_leaf, stats, progress, pctx, &done, total);
    stats->leaves_eye = ec.leaves;
    frame_lights = s->n_lights;
    frame_ready = 1;
    return ZA_OK;
}

za_status za_resolve(za_scanline_sink sink, void *ctx)
{
    if (!frame_ready)
        return ZA_ERR_NO_PATCHES;
    return za_eye_resolve(&frame_eye, frame_lights, sink, ctx);
}

za_status za_light_map_row(int light, int y, za_q16 *out, za_light_map_info *info)
{
    const za_q16 *row;
    if (!frame_ready || light < 0 || light >= frame_lights || y < 0 || y >= ZA_LIGHT_SIZE)
        return ZA_ERR_RANGE;
    row = za_shadow_row(light, y);
    for (int x = 0; x < ZA_LIGHT_SIZE; x++)
        out[x] = row[x] == ZA_DEPTH_EMPTY ? 0 : row[x];
    if (info) {
        info->width = ZA_LIGHT_SIZE;
        info->height = ZA_LIGHT_SIZE;
    }
    return ZA_OK;
}
