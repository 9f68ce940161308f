/* scene_round_trip.c - see scene_round_trip.h. */
#include "scene_round_trip.h"

#include <stdlib.h>
#include <string.h>

typedef struct {
    char *buf;
    size_t len, cap;
} text;

static int to_text(void *ctx, const char *s, size_t n)
{
    text *t = ctx;
    if (t->len + n > t->cap) {
        char *b = realloc(t->buf, 2 * (t->len + n));
        if (b == NULL)
            return 1;
        t->buf = b;
        t->cap = 2 * (t->len + n);
    }
    memcpy(t->buf + t->len, s, n);
    t->len += n;
    return 0;
}

static void clear_lines(za_scene *s)
{
    for (int i = 0; i < s->n_lights; i++)
        s->lights[i].line = 0;
    for (int i = 0; i < s->n_patches; i++)
        s->patches[i].line = 0;
}

za_status scene_round_trip(za_scene *s, za_scene *back, int *line)
{
    text t = {NULL, 0, 0};
    za_status st = za_scene_write(s, to_text, &t);

    *line = 0;
    if (st == ZA_OK)
        st = za_scene_parse(t.buf, t.len, back, line);
    free(t.buf);
    clear_lines(s);
    clear_lines(back);
    return st;
}
