/* fuzz_board.c - board config files, and each of their lines as a
 * command-line assignment (--gpio KEY=VALUE).
 *
 * Properties (board_config.h): a loaded config is a valid board (offsets in
 * -1..FB_MAX_OFFSET, no line shared by two actions, settings in range); an
 * error leaves the config as it was and says where, "path:line: ..." for a
 * file. */
#include <string.h>

#include "board_config.h"
#include "fuzz.h"

static void check_valid(const fb_board_config *c)
{
    FUZZ_CHECK(memchr(c->chip, '\0', sizeof c->chip) != NULL && c->chip[0] != '\0');
    FUZZ_CHECK(c->line[FB_ACT_NONE] == -1);
    for (int a = 1; a < FB_ACT_COUNT; a++) {
        FUZZ_CHECK(c->line[a] >= -1 && c->line[a] <= FB_MAX_OFFSET);
        for (int b = 1; b < a; b++)
            FUZZ_CHECK(c->line[a] < 0 || c->line[a] != c->line[b]);
    }
    FUZZ_CHECK(c->active_low == 0 || c->active_low == 1);
    FUZZ_CHECK(c->bias >= FB_BIAS_AS_IS && c->bias <= FB_BIAS_DISABLE);
    FUZZ_CHECK(c->debounce_ms >= 0 && c->debounce_ms <= FB_MAX_DEBOUNCE_MS);
}

/* Each line (up to its newline or a NUL) as an assignment on top of c. */
static void assign_lines(fb_board_config *c, const uint8_t *data, size_t size)
{
    char s[512], err[300];
    size_t i = 0;

    while (i < size) {
        size_t n = 0;
        fb_board_config before = *c;
        for (; i < size && data[i] != '\n'; i++)
            if (n < sizeof s - 1)
                s[n++] = (char)data[i];
        i++; /* the newline */
        s[n] = '\0';
        err[0] = '\0';
        if (fb_board_config_set(c, s, err, sizeof err) != 0)
            FUZZ_CHECK(err[0] != '\0' && memcmp(&before, c, sizeof before) == 0);
        check_valid(c);
    }
}

int fuzz_board(const uint8_t *data, size_t size)
{
    fb_board_config c, before;
    char err[300] = "";
    const char *path = fuzz_file(data, size);

    fb_board_config_default(&c);
    before = c;
    if (fb_board_config_load(&c, path, err, sizeof err) == 0) {
        check_valid(&c);
    } else {
        FUZZ_CHECK(memcmp(&before, &c, sizeof c) == 0);
        FUZZ_CHECK(strncmp(err, path, strlen(path)) == 0 && err[strlen(path)] == ':');
    }
    fb_board_config_default(&c);
    assign_lines(&c, data, size);
    return 0;
}
