/* budget.c - subdivision depths within a leaf allowance (see budget.h). */
#include "budget.h"

#define OPEN 127 /* depth[p] of a patch not sized yet */

static uint64_t pow4(int c) { return (uint64_t)1 << (2 * c); }

/* Leaves an eye pass cuts walking a patch to depth d (za_subdiv_walk:
 * 4 leaves for each piece not culled at level d - 1, 1 at depth 0): at
 * level j those are the sizing's pieces there and, at most, every
 * descendant of the pieces it stopped at above.  The largest over the
 * depths up to d, so that it never decreases with d.  d <= limit + 1. */
static uint64_t walk_leaves(const za_sizing *z, int d)
{
    uint64_t worst = d < 0 ? 0 : 1, above = 0; /* above: descendants at level j of pieces stopped above */
    for (int j = 0; j < d; j++) {
        uint64_t w = 4 * (above + z->seen[j]);
        worst = w > worst ? w : worst;
        above = 4 * (above + z->stop[j]);
    }
    return worst;
}

za_status za_plan_depths(const za_view *v, const za_scene *s, int uniform, uint64_t allowance, int8_t *depth,
                         za_hbox *box, za_plan *out)
{
    uint64_t done = 0; /* leaves of the patches already sized */
    int c = 0;
    out->coarser = 0;
    out->first = -1;
    out->depth = 0;
    if ((uint64_t)s->n_patches > allowance)
        return ZA_ERR_BUDGET;
    /* the first level: every patch may reach it whatever it asks */
    while (c < ZA_SUBDIV_MAX_DEPTH && (uint64_t)s->n_patches * pow4(c + 1) <= allowance)
        c++;
    for (int p = 0; p < s->n_patches; p++)
        depth[p] = OPEN;
    for (;; c++) {
        uint64_t now = 0, next = 0; /* open patches: leaves stopped at c, bound at c + 1 */
        uint32_t n_open = 0;
        int first = -1;
        za_hbox open_box;
        za_hbox_clear(&open_box);
        for (int p = 0; p < s->n_patches; p++) {
            za_hpatch hp;
            za_hbox pb;
            za_sizing z;
            if (depth[p] != OPEN)
                continue;
            za_view_patch(v, &s->patches[p], &hp);
            za_hbox_clear(&pb);
            za_subdiv_size(v, &hp, c, box ? &pb : 0, &z);
            if (!z.open) { /* done: the depth it asks (a light: its leaves, at any cap >= c) */
                depth[p] = (int8_t)(uniform ? z.depth : z.leaves ? c : -1);
                done += uniform ? walk_leaves(&z, z.depth) : z.leaves;
                za_hbox_merge(box, &pb);
                continue;
            }
            n_open++;
            first = first < 0 ? p : first;
            now += uniform ? walk_leaves(&z, c) : z.leaves;
            next += uniform ? walk_leaves(&z, c + 1) : z.leaves + 3 * (uint64_t)z.open;
            za_hbox_merge(&open_box, &pb);
        }
        if (!n_open)
            break;
        if (done + next > allowance) { /* the open patches stop here */
            for (int p = 0; p < s->n_patches; p++)
                if (depth[p] == OPEN)
                    depth[p] = (int8_t)c;
            done += now;
            za_hbox_merge(box, &open_box);
            out->coarser = n_open;
            out->first = first;
            out->depth = c;
            break;
        }
    }
    out->leaves = done;
    return ZA_OK;
}
