/* paint.c - see paint.h. */
#include "paint.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "za_pixel.h"

static long now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (long)t.tv_sec * 1000 + t.tv_nsec / 1000000;
}

typedef struct {
    fb_screen *screen;
    volatile sig_atomic_t *stop;
} progress_ctx;

/* Lights fill the first half of the bar, the paint the second; a stop
 * request (a signal) ends the render. */
static int on_progress(void *ctx, za_phase phase, int done, int total)
{
    progress_ctx *p = ctx;
    fb_screen_progress(p->screen, (phase == ZA_PHASE_PAINT ? total : 0) + done, 2 * total);
    return *p->stop != 0;
}

typedef struct {
    fb_screen *screen;
    FILE *ppm;
    volatile sig_atomic_t *stop;
    int rows;
    uint8_t *rgb8; /* the scanline, sRGB */
} stream;

static int on_scanline(void *ctx, const za_scanline *line)
{
    stream *st = ctx;
    const za_rect *im = &st->screen->layout.image;
    za_scanline_srgb8(line, st->rgb8);
    fb_put_row(st->screen->fb, im->x, im->y + line->y, st->rgb8, line->width);
    st->rows++;
    if (st->ppm && fwrite(st->rgb8, 3, (size_t)line->width, st->ppm) != (size_t)line->width)
        return 1;
    return *st->stop != 0;
}

/* The first free NNNN in dir/zalpha-paint-NNNN.{scn,ppm}. */
static int pick_names(const char *dir, fb_paint_result *r)
{
    for (int n = 1; n < 10000; n++) {
        snprintf(r->scene_path, sizeof r->scene_path, "%s/zalpha-paint-%04d.scn", dir, n);
        snprintf(r->image_path, sizeof r->image_path, "%s/zalpha-paint-%04d.ppm", dir, n);
        if (access(r->scene_path, F_OK) != 0 && access(r->image_path, F_OK) != 0)
            return 0;
    }
    return -1;
}

static int write_text(void *ctx, const char *text, size_t len)
{
    return fwrite(text, 1, len, ctx) != len;
}

/* The scene into its temporary file. */
static int write_scene(const za_scene *scene, const char *tmp, char *err, size_t errlen)
{
    FILE *f = fopen(tmp, "w");
    if (!f) {
        snprintf(err, errlen, "%s: %s", tmp, strerror(errno));
        return -1;
    }
    if (za_scene_write(scene, write_text, f) != ZA_OK || fclose(f) != 0) {
        snprintf(err, errlen, "%s: cannot write the scene", tmp);
        unlink(tmp);
        return -1;
    }
    return 0;
}

int fb_paint(fb_screen *s, const za_scene *scene, const za_options *opt, const char *save_dir,
             volatile sig_atomic_t *stop, fb_paint_result *r, char *err, size_t errlen)
{
    long t0 = now_ms();
    stream st;
    progress_ctx pc;
    char tmp_img[600] = "", tmp_scn[600] = "";
    za_stats stats;
    za_status zs;
    int ok;
    memset(r, 0, sizeof *r);
    memset(&st, 0, sizeof st);
    st.screen = s, st.stop = stop, st.rgb8 = s->row;
    s->progress_draws = 0;
    s->progress_fill = -1;
    if (save_dir) {
        /* the scene as painted, and the image as it streams: both under
         * temporary names, renamed only when both are complete */
        if (pick_names(save_dir, r) < 0) {
            snprintf(err, errlen, "%s: no free zalpha-paint-NNNN name", save_dir);
            return -1;
        }
        snprintf(tmp_scn, sizeof tmp_scn, "%s.tmp", r->scene_path);
        snprintf(tmp_img, sizeof tmp_img, "%s.tmp", r->image_path);
        if (write_scene(scene, tmp_scn, err, errlen) < 0)
            return -1;
        st.ppm = fopen(tmp_img, "wb");
        if (!st.ppm) {
            snprintf(err, errlen, "%s: %s", tmp_img, strerror(errno));
            unlink(tmp_scn);
            return -1;
        }
        fprintf(st.ppm, "P6\n%d %d\n255\n", scene->width, scene->height);
    }
    pc.screen = s, pc.stop = stop;
    fb_screen_progress(s, 0, 1);
    zs = za_render(scene, opt, on_progress, &pc, &stats);
    if (zs == ZA_OK) {
        fb_screen_progress_clear(s);
        zs = za_resolve(on_scanline, &st);
    }
    fb_flush(s->fb);
    r->stats = stats;
    r->progress_draws = s->progress_draws;
    r->rows = st.rows;
    r->ms = now_ms() - t0;
    r->stopped = *stop && (zs == ZA_ERR_STOPPED || zs == ZA_ERR_SINK);
    ok = zs == ZA_OK;
    if (st.ppm) {
        ok = fclose(st.ppm) == 0 && ok;
        if (ok && (rename(tmp_img, r->image_path) != 0 || rename(tmp_scn, r->scene_path) != 0)) {
            snprintf(err, errlen, "%s: %s", save_dir, strerror(errno));
            unlink(r->image_path);
            zs = ZA_ERR_SINK, ok = 0;
        } else if (!ok && zs == ZA_OK) {
            snprintf(err, errlen, "%s: cannot write the image", tmp_img);
            zs = ZA_ERR_SINK;
        }
        if (!ok) {
            unlink(tmp_img);
            unlink(tmp_scn);
            r->scene_path[0] = r->image_path[0] = 0;
        }
    }
    if (!ok && !r->stopped) {
        if (zs != ZA_ERR_SINK)
            snprintf(err, errlen, "paint: %s", za_status_message(zs));
        return -1;
    }
    return 0;
}
