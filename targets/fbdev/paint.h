/* paint.h - the testbed's paint (section 3.1): build the light buffers and
 * paint the scene with a progress bar on the screen, stream the image a
 * scanline at a time into the image window, and save the scene and the
 * image (PPM) next to each other. */
#ifndef FB_PAINT_H
#define FB_PAINT_H

#include <signal.h>

#include "screen.h"

typedef struct {
    int progress_draws; /* times the progress bar was redrawn */
    int rows;           /* scanlines streamed */
    long ms;            /* wall time of the whole paint */
    int stopped;        /* a stop request ended it early (nothing saved) */
    char scene_path[512], image_path[512]; /* what was saved ("" when not) */
    za_stats stats;     /* the render's (leaf budget included) */
} fb_paint_result;

/* save_dir NULL: save nothing.  *stop set by a signal ends the render or
 * the streaming early (r->stopped).  Returns 0, or -1 with a message in err;
 * either way nothing half-written is left in save_dir. */
int fb_paint(fb_screen *s, const za_scene *scene, const za_options *opt, const char *save_dir,
             volatile sig_atomic_t *stop, fb_paint_result *r, char *err, size_t errlen);

#endif
