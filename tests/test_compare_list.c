/* test_compare_list.c - `zalpha compare --off-list`: every off or acne
 * pixel listed once, with its class.  A 24 x 16 truth and image written
 * here (exrw_open_float, as zalpha-oracle writes its truth), with one pixel
 * planted per class where the class is known by construction:
 *   silhouette  beside a pixel the image covers by half;
 *   depth_edge  on the near side of a step in Z (2 -> 4 across a column);
 *   terminator  truth N.L 0.05;
 *   shadow_edge on the smooth lit part (Z a plane: 1/Z affine on screen);
 *   an acne pixel (truth lit, image 0.2) that is a shadow_edge too;
 * and pixels that must not be listed: an error of 0.2 (not off), an error
 * on a pixel the truth covers by half, one facing away (N.L < 0).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "compare.h"
#include "exr_writer.h"

#define W 24
#define HT 16
#define NCH 7

static char dir[64], truth[128], image[128], list[128];

typedef struct {
    float r[W * HT], g[W * HT], b[W * HT], a[W * HT], z[W * HT], vis[W * HT], ndl[W * HT];
} planes;

static void write_exr(const char *path, const planes *p, int with_ndl)
{
    static const char *const names[NCH] = {"R", "G", "B", "A", "Z", "vis.key", "ndl.key"};
    const float *const pl[NCH] = {p->r, p->g, p->b, p->a, p->z, p->vis, p->ndl};
    const float *rows[NCH];
    int n = with_ndl ? NCH : NCH - 1;
    exrw *w = exrw_open_float(path, W, HT, n, names);
    assert_non_null(w);
    for (int y = 0; y < HT; y++) {
        for (int c = 0; c < n; c++)
            rows[c] = pl[c] + y * W;
        assert_int_equal(exrw_float_line(w, y, rows), 0);
    }
    assert_int_equal(exrw_close(w), 0);
    assert_int_equal(exrw_commit(w), 0);
}

/* Both images: covered, lit, N.L 0.6, Z a plane (1 / Z affine) but for
 * a step to twice the depth right of column 16 in rows 2..6. */
static void base(planes *p)
{
    memset(p, 0, sizeof *p);
    for (int y = 0; y < HT; y++)
        for (int x = 0; x < W; x++) {
            int i = y * W + x;
            p->a[i] = 1, p->vis[i] = 1, p->ndl[i] = 0.6f;
            p->z[i] = 1 / (0.5f - 0.004f * (float)x - 0.003f * (float)y);
            if (y >= 2 && y <= 6 && x > 16)
                p->z[i] *= 2;
        }
}

static void test_off_list(void **state)
{
    static planes t, m;
    char line[256], *args[] = {"compare", truth, image, "--off-list", list};
    int seen[5] = {0}, counts = 0;
    FILE *f;
    (void)state;
    base(&t), base(&m);
    m.a[10 * W + 2] = 0.5f;                       /* a silhouette beside (3, 10) */
    m.vis[10 * W + 3] = 0.5f, t.vis[10 * W + 3] = 0.9f; /* off 0.4 */
    t.vis[4 * W + 16] = 0.5f;                     /* depth_edge: the near side of the step */
    t.ndl[12 * W + 12] = 0.05f, m.vis[12 * W + 12] = 0.6f; /* terminator, off 0.4 */
    t.vis[3 * W + 8] = 0.3f;                      /* shadow_edge: off 0.7 */
    m.vis[13 * W + 5] = 0.2f;                     /* acne (and off 0.8) */
    m.vis[8 * W + 8] = 0.8f;                      /* 0.2: not off */
    t.a[14 * W + 20] = 0.5f, m.vis[14 * W + 20] = 0; /* truth not covered: not counted */
    t.ndl[1 * W + 20] = -0.2f, m.vis[1 * W + 20] = 0; /* facing away: not counted */
    write_exr(truth, &t, 1);
    write_exr(image, &m, 0);
    assert_int_equal(compare_main(5, args), 0);
    f = fopen(list, "r");
    assert_non_null(f);
    while (fgets(line, sizeof line, f)) {
        int x, y, acne;
        char light[16], cls[16];
        float tv, iv, nl;
        if (line[0] == '#') {
            assert_string_equal(line, "# light=key silhouette=1 depth_edge=1 terminator=1 shadow_edge=2\n");
            counts++;
            continue;
        }
        assert_int_equal(sscanf(line, "%d %d %15s %15s %f %f %f %d", &x, &y, light, cls, &tv, &iv, &nl, &acne), 8);
        assert_string_equal(light, "key");
        if (x == 3 && y == 10)
            assert_string_equal(cls, "silhouette"), seen[0]++;
        else if (x == 16 && y == 4)
            assert_string_equal(cls, "depth_edge"), seen[1]++;
        else if (x == 12 && y == 12)
            assert_string_equal(cls, "terminator"), seen[2]++;
        else if (x == 8 && y == 3)
            assert_string_equal(cls, "shadow_edge"), assert_int_equal(acne, 0), seen[3]++;
        else if (x == 5 && y == 13)
            assert_string_equal(cls, "shadow_edge"), assert_int_equal(acne, 1), seen[4]++;
        else
            fail_msg("unexpected pixel %d %d listed", x, y);
    }
    fclose(f);
    assert_int_equal(counts, 1);
    for (int k = 0; k < 5; k++)
        assert_int_equal(seen[k], 1);
}

/* A list that cannot be written leaves nothing and fails; so does a truth
 * that cannot be read, its list not left behind. */
static void test_off_list_errors(void **state)
{
    char missing[160], nodir[160], *bad[] = {"compare", missing, image, "--off-list", list};
    char *unwritable[] = {"compare", truth, image, "--off-list", nodir};
    (void)state;
    snprintf(missing, sizeof missing, "%s/none.exr", dir);
    snprintf(nodir, sizeof nodir, "%s/no/off.txt", dir);
    unlink(list);
    assert_int_equal(compare_main(5, bad), 1);
    assert_int_not_equal(access(list, F_OK), 0);
    assert_int_equal(compare_main(5, unwritable), 1);
}

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/zalpha_list_XXXXXX");
    if (!mkdtemp(dir))
        return -1;
    snprintf(truth, sizeof truth, "%s/truth.exr", dir);
    snprintf(image, sizeof image, "%s/image.exr", dir);
    snprintf(list, sizeof list, "%s/off.txt", dir);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    unlink(truth), unlink(image), unlink(list);
    return rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_off_list),
        cmocka_unit_test(test_off_list_errors),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
