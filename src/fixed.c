/* fixed.c - zalpha's fixed-point functions that are too large to inline:
 * the exact integer square root, sine and cosine by CORDIC, and the
 * normalisation of a 3-vector (correctly rounded, and fast).  Pure integer
 * C99 (no float, no __int128, no libc beyond <stdint.h>, negative values
 * shifted only by za_asr): the same bits on every architecture.
 */
#include "za_fixed.h"
#include "rsqrt_table.h"

/* ---------------------------------------------------------------------- */
/* Integer square root                                                     */
/* ---------------------------------------------------------------------- */

/* One Newton step for y = 1/sqrt(x): y (3 - x y^2) / 2, with y Q2.30 in
 * (1, 2] and x Q0.32 in [1/4, 1).  While y is within 40 % of the root,
 * x y^2 (Q.62) stays below 1.96 * 2^62, 3 - x y^2 above 0, and y (3 - x y^2)
 * (Q.60) at most 2^62: nothing overflows.  The step lands at or below the root
 * (relative error -1.5 e^2 - 0.5 e^3) and every shift truncates, so y
 * approaches the root from below. */
static uint64_t rsqrt_step(uint64_t y, uint64_t x)
{
    uint64_t t = x * ((y * y) >> 30);                      /* x y^2, Q.62 */
    return y * ((3 * ((uint64_t)1 << 62) - t) >> 32) >> 31; /* Q2.30 */
}

/* 1/sqrt(x) for x Q0.32 in [1/4, 1), Q2.30: a seed from x's top six bits
 * (relative error <= 1.6 %, src/rsqrt_table.h), then three Newton steps:
 * 3.8e-4, 2.2e-7, then the truncations' few units of 2^-31, from below;
 * rsqrt2_q2_30 stops after two (2.2e-7 below). */
static ZA_ALWAYS_INLINE uint64_t rsqrt2_q2_30(uint64_t x)
{
    uint64_t y = za_rsqrt_seed_q2_30[(x >> 26) - 16];
    return rsqrt_step(rsqrt_step(y, x), x);
}
static ZA_ALWAYS_INLINE uint64_t rsqrt_q2_30(uint64_t x) { return rsqrt_step(rsqrt2_q2_30(x), x); }

/* x scaled by 4^t into [2^62, 2^64) has the root sqrt(x) * 2^t ~ x32 *
 * rsqrt(x32) / 2^30 with x32 its top 32 bits; scaled back, that is within
 * a few units of the root (5 below to 2 above, over 2e7 random values),
 * and the last steps make it exact: the largest r
 * with r^2 <= x (r <= 2^32 - 1, so r^2 and (r + 1)^2 fit).  Exact for
 * every uint64_t (tests/test_fixed.c), no division. */
uint64_t za_isqrt64(uint64_t x)
{
    const uint64_t r_max = 0xffffffffu;
    unsigned t;
    uint64_t x32, r;

    if (x < 2)
        return x;
    t = (64 - za_bit_length64(x)) / 2;
    x32 = (x << 2 * t) >> 32; /* [2^30, 2^32) */
    r = (x32 * rsqrt_q2_30(x32)) >> (30 + t);
    r = r < r_max ? r : r_max;
    while (r * r > x)
        r--;
    while (r < r_max && (r + 1) * (r + 1) <= x)
        r++;
    return r;
}

/* ---------------------------------------------------------------------- */
/* Sine and cosine by CORDIC                                               */
/* ---------------------------------------------------------------------- */

/* Formats inside za_sincos_deg:
 *   angle  degrees * 2^55 in int64 (Q9.55); a Q16.16 angle in [0, 90] is
 *          shifted left by 39, exactly.
 *   x, y   the rotating vector, Q3.61 in int64 (|x|, |y| <= 1 throughout).
 */
#define CORDIC_ITERS 40
#define CORDIC_ANGLE_SHIFT 39 /* Q16.16 degrees -> degrees * 2^55 */
#define CORDIC_XY_FRAC 61

/* cordic_atan[i] = round(atan(2^-i) * 180/pi * 2^55), i = 0..39.
 * Generated with bc -l at scale=100:
 *   p = 4*a(1); for (i = 0; i < 40; i++) a(2^-i) * 180/p * 2^55, rounded
 * and checked against mpmath at 300 bits.  The sum is 99.88 degrees, so
 * every angle in [-90, 90] is reachable. */
static const int64_t cordic_atan[CORDIC_ITERS] = {
    INT64_C(1621295865853378560), /*  0 */
    INT64_C(957106836657332712), /*  1 */
    INT64_C(505708966814681980), /*  2 */
    INT64_C(256705767791382619), /*  3 */
    INT64_C(128851025268722926), /*  4 */
    INT64_C(64488325986587965), /*  5 */
    INT64_C(32252031901907669), /*  6 */
    INT64_C(16127000104746723), /*  7 */
    INT64_C(8063623088490819), /*  8 */
    INT64_C(4031826924288099), /*  9 */
    INT64_C(2015915384665887), /* 10 */
    INT64_C(1007957932648689), /* 11 */
    INT64_C(503978996363829), /* 12 */
    INT64_C(251989501936850), /* 13 */
    INT64_C(125994751437792), /* 14 */
    INT64_C(62997375777567), /* 15 */
    INT64_C(31498687896117), /* 16 */
    INT64_C(15749343948975), /* 17 */
    INT64_C(7874671974602), /* 18 */
    INT64_C(3937335987315), /* 19 */
    INT64_C(1968667993660), /* 20 */
    INT64_C(984333996830), /* 21 */
    INT64_C(492166998415), /* 22 */
    INT64_C(246083499208), /* 23 */
    INT64_C(123041749604), /* 24 */
    INT64_C(61520874802), /* 25 */
    INT64_C(30760437401), /* 26 */
    INT64_C(15380218700), /* 27 */
    INT64_C(7690109350), /* 28 */
    INT64_C(3845054675), /* 29 */
    INT64_C(1922527338), /* 30 */
    INT64_C(961263669), /* 31 */
    INT64_C(480631834), /* 32 */
    INT64_C(240315917), /* 33 */
    INT64_C(120157959), /* 34 */
    INT64_C(60078979), /* 35 */
    INT64_C(30039490), /* 36 */
    INT64_C(15019745), /* 37 */
    INT64_C(7509872), /* 38 */
    INT64_C(3754936), /* 39 */
};

/* 1/K * 2^61 rounded, K = prod_{i=0}^{39} sqrt(1 + 2^-2i) = 1.646760258...
 * (same bc script: k = 1; for (i...) k *= sqrt(1 + 2^(-2*i)); 2^61/k).
 * Starting from (1/K, 0) makes the rotated vector come out unit length. */
#define CORDIC_INV_GAIN INT64_C(1400229935014726477)

#define DEG_Q16(d) ((int32_t)(d) * ZA_Q16_ONE)

/* Reduction: deg mod 360 is exact in Q16.16 integers, then
 *   sin(-a) = -sin(a), cos(-a) = cos(a)       -> a in [0, 180]
 *   sin(180 - a) = sin(a), cos(180 - a) = -cos(a) -> a in [0, 90]
 * so CORDIC only ever sees [0, 90] and the results are exactly odd in sin,
 * even in cos, and exact at 0, 90, 180, 270 degrees.
 *
 * Error: the final angle residual is at most atan(2^-39) rad (0.002 LSB of
 * Q2.30), the truncating shifts add < 2^-54 and the table < 2^-50 degrees;
 * with the final rounding the result is within 0.503 LSB of the exact value
 * (correctly rounded except within 0.003 LSB of a tie), for every Q16.16
 * input.  tests/test_fixed.c checks all 5.9 million angles in [0, 90]. */
void za_sincos_deg(za_q16 deg, za_q2_30 *s, za_q2_30 *c)
{
    int32_t a = deg % DEG_Q16(360); /* C99: truncating, |a| < 360 */
    int neg_s = 0;
    int neg_c = 0;
    int64_t z;
    int64_t x = CORDIC_INV_GAIN;
    int64_t y = 0;
    int i;

    if (a < 0)
        a += DEG_Q16(360);      /* [0, 360) */
    if (a > DEG_Q16(180))
        a -= DEG_Q16(360);      /* (-180, 180] */
    if (a < 0) {
        a = -a;
        neg_s = 1;
    }
    if (a > DEG_Q16(90)) {
        a = DEG_Q16(180) - a;
        neg_c = 1;
    }

    /* Rotation mode: drive z to zero, rotating (x, y) by -+atan(2^-i). */
    z = (int64_t)a * ((int64_t)1 << CORDIC_ANGLE_SHIFT);
    for (i = 0; i < CORDIC_ITERS; i++) {
        int64_t dx = za_asr64(y, (unsigned)i);
        int64_t dy = za_asr64(x, (unsigned)i);
        if (z >= 0) {
            x -= dx;
            y += dy;
            z -= cordic_atan[i];
        } else {
            x += dx;
            y -= dy;
            z += cordic_atan[i];
        }
    }

    x = za_round_shift64(x, CORDIC_XY_FRAC - 30);
    y = za_round_shift64(y, CORDIC_XY_FRAC - 30);
    *s = (za_q2_30)(neg_s ? -y : y);
    *c = (za_q2_30)(neg_c ? -x : x);
}

/* ---------------------------------------------------------------------- */
/* Normalisation                                                           */
/* ---------------------------------------------------------------------- */

/* a * b as a 128-bit hi:lo pair, from 32-bit halves (no __int128). */
static void mul64_wide(uint64_t a, uint64_t b, uint64_t *hi, uint64_t *lo)
{
    uint64_t al = a & 0xffffffffu, ah = a >> 32;
    uint64_t bl = b & 0xffffffffu, bh = b >> 32;
    uint64_t ll = al * bl, lh = al * bh, hl = ah * bl, hh = ah * bh;
    uint64_t mid = (ll >> 32) + (lh & 0xffffffffu) + (hl & 0xffffffffu);

    *lo = (mid << 32) | (ll & 0xffffffffu);
    *hi = hh + (lh >> 32) + (hl >> 32) + (mid >> 32);
}

/* Method.  With a_i = |v_i| (up to 2^63, so INT64_MIN is fine):
 * 1. S = a_0^2 + a_1^2 + a_2^2 exactly, in 128 bits (< 3 * 2^126).
 * 2. S' = S / 4^t with t chosen so that 2^62 <= S' < 2^64: a right shift
 *    by 2t (1 <= t <= 32; truncation loses < 2^-62 relatively) for large
 *    vectors, an exact left shift (t <= 0) for small ones.  So |v| =
 *    sqrt(S') * 2^t with sqrt(S') in [2^31, 2^32), whatever the magnitude.
 * 3. L = za_isqrt64(S'), remainder r = S' - L^2 <= 2L.  Since
 *    sqrt(S') = L + r / (L + sqrt(S')), D = L * 2^30 + floor(r * 2^29 / L)
 *    is sqrt(S') * 2^30 to within 1.25 units, in [2^61, 2^62].
 * 4. out_i = round(a_i * 2^30 / |v|) = round(n_i * 2^28 / D) with
 *    n_i = a_i << (32 - t), exact and < 2^64 because a_i <= |v|.  The
 *    quotient is n_i / D (< 8) followed by 28 steps of binary long division,
 *    then rounded on the remainder, ties away from zero.
 * Error: D's relative error is below 2^-60, so each component is within
 * 0.5 + 2^-30 LSB of the exact v_i / |v|: correctly rounded except within
 * 2^-30 LSB of a tie, for every nonzero vector, tiny or huge alike. */
int za_normalize3(const int64_t v[3], za_q2_30 out[3])
{
    uint64_t a[3];
    uint64_t hi = 0, lo = 0;
    uint64_t s, len, rem, d;
    unsigned nbits, shift;
    int t;
    int i;

    for (i = 0; i < 3; i++) {
        uint64_t sh, sl;
        a[i] = v[i] < 0 ? (uint64_t)0 - (uint64_t)v[i] : (uint64_t)v[i];
        mul64_wide(a[i], a[i], &sh, &sl);
        lo += sl;
        hi += sh + (lo < sl); /* carry */
    }
    if (hi == 0 && lo == 0) {
        out[0] = out[1] = out[2] = 0;
        return 0;
    }

    nbits = hi != 0 ? 64 + za_bit_length64(hi) : za_bit_length64(lo);
    if (nbits > 64) {
        unsigned n2;
        t = (int)(nbits - 63) / 2; /* 1..32: S' has 63 or 64 bits */
        n2 = 2u * (unsigned)t;
        s = n2 == 64 ? hi : (lo >> n2) | (hi << (64 - n2));
    } else {
        unsigned u = (64 - nbits) / 2; /* 0..31 */
        t = -(int)u;
        s = lo << (2 * u);
    }

    len = za_isqrt64(s);               /* [2^31, 2^32) */
    rem = s - len * len;               /* <= 2 len < 2^33 */
    d = (len << 30) + (rem << 29) / len;
    shift = (unsigned)(32 - t);        /* 0..63 */

    for (i = 0; i < 3; i++) {
        uint64_t n = a[i] << shift;
        uint64_t q = n / d;
        uint64_t r = n - q * d;        /* r < d <= 2^62: 2r never overflows */
        int k;
        for (k = 0; k < 28; k++) { /* branch-free, as in za_isqrt64 */
            uint64_t take;
            r <<= 1;
            take = (uint64_t)0 - (uint64_t)(r >= d);
            r -= d & take;
            q = (q << 1) | (take & 1);
        }
        if (r >= d - r)
            q++;                       /* ties away from zero */
        out[i] = v[i] < 0 ? -(za_q2_30)q : (za_q2_30)q;
    }
    return 1;
}

/* Method.  With a_i = |v_i|:
 * 1. Scale by a power of two so that the largest a_i lies in [2^30, 2^31]
 *    (a left shift is exact; a right shift rounds to nearest, moving the
 *    direction by at most 0.5 unit of 2^30 per component).
 * 2. S = a_0^2 + a_1^2 + a_2^2 in [2^60, 3 * 2^62], exact in 64 bits; S' =
 *    S / 4^e (e = 0 or 1) in [2^60, 2^62), so x = S' / 2^62 in [1/4, 1).
 * 3. y ~ 1/sqrt(x): rsqrt_q2_30.
 * 4. out_i = a_i / sqrt(S) * 2^30 = a_i * y / 2^(31 + e), rounded to
 *    nearest (a_i * y <= 2^62), capped at 2^30.
 * Error: within ZA_NORMALIZE3_FAST_MAX_ERR (2) LSB per component, from
 * step 1's rounding and step 3's truncations (1.73 measured over 1.6
 * million vectors of every scale, tests/test_fixed.c). */
/* out = a * y / 2^(31 + e) rounded to nearest (half: 2^(30 + e)), capped
 * at 2^30, with v's sign (step 4 below). */
static inline za_q2_30 scaled_unit(int64_t v, uint64_t a, uint64_t y, uint64_t half, unsigned e)
{
    uint64_t q = (a * y + half) >> (31 + e);
    q = q > (uint64_t)ZA_Q2_30_ONE ? (uint64_t)ZA_Q2_30_ONE : q;
    return v < 0 ? -(za_q2_30)q : (za_q2_30)q;
}

/* Steps 1 and 2 for v: the a_i scaled (a[], signless), e, and *x (Q0.32,
 * [2^30, 2^32): step 3's); 0 for the zero vector. */
static ZA_ALWAYS_INLINE int unit_scale(const int64_t v[3], uint64_t a[3], unsigned *e, uint64_t *x)
{
    /* written out per component: a loop costs as much as its work here */
    uint64_t a0 = za_magnitude64(v[0]), a1 = za_magnitude64(v[1]), a2 = za_magnitude64(v[2]), s, half;
    unsigned n = za_bit_length64(a0 | a1 | a2); /* the largest a_i's */
    if (n == 0)
        return 0;
    if (n > 31) { /* a_i <= 2^63: adding half of 2^(n-31) cannot wrap */
        unsigned sh = n - 31;
        half = (uint64_t)1 << (sh - 1);
        a0 = (a0 + half) >> sh, a1 = (a1 + half) >> sh, a2 = (a2 + half) >> sh;
    } else {
        a0 <<= 31 - n, a1 <<= 31 - n, a2 <<= 31 - n;
    }
    s = a0 * a0 + a1 * a1 + a2 * a2;
    *e = (unsigned)(s >> 62 != 0);
    a[0] = a0, a[1] = a1, a[2] = a2;
    *x = s >> (30 + 2 * *e);
    return 1;
}

int za_normalize3_fast(const int64_t v[3], za_q2_30 out[3])
{
    uint64_t a[3], x, y, half;
    unsigned e;
    if (!unit_scale(v, a, &e, &x)) {
        out[0] = out[1] = out[2] = 0;
        return 0;
    }
    y = rsqrt_q2_30(x);
    half = (uint64_t)1 << (30 + e);
    out[0] = scaled_unit(v[0], a[0], y, half, e);
    out[1] = scaled_unit(v[1], a[1], y, half, e);
    out[2] = scaled_unit(v[2], a[2], y, half, e);
    return 1;
}

/* Steps 1 and 2, y by two Newton steps (rsqrt2_q2_30), then the dot
 * product with n of the scaled v (|n_i| <= 2^30 + 2, a_i <= 2^31: below
 * 3 * 2^61), its lower 30 bits dropped (floored: under 2^-30 of the
 * result), times y (for a unit n below 2^62), rounded to nearest at
 * 2^(31 + e) as step 4 rounds each component; clamped to [-1, 1]. */
int za_unit_cos_fast(const za_q2_30 n[3], const int64_t v[3], za_q2_30 *cs)
{
    uint64_t a[3], x;
    unsigned e;
    int64_t dot;
    if (!unit_scale(v, a, &e, &x))
        return 0;
    dot = (int64_t)n[0] * (v[0] < 0 ? -(int64_t)a[0] : (int64_t)a[0]) +
          (int64_t)n[1] * (v[1] < 0 ? -(int64_t)a[1] : (int64_t)a[1]) +
          (int64_t)n[2] * (v[2] < 0 ? -(int64_t)a[2] : (int64_t)a[2]);
    dot = za_asr64(za_asr64(dot, 30) * (int64_t)rsqrt2_q2_30(x) + ((int64_t)1 << (30 + e)), 31 + e);
    *cs = (za_q2_30)za_max64(za_min64(dot, ZA_Q2_30_ONE), -ZA_Q2_30_ONE);
    return 1;
}
