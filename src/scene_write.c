/* scene_write.c - a scene back to scene-file text (see zalpha.h). */
#include "zalpha.h"

typedef struct {
    za_text_sink sink;
    void *ctx;
    int failed;
    char buf[256];
    size_t n;
} writer;

static void flush(writer *w)
{
    if (w->n && !w->failed && w->sink(w->ctx, w->buf, w->n))
        w->failed = 1;
    w->n = 0;
}

static void put(writer *w, const char *s)
{
    for (; *s; s++) {
        if (w->n == sizeof w->buf)
            flush(w);
        w->buf[w->n++] = *s;
    }
}

static void put_uint(writer *w, uint64_t v, int min_digits)
{
    char d[24];
    int n = 0;
    do {
        d[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v || n < min_digits);
    while (n > 0) {
        char c[2] = {d[--n], 0};
        put(w, c);
    }
}

/* Does the decimal c / 10^d parse back to the magnitude m (Q16.16)?  The
 * parser rounds to nearest, ties away from zero. */
static int round_trips(uint64_t c, uint64_t pow10, uint64_t m)
{
    return (2 * c * 65536 + pow10) / (2 * pow10) == m;
}

/* " v": the shortest decimal with at most 5 fraction digits that rounds
 * back to v.  Five always do: the nearest 5-digit decimal is within
 * 0.5e-5 of v, less than half a Q16.16 step (2^-17 = 0.76e-5). */
static void put_q16(writer *w, za_q16 v)
{
    uint64_t m = v < 0 ? (uint64_t)(-(int64_t)v) : (uint64_t)v, pow10 = 1, c = 0;
    int d;
    for (d = 0; d <= 5; d++, pow10 *= 10) {
        c = (m * pow10 * 2 + 65536) / (2 * 65536); /* nearest, ties up */
        if (round_trips(c, pow10, m))
            break;
    }
    put(w, v < 0 ? " -" : " ");
    put_uint(w, c / pow10, 1);
    if (d > 0) {
        put(w, ".");
        put_uint(w, c % pow10, d);
    }
}

static void put_vec(writer *w, const char *word, const za_vec3 *p)
{
    if (word) {
        put(w, " ");
        put(w, word);
    }
    put_q16(w, p->x);
    put_q16(w, p->y);
    put_q16(w, p->z);
}

static const char *const kind_word[] = {"point", "sphere", "rect", "segment"};

static void put_light(writer *w, const za_light *l)
{
    put(w, "light ");
    put(w, l->name);
    put(w, " ");
    put(w, kind_word[l->kind]);
    put_vec(w, NULL, &l->pos);
    if (l->kind == ZA_LIGHT_SPHERE) {
        put(w, " radius");
        put_q16(w, l->radius);
    } else if (l->kind == ZA_LIGHT_RECT) {
        put_vec(w, "edge_u", &l->edge_u);
        put_vec(w, "edge_v", &l->edge_v);
    } else if (l->kind == ZA_LIGHT_SEGMENT) {
        put_vec(w, NULL, &l->end);
    }
    put_vec(w, "color", &l->color);
    put(w, " intensity");
    put_q16(w, l->intensity);
    put(w, "\n");
}

static void put_patch(writer *w, const za_patch *p)
{
    put(w, p->basis == ZA_BASIS_BSPLINE ? "patch bspline" : "patch bezier");
    put_vec(w, "kd", &p->kd);
    put(w, "\n");
    for (int r = 0; r < 4; r++) {
        put(w, "   ");
        for (int c = 0; c < 4; c++) {
            put(w, " ");
            put_vec(w, NULL, &p->cp[4 * r + c]);
        }
        put(w, "\n");
    }
}

za_status za_scene_write(const za_scene *s, za_text_sink sink, void *ctx)
{
    writer w;
    w.sink = sink, w.ctx = ctx, w.failed = 0, w.n = 0;
    put(&w, "# written by zalpha\nsize ");
    put_uint(&w, (uint64_t)s->width, 1);
    put(&w, " ");
    put_uint(&w, (uint64_t)s->height, 1);
    put(&w, "\n");
    if (s->has_camera) {
        put(&w, "camera");
        put_vec(&w, "eye", &s->eye);
        put_vec(&w, "look", &s->look);
        put_vec(&w, "up", &s->up);
        put(&w, " fov");
        put_q16(&w, s->fov_deg);
        put(&w, "\n");
    }
    put(&w, "ambient");
    put_vec(&w, NULL, &s->ambient);
    put(&w, "\n");
    for (int i = 0; i < s->n_lights; i++)
        put_light(&w, &s->lights[i]);
    for (int i = 0; i < s->n_patches; i++)
        put_patch(&w, &s->patches[i]);
    flush(&w);
    return w.failed ? ZA_ERR_SINK : ZA_OK;
}
