/* eye_pass.h - the eye's z and alpha buffers, the paint, and the resolve.
 *
 * Buffers, per pixel (28 bytes, 7 MiB at 512x512):
 *   zf  uint32  front layer: depth in the top 24 bits (Q0.24 of the view's
 *               [w_lo, w_hi]), then a 7-bit tag of its first piece's patch
 *               and 1 bit of that piece's orientation on screen
 *   zb  uint16  back layer depth, Q0.16 of the same range
 *   tf, tb uint16  each layer's same-surface tolerance, Q0.16: the largest
 *               of its pieces' (a piece matches a layer within the larger
 *               of its own and the layer's, in both passes)
 *   flo, fhi uint16  the front layer's depths: its pieces' corners' least
 *               and greatest, Q0.16 (another patch's piece joins it only
 *               where they meet, below)
 *   af  Q1.15   front layer coverage (sum of its pieces' areas, saturating at 2)
 *   ab  Q1.15   back layer coverage
 *   fo  uint16  front layer's orientations on screen (formats.h): its
 *               coverage by pieces of orientation 1, and the orientation
 *               of the piece the surface was recorded from
 *   fp  uint16  front layer's sheets (formats.h): the coverage of its first
 *               piece's patch's pieces facing either way on screen
 *   rgb Q3.13   x3, linear colour, premultiplied, accumulated in the paint
 * and the pixel's surface at its centre, for the shadow pass (10 bytes,
 * 2.5 MiB at 512x512; formats.h):
 *   sd  uint32  its depth code (Q0.32 of [w_lo, w_hi], 24 bits kept), its own
 *               patch (the front tag's is the layer's first piece's) and whether
 *               its piece holds the centre
 *   sn  uint32  its normal (octahedral) and the pixel's back source
 *   fc  uint16  0, or when the surface is the back layer's, the front
 *               layer's depth at the centre (Q0.16, >= 1: the image's Z)
 * The surface is the front layer's piece that holds the pixel centre (its
 * triangle's plane there); when none does (the front covers only part of
 * the pixel), the back layer's piece of another patch that holds it (the
 * floor beside a panel's edge, where the panel may cover a sliver: its
 * shadow is the floor's there, not the next pixel's); when neither does, the front
 * layer's first piece, its nearest point to the centre taken along the
 * pixel's ray.  Its normal there is the piece's corners' normals with that
 * point's screen weights in its triangle (shade.h; a planar patch's pieces
 * all take the patch's one normal).  (A back piece holding the centre
 * pushed out by a nearer back piece that does not keeps its record: the
 * centre still shows it; until a piece of the new back layer that holds
 * the centre, nearer, takes it.  Likewise a front piece holding the centre
 * pushed to the back by a nearer piece that misses it, of any patch: a
 * fold's near sheet behind a sliver of its own.)
 *
 * The shadow pass (shadow_pixels.c) gives each light's lit and vis for the
 * surface of every pixel.  The layer the surface is not of (at a
 * silhouette) takes them from the pixel's back source: the neighbouring
 * pixel (of 8) whose surface's layer (za_eye_front_code) is nearest in
 * depth to that layer, when nearer than this pixel's own (the surface
 * behind a silhouette is seen in front one pixel further out), else the
 * pixel itself.  An approximation: one pixel off, for the layer that
 * misses the centre.
 *
 * Two passes over the same pieces (the same subdivision, bit for bit):
 *  1. visibility: each piece (its outline's exact area coverage) adds to
 *     the layer of the pixel whose depth it matches (|depth - layer| <= the
 *     larger of the piece's and the layer's tolerance, a piece's being its
 *     depth slope over 4 pixels + 1/4096 of the range, a quarter more for
 *     a piece wide along its slope of the layer's first piece's patch
 *     (screen_walk.c's 3-pixel pieces): the same surface); a nearer
 *     surface pushes the front layer to the back, a farther one lands in the
 *     back layer or is hidden.  A piece of another patch than the front's
 *     first piece's joins the front only where its depths (its corners'
 *     least to greatest) and the front pieces' meet, within the lesser
 *     tolerance: patches meet at a seam, faces at a crease, a wall's foot
 *     the floor, but a surface seen just past a contour (the teapot's lid
 *     beyond its rim) does not, though the contour's slivers, planes all but
 *     edge-on, have a slope that takes in anything behind them.  The paint
 *     takes such a piece as the front's where its depth lies within the
 *     front's.  A farther piece of the front layer's own
 *     patch that faces the other way on screen is the far side of a fold
 *     (a silhouette of that patch) and is hidden: it must not push a third
 *     surface (say a floor behind the silhouette) out of the back layer.
 *     Known limit: where a hidden face meets a visible one at an edge (the
 *     back face of a box) and is seen edge-on, its pieces fall within the
 *     tolerance and blend into the edge pixels of the visible face.
 *  2. paint: each piece matching a final layer adds its patch's colour at
 *     the pixel (from its lights' lit values there, shade.h) * weight, with
 *     weight = coverage / max(1, af) in the front and
 *     coverage * (1 - min(1, af)) / max(1, ab) in the back.
 * So a pixel resolves to front over back over nothing, with
 * alpha = af' + (1 - af') * ab' (af' = min(1, af)): silhouettes are
 * antialiased against the background and against other surfaces.  The
 * visibility channels weigh the layers so too, but without a fold's far
 * side in af', which at a contour covers the same part of the pixel again:
 * af less the lesser of the coverages of the first piece's patch's two
 * sheets (fp), and where the front's pieces still overlap (af > 1) over a
 * back layer, at most the coverage of those facing the way its surface's
 * piece faces on screen (fo).  (The colours still weigh by af: a known
 * limit.)
 *
 * The store: the visibility pass keeps each piece's depth code, tolerance
 * and cells' coverage (12 bytes + 2 a cell of its box, in a static
 * ZA_EYE_STORE_BYTES), and the paint reads them back per patch
 * (za_eye_paint_stored) instead of walking the pieces again: the same
 * numbers, so the same image.  When they do not all fit (or a cell's
 * coverage is 2.0, a fold, beyond 16 bits) the paint walks every patch
 * again as before.
 */
#ifndef ZA_EYE_PASS_H
#define ZA_EYE_PASS_H

#include "light.h"
#include "shade.h"
#include "subdivide.h"

#ifndef ZA_EYE_STORE_BYTES
#define ZA_EYE_STORE_BYTES (6 * 1024 * 1024) /* static; too small costs the second walk only */
#endif
#if ZA_EYE_STORE_BYTES < 2 || ZA_EYE_STORE_BYTES > 0x7FFFFFFF
#error "ZA_EYE_STORE_BYTES must be in [2, 2^31)"
#endif

/* A piece's same-surface tolerance (above): its depth slope over
 * ZA_SAME_SURFACE_PX pixels plus ZA_SAME_SURFACE_EPS (1/4096 of the depth
 * range, Q0.32 codes). */
#define ZA_SAME_SURFACE_EPS ((uint32_t)1 << 20)
#define ZA_SAME_SURFACE_PX 4

/* Per-paint state shared with the leaf callbacks. */
typedef struct {
    const za_view *eye;
    za_shade_patch shade; /* the current patch's constants (paint) */
    int patch;            /* the current patch's index */
    uint32_t plane_sn;    /* a planar patch's one normal for all its pieces (octahedral, za_eye_plane_normal); 0: per piece */
    int n_lights;
    const za_light_obj *lights; /* n_lights of them (paint) */
    uint32_t leaves;
} za_eye_ctx;

/* A pixel's surface: world point (Q16.16), unit normal facing the
 * eye (Q2.30), patch index modulo 128. */
typedef struct {
    za_vec3 p;
    za_q2_30 n[3];
    int patch;
} za_surface;

void za_eye_clear(int width, int height);
/* Leaf callbacks for za_screen_walk (ctx is a za_eye_ctx). */
void za_eye_visibility_leaf(void *ctx, const za_leaf *l);
void za_eye_paint_leaf(void *ctx, const za_leaf *l);
/* Paint patch ctx->patch's pieces from the store, when it holds every
 * piece of the visibility pass; returns 0 (nothing painted) when not:
 * then walk the patch with za_eye_paint_leaf. */
int za_eye_paint_stored(za_eye_ctx *e);

/* A planar patch's normal (hp in the eye's view; its mid-edge tangents,
 * turned to the eye: one side of a plane faces the eye everywhere), as the
 * octahedral code eye_sn keeps; 0 when it has none. */
uint32_t za_eye_plane_normal(const za_view *eye, const za_hpatch *hp);
/* For the tests: use at most `bytes` of the store from the next frame on
 * (ZA_EYE_STORE_BYTES at most, the default), and whether the last
 * visibility pass's pieces all fit. */
void za_eye_store_limit(uint32_t bytes);
int za_eye_store_held(void);

/* Coverage of the front layer at (x, y), Q1.15 (for the tests). */
za_q1_15 za_eye_front_coverage(int x, int y);

/* After the visibility pass: each silhouette pixel's back source (the
 * pixel standing for its layer that its surface is not of). */
void za_eye_back_sources(void);
/* The image's size. */
void za_eye_size(int *width, int *height);
/* Row y's columns [*lo, *hi) that the visibility pass's pieces reached
 * (*lo = *hi: none): no pixel of the row outside them shows a surface. */
void za_eye_row_span(int y, int *lo, int *hi);
/* The buffers zf, af, sd, fc above (index y * ZA_MAX_W + x), eye_pass.c's:
 * read-only elsewhere, through the inline accessors below, which the
 * shadow and soft passes call for every pixel and its neighbours. */
extern uint32_t za_eye_zf[], za_eye_sd[];
extern za_q1_15 za_eye_af[];
extern uint16_t za_eye_fc[];
/* Whether pixel i's surface is the back layer's; whether its piece holds
 * the centre; its patch (the front tag's patch bits, or the surface's when
 * that is the back layer's). */
static inline int za_eye_back_at(size_t i) { return za_eye_fc[i] != 0; }
static inline int za_eye_held_at(size_t i) { return (int)(za_eye_sd[i] & ZA_SD_HELD); }
static inline uint32_t za_eye_patch_at(size_t i)
{
    return za_eye_back_at(i) ? za_eye_sd[i] & ZA_SD_PATCH : za_eye_zf[i] & ZA_TAG_PATCH;
}
/* The patch bits of pixel (x, y)'s front layer tag (formats.h), or its
 * surface's patch when that is the back layer's; UINT32_MAX where nothing
 * is seen. */
static inline uint32_t za_eye_patch_tag(int x, int y)
{
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    return za_eye_af[i] ? za_eye_patch_at(i) : UINT32_MAX;
}
/* Pixel i's surface's own patch bits (formats.h: not the front tag's,
 * which are its layer's first piece's) and its depth code. */
static inline uint32_t za_eye_surface_patch(size_t i) { return za_eye_sd[i] & ZA_SD_PATCH; }
static inline uint32_t za_eye_surface_code(size_t i) { return za_eye_sd[i] & ZA_SD_CODE; }
/* Whether the piece of pixel (x, y)'s surface holds its centre (else it is
 * a silhouette pixel), and the front layer's depth code (formats.h), or
 * its surface's when that is the back layer's. */
static inline int za_eye_centre_held(int x, int y) { return za_eye_held_at((size_t)y * ZA_MAX_W + (size_t)x); }
uint32_t za_eye_front_code(int x, int y);
/* Whether depth code `code` (formats.h) is within pixel (x, y)'s front
 * layer's same-surface tolerance of its depth, as a piece joins it. */
int za_eye_in_front_layer(int x, int y, uint32_t code);
/* The surface of pixel (x, y) (above); 0 when nothing is seen there or the
 * surface has no normal. */
int za_eye_surface(const za_view *eye, int x, int y, za_surface *s);
/* The same surface seen at (x + 1/2 + ox, y + 1/2 + oy) (offsets Q16.16
 * pixels, within the pixel): the ray there meets the plane through the
 * centre's point with the recorded normal. */
int za_eye_surface_at(const za_view *eye, int x, int y, int32_t ox, int32_t oy, za_surface *s);
/* That surface's normal alone (the same at every offset), without its
 * point: 0 where za_eye_surface gives 0. */
int za_eye_normal(int x, int y, za_q2_30 n[3]);

za_status za_eye_resolve(const za_view *eye, int n_lights, const za_light_obj *lights, za_scanline_sink sink,
                         void *ctx);

#endif
