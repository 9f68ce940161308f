/* eye_pass.h - the eye's z and alpha buffers, the paint, and the resolve.
 *
 * Buffers, per pixel (16 bytes, 4 MiB at 512x512):
 *   zf  uint32  front layer: depth in the top 24 bits (Q0.24 of the view's
 *               [w_lo, w_hi]), then a 7-bit tag of its first piece's patch
 *               and 1 bit of that piece's orientation on screen
 *   zb  uint16  back layer depth, Q0.16 of the same range
 *   af  Q1.15   front layer coverage (sum of its pieces' areas, saturating at 2)
 *   ab  Q1.15   back layer coverage
 *   rgb Q3.13   x3, linear colour, premultiplied, accumulated in the paint
 * plus, per light, a Q1.15 visibility accumulator (512 KiB each).
 *
 * Two passes over the same pieces (the same subdivision, bit for bit):
 *  1. visibility: each piece adds its exact area coverage to the layer of
 *     the pixel whose depth it matches (|depth - layer| <= the piece's depth
 *     slope over 4 pixels + 1/4096 of the range: the same surface); a nearer
 *     surface pushes the front layer to the back, a farther one lands in the
 *     back layer or is hidden.  A farther piece of the front layer's own
 *     patch that faces the other way on screen is the far side of a fold
 *     (a silhouette of that patch) and is hidden: it must not push a third
 *     surface (say a floor behind the silhouette) out of the back layer.
 *     Known limit: where a hidden face meets a visible one at an edge (the
 *     back face of a box) and is seen edge-on, its pieces fall within the
 *     tolerance and blend into the edge pixels of the visible face.
 *  2. paint: each piece matching a final layer is shaded once and adds
 *     colour * weight, with weight = coverage / max(1, af) in the front and
 *     coverage * (1 - min(1, af)) / max(1, ab) in the back.
 * So a pixel resolves to front over back over nothing, with
 * alpha = af' + (1 - af') * ab' (af' = min(1, af)): silhouettes are
 * antialiased against the background and against other surfaces.
 */
#ifndef ZA_EYE_PASS_H
#define ZA_EYE_PASS_H

#include "shade.h"
#include "subdivide.h"

/* Per-paint state shared with the leaf callbacks. */
typedef struct {
    const za_view *eye;
    const za_shade_ctx *shade;
    const za_vec3 *kd; /* the current patch's reflectance */
    int patch;         /* the current patch's index */
    int n_lights;
    uint32_t leaves;
} za_eye_ctx;

void za_eye_clear(int width, int height);
/* Leaf callbacks for za_subdiv_walk (ctx is a za_eye_ctx). */
void za_eye_visibility_leaf(void *ctx, const za_leaf *l);
void za_eye_paint_leaf(void *ctx, const za_leaf *l);

/* Coverage of the front layer at (x, y), Q1.15 (for the tests). */
za_q1_15 za_eye_front_coverage(int x, int y);

za_status za_eye_resolve(const za_view *eye, int n_lights, za_scanline_sink sink, void *ctx);

#endif
