/* shadow_fit.h - a light's frustum fitted to where shadows can fall.
 *
 * A light buffer fitted to all that the eye sees spends its texels on
 * receivers no caster can reach (a floor far from any object).  A receiver
 * Q can be shadowed by a caster P only where, seen from the light's centre,
 * Q's screen box meets P's box widened by the light's reach r at P's
 * nearest depth w (r * focal / w pixels: a blocker hides a light point at
 * most that far from the centre's ray, by similar triangles), P nearer
 * than Q's farthest point, and not when P is flat with Q and the whole
 * light on one side of its plane (a floor shadows nothing above it, nor
 * itself).  The window is the union of those meetings, within the box of
 * what the eye sees, widened once more by the largest widening so that the
 * blockers of every receiver in it stay in the buffer.  Control points
 * bound their patch (convex hull), so nothing that can be shadowed is
 * left out.
 *
 * A corner of the eye's box at or behind the light's centre (a low light
 * over a wide floor) leaves the box unbounded on the light's screen: the
 * buffer's edges bound it, and the window is fitted all the same.
 *
 * An area light's window is never narrower than 1/ZA_FIT_FINEST of the
 * eye's box (it grows about its middle): texels at most ZA_FIT_FINEST times
 * finer, so a soft receiver's search, its light image through a blocker in
 * texels, reads at most ZA_FIT_FINEST^2 times the texels of the eye's box.
 * At 2 soft_sphere keeps penumbra RMSE 0.0128 (0.0120 unbounded, 0.0342
 * unfitted) at 172 texels a receiver (383 unbounded, 95 unfitted); the
 * contact scenes give back some of the unbounded fit's gain (README, issue
 * 12).  A point light's is not bounded: it has no search, and its
 * alias-free test (izb.h) cuts its pieces within 2x2 texels of the window,
 * so a narrower window makes them flatter against the shadow they cast
 * (a chord of a curved blocker strays from it by its length^2 / 8R).
 */
#ifndef ZA_SHADOW_FIT_H
#define ZA_SHADOW_FIT_H

#include "view.h"

#define ZA_FIT_FINEST 2 /* a window at least 1/ZA_FIT_FINEST of the eye's box */

/* v: the light's view fitted to the eight corners `seen` of the box of
 * what the eye sees; reach_q16 bounds the distance of any point of the
 * light from its centre (0: a point light); `centred` keeps v's axis (a
 * segment light must stay square to its buffer's view axis: the soft
 * geometry has it at depth 0), else the window's middle is aimed at.
 * Writes four world points
 * whose frustum from the light's centre holds every receiver that can be
 * shadowed (and its blockers) and returns 4; returns 0 (keep `seen`) when
 * there is no window. */
int za_shadow_fit(const za_view *v, const za_scene *s, const za_vec3 *light, int64_t reach_q16, int centred,
                  const za_vec3 seen[8], za_vec3 out[4]);

#endif
