/* progress.h - a progress bar on stderr for za_render, and the time each
 * render phase was first reported (for --stats).
 *
 * The bar is drawn only when asked for and stderr is a terminal; it is
 * redrawn when the percentage changes, at most 20 times a second; each
 * phase (light buffers, paint) gets its own line, and progress_end finishes
 * the last line with a newline.
 */
#ifndef ZX_PROGRESS_H
#define ZX_PROGRESS_H

#include "zalpha.h"

typedef struct {
    int enabled;              /* drawing at all */
    int shown;                /* phase of the line on screen, -1 none */
    int last_pct;             /* percentage last drawn */
    double last_ms;           /* when it was drawn */
    double first_ms[2];       /* first report of each za_phase; -1: never */
    double last_ms_of[2];     /* last report of each za_phase; -1: never */
} progress;

/* want: the caller would like a bar (e.g. not --quiet). */
void progress_init(progress *p, int want);

/* A za_progress_fn: ctx is the progress; never asks to stop (returns 0). */
int progress_update(void *ctx, za_phase phase, int done, int total);

/* Finish the bar's line, if one is shown (as it stands: a failed render
 * does not claim 100%). */
void progress_end(progress *p);

/* CLOCK_MONOTONIC in milliseconds. */
double progress_now_ms(void);

#endif
