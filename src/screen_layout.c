/* screen_layout.c - where the image, the valuator bars and the progress
 * bar sit on a screen, and the wire-frame screen's rows (see za_testbed.h). */
#include "za_testbed.h"

#define BARS_MAX_H 512
#define TRACK_TOP 8      /* rows above a bar's track */
#define TRACK_BOTTOM 16  /* rows below it: the selection marker */
#define PROGRESS_H 8
#define PROGRESS_GAP 4

/* sRGB colours */
static const uint8_t black[3] = {0, 0, 0};
static const uint8_t wire_rgb[4][3] = {{0, 0, 0}, {255, 0, 0}, {0, 0, 255}, {255, 0, 255}};
static const uint8_t track_rgb[3] = {40, 40, 40};
static const uint8_t fill_rgb[3][3] = {{224, 72, 72}, {72, 200, 72}, {88, 120, 255}}; /* x y z */
static const uint8_t selected_rgb[3] = {255, 255, 255};
static const uint8_t marker_rgb[3] = {255, 224, 0};
static const uint8_t done_rgb[3] = {224, 224, 224};
static const uint8_t todo_rgb[3] = {56, 56, 56};

void za_layout_make(za_layout *l, int screen_w, int screen_h, int image_w, int image_h)
{
    l->width = screen_w, l->height = screen_h;
    l->bars.w = screen_w / 4;
    l->bars.x = screen_w - l->bars.w;
    l->bars.h = za_min32(screen_h, BARS_MAX_H);
    l->bars.y = (screen_h - l->bars.h) / 2;
    l->image.w = image_w, l->image.h = image_h;
    l->image.x = (screen_w - image_w) / 2;
    if (l->image.x + image_w > l->bars.x)
        l->image.x = (l->bars.x - image_w) / 2; /* centred in the left three quarters */
    l->image.y = (screen_h - image_h) / 2;
    l->progress.x = za_max32(0, l->image.x);
    l->progress.w = za_max32(1, za_min32(l->bars.x, l->image.x + image_w) - l->progress.x);
    l->progress.h = PROGRESS_H;
    if (l->image.y + image_h + PROGRESS_GAP + PROGRESS_H <= screen_h)
        l->progress.y = l->image.y + image_h + PROGRESS_GAP;
    else if (l->image.y >= PROGRESS_GAP + PROGRESS_H)
        l->progress.y = l->image.y - PROGRESS_GAP - PROGRESS_H;
    else
        l->progress.y = za_max32(0, za_min32(screen_h, l->image.y + image_h) - PROGRESS_H);
}

void za_bar_rect(const za_layout *l, int i, za_rect *track)
{
    int cw = l->bars.w / 16, bw = za_max32(1, cw / 4);
    track->x = l->bars.x + (i / 3) * cw + (cw - 3 * bw) / 2 + (i % 3) * bw;
    track->w = bw;
    track->y = l->bars.y + TRACK_TOP;
    track->h = za_max32(1, l->bars.h - TRACK_TOP - TRACK_BOTTOM);
    track->h -= !(track->h & 1); /* odd, so that 0 has a middle row */
}

int za_bar_value_row(const za_rect *track, za_q16 v)
{
    int half = track->h / 2;
    v = za_clamp32(v, -65536, 65536);
    return track->y + half - (int)za_div_round64((int64_t)v * half, 65536);
}

static void put(uint8_t *rgb8, int x, const uint8_t c[3])
{
    rgb8[3 * x] = c[0], rgb8[3 * x + 1] = c[1], rgb8[3 * x + 2] = c[2];
}

static void bar_row(const za_testbed *t, const za_layout *l, int i, int y, uint8_t *rgb8)
{
    za_rect tr;
    const uint8_t *c = NULL;
    za_bar_rect(l, i, &tr);
    if (y >= tr.y && y < tr.y + tr.h) {
        int mid = tr.y + tr.h / 2, v = za_bar_value_row(&tr, za_valuator(t, i));
        int in_fill = (y >= v && y <= mid) || (y <= v && y >= mid);
        c = !in_fill ? track_rgb : i == t->selected ? selected_rgb : fill_rgb[i % 3];
    } else if (i == t->selected && y >= tr.y + tr.h + 4 && y < tr.y + tr.h + 12) {
        c = marker_rgb;
    }
    if (c)
        for (int x = za_max32(tr.x, 0); x < za_min32(tr.x + tr.w, l->width); x++)
            put(rgb8, x, c);
}

void za_testbed_row(const za_testbed *t, const za_layout *l, int y, uint8_t *rgb8)
{
    int mw, mh, iy = y - l->image.y;
    for (int x = 0; x < l->width; x++)
        put(rgb8, x, black);
    za_wire_size(&mw, &mh);
    if (iy >= 0 && iy < za_min32(mh, l->image.h)) {
        const uint8_t *m = za_wire_row(iy);
        int x0 = za_max32(0, -l->image.x), x1 = za_min32(za_min32(mw, l->image.w), l->width - l->image.x);
        for (int x = x0; x < x1; x++)
            put(rgb8, l->image.x + x, wire_rgb[m[x] & 3]);
    }
    if (y >= l->bars.y && y < l->bars.y + l->bars.h)
        for (int i = 0; i < ZA_VALUATORS; i++)
            bar_row(t, l, i, y, rgb8);
}

void za_progress_row(const za_layout *l, int done, int total, int y, uint8_t *rgb8)
{
    int split;
    if (y < l->progress.y || y >= l->progress.y + l->progress.h)
        return;
    split = total > 0 ? (int)((int64_t)l->progress.w * za_clamp32(done, 0, total) / total) : 0;
    for (int x = 0; x < l->progress.w; x++)
        put(rgb8, x, x < split ? done_rgb : todo_rgb);
}
