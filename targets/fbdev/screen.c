/* screen.c - see screen.h. */
#include "screen.h"

#include <stdlib.h>
#include <string.h>

int fb_screen_init(fb_screen *s, fb_device *fb, int image_w, int image_h)
{
    s->fb = fb;
    za_layout_make(&s->layout, fb->width, fb->height, image_w, image_h);
    s->row = malloc(3 * (size_t)za_max32(fb->width, image_w)); /* the progress bar is image_w wide */
    s->progress_fill = -1;
    s->progress_draws = 0;
    return s->row ? 0 : -1;
}

void fb_screen_free(fb_screen *s)
{
    free(s->row);
    s->row = NULL;
}

void fb_screen_clear(fb_screen *s)
{
    memset(s->row, 0, 3 * (size_t)s->fb->width);
    for (int y = 0; y < s->fb->height; y++)
        fb_put_row(s->fb, 0, y, s->row, s->fb->width);
}

void fb_screen_wire(fb_screen *s, const za_testbed *t, fb_draw what)
{
    const za_layout *l = &s->layout;
    int y0 = l->bars.y, y1 = l->bars.y + l->bars.h;
    if (what == FB_DRAW_ALL) {
        /* the image window, the bars and the progress bar's rows */
        y0 = za_min32(za_min32(y0, l->image.y), l->progress.y);
        y1 = za_max32(za_max32(y1, l->image.y + l->image.h), l->progress.y + l->progress.h);
    }
    for (int y = za_max32(y0, 0); y < za_min32(y1, l->height); y++) {
        za_testbed_row(t, l, y, s->row);
        if (what == FB_DRAW_ALL)
            fb_put_row(s->fb, 0, y, s->row, l->width);
        else
            fb_put_row(s->fb, l->bars.x, y, s->row + 3 * (size_t)l->bars.x, l->bars.w);
    }
    s->progress_fill = -1;
}

void fb_screen_progress(fb_screen *s, int done, int total)
{
    const za_rect *p = &s->layout.progress;
    int fill = total > 0 ? (int)((int64_t)p->w * za_clamp32(done, 0, total) / total) : 0;
    if (fill == s->progress_fill)
        return;
    for (int y = p->y; y < p->y + p->h; y++) {
        za_progress_row(&s->layout, done, total, y, s->row);
        fb_put_row(s->fb, p->x, y, s->row, p->w);
    }
    s->progress_fill = fill;
    s->progress_draws++;
}

void fb_screen_progress_clear(fb_screen *s)
{
    const za_rect *p = &s->layout.progress;
    memset(s->row, 0, 3 * (size_t)p->w);
    for (int y = p->y; y < p->y + p->h; y++)
        fb_put_row(s->fb, p->x, y, s->row, p->w);
    s->progress_fill = -1;
}
