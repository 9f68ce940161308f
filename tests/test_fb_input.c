/* test_fb_input.c - the input side of zalpha-fb: board config files and
 * assignments, the key decoder, keys through a pipe, a file and a pty, the
 * debounce rule, and the GPIO errors this machine can produce (it has no
 * GPIO chips: the "no such chip" paths).  Run from the repository root. */
#define _XOPEN_SOURCE 700  /* posix_openpt & co. for the pty test */

#include <errno.h>
#include <fcntl.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>

#include "gpio_buttons.h"
#include "input.h"
#include "key_input.h"

#define RPI_CONF "targets/fbdev/boards/rpi.conf"
#define QEMU_CONF "targets/fbdev/boards/qemu-virt.conf"

static char tmp_path[64];

/* Write text to a fresh temporary file; its path is in tmp_path. */
static const char *write_tmp(const char *text)
{
    int fd;

    strcpy(tmp_path, "/tmp/test_fb_input_XXXXXX");
    fd = mkstemp(tmp_path);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, text, strlen(text)), (ssize_t)strlen(text));
    close(fd);
    return tmp_path;
}

static void expect_cfg_equal(const fb_board_config *a, const fb_board_config *b)
{
    int i;

    assert_string_equal(a->chip, b->chip);
    for (i = 0; i < FB_ACT_COUNT; i++)
        assert_int_equal(a->line[i], b->line[i]);
    assert_int_equal(a->active_low, b->active_low);
    assert_int_equal(a->bias, b->bias);
    assert_int_equal(a->debounce_ms, b->debounce_ms);
}

static void test_action_names(void **state)
{
    static const char *const want[] = { "next", "prev", "inc", "dec", "left", "right", "paint", "quit" };
    int a;

    (void)state;
    for (a = 1; a < FB_ACT_COUNT; a++) {
        assert_string_equal(fb_action_name((fb_action)a), want[a - 1]);
        assert_int_equal(fb_action_from_name(want[a - 1]), a);
    }
    assert_int_equal(fb_action_from_name("none"), -1);
    assert_int_equal(fb_action_from_name("Next"), -1);
    assert_int_equal(fb_action_from_name(""), -1);
    assert_string_equal(fb_action_name(FB_ACT_NONE), "none");
    assert_string_equal(fb_action_name(FB_ACT_COUNT), "?");
}

static void test_defaults_are_rpi_conf(void **state)
{
    fb_board_config def, file;
    char err[256] = "";

    (void)state;
    fb_board_config_default(&def);
    assert_string_equal(def.chip, "gpiochip0");
    assert_int_equal(def.line[FB_ACT_NONE], -1);
    assert_int_equal(def.line[FB_ACT_PAINT], 20);
    assert_int_equal(def.bias, FB_BIAS_PULL_UP);
    memset(&file, 0x55, sizeof file);
    assert_int_equal(fb_board_config_load(&file, RPI_CONF, err, sizeof err), 0);
    expect_cfg_equal(&file, &def);
}

static void test_qemu_virt_conf(void **state)
{
    fb_board_config c;
    char err[256] = "";
    int a;

    (void)state;
    fb_board_config_default(&c);
    assert_int_equal(fb_board_config_load(&c, QEMU_CONF, err, sizeof err), 0);
    assert_string_equal(c.chip, "gpiochip0");
    for (a = 0; a < FB_ACT_COUNT; a++)
        assert_int_equal(c.line[a], a == FB_ACT_PAINT ? 3 : -1);
    assert_int_equal(c.active_low, 0);
    assert_int_equal(c.bias, FB_BIAS_AS_IS);
    assert_int_equal(c.debounce_ms, 30);
}

static void test_good_file(void **state)
{
    fb_board_config c;
    char err[256] = "";
    const char *p = write_tmp("# a board\n"
                              "\n"
                              "   chip   /dev/gpiochip2   # by path\n"
                              "active_low=0\n"
                              "bias = pull-down\n"
                              "debounce_ms\t0\n"
                              "next 0\n"
                              "prev 1023\n"
                              "paint 7\n"
                              "paint 8      # set twice: the last one counts\n"
                              "quit none\n"
                              "left -1");  /* no final newline */

    (void)state;
    fb_board_config_default(&c);
    assert_int_equal(fb_board_config_load(&c, p, err, sizeof err), 0);
    unlink(p);
    assert_string_equal(c.chip, "/dev/gpiochip2");
    assert_int_equal(c.active_low, 0);
    assert_int_equal(c.bias, FB_BIAS_PULL_DOWN);
    assert_int_equal(c.debounce_ms, 0);
    assert_int_equal(c.line[FB_ACT_NEXT], 0);
    assert_int_equal(c.line[FB_ACT_PREV], 1023);
    assert_int_equal(c.line[FB_ACT_PAINT], 8);
    /* not named in the file: no button, whatever the defaults say */
    assert_int_equal(c.line[FB_ACT_INC], -1);
    assert_int_equal(c.line[FB_ACT_DEC], -1);
    assert_int_equal(c.line[FB_ACT_ORBIT_LEFT], -1);
    assert_int_equal(c.line[FB_ACT_ORBIT_RIGHT], -1);
    assert_int_equal(c.line[FB_ACT_QUIT], -1);
}

/* Load text that is bad on line `line` with message msg. */
static void expect_file_error(const char *text, int line, const char *msg)
{
    fb_board_config c, before;
    char err[256] = "", want[400];
    const char *p = write_tmp(text);

    fb_board_config_default(&c);
    before = c;
    assert_int_equal(fb_board_config_load(&c, p, err, sizeof err), -1);
    snprintf(want, sizeof want, "%s:%d: %s", p, line, msg);
    assert_string_equal(err, want);
    expect_cfg_equal(&c, &before);  /* untouched on error */
    unlink(p);
}

static void test_file_errors(void **state)
{
    (void)state;
    expect_file_error("chip gpiochip0\nbutton 3\n", 2, "unknown setting 'button'");
    expect_file_error("next five\n", 1, "bad number 'five' for next");
    expect_file_error("# x\nnext 5x\n", 2, "bad number '5x' for next");
    expect_file_error("\n\nprev 1024\n", 3, "offset 1024 for prev out of 0..1023 (-1: no button)");
    expect_file_error("prev -2\n", 1, "offset -2 for prev out of 0..1023 (-1: no button)");
    expect_file_error("prev 99999999999999999999\n", 1,
                      "offset 99999999999999999999 for prev out of 0..1023 (-1: no button)");
    expect_file_error("next 5\nprev 6\npaint 5\n", 3, "offset 5 for paint already used by next");
    expect_file_error("next\n", 1, "missing value for 'next'");
    expect_file_error("next 5 6\n", 1, "extra text after next 5: '6'");
    expect_file_error("= 5\n", 1, "missing setting name before '='");
    expect_file_error("bias up\n", 1, "bad bias 'up' (as-is, pull-up, pull-down or disable)");
    expect_file_error("active_low 2\n", 1, "bad active_low '2' (0 or 1)");
    expect_file_error("debounce_ms 10001\n", 1, "bad number '10001' for debounce_ms (0..10000)");
    expect_file_error("chip 0123456789012345678901234567890123456789012345678901234567890123\n", 1,
                      "chip '01234567890123456789...' too long (at most 63 characters)");
}

static void test_file_missing(void **state)
{
    fb_board_config c;
    char err[256] = "";

    (void)state;
    fb_board_config_default(&c);
    assert_int_equal(fb_board_config_load(&c, "/nonexistent/board.conf", err, sizeof err), -1);
    assert_string_equal(err, "/nonexistent/board.conf: No such file or directory");
}

static void test_file_long_line(void **state)
{
    char text[400];

    (void)state;
    memset(text, ' ', sizeof text);
    memcpy(text, "# ok\n", 5);
    strcpy(text + sizeof text - 10, "next 5\n");
    expect_file_error(text, 2, "line longer than 256 characters");
}

static void expect_set_error(const char *assignment, const char *msg)
{
    fb_board_config c, before;
    char err[256] = "";

    fb_board_config_default(&c);
    before = c;
    assert_int_equal(fb_board_config_set(&c, assignment, err, sizeof err), -1);
    assert_string_equal(err, msg);
    expect_cfg_equal(&c, &before);
}

static void test_assignments(void **state)
{
    fb_board_config c;
    char err[256] = "";

    (void)state;
    fb_board_config_default(&c);
    assert_int_equal(fb_board_config_set(&c, "paint=3", err, sizeof err), 0);
    assert_int_equal(c.line[FB_ACT_PAINT], 3);
    assert_int_equal(fb_board_config_set(&c, "chip=gpiochip1", err, sizeof err), 0);
    assert_string_equal(c.chip, "gpiochip1");
    assert_int_equal(fb_board_config_set(&c, "active_low=0", err, sizeof err), 0);
    assert_int_equal(c.active_low, 0);
    assert_int_equal(fb_board_config_set(&c, "bias=disable", err, sizeof err), 0);
    assert_int_equal(c.bias, FB_BIAS_DISABLE);
    assert_int_equal(fb_board_config_set(&c, "bias=as-is", err, sizeof err), 0);
    assert_int_equal(c.bias, FB_BIAS_AS_IS);
    assert_int_equal(fb_board_config_set(&c, "quit=-1", err, sizeof err), 0);
    assert_int_equal(c.line[FB_ACT_QUIT], -1);
    assert_int_equal(fb_board_config_set(&c, "next=none", err, sizeof err), 0);
    assert_int_equal(c.line[FB_ACT_NEXT], -1);
    assert_int_equal(fb_board_config_set(&c, "right 16", err, sizeof err), 0);  /* quit's old line, now free */
    assert_int_equal(c.line[FB_ACT_ORBIT_RIGHT], 16);
    assert_int_equal(fb_board_config_set(&c, "right=16", err, sizeof err), 0);  /* its own line again */
    assert_int_equal(fb_board_config_set(&c, "debounce_ms=50", err, sizeof err), 0);
    assert_int_equal(c.debounce_ms, 50);
    assert_int_equal(c.line[FB_ACT_INC], 13);  /* untouched */

    expect_set_error("paint=5", "offset 5 for paint already used by next");
    expect_set_error("foo=1", "unknown setting 'foo'");
    expect_set_error("next=x", "bad number 'x' for next");
    expect_set_error("next=1024", "offset 1024 for next out of 0..1023 (-1: no button)");
    expect_set_error("next=", "missing value for 'next'");
    expect_set_error("active_low=yes", "bad active_low 'yes' (0 or 1)");
    expect_set_error("debounce_ms=-1", "bad number '-1' for debounce_ms (0..10000)");
    expect_set_error("", "empty setting");
}

static void test_key_decoder(void **state)
{
    static const struct { const char *bytes; fb_action a; } keys[] = {
        { "n", FB_ACT_NEXT }, { "]", FB_ACT_NEXT }, { "b", FB_ACT_PREV }, { "[", FB_ACT_PREV },
        { "+", FB_ACT_INC }, { "=", FB_ACT_INC }, { "-", FB_ACT_DEC }, { "_", FB_ACT_DEC },
        { "a", FB_ACT_ORBIT_LEFT }, { ",", FB_ACT_ORBIT_LEFT }, { "d", FB_ACT_ORBIT_RIGHT },
        { ".", FB_ACT_ORBIT_RIGHT }, { " ", FB_ACT_PAINT }, { "p", FB_ACT_PAINT }, { "q", FB_ACT_QUIT },
        { "\033[A", FB_ACT_INC }, { "\033[B", FB_ACT_DEC }, { "\033[C", FB_ACT_NEXT },
        { "\033[D", FB_ACT_PREV }, { "\033OA", FB_ACT_INC }, { "\033[1;5C", FB_ACT_NEXT },
        { "\033\033[D", FB_ACT_PREV }, { "\033q", FB_ACT_QUIT },
        { "\n", FB_ACT_NONE }, { "\r", FB_ACT_NONE }, { "x", FB_ACT_NONE }, { "N", FB_ACT_NONE },
        { "Q", FB_ACT_NONE }, { "\033", FB_ACT_NONE }, { "\033[5~", FB_ACT_NONE }, { "\033[H", FB_ACT_NONE },
        { "\xff", FB_ACT_NONE },
    };
    size_t i, j;

    (void)state;
    for (i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        fb_key_decoder d;
        fb_action got = FB_ACT_NONE, a;
        int n = 0;

        fb_key_decoder_init(&d);
        for (j = 0; keys[i].bytes[j]; j++) {
            a = fb_key_decoder_feed(&d, (unsigned char)keys[i].bytes[j]);
            if (a != FB_ACT_NONE) {
                got = a;
                n++;
                assert_null(keys[i].bytes[j + 1] ? "an action before the last byte" : NULL);
            }
        }
        assert_int_equal(n, keys[i].a != FB_ACT_NONE);
        assert_int_equal(got, keys[i].a);
    }
}

/* Read actions until none comes within timeout_ms; returns how many, the result in *last. */
static int drain(fb_input *in, fb_action *out, int max, int timeout_ms, int *last)
{
    char err[256] = "";
    fb_action a;
    int n = 0, r;

    while ((r = fb_input_next(in, timeout_ms, &a, err, sizeof err)) == 1) {
        assert_true(n < max);
        out[n++] = a;
    }
    *last = r;
    return n;
}

static void put(int fd, const char *s)
{
    assert_int_equal(write(fd, s, strlen(s)), (ssize_t)strlen(s));
}

static void test_keys_pipe(void **state)
{
    static const fb_action want[] = {
        FB_ACT_NEXT, FB_ACT_PREV, FB_ACT_INC, FB_ACT_DEC, FB_ACT_ORBIT_LEFT, FB_ACT_ORBIT_RIGHT,
        FB_ACT_PAINT, FB_ACT_PAINT, FB_ACT_NEXT, FB_ACT_PREV, FB_ACT_INC, FB_ACT_DEC,
        FB_ACT_ORBIT_LEFT, FB_ACT_ORBIT_RIGHT, FB_ACT_INC,   /* the first write */
        FB_ACT_DEC, FB_ACT_NEXT, FB_ACT_PREV,                   /* arrows split over writes */
        FB_ACT_PAINT, FB_ACT_QUIT, FB_ACT_NEXT,                 /* the last write */
    };
    fb_action got[64];
    char err[256] = "";
    int p[2], n, last, i;
    fb_input *in;

    (void)state;
    assert_int_equal(pipe(p), 0);
    in = fb_input_open(NULL, p[0], err, sizeof err);
    assert_non_null(in);

    put(p[1], "nb+-ad p\n][=_,.\033[A\033[");
    n = drain(in, got, 64, 0, &last);
    assert_int_equal(n, 15);
    assert_int_equal(last, 0);  /* nothing more yet: a timeout, not the end */
    put(p[1], "B");
    n += drain(in, got + n, 64 - n, 0, &last);
    put(p[1], "\033");
    n += drain(in, got + n, 64 - n, 0, &last);
    put(p[1], "[C\033");
    n += drain(in, got + n, 64 - n, 0, &last);
    put(p[1], "[");
    n += drain(in, got + n, 64 - n, 0, &last);
    put(p[1], "D");
    n += drain(in, got + n, 64 - n, 0, &last);
    /* Ignored bytes; "\033 ": the lone ESC is dropped, the space paints; "\033n": next. */
    put(p[1], "xyz\r\n\033 q\033n");
    close(p[1]);
    n += drain(in, got + n, 64 - n, 1000, &last);
    assert_int_equal(last, -1);  /* EOF and no GPIO: the end */
    assert_int_equal(n, (int)(sizeof want / sizeof want[0]));
    for (i = 0; i < n; i++)
        assert_string_equal(fb_action_name(got[i]), fb_action_name(want[i]));
    /* The end stays the end. */
    assert_int_equal(fb_input_next(in, 0, &got[0], err, sizeof err), -1);
    fb_input_close(in);
    close(p[0]);
}

static void test_keys_file(void **state)
{
    const char *p = write_tmp("q\n\033[Dp");
    fb_action got[8];
    char err[256] = "";
    int fd = open(p, O_RDONLY), n, last;
    fb_input *in;

    (void)state;
    assert_true(fd >= 0);
    in = fb_input_open(NULL, fd, err, sizeof err);
    assert_non_null(in);
    n = drain(in, got, 8, -1, &last);
    assert_int_equal(last, -1);
    assert_int_equal(n, 3);
    assert_int_equal(got[0], FB_ACT_QUIT);
    assert_int_equal(got[1], FB_ACT_PREV);
    assert_int_equal(got[2], FB_ACT_PAINT);
    fb_input_close(in);
    close(fd);
    unlink(p);
}

static long long mono_ms(void)
{
    struct timespec ts;

    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (long long)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

static void test_timeout_and_ignored_bytes(void **state)
{
    char err[256] = "";
    fb_action a;
    int p[2];
    long long t0;
    fb_input *in;

    (void)state;
    assert_int_equal(pipe(p), 0);
    in = fb_input_open(NULL, p[0], err, sizeof err);
    assert_non_null(in);
    t0 = mono_ms();
    assert_int_equal(fb_input_next(in, 60, &a, err, sizeof err), 0);
    assert_true(mono_ms() - t0 >= 55);
    /* Bytes without an action do not end the wait early... */
    put(p[1], "\n\nxyz");
    t0 = mono_ms();
    assert_int_equal(fb_input_next(in, 60, &a, err, sizeof err), 0);
    assert_true(mono_ms() - t0 >= 55);
    /* ...nor make it longer than asked. */
    assert_true(mono_ms() - t0 < 1000);
    fb_input_close(in);
    close(p[0]);
    close(p[1]);
}

static void on_alarm(int sig)
{
    (void)sig;
}

static void test_signal_interrupts(void **state)
{
    struct sigaction sa, old;
    struct sigevent sev;
    struct itimerspec its;
    timer_t timer;
    char err[256] = "";
    fb_action a;
    int p[2];
    long long t0;
    fb_input *in;

    (void)state;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_alarm;  /* no SA_RESTART, like a stop-flag handler */
    sigemptyset(&sa.sa_mask);
    assert_int_equal(sigaction(SIGALRM, &sa, &old), 0);
    memset(&sev, 0, sizeof sev);
    sev.sigev_notify = SIGEV_SIGNAL;
    sev.sigev_signo = SIGALRM;
    assert_int_equal(timer_create(CLOCK_MONOTONIC, &sev, &timer), 0);
    memset(&its, 0, sizeof its);
    its.it_value.tv_nsec = 50 * 1000000L;

    assert_int_equal(pipe(p), 0);
    in = fb_input_open(NULL, p[0], err, sizeof err);
    assert_non_null(in);
    t0 = mono_ms();
    assert_int_equal(timer_settime(timer, 0, &its, NULL), 0);
    assert_int_equal(fb_input_next(in, -1, &a, err, sizeof err), 0);  /* forever, but for the signal */
    assert_true(mono_ms() - t0 < 5000);
    fb_input_close(in);
    close(p[0]);
    close(p[1]);
    timer_delete(timer);
    sigaction(SIGALRM, &old, NULL);
}

static void test_no_inputs(void **state)
{
    char err[256] = "";
    fb_action a;
    fb_input *in;

    (void)state;
    in = fb_input_open(NULL, -1, err, sizeof err);
    assert_non_null(in);
    assert_int_equal(fb_input_next(in, -1, &a, err, sizeof err), -1);
    fb_input_close(in);
    fb_input_close(NULL);
}

static void test_bad_key_fd(void **state)
{
    char err[256] = "";
    fb_action a;
    int p[2];
    fb_input *in;

    (void)state;
    assert_int_equal(pipe(p), 0);
    in = fb_input_open(NULL, p[0], err, sizeof err);
    assert_non_null(in);
    close(p[0]);
    close(p[1]);
    assert_int_equal(fb_input_next(in, 100, &a, err, sizeof err), -2);
    assert_non_null(strstr(err, "is not open"));
    fb_input_close(in);
}

/* Raw mode and its restoring, on a pseudo-terminal (skipped without one). */
static void test_tty_raw_and_restore(void **state)
{
    struct termios before, during, after;
    char err[256] = "";
    fb_action a;
    int m, s;
    fb_input *in;

    (void)state;
    m = posix_openpt(O_RDWR | O_NOCTTY);
    if (m < 0 || grantpt(m) != 0 || unlockpt(m) != 0) {
        if (m >= 0)
            close(m);
        skip();
    }
    s = open(ptsname(m), O_RDWR | O_NOCTTY);
    if (s < 0) {
        close(m);
        skip();
    }
    assert_int_equal(tcgetattr(s, &before), 0);
    assert_true(before.c_lflag & ICANON);
    assert_true(before.c_lflag & ECHO);
    in = fb_input_open(NULL, s, err, sizeof err);
    assert_non_null(in);
    assert_int_equal(tcgetattr(s, &during), 0);
    assert_false(during.c_lflag & ICANON);
    assert_false(during.c_lflag & ECHO);
    assert_true(during.c_lflag & ISIG);  /* ^C still stops the program */
    /* A key arrives without a newline. */
    put(m, "n");
    assert_int_equal(fb_input_next(in, 2000, &a, err, sizeof err), 1);
    assert_int_equal(a, FB_ACT_NEXT);
    fb_input_close(in);
    assert_int_equal(tcgetattr(s, &after), 0);
    assert_int_equal(after.c_lflag, before.c_lflag);
    assert_int_equal(after.c_iflag, before.c_iflag);
    assert_int_equal(after.c_cc[VMIN], before.c_cc[VMIN]);
    close(s);
    close(m);
}

static void test_debounce(void **state)
{
    const long long ms = 1000000;
    fb_button_state s;

    (void)state;
    memset(&s, 0, sizeof s);
    /* QEMU's power button: up, down 0.1 s later; again 2 s on. */
    assert_true(fb_button_edge(&s, 1, 1000 * ms, 30));
    assert_false(fb_button_edge(&s, 0, 1100 * ms, 30));
    assert_true(fb_button_edge(&s, 1, 3000 * ms, 30));
    assert_false(fb_button_edge(&s, 0, 3100 * ms, 30));
    /* A bouncing press: one press. */
    assert_true(fb_button_edge(&s, 1, 5000 * ms, 30));
    assert_false(fb_button_edge(&s, 0, 5001 * ms, 30));
    assert_false(fb_button_edge(&s, 1, 5002 * ms, 30));
    assert_false(fb_button_edge(&s, 0, 5004 * ms, 30));
    assert_false(fb_button_edge(&s, 1, 5006 * ms, 30));
    /* A bouncing release 0.2 s later: no press. */
    assert_false(fb_button_edge(&s, 0, 5200 * ms, 30));
    assert_false(fb_button_edge(&s, 1, 5201 * ms, 30));
    assert_false(fb_button_edge(&s, 0, 5203 * ms, 30));
    /* Exactly debounce_ms of quiet is enough; just under is not. */
    assert_true(fb_button_edge(&s, 1, 5233 * ms, 30));
    assert_false(fb_button_edge(&s, 0, 5262 * ms, 30));
    assert_false(fb_button_edge(&s, 1, 5291 * ms, 30));
    /* debounce 0 keeps everything; a clock stepping back counts as quiet. */
    assert_true(fb_button_edge(&s, 1, 5291 * ms, 0));
    assert_true(fb_button_edge(&s, 1, 10 * ms, 30));
}

static void expect_open_error(const fb_board_config *c, const char *msg)
{
    char err[256] = "";
    fb_input *in = fb_input_open(c, -1, err, sizeof err);

    assert_null(in);
    assert_string_equal(err, msg);
}

static void test_gpio_errors(void **state)
{
    fb_board_config c;

    (void)state;
    fb_board_config_default(&c);
    strcpy(c.chip, "gpiochip99");
    expect_open_error(&c, "gpiochip99: no such GPIO chip");
    strcpy(c.chip, "/dev/gpiochip99");
    expect_open_error(&c, "/dev/gpiochip99: no such GPIO chip");
    strcpy(c.chip, "no-such-label");
    expect_open_error(&c, "no-such-label: no such GPIO chip");
    strcpy(c.chip, "/dev/null");  /* a character device, not a GPIO chip */
    expect_open_error(&c, "/dev/null: not a GPIO chip");
    /* A hand-made config gets the checks a file gets, before any chip is opened. */
    fb_board_config_default(&c);
    c.line[FB_ACT_PAINT] = 5;
    expect_open_error(&c, "gpiochip0: line 5 given to both next and paint");
    fb_board_config_default(&c);
    c.line[FB_ACT_QUIT] = 5000;
    expect_open_error(&c, "gpiochip0: line 5000 for quit out of 0..1023");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_action_names),
        cmocka_unit_test(test_defaults_are_rpi_conf),
        cmocka_unit_test(test_qemu_virt_conf),
        cmocka_unit_test(test_good_file),
        cmocka_unit_test(test_file_errors),
        cmocka_unit_test(test_file_missing),
        cmocka_unit_test(test_file_long_line),
        cmocka_unit_test(test_assignments),
        cmocka_unit_test(test_key_decoder),
        cmocka_unit_test(test_keys_pipe),
        cmocka_unit_test(test_keys_file),
        cmocka_unit_test(test_timeout_and_ignored_bytes),
        cmocka_unit_test(test_signal_interrupts),
        cmocka_unit_test(test_no_inputs),
        cmocka_unit_test(test_bad_key_fd),
        cmocka_unit_test(test_tty_raw_and_restore),
        cmocka_unit_test(test_debounce),
        cmocka_unit_test(test_gpio_errors),
    };

    return cmocka_run_group_tests(tests, NULL, NULL);
}
