/* screen.h - what zalpha-fb shows: the wire-frame screen (anaglyph patch
 * and valuator bars), the progress bar, and the painted image streamed one
 * scanline at a time.  Laid out by the core's za_layout_make. */
#ifndef FB_SCREEN_H
#define FB_SCREEN_H

#include <signal.h>

#include "fb_device.h"
#include "za_testbed.h"

typedef struct {
    fb_device *fb;
    za_layout layout;
    uint8_t *row; /* one screen row of sRGB, 3 * width bytes */
    int progress_fill;  /* filled pixels of the progress bar on screen, -1: none */
    int progress_draws; /* times the progress bar was redrawn since the paint began */
} fb_screen;

/* Returns 0, or -1 when the row buffer cannot be allocated. */
int fb_screen_init(fb_screen *s, fb_device *fb, int image_w, int image_h);
void fb_screen_free(fb_screen *s);

/* Redraw the wire-frame screen: every row (patch changed) or only the bars'. */
typedef enum { FB_DRAW_ALL, FB_DRAW_BARS } fb_draw;
void fb_screen_wire(fb_screen *s, const za_testbed *t, fb_draw what);

/* Black over the whole visible screen. */
void fb_screen_clear(fb_screen *s);

/* The progress bar at done of total, redrawn only when its fill changes. */
void fb_screen_progress(fb_screen *s, int done, int total);
/* Blank the progress bar's rows (before the image is streamed over them). */
void fb_screen_progress_clear(fb_screen *s);

#endif
