/* main.c - zalpha-fb: the report's testbed on a Linux board.
 *
 *   zalpha-fb [options] SCENE
 *
 * Shows the scene as an anaglyph wire frame, with the 48 valuator bars of
 * its first patch, on the framebuffer; buttons (GPIO lines through libgpiod) or
 * keys select and change valuators, orbit the eye and paint.  A paint builds
 * the light buffers and paints with a progress bar, streams the image a
 * scanline at a time, saves the scene and the image, and returns to the
 * wire frame on the next press.
 *
 * Exit status: 0 done, 1 scene, device or input error, 2 usage error.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <unistd.h>

#include "board_config.h"
#include "console.h"
#include "fb_device.h"
#include "input.h"
#include "paint.h"
#include "budget_note.h"
#include "scene_file.h"
#include "screen.h"
#include "cli_option.h"
#include "za_version.h"

#define ERR_MAX 512
#define NUM_MAX 1000000L /* --fb-file's numbers; fb_open_file checks the real ranges */

typedef struct {
    const char *scene, *fb, *tty, *save_dir;
    const char *file_path;
    int file_w, file_h, file_bpp, file_stride;
    int keys, gpio;
    fb_board_config board;
    za_options opt;
} fb_args;

static volatile sig_atomic_t stop_requested;
static int wake_pipe[2] = {-1, -1}; /* the handler writes a byte: waits end at once */
static za_scene scene;

static void on_signal(int sig)
{
    int saved = errno;
    (void)sig;
    stop_requested = 1;
    if (wake_pipe[1] >= 0 && write(wake_pipe[1], "", 1) < 0) {
        /* full: a byte is already waiting */
    }
    errno = saved;
}

static void say(const char *msg)
{
    fprintf(stderr, "zalpha-fb: %s\n", msg);
}

static void usage(FILE *f)
{
    fputs("usage: zalpha-fb [options] SCENE\n"
          "       zalpha-fb --help | --version\n"
          "  --fb DEV              framebuffer device (default /dev/fb0)\n"
          "  --fb-file PATH W H BPP STRIDE\n"
          "                        a file standing in for the device (BPP 16, 24 or 32)\n"
          "  --tty DEV|none        virtual terminal kept in graphics mode while drawing\n"
          "                        (default /dev/tty0 with --fb, none with --fb-file)\n"
          "  --keys                read keys from the terminal (standard input)\n"
          "  --gpio-config FILE    button lines (targets/fbdev/boards/*.conf);\n"
          "                        default: the Raspberry Pi header, see rpi.conf\n"
          "  --gpio KEY=VALUE      one setting on top, e.g. paint=3, chip=gpiochip1\n"
          "  --save-dir DIR        where each paint's scene and image go (default .)\n"
          "  --no-save             save nothing\n"
          "  --shadow soft|fossum|hard|reference[=K]   area-light shadows (default soft)\n"
          "GPIO buttons are used unless --keys is given alone.  Keys: n/] next and\n"
          "b/[ previous valuator, +/- change it (arrows too), a/d orbit the eye,\n"
          "space or p paint, q quit.\n",
          f);
}

static int usage_error(const char *msg, const char *arg)
{
    fprintf(stderr, "zalpha-fb: %s%s%s\n", msg, arg ? " " : "", arg ? arg : "");
    usage(stderr);
    return 2;
}

/* 0: run; 1: help or the version printed; 2: usage error printed. */
static int parse_args(int argc, char **argv, fb_args *a)
{
    char err[ERR_MAX];
    int gpio_given = 0, n_sets = 0;
    const char *sets[64]; /* --gpio KEY=VALUE, applied on top of the file */
    memset(a, 0, sizeof *a);
    a->fb = "/dev/fb0";
    a->save_dir = ".";
    fb_board_config_default(&a->board);
    za_options_default(&a->opt);
    for (int i = 1; i < argc; i++) {
        const char *s = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            usage(stdout);
            return 1;
        } else if (!strcmp(s, "--version")) {
            printf("zalpha-fb %s\n", ZA_VERSION);
            return 1;
        } else if (!strcmp(s, "--fb") || !strcmp(s, "--tty") || !strcmp(s, "--save-dir") ||
                   !strcmp(s, "--gpio-config") || !strcmp(s, "--gpio") || !strcmp(s, "--shadow")) {
            if (!val)
                return usage_error("missing value after", s);
            i++;
            if (!strcmp(s, "--fb"))
                a->fb = val;
            else if (!strcmp(s, "--tty"))
                a->tty = val;
            else if (!strcmp(s, "--save-dir"))
                a->save_dir = val;
            else if (!strcmp(s, "--shadow")) {
                if (cli_shadow_parse(val, &a->opt) != 0)
                    return usage_error("--shadow takes soft, fossum, hard, reference or reference=K, not", val);
            } else if (!strcmp(s, "--gpio")) {
                if (n_sets == (int)(sizeof sets / sizeof sets[0]))
                    return usage_error("too many --gpio settings", NULL);
                sets[n_sets++] = val;
                gpio_given = 1;
            } else {
                if (fb_board_config_load(&a->board, val, err, sizeof err)) {
                    fprintf(stderr, "%s\n", err);
                    return 2;
                }
                gpio_given = 1;
            }
        } else if (!strcmp(s, "--fb-file")) {
            if (i + 5 >= argc)
                return usage_error("--fb-file takes PATH W H BPP STRIDE", NULL);
            a->file_path = argv[i + 1];
            if (cli_int_parse(argv[i + 2], -NUM_MAX, NUM_MAX, &a->file_w) ||
                cli_int_parse(argv[i + 3], -NUM_MAX, NUM_MAX, &a->file_h) ||
                cli_int_parse(argv[i + 4], -NUM_MAX, NUM_MAX, &a->file_bpp) ||
                cli_int_parse(argv[i + 5], -NUM_MAX, NUM_MAX, &a->file_stride))
                return usage_error("--fb-file: W H BPP STRIDE must be whole numbers", NULL);
            i += 5;
        } else if (!strcmp(s, "--keys")) {
            a->keys = 1;
        } else if (!strcmp(s, "--no-save")) {
            a->save_dir = NULL;
        } else if (s[0] == '-' && s[1]) {
            return usage_error("unknown option", s);
        } else if (a->scene) {
            return usage_error("more than one scene", s);
        } else {
            a->scene = s;
        }
    }
    for (int i = 0; i < n_sets; i++)
        if (fb_board_config_set(&a->board, sets[i], err, sizeof err)) {
            fprintf(stderr, "zalpha-fb: --gpio %s\n", err);
            return 2;
        }
    if (!a->scene)
        return usage_error("no scene file", NULL);
    a->gpio = gpio_given || !a->keys;
    if (!a->tty)
        a->tty = a->file_path ? "none" : "/dev/tty0";
    return 0;
}

typedef struct {
    fb_args *args;
    fb_device fb;
    fb_screen screen;
    fb_input *input;
    fb_console console;
    za_testbed tb;
} fb_app;

static void show_wire(fb_app *app, fb_draw what)
{
    if (what == FB_DRAW_ALL)
        za_wire_draw(&scene, 0); /* the camera was checked when the scene loaded */
    fb_screen_wire(&app->screen, &app->tb, what);
    fb_flush(&app->fb);
}

static int paint(fb_app *app)
{
    fb_paint_result r;
    char err[ERR_MAX], msg[ERR_MAX + 64];
    say("mode paint");
    if (fb_paint(&app->screen, &scene, &app->args->opt, app->args->save_dir, &stop_requested, &r, err,
                 sizeof err) < 0) {
        say(err);
        return -1;
    }
    budget_note(app->args->scene, &scene, &r.stats);
    snprintf(msg, sizeof msg, "paint %s progress=%d rows=%d ms=%ld", r.stopped ? "stopped" : "done",
             r.progress_draws, r.rows, r.ms);
    say(msg);
    if (r.scene_path[0])
        fprintf(stderr, "zalpha-fb: saved %s %s\n", r.scene_path, r.image_path);
    return 0;
}

/* The testbed's loop: wire frame, changes, paint, back on the next press. */
static int run(fb_app *app)
{
    char err[ERR_MAX];
    int painted = 0;
    fb_screen_clear(&app->screen); /* whatever the console left */
    show_wire(app, FB_DRAW_ALL);
    say("mode wire");
    while (!stop_requested) {
        fb_action act;
        int r = fb_input_next(app->input, -1, &act, err, sizeof err);
        if (r == 0)
            continue;
        if (r == -1)
            return 0; /* scripted keys ran out */
        if (r < 0) {
            say(err);
            return -1;
        }
        if (act == FB_ACT_QUIT)
            return 0;
        if (painted) {
            /* any press leaves the painted image */
            painted = 0;
            show_wire(app, FB_DRAW_ALL);
            say("mode wire");
            continue;
        }
        switch (act) {
        case FB_ACT_NEXT:
        case FB_ACT_PREV:
            za_testbed_select(&app->tb, act == FB_ACT_NEXT ? 1 : -1);
            show_wire(app, FB_DRAW_BARS);
            break;
        case FB_ACT_INC:
        case FB_ACT_DEC:
            za_testbed_adjust(&app->tb, act == FB_ACT_INC ? 1 : -1);
            show_wire(app, FB_DRAW_ALL);
            break;
        case FB_ACT_ORBIT_LEFT:
        case FB_ACT_ORBIT_RIGHT:
            za_testbed_orbit(&app->tb, act == FB_ACT_ORBIT_RIGHT ? 1 : -1);
            show_wire(app, FB_DRAW_ALL);
            break;
        case FB_ACT_PAINT:
            if (paint(app) < 0)
                return -1;
            fb_input_drain(app->input); /* presses made while painting do not leave the image */
            painted = 1;
            break;
        default:
            break;
        }
    }
    return 0;
}

/* Everything that can fail is opened before anything is drawn, so an error
 * leaves the screen as it was: the inputs first (they touch nothing), then
 * the framebuffer (a stand-in file is created or grown here), the console
 * last. */
static int open_all(fb_app *app, char *err, size_t errlen)
{
    fb_args *a = app->args;
    int ok;
    app->input = fb_input_open(a->gpio ? &a->board : NULL, a->keys ? 0 : -1, err, errlen);
    if (!app->input)
        return -1;
    fb_input_wake_on(app->input, wake_pipe[0]);
    ok = a->file_path ? fb_open_file(&app->fb, a->file_path, a->file_w, a->file_h, a->file_bpp,
                                     a->file_stride, err, errlen)
                      : fb_open_device(&app->fb, a->fb, err, errlen);
    if (ok < 0)
        return -1;
    if (app->fb.width < ZA_SCREEN_MIN_W || app->fb.height < ZA_SCREEN_MIN_H) {
        snprintf(err, errlen, "%s: a %dx%d screen is smaller than the testbed's %dx%d",
                 a->file_path ? a->file_path : a->fb, app->fb.width, app->fb.height, ZA_SCREEN_MIN_W,
                 ZA_SCREEN_MIN_H);
        return -1;
    }
    if (fb_screen_init(&app->screen, &app->fb, scene.width, scene.height) < 0) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    if (strcmp(a->tty, "none") != 0 && fb_console_graphics(&app->console, a->tty, err, errlen) < 0)
        return -1;
    return 0;
}

static void close_all(fb_app *app)
{
    const char *mode = fb_console_restore(&app->console);
    if (app->console.fd == -2)
        say("could not restore the console's mode");
    fb_input_close(app->input);
    fb_screen_free(&app->screen);
    fb_close(&app->fb);
    if (mode) {
        char msg[64];
        snprintf(msg, sizeof msg, "console restored (%s)", mode);
        say(msg);
    }
}

int main(int argc, char **argv)
{
    fb_args args;
    fb_app app;
    char err[ERR_MAX];
    struct sigaction sa;
    int r = parse_args(argc, argv, &args), status;
    za_status zs;
    if (r)
        return r == 1 ? 0 : 2;
    if (scene_file_load(args.scene, &scene) != 0)
        return 1;
    memset(&app, 0, sizeof app);
    app.args = &args;
    app.fb.fd = -1;
    app.console.fd = -1;
    za_testbed_init(&app.tb, &scene);
    zs = za_wire_draw(&scene, 0);
    if (zs != ZA_OK) {
        fprintf(stderr, "%s: %s\n", args.scene, za_status_message(zs));
        return 1;
    }
    if (pipe(wake_pipe) != 0 || fcntl(wake_pipe[0], F_SETFL, O_NONBLOCK) != 0 ||
        fcntl(wake_pipe[1], F_SETFL, O_NONBLOCK) != 0) {
        perror("zalpha-fb: pipe");
        return 1;
    }
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal; /* no SA_RESTART: a wait returns at once */
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    if (open_all(&app, err, sizeof err) < 0) {
        say(err);
        close_all(&app);
        return 1;
    }
    status = run(&app) < 0 ? 1 : 0;
    close_all(&app);
    fprintf(stderr, "zalpha-fb: exit %d\n", status);
    return status;
}
