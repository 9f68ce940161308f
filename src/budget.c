/* budget.c - subdivision depths within a leaf allowance (see budget.h). */
#include "budget.h"

#define OPEN 127 /* depth[p] of a patch not sized yet */

static uint64_t pow4(int c) { return (uint64_t)1 << (2 * c); }

/* The eye: every patch's bound once; sum[c]: the bounds with cap c (or
 * the depth asked, when less). */
static void plan_eye(const za_view *v, const za_scene *s, uint64_t allowance, int8_t *depth, za_hbox *box,
                     za_plan *out)
{
    uint64_t sum[ZA_SUBDIV_MAX_DEPTH + 1] = {0};
    int c = ZA_SUBDIV_MAX_DEPTH;
    for (int p = 0; p < s->n_patches; p++) {
        za_hpatch hp;
        za_screen_bound b;
        za_view_patch(v, &s->patches[p], &hp);
        za_screen_bound_patch(v, &hp, box, &b);
        depth[p] = (int8_t)b.depth;
        for (int k = 0; k <= ZA_SUBDIV_MAX_DEPTH; k++)
            sum[k] += b.leaves[za_max32(0, za_min32(k, b.depth))];
    }
    while (c > 0 && sum[c] > allowance) /* sum[0] <= one leaf a patch <= allowance */
        c--;
    for (int p = 0; p < s->n_patches; p++)
        if (depth[p] > c) {
            out->first = out->coarser++ ? out->first : p;
            depth[p] = (int8_t)c;
        }
    out->depth = out->coarser ? c : 0;
    out->leaves = sum[c];
}

int za_plan_first_level(int n_patches, uint64_t allowance)
{
    int c = 0;
    while (c < ZA_SUBDIV_MAX_DEPTH && (uint64_t)n_patches * pow4(c + 1) <= allowance)
        c++;
    return c;
}

za_status za_plan_depths(const za_view *v, const za_scene *s, uint64_t allowance, int8_t *depth, za_hbox *box,
                         za_plan *out)
{
    out->coarser = 0;
    out->first = -1;
    out->depth = 0;
    if ((uint64_t)s->n_patches > allowance)
        return ZA_ERR_BUDGET;
    plan_eye(v, s, allowance, depth, box, out);
    return ZA_OK;
}

za_status za_plan_light(const za_view *v, const za_scene *s, int piece_px, uint64_t allowance, int8_t *depth,
                        za_plan *out)
{
    uint64_t done = 0; /* leaves of the patches already sized */
    int c = 0;
    out->coarser = 0;
    out->first = -1;
    out->depth = 0;
    if ((uint64_t)s->n_patches > allowance)
        return ZA_ERR_BUDGET;
    c = za_plan_first_level(s->n_patches, allowance);
    for (int p = 0; p < s->n_patches; p++)
        depth[p] = OPEN;
    for (;; c++) {
        uint64_t now = 0, next = 0; /* open patches: leaves stopped at c, bound at c + 1 */
        uint32_t n_open = 0;
        int first = -1;
        for (int p = 0; p < s->n_patches; p++) {
            za_hpatch hp;
            za_sizing z;
            if (depth[p] != OPEN)
                continue;
            za_view_patch(v, &s->patches[p], &hp);
            za_subdiv_walk_px(v, &hp, c, piece_px, NULL, NULL, NULL, NULL, &z);
            if (!z.open) { /* done: its leaves, at any cap >= c */
                depth[p] = (int8_t)(z.leaves ? c : -1);
                done += z.leaves;
                continue;
            }
            n_open++;
            first = first < 0 ? p : first;
            now += z.leaves;
            next += z.leaves + 3 * (uint64_t)z.open;
        }
        if (!n_open)
            break;
        if (done + next > allowance) { /* the open patches stop here */
            for (int p = 0; p < s->n_patches; p++)
                if (depth[p] == OPEN)
                    depth[p] = (int8_t)c;
            done += now;
            out->coarser = n_open;
            out->first = first;
            out->depth = c;
            break;
        }
    }
    out->leaves = done;
    return ZA_OK;
}

void za_plan_note(za_stats *st, const za_plan *pl, int view, uint64_t passes)
{
    st->leaves_planned += pl->leaves * passes;
    if (!pl->coarser)
        return;
    if (!st->coarser) {
        st->coarser_patch = pl->first;
        st->coarser_depth = pl->depth;
        st->coarser_light = view;
    }
    st->coarser += pl->coarser;
}
