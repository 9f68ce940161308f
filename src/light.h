/* light.h - one light of a frame as one object: its buffers, its soft
 * state, and what the shadow pass found for each pixel.
 *
 * The frame keeps ZA_MAX_LIGHTS of them (render.c, static) and passes
 * them explicitly: the light buffers are built into .buf, the soft state
 * set up from them, then the shadow pass (shadow_pixels.c) fills vis and
 * lit for every pixel the eye sees, and the paint and the resolve read them.
 */
#ifndef ZA_LIGHT_H
#define ZA_LIGHT_H

#include "soft_shadow.h"

#define ZA_PIXELS (ZA_MAX_W * ZA_MAX_H)

/* How the shadow pass evaluates a light. */
typedef enum {
    ZA_METHOD_IZB,   /* the alias-free test (izb.h): point lights, --shadow hard */
    ZA_METHOD_HARD,  /* the biased, filtered depth test (point lights under fossum, reference's lights) */
    ZA_METHOD_SOFT,  /* soft_shadow.c's mask of light samples */
    ZA_METHOD_FOSSUM /* soft_shadow.c's lookup of the report's n / m */
} za_light_method;

typedef struct {
    za_light_buf buf;
    za_soft_state soft;
    za_light_method method;
    za_vec3 centre;     /* where it shades from, Q16.16 world */
    int64_t rgb[3];     /* colour * intensity, Q16.16 in 64 bits */
    /* per pixel (row stride ZA_MAX_W), for the pixel's front surface */
    za_q1_15 vis[ZA_PIXELS]; /* visibility of the light, Q1.15 */
    za_q1_15 lit[ZA_PIXELS]; /* vis * cos(normal, direction to the part of the light seen), Q1.15 */
    int pixel_rows;          /* vis and lit are 0 from this row down: the rows written since their last clear */
} za_light_obj;

/* Light li of the last frame (for the tests). */
const za_light_obj *za_frame_light(int li);

#endif
