/* fuzz_render.c - a scene that parses, rendered small with every --shadow
 * mode (and both --bias modes, and the six-buffer variant once).
 *
 * The work is bounded so that one input takes a fraction of a second under
 * the sanitizers, not the hours a hostile scene can take today (issue 9.4,
 * a per-frame leaf budget, is not in the core yet): the frame is clamped to
 * RENDER_MAX pixels a side, only the first RENDER_PATCHES patches are kept,
 * and make fuzz builds the core with 32 x 32 light buffers
 * (ZA_LIGHT_MAP_SIZE).  The subdivision depth cap (12) still applies.
 *
 * Properties: za_render either succeeds or refuses the scene with one of
 * the statuses a scene can earn (a camera, field of view or extent the
 * formats cannot hold); a rendered frame resolves to exactly height rows
 * of width pixels, top row first, with coverage and visibility in [0, 1]
 * and colour never negative. */
#include "cli_option.h"
#include "fuzz.h"
#include "zalpha.h"

#define RENDER_MAX 16
#define RENDER_PATCHES 8

typedef struct {
    const char *shadow, *bias;
    int six_buffers;
} variant;

static const variant variants[] = {
    {"soft", "tan", 0},   {"fossum", "const", 0}, {"hard", "tan", 0},
    {"reference=2", "const", 0}, {"soft", "tan", 1},
};

typedef struct {
    const za_scene *sc;
    int rows;
} frame_check;

static int check_row(void *ctx, const za_scanline *l)
{
    frame_check *f = ctx;
    FUZZ_CHECK(l->y == f->rows && l->width == f->sc->width && l->n_vis == f->sc->n_lights);
    for (int x = 0; x < l->width; x++) {
        FUZZ_CHECK(l->a[x] >= 0 && l->a[x] <= ZA_Q1_15_ONE);
        FUZZ_CHECK(l->r[x] >= 0 && l->g[x] >= 0 && l->b[x] >= 0);
        for (int v = 0; v < l->n_vis; v++)
            FUZZ_CHECK(l->vis[v][x] >= 0 && l->vis[v][x] <= ZA_Q1_15_ONE);
    }
    f->rows++;
    return 0;
}

int fuzz_render(const uint8_t *data, size_t size)
{
    static za_scene sc;
    int line;

    if (za_scene_parse((const char *)data, size, &sc, &line) != ZA_OK)
        return 0;
    if (sc.width > RENDER_MAX)
        sc.width = RENDER_MAX;
    if (sc.height > RENDER_MAX)
        sc.height = RENDER_MAX;
    if (sc.n_patches > RENDER_PATCHES)
        sc.n_patches = RENDER_PATCHES;
    for (size_t i = 0; i < sizeof variants / sizeof variants[0]; i++) {
        za_options o;
        za_stats stats;
        frame_check f = {&sc, 0};
        za_status st;

        za_options_default(&o);
        FUZZ_CHECK(cli_shadow_parse(variants[i].shadow, &o) == 0);
        FUZZ_CHECK(cli_bias_parse(variants[i].bias, &o) == 0);
        o.six_buffers = variants[i].six_buffers;
        st = za_render(&sc, &o, NULL, NULL, &stats);
        FUZZ_CHECK(st == ZA_OK || st == ZA_ERR_BAD_CAMERA || st == ZA_ERR_SCENE_RANGE || st == ZA_ERR_RANGE);
        if (st != ZA_OK)
            continue;
        FUZZ_CHECK(za_resolve(check_row, &f) == ZA_OK && f.rows == sc.height);
    }
    return 0;
}
