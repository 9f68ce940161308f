/* progress.c - progress bar and phase clock (see the header). */
#include "progress.h"

#include <stdio.h>
#include <time.h>
#include <unistd.h>

#define BAR_WIDTH 40
#define REDRAW_MS 50.0 /* at most 20 redraws a second */

double progress_now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec / 1e6;
}

void progress_init(progress *p, int want)
{
    p->enabled = want && isatty(STDERR_FILENO);
    p->shown = -1;
    p->last_pct = -1;
    p->last_ms = 0;
    p->first_ms[0] = p->first_ms[1] = -1;
    p->last_ms_of[0] = p->last_ms_of[1] = -1;
}

static void progress_draw(const progress *p, int pct)
{
    static const char *const label[] = {"lights", "paint"};
    char bar[BAR_WIDTH + 1];
    int i, fill = pct * BAR_WIDTH / 100;
    for (i = 0; i < BAR_WIDTH; i++)
        bar[i] = i < fill ? '#' : '.';
    bar[BAR_WIDTH] = '\0';
    fprintf(stderr, "\r%-6s [%s] %3d%%", label[p->shown], bar, pct);
    fflush(stderr);
}

int progress_update(void *ctx, za_phase phase, int done, int total)
{
    progress *p = ctx;
    int ph = phase == ZA_PHASE_PAINT ? 1 : 0, pct;
    double now = progress_now_ms();

    if (p->first_ms[ph] < 0)
        p->first_ms[ph] = now;
    p->last_ms_of[ph] = now;
    if (!p->enabled)
        return 0;
    pct = total > 0 ? (int)((long long)done * 100 / total) : 100;
    pct = pct < 0 ? 0 : pct > 100 ? 100 : pct;
    if (ph != p->shown) {
        if (p->shown >= 0) { /* close the previous phase's line */
            if (p->last_pct != 100)
                progress_draw(p, 100);
            fputc('\n', stderr);
        }
        p->shown = ph;
    } else if (pct == p->last_pct || (pct < 100 && now - p->last_ms < REDRAW_MS)) {
        return 0;
    }
    progress_draw(p, pct);
    p->last_pct = pct;
    p->last_ms = now;
    return 0;
}

void progress_end(progress *p)
{
    if (p->enabled && p->shown >= 0) {
        fputc('\n', stderr);
        fflush(stderr);
    }
    p->shown = -1;
}
