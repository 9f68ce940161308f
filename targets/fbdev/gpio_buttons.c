/* gpio_buttons.c - buttons on GPIO lines: libgpiod v1 edge events, debounced.
 *
 * Each configured line is requested for both-edge events with the
 * configured bias and active-low flag, so the kernel reports logical edges:
 * a rising edge is the line becoming active, which is a press whichever
 * way the button is wired. */
#include "gpio_buttons.h"

#include <errno.h>
#include <gpiod.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CONSUMER "zalpha-fb"

struct fb_gpio {
    struct gpiod_chip *chip;
    int n;                                  /* lines in use */
    struct gpiod_line *line[FB_ACT_COUNT];
    fb_action act[FB_ACT_COUNT];
    fb_button_state st[FB_ACT_COUNT];
    int debounce_ms;
};

int fb_button_edge(fb_button_state *s, int active, long long t_ns, int debounce_ms)
{
    /* A clock stepping back (older kernels stamp with CLOCK_REALTIME) counts as quiet. */
    int quiet = !s->seen || t_ns < s->last_ns ||
                t_ns - s->last_ns >= (long long)debounce_ms * 1000000LL;

    s->seen = 1;
    s->last_ns = t_ns;
    return active && quiet;
}

static int request_flags(const fb_board_config *cfg)
{
    int f = cfg->active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;

    switch (cfg->bias) {
    case FB_BIAS_PULL_UP: f |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP; break;
    case FB_BIAS_PULL_DOWN: f |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN; break;
    case FB_BIAS_DISABLE: f |= GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE; break;
    default: break;  /* as-is: leave the line's bias alone */
    }
    return f;
}

static void busy_message(struct gpiod_line *l, const char *chip, int off, char *err, size_t errlen)
{
    const char *who = gpiod_line_consumer(l);

    snprintf(err, errlen, "%s line %d: busy (used by %s)", chip, off, who ? who : "an unnamed consumer");
}

/* Request one line for events; 0, or -1 with the message in err. */
static int request_line(struct gpiod_line *l, const fb_board_config *cfg, const char *chip, int off,
                        char *err, size_t errlen)
{
    struct gpiod_line_request_config rc;
    int e;

    /* The line info is fresh from gpiod_chip_get_line: report a holder before asking. */
    if (gpiod_line_is_used(l)) {
        busy_message(l, chip, off, err, errlen);
        return -1;
    }
    memset(&rc, 0, sizeof rc);
    rc.consumer = CONSUMER;
    rc.request_type = GPIOD_LINE_REQUEST_EVENT_BOTH_EDGES;
    rc.flags = request_flags(cfg);
    if (gpiod_line_request(l, &rc, 0) == 0)
        return 0;
    e = errno;
    if (e == EBUSY) {  /* taken since we looked */
        gpiod_line_update(l);
        busy_message(l, chip, off, err, errlen);
    } else if (e == EACCES || e == EPERM) {
        snprintf(err, errlen, "%s line %d: permission denied", chip, off);
    } else if (cfg->bias != FB_BIAS_AS_IS && (e == EINVAL || e == EOPNOTSUPP)) {
        snprintf(err, errlen, "%s line %d: cannot watch edges with bias %s: %s (try bias as-is)", chip, off,
                 fb_bias_name(cfg->bias), strerror(e));
    } else {
        snprintf(err, errlen, "%s line %d: cannot watch edges: %s", chip, off, strerror(e));
    }
    return -1;
}

static void open_message(const char *chip, int e, char *err, size_t errlen)
{
    if (e == ENOENT || e == ENXIO)
        snprintf(err, errlen, "%s: no such GPIO chip", chip);
    else if (e == EACCES || e == EPERM)
        snprintf(err, errlen, "%s: permission denied (run as root or get write access to the chip device)",
                 chip);
    else if (e == ENOTTY || e == ENODEV)
        snprintf(err, errlen, "%s: not a GPIO chip", chip);
    else
        snprintf(err, errlen, "%s: %s", chip, strerror(e));
}

fb_gpio *fb_gpio_open(const fb_board_config *cfg, char *err, size_t errlen)
{
    fb_gpio *g;
    const char *name;
    unsigned nlines;
    int a, b, off;

    for (a = 1; a < FB_ACT_COUNT; a++) {  /* a hand-made cfg gets the file's checks */
        off = cfg->line[a];
        if (off < -1 || off > FB_MAX_OFFSET) {
            snprintf(err, errlen, "%s: line %d for %s out of 0..%d", cfg->chip, off,
                     fb_action_name((fb_action)a), FB_MAX_OFFSET);
            return NULL;
        }
        for (b = 1; b < a && off >= 0; b++) {
            if (cfg->line[b] == off) {
                snprintf(err, errlen, "%s: line %d given to both %s and %s", cfg->chip, off,
                         fb_action_name((fb_action)b), fb_action_name((fb_action)a));
                return NULL;
            }
        }
    }
    g = calloc(1, sizeof *g);
    if (g == NULL) {
        snprintf(err, errlen, "gpio: out of memory");
        return NULL;
    }
    g->debounce_ms = cfg->debounce_ms;
    /* By path, name, label or number (libgpiod's guess). */
    errno = 0;
    g->chip = gpiod_chip_open_lookup(cfg->chip);
    if (g->chip == NULL) {
        open_message(cfg->chip, errno ? errno : ENOENT, err, errlen);
        free(g);
        return NULL;
    }
    name = gpiod_chip_name(g->chip);
    nlines = gpiod_chip_num_lines(g->chip);
    for (a = 1; a < FB_ACT_COUNT; a++) {
        struct gpiod_line *l;

        off = cfg->line[a];
        if (off < 0)
            continue;
        if ((unsigned)off >= nlines) {
            snprintf(err, errlen, "%s: line %d: no such line (chip has %u)", name, off, nlines);
            goto fail;
        }
        l = gpiod_chip_get_line(g->chip, (unsigned)off);
        if (l == NULL) {
            snprintf(err, errlen, "%s: line %d: %s", name, off, strerror(errno));
            goto fail;
        }
        if (request_line(l, cfg, name, off, err, errlen) != 0)
            goto fail;
        g->line[g->n] = l;
        g->act[g->n] = (fb_action)a;
        g->n++;
    }
    if (g->n == 0) {
        snprintf(err, errlen, "%s: no buttons configured (every action's line is -1)", name);
        goto fail;
    }
    return g;
fail:
    fb_gpio_close(g);
    return NULL;
}

int fb_gpio_pollfds(const fb_gpio *g, struct pollfd *pfd, int max)
{
    int i;

    for (i = 0; i < g->n && i < max; i++) {
        pfd[i].fd = gpiod_line_event_get_fd(g->line[i]);
        pfd[i].events = POLLIN | POLLPRI;
        pfd[i].revents = 0;
    }
    return i;
}

int fb_gpio_read(fb_gpio *g, int i, fb_action *act, char *err, size_t errlen)
{
    struct gpiod_line_event ev;
    long long t;

    /* One event per call: poll() said one is queued, so this does not block. */
    if (gpiod_line_event_read(g->line[i], &ev) != 0) {
        int e = errno;

        if (e != EINTR)
            snprintf(err, errlen, "%s line %u: reading an event: %s", gpiod_chip_name(g->chip),
                     gpiod_line_offset(g->line[i]), strerror(e));
        errno = e;
        return -1;
    }
    t = (long long)ev.ts.tv_sec * 1000000000LL + ev.ts.tv_nsec;
    if (!fb_button_edge(&g->st[i], ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE, t, g->debounce_ms))
        return 0;
    *act = g->act[i];
    return 1;
}

void fb_gpio_close(fb_gpio *g)
{
    int i;

    if (g == NULL)
        return;
    for (i = 0; i < g->n; i++)
        gpiod_line_release(g->line[i]);
    if (g->chip != NULL)
        gpiod_chip_close(g->chip);  /* also frees the line objects */
    free(g);
}
