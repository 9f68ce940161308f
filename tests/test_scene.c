/* test_scene.c - za_scene_parse and za_status_message.
 *
 * Every text is handed to the parser in a heap block of exactly its length,
 * with no NUL after it, so that ASan catches any read past the end.  Decimal
 * parsing is checked against an independent reference: the digit string is
 * multiplied by 65536 in base 10 and rounded by its first dropped digit.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "zalpha.h"

#define CAM "camera eye 3 2 1 look 0 0 0 up 0 1 0 fov 40\n"
#define NUMS48                                                                 \
    "0 0 0  1 0 0  2 0 0  3 0 0  0 0 1  1 1 1  2 1 1  3 0 1 "                  \
    "0 0 2  1 1 2  2 1 2  3 0 2  0 0 3  1 0 3  2 0 3  3 0 3"
#define PATCH "patch bezier " NUMS48 "\n"
#define Q(x) ((za_q16)((x) * 65536))

static za_scene sc; /* big: keep it off the stack */

static za_status parse_n(const char *text, size_t len, int *line)
{
    char *buf = malloc(len ? len : 1);
    za_status st;

    assert_non_null(buf);
    memcpy(buf, text, len);
    *line = -1;
    st = za_scene_parse(buf, len, &sc, line);
    free(buf);
    return st;
}

static za_status parse(const char *text, int *line)
{
    return parse_n(text, strlen(text), line);
}

/* --------------------------------------------------------- error table */

typedef struct {
    const char *text;
    za_status code;
    int line;
} err_case;

static const err_case err_cases[] = {
    /* unknown keyword */
    {"bogus 1 2 3\n" CAM PATCH, ZA_ERR_UNKNOWN_KEYWORD, 1},
    {CAM "\n\nfrobnicate\n" PATCH, ZA_ERR_UNKNOWN_KEYWORD, 4},
    {CAM PATCH "Camera eye 1 1 1 look 0 0 0 up 0 1 0 fov 40\n", ZA_ERR_UNKNOWN_KEYWORD, 3},
    {CAM "  # comment\n\t sizes 10 10\n" PATCH, ZA_ERR_UNKNOWN_KEYWORD, 3},
    {CAM "1 2 3\n" PATCH, ZA_ERR_UNKNOWN_KEYWORD, 2},
    /* size */
    {"size 100\n" CAM PATCH, ZA_ERR_COUNT, 1},
    {"size\n100 100\n" CAM PATCH, ZA_ERR_COUNT, 1},
    {"size 100 100 100\n" CAM PATCH, ZA_ERR_COUNT, 1},
    {"size 0 10\n" CAM PATCH, ZA_ERR_RANGE, 1},
    {"size 10 513\n" CAM PATCH, ZA_ERR_RANGE, 1},
    {"size -1 10\n" CAM PATCH, ZA_ERR_RANGE, 1},
    {"size 10.5 10\n" CAM PATCH, ZA_ERR_RANGE, 1},
    {"size 10 0.5\n" CAM PATCH, ZA_ERR_RANGE, 1},
    {"size ten 10\n" CAM PATCH, ZA_ERR_NUMBER, 1},
    {"size 10 10\n" CAM "size 10 10\n" PATCH, ZA_ERR_DUP_KEYWORD, 3},
    /* camera */
    {"camera eye 1 2 look 0 0 0 up 0 1 0 fov 40\n" PATCH, ZA_ERR_NUMBER, 1},
    {"camera eye 1 2 3 4 look 0 0 0 up 0 1 0 fov 40\n" PATCH, ZA_ERR_COUNT, 1},
    {"camera eye 1 2 3 look 0 0 0 up 0 1 0 fov 40 1\n" PATCH, ZA_ERR_COUNT, 1},
    {"camera eye 1 2 3 look 0 0 0 up 0 1 0 fov 40 fov\n" PATCH, ZA_ERR_COUNT, 1},
    {"camera eye 1 2 3 look 0 0 0 up 0 1 0\n" PATCH, ZA_ERR_COUNT, 1},
    {"camera eye 1 2 3 look 0 0 0 up 0 1 0 fov\n40\n" PATCH, ZA_ERR_COUNT, 1},
    {"camera\n" PATCH, ZA_ERR_COUNT, 1},
    {"camera eye 1 2 3 lookat 0 0 0 up 0 1 0 fov 40\n" PATCH, ZA_ERR_UNKNOWN_KEYWORD, 1},
    {"camera look 0 0 0 eye 1 2 3 up 0 1 0 fov 40\n" PATCH, ZA_ERR_UNKNOWN_KEYWORD, 1},
    {"camera eye 1 2 3 look 0 0 0 up 0 1 0 fov 0\n" PATCH, ZA_ERR_RANGE, 1},
    {"camera eye 1 2 3 look 0 0 0 up 0 1 0 fov 180\n" PATCH, ZA_ERR_RANGE, 1},
    {"camera eye 1 2 3 look 0 0 0 up 0 1 0 fov -30\n" PATCH, ZA_ERR_RANGE, 1},
    {"camera eye 1 2 3 look 0 0 0 up 0 1 0 fov 0.000007\n" PATCH, ZA_ERR_RANGE, 1},
    {"camera eye 1 2 3 look 0 0 0 up 0 1 0 fov 179.999993\n" PATCH, ZA_ERR_RANGE, 1},
    {"camera eye 1 2 3 look 0 0 0 up 0 1 0 fov x\n" PATCH, ZA_ERR_NUMBER, 1},
    {"camera eye 1 2 3 look 1 2 3 up 0 1 0 fov 40\n" PATCH, ZA_ERR_BAD_CAMERA, 1},
    {"camera eye 0 0 0 look 0 5 0 up 0 1 0 fov 40\n" PATCH, ZA_ERR_BAD_CAMERA, 1},
    {"camera eye 0 0 0 look 0 5 0 up 0 -0.5 0 fov 40\n" PATCH, ZA_ERR_BAD_CAMERA, 1},
    {"camera eye 1 1 1 look 0 0 0 up 2 2 2 fov 40\n" PATCH, ZA_ERR_BAD_CAMERA, 1},
    {"camera eye 1 2 3 look 0 0 0 up 0 0 0 fov 40\n" PATCH, ZA_ERR_BAD_CAMERA, 1},
    {"camera eye -3 1.5 -6 look 1 -0.5 2 up 2 -1 4 fov 40\n" PATCH, ZA_ERR_BAD_CAMERA, 1},
    {CAM PATCH CAM, ZA_ERR_DUP_KEYWORD, 3},
    /* ambient */
    {CAM "ambient 0.1 0.1\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "ambient 0.1 0.1 0.1 0.1\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "ambient 0.1 -0.1 0.1\n" PATCH, ZA_ERR_RANGE, 2},
    {CAM "ambient 0.1 0.1 grey\n" PATCH, ZA_ERR_NUMBER, 2},
    {CAM "ambient 0 0 0\nambient 0 0 0\n" PATCH, ZA_ERR_DUP_KEYWORD, 3},
    /* lights */
    {CAM "light\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "light a\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "light a point 1 2\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "light a point 1 2 3 4\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "light a point 1 2 3 color 1 1\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "light a point 1 2 3 intensity\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "light a point 1 2 3 color 1 1 1 2\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "light a sphere 1 2 3 1\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "light a sphere 1 2 3 radius\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "light a rect 1 2 3 edge_u 1 0 0 edge_v 0 0\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "light a segment 1 2 3 4 5\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "light a segment 1 2 3 4 5 6 7\n" PATCH, ZA_ERR_COUNT, 2},
    {CAM "light a blob 1 2 3\n" PATCH, ZA_ERR_UNKNOWN_KEYWORD, 2},
    {CAM "light a rect 1 2 3 edge_v 1 0 0 edge_u 0 0 1\n" PATCH, ZA_ERR_UNKNOWN_KEYWORD, 2},
    {CAM "light a point 1 2 3 colour 1 1 1\n" PATCH, ZA_ERR_UNKNOWN_KEYWORD, 2},
    {CAM "light a point 1 2 x\n" PATCH, ZA_ERR_NUMBER, 2},
    {CAM "light a point 1 2 3 color 1 -1 1\n" PATCH, ZA_ERR_RANGE, 2},
    {CAM "light a point 1 2 3 intensity -0.5\n" PATCH, ZA_ERR_RANGE, 2},
    {CAM "light a sphere 1 2 3 radius -0.5\n" PATCH, ZA_ERR_RANGE, 2},
    {CAM "light a point 1 2 40000\n" PATCH, ZA_ERR_RANGE, 2},
    {CAM "light a point 1 2 3 color 1 1 1 color 1 1 1\n" PATCH, ZA_ERR_DUP_KEYWORD, 2},
    {CAM "light a point 1 2 3 intensity 1 color 1 1 1 intensity 2\n" PATCH, ZA_ERR_DUP_KEYWORD, 2},
    {CAM "light a-b point 1 2 3\n" PATCH, ZA_ERR_BAD_NAME, 2},
    {CAM "light caf\xc3\xa9 point 1 2 3\n" PATCH, ZA_ERR_BAD_NAME, 2},
    {CAM "light abcdefghijklmnopqrstuvwxyz012345 point 1 2 3\n" PATCH, ZA_ERR_BAD_NAME, 2},
    {CAM "light a point 1 2 3\nlight b point 1 2 3\nlight a point 3 2 1\n" PATCH, ZA_ERR_DUP_LIGHT, 4},
    /* patches */
    {CAM "patch\n" NUMS48 "\n", ZA_ERR_COUNT, 2},
    {CAM "patch nurbs " NUMS48 "\n", ZA_ERR_UNKNOWN_KEYWORD, 2},
    {CAM "patch Bezier " NUMS48 "\n", ZA_ERR_UNKNOWN_KEYWORD, 2},
    {CAM "patch bezier kd 1 1\n" NUMS48 "\n", ZA_ERR_COUNT, 2},
    {CAM "patch bezier kd 1 1 -1 " NUMS48 "\n", ZA_ERR_RANGE, 2},
    {CAM "patch bezier kd 1 1 one " NUMS48 "\n", ZA_ERR_NUMBER, 2},
    {CAM "patch bezier " NUMS48 " 4\n", ZA_ERR_COUNT, 2},
    {CAM "patch bezier\n" NUMS48 "\n4 4 4\n", ZA_ERR_UNKNOWN_KEYWORD, 4},
    {CAM "patch bezier\n" NUMS48 " 4 # one too many\n", ZA_ERR_COUNT, 2},
    {CAM "patch bezier 0 0 0 1 0 0 2 0 0 3 0 0\n"
         "0 0 1 1 1 1 2 1 1 3 0 1\n"
         "0 0 2 1 1 2 2 1 2 3 0 2\n"
         "0 0 3 1 0 3 2 0 3 3 0\n",
     ZA_ERR_COUNT, 2},
    {CAM "patch bezier 0 0 0 1 0 0 2 0 0 3 0 0\n"
         "0 0 1 1 1 1 2 1 1 3 0 1\n"
         "light a point 0 5 0\n"
         "0 0 2 1 1 2 2 1 2 3 0 2\n"
         "0 0 3 1 0 3 2 0 3 3 0 3\n",
     ZA_ERR_COUNT, 2},
    {CAM "patch bezier 0 0 0 1 0 0 2 0 0 3 0 0\n"
         "0 0 1 1 1 1 2 1 1 3 0 1\n"
         "patch bezier 0 0 2 1 1 2 2 1 2 3 0 2\n"
         "0 0 3 1 0 3 2 0 3 3 0 3\n",
     ZA_ERR_COUNT, 2},
    {CAM "patch bezier 0 0 0 1 0 0 2 0 0 3 0 0\n"
         "# the second row\n"
         "0 0 1 1 1 1 2 1 1 3 0 1\n"
         "0 0 2 1 1 2 2 1,5 2 3 0 2\n"
         "0 0 3 1 0 3 2 0 3 3 0 3\n",
     ZA_ERR_NUMBER, 5},
    {CAM "patch bezier 0 0 0 1 0 0 2 0 0 3 0 0\n"
         "0 0 1 1 1 1 2 1 1 3 0 1\n"
         "0 0 2 1 1 2 2 1 2 3 0 2\n"
         "0 0 3 1 0 3 2 0 3 3 0 -32768.5\n",
     ZA_ERR_RANGE, 5},
    {CAM "patch bezier 0 0 0 1 0 0 2 0 0 3 0 0\n"
         "0 0 1 1 1 1 2 1 1 3 0 1\n"
         "0 0 2 1 1 2 2 1 2 3 0 2 patch\n"
         "0 0 3 1 0 3 2 0 3 3 0\n",
     ZA_ERR_NUMBER, 4},
    {CAM "patch bezier 0 0 0 1 0 0 2 0 0 3 0 0\n"
         "0 0 1 1 1 1 2 1 1 3 0 1\n"
         "lamp 0 0 2 1 1 2 2 1 2 3 0 2\n"
         "0 0 3 1 0 3 2 0 3 3 0\n",
     ZA_ERR_NUMBER, 4},
    /* end of text */
    {"", ZA_ERR_NO_CAMERA, 0},
    {"# nothing but a comment\n   # and another\n\n", ZA_ERR_NO_CAMERA, 0},
    {PATCH, ZA_ERR_NO_CAMERA, 0},
    {CAM, ZA_ERR_NO_PATCHES, 0},
    {"size 10 10\n" CAM "ambient 0 0 0\nlight a point 0 1 0\n", ZA_ERR_NO_PATCHES, 0},
};

static void check_cases(const err_case *cases, size_t n)
{
    size_t i;
    int fails = 0;

    for (i = 0; i < n; i++) {
        int line;
        za_status st = parse(cases[i].text, &line);
        if (st != cases[i].code || line != cases[i].line) {
            print_error("case %u: got %d line %d, want %d line %d:\n%s\n", (unsigned)i, (int)st,
                        line, (int)cases[i].code, cases[i].line, cases[i].text);
            fails++;
        }
    }
    assert_int_equal(fails, 0);
}

static void test_errors(void **state)
{
    (void)state;
    check_cases(err_cases, sizeof err_cases / sizeof err_cases[0]);
}

/* The same cases with CRLF line endings give the same results. */
static void test_errors_crlf(void **state)
{
    size_t i, j, k;
    int fails = 0;

    (void)state;
    for (i = 0; i < sizeof err_cases / sizeof err_cases[0]; i++) {
        const char *s = err_cases[i].text;
        char *crlf = malloc(2 * strlen(s) + 1);
        int line;
        za_status st;

        assert_non_null(crlf);
        for (j = k = 0; s[j]; j++) {
            if (s[j] == '\n')
                crlf[k++] = '\r';
            crlf[k++] = s[j];
        }
        st = parse_n(crlf, k, &line);
        if (st != err_cases[i].code || line != err_cases[i].line) {
            print_error("crlf case %u: got %d line %d\n", (unsigned)i, (int)st, line);
            fails++;
        }
        free(crlf);
    }
    assert_int_equal(fails, 0);
}

/* NUL bytes inside the text are ordinary non-space bytes: never a crash. */
static void test_nul_bytes(void **state)
{
    static const char kw[] = "cam\0era eye 3 2 1 look 0 0 0 up 0 1 0 fov 40\n" PATCH;
    static const char kw_end[] = "camera\0 eye 3 2 1 look 0 0 0 up 0 1 0 fov 40\n" PATCH;
    static const char lone[] = CAM "\0\n" PATCH;
    static const char num[] = CAM "patch bezier 0 0 0 1 0 0 2 0 0 3 0 0\n"
                                  "0 0 1 1 1 1 2 1 1 3 0 1\n"
                                  "0 0 2 1 1 2 2 1 2 3 0\0 2\n"
                                  "0 0 3 1 0 3 2 0 3 3 0 3\n";
    static const char name[] = CAM "light a\0b point 0 1 0\n" PATCH;
    static const char word[] = CAM "light a point 0 1 0 color\0 1 1 1\n" PATCH;
    static const char basis[] = CAM "patch bezier\0 " NUMS48 "\n";
    int line;

    (void)state;
    assert_int_equal(parse_n(kw, sizeof kw - 1, &line), ZA_ERR_UNKNOWN_KEYWORD);
    assert_int_equal(line, 1);
    assert_int_equal(parse_n(kw_end, sizeof kw_end - 1, &line), ZA_ERR_UNKNOWN_KEYWORD);
    assert_int_equal(line, 1);
    assert_int_equal(parse_n(lone, sizeof lone - 1, &line), ZA_ERR_UNKNOWN_KEYWORD);
    assert_int_equal(line, 2);
    assert_int_equal(parse_n(num, sizeof num - 1, &line), ZA_ERR_NUMBER);
    assert_int_equal(line, 4);
    assert_int_equal(parse_n(name, sizeof name - 1, &line), ZA_ERR_BAD_NAME);
    assert_int_equal(line, 2);
    assert_int_equal(parse_n(word, sizeof word - 1, &line), ZA_ERR_UNKNOWN_KEYWORD);
    assert_int_equal(line, 2);
    assert_int_equal(parse_n(basis, sizeof basis - 1, &line), ZA_ERR_UNKNOWN_KEYWORD);
    assert_int_equal(line, 2);
}

/* The length, not a NUL, ends the text. */
static void test_length_bounds_text(void **state)
{
    static const char text[] = CAM PATCH "bogus\n";
    int line;

    (void)state;
    assert_int_equal(parse_n(text, sizeof text - 1, &line), ZA_ERR_UNKNOWN_KEYWORD);
    assert_int_equal(line, 3);
    assert_int_equal(parse_n(text, strlen(CAM PATCH), &line), ZA_OK);
    assert_int_equal(line, 0);
    /* cut inside the last number: "3" of "3 0 3" is gone */
    assert_int_equal(parse_n(text, strlen(CAM PATCH) - 2, &line), ZA_ERR_COUNT);
    assert_int_equal(line, 2);
    assert_int_equal(za_scene_parse(NULL, 0, &sc, &line), ZA_ERR_NO_CAMERA);
    assert_int_equal(line, 0);
    assert_int_equal(za_scene_parse(text, sizeof text - 1, &sc, NULL), ZA_ERR_UNKNOWN_KEYWORD);
}

static void test_too_many(void **state)
{
    size_t cap = (size_t)(ZA_MAX_PATCHES + 2) * (sizeof PATCH) + 1024;
    char *text = malloc(cap);
    size_t n;
    int i, line;
    char name[16];

    (void)state;
    assert_non_null(text);
    n = (size_t)snprintf(text, cap, "%s", CAM);
    for (i = 0; i < ZA_MAX_PATCHES; i++)
        n += (size_t)snprintf(text + n, cap - n, "%s", PATCH);
    assert_int_equal(parse_n(text, n, &line), ZA_OK);
    assert_int_equal(sc.n_patches, ZA_MAX_PATCHES);
    assert_int_equal(sc.patches[ZA_MAX_PATCHES - 1].line, ZA_MAX_PATCHES + 1);
    n += (size_t)snprintf(text + n, cap - n, "%s", PATCH);
    assert_int_equal(parse_n(text, n, &line), ZA_ERR_TOO_MANY_PATCHES);
    assert_int_equal(line, ZA_MAX_PATCHES + 2);

    n = (size_t)snprintf(text, cap, "%s%s", CAM, PATCH);
    for (i = 0; i < ZA_MAX_LIGHTS; i++)
        n += (size_t)snprintf(text + n, cap - n, "light l%d point %d 5 0\n", i, i);
    assert_int_equal(parse_n(text, n, &line), ZA_OK);
    assert_int_equal(sc.n_lights, ZA_MAX_LIGHTS);
    snprintf(name, sizeof name, "l%d", ZA_MAX_LIGHTS - 1);
    assert_string_equal(sc.lights[ZA_MAX_LIGHTS - 1].name, name);
    n += (size_t)snprintf(text + n, cap - n, "light extra point 0 5 0\n");
    assert_int_equal(parse_n(text, n, &line), ZA_ERR_TOO_MANY_LIGHTS);
    assert_int_equal(line, ZA_MAX_LIGHTS + 3);
    free(text);
}

/* ------------------------------------------------------ accepted scenes */

static void test_defaults(void **state)
{
    int line;

    (void)state;
    memset(&sc, 0x5a, sizeof sc);
    assert_int_equal(parse(CAM PATCH, &line), ZA_OK);
    assert_int_equal(line, 0);
    assert_int_equal(sc.width, 512);
    assert_int_equal(sc.height, 512);
    assert_int_equal(sc.has_camera, 1);
    assert_int_equal(sc.ambient.x, 0);
    assert_int_equal(sc.ambient.y, 0);
    assert_int_equal(sc.ambient.z, 0);
    assert_int_equal(sc.n_lights, 0);
    assert_int_equal(sc.n_patches, 1);
    assert_int_equal(sc.patches[0].basis, ZA_BASIS_BEZIER);
    assert_int_equal(sc.patches[0].kd.x, 52429); /* round(0.8 * 65536) */
    assert_int_equal(sc.patches[0].kd.y, 52429);
    assert_int_equal(sc.patches[0].kd.z, 52429);
    assert_int_equal(sc.patches[0].line, 2);
    /* untouched tail of the arrays is zeroed, not left over */
    assert_int_equal(sc.patches[1].line, 0);
    assert_int_equal(sc.lights[0].name[0], '\0');

    assert_int_equal(parse(CAM "light a point 0 5 0\n" PATCH, &line), ZA_OK);
    assert_int_equal(sc.n_lights, 1);
    assert_int_equal(sc.lights[0].color.x, Q(1));
    assert_int_equal(sc.lights[0].color.y, Q(1));
    assert_int_equal(sc.lights[0].color.z, Q(1));
    assert_int_equal(sc.lights[0].intensity, Q(1));
    assert_int_equal(sc.lights[0].line, 2);
}

static const char full_scene[] =
    "# every keyword form\n"
    "size 320 200   # width height\n"
    "camera eye 2.2 2.6 3.2 look 0 0 0 up 0 1 0 fov 38.5\n"
    "ambient 0.06 0.07 0.08\n"
    "light blue point 0 17 0 color 0 0 1\n"
    "light Sun_2 sphere -1 8 2.5 radius 0.25 intensity 3 color 1 0.9 0.8\n"
    "light panel rect 0 4 0 edge_u 1 0 0 edge_v 0 0 -1.5 intensity 0.5\n"
    "light tube segment -1 3 0 1 3 0\n"
    "\n"
    "patch bspline kd 0.5 0.25 1\n"
    "  -1 0 -1    -0.3 .5 -1    0.3 -0.5 -1    1 0 -1\n"
    "  -1 0.2 -0.3  -0.3 1. -0.3   0.3 0 -0.3   1 0.1 -0.3  # row 1\n"
    "  # a comment between rows\n"
    "  -1 0 0.3   -0.3 0 0.3    0.3 -1 0.3    1 +0.25 0.3\n"
    "  -1 0 1     -0.3 0 1      0.3 0 1       1 0 1\n"
    "patch bezier " NUMS48 "\n"
    "patch bezier 0 0 0 1 0 0 2 0 0 3 0 0 0 0 1 1 1 1 2 1 1 3 0 1\n"
    "0 0 2 1 1 2 2 1 2 3 0 2\n"
    "0 0 3 1 0 3 2 0 3 3 0 3";

static void check_full_scene(void)
{
    const za_light *l;
    const za_patch *p;

    assert_int_equal(sc.width, 320);
    assert_int_equal(sc.height, 200);
    assert_int_equal(sc.eye.x, 144179); /* 2.2 * 65536 = 144179.2 */
    assert_int_equal(sc.eye.y, 170394); /* 170393.6 */
    assert_int_equal(sc.eye.z, 209715); /* 209715.2 */
    assert_int_equal(sc.look.x, 0);
    assert_int_equal(sc.up.y, Q(1));
    assert_int_equal(sc.fov_deg, Q(38.5));
    assert_int_equal(sc.ambient.x, 3932);  /* 3932.16 */
    assert_int_equal(sc.ambient.y, 4588);  /* 4587.52 */
    assert_int_equal(sc.ambient.z, 5243);  /* 5242.88 */
    assert_int_equal(sc.n_lights, 4);

    l = &sc.lights[0];
    assert_string_equal(l->name, "blue");
    assert_int_equal(l->kind, ZA_LIGHT_POINT);
    assert_int_equal(l->pos.y, Q(17));
    assert_int_equal(l->color.x, 0);
    assert_int_equal(l->color.y, 0);
    assert_int_equal(l->color.z, Q(1));
    assert_int_equal(l->intensity, Q(1));
    assert_int_equal(l->line, 5);

    l = &sc.lights[1];
    assert_string_equal(l->name, "Sun_2");
    assert_int_equal(l->kind, ZA_LIGHT_SPHERE);
    assert_int_equal(l->pos.x, Q(-1));
    assert_int_equal(l->pos.y, Q(8));
    assert_int_equal(l->pos.z, Q(2.5));
    assert_int_equal(l->radius, Q(0.25));
    assert_int_equal(l->intensity, Q(3));
    assert_int_equal(l->color.y, 58982); /* 58982.4 */
    assert_int_equal(l->color.z, 52429); /* 52428.8 */
    assert_int_equal(l->line, 6);

    l = &sc.lights[2];
    assert_string_equal(l->name, "panel");
    assert_int_equal(l->kind, ZA_LIGHT_RECT);
    assert_int_equal(l->pos.y, Q(4));
    assert_int_equal(l->edge_u.x, Q(1));
    assert_int_equal(l->edge_u.z, 0);
    assert_int_equal(l->edge_v.z, Q(-1.5));
    assert_int_equal(l->intensity, Q(0.5));
    assert_int_equal(l->color.x, Q(1));
    assert_int_equal(l->line, 7);

    l = &sc.lights[3];
    assert_string_equal(l->name, "tube");
    assert_int_equal(l->kind, ZA_LIGHT_SEGMENT);
    assert_int_equal(l->pos.x, Q(-1));
    assert_int_equal(l->pos.y, Q(3));
    assert_int_equal(l->end.x, Q(1));
    assert_int_equal(l->end.y, Q(3));
    assert_int_equal(l->end.z, 0);
    assert_int_equal(l->line, 8);

    assert_int_equal(sc.n_patches, 3);
    p = &sc.patches[0];
    assert_int_equal(p->basis, ZA_BASIS_BSPLINE);
    assert_int_equal(p->line, 10);
    assert_int_equal(p->kd.x, Q(0.5));
    assert_int_equal(p->kd.y, Q(0.25));
    assert_int_equal(p->kd.z, Q(1));
    assert_int_equal(p->cp[0].x, Q(-1));
    assert_int_equal(p->cp[1].x, -19661); /* -0.3 -> -19660.8 */
    assert_int_equal(p->cp[1].y, Q(0.5));
    assert_int_equal(p->cp[4].y, 13107); /* 13107.2 */
    assert_int_equal(p->cp[5].y, Q(1));
    assert_int_equal(p->cp[10].y, Q(-1));
    assert_int_equal(p->cp[11].y, Q(0.25));
    assert_int_equal(p->cp[15].x, Q(1));
    assert_int_equal(p->cp[15].z, Q(1));

    p = &sc.patches[1];
    assert_int_equal(p->basis, ZA_BASIS_BEZIER);
    assert_int_equal(p->line, 16);
    assert_int_equal(p->kd.x, 52429);
    assert_int_equal(p->cp[5].x, Q(1));
    assert_int_equal(p->cp[5].y, Q(1));
    assert_int_equal(p->cp[15].x, Q(3));
    assert_int_equal(p->cp[15].z, Q(3));
    p = &sc.patches[2];
    assert_int_equal(p->line, 17);
    assert_memory_equal(p->cp, sc.patches[1].cp, sizeof p->cp);
}

static void test_full_scene(void **state)
{
    int line;

    (void)state;
    assert_int_equal(parse(full_scene, &line), ZA_OK);
    assert_int_equal(line, 0);
    check_full_scene();
}

static void test_full_scene_crlf(void **state)
{
    char buf[sizeof full_scene * 2];
    size_t j, k;
    int line;

    (void)state;
    for (j = k = 0; full_scene[j]; j++) {
        if (full_scene[j] == '\n')
            buf[k++] = '\r';
        buf[k++] = full_scene[j];
    }
    assert_int_equal(parse_n(buf, k, &line), ZA_OK);
    check_full_scene();
}

/* Options in either order; tabs and odd spacing; size 512.0 is an integer. */
static void test_forms(void **state)
{
    int line;

    (void)state;
    assert_int_equal(parse("size\t512.0 +1\n" CAM
                           "light a point 1 2 3 intensity 2 color 0.5 0.5 0.5\n"
                           "light b point 1 2 3 color 0.5 0.5 0.5 intensity 2\n"
                           "light c point 1 2 3 intensity 0\n" PATCH,
                           &line),
                     ZA_OK);
    assert_int_equal(sc.width, 512);
    assert_int_equal(sc.height, 1);
    assert_int_equal(sc.lights[0].intensity, Q(2));
    assert_int_equal(sc.lights[0].color.x, Q(0.5));
    assert_memory_equal(&sc.lights[1].color, &sc.lights[0].color, sizeof(za_vec3));
    assert_int_equal(sc.lights[1].intensity, Q(2));
    assert_int_equal(sc.lights[2].intensity, 0);

    /* a name of ZA_NAME_MAX - 1 bytes fits, one of ZA_NAME_MAX does not */
    assert_int_equal(ZA_NAME_MAX, 32);
    assert_int_equal(parse(CAM "light abcdefghijklmnopqrstuvwxyz01234 point 1 2 3\n" PATCH, &line),
                     ZA_OK);
    assert_string_equal(sc.lights[0].name, "abcdefghijklmnopqrstuvwxyz01234");
    assert_int_equal(parse(CAM "light abcdefghijklmnopqrstuvwxyz012345 point 1 2 3\n" PATCH, &line),
                     ZA_ERR_BAD_NAME);
    assert_int_equal(line, 2);

    /* a comment glued to a token ends it */
    assert_int_equal(parse(CAM "ambient 1 1 0.5#x\n" PATCH, &line), ZA_OK);
    assert_int_equal(sc.ambient.z, Q(0.5));

    /* no newline at the end; size 1 1 */
    assert_int_equal(parse("size 1 1\n" CAM "patch bezier " NUMS48, &line), ZA_OK);
    assert_int_equal(sc.width, 1);

    /* the fov's open interval, and up nearly along the view */
    assert_int_equal(parse("camera eye 0 0 0 look 0 5 0 up 0.00002 1 0 fov 179.99998\n" PATCH,
                           &line),
                     ZA_OK);
    assert_int_equal(sc.fov_deg, 180 * 65536 - 1);
    assert_int_equal(sc.up.x, 1);
    assert_int_equal(parse("camera eye 0 0 0 look 0 0 1 up 0 1 0 fov 0.00001\n" PATCH, &line),
                     ZA_OK);
    assert_int_equal(sc.fov_deg, 1);
}

/* Camera extremes: the cross product's terms reach 2^63; the parser must
 * neither overflow (UBSan) nor call this parallel. */
static void test_camera_extremes(void **state)
{
    int line;

    (void)state;
    assert_int_equal(parse("camera eye 0 -32768 -32768 look 0 32767.99998 32767.99998 "
                           "up 0 -32768 32767.99998 fov 40\n" PATCH,
                           &line),
                     ZA_OK);
    assert_int_equal(sc.eye.y, INT32_MIN);
    assert_int_equal(sc.look.z, INT32_MAX);
    assert_int_equal(parse("camera eye -32768 -32768 -32768 look 32767.99998 32767.99998 "
                           "32767.99998 up -32768 -32768 -32768 fov 40\n" PATCH,
                           &line),
                     ZA_ERR_BAD_CAMERA);
    assert_int_equal(parse("camera eye -32768 -32768 -32768 look 32767.99998 32767.99998 "
                           "32767.99998 up -32768 -32768 -32767.99998 fov 40\n" PATCH,
                           &line),
                     ZA_OK);
}

/* ------------------------------------------------------------ decimals */

/* Reference: |s| * 65536 by doubling the decimal digit string 16 times, then
 * rounded half away from zero by the first dropped digit.  s must be a valid
 * decimal.  Returns ZA_ERR_RANGE when the result does not fit Q16.16. */
static za_status ref_q16(const char *s, int32_t *out)
{
    int d[200], n = 0, nf = 0, dot = 0, neg = 0, i, k;
    uint64_t v = 0;

    if (*s == '+' || *s == '-')
        neg = *s++ == '-';
    for (; *s; s++) { /* d[] holds the digits, least significant first */
        if (*s == '.') {
            dot = 1;
            continue;
        }
        nf += dot;
        memmove(d + 1, d, (size_t)n * sizeof d[0]);
        d[0] = *s - '0';
        n++;
    }
    for (k = 0; k < 16; k++) {
        int carry = 0;
        for (i = 0; i < n; i++) {
            int x = d[i] * 2 + carry;
            d[i] = x % 10;
            carry = x / 10;
        }
        if (carry)
            d[n++] = carry;
    }
    for (i = n - 1; i >= nf; i--) {
        v = v * 10 + (uint64_t)d[i];
        if (v > ((uint64_t)1 << 40))
            return ZA_ERR_RANGE;
    }
    if (nf > 0 && d[nf - 1] >= 5)
        v++;
    if (v > (neg ? (uint64_t)1 << 31 : ((uint64_t)1 << 31) - 1))
        return ZA_ERR_RANGE;
    *out = (int32_t)(neg ? -(int64_t)v : (int64_t)v);
    return ZA_OK;
}

/* Parse s as the first control-point coordinate. */
static za_status parse_num(const char *s, za_q16 *v, int *line)
{
    char text[512];
    int n = snprintf(text, sizeof text, CAM "patch bezier\n%s " NUMS48 "\n", s);
    za_status st;

    assert_true(n > 0 && (size_t)n < sizeof text);
    /* NUMS48 has 48 numbers: drop the last one so the count stays 48 */
    text[n - 3] = '\n';
    st = parse_n(text, (size_t)n - 2, line);
    if (st == ZA_OK)
        *v = sc.patches[0].cp[0].x;
    return st;
}

/* Up to 48 numbers in one patch (they must all be valid and in range). */
static void check_batch(char nums[][64], int count)
{
    static char text[48 * 64 + 256];
    size_t n = 0;
    int i, line, fails = 0;

    n += (size_t)snprintf(text + n, sizeof text - n, "%spatch bspline\n", CAM);
    for (i = 0; i < 48; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "%s%s", i < count ? nums[i] : "0",
                              i % 3 == 2 ? "\n" : " ");
    assert_int_equal(parse_n(text, n, &line), ZA_OK);
    for (i = 0; i < count; i++) {
        int32_t want;
        const za_q16 *c = &sc.patches[0].cp[i / 3].x;
        assert_int_equal(ref_q16(nums[i], &want), ZA_OK);
        if (c[i % 3] != want) {
            print_error("\"%s\": got %d want %d\n", nums[i], (int)c[i % 3], (int)want);
            fails++;
        }
    }
    assert_int_equal(fails, 0);
}

typedef struct {
    const char *s;
    za_status code;
    int32_t v;
} num_case;

static const num_case num_cases[] = {
    {"0", ZA_OK, 0},
    {"-0", ZA_OK, 0},
    {"0.5", ZA_OK, 32768},
    {"-0.25", ZA_OK, -16384},
    {"17", ZA_OK, 17 * 65536},
    {"+3", ZA_OK, 3 * 65536},
    {".5", ZA_OK, 32768},
    {"-.5", ZA_OK, -32768},
    {"1.", ZA_OK, 65536},
    {"007.000", ZA_OK, 7 * 65536},
    {"0.1", ZA_OK, 6554},     /* 6553.6 */
    {"-0.1", ZA_OK, -6554},
    {"0.00000762939453125", ZA_OK, 1},  /* 2^-17: a tie, away from zero */
    {"-0.00000762939453125", ZA_OK, -1},
    {"0.0000076293945312499999999", ZA_OK, 0}, /* just below that tie */
    {"0.00000762939453124", ZA_OK, 0},
    {"0.000007629394531250000000001", ZA_OK, 1},
    {"0.00001525878906250", ZA_OK, 1}, /* 2^-16 exactly */
    {"1.999992370605468750", ZA_OK, 131072}, /* 2 - 2^-17: a tie */
    {"-1.999992370605468750", ZA_OK, -131072},
    {"1.99999237060546874999", ZA_OK, 131071},
    {"-1.99999237060546874999", ZA_OK, -131071},
    {"0.99999999999999999999999999", ZA_OK, 65536},
    {"32767.99998", ZA_OK, INT32_MAX},   /* 2147483646.69 */
    {"32767.99999", ZA_OK, INT32_MAX},   /* 2147483647.34 */
    {"32767.9999923706054687", ZA_OK, INT32_MAX}, /* a hair below the tie */
    {"32767.99999237060546875", ZA_ERR_RANGE, 0},  /* the tie rounds to 2^31 */
    {"32768", ZA_ERR_RANGE, 0},
    {"-32768", ZA_OK, INT32_MIN},
    {"-32768.0000076293945312", ZA_OK, INT32_MIN},
    {"-32768.00000762939453125", ZA_ERR_RANGE, 0},
    {"-32769", ZA_ERR_RANGE, 0},
    {"100000", ZA_ERR_RANGE, 0},
    {"99999999999999999999999999999", ZA_ERR_RANGE, 0},
    {"0000000000000000000000000000012.5", ZA_OK, 12 * 65536 + 32768},
    {"1e5", ZA_ERR_NUMBER, 0},
    {"1E5", ZA_ERR_NUMBER, 0},
    {"0x10", ZA_ERR_NUMBER, 0},
    {".", ZA_ERR_NUMBER, 0},
    {"-", ZA_ERR_NUMBER, 0},
    {"+", ZA_ERR_NUMBER, 0},
    {"-.", ZA_ERR_NUMBER, 0},
    {"+-1", ZA_ERR_NUMBER, 0},
    {"--1", ZA_ERR_NUMBER, 0},
    {"1-", ZA_ERR_NUMBER, 0},
    {"1..2", ZA_ERR_NUMBER, 0},
    {"1.2.3", ZA_ERR_NUMBER, 0},
    {"1,5", ZA_ERR_NUMBER, 0},
    {"inf", ZA_ERR_NUMBER, 0},
    {"nan", ZA_ERR_NUMBER, 0},
    {"1/2", ZA_ERR_NUMBER, 0},
    {"\xd9\xa1", ZA_ERR_NUMBER, 0}, /* Arabic-Indic one */
};

static void test_decimal_cases(void **state)
{
    size_t i;
    int fails = 0;

    (void)state;
    for (i = 0; i < sizeof num_cases / sizeof num_cases[0]; i++) {
        za_q16 v = 0x7e57;
        int line;
        za_status st = parse_num(num_cases[i].s, &v, &line);
        int32_t r = 0;
        if (st != num_cases[i].code || (st == ZA_OK && v != num_cases[i].v) ||
            (st != ZA_OK && line != 3)) {
            print_error("\"%s\": got %d (%d) line %d\n", num_cases[i].s, (int)st, (int)v, line);
            fails++;
        }
        /* the reference agrees with the hand-made table */
        if (num_cases[i].code != ZA_ERR_NUMBER &&
            (ref_q16(num_cases[i].s, &r) != num_cases[i].code ||
             (num_cases[i].code == ZA_OK && r != num_cases[i].v))) {
            print_error("reference disagrees on \"%s\"\n", num_cases[i].s);
            fails++;
        }
    }
    assert_int_equal(fails, 0);
}

static uint32_t rng_state = 12345u;
static uint32_t rnd(uint32_t n)
{
    rng_state = rng_state * 1103515245u + 12345u;
    return (rng_state >> 8) % n;
}

/* A random valid decimal: integer parts of several scales, 0 to 30 fraction
 * digits, signs and leading zeros. */
static void random_decimal(char *s, size_t cap)
{
    static const uint32_t scale[] = {1, 10, 1000, 32768, 40000};
    size_t n = 0;
    uint32_t nf = rnd(4) == 0 ? rnd(31) : rnd(11);
    uint32_t ip = rnd(scale[rnd(5)]);
    int int_digits = rnd(8) != 0 || nf == 0;

    switch (rnd(4)) {
    case 0: s[n++] = '-'; break;
    case 1: s[n++] = '+'; break;
    default: break;
    }
    if (rnd(16) == 0)
        s[n++] = '0';
    if (int_digits)
        n += (size_t)snprintf(s + n, cap - n, "%u", (unsigned)ip);
    if (nf > 0 || rnd(8) == 0)
        s[n++] = '.';
    while (nf-- > 0)
        s[n++] = (char)('0' + rnd(10));
    s[n] = '\0';
}

static void test_decimal_random(void **state)
{
    char batch[48][64];
    int count = 0, i, fails = 0;

    (void)state;
    for (i = 0; i < 20000; i++) {
        char s[64];
        int32_t want;
        random_decimal(s, sizeof s);
        if (ref_q16(s, &want) == ZA_OK) {
            memcpy(batch[count++], s, sizeof s);
            if (count == 48) {
                check_batch(batch, count);
                count = 0;
            }
        } else if (i % 16 == 0) { /* out of range: one parse each, fewer of them */
            za_q16 v;
            int line;
            if (parse_num(s, &v, &line) != ZA_ERR_RANGE || line != 3) {
                print_error("\"%s\" should be out of range\n", s);
                fails++;
            }
        }
    }
    if (count)
        check_batch(batch, count);
    assert_int_equal(fails, 0);
}

/* Every tie k + 1/2 (in units of 2^-16) written out exactly, a hair below and
 * a hair above it, at random points of the whole range. */
static void test_decimal_ties(void **state)
{
    char batch[48][64];
    int count = 0, i, j;
    static const uint64_t pow5_17 = 762939453125u;

    (void)state;
    for (i = 0; i < 4000; i++) {
        uint32_t ip = rnd(4) ? rnd(32768) : rnd(3);
        uint32_t m = rnd(65536); /* tie between m and m + 1 */
        uint64_t f17 = (2 * (uint64_t)m + 1) * pow5_17; /* (2m+1) / 2^17 in 10^-17 */
        const char *sign = rnd(2) ? "-" : "";
        char forms[3][64];
        int64_t want[3];
        int64_t mag = (int64_t)ip << 16;

        snprintf(forms[0], 64, "%s%u.%017llu", sign, (unsigned)ip, (unsigned long long)f17);
        snprintf(forms[1], 64, "%s%u.%017llu99999", sign, (unsigned)ip,
                 (unsigned long long)(f17 - 1));
        snprintf(forms[2], 64, "%s%u.%017llu000001", sign, (unsigned)ip, (unsigned long long)f17);
        want[0] = mag + m + 1;
        want[1] = mag + m;
        want[2] = mag + m + 1;
        for (j = 0; j < 3; j++) {
            int32_t r;
            int64_t w = *sign ? -want[j] : want[j];
            if (w > INT32_MAX)
                continue; /* 32767.99999237...: checked in the table */
            assert_int_equal(ref_q16(forms[j], &r), ZA_OK);
            assert_int_equal(r, (int32_t)w);
            memcpy(batch[count++], forms[j], 64);
            if (count == 48) {
                check_batch(batch, count);
                count = 0;
            }
        }
    }
    if (count)
        check_batch(batch, count);
}

/* Every Q16.16 value written exactly (16 fraction digits) reads back as
 * itself, along a stride through the whole range. */
static void test_decimal_exact_values(void **state)
{
    char batch[48][64];
    int count = 0;
    int64_t v;

    (void)state;
    for (v = INT32_MIN; v <= INT32_MAX; v += 65521 * 7 + rnd(1000)) {
        uint64_t a = v < 0 ? (uint64_t)-v : (uint64_t)v;
        /* (a mod 2^16) / 2^16 = (a mod 2^16) * 5^16 / 10^16 */
        uint64_t frac = (a & 0xffff) * 152587890625ull;
        int32_t r;
        snprintf(batch[count], 64, "%s%llu.%016llu", v < 0 ? "-" : "",
                 (unsigned long long)(a >> 16), (unsigned long long)frac);
        assert_int_equal(ref_q16(batch[count], &r), ZA_OK);
        assert_int_equal(r, v);
        count++;
        if (count == 48) {
            check_batch(batch, count);
            count = 0;
        }
    }
    if (count)
        check_batch(batch, count);
}

/* ------------------------------------------------------------- messages */

static void test_status_messages(void **state)
{
    const char *seen[ZA_ERR_SINK + 1];
    int s, t;

    (void)state;
    for (s = ZA_OK; s <= ZA_ERR_SINK; s++) {
        const char *m = za_status_message((za_status)s);
        assert_non_null(m);
        assert_true(strlen(m) > 1);
        assert_true(m[0] >= 'a' && m[0] <= 'z');
        for (t = 0; t < s; t++)
            assert_string_not_equal(m, seen[t]);
        seen[s] = m;
    }
    assert_string_equal(za_status_message(ZA_ERR_UNKNOWN_KEYWORD), "unknown keyword");
    assert_string_equal(za_status_message(ZA_ERR_COUNT), "wrong number of values");
    assert_string_equal(za_status_message(ZA_ERR_NUMBER), "not a number");
    assert_string_equal(za_status_message(ZA_ERR_RANGE), "value out of range");
#if ZA_MAX_PATCHES == 512
    assert_string_equal(za_status_message(ZA_ERR_TOO_MANY_PATCHES), "too many patches (limit 512)");
#endif
    assert_non_null(za_status_message((za_status)99));
}

/* --------------------------------------------------------------- scenes */

static char *read_scene(const char *name, size_t *len)
{
    const char *dir = getenv("ZALPHA_SCENES");
    char path[512];
    FILE *f;
    char *buf;
    long n;

    snprintf(path, sizeof path, "%s/%s", dir ? dir : "scenes", name);
    f = fopen(path, "rb");
    if (f == NULL) {
        print_error("cannot open %s (run from the repository root)\n", path);
        fail();
    }
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)n + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    *len = (size_t)n;
    return buf;
}

static void parse_scene_file(const char *name)
{
    size_t len;
    char *text = read_scene(name, &len);
    int line;
    za_status st = parse_n(text, len, &line);

    if (st != ZA_OK)
        print_error("%s:%d: %s\n", name, line, za_status_message(st));
    assert_int_equal(st, ZA_OK);
    assert_true(text[0] == '#'); /* each scene says what it is for */
    free(text);
}

static void test_scene_files(void **state)
{
    int i, j, below = 0;

    (void)state;
    parse_scene_file("testbed.scn");
    assert_int_equal(sc.n_patches, 1);
    assert_int_equal(sc.patches[0].basis, ZA_BASIS_BSPLINE);
    for (i = 0; i < 16; i++) {
        const za_q16 *c = &sc.patches[0].cp[i].x;
        for (j = 0; j < 3; j++)
            assert_true(c[j] >= -ZA_Q16_ONE && c[j] <= ZA_Q16_ONE);
    }
    assert_int_equal(sc.n_lights, 2);
    assert_string_equal(sc.lights[0].name, "blue");
    assert_int_equal(sc.lights[0].pos.y, Q(17));
    assert_int_equal(sc.lights[0].color.z, Q(1));
    assert_int_equal(sc.lights[0].color.x + sc.lights[0].color.y, 0);
    assert_string_equal(sc.lights[1].name, "green");
    assert_int_equal(sc.lights[1].pos.z, Q(17));
    assert_int_equal(sc.lights[1].color.y, Q(1));
    assert_int_equal(sc.lights[1].color.x + sc.lights[1].color.z, 0);
    assert_int_equal(sc.width, 512);
    assert_int_equal(sc.height, 512);

    parse_scene_file("floating.scn");
    assert_int_equal(sc.n_patches, 2);
    assert_int_equal(sc.patches[0].basis, ZA_BASIS_BEZIER);
    assert_int_equal(sc.patches[1].basis, ZA_BASIS_BEZIER);
    for (i = 0; i < 16; i++) /* the floor is flat at y = 0 */
        assert_int_equal(sc.patches[0].cp[i].y, 0);

    parse_scene_file("teapot.scn");
    assert_int_equal(sc.n_patches, 33); /* 32 of Newell's and the floor */
    for (i = 0; i < 33; i++) {
        assert_int_equal(sc.patches[i].basis, ZA_BASIS_BEZIER);
        for (j = 0; j < 16; j++)
            below += sc.patches[i].cp[j].y < 0;
    }
    assert_int_equal(below, 0); /* nothing under the floor */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_errors_crlf),
        cmocka_unit_test(test_nul_bytes),
        cmocka_unit_test(test_length_bounds_text),
        cmocka_unit_test(test_too_many),
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_full_scene),
        cmocka_unit_test(test_full_scene_crlf),
        cmocka_unit_test(test_forms),
        cmocka_unit_test(test_camera_extremes),
        cmocka_unit_test(test_decimal_cases),
        cmocka_unit_test(test_decimal_random),
        cmocka_unit_test(test_decimal_ties),
        cmocka_unit_test(test_decimal_exact_values),
        cmocka_unit_test(test_status_messages),
        cmocka_unit_test(test_scene_files),
    };
    return cmocka_run_group_tests_name("scene", tests, NULL, NULL);
}
