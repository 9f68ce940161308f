/* subdivide.h - Catmull's subdivision of bicubic Bezier patches in
 * homogeneous integer coordinates, with adds and shifts only.
 *
 * One split halves a patch in u (each row, de Casteljau at t = 1/2) and then
 * each half in v (each column), giving four quadrants.  Each midpoint is
 * (a + b) >> 1, a floor: with control points that are multiples of 2^(6d)
 * the first d levels are exact; otherwise every coordinate after d levels
 * lies within [exact - 3d, exact] LSB (each of the 3 nested midpoints of a
 * curve split adds at most 1/2 LSB of floor error, once for u and once for
 * v).  The split is a function of the control points only and symmetric in
 * the curve's direction, so children and neighbouring patches share their
 * common boundary control points bit for bit.
 *
 * Pieces: the light buffers' walk here splits each branch until its piece
 * falls within a 2x2-pixel square; the eye's walk is screen_walk.h's.  The
 * depth is capped at ZA_SUBDIV_MAX_DEPTH, 16: a floor seen from just above
 * needs 2^15 pieces across where it leaves the view (a build may lower it:
 * make fuzz uses 6 to bound one frame's work).
 */
#ifndef ZA_SUBDIVIDE_H
#define ZA_SUBDIVIDE_H

#include "formats.h"
#include "view.h"

#ifndef ZA_SUBDIV_MAX_DEPTH
#define ZA_SUBDIV_MAX_DEPTH 16
#endif
#define ZA_LEAF_PX 2                    /* a leaf falls within a 2x2-pixel square (an eye leaf where flat: 3x3, screen_walk.c) */

/* Split each row of a 4x4 array (index r*4 + c) at u = 1/2. */
void za_split_u(const int32_t in[16], int32_t lo[16], int32_t hi[16]);
/* Split each column at v = 1/2. */
void za_split_v(const int32_t in[16], int32_t lo[16], int32_t hi[16]);
/* Quadrants: q[0] = (u low, v low), q[1] = (u high, v low),
 *            q[2] = (u low, v high), q[3] = (u high, v high). */
void za_split4(const za_hpatch *p, za_hpatch q[4]);
/* The box of p's 16 control points (its convex hull's), per coordinate. */
void za_hull_box(const za_hpatch *p, int32_t lo[3], int32_t hi[3]);
/* The same for za_split4's four quadrants: q[i]'s box in lo[i], hi[i]. */
void za_hull_box4(const za_hpatch q[4], int32_t lo[4][3], int32_t hi[4][3]);

/* Control-point indices of a piece's corners P00, P03, P33, P30 (the
 * corners lie on the surface), in the order of za_leaf's quad. */
extern const int za_corner_index[4];

#define ZA_LEAF_MAX_VERTS 128 /* vertices of a leaf's outline (screen_walk.h) */

typedef struct {
    const za_hpatch *hp; /* the leaf's control points */
    int32_t sx[4], sy[4]; /* corners P00, P03, P33, P30 (a closed quad), Q24.7 pixels */
    int n;                /* its outline, n vertices (the corners among them), Q24.7 pixels: */
    const int32_t *px, *py; /* the quad itself (n = 4) from the walk here */
    int depth;
} za_leaf;

typedef void (*za_leaf_fn)(void *ctx, const za_leaf *leaf);

/* Depth slope of a leaf on screen: the larger over its two triangles
 * (P00 P03 P33, P00 P33 P30) of |dz/dx| + |dz/dy| per pixel, for the corner
 * values z[4] in the quad's order; -1 when both triangles are degenerate. */
int64_t za_leaf_slope(const za_leaf *l, const int32_t z[4]);

/* Box of homogeneous coordinates (x, y, w), inclusive. */
typedef struct {
    int32_t lo[3], hi[3];
    int empty;
} za_hbox;

void za_hbox_clear(za_hbox *b);
/* b grows to contain p's control points (nothing when b is NULL). */
void za_hbox_add(za_hbox *b, const za_hpatch *p);
/* b grows to contain o (nothing when b is NULL). */
void za_hbox_merge(za_hbox *b, const za_hbox *o);

/* The sizing walk of a patch in view v, down to level `limit` at most
 * (<= ZA_SUBDIV_MAX_DEPTH): each branch stops where its piece falls within
 * ZA_LEAF_PX pixels or at the limit, as za_subdiv_walk_adaptive's with cap
 * `limit`.  When box is not NULL it grows to contain the control points of
 * every visible piece it stopped at: a bound on what the view sees. */
typedef struct {
    int depth;       /* deepest level of a visible piece, -1 when nothing is visible */
    uint32_t leaves; /* pieces it stopped at: the adaptive walk's leaves with cap `limit` */
    uint32_t open;   /* of them, pieces at the limit that would split further */
} za_sizing;
void za_subdiv_size(const za_view *v, const za_hpatch *p, int limit, za_hbox *box, za_sizing *out);

/* Split adaptively: each branch stops as soon as it falls within
 * ZA_LEAF_PX pixels or at depth `cap` (nothing when cap < 0).  Neighbouring
 * leaves may then meet at T-junctions, leaving slivers far thinner than a
 * pixel: harmless for point-sampled depth buffers, not for exact coverage. */
void za_subdiv_walk_adaptive(const za_view *v, const za_hpatch *p, int cap, za_leaf_fn fn, void *ctx,
                             uint32_t *dropped);

/* Both in one walk, its pieces within piece_px pixels instead of
 * ZA_LEAF_PX: za_subdiv_walk_adaptive's leaves cut (fn may be NULL) and,
 * in *out (and box), za_subdiv_size's sizing with limit `cap` (the two
 * above are it with ZA_LEAF_PX; the drawn light buffers' pieces are
 * within ZA_DRAWN_PIECE_TEXELS, shadow_pass.h). */
void za_subdiv_walk_px(const za_view *v, const za_hpatch *p, int cap, int piece_px, za_leaf_fn fn, void *ctx,
                       uint32_t *dropped, za_hbox *box, za_sizing *out);

/* A guess, without a walk, at the depth za_subdiv_walk_px's pieces of p
 * (within piece_px pixels) reach: the levels that halve its hull's
 * projected box to piece_px (0 outside the view, ZA_SUBDIV_MAX_DEPTH
 * across the near plane).  Curved or foreshortened patches may need more
 * or fewer; a planner takes it as a hint only. */
int za_subdiv_depth_guess(const za_view *v, const za_hpatch *p, int piece_px);

/* Whether the hull of p's control points lies outside view v. */
int za_piece_culled(const za_view *v, const za_hpatch *p);
/* The same with p's za_hull_box already found (lo, hi). */
int za_piece_culled_box(const za_view *v, const za_hpatch *p, const int32_t lo[3], const int32_t hi[3]);

/* Q16.16 pixels to Q24.7, rounded to nearest. */
static inline int32_t za_to_subpx(int64_t q16) { return (int32_t)za_round_shift64(q16, 16 - ZA_SUBPX_BITS); }

/* A point of a piece in Q24.7 pixels (rounded to nearest), its Q16.16
 * projection in *px, *py; 0 when it is not in front of the near plane or
 * lies beyond 2^20 pixels (where Q24.7 arithmetic would not fit).  Inline:
 * both walks' leaves call it for every corner. */
#define ZA_CORNER_MAX ((int64_t)1 << 36)
static inline int za_piece_vertex(const za_view *v, int32_t x, int32_t y, int32_t w, int64_t *px, int64_t *py,
                                  int32_t *sx, int32_t *sy)
{
    if (w <= v->w_near)
        return 0;
    za_view_project(v, x, y, w, px, py);
    if (*px < -ZA_CORNER_MAX || *px > ZA_CORNER_MAX || *py < -ZA_CORNER_MAX || *py > ZA_CORNER_MAX)
        return 0;
    *sx = za_to_subpx(*px);
    *sy = za_to_subpx(*py);
    return 1;
}

#endif
