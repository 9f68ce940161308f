/* shadow_pixels.h - the shadow pass: after the eye's visibility pass, the
 * front surface of every pixel (eye_pass.h) gets its visibility of a light
 * once, by the light's method (hard, soft or fossum), and its lit value
 * (shade.h), both kept in the light object for the paint and the resolve;
 * a silhouette pixel (no piece of its front layer holds its centre) takes
 * them from a neighbour of the same patch that holds its own.
 */
#ifndef ZA_SHADOW_PIXELS_H
#define ZA_SHADOW_PIXELS_H

#include "eye_pass.h"

/* Evaluate light L (hard or fossum method) for every pixel, shading from
 * `from` (the light's centre, or one of the reference's sample points),
 * with weight `weight` (Q1.15): replaces vis and lit when `first`, else
 * adds to them (the reference's samples, whose weights sum to 1). */
void za_shadow_pixels(za_light_obj *L, const za_view *eye, const za_vec3 *from, za_bias_mode bias, int32_t weight,
                      int first);

/* Every light of lights[0..n_lights) whose method is ZA_METHOD_SOFT, for
 * every pixel, shading from its centre (soft_pixels.h: the lights side by
 * side, each pixel's surface decoded once for all of them), replacing
 * their vis and lit; then each one's sharp edges, smoothing, creases,
 * silhouettes and sheets. */
void za_shadow_pixels_soft(za_light_obj *lights, int n_lights, const za_view *eye, za_bias_mode bias);

/* The pixel (index y * ZA_MAX_W + x) whose vis and lit silhouette pixel
 * (x, y) of the w x h image takes at the end of every method's pass: its
 * 8-neighbour of the same patch whose front layer holds its centre, the
 * nearest in depth; pixel (x, y) itself when it holds its centre, shows
 * nothing, or has no such neighbour. */
size_t za_borrow_source(int x, int y, int w, int h);

/* Every light of lights[0..n_lights) whose method is ZA_METHOD_IZB, for
 * every pixel, by the alias-free test (izb.h): each pixel's centre (its
 * surface found once for all of them), then the 2x2 sub-positions (+-1/4
 * pixel) of the pixels whose centre's result differs from a
 * 4-neighbour's, which take their mean; silhouette pixels borrow a
 * neighbour's, as the hard method's do. */
void za_shadow_pixels_izb(za_light_obj *lights, int n_lights, const za_scene *s, const za_view *eye,
                          za_bias_mode bias, za_stats *stats);

#endif
