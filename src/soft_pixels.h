/* soft_pixels.h - the shadow pass of an area light by the soft mask
 * (soft_shadow.c), adaptive on screen.
 *
 * Most pixels of a frame are fully lit or fully hidden from an area light,
 * and a smooth surface's visibility changes smoothly between neighbouring
 * pixels.  Three levels: the pixels of x and y multiples of 8 are
 * evaluated with the mask; those of x and y multiples of 4 between them
 * take the mean of the two or four lattice pixels around them (at
 * distance 4 along x, along y, or diagonally), then those of even x and y
 * the mean of the two or four around them at distance 2, and then every
 * other pixel the mean of the two or four even pixels around it (distance
 * 1), when they all agree: the same patch as it, every one holding its
 * pixel centre (no silhouette; a silhouette pixel that takes a
 * neighbour's values at the end of the pass is evaluated at, and stands
 * for, that neighbour's surface), normals within ~25 degrees of its own,
 * and visibilities within ZA_SOFT_SPREAD (1/16) of each other; at
 * distance 2 and 4 a fully lit one's reach (za_soft_seen: the light's
 * half-size at the farthest blocker texel of another patch it examined)
 * must be at least twice its distance in the light's buffer from their
 * mean, so that no blocker the pixel between them could see escapes them
 * all (a contact shadow between lit lattice pixels: near_touch's penumbra
 * RMSE 0.267 -> 0.339 without it).  At distance 4 they must also be all
 * fully lit or all fully hidden, and the pyramid's bounds (soft_shadow.h)
 * must show no other patch's texel, in either layer, within twice their
 * widest search (za_soft_search) around them in the light's buffer: no
 * blocker of another patch can then reach a pixel between them, and a
 * smooth surface's own shadows are its visibility's smooth changes (the
 * reach alone at distance 4 missed near_touch's contact shadow: its facing
 * RMSE 0.0189 -> 0.0254; with the bounds, the visibilities of all 20
 * scenes of make oracle-check are unchanged to the bit).  It is then
 * shaded towards the mean of their aims (the centre of the part of the
 * light each sees) from its own point and normal; every other pixel is
 * evaluated.
 * The spread's cost on the oracle (docs/truth.md, penumbra RMSE, with the
 * Hammersley samples of soft_shadow.c before or_rect's widening; one
 * level, spreads 0 / 1/32 / 1/16 / 1/8): soft_panel 0.0133 throughout,
 * soft_tube 0.0242 / 0.0243 / 0.0244 / 0.0247, test_soft_sphere 0.0208 /
 * 0.0212 / 0.0216 / 0.0226; two levels, 1/16 -> 1/8, test_soft_tube
 * 0.0229 -> 0.0235 (main 0.0223), hence 1/16 (at distances 1 and 2).
 * A shadow that none of the evaluated pixels sees is missed; the oracle's
 * figures include it.
 */
#ifndef ZA_SOFT_PIXELS_H
#define ZA_SOFT_PIXELS_H

#include "eye_pass.h"

/* Visibility and lit value of area light L (soft method) from surface sf,
 * shading towards the centre of the part of the light seen (*aim, when not
 * NULL, gets it). */
void za_soft_pixel(za_light_obj *L, const za_surface *sf, const za_vec3 *from, za_bias_mode bias, za_q1_15 *vis,
                   za_q1_15 *lit, za_vec3 *aim);

/* vis and lit of area lights L[0..n) (soft method, each shaded from its
 * centre) for every pixel of the eye's image, replacing them; the lights
 * side by side, each pixel's surface decoded once for all of them.
 * shown: the columns [shown[0], shown[1]) and rows [shown[2], shown[3])
 * outside which no pixel shows a surface (empty: none); box gets the part
 * of the image the pass walked, which holds them (the lattice's columns
 * and rows around them). */
void za_soft_pixels(za_light_obj *const *L, int n, const za_view *eye, za_bias_mode bias, const int shown[4],
                    int box[4]);

#endif
