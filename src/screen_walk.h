/* screen_walk.h - the eye's subdivision: pieces sized by where they are on
 * screen, watertight by construction, and an a priori bound on their count.
 *
 * Edges first.  A piece's four boundary curves (their 4 control points
 * each, which Catmull's split gives bit for bit alike to both pieces
 * sharing a curve, in either direction) are each tessellated on their own:
 * a curve is halved while its control points' projected box is wider or
 * taller than 3 pixels, than ZA_LEAF_PX pixels when their depths spread
 * over 1/128 of the least (foreshortened, or bulging towards the eye) or
 * the curve bends in space (over 2^-16 of its depth off its chord), or
 * than 1 pixel when it is bent on screen (where it crosses a silhouette),
 * or while it reaches behind the near
 * plane, down to ZA_SUBDIV_MAX_DEPTH halvings from its patch's edge, and
 * the ends of the final sub-curves are its polyline.  The decision depends
 * on the curve and the view only.
 *
 * Pieces.  A piece is halved in u (the two boundary curves along u) only
 * when both of those curves are themselves halved (or collapsed to one
 * point, a pole, whose halves are that same point), in v likewise, in both
 * when both hold, at most `cap` times in each direction; otherwise it is a
 * leaf, drawn as the polygon of its four polylines.  A split thus only ever
 * puts a vertex on a curve where the curve's own tessellation has one, so
 * the piece on the other side of the curve, however coarse, draws exactly
 * the same points: neighbours at any levels meet on the same segments and
 * coverage sums to exactly 1 inside a surface, across patches too when they
 * share their edges bit for bit.  Pieces end with at least one curve of
 * each pair within 3 pixels: about pixel-sized where they lie,
 * however far.  The interior control points only bound what is culled.
 *
 * A leaf of more than ZA_LEAF_MAX_VERTS vertices (a piece too coarse for
 * its curves, when the cap stops a patch early) or with a vertex behind the
 * near plane is dropped, as is one outside the view.
 *
 * The bound (za_screen_bound).  A sub-curve over a fraction h of a piece's
 * parameter range has control points within 3 h D of each other, D the
 * largest difference of neighbouring control points along that direction
 * (the blossom is affine in each argument with that slope); through the
 * projection x / w that is 3 h (D_g + S/2 D_w) / w_min on screen, with
 * g = w (px - centre of the piece's projected box) and S that box's size
 * (both linear in the homogeneous coordinates), plus the rounding of the
 * midpoints (<= 3 LSB a level, ZA_SUBDIV_MAX_DEPTH levels), against the
 * bent curves' 1 pixel (any curve may be bent).  So below a
 * piece its curves split at most k_u levels in u and k_v in v, and the
 * leaves that meet it are at most 2^k_u 2^k_v: dyadic rectangles of
 * the piece's parameter square, none smaller than that.  The bound walks
 * a patch by quadrants down to pieces whose bound is at most
 * BOUND_LEAVES (or BOUND_LEVELS deep) and sums their bounds for every cap:
 * a few nodes for a thousand leaves, no leaf cut or counted.  A culled
 * piece counts 1 (a coarser leaf may reach over it); the walk's own pieces
 * inside it are taken as culled too, though reached through other orders
 * of u and v splits their points may differ by the midpoints' rounding.
 */
#ifndef ZA_SCREEN_WALK_H
#define ZA_SCREEN_WALK_H

#include "subdivide.h"

/* Walk patch p in the eye view v, at most `cap` splits each way (nothing
 * when cap < 0), calling fn for each leaf that touches the view. */
void za_screen_walk(const za_view *v, const za_hpatch *p, int cap, za_leaf_fn fn, void *ctx, uint32_t *dropped);

/* The memo: a frame walks its patches twice alike (visibility, then
 * paint), so the first walk may record its decisions (which pieces are
 * culled, which split which way, which leaf sides split: 3 to 8 bits a
 * piece) and the second replay them instead of deciding again, with the
 * same leaves bit for bit.  za_screen_memo(ZA_WALK_MEMO_RECORD) before the
 * first walk's patches, (ZA_WALK_MEMO_REPLAY) before the second's, the
 * same patches with the same caps in the same order, and (OFF) after.
 * Patches that do not fit in ZA_WALK_MEMO_BYTES, and every patch after
 * them, are walked again in full; so is every patch from one whose key
 * (its control points and cap) differs from the recording's. */
enum { ZA_WALK_MEMO_OFF, ZA_WALK_MEMO_RECORD, ZA_WALK_MEMO_REPLAY };
#ifndef ZA_WALK_MEMO_BYTES
#define ZA_WALK_MEMO_BYTES (256 * 1024) /* static; any size >= 64 (a patch needs its 4-byte key and more) */
#endif
#if ZA_WALK_MEMO_BYTES < 64
#error "ZA_WALK_MEMO_BYTES must be at least 64"
#endif
void za_screen_memo(int mode);

/* A priori bound on za_screen_walk's leaves for patch p. */
typedef struct {
    uint64_t leaves[ZA_SUBDIV_MAX_DEPTH + 1]; /* at most this many leaves with cap c (<= 4^c) */
    int depth; /* no piece splits beyond it: cap depth walks as an unlimited cap; -1 nothing visible */
} za_screen_bound;

/* The bound; box, when not NULL, grows to contain the control points of
 * the visible pieces it stopped at (a bound on what the view sees). */
void za_screen_bound_patch(const za_view *v, const za_hpatch *p, za_hbox *box, za_screen_bound *out);

#endif
