/* input.c - GPIO buttons and terminal keys polled together, one action at a time. */
#include "input.h"

#include <errno.h>
#include <poll.h>
#include <termios.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "gpio_buttons.h"
#include "key_input.h"

#define KEY_CHUNK 32   /* key bytes read per wake-up */
#define QUEUE 64       /* > KEY_CHUNK + FB_ACT_COUNT: one wake-up never overflows it */

struct fb_input {
    fb_gpio *gpio;       /* NULL: no buttons */
    int key_fd;          /* -1: no keys, or they reached EOF */
    int wake_fd;         /* -1, or readable once the caller wants to stop */
    int scripted;        /* keys from a pipe or file: every one counts */
    fb_key_tty tty;
    fb_key_decoder dec;
    fb_action queue[QUEUE];
    int qhead, qlen;
};

static const char *const names[FB_ACT_COUNT] = {
    "none", "next", "prev", "inc", "dec", "left", "right", "paint", "quit"
};

const char *fb_action_name(fb_action a)
{
    return (unsigned)a < FB_ACT_COUNT ? names[a] : "?";
}

int fb_action_from_name(const char *name)
{
    int a;

    for (a = 1; a < FB_ACT_COUNT; a++)
        if (strcmp(name, names[a]) == 0)
            return a;
    return -1;
}

fb_input *fb_input_open(const fb_board_config *cfg, int key_fd, char *err, size_t errlen)
{
    fb_input *in = calloc(1, sizeof *in);

    if (in == NULL) {
        snprintf(err, errlen, "input: out of memory");
        return NULL;
    }
    in->key_fd = key_fd < 0 ? -1 : key_fd;
    in->wake_fd = -1;
    in->tty.fd = -1;
    fb_key_decoder_init(&in->dec);
    if (cfg != NULL && (in->gpio = fb_gpio_open(cfg, err, errlen)) == NULL) {
        free(in);
        return NULL;
    }
    /* Raw mode last, so a failure above leaves the terminal untouched. */
    if (in->key_fd >= 0 && fb_key_tty_raw(&in->tty, in->key_fd, err, errlen) != 0) {
        fb_input_close(in);
        return NULL;
    }
    in->scripted = in->key_fd >= 0 && in->tty.fd < 0;
    return in;
}

void fb_input_close(fb_input *in)
{
    if (in == NULL)
        return;
    fb_key_tty_restore(&in->tty);
    fb_gpio_close(in->gpio);
    free(in);
}

static void push(fb_input *in, fb_action a)
{
    if (a != FB_ACT_NONE && in->qlen < QUEUE)
        in->queue[(in->qhead + in->qlen++) % QUEUE] = a;
}

static int pop(fb_input *in, fb_action *act)
{
    if (in->qlen == 0)
        return 0;
    *act = in->queue[in->qhead];
    in->qhead = (in->qhead + 1) % QUEUE;
    in->qlen--;
    return 1;
}

static long long now_ms(void)
{
    struct timespec ts;

    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (long long)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

/* Read what the keys have; 0, -2 on an error (message in err), -3 interrupted. */
static int read_keys(fb_input *in, char *err, size_t errlen)
{
    unsigned char buf[KEY_CHUNK];
    ssize_t r = read(in->key_fd, buf, sizeof buf);
    ssize_t i;

    if (r < 0) {
        if (errno == EINTR)
            return -3;
        if (errno == EAGAIN || errno == EWOULDBLOCK)
            return 0;  /* a non-blocking fd with nothing after all */
        snprintf(err, errlen, "keys: read: %s", strerror(errno));
        return -2;
    }
    if (r == 0) {
        in->key_fd = -1;  /* EOF: stop polling the keys (the tty mode is restored at close) */
        return 0;
    }
    for (i = 0; i < r; i++)
        push(in, fb_key_decoder_feed(&in->dec, buf[i]));
    return 0;
}

/* One poll() round; 1 woke with input handled, 0 timeout, -1 end of input,
 * -2 error, -3 interrupted. */
static int wait_once(fb_input *in, int wait_ms, char *err, size_t errlen)
{
    struct pollfd pfd[2 + FB_ACT_COUNT];
    int n = 0, ng, r, i, key_slot = -1, wake_slot = -1;
    fb_action a;

    if (in->wake_fd >= 0) {
        wake_slot = n;
        pfd[n].fd = in->wake_fd;
        pfd[n].events = POLLIN;
        pfd[n].revents = 0;
        n++;
    }
    if (in->key_fd >= 0) {
        key_slot = n;
        pfd[n].fd = in->key_fd;
        pfd[n].events = POLLIN;
        pfd[n].revents = 0;
        n++;
    }
    ng = in->gpio ? fb_gpio_pollfds(in->gpio, pfd + n, FB_ACT_COUNT) : 0;
    if (n + ng - (wake_slot >= 0) == 0)
        return -1;
    r = poll(pfd, (nfds_t)(n + ng), wait_ms);
    if (r < 0) {
        if (errno == EINTR)
            return -3;
        snprintf(err, errlen, "input: poll: %s", strerror(errno));
        return -2;
    }
    if (r == 0)
        return 0;
    if (wake_slot >= 0 && pfd[wake_slot].revents)
        return -3; /* as a signal: the caller checks why */
    for (i = 0; i < n + ng; i++) {
        if (i == wake_slot)
            continue;
        if (pfd[i].revents == 0)
            continue;
        if (pfd[i].revents & POLLNVAL) {
            snprintf(err, errlen, "%s: fd %d is not open", i == key_slot ? "keys" : "gpio", pfd[i].fd);
            return -2;
        }
        /* POLLHUP/POLLERR too: the read says what happened (EOF, an error). */
        if (i == key_slot) {
            r = read_keys(in, err, errlen);
        } else {
            r = fb_gpio_read(in->gpio, i - n, &a, err, errlen);
            if (r == 1)
                push(in, a);
            else if (r < 0)
                r = errno == EINTR ? -3 : -2;
        }
        if (r < 0)
            return r;
    }
    return 1;
}

void fb_input_wake_on(fb_input *in, int fd)
{
    in->wake_fd = fd;
}

void fb_input_drain(fb_input *in)
{
    struct pollfd pfd[FB_ACT_COUNT];
    fb_action a;
    char err[128];
    int ng = in->gpio ? fb_gpio_pollfds(in->gpio, pfd, FB_ACT_COUNT) : 0;
    if (!in->scripted)
        in->qlen = 0;
    if (in->tty.fd >= 0)
        tcflush(in->tty.fd, TCIFLUSH);
    /* every edge already queued in the kernel, without waiting */
    while (ng > 0 && poll(pfd, (nfds_t)ng, 0) > 0) {
        int progress = 0;
        for (int i = 0; i < ng; i++)
            if (pfd[i].revents & POLLIN)
                progress |= fb_gpio_read(in->gpio, i, &a, err, sizeof err) >= 0;
        if (!progress)
            break;
    }
}

int fb_input_next(fb_input *in, int timeout_ms, fb_action *act, char *err, size_t errlen)
{
    long long deadline = timeout_ms >= 0 ? now_ms() + timeout_ms : 0;
    int wait = timeout_ms, r;

    for (;;) {
        if (pop(in, act))
            return 1;
        r = wait_once(in, wait, err, errlen);
        if (r == -3)  /* a signal; actions read before it still count */
            return pop(in, act);
        if (r != 1)
            return r;  /* timeout, end of input, error */
        if (pop(in, act))
            return 1;
        /* Woke without an action (a release, a bounce, an ignored key): wait on. */
        if (timeout_ms >= 0) {
            long long left = deadline - now_ms();

            if (left <= 0)
                return 0;
            wait = (int)left;
        }
    }
}
