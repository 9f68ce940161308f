/* za_fixed.h - zalpha's fixed-point formats and their arithmetic.
 *
 * Every quantity with a unit has one of these typedefs; the name says the
 * format.  Qm.n means a two's-complement integer read as value / 2^n.
 *
 *   za_q16   Q16.16  world coordinates, colours, angles in degrees (scene units)
 *   za_q2_30 Q2.30   unit vectors and cosines (|v| <= 1, 1.0 = 2^30)
 *   za_q1_15 Q1.15   coverage and visibility (unsigned, 1.0 = 32768)
 *   za_q3_13 Q3.13   resolved linear colour (unsigned, 1.0 = 8192, saturates at 8)
 *
 * Rounding, stated once: za_mul_* and za_div_* round to nearest, ties away
 * from zero; za_asr is a floor shift (toward minus infinity) on every
 * compiler (it uses ">>" on a negative int, whose result C99 leaves to the
 * implementation, only where GCC or clang define it as that floor).
 * Products go through 64-bit intermediates; callers keep operands in range
 * (UBSan checks that in `make test`).
 */
#ifndef ZA_FIXED_H
#define ZA_FIXED_H

#include <stdint.h>

/* A small function called for every pixel or piece from more than one
 * place, inlined in each (GCC and clang; elsewhere a plain inline hint). */
#if defined(__GNUC__)
#define ZA_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ZA_ALWAYS_INLINE inline
#endif

typedef int32_t za_q16;    /* Q16.16 */
typedef int32_t za_q2_30;  /* Q2.30  */
typedef uint16_t za_q1_15; /* Q1.15, unsigned */
typedef uint16_t za_q3_13; /* Q3.13, unsigned */

#define ZA_Q16_ONE ((za_q16)65536)
#define ZA_Q2_30_ONE ((za_q2_30)1 << 30)
#define ZA_Q1_15_ONE ((za_q1_15)32768)
#define ZA_Q3_13_ONE ((za_q3_13)8192)

/* Floor shift: x / 2^n rounded toward minus infinity.  C leaves >> of a
 * negative value to the implementation; GCC and clang document it as the
 * sign-extending shift (one instruction), which is this floor: use it
 * there, else the complement's shift (the same value). */
static inline int32_t za_asr32(int32_t x, unsigned n)
{
#if defined(__GNUC__)
    return x >> n;
#else
    return x >= 0 ? (int32_t)((uint32_t)x >> n) : (int32_t)~(~(uint32_t)x >> n);
#endif
}
static inline int64_t za_asr64(int64_t x, unsigned n)
{
#if defined(__GNUC__)
    return x >> n;
#else
    return x >= 0 ? (int64_t)((uint64_t)x >> n) : (int64_t)~(~(uint64_t)x >> n);
#endif
}

/* x / 2^n rounded to nearest, ties away from zero. */
static inline int64_t za_round_shift64(int64_t x, unsigned n)
{
    if (n == 0)
        return x;
    if (x >= 0)
        return (int64_t)(((uint64_t)x + ((uint64_t)1 << (n - 1))) >> n);
    return -(int64_t)(((uint64_t)(-x) + ((uint64_t)1 << (n - 1))) >> n);
}

/* The same for 0 < n < 63 and |x| < 2^62, without a branch: floor((x + h
 * - 1) / 2^n) for x < 0 is -floor((-x + h) / 2^n), h = 2^(n - 1). */
static inline int64_t za_round_shift64_b62(int64_t x, unsigned n)
{
    return za_asr64(x + ((int64_t)1 << (n - 1)) - (x < 0), n);
}

/* |v| (exact for every int64_t: INT64_MIN's is 2^63). */
static inline uint64_t za_magnitude64(int64_t v) { return v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v; }

/* a / b rounded to nearest, ties away from zero; b != 0. */
static inline int64_t za_div_round64(int64_t a, int64_t b)
{
    int neg = (a < 0) != (b < 0);
    uint64_t ua = za_magnitude64(a), ub = za_magnitude64(b);
    uint64_t q = (ua + ub / 2) / ub;
    return neg ? -(int64_t)q : (int64_t)q;
}

/* a / b rounded toward minus infinity; b != 0. */
static inline int64_t za_div_floor64(int64_t a, int64_t b)
{
    int64_t q = a / b;
    if ((a % b != 0) && ((a < 0) != (b < 0)))
        q -= 1;
    return q;
}

/* Q16.16 * Q16.16 -> Q16.16. */
static inline za_q16 za_mul_q16(za_q16 a, za_q16 b)
{
    return (za_q16)za_round_shift64((int64_t)a * b, 16);
}
/* Q16.16 / Q16.16 -> Q16.16; b != 0. */
static inline za_q16 za_div_q16(za_q16 a, za_q16 b)
{
    return (za_q16)za_div_round64((int64_t)a * 65536, b);
}
/* Q16.16 * Q2.30 -> Q16.16. */
static inline za_q16 za_mul_q16_q2_30(za_q16 a, za_q2_30 b)
{
    return (za_q16)za_round_shift64((int64_t)a * b, 30);
}

static inline int32_t za_min32(int32_t a, int32_t b) { return a < b ? a : b; }
static inline int32_t za_max32(int32_t a, int32_t b) { return a > b ? a : b; }
static inline int64_t za_min64(int64_t a, int64_t b) { return a < b ? a : b; }
static inline int64_t za_max64(int64_t a, int64_t b) { return a > b ? a : b; }
static inline int32_t za_clamp32(int32_t x, int32_t lo, int32_t hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* The number of significant bits of x (0 for 0): GCC's and clang's count
 * of leading zeros where they have it (one instruction on most cores, a
 * libgcc routine elsewhere), else halving steps; the same value either way. */
static inline unsigned za_bit_length64(uint64_t x)
{
#if defined(__GNUC__)
    return x ? 64u - (unsigned)__builtin_clzll(x) : 0u;
#else
    unsigned n = 0;
    for (unsigned step = 32; step != 0; step >>= 1)
        if (x >> step) {
            x >>= step;
            n += step;
        }
    return n + (unsigned)(x != 0);
#endif
}

/* The right shift that brings values whose magnitudes are at most m, or
 * OR to m (the same bit length), below 2^bits. */
static inline unsigned za_shift_below(uint64_t m, unsigned bits)
{
    unsigned sh = za_bit_length64(m);
    return sh > bits ? sh - bits : 0;
}

/* The right shift that brings every component of the 3-vectors a and b
 * (b may be NULL) below 2^bits in magnitude, so that their products fit:
 * shift by it (za_asr64) before a cross or dot product. */
static inline unsigned za_fit_shift3(const int64_t a[3], const int64_t b[3], unsigned bits)
{
    uint64_t m = 0;
    for (int i = 0; i < 3; i++)
        m |= za_magnitude64(a[i]) | (b ? za_magnitude64(b[i]) : 0);
    return za_shift_below(m, bits);
}

/* floor(sqrt(x)), exact for every uint64_t. */
uint64_t za_isqrt64(uint64_t x);

/* Sine and cosine of an angle in degrees (Q16.16), as Q2.30, by CORDIC.
 * Within 0.503 LSB of Q2.30 of the exact value, for every Q16.16 angle. */
void za_sincos_deg(za_q16 deg, za_q2_30 *s, za_q2_30 *c);

/* Normalise a 3-vector of any scale to Q2.30; returns 0 for the zero vector
 * (and leaves out at zero), 1 otherwise. */
int za_normalize3(const int64_t v[3], za_q2_30 out[3]);

/* The same, approximately and much faster (no square root, no division: a
 * table-seeded reciprocal square root and three Newton steps): each
 * component within ZA_NORMALIZE3_FAST_MAX_ERR LSB of Q2.30 of the exact
 * v_i / |v| (tests/test_fixed.c measures it against double), |out_i| <=
 * 2^30, signs kept, zero components stay zero.  For per-piece shading,
 * where 2^-28 of a cosine is far below a colour code; views and light
 * frames use the correctly rounded za_normalize3. */
#define ZA_NORMALIZE3_FAST_MAX_ERR 2 /* measured: 1.73 */
int za_normalize3_fast(const int64_t v[3], za_q2_30 out[3]);

/* cos(n, v) = n . v / |v|, Q2.30, for a unit n (Q2.30, as
 * za_normalize3_fast gives) and any v, without v's unit vector and with a
 * Newton step less: within ZA_UNIT_COS_FAST_MAX_ERR LSB of Q2.30 of n . v
 * / |v| (tests/test_fixed.c), in [-1, 1].  For a shading cosine (Q1.15 in
 * the end: the bound is 1/128 of its LSB); returns 0 (cs unset) for the
 * zero vector. */
#define ZA_UNIT_COS_FAST_MAX_ERR 256
int za_unit_cos_fast(const za_q2_30 n[3], const int64_t v[3], za_q2_30 *cs);

#endif
