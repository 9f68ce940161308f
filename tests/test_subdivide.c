/* test_subdivide.c - the Catmull split (src/subdivide.c) against an
 * independent exact reference, and the renderer's crack-free promise.
 *
 * Reference: the restriction of a bicubic Bezier patch to the dyadic square
 * [u0,u1] x [v0,v1] has control point (i, j) = the patch's blossom at
 * (u0^(3-i), u1^i ; v0^(3-j), v1^j), a de Casteljau evaluation with a
 * different parameter at each of its three levels.  With u0 = k / 2^d the
 * blossom is computed exactly as a 128-bit numerator over 2^(6d), in the
 * portable s128 below (32-bit targets have no __int128), so the check is
 * the same, bit for bit, on every architecture.
 *
 * Checked:
 *  - s128 itself, against values computed independently;
 *  - with coordinates multiples of 2^(6d), d levels of za_split4 are exact;
 *  - with full 30-bit coordinates, down to ZA_SUBDIV_MAX_DEPTH, every
 *    coordinate lies within [exact - 3d, exact] (subdivide.h's bound); the
 *    largest error per level is printed;
 *  - the leaves of a patch, and of two patches sharing an edge in opposite
 *    (or transposed) directions, share boundary control points bit for bit;
 *    the split commutes with reversing a curve;
 *  - za_hull_box and za_hull_box4 give each patch's least and greatest
 *    coordinates;
 *  - a render of a patch covering the whole view (flat from above, flat in
 *    perspective, curved, towards the horizon; partly behind the eye) has
 *    alpha and front coverage exactly 1.0 in every pixel, and the leaves of
 *    za_screen_walk alone (their outlines) sum to exactly 1.0 in every pixel,
 *    also across the shared edges of four patches tiling one plane;
 *  - two renders of a scene hash alike, and a 1/65536 change does not.
 * The full-view renders are 512x512, or ZA_TEST_FRAME x ZA_TEST_FRAME when
 * that is set (make cross-test: 128 under qemu, where a 512x512 render costs
 * minutes; the host keeps 512, and the cross images are compared with the
 * host's bytes by cross_raw.sh).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "coverage.h"
#include "eye_pass.h"
#include "screen_walk.h"
#include "zalpha.h"

/* ---------------------------------------------------------------------- */
/* s128: an exact signed 128-bit integer                                   */
/* ---------------------------------------------------------------------- */

/* Two's complement in two 64-bit halves, arithmetic modulo 2^128 like
 * __int128's; only what the reference needs.  Its values stay below 2^102
 * in magnitude (2^29 times 2^(6 * 12)), so nothing wraps. */
typedef struct {
    uint64_t lo, hi;
} s128;

static s128 s128_of(int64_t v)
{
    s128 r = {(uint64_t)v, v < 0 ? UINT64_MAX : 0};
    return r;
}
static s128 s128_add(s128 a, s128 b)
{
    s128 r = {a.lo + b.lo, a.hi + b.hi};
    r.hi += r.lo < a.lo;
    return r;
}
static s128 s128_sub(s128 a, s128 b)
{
    s128 r = {a.lo - b.lo, a.hi - b.hi};
    r.hi -= a.lo < b.lo;
    return r;
}
static s128 s128_neg(s128 a) { return s128_sub(s128_of(0), a); }
static int s128_is_neg(s128 a) { return (int)(a.hi >> 63); }
/* a * b, b a signed 64-bit integer: |a| * |b| from 32-bit partial products. */
static s128 s128_mul(s128 a, int64_t b)
{
    uint64_t m = b < 0 ? 0 - (uint64_t)b : (uint64_t)b;
    uint64_t a0 = a.lo & 0xffffffffu, a1 = a.lo >> 32, m0 = m & 0xffffffffu, m1 = m >> 32;
    uint64_t p00 = a0 * m0, p01 = a0 * m1, p10 = a1 * m0, p11 = a1 * m1;
    uint64_t mid = (p00 >> 32) + (p01 & 0xffffffffu) + (p10 & 0xffffffffu); /* < 2^34 */
    s128 r;
    r.lo = (mid << 32) | (p00 & 0xffffffffu);
    r.hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32) + a.hi * m;
    return b < 0 ? s128_neg(r) : r;
}
/* a * 2^n, 0 <= n < 128. */
static s128 s128_shl(s128 a, int n)
{
    s128 r;
    if (n == 0)
        return a;
    if (n >= 64) {
        r.hi = a.lo << (n - 64);
        r.lo = 0;
    } else {
        r.hi = (a.hi << n) | (a.lo >> (64 - n));
        r.lo = a.lo << n;
    }
    return r;
}
/* -1, 0 or 1 as a <, = or > b (signed). */
static int s128_cmp(s128 a, s128 b)
{
    uint64_t ah = a.hi ^ (UINT64_C(1) << 63), bh = b.hi ^ (UINT64_C(1) << 63);
    if (ah != bh)
        return ah < bh ? -1 : 1;
    return a.lo < b.lo ? -1 : a.lo > b.lo;
}
static int s128_sign(s128 a) { return s128_cmp(a, s128_of(0)); }
/* The nearest double (ties to even), as (double) of an __int128 gives: the
 * top 64 bits, with every lower bit folded into the last one (sticky), are
 * rounded once by the uint64_t conversion, then scaled exactly. */
static double s128_to_double(s128 a)
{
    int neg = s128_is_neg(a), n = 0;
    uint64_t top;
    double r;
    if (neg)
        a = s128_neg(a); /* the magnitude, unsigned */
    if (a.hi == 0) {
        r = (double)a.lo;
    } else {
        while (n < 64 && (a.hi >> n) != 0)
            n++; /* bits of the high half, 1..64 */
        top = n == 64 ? a.hi : (a.hi << (64 - n)) | (a.lo >> n);
        top |= (n == 64 ? a.lo : a.lo & ((UINT64_C(1) << n) - 1)) != 0;
        r = ldexp((double)top, n);
    }
    return neg ? -r : r;
}

/* s128 against values computed independently (Python integers): carries
 * between the halves and the 32-bit partial products, signs, the shift,
 * the comparison, and the rounding of s128_to_double on both of its paths
 * (ties to even, sticky low bits). */
static void assert_s128(s128 got, uint64_t lo, uint64_t hi)
{
    if (got.lo != lo || got.hi != hi)
        fail_msg("s128 %016llx %016llx, expected %016llx %016llx", (unsigned long long)got.hi,
                 (unsigned long long)got.lo, (unsigned long long)hi, (unsigned long long)lo);
}

static void test_s128(void **state)
{
    /* a = -(2^80 + 0x123456789abcdef), b = 2^101 - 0xfedcba987654321 */
    s128 a = s128_sub(s128_neg(s128_shl(s128_of(1), 80)), s128_of(0x123456789abcdef));
    s128 b = s128_sub(s128_shl(s128_of(1), 101), s128_of(0xfedcba987654321));
    (void)state;
    assert_s128(a, UINT64_C(0xfedcba9876543211), UINT64_C(0xfffffffffffeffff));
    assert_s128(b, UINT64_C(0xf0123456789abcdf), UINT64_C(0x0000001fffffffff));
    assert_s128(s128_add(a, b), UINT64_C(0xeeeeeeeeeeeeeef0), UINT64_C(0x0000001ffffeffff));
    assert_s128(s128_sub(a, b), UINT64_C(0x0eca8641fdb97532), UINT64_C(0xffffffdfffff0000));
    assert_s128(s128_mul(a, -((INT64_C(1) << 40) + 0xfedcba97)), UINT64_C(0x579bdf11235a1df9),
                UINT64_C(0x0100fedddefe618a));
    assert_s128(s128_mul(b, -0x7fffff), UINT64_C(0xc4d5e6f8091abcdf), UINT64_C(0xf00000200007f6e5));
    assert_s128(s128_mul(b, 0), 0, 0);
    assert_s128(s128_shl(s128_of(-0x1234567), 72), 0, UINT64_C(0xfffffffedcba9900));
    assert_true(s128_cmp(a, b) < 0 && s128_cmp(b, a) > 0 && s128_cmp(a, a) == 0);
    assert_true(s128_sign(s128_of(-1)) < 0 && s128_sign(s128_of(0)) == 0);
    assert_true(s128_cmp(s128_of(INT64_MIN), s128_of(INT64_MAX)) < 0);
    assert_true(s128_cmp(s128_shl(s128_of(1), 64), s128_of(INT64_MAX)) > 0);
    assert_true(s128_to_double(a) == -0x1.0000012345679p80);
    assert_true(s128_to_double(s128_of(INT64_MIN)) == -0x1p63);
    /* 2^100 + 2^47: halfway, to even; + 1 more: up */
    assert_true(s128_to_double(s128_add(s128_shl(s128_of(1), 100), s128_of(INT64_C(1) << 47))) == 0x1p100);
    assert_true(s128_to_double(s128_add(s128_shl(s128_of(1), 100), s128_of((INT64_C(1) << 47) + 1))) ==
                0x1.0000000000001p100);
    assert_true(s128_to_double(s128_sub(s128_of(0), s128_shl(s128_of(3), 100))) == -0x3p100);
}

/* splitmix64: a fixed, portable random sequence, so failures reproduce. */
static uint64_t rng_state = UINT64_C(0x3c6ef372fe94f82b);
static uint64_t rng64(void)
{
    uint64_t z = (rng_state += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}
/* Uniform integer in [-m, m]. */
static int32_t rng_sym(int64_t m) { return (int32_t)((int64_t)(rng64() % (uint64_t)(2 * m + 1)) - m); }

/* ---------------------------------------------------------------------- */
/* The exact reference                                                     */
/* ---------------------------------------------------------------------- */

/* Blossom of the cubic with control values p[0..3] at (t1, t2, t3), t = k / D:
 * de Casteljau with t1, t2, t3 at the three levels, numerator over D^3. */
static s128 blossom(const s128 p[4], const int64_t k[3], int64_t D)
{
    s128 a[4] = {p[0], p[1], p[2], p[3]};
    for (int lev = 0; lev < 3; lev++)
        for (int i = 0; i < 3 - lev; i++)
            a[i] = s128_add(s128_mul(a[i], D - k[lev]), s128_mul(a[i + 1], k[lev]));
    return a[0];
}

/* The 16 control values of coordinate array `in` (index r*4 + c, c along u,
 * r along v) restricted to [ku, ku+1] / D x [kv, kv+1] / D, D = 2^d: exact
 * numerators over D^6. */
static void ref_restrict(const int32_t in[16], int d, int64_t ku, int64_t kv, s128 out[16])
{
    int64_t D = (int64_t)1 << d;
    s128 rowb[4][4]; /* [r][i]: row r's u-blossom for control index i, over D^3 */
    for (int r = 0; r < 4; r++) {
        s128 p[4];
        for (int c = 0; c < 4; c++)
            p[c] = s128_of(in[r * 4 + c]);
        for (int i = 0; i < 4; i++) {
            int64_t k[3];
            for (int l = 0; l < 3; l++)
                k[l] = l < 3 - i ? ku : ku + 1;
            rowb[r][i] = blossom(p, k, D);
        }
    }
    for (int i = 0; i < 4; i++) {
        s128 p[4] = {rowb[0][i], rowb[1][i], rowb[2][i], rowb[3][i]};
        for (int j = 0; j < 4; j++) {
            int64_t k[3];
            for (int l = 0; l < 3; l++)
                k[l] = l < 3 - j ? kv : kv + 1;
            out[j * 4 + i] = blossom(p, k, D);
        }
    }
}

/* The 1-D analogue (v untouched) for za_split_u alone: over D^3. */
static void ref_restrict_u(const int32_t in[16], int64_t ku, int d, s128 out[16])
{
    int64_t D = (int64_t)1 << d;
    for (int r = 0; r < 4; r++) {
        s128 p[4];
        for (int c = 0; c < 4; c++)
            p[c] = s128_of(in[r * 4 + c]);
        for (int i = 0; i < 4; i++) {
            int64_t k[3];
            for (int l = 0; l < 3; l++)
                k[l] = l < 3 - i ? ku : ku + 1;
            out[r * 4 + i] = blossom(p, k, D);
        }
    }
}

static void transpose16(const int32_t in[16], int32_t out[16])
{
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            out[c * 4 + r] = in[r * 4 + c];
}

/* ---------------------------------------------------------------------- */
/* a. exact with guard bits                                                */
/* ---------------------------------------------------------------------- */

static void test_split_exact_with_guard_bits(void **state)
{
    (void)state;
    for (int d = 1; d <= 4; d++) {
        int64_t mag = ((int64_t)1 << (29 - 6 * d)) - 1; /* (30 - 6d) signed bits */
        for (int n = 0; n < 200; n++) {
            za_hpatch p0, p, q[4];
            int64_t ku = 0, kv = 0;
            for (int k = 0; k < 3; k++)
                for (int i = 0; i < 16; i++) {
                    int64_t m = n < 4 ? ((n + i + k) & 1 ? mag : -mag) : rng_sym(mag);
                    p0.c[k][i] = (int32_t)(m * ((int64_t)1 << (6 * d)));
                }
            p = p0;
            for (int lev = 0; lev < d; lev++) {
                int quad = (int)(rng64() & 3);
                za_split4(&p, q);
                p = q[quad];
                ku = 2 * ku + (quad & 1);
                kv = 2 * kv + (quad >> 1);
            }
            for (int k = 0; k < 3; k++) {
                s128 ref[16];
                ref_restrict(p0.c[k], d, ku, kv, ref);
                for (int i = 0; i < 16; i++) {
                    s128 got = s128_shl(s128_of(p.c[k][i]), 6 * d);
                    if (s128_cmp(got, ref[i]) != 0)
                        fail_msg("d=%d case %d path (%lld,%lld) coord %d point %d: got %ld, exact %.6f",
                                 d, n, (long long)ku, (long long)kv, k, i, (long)p.c[k][i],
                                 s128_to_double(ref[i]) / ldexp(1, 6 * d));
                }
            }
        }
    }
}

/* za_split_u / za_split_v alone: exact for multiples of 8, else within
 * [exact - 3/2, exact] (three nested floor midpoints). */
static void test_split_u_v_single(void **state)
{
    double maxe = 0;
    (void)state;
    for (int n = 0; n < 2000; n++) {
        int32_t in[16], t[16], lo[16], hi[16], tl[16], th[16];
        int exact8 = n & 1;
        for (int i = 0; i < 16; i++)
            in[i] = exact8 ? rng_sym(((int64_t)1 << 26) - 1) * 8 : rng_sym((int64_t)1 << 29);
        za_split_u(in, lo, hi);
        /* split_v of the transpose is split_u of the rows, transposed */
        transpose16(in, t);
        za_split_v(t, tl, th);
        for (int half = 0; half < 2; half++) {
            s128 ref[16];
            const int32_t *got = half ? hi : lo;
            const int32_t *gotv = half ? th : tl;
            ref_restrict_u(in, half, 1, ref);
            for (int i = 0; i < 16; i++) {
                int r = i / 4, c = i % 4;
                s128 e = s128_sub(ref[i], s128_of((int64_t)got[i] * 8)); /* eighths of an LSB */
                if (exact8)
                    assert_true(s128_sign(e) == 0);
                else
                    assert_true(s128_sign(e) >= 0 && s128_cmp(e, s128_of(12)) <= 0);
                if (s128_to_double(e) / 8 > maxe)
                    maxe = s128_to_double(e) / 8;
                assert_int_equal(gotv[c * 4 + r], got[i]);
            }
        }
    }
    assert_true(maxe > 0);
    print_message("za_split_u / za_split_v: max error %.3f LSB (bound 1.5)\n", maxe);
}

/* ---------------------------------------------------------------------- */
/* b. the rounding bound, down to ZA_SUBDIV_MAX_DEPTH                      */
/* ---------------------------------------------------------------------- */

static void test_split_rounding_bound(void **state)
{
    double maxe[ZA_SUBDIV_MAX_DEPTH + 1] = {0};
    long nonzero = 0;
    (void)state;
    for (int n = 0; n < 600; n++) {
        za_hpatch p0, p, q[4];
        int64_t ku = 0, kv = 0;
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 16; i++) {
                int32_t v;
                if (n < 8) /* extremes: all +-2^29, alternating or constant */
                    v = ((n & 4) ? ((i + k + n) & 1) : (n & 1)) ? ZA_H_LIMIT : -ZA_H_LIMIT;
                else
                    v = rng_sym(ZA_H_LIMIT);
                p0.c[k][i] = v;
            }
        p = p0;
        for (int d = 1; d <= ZA_SUBDIV_MAX_DEPTH; d++) {
            int quad = (int)(rng64() & 3);
            s128 den = s128_shl(s128_of(1), 6 * d);
            za_split4(&p, q);
            p = q[quad];
            ku = 2 * ku + (quad & 1);
            kv = 2 * kv + (quad >> 1);
            for (int k = 0; k < 3; k++) {
                s128 ref[16];
                ref_restrict(p0.c[k], d, ku, kv, ref);
                for (int i = 0; i < 16; i++) {
                    s128 e = s128_sub(ref[i], s128_shl(s128_of(p.c[k][i]), 6 * d)); /* exact - got, over den */
                    double ed = s128_to_double(e) / s128_to_double(den);
                    if (s128_sign(e) < 0 || s128_cmp(e, s128_shl(s128_of(3 * d), 6 * d)) > 0)
                        fail_msg("d=%d case %d coord %d point %d: got %ld, exact - got = %.6f LSB, "
                                 "bound [0, %d]",
                                 d, n, k, i, (long)p.c[k][i], ed, 3 * d);
                    nonzero += s128_sign(e) != 0;
                    if (ed > maxe[d])
                        maxe[d] = ed;
                }
            }
        }
    }
    for (int d = 1; d <= ZA_SUBDIV_MAX_DEPTH; d++)
        print_message("split depth %2d: max (exact - got) %.4f LSB (bound %d)\n", d, maxe[d], 3 * d);
    assert_true(nonzero > 0); /* otherwise the test would be vacuous */
}

/* ---------------------------------------------------------------------- */
/* c. shared boundaries and symmetry                                       */
/* ---------------------------------------------------------------------- */

#define GRID_LEVELS 5
#define GRID_N (1 << GRID_LEVELS)
static za_hpatch grid_a[GRID_N][GRID_N], grid_b[GRID_N][GRID_N]; /* [iv][iu] */

/* Split to `levels` everywhere; leaf (iu, iv) covers [iu, iu+1] x [iv, iv+1] / 2^levels.
 * Siblings are checked on the way down. */
static void split_grid(const za_hpatch *p, int lev, int levels, int iu, int iv,
                       za_hpatch g[GRID_N][GRID_N])
{
    za_hpatch q[4];
    if (lev == levels) {
        g[iv][iu] = *p;
        return;
    }
    za_split4(p, q);
    for (int k = 0; k < 3; k++) {
        /* the quadrants keep the parent's corners */
        assert_int_equal(q[0].c[k][0], p->c[k][0]);
        assert_int_equal(q[1].c[k][3], p->c[k][3]);
        assert_int_equal(q[2].c[k][12], p->c[k][12]);
        assert_int_equal(q[3].c[k][15], p->c[k][15]);
        for (int t = 0; t < 4; t++) {
            assert_int_equal(q[0].c[k][t * 4 + 3], q[1].c[k][t * 4 + 0]); /* column 3 | column 0 */
            assert_int_equal(q[2].c[k][t * 4 + 3], q[3].c[k][t * 4 + 0]);
            assert_int_equal(q[0].c[k][12 + t], q[2].c[k][t]); /* row 3 | row 0 */
            assert_int_equal(q[1].c[k][12 + t], q[3].c[k][t]);
        }
    }
    for (int i = 0; i < 4; i++)
        split_grid(&q[i], lev + 1, levels, 2 * iu + (i & 1), 2 * iv + (i >> 1), g);
}

/* Every pair of neighbouring leaves shares its common edge bit for bit. */
static void check_grid(za_hpatch g[GRID_N][GRID_N], int n)
{
    for (int iv = 0; iv < n; iv++)
        for (int iu = 0; iu < n; iu++)
            for (int k = 0; k < 3; k++)
                for (int t = 0; t < 4; t++) {
                    if (iu + 1 < n)
                        assert_int_equal(g[iv][iu].c[k][t * 4 + 3], g[iv][iu + 1].c[k][t * 4]);
                    if (iv + 1 < n)
                        assert_int_equal(g[iv][iu].c[k][12 + t], g[iv + 1][iu].c[k][t]);
                }
}

static void random_patch(za_hpatch *p)
{
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < 16; i++)
            p->c[k][i] = rng_sym(ZA_H_LIMIT);
}

/* The 3n+1 boundary control points of a split patch's edge u = 1 (column 3),
 * from v = 0 to v = 1. */
static void edge_u1(za_hpatch g[GRID_N][GRID_N], int n, int k, int32_t *out)
{
    for (int iv = 0; iv < n; iv++)
        for (int t = 0; t < 3; t++)
            out[3 * iv + t] = g[iv][n - 1].c[k][t * 4 + 3];
    out[3 * n] = g[n - 1][n - 1].c[k][15];
}
/* ... and of edge v = 0 (row 0), from u = 0 to u = 1. */
static void edge_v0(za_hpatch g[GRID_N][GRID_N], int n, int k, int32_t *out)
{
    for (int iu = 0; iu < n; iu++)
        for (int t = 0; t < 3; t++)
            out[3 * iu + t] = g[0][iu].c[k][t];
    out[3 * n] = g[0][n - 1].c[k][3];
}
/* ... and of edge u = 0 (column 0), from v = 0 to v = 1. */
static void edge_u0(za_hpatch g[GRID_N][GRID_N], int n, int k, int32_t *out)
{
    for (int iv = 0; iv < n; iv++)
        for (int t = 0; t < 3; t++)
            out[3 * iv + t] = g[iv][0].c[k][t * 4];
    out[3 * n] = g[n - 1][0].c[k][12];
}

/* The edge curve split on its own (row 0 of a 4x4 array), `levels` times. */
static void split_curve_alone(const int32_t e[4], int levels, int32_t *out)
{
    int32_t seg[GRID_N][4], nseg[GRID_N][4];
    int n = 1;
    memcpy(seg[0], e, sizeof seg[0]);
    for (int l = 0; l < levels; l++) {
        for (int s = 0; s < n; s++) {
            int32_t in[16] = {0}, lo[16], hi[16];
            memcpy(in, seg[s], sizeof seg[s]);
            za_split_u(in, lo, hi);
            memcpy(nseg[2 * s], lo, sizeof nseg[0]);
            memcpy(nseg[2 * s + 1], hi, sizeof nseg[0]);
        }
        n *= 2;
        memcpy(seg, nseg, sizeof seg[0] * (size_t)n);
    }
    for (int s = 0; s < n; s++)
        for (int t = 0; t < 3; t++)
            out[3 * s + t] = seg[s][t];
    out[3 * n] = seg[n - 1][3];
}

static void test_shared_boundaries(void **state)
{
    (void)state;
    for (int n = 0; n < 30; n++) {
        int levels = 1 + n % GRID_LEVELS, cells = 1 << levels;
        za_hpatch a, b;
        random_patch(&a);
        random_patch(&b);
        /* b's column 0, from v = 0 to 1, is a's column 3 reversed (opposite direction) */
        for (int k = 0; k < 3; k++)
            for (int t = 0; t < 4; t++)
                b.c[k][t * 4] = a.c[k][(3 - t) * 4 + 3];
        split_grid(&a, 0, levels, 0, 0, grid_a);
        split_grid(&b, 0, levels, 0, 0, grid_b);
        check_grid(grid_a, cells);
        check_grid(grid_b, cells);
        for (int k = 0; k < 3; k++) {
            int32_t ea[3 * GRID_N + 1], eb[3 * GRID_N + 1], ec[3 * GRID_N + 1];
            int32_t curve[4] = {a.c[k][3], a.c[k][7], a.c[k][11], a.c[k][15]};
            edge_u1(grid_a, cells, k, ea);
            edge_u0(grid_b, cells, k, eb);
            split_curve_alone(curve, levels, ec);
            for (int t = 0; t <= 3 * cells; t++) {
                assert_int_equal(ea[t], eb[3 * cells - t]);
                assert_int_equal(ea[t], ec[t]);
            }
        }
        /* the same edge as b's row 0 (b transposed: the edge runs along u) */
        {
            za_hpatch bt;
            for (int k = 0; k < 3; k++)
                transpose16(b.c[k], bt.c[k]);
            split_grid(&bt, 0, levels, 0, 0, grid_b);
            check_grid(grid_b, cells);
            for (int k = 0; k < 3; k++) {
                int32_t ea[3 * GRID_N + 1], eb[3 * GRID_N + 1];
                edge_u1(grid_a, cells, k, ea);
                edge_v0(grid_b, cells, k, eb);
                for (int t = 0; t <= 3 * cells; t++)
                    assert_int_equal(ea[t], eb[3 * cells - t]);
            }
        }
    }
}

static void reverse_u(const int32_t in[16], int32_t out[16])
{
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            out[r * 4 + c] = in[r * 4 + 3 - c];
}
static void reverse_v(const int32_t in[16], int32_t out[16])
{
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            out[r * 4 + c] = in[(3 - r) * 4 + c];
}

static void assert_equal16(const int32_t a[16], const int32_t b[16])
{
    for (int i = 0; i < 16; i++)
        assert_int_equal(a[i], b[i]);
}

static void test_split_symmetry(void **state)
{
    (void)state;
    for (int n = 0; n < 5000; n++) {
        int32_t in[16], rin[16], lo[16], hi[16], rlo[16], rhi[16], t[16];
        za_hpatch p, pu, pv, q[4], qu[4], qv[4];
        for (int i = 0; i < 16; i++)
            in[i] = rng_sym(ZA_H_LIMIT);
        reverse_u(in, rin);
        za_split_u(in, lo, hi);
        za_split_u(rin, rlo, rhi);
        reverse_u(hi, t);
        assert_equal16(rlo, t);
        reverse_u(lo, t);
        assert_equal16(rhi, t);

        reverse_v(in, rin);
        za_split_v(in, lo, hi);
        za_split_v(rin, rlo, rhi);
        reverse_v(hi, t);
        assert_equal16(rlo, t);
        reverse_v(lo, t);
        assert_equal16(rhi, t);

        random_patch(&p);
        for (int k = 0; k < 3; k++) {
            reverse_u(p.c[k], pu.c[k]);
            reverse_v(p.c[k], pv.c[k]);
        }
        za_split4(&p, q);
        za_split4(&pu, qu);
        za_split4(&pv, qv);
        for (int i = 0; i < 4; i++)
            for (int k = 0; k < 3; k++) {
                reverse_u(q[i ^ 1].c[k], t);
                assert_equal16(qu[i].c[k], t);
                reverse_v(q[i ^ 2].c[k], t);
                assert_equal16(qv[i].c[k], t);
            }
    }
}

/* za_hull_box and za_hull_box4 against the least and greatest found
 * point by point: four unrelated patches (not a split's quadrants, so a
 * mixed-up quadrant or coordinate shows), some points at the int32 ends
 * (where ~x must still reverse the order). */
static void test_hull_boxes(void **state)
{
    (void)state;
    for (int n = 0; n < 5000; n++) {
        za_hpatch q[4];
        int32_t lo4[4][3], hi4[4][3], lo[3], hi[3];
        for (int i = 0; i < 4; i++) {
            random_patch(&q[i]);
            if (n % 4 == 0)
                q[i].c[rng64() % 3][rng64() % 16] = rng64() & 1 ? INT32_MIN : INT32_MAX;
        }
        za_hull_box4(q, lo4, hi4);
        for (int i = 0; i < 4; i++) {
            za_hull_box(&q[i], lo, hi);
            for (int k = 0; k < 3; k++) {
                int32_t l = q[i].c[k][0], h = q[i].c[k][0];
                for (int j = 1; j < 16; j++) {
                    l = q[i].c[k][j] < l ? q[i].c[k][j] : l;
                    h = q[i].c[k][j] > h ? q[i].c[k][j] : h;
                }
                assert_int_equal(lo[k], l);
                assert_int_equal(hi[k], h);
                assert_int_equal(lo4[i][k], l);
                assert_int_equal(hi4[i][k], h);
            }
        }
    }
}

/* ---------------------------------------------------------------------- */
/* d, e. renders                                                           */
/* ---------------------------------------------------------------------- */

static za_scene scene;
static za_q1_15 img_a[ZA_MAX_H][ZA_MAX_W];

typedef struct {
    uint64_t hash;
    int lines;
} sink_ctx;

static uint64_t fnv1a(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) {
        h ^= b[i];
        h *= UINT64_C(0x100000001b3);
    }
    return h;
}

static int sink(void *vctx, const za_scanline *l)
{
    sink_ctx *c = vctx;
    size_t w = (size_t)l->width;
    c->hash = fnv1a(c->hash, l->r, w * sizeof *l->r);
    c->hash = fnv1a(c->hash, l->g, w * sizeof *l->g);
    c->hash = fnv1a(c->hash, l->b, w * sizeof *l->b);
    c->hash = fnv1a(c->hash, l->a, w * sizeof *l->a);
    c->hash = fnv1a(c->hash, l->z, w * sizeof *l->z);
    for (int i = 0; i < l->n_vis; i++)
        c->hash = fnv1a(c->hash, l->vis[i], w * sizeof *l->vis[i]);
    memcpy(img_a[l->y], l->a, w * sizeof *l->a);
    c->lines++;
    return 0;
}

static za_q16 q16(double x) { return (za_q16)lround(x * 65536.0); }
static za_vec3 v3(double x, double y, double z)
{
    za_vec3 v = {q16(x), q16(y), q16(z)};
    return v;
}

/* The side of the large full-view renders (see the top comment). */
static int frame_side(void)
{
    const char *e = getenv("ZA_TEST_FRAME");
    int n = e ? atoi(e) : 0;
    return n >= 16 && n <= 512 ? n : 512;
}

static void scene_init(int w, int h, za_vec3 eye, za_vec3 look, za_vec3 up, double fov)
{
    memset(&scene, 0, sizeof scene);
    scene.width = w;
    scene.height = h;
    scene.has_camera = 1;
    scene.eye = eye;
    scene.look = look;
    scene.up = up;
    scene.fov_deg = q16(fov);
    scene.ambient = v3(1, 1, 1);
}

/* A Bezier patch over [x0, x1] x [y0, y1] (a uniform grid of control
 * points), z = 0 on the boundary and `bump` at the four inner points. */
static void add_rect(double x0, double y0, double x1, double y1, double bump)
{
    za_patch *p = &scene.patches[scene.n_patches++];
    p->basis = ZA_BASIS_BEZIER;
    p->kd = v3(0.8, 0.6, 0.4);
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            int inner = r > 0 && r < 3 && c > 0 && c < 3;
            p->cp[r * 4 + c] = v3(x0 + (x1 - x0) * c / 3, y0 + (y1 - y0) * r / 3, inner ? bump : 0);
        }
}
static void add_patch(double s, double bump) { add_rect(-s, -s, s, s, bump); }

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void norm3(double a[3])
{
    double l = sqrt(dot3(a, a));
    for (int i = 0; i < 3; i++)
        a[i] /= l;
}

/* Precondition, in double: every pixel corner's ray meets the plane z = 0
 * inside [x0 + margin, x1 - margin] x [y0 + margin, y1 - margin].  The
 * patch is a height field z >= 0 over [x0, x1] x [y0, y1], 0 on its
 * boundary, so each such ray meets it: its image covers the view. */
static void assert_plane_covers_rect(double x0, double y0, double x1, double y1, double margin)
{
    double e[3] = {scene.eye.x / 65536.0, scene.eye.y / 65536.0, scene.eye.z / 65536.0};
    double f[3] = {scene.look.x / 65536.0 - e[0], scene.look.y / 65536.0 - e[1], scene.look.z / 65536.0 - e[2]};
    double up[3] = {scene.up.x / 65536.0, scene.up.y / 65536.0, scene.up.z / 65536.0};
    double r[3], u[3];
    double focal = scene.height / 2.0 / tan(scene.fov_deg / 65536.0 / 2 * 3.14159265358979323846 / 180);
    norm3(f);
    r[0] = f[1] * up[2] - f[2] * up[1];
    r[1] = f[2] * up[0] - f[0] * up[2];
    r[2] = f[0] * up[1] - f[1] * up[0];
    norm3(r);
    u[0] = r[1] * f[2] - r[2] * f[1];
    u[1] = r[2] * f[0] - r[0] * f[2];
    u[2] = r[0] * f[1] - r[1] * f[0];
    for (int y = 0; y <= scene.height; y++)
        for (int x = 0; x <= scene.width; x++) {
            double a = (x - scene.width / 2.0) / focal, b = -(y - scene.height / 2.0) / focal, d[3], t;
            for (int i = 0; i < 3; i++)
                d[i] = f[i] + a * r[i] + b * u[i];
            assert_true(d[2] < 0);
            t = -e[2] / d[2];
            assert_true(e[0] + t * d[0] >= x0 + margin && e[0] + t * d[0] <= x1 - margin);
            assert_true(e[1] + t * d[1] >= y0 + margin && e[1] + t * d[1] <= y1 - margin);
        }
}
static void assert_plane_covers_view(double s, double margin) { assert_plane_covers_rect(-s, -s, s, s, margin); }

/* Leaf-level check, without the eye pass: the coverage of every leaf of
 * za_screen_walk (their outlines), summed per pixel. */
static int32_t leaf_sum[ZA_MAX_H][ZA_MAX_W];
static long leaf_rejected;

static void sum_leaf(void *ctx, const za_leaf *l)
{
    za_cover cv;
    (void)ctx;
    if (!za_cover_polygon(l->px, l->py, l->n, &cv)) {
        leaf_rejected++; /* zero area, or more than ZA_COVER_CELLS wide */
        return;
    }
    for (int r = 0; r < cv.ny; r++)
        for (int c = 0; c < cv.nx; c++) {
            int32_t x = cv.x0 + c, y = cv.y0 + r;
            if (x >= 0 && x < scene.width && y >= 0 && y < scene.height)
                leaf_sum[y][x] += cv.c[r][c];
        }
}

/* Pixels where the leaves with cap `depth` do not sum to exactly 1.0. */
static long leaf_sum_errors(int depth, const char *what)
{
    za_view v;
    long bad = 0;
    uint32_t dropped = 0;
    assert_int_equal(za_view_camera(&v, &scene), ZA_OK);
    memset(leaf_sum, 0, sizeof leaf_sum);
    leaf_rejected = 0;
    for (int p = 0; p < scene.n_patches; p++) {
        za_hpatch hp;
        za_view_patch(&v, &scene.patches[p], &hp);
        za_screen_walk(&v, &hp, depth, sum_leaf, NULL, &dropped);
    }
    for (int y = 0; y < scene.height; y++)
        for (int x = 0; x < scene.width; x++)
            if (leaf_sum[y][x] != ZA_Q1_15_ONE && bad++ < 5)
                print_message("  %s: leaves sum to %ld at (%d,%d)\n", what, (long)leaf_sum[y][x], x, y);
    if (bad || leaf_rejected)
        print_message("  %s: %ld pixels where the leaves do not sum to 1, %ld leaves rejected\n", what,
                      bad, leaf_rejected);
    return bad;
}

/* Render and resolve one patch (scene), then check:
 *  - the leaves (za_screen_walk with the render's cap, za_cover_polygon)
 *    sum to exactly 1.0 in every pixel: no crack, no overlap (always);
 *  - nothing dropped unless the patch reaches behind the eye (allow_drop:
 *    leaves crossing the near plane, all of them off-screen);
 *  - resolved alpha and front coverage are exactly 1.0 in every pixel
 *    (asserted when `strict`; returned as the count of bad pixels). */
static long render_full_cover(const char *what, int allow_drop, int strict)
{
    za_options opt;
    za_stats st;
    sink_ctx c = {UINT64_C(0xcbf29ce484222325), 0};
    long bad_a = 0, bad_f = 0;
    int32_t min_f = 1 << 30, max_f = -1;
    za_options_default(&opt);
    assert_int_equal(za_render(&scene, &opt, NULL, NULL, &st), ZA_OK);
    assert_int_equal(za_resolve(sink, &c), ZA_OK);
    assert_int_equal(c.lines, scene.height);
    for (int y = 0; y < scene.height; y++)
        for (int x = 0; x < scene.width; x++) {
            int32_t f = za_eye_front_coverage(x, y);
            if (img_a[y][x] != ZA_Q1_15_ONE && bad_a++ < 5)
                print_message("  %s: A(%d,%d) = %d\n", what, x, y, img_a[y][x]);
            if (f != ZA_Q1_15_ONE && bad_f++ < 5)
                print_message("  %s: front coverage(%d,%d) = %ld\n", what, x, y, (long)f);
            min_f = za_min32(min_f, f);
            max_f = za_max32(max_f, f);
        }
    print_message("%s %dx%d: depth %d, %lu leaves, %lu dropped; front coverage in [%ld, %ld]; "
                  "%ld pixels A != 1, %ld front != 1\n",
                  what, scene.width, scene.height, st.max_depth, (unsigned long)st.leaves_eye,
                  (unsigned long)st.dropped, (long)min_f, (long)max_f, bad_a, bad_f);
    assert_int_equal(leaf_sum_errors(st.max_depth, what), 0);
    if (!allow_drop)
        assert_int_equal(st.dropped, 0);
    if (strict) {
        assert_int_equal(bad_a, 0);
        assert_int_equal(bad_f, 0);
    }
    return bad_a + bad_f;
}

static void test_render_flat_from_above(void **state)
{
    const int sizes[][2] = {{64, 48}, {frame_side(), frame_side()}, {37, 5}};
    (void)state;
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        scene_init(sizes[i][0], sizes[i][1], v3(0, 0, 10), v3(0, 0, 0), v3(0, 1, 0), 60);
        add_patch(48, 0);
        assert_plane_covers_view(48, 1);
        render_full_cover("flat, from above", 0, 1);
    }
}

static void test_render_flat_perspective(void **state)
{
    (void)state;
    /* the patch entirely in front of the eye */
    scene_init(64, 48, v3(-12, -20, 30), v3(3, 4, 0), v3(0, 0, 1), 60);
    add_rect(-30, -30, 105, 105, 0);
    assert_plane_covers_rect(-30, -30, 105, 105, 1);
    render_full_cover("flat, tilted", 0, 1);
    scene_init(frame_side(), frame_side(), v3(-12, -20, 30), v3(3, 4, 0), v3(0, 0, 1), 50);
    add_rect(-24, -24, 66, 66, 0);
    assert_plane_covers_rect(-24, -24, 66, 66, 1);
    render_full_cover("flat, tilted", 0, 1);
    /* the patch reaching behind the eye: leaves crossing the near plane are dropped */
    scene_init(64, 48, v3(-12, -20, 30), v3(3, 4, 0), v3(0, 0, 1), 60);
    add_patch(192, 0);
    assert_plane_covers_view(192, 1);
    render_full_cover("flat, tilted, behind the eye too", 1, 1);
    scene_init(frame_side(), frame_side(), v3(-12, -20, 30), v3(3, 4, 0), v3(0, 0, 1), 50);
    add_patch(192, 0);
    assert_plane_covers_view(192, 1);
    render_full_cover("flat, tilted, behind the eye too", 1, 1);
}

static void test_render_curved(void **state)
{
    (void)state;
    scene_init(64, 48, v3(0, 0, 20), v3(0, 0, 0), v3(0, 1, 0), 60);
    add_patch(48, 6);
    assert_plane_covers_view(48, 1);
    render_full_cover("bump, from above", 0, 1);
    scene_init(frame_side(), frame_side(), v3(0, 0, 20), v3(0, 0, 0), v3(0, 1, 0), 60);
    add_patch(48, 6);
    assert_plane_covers_view(48, 1);
    render_full_cover("bump, from above", 0, 1);
    scene_init(frame_side(), frame_side(), v3(-12, -20, 30), v3(3, 4, 0), v3(0, 0, 1), 50);
    add_patch(192, 30);
    assert_plane_covers_view(192, 1);
    render_full_cover("big bump, tilted, behind the eye too", 1, 1);
}

/* Surfaces seen at a grazing angle (pieces far thinner on screen in one
 * direction than in the other).  The leaves tile every pixel exactly; the
 * eye pass must also keep them in one layer.  It did not with the
 * same-surface tolerance of eye_pass.c as of commit 1cb3e3f (depth extent
 * over the larger side of the piece's box, so the depth slope across a thin
 * piece was underestimated by its aspect ratio): front coverage fell to
 * 0.21 and alpha to 0.37 on a flat plane towards the horizon. */
static void test_render_grazing(void **state)
{
    long bad = 0;
    (void)state;
    scene_init(64, 48, v3(-12, -20, 30), v3(3, 4, 0), v3(0, 0, 1), 60);
    add_rect(-30, -30, 105, 105, 8);
    assert_plane_covers_rect(-30, -30, 105, 105, 1);
    bad += render_full_cover("bump, tilted", 0, 0);
    scene_init(frame_side(), frame_side(), v3(-12, -20, 30), v3(3, 4, 0), v3(0, 0, 1), 50);
    add_rect(-24, -24, 66, 66, 8);
    assert_plane_covers_rect(-24, -24, 66, 66, 1);
    bad += render_full_cover("bump, tilted", 0, 0);
    scene_init(64, 48, v3(-12, -20, 30), v3(3, 4, 0), v3(0, 0, 1), 60);
    add_rect(-45, -45, 120, 120, 8);
    assert_plane_covers_rect(-45, -45, 120, 120, 1);
    bad += render_full_cover("bump, tilted, behind the eye too", 1, 0);
    /* a flat plane towards the horizon, telephoto */
    scene_init(64, 48, v3(0, 0, 5), v3(0, 100, 0), v3(0, 0, 1), 4);
    add_rect(-21, 54, 21, 339, 0);
    assert_plane_covers_rect(-21, 54, 21, 339, 1);
    bad += render_full_cover("flat, grazing", 0, 0);
    scene_init(64, 48, v3(0, 0, 5), v3(0, 60, 0), v3(0, 0, 1), 8);
    add_rect(-39, 27, 39, 381, 0);
    assert_plane_covers_rect(-39, 27, 39, 381, 1);
    bad += render_full_cover("flat, grazing", 0, 0);
    if (bad)
        fail_msg("%ld pixel values (alpha, front coverage) short of 1.0 at a grazing angle: one surface "
                 "split into two layers by the eye pass's same-surface test (eye_pass.c, piece_depth)",
                 bad);
}

/* Four patches tiling one tilted plane, each with its own bump: their
 * shared edges are bit for bit alike, but the pieces on either side differ
 * (near against far, flat against curved).  The leaves' outlines must still
 * sum to exactly 1.0 in every pixel, across the patch edges too.  At
 * 128x128 this caught a curve test that was not the same both ways along
 * the curve (a floor shift of differences from either end). */
static void test_render_shared_edges(void **state)
{
    static const double cut[3] = {-30, 37.5, 105};
    const int sizes[][2] = {{64, 48}, {128, 128}, {frame_side(), frame_side()}};
    (void)state;
    for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        scene_init(sizes[k][0], sizes[k][1], v3(-12, -20, 30), v3(3, 4, 0), v3(0, 0, 1), 60);
        for (int j = 0; j < 2; j++)
            for (int i = 0; i < 2; i++)
                add_rect(cut[i], cut[j], cut[i + 1], cut[j + 1], 4 * (i + 2 * j));
        assert_plane_covers_rect(-30, -30, 105, 105, 1);
        render_full_cover("four patches, shared edges", 0, 0);
    }
}

/* A lit bump smaller than the view: silhouettes, shading, shadows. */
static void lit_scene(void)
{
    za_light *l;
    scene_init(96, 64, v3(-6, -14, 12), v3(0, 0, 1), v3(0, 0, 1), 45);
    scene.ambient = v3(0.2, 0.2, 0.25);
    add_patch(6, 5);
    scene.n_lights = 1;
    l = &scene.lights[0];
    strcpy(l->name, "key");
    l->kind = ZA_LIGHT_POINT;
    l->pos = v3(8, -4, 15);
    l->color = v3(1, 0.9, 0.8);
    l->intensity = q16(1);
}

static uint64_t render_hash(void)
{
    za_options opt;
    sink_ctx c = {UINT64_C(0xcbf29ce484222325), 0};
    za_options_default(&opt);
    assert_int_equal(za_render(&scene, &opt, NULL, NULL, NULL), ZA_OK);
    assert_int_equal(za_resolve(sink, &c), ZA_OK);
    assert_int_equal(c.lines, scene.height);
    return c.hash;
}

static void test_render_deterministic(void **state)
{
    uint64_t h1, h2, h3, h4, h5;
    (void)state;
    lit_scene();
    h1 = render_hash();
    h2 = render_hash();
    assert_true(h1 == h2);
    /* an unrelated render in between leaves nothing behind */
    scene_init(64, 48, v3(0, 0, 10), v3(0, 0, 0), v3(0, 1, 0), 60);
    add_patch(48, 0);
    h3 = render_hash();
    assert_true(h3 != h1);
    lit_scene();
    h4 = render_hash();
    assert_true(h4 == h1);
    /* one control point moved by 1/65536 */
    scene.patches[0].cp[5].z += 1;
    h5 = render_hash();
    print_message("render hashes: %016llx %016llx, moved point %016llx\n", (unsigned long long)h1,
                  (unsigned long long)h2, (unsigned long long)h5);
    assert_true(h5 != h1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_s128),
        cmocka_unit_test(test_split_exact_with_guard_bits),
        cmocka_unit_test(test_split_u_v_single),
        cmocka_unit_test(test_split_rounding_bound),
        cmocka_unit_test(test_shared_boundaries),
        cmocka_unit_test(test_split_symmetry),
        cmocka_unit_test(test_hull_boxes),
        cmocka_unit_test(test_render_flat_from_above),
        cmocka_unit_test(test_render_flat_perspective),
        cmocka_unit_test(test_render_curved),
        cmocka_unit_test(test_render_grazing),
        cmocka_unit_test(test_render_shared_edges),
        cmocka_unit_test(test_render_deterministic),
    };
    return cmocka_run_group_tests_name("subdivide", tests, NULL, NULL);
}
