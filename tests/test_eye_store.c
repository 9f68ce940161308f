/* test_eye_store.c - the paint's store (src/eye_pass.h): the paint read
 * back from the visibility pass's pieces gives the image the paint's own
 * walk gives, bit for bit, whether every piece fits, none does or the
 * store runs out in the middle of a frame; and with the store the paint
 * cuts no leaves of its own. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmocka.h>

#include "eye_pass.h"
#include "scene_file.h"
#include "zalpha.h"

static za_scene scene;

/* FNV-1a over every channel of every scanline. */
static int hash_sink(void *ctx, const za_scanline *l)
{
    uint64_t *h = ctx;
    size_t w = (size_t)l->width;
    const void *ch[5 + ZA_MAX_LIGHTS] = {l->r, l->g, l->b, l->a, l->z};
    size_t size[5 + ZA_MAX_LIGHTS] = {2, 2, 2, 2, 4};
    for (int k = 0; k < l->n_vis; k++) {
        ch[5 + k] = l->vis[k];
        size[5 + k] = 2;
    }
    for (int c = 0; c < 5 + l->n_vis; c++)
        for (size_t i = 0; i < w * size[c]; i++)
            *h = (*h ^ ((const unsigned char *)ch[c])[i]) * 1099511628211u;
    return 0;
}

static uint64_t render_hash(uint32_t limit, za_stats *st)
{
    za_options o;
    uint64_t h = 14695981039346656037u;
    za_options_default(&o);
    za_eye_store_limit(limit);
    assert_int_equal(za_render(&scene, &o, NULL, NULL, st), ZA_OK);
    assert_int_equal(za_resolve(hash_sink, &h), ZA_OK);
    return h;
}

static void store_equals_walk(const char *name)
{
    char path[4096];
    const char *dir = getenv("ZALPHA_SCENES");
    za_stats full, none, half;
    uint64_t h_full, h_none, h_half;
    snprintf(path, sizeof path, "%s/%s.scn", dir && *dir ? dir : "scenes", name);
    assert_int_equal(scene_file_load(path, &scene), 0);
    h_full = render_hash(ZA_EYE_STORE_BYTES, &full);
    assert_true(za_eye_store_held());
    h_none = render_hash(0, &none);
    assert_false(za_eye_store_held());
    h_half = render_hash(20000, &half); /* runs out within the first patches */
    assert_false(za_eye_store_held());
    za_eye_store_limit(ZA_EYE_STORE_BYTES);
    print_message("%s: hash %016llx, leaves walked %llu with the store, %llu without\n", name,
                  (unsigned long long)h_full, (unsigned long long)full.leaves_walked,
                  (unsigned long long)none.leaves_walked);
    assert_true(h_full == h_none);
    assert_true(h_full == h_half);
    assert_int_equal(full.leaves_eye, none.leaves_eye);
    assert_int_equal(full.leaves_eye, half.leaves_eye);
    /* without the store the paint walks every leaf of the visibility pass again */
    assert_true(none.leaves_walked > full.leaves_walked);
    assert_true(none.leaves_walked == half.leaves_walked);
}

static void test_testbed(void **state)
{
    (void)state;
    store_equals_walk("testbed");
}

static void test_soft_panel(void **state)
{
    (void)state;
    store_equals_walk("soft_panel");
}

/* teapot: curved patches whose 3-pixel flat pieces and steeper ones meet
 * in one pixel, so a piece's wide flag decides its layer */
static void test_teapot(void **state)
{
    (void)state;
    store_equals_walk("teapot");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_testbed),
        cmocka_unit_test(test_soft_panel),
        cmocka_unit_test(test_teapot),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
