/* za_testbed.h - the report's interactive testbed (section 3.2), shared by
 * the board program and `zalpha wire`:
 *   - 48 valuators, x y z of the 16 control points of the scene's first
 *     patch, each shown and set within -1..+1;
 *   - the eye orbiting the point looked at;
 *   - the patch as an anaglyph wire frame (iso-u and iso-v curves; left eye
 *     red, right eye blue), in a static mask the size of the image;
 *   - the screen layout: the image window, the valuator bars in the
 *     rightmost quarter, the progress bar; and the screen's rows in sRGB.
 * Integer only, no allocation, like the rest of the core. */
#ifndef ZA_TESTBED_H
#define ZA_TESTBED_H

#include "zalpha.h"

/* ------------------------------------------------------------ valuators */

#define ZA_VALUATORS 48
#define ZA_VALUATOR_STEP_Q16 4096 /* one press: 1/16, Q16.16 */
#define ZA_ORBIT_STEP_DEG 10      /* one press of orbit left / right */

typedef struct {
    za_scene *scene; /* edited in place: patch 0 and the camera's eye */
    int selected;    /* 0..47: control point selected / 3, axis selected % 3 */
    int orbit;       /* eye rotation about the vertical through `look`, in steps */
    za_vec3 eye0;    /* the scene's eye at orbit 0 (Q16.16) */
} za_testbed;

void za_testbed_init(za_testbed *t, za_scene *s);
/* Valuator i's value, Q16.16, clamped to [-1, 1] (as its bar shows it). */
za_q16 za_valuator(const za_testbed *t, int i);
/* Select another valuator, wrapping around. */
void za_testbed_select(za_testbed *t, int delta);
/* Change the selected coordinate by delta steps: within [-1, 1] it stays
 * there (clamped); a coordinate outside moves by the steps from where it is
 * (its bar stays at the end until it comes back in). */
void za_testbed_adjust(za_testbed *t, int delta);
/* Orbit the eye by delta steps (positive: the eye moves to its right). */
void za_testbed_orbit(za_testbed *t, int delta);

/* ----------------------------------------------------------- wire frame */

#define ZA_WIRE_CURVES 9  /* iso-u and iso-v curves per patch: u, v = 0, 1/8, .., 1 */
#define ZA_WIRE_STEPS 32  /* line segments per curve */
#define ZA_WIRE_LEFT 1    /* mask bit: the left eye's wire frame (red) */
#define ZA_WIRE_RIGHT 2   /* mask bit: the right eye's wire frame (blue) */

/* Draw every patch of the scene (the valuators edit only the first) for two eyes eye_sep apart along the
 * camera's right axis (Q16.16 scene units; 0 picks 1/30 of the distance to
 * `look`), with parallel axes and the frustum shifted so the two images
 * coincide at the distance of `look`: a point at depth w then shows the
 * parallax  x_left - x_right = focal * eye_sep * (1/w - 1/distance).
 * Points on the curves are rounded to nearest Q16.16 once per direction of
 * the tensor product; a projected point is drawn in the pixel it falls in
 * (floor of its Q16.16 pixel position); segments are clipped to w >=
 * distance / 64 before projection.  Replaces the mask's previous contents. */
za_status za_wire_draw(const za_scene *s, za_q16 eye_sep);
/* Row y of the mask (ZA_WIRE_* bits per pixel, the scene's width), and
 * the mask's size (0 x 0 before the first draw). */
const uint8_t *za_wire_row(int y);
void za_wire_size(int *w, int *h);

/* --------------------------------------------------------------- screen */

typedef struct {
    int x, y, w, h;
} za_rect;

/* The smallest screen the layout serves: 3 columns per bar cluster. */
#define ZA_SCREEN_MIN_W 192
#define ZA_SCREEN_MIN_H 64

typedef struct {
    int width, height; /* the screen, pixels */
    za_rect image;     /* the image: centred on the screen, or in its left three
                          quarters when it would reach the bars; may reach past
                          the screen's edges (callers clip) */
    za_rect bars;      /* the valuators: the rightmost quarter, at most 512 high */
    za_rect progress;  /* the progress bar, 8 rows, as wide as the part of the
                          image left of the bars and on the screen: under the
                          image, else above it, else over its bottom rows */
} za_layout;

void za_layout_make(za_layout *l, int screen_w, int screen_h, int image_w, int image_h);

/* The columns bar i occupies and the rows of its track (value +1 at
 * track.y, -1 at track.y + track.h - 1, 0 at the middle row). */
void za_bar_rect(const za_layout *l, int i, za_rect *track);
/* The row a value (Q16.16, clamped to [-1, 1]) reaches on a track:
 * middle - value * (h / 2), rounded to nearest, ties away from zero. */
int za_bar_value_row(const za_rect *track, za_q16 v);

/* Screen row y of the wire-frame screen as 8-bit sRGB (3 * l->width bytes):
 * black, the wire mask in the image window, the bars with the selected one
 * marked. */
void za_testbed_row(const za_testbed *t, const za_layout *l, int y, uint8_t *rgb8);

/* Screen row y of the progress bar's rectangle (done of total) as 8-bit
 * sRGB, l->progress.w pixels; nothing when y is outside it. */
void za_progress_row(const za_layout *l, int done, int total, int y, uint8_t *rgb8);

#endif
