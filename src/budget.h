/* budget.h - subdivision depths chosen before any leaf is cut, so that a
 * frame's work has a bound known in advance (ZA_MAX_LEAVES, see za_render).
 *
 * The eye: each patch's za_screen_bound gives, without cutting a leaf, a
 * bound on its walk's leaves for every cap and the depth beyond which it
 * never splits (the depth it asks).  When the bounds at the depths asked
 * fit the allowance, every patch gets its depth; else the patches asking
 * more than c get c, the deepest c whose total bound fits (at c = 0 a patch
 * is one leaf, so some c always fits).  One bound walk a patch.
 *
 * A light: its patches are sized one level at a time: at level c every
 * patch still open is walked by za_subdiv_walk_px (pieces within the
 * light's piece size: ZA_DRAWN_PIECE_TEXELS for drawn layers, ZA_LEAF_PX
 * for the alias-free test) down to c, counting exactly the leaves its
 * drawing walk cuts with cap c; a patch with
 * no piece left to split there is done (its depth is exactly the one an
 * unlimited walk gives), the others stay open.  Before level c + 1, when
 * the open patches' leaves there (at most 3 more for each piece that would
 * split) would exceed the allowance, every open patch stops at c.  The
 * first level is the deepest at which every patch fits whatever it asks
 * (n * 4^c leaves), so a scene within the budget pays one sizing walk a
 * patch, or a few.
 */
#ifndef ZA_BUDGET_H
#define ZA_BUDGET_H

#include "screen_walk.h"

typedef struct {
    uint64_t leaves;  /* planned leaves of one pass over the view (a bound on them) */
    uint32_t coarser; /* patches stopped short of the depth they asked */
    int first;        /* the first of them (patch index), -1 when none */
    int depth;        /* the depth they were given */
} za_plan;

/* A light build's first level: the deepest at which every one of n_patches
 * patches may cut 4^level leaves within `allowance`, whatever it asks
 * (0 when the allowance is below 4 leaves a patch). */
int za_plan_first_level(int n_patches, uint64_t allowance);

/* Depths of every patch of s in view v for the eye's passes
 * (za_screen_walk with cap depth[p]) of at most `allowance` leaves each.
 * depth[p] is -1 where nothing is visible.  When box is not NULL it grows
 * as the sizing walks' boxes do.  ZA_ERR_BUDGET when the allowance is below
 * one leaf a patch. */
za_status za_plan_depths(const za_view *v, const za_scene *s, uint64_t allowance, int8_t *depth, za_hbox *box,
                         za_plan *out);

/* A light build's depths for passes of at most `allowance` leaves, its
 * pieces within piece_px texels (za_subdiv_walk_px with cap depth[p]);
 * depth[p] and ZA_ERR_BUDGET as for za_plan_depths. */
za_status za_plan_light(const za_view *v, const za_scene *s, int piece_px, uint64_t allowance, int8_t *depth,
                        za_plan *out);

/* A plan into the frame's statistics: its leaves for `passes` walks, and
 * its coarser patches (the first one's view: a light's index, -1 the eye). */
void za_plan_note(za_stats *st, const za_plan *pl, int view, uint64_t passes);

#endif
