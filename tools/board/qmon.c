/* qmon.c - one command to QEMU's human monitor on a unix socket.
 *
 *   qmon [-e] SOCKET TIMEOUT_S COMMAND...
 *
 * Connects to the monitor (QEMU started with
 * -monitor unix:SOCKET,server=on,wait=off), waits for the "(qemu) "
 * prompt, sends the words of COMMAND joined by spaces, and waits for the
 * next prompt, which QEMU prints once the command has finished (for
 * `screendump` the file is written by then).  The monitor's reply, less
 * the echoed command and terminal escapes, goes to stdout.  Every wait is
 * bounded by TIMEOUT_S seconds in all.
 *
 * Exit status 0; 1 when the socket cannot be reached, QEMU does not answer
 * in time, or the reply is an error: a line of the monitor's error forms
 * ("Error: ...", "unknown command: ...", a usage error followed by
 * 'Try "help ..."'), or with -e (for commands whose normal reply is empty,
 * such as screendump and system_powerdown) any non-blank reply.  On an
 * error the reply also goes to stderr, after "qmon: 'COMMAND': ", so that a
 * caller capturing stderr shows the cause.  Used by
 * tools/board/board_test.sh instead of socat or nc, which a fresh Debian
 * does not have.
 */
#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#define PROMPT "(qemu) "

static char buf[65536];
static size_t len;

static long long now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (long long)t.tv_sec * 1000 + t.tv_nsec / 1000000;
}

/* Reads until the buffer ends with the prompt; 0, or -1 on EOF / time-out. */
static int read_prompt(int fd, long long deadline)
{
    for (;;) {
        struct pollfd p;
        long long left = deadline - now_ms();
        ssize_t n;
        if (len >= strlen(PROMPT) && !memcmp(buf + len - strlen(PROMPT), PROMPT, strlen(PROMPT)))
            return 0;
        if (left <= 0)
            return -1;
        p.fd = fd;
        p.events = POLLIN;
        if (poll(&p, 1, (int)(left > 1000 ? 1000 : left)) < 0 && errno != EINTR)
            return -1;
        if (!(p.revents & (POLLIN | POLLHUP)))
            continue;
        if (len == sizeof buf - 1)
            len = 0; /* keep only the tail of a very long reply */
        n = read(fd, buf + len, sizeof buf - 1 - len);
        if (n <= 0)
            return -1;
        len += (size_t)n;
    }
}

/* The reply: what follows the echoed command line (readline redraws it
 * character by character, with escapes), less the prompt and carriage
 * returns; into buf, NUL-terminated.  Returns its length. */
static size_t take_reply(void)
{
    size_t i = 0, o = 0, end = len - strlen(PROMPT);
    while (i < end && buf[i] != '\n')
        i++;
    for (i++; i < end; i++)
        if (buf[i] != '\r')
            buf[o++] = buf[i];
    buf[o] = 0;
    return o;
}

static int starts(const char *s, const char *p) { return !strncmp(s, p, strlen(p)); }

/* 1 when the reply holds one of HMP's error forms (or, with any_text, any
 * non-blank character). */
static int is_error(const char *r, int any_text)
{
    const char *l;
    if (any_text) {
        for (l = r; *l; l++)
            if (*l != ' ' && *l != '\t' && *l != '\n')
                return 1;
        return 0;
    }
    for (l = r; *l; l = strchr(l, '\n') ? strchr(l, '\n') + 1 : l + strlen(l))
        if (starts(l, "Error: ") || starts(l, "unknown command:") || starts(l, "Try \"help"))
            return 1;
    return 0;
}

int main(int argc, char **argv)
{
    struct sockaddr_un sa;
    char cmd[4096];
    size_t c = 0;
    long long deadline;
    int fd, i, empty = 0;
    if (argc > 1 && !strcmp(argv[1], "-e")) {
        empty = 1;
        argv++, argc--;
    }
    if (argc < 4) {
        fprintf(stderr, "usage: qmon [-e] SOCKET TIMEOUT_S COMMAND...\n");
        return 2;
    }
    deadline = now_ms() + atoi(argv[2]) * 1000LL;
    for (i = 3; i < argc; i++) {
        size_t n = strlen(argv[i]);
        if (c + n + 2 > sizeof cmd) {
            fprintf(stderr, "qmon: command too long\n");
            return 2;
        }
        if (c)
            cmd[c++] = ' ';
        memcpy(cmd + c, argv[i], n);
        c += n;
    }
    cmd[c] = 0;
    memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    if (strlen(argv[1]) >= sizeof sa.sun_path) {
        fprintf(stderr, "qmon: socket path too long: %s\n", argv[1]);
        return 2;
    }
    strcpy(sa.sun_path, argv[1]);
    fd = socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd < 0 || connect(fd, (struct sockaddr *)&sa, sizeof sa) != 0) {
        fprintf(stderr, "qmon: cannot connect to %s: %s\n", argv[1], strerror(errno));
        return 1;
    }
    if (read_prompt(fd, deadline) != 0) {
        fprintf(stderr, "qmon: no monitor prompt on %s within %s s\n", argv[1], argv[2]);
        return 1;
    }
    len = 0;
    cmd[c] = '\n';
    if (write(fd, cmd, c + 1) != (ssize_t)(c + 1)) {
        fprintf(stderr, "qmon: write to %s: %s\n", argv[1], strerror(errno));
        return 1;
    }
    cmd[c] = 0;
    if (read_prompt(fd, deadline) != 0) {
        fprintf(stderr, "qmon: '%s' not finished within %s s\n", cmd, argv[2]);
        return 1;
    }
    close(fd);
    take_reply();
    fputs(buf, stdout);
    if (is_error(buf, empty)) {
        size_t n = strlen(buf);
        while (n && buf[n - 1] == '\n')
            buf[--n] = 0;
        fflush(stdout);
        fprintf(stderr, "qmon: '%s': %s\n", cmd, buf);
        return 1;
    }
    return 0;
}
