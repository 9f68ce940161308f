/* soft_pixels.h - the shadow pass of an area light by the soft mask
 * (soft_shadow.c), adaptive on screen.
 *
 * Most pixels of a frame are fully lit or fully hidden from an area light,
 * and a smooth surface stays so between neighbouring pixels: the pixels of
 * even x and even y are evaluated with the mask; every other pixel takes
 * the result of the evaluated pixels around it (the two or four at
 * distance 1 in x and/or y) when they all agree: the same patch as it,
 * every one holding its pixel centre (no silhouette), normals within ~25
 * degrees of its own, and all fully lit or all fully hidden.  It is then
 * shaded towards the mean of their aims (the centre of the part of the
 * light each sees) from its own point and normal.  Every other pixel, and
 * every penumbra pixel, is evaluated: interpolating across a penumbra too
 * (spread <= 1/8) cost soft_panel's penumbra RMSE 0.0156 -> 0.0174, since
 * the mask's dithered steps no longer average out in smooth_penumbra.
 * A shadow narrower than 2 pixels that none of the evaluated pixels sees
 * is missed; the oracle's figures include it.
 */
#ifndef ZA_SOFT_PIXELS_H
#define ZA_SOFT_PIXELS_H

#include "eye_pass.h"

/* Visibility and lit value of area light L (soft method) from surface sf,
 * shading towards the centre of the part of the light seen (*aim, when not
 * NULL, gets it). */
void za_soft_pixel(za_light_obj *L, const za_surface *sf, const za_vec3 *from, za_bias_mode bias, za_q1_15 *vis,
                   za_q1_15 *lit, za_vec3 *aim);

/* vis and lit of area light L for every pixel of the eye's image (soft
 * method), replacing them. */
void za_soft_pixels(za_light_obj *L, const za_view *eye, const za_vec3 *from, za_bias_mode bias);

#endif
