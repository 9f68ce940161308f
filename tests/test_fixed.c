/* test_fixed.c - za_fixed.h's inline helpers and src/fixed.c, checked
 * against independent references: exact integer bounds for the square root,
 * libm (double) for sine, cosine, tangent and normalisation, hand-worked
 * tables for the divisions (truncating vs flooring vs rounding, as in
 * stb_divide's tests).  The measured maxima are printed; a bound exceeded
 * fails the test.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <cmocka.h>

#include "za_fixed.h"

/* The bounds documented in za_fixed.h and src/fixed.c, in LSB of Q2.30. */
#define SINCOS_MAX_ERR_LSB 0.503
#define NORMALIZE_MAX_ERR_LSB 0.5

#define PI 3.14159265358979323846
#define Q30 1073741824.0 /* 2^30 */

/* splitmix64: a fixed, portable random sequence, so failures reproduce. */
static uint64_t rng_state = UINT64_C(0x5a1fa0123456789b);
static uint64_t rng64(void)
{
    uint64_t z = (rng_state += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}
/* Uniform-ish int64 with about "bits" significant bits, either sign. */
static int64_t rng_signed(unsigned bits)
{
    uint64_t m = bits >= 63 ? (uint64_t)INT64_MAX : ((uint64_t)1 << bits) - 1;
    int64_t x = (int64_t)(rng64() & m);
    return (rng64() & 1) ? -x : x;
}

/* ---------------------------------------------------------------------- */
/* za_isqrt64                                                              */
/* ---------------------------------------------------------------------- */

/* r == floor(sqrt(x)) <=> r^2 <= x < (r+1)^2, in uint64 without overflow. */
static int isqrt_ok(uint64_t x, uint64_t r)
{
    if (r > UINT64_C(0xffffffff))
        return 0;
    if (r * r > x)
        return 0;
    if (r == UINT64_C(0xffffffff))
        return 1; /* (r+1)^2 = 2^64 > every x */
    return (r + 1) * (r + 1) > x;
}

static void check_isqrt(uint64_t x)
{
    uint64_t r = za_isqrt64(x);
    if (!isqrt_ok(x, r))
        fail_msg("za_isqrt64(%llu) = %llu", (unsigned long long)x, (unsigned long long)r);
}

/* k^2 - 1, k^2, k^2 + 1 and their roots k - 1, k, k. */
static void check_square(uint64_t k)
{
    uint64_t sq = k * k;
    assert_int_equal(za_isqrt64(sq), k);
    if (k > 0)
        assert_int_equal(za_isqrt64(sq - 1), k - 1);
    if (sq != UINT64_MAX)
        assert_int_equal(za_isqrt64(sq + 1), k + (k == 0));
}

static void test_isqrt64_edges(void **state)
{
    uint64_t k;
    unsigned i;
    (void)state;

    assert_int_equal(za_isqrt64(0), 0);
    assert_int_equal(za_isqrt64(1), 1);
    assert_int_equal(za_isqrt64(2), 1);
    assert_int_equal(za_isqrt64(3), 1);
    assert_int_equal(za_isqrt64(4), 2);
    assert_int_equal(za_isqrt64(UINT64_MAX), UINT64_C(0xffffffff));
    assert_int_equal(za_isqrt64(UINT64_MAX - 1), UINT64_C(0xffffffff));
    /* (2^32 - 1)^2 = 2^64 - 2^33 + 1 */
    assert_int_equal(za_isqrt64(UINT64_C(0xfffffffe00000001)), UINT64_C(0xffffffff));
    assert_int_equal(za_isqrt64(UINT64_C(0xfffffffe00000000)), UINT64_C(0xfffffffe));
    assert_int_equal(za_isqrt64(UINT64_C(1) << 63), UINT64_C(3037000499));
    assert_int_equal(za_isqrt64(UINT64_C(1) << 62), UINT64_C(1) << 31);

    for (k = 0; k < 200000; k++)
        check_square(k);
    for (k = UINT64_C(0xffffffff) - 200000; k <= UINT64_C(0xffffffff); k++)
        check_square(k);
    for (k = (UINT64_C(1) << 31) - 1000; k < (UINT64_C(1) << 31) + 1000; k++)
        check_square(k);
    for (i = 0; i < 32; i++) {
        check_square((uint64_t)1 << i);
        check_square(((uint64_t)1 << i) + 1);
        check_square(((uint64_t)1 << i) - 1);
    }
    for (i = 0; i < 64; i++) {
        check_isqrt((uint64_t)1 << i);
        check_isqrt(((uint64_t)1 << i) - 1);
        check_isqrt(((uint64_t)1 << i) + 1);
        check_isqrt(UINT64_MAX >> i);
    }
    for (i = 0; i < 200000; i++)
        check_square(rng64() >> 32);
}

static void test_isqrt64_random(void **state)
{
    unsigned i;
    (void)state;
    for (i = 0; i < 2000000; i++) {
        uint64_t x = rng64();
        check_isqrt(x);
        check_isqrt(x >> (x & 63)); /* all magnitudes */
    }
}

/* ---------------------------------------------------------------------- */
/* za_sincos_deg                                                           */
/* ---------------------------------------------------------------------- */

static double sincos_max_err;

/* Reference: the exact Q16.16 angle in double, reduced by fmod (exact),
 * then libm. */
static void check_sincos(za_q16 deg)
{
    za_q2_30 s, c;
    double d = fmod((double)deg / 65536.0, 360.0);
    double rs = sin(d * PI / 180.0) * Q30;
    double rc = cos(d * PI / 180.0) * Q30;
    double es, ec;

    za_sincos_deg(deg, &s, &c);
    es = fabs((double)s - rs);
    ec = fabs((double)c - rc);
    if (es > sincos_max_err)
        sincos_max_err = es;
    if (ec > sincos_max_err)
        sincos_max_err = ec;
    if (es > SINCOS_MAX_ERR_LSB + 1e-6 || ec > SINCOS_MAX_ERR_LSB + 1e-6)
        fail_msg("za_sincos_deg(%ld/65536 deg) = (%ld, %ld), want (%.3f, %.3f)",
                 (long)deg, (long)s, (long)c, rs, rc);
}

static void test_sincos_exact_values(void **state)
{
    static const struct {
        int32_t deg;
        za_q2_30 s, c;
    } cases[] = {
        {0, 0, ZA_Q2_30_ONE},
        {90, ZA_Q2_30_ONE, 0},
        {180, 0, -ZA_Q2_30_ONE},
        {270, -ZA_Q2_30_ONE, 0},
        {360, 0, ZA_Q2_30_ONE},
        {-90, -ZA_Q2_30_ONE, 0},
        {-180, 0, -ZA_Q2_30_ONE},
        {-270, ZA_Q2_30_ONE, 0},
        {30, ZA_Q2_30_ONE / 2, 929887697},   /* cos 30 = round(2^30 sqrt(3)/2) */
        {60, 929887697, ZA_Q2_30_ONE / 2},
        {150, ZA_Q2_30_ONE / 2, -929887697},
        {-30, -ZA_Q2_30_ONE / 2, 929887697},
        {45, 759250125, 759250125},          /* round(2^30 / sqrt(2)) */
        {720, 0, ZA_Q2_30_ONE},
        {-32760, 0, ZA_Q2_30_ONE},           /* -91 * 360 */
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        za_q2_30 s, c;
        za_sincos_deg(cases[i].deg * ZA_Q16_ONE, &s, &c);
        assert_int_equal(s, cases[i].s);
        assert_int_equal(c, cases[i].c);
    }
}

/* Every Q16.16 angle in [0, 90]: the only angles CORDIC itself sees. */
static void test_sincos_exhaustive_first_quadrant(void **state)
{
    za_q16 d;
    (void)state;
    sincos_max_err = 0;
    for (d = 0; d <= 90 * ZA_Q16_ONE; d++)
        check_sincos(d);
    print_message("sincos [0, 90] all %ld angles: max error %.6f LSB of Q2.30\n",
                  (long)(90 * ZA_Q16_ONE + 1), sincos_max_err);
}

static void test_sincos_sweep_and_random(void **state)
{
    int32_t d;
    unsigned i;
    (void)state;
    sincos_max_err = 0;
    /* Dense sweep of [-720, 720]: every 53rd Q16.16 step (an odd prime, so
     * all residues of the low bits occur), plus every whole degree. */
    for (d = -720 * ZA_Q16_ONE; d <= 720 * ZA_Q16_ONE; d += 53)
        check_sincos(d);
    for (d = -720; d <= 720; d++)
        check_sincos(d * ZA_Q16_ONE);
    /* Random angles over the whole Q16.16 range, and the extremes. */
    for (i = 0; i < 1000000; i++)
        check_sincos((za_q16)(uint32_t)rng64());
    check_sincos(INT32_MIN);
    check_sincos(INT32_MAX);
    check_sincos(INT32_MIN + 1);
    print_message("sincos [-720, 720] sweep + random: max error %.6f LSB of Q2.30\n",
                  sincos_max_err);
}

/* Exact identities the angle reduction promises. */
static void test_sincos_symmetry(void **state)
{
    unsigned i;
    (void)state;
    for (i = 0; i < 200000; i++) {
        za_q16 d = (za_q16)(rng64() % (uint64_t)(20000 * ZA_Q16_ONE));
        za_q2_30 s, c, s2, c2;
        za_sincos_deg(d, &s, &c);
        za_sincos_deg(-d, &s2, &c2);
        assert_int_equal(s2, -s); /* odd */
        assert_int_equal(c2, c);  /* even */
        za_sincos_deg(d + 360 * ZA_Q16_ONE, &s2, &c2);
        assert_int_equal(s2, s); /* periodic */
        assert_int_equal(c2, c);
        za_sincos_deg(180 * ZA_Q16_ONE - d, &s2, &c2);
        assert_int_equal(s2, s);
        assert_int_equal(c2, -c);
    }
}

/* tan(fov/2) = s/c for fov in (0, 180): the camera's use. */
static void test_sincos_tan_half_fov(void **state)
{
    const double eps = SINCOS_MAX_ERR_LSB / Q30;
    double max_q16_err = 0;
    za_q16 h;
    (void)state;
    for (h = 1; h < 90 * ZA_Q16_ONE; h += 7) { /* h = fov/2 */
        za_q2_30 s, c;
        double hr = (double)h / 65536.0 * PI / 180.0;
        double t = tan(hr), sr = sin(hr), cr = cos(hr);
        double tc, bound;

        za_sincos_deg(h, &s, &c);
        assert_true(s > 0 && c > 0);
        tc = (double)s / (double)c;
        /* s/c - S/C = (ds C - S dc) / (C c) with |ds|, |dc| <= eps. */
        bound = eps * (sr + cr) / (cr * ((double)c / Q30)) * (1 + 1e-9) + 1e-15 * t;
        if (fabs(tc - t) > bound)
            fail_msg("fov/2 = %ld/65536: s/c = %.17g, tan = %.17g", (long)h, tc, t);
        /* In Q16.16, rounded division: within 0.51 LSB up to fov = 170. */
        if (h <= 85 * ZA_Q16_ONE) {
            za_q16 tq = (za_q16)za_div_round64((int64_t)s * 65536, c);
            double e = fabs((double)tq - t * 65536.0);
            if (e > max_q16_err)
                max_q16_err = e;
            assert_true(e <= 0.51);
        }
    }
    print_message("tan(fov/2) = s/c as Q16.16, fov <= 170: max error %.6f LSB\n", max_q16_err);
}

/* ---------------------------------------------------------------------- */
/* za_normalize3                                                           */
/* ---------------------------------------------------------------------- */

static double norm_max_err;

static void check_normalize(int64_t x, int64_t y, int64_t z)
{
    int64_t v[3];
    za_q2_30 out[3];
    double n;
    int i;

    v[0] = x;
    v[1] = y;
    v[2] = z;
    if (x == 0 && y == 0 && z == 0) {
        assert_int_equal(za_normalize3(v, out), 0);
        return;
    }
    n = sqrt((double)x * (double)x + (double)y * (double)y + (double)z * (double)z);
    assert_int_equal(za_normalize3(v, out), 1);
    for (i = 0; i < 3; i++) {
        double ref = (double)v[i] / n * Q30;
        double e = fabs((double)out[i] - ref);
        if (e > norm_max_err)
            norm_max_err = e;
        if (e > NORMALIZE_MAX_ERR_LSB + 2e-6) /* + the double reference's error */
            fail_msg("za_normalize3(%lld, %lld, %lld)[%d] = %ld, want %.4f",
                     (long long)x, (long long)y, (long long)z, i, (long)out[i], ref);
        if ((v[i] < 0 && out[i] > 0) || (v[i] > 0 && out[i] < 0))
            fail_msg("za_normalize3: sign of component %d flipped", i);
    }
}

static void test_normalize3_zero(void **state)
{
    const int64_t v[3] = {0, 0, 0};
    za_q2_30 out[3] = {123, -456, 789};
    (void)state;
    assert_int_equal(za_normalize3(v, out), 0);
    assert_int_equal(out[0], 0);
    assert_int_equal(out[1], 0);
    assert_int_equal(out[2], 0);
}

static void test_normalize3_exact(void **state)
{
    static const int64_t axes[] = {1, 2, 3, 1000, 65536, 123456789, INT64_C(1) << 40,
                                   INT64_C(1) << 62, INT64_MAX, -1, -7, INT64_MIN + 1,
                                   INT64_MIN};
    size_t i;
    (void)state;
    for (i = 0; i < sizeof axes / sizeof axes[0]; i++) {
        int j;
        for (j = 0; j < 3; j++) {
            int64_t v[3] = {0, 0, 0};
            za_q2_30 out[3];
            v[j] = axes[i];
            assert_int_equal(za_normalize3(v, out), 1);
            assert_int_equal(out[j], axes[i] < 0 ? -ZA_Q2_30_ONE : ZA_Q2_30_ONE);
            assert_int_equal(out[(j + 1) % 3], 0);
            assert_int_equal(out[(j + 2) % 3], 0);
        }
    }
    {
        /* 3-4-5 and 2-3-6-7 triangles at several scales: exact ratios. */
        int s;
        for (s = 0; s <= 59; s++) {
            int64_t m = INT64_C(1) << s;
            int64_t v[3];
            za_q2_30 out[3];
            v[0] = 3 * m;
            v[1] = -4 * m;
            v[2] = 0;
            assert_int_equal(za_normalize3(v, out), 1);
            assert_int_equal(out[0], 644245094);  /* round(0.6 * 2^30) */
            assert_int_equal(out[1], -858993459); /* round(-0.8 * 2^30) */
            assert_int_equal(out[2], 0);
            v[0] = 2 * m;
            v[1] = 3 * m;
            v[2] = -6 * m;
            assert_int_equal(za_normalize3(v, out), 1);
            assert_int_equal(out[0], 306783378);  /* round(2/7 * 2^30) */
            assert_int_equal(out[1], 460175067);  /* round(3/7 * 2^30) */
            assert_int_equal(out[2], -920350135); /* round(-6/7 * 2^30) */
        }
    }
}

static void test_normalize3_random(void **state)
{
    unsigned bits, i;
    (void)state;
    norm_max_err = 0;
    check_normalize(1, 1, 1);
    check_normalize(-1, 1, -1);
    check_normalize(INT64_MIN, INT64_MIN, INT64_MIN);
    check_normalize(INT64_MAX, INT64_MAX, INT64_MAX);
    check_normalize(INT64_MIN, INT64_MAX, 1);
    check_normalize(INT64_C(1) << 62, -(INT64_C(1) << 62), INT64_C(1) << 62);
    /* All components of one magnitude, 1 .. 2^63. */
    for (bits = 1; bits <= 63; bits++)
        for (i = 0; i < 20000; i++)
            check_normalize(rng_signed(bits), rng_signed(bits), rng_signed(bits));
    /* Mixed magnitudes: one long component, the others much shorter. */
    for (i = 0; i < 300000; i++) {
        unsigned b0 = 1 + (unsigned)(rng64() % 63);
        unsigned b1 = 1 + (unsigned)(rng64() % 63);
        unsigned b2 = 1 + (unsigned)(rng64() % 63);
        check_normalize(rng_signed(b0), rng_signed(b1), rng_signed(b2));
    }
    print_message("normalize3 random vectors, |v| from 1 to 2^63: max error %.6f LSB of Q2.30\n",
                  norm_max_err);
}

/* ---------------------------------------------------------------------- */
/* za_normalize3_fast                                                      */
/* ---------------------------------------------------------------------- */

static double fast_max_err;

static void check_fast(int64_t x, int64_t y, int64_t z)
{
    const int64_t v[3] = {x, y, z};
    za_q2_30 out[3];
    /* long double: the reference's own error stays far below 1e-6 LSB */
    long double n = sqrtl((long double)x * x + (long double)y * y + (long double)z * z);
    assert_int_equal(za_normalize3_fast(v, out), n != 0);
    if (n == 0)
        return;
    for (int i = 0; i < 3; i++) {
        double e = fabs((double)((long double)out[i] - (long double)v[i] / n * Q30));
        fast_max_err = e > fast_max_err ? e : fast_max_err;
        if (e > ZA_NORMALIZE3_FAST_MAX_ERR)
            fail_msg("za_normalize3_fast(%lld, %lld, %lld)[%d] = %ld: %.3f LSB off",
                     (long long)x, (long long)y, (long long)z, i, (long)out[i], e);
        if ((v[i] < 0 && out[i] > 0) || (v[i] > 0 && out[i] < 0) || (v[i] == 0 && out[i] != 0))
            fail_msg("za_normalize3_fast: component %d: sign flipped or zero lost", i);
        if (out[i] > ZA_Q2_30_ONE || out[i] < -ZA_Q2_30_ONE)
            fail_msg("za_normalize3_fast: component %d beyond 1", i);
    }
}

static void test_normalize3_fast(void **state)
{
    const int64_t zero[3] = {0, 0, 0};
    za_q2_30 out[3] = {1, 2, 3};
    (void)state;
    fast_max_err = 0;
    assert_int_equal(za_normalize3_fast(zero, out), 0);
    assert_true(out[0] == 0 && out[1] == 0 && out[2] == 0);
    check_fast(INT64_MIN, INT64_MIN, INT64_MIN);
    check_fast(INT64_MAX, INT64_MIN, 1);
    check_fast(1, 0, 0);
    /* every seed interval at both ends, and between: one axis of length
     * s = sqrt(x) * 2^31 for x across [1/4, 1), two and three components */
    for (int64_t k = 0; k <= 3 * 4096; k++) {
        int64_t s = (int64_t)sqrt((0.25 + k / 16384.0) * 4611686018427387904.0); /* x * 2^62 */
        for (int sh = -20; sh <= 30; sh += 10) {
            int64_t a = sh < 0 ? s >> -sh : s << sh;
            check_fast(a, 0, 0);
            check_fast(0, -a, a / 3);
            check_fast(a, a, -a);
        }
    }
    /* random vectors of every scale, and mixed magnitudes */
    for (unsigned bits = 1; bits <= 63; bits++)
        for (unsigned i = 0; i < 20000; i++)
            check_fast(rng_signed(bits), rng_signed(bits), rng_signed(bits));
    for (unsigned i = 0; i < 300000; i++)
        check_fast(rng_signed(1 + (unsigned)(rng64() % 63)), rng_signed(1 + (unsigned)(rng64() % 63)),
                   rng_signed(1 + (unsigned)(rng64() % 63)));
    print_message("normalize3_fast: max error %.3f LSB of Q2.30 (bound %d)\n", fast_max_err,
                  ZA_NORMALIZE3_FAST_MAX_ERR);
}

/* ---------------------------------------------------------------------- */
/* za_unit_cos_fast                                                        */
/* ---------------------------------------------------------------------- */

static double cos_max_err;

/* n (from za_normalize3_fast of m, as the shading passes have it) against
 * v, referred to n . v / |v| in long double. */
static void check_cos(const int64_t m[3], int64_t x, int64_t y, int64_t z)
{
    const int64_t v[3] = {x, y, z};
    za_q2_30 n[3], cs = 7;
    long double len = sqrtl((long double)x * x + (long double)y * y + (long double)z * z), ref;
    double e;
    assert_int_equal(za_normalize3_fast(m, n), 1);
    assert_int_equal(za_unit_cos_fast(n, v, &cs), len != 0);
    if (len == 0) {
        assert_int_equal(cs, 7);
        return;
    }
    ref = ((long double)n[0] * x + (long double)n[1] * y + (long double)n[2] * z) / len;
    e = fabs((double)((long double)cs - ref));
    cos_max_err = e > cos_max_err ? e : cos_max_err;
    if (e > ZA_UNIT_COS_FAST_MAX_ERR)
        fail_msg("za_unit_cos_fast(%lld, %lld, %lld) = %ld: %.3f LSB off", (long long)x, (long long)y, (long long)z,
                 (long)cs, e);
    if (cs > ZA_Q2_30_ONE || cs < -ZA_Q2_30_ONE)
        fail_msg("za_unit_cos_fast: %ld beyond [-1, 1]", (long)cs);
}

static void test_unit_cos_fast(void **state)
{
    const int64_t ax[3] = {1, 0, 0}, diag[3] = {-5, 5, 5};
    (void)state;
    cos_max_err = 0;
    check_cos(ax, 0, 0, 0);
    check_cos(ax, 1, 0, 0);
    check_cos(ax, -1, 0, 0);
    check_cos(ax, INT64_MIN, INT64_MIN, INT64_MIN);
    check_cos(diag, INT64_MIN, INT64_MAX, INT64_MAX); /* the largest dot product */
    check_cos(diag, INT64_MAX, INT64_MIN, INT64_MIN);
    /* one axis of every seed interval's length, along and across n */
    for (int64_t k = 0; k <= 3 * 4096; k++) {
        int64_t s = (int64_t)sqrt((0.25 + k / 16384.0) * 4611686018427387904.0); /* x * 2^62 */
        for (int sh = -20; sh <= 30; sh += 10) {
            int64_t a = sh < 0 ? s >> -sh : s << sh;
            check_cos(ax, a, 0, 0);
            check_cos(diag, 0, -a, a / 3);
            check_cos(diag, a, a, -a);
        }
    }
    /* random normals and vectors of every scale */
    for (unsigned bits = 1; bits <= 63; bits++)
        for (unsigned i = 0; i < 20000; i++) {
            int64_t m[3] = {rng_signed(31), rng_signed(31), rng_signed(31)};
            if (m[0] == 0 && m[1] == 0 && m[2] == 0)
                m[2] = 1;
            check_cos(m, rng_signed(bits), rng_signed(bits), rng_signed(bits));
        }
    print_message("unit_cos_fast: max error %.3f LSB of Q2.30 (bound %d)\n", cos_max_err, ZA_UNIT_COS_FAST_MAX_ERR);
}

/* ---------------------------------------------------------------------- */
/* Inline helpers                                                          */
/* ---------------------------------------------------------------------- */

static void test_asr_floor(void **state)
{
    unsigned i, n;
    (void)state;
    for (n = 0; n < 32; n++) {
        assert_int_equal(za_asr32(-1, n), -1);
        assert_int_equal(za_asr32(INT32_MIN, n), (int32_t)(-((int64_t)1 << (31 - n))));
    }
    for (n = 0; n < 64; n++) {
        assert_true(za_asr64(-1, n) == -1);
        assert_true(za_asr64(INT64_MIN, n) == (n == 0 ? INT64_MIN : -(INT64_C(1) << (63 - n))));
    }
    assert_int_equal(za_asr32(-5, 1), -3);
    assert_int_equal(za_asr32(-4, 1), -2);
    assert_int_equal(za_asr32(-3, 1), -2);
    assert_int_equal(za_asr32(5, 1), 2);
    assert_int_equal(za_asr32(-65537, 16), -2);
    assert_int_equal(za_asr32(-65536, 16), -1);
    assert_int_equal(za_asr32(-1, 16), -1);
    assert_true(za_asr64(INT64_C(-5), 1) == -3);
    assert_true(za_asr64(-(INT64_C(1) << 40) - 1, 40) == -2);
    for (i = 0; i < 200000; i++) {
        int32_t x = (int32_t)(uint32_t)rng64();
        int64_t y = (int64_t)rng64();
        int64_t p, q;
        n = (unsigned)(rng64() % 32);
        assert_int_equal(za_asr32(x, n), (int32_t)floor((double)x / ldexp(1.0, (int)n)));
        n = (unsigned)(rng64() % 63);
        p = INT64_C(1) << n;
        q = y / p; /* C99: truncating */
        if (q * p != y && y < 0)
            q -= 1;
        assert_true(za_asr64(y, n) == q);
    }
}

/* Against the magnitude rounded in unsigned arithmetic, ties included. */
static void test_round_shift_b62(void **state)
{
    unsigned i, n;
    (void)state;
    for (i = 0; i < 400000; i++) {
        uint64_t m = rng64() >> 3; /* |x| < 2^61 */
        int64_t x, want;
        n = 1 + (unsigned)(rng64() % 62);
        if (i & 1) /* an exact tie, or one either side of it */
            m = ((m >> n) << n) + ((uint64_t)1 << (n - 1)) + (rng64() % 3) - 1;
        x = rng64() & 1 ? -(int64_t)m : (int64_t)m;
        want = (int64_t)((m + ((uint64_t)1 << (n - 1))) >> n);
        assert_true(za_round_shift64_b62(x, n) == (x < 0 ? -want : want));
        assert_true(za_round_shift64_b62(x, n) == za_round_shift64(x, n));
    }
    assert_true(za_round_shift64_b62(-3, 1) == -2); /* -1.5 -> -2 */
    assert_true(za_round_shift64_b62(3, 1) == 2);
    assert_true(za_round_shift64_b62(-1, 1) == -1);
    assert_true(za_round_shift64_b62(-(INT64_C(1) << 29), 30) == -1); /* -0.5 */
    assert_true(za_round_shift64_b62(-(INT64_C(1) << 29) + 1, 30) == 0);
}

static void test_div_signs(void **state)
{
    static const struct {
        int64_t a, b, trunc, floor, round;
    } cases[] = {
        {7, 2, 3, 3, 4},
        {-7, 2, -3, -4, -4},
        {7, -2, -3, -4, -4},
        {-7, -2, 3, 3, 4},
        {5, 3, 1, 1, 2},
        {-5, 3, -1, -2, -2},
        {5, -3, -1, -2, -2},
        {-5, -3, 1, 1, 2},
        {4, 3, 1, 1, 1},
        {-4, 3, -1, -2, -1},
        {4, -3, -1, -2, -1},
        {-4, -3, 1, 1, 1},
        {1, 2, 0, 0, 1},
        {-1, 2, 0, -1, -1},
        {1, -2, 0, -1, -1},
        {-1, -2, 0, 0, 1},
        {-3, 4, 0, -1, -1},
        {3, -4, 0, -1, -1},
        {-6, 3, -2, -2, -2},
        {6, -3, -2, -2, -2},
        {0, 5, 0, 0, 0},
        {0, -5, 0, 0, 0},
        {-1, 1000, 0, -1, 0},
        {INT64_MAX, 2, INT64_C(4611686018427387903), INT64_C(4611686018427387903),
         INT64_C(4611686018427387904)},
        {INT64_MIN + 1, 2, INT64_C(-4611686018427387903), INT64_C(-4611686018427387904),
         INT64_C(-4611686018427387904)},
        {INT64_MIN, 3, INT64_C(-3074457345618258602), INT64_C(-3074457345618258603),
         INT64_C(-3074457345618258603)},
        {INT64_MIN, INT64_MAX, -1, -2, -1},
        {INT64_MAX, INT64_MIN, 0, -1, -1},
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        int64_t a = cases[i].a, b = cases[i].b;
        if (a / b != cases[i].trunc || za_div_floor64(a, b) != cases[i].floor ||
            za_div_round64(a, b) != cases[i].round)
            fail_msg("%lld / %lld: trunc %lld floor %lld round %lld", (long long)a,
                     (long long)b, (long long)(a / b), (long long)za_div_floor64(a, b),
                     (long long)za_div_round64(a, b));
    }
    /* Random operands small enough for exact double: round() is ties away
     * from zero, floor() toward minus infinity. */
    for (i = 0; i < 500000; i++) {
        int64_t a = rng_signed(40);
        int64_t b = rng_signed(1 + (unsigned)(rng64() % 20));
        if (b == 0)
            continue;
        assert_true(za_div_floor64(a, b) == (int64_t)floor((double)a / (double)b));
        assert_true(za_div_round64(a, b) == (int64_t)round((double)a / (double)b));
    }
}

static void test_mul_q16_rounding(void **state)
{
    unsigned i;
    (void)state;
    /* Exact half-LSB products: ties go away from zero. */
    assert_int_equal(za_mul_q16(1, 32768), 1);   /* 0.5 LSB -> 1 */
    assert_int_equal(za_mul_q16(-1, 32768), -1); /* -0.5 LSB -> -1 */
    assert_int_equal(za_mul_q16(1, -32768), -1);
    assert_int_equal(za_mul_q16(-1, -32768), 1);
    assert_int_equal(za_mul_q16(3, 32768), 2); /* 1.5 -> 2 */
    assert_int_equal(za_mul_q16(-3, 32768), -2);
    assert_int_equal(za_mul_q16(5, 32768), 3); /* 2.5 -> 3, not to even */
    assert_int_equal(za_mul_q16(-5, 32768), -3);
    /* Just below and above a half. */
    assert_int_equal(za_mul_q16(1, 32767), 0);
    assert_int_equal(za_mul_q16(-1, 32767), 0);
    assert_int_equal(za_mul_q16(1, 32769), 1);
    assert_int_equal(za_mul_q16(-1, 32769), -1);
    assert_int_equal(za_mul_q16(ZA_Q16_ONE, -123456), -123456);
    assert_int_equal(za_mul_q16(-2 * ZA_Q16_ONE, 3 * ZA_Q16_ONE), -6 * ZA_Q16_ONE);
    assert_int_equal(za_mul_q16_q2_30(-1, ZA_Q2_30_ONE / 2), -1);
    assert_int_equal(za_mul_q16_q2_30(1, ZA_Q2_30_ONE / 2), 1);
    assert_int_equal(za_div_q16(-1, 2 * ZA_Q16_ONE), -1); /* -0.5 LSB -> -1 */
    for (i = 0; i < 500000; i++) {
        za_q16 a = (za_q16)rng_signed(23), b = (za_q16)rng_signed(23);
        assert_int_equal(za_mul_q16(a, b), (za_q16)round((double)a * (double)b / 65536.0));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_isqrt64_edges),
        cmocka_unit_test(test_isqrt64_random),
        cmocka_unit_test(test_sincos_exact_values),
        cmocka_unit_test(test_sincos_exhaustive_first_quadrant),
        cmocka_unit_test(test_sincos_sweep_and_random),
        cmocka_unit_test(test_sincos_symmetry),
        cmocka_unit_test(test_sincos_tan_half_fov),
        cmocka_unit_test(test_normalize3_zero),
        cmocka_unit_test(test_normalize3_exact),
        cmocka_unit_test(test_normalize3_random),
        cmocka_unit_test(test_normalize3_fast),
        cmocka_unit_test(test_unit_cos_fast),
        cmocka_unit_test(test_asr_floor),
        cmocka_unit_test(test_round_shift_b62),
        cmocka_unit_test(test_div_signs),
        cmocka_unit_test(test_mul_q16_rounding),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
