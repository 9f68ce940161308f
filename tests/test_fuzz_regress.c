/* test_fuzz_regress.c - every fuzz harness (tests/fuzz/) on its seeds and
 * on every input that ever failed, in the ordinary build: make unit runs the
 * harnesses' properties on them, make san adds ASan + UBSan.  The harnesses
 * and their directories come from tests/fuzz/seeds.txt; each input is
 * handed over in a heap block of exactly its size, as libFuzzer does, so
 * ASan sees a read past its end.  Run from the repository root. */
#include <dirent.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cmocka.h>

#include "exr_reader.h"
#include "fuzz/fuzz.h"

#define MANIFEST "tests/fuzz/seeds.txt"

typedef struct {
    const char *name;
    int (*fn)(const uint8_t *, size_t);
} harness;

static const harness harnesses[] = {
    {"scene", fuzz_scene}, {"render", fuzz_render}, {"board", fuzz_board},
    {"keys", fuzz_keys},   {"exr", fuzz_exr},
};
#define N_HARNESS (sizeof harnesses / sizeof harnesses[0])

static void run_file(const harness *h, const char *path)
{
    FILE *f = fopen(path, "rb");
    long n;
    uint8_t *buf;

    assert_non_null(f);
    assert_int_equal(fseek(f, 0, SEEK_END), 0);
    n = ftell(f);
    assert_true(n >= 0);
    rewind(f);
    buf = malloc(n > 0 ? (size_t)n : 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    assert_int_equal(h->fn(buf, (size_t)n), 0);
    free(buf);
}

/* Every regular file of dir through the harness; how many.  A directory
 * that does not exist (no input has failed there yet) counts 0. */
static int run_dir(const harness *h, const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    char path[512];
    struct stat st;
    int n = 0;

    if (d == NULL)
        return 0;
    while ((e = readdir(d)) != NULL) {
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
            continue;
        run_file(h, path);
        n++;
    }
    closedir(d);
    return n;
}

static void test_manifest(void **state)
{
    FILE *f = fopen(MANIFEST, "r");
    char line[512];
    int inputs[N_HARNESS] = {0}, seen[N_HARNESS] = {0};
    size_t i;

    (void)state;
    assert_non_null(f);
    while (fgets(line, sizeof line, f) != NULL) {
        char *save, *name = strtok_r(line, " \t\n", &save), *dir;
        const harness *h = NULL;
        if (name == NULL || name[0] == '#')
            continue;
        for (i = 0; i < N_HARNESS; i++)
            if (strcmp(harnesses[i].name, name) == 0)
                h = &harnesses[i];
        assert_non_null(h); /* a harness the manifest names exists */
        seen[h - harnesses]++;
        assert_non_null(strtok_r(NULL, " \t\n", &save)); /* the dictionary */
        while ((dir = strtok_r(NULL, " \t\n", &save)) != NULL)
            inputs[h - harnesses] += run_dir(h, dir);
    }
    fclose(f);
    for (i = 0; i < N_HARNESS; i++) {
        printf("fuzz_%s: %d inputs\n", harnesses[i].name, inputs[i]);
        assert_int_equal(seen[i], 1);
        assert_true(inputs[i] > 0);
    }
}

/* Found by fuzz_exr: the seed with its data window's max.x raised to
 * 83886083 made OpenEXRCore's decoder ask for 3.5 GB (and the reader for
 * 6 GB); the reader now refuses it from the header. */
static void test_exr_huge_window(void **state)
{
    exrr_image img;
    char err[300];

    (void)state;
    assert_int_equal(exrr_load("tests/fuzz/regress/exr/oom-84m-columns.exr", &img, err, sizeof err), -1);
    assert_non_null(strstr(err, "unreasonable image 83886084 x 3, 6 channels"));
    assert_int_equal(img.n_channels, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_manifest),
        cmocka_unit_test(test_exr_huge_window),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
