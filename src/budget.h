/* budget.h - subdivision depths chosen before any leaf is cut, so that a
 * frame's work has a bound known in advance (ZA_MAX_LEAVES, see za_render).
 *
 * A view's patches are sized one level at a time: at level c every patch
 * still open is walked by za_subdiv_size down to c; a patch with no piece
 * left to split there is done (its depth is exactly the one an unlimited
 * sizing walk gives), the others stay open.  The sizing's counts per level
 * bound the leaves a pass cuts at any depth up to c + 1: an eye pass's
 * uniform walk (4 for each piece not culled one level up, never decreasing
 * with depth, at most 4^depth), or exactly a light build's adaptive walk
 * (the pieces it stopped at; at c + 1 at most 3 more for each open one).
 * Before level c + 1, when its bound for the open patches would exceed the
 * allowance, every open patch stops at c.  The bound at c was checked at
 * c - 1, so the stopped depths always fit; the first level is the deepest
 * at which every patch fits whatever it asks (n * 4^c leaves), so a scene
 * within the budget pays one sizing walk a patch, or a few.
 */
#ifndef ZA_BUDGET_H
#define ZA_BUDGET_H

#include "subdivide.h"

typedef struct {
    uint64_t leaves;  /* planned leaves of one pass over the view */
    uint32_t coarser; /* patches stopped short of the depth they asked */
    int first;        /* the first of them (patch index), -1 when none */
    int depth;        /* the depth they were given */
} za_plan;

/* Depths of every patch of s in view v for passes of at most `allowance`
 * leaves each.  uniform: the eye's passes (za_subdiv_walk to depth[p]);
 * otherwise a light build (za_subdiv_walk_adaptive with cap depth[p]).
 * depth[p] is -1 where nothing is visible.  When box is not NULL it grows
 * as za_subdiv_size's does.  ZA_ERR_BUDGET when the allowance is below one
 * leaf a patch. */
za_status za_plan_depths(const za_view *v, const za_scene *s, int uniform, uint64_t allowance, int8_t *depth,
                         za_hbox *box, za_plan *out);

#endif
