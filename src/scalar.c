/*
 * scalar.c - the out-of-line part of the fixed-point scalar layer: the
 * sticky overflow count, the saturation slow path and the integer scale
 * factors (mdyn_scale; mdyn_scalar.h).
 * Empty in the floating-point builds.
 */
#include "mdyn_internal.h"

#if MDYN_SCALAR_IS_FIXED
volatile uint32_t mdyn_fixed_overflow_count = 0U;

mdyn_real mdyn_fixed_saturate(int negative)
{
    mdyn_fixed_overflow_count++;
    return (negative != 0) ? MDYN_REAL_SAT_MIN : MDYN_REAL_SAT_MAX;
}

#if defined(__ARM_ARCH_6M__)
int64_t mdyn_fixed_mul64(int32_t a, int32_t b)
{
    /* a = ah 2^16 + al with al unsigned; the half products fit 32 bits
     * (|ah bl| <= 2^15 (2^16 - 1) < 2^31). The shifts of negative values
     * are arithmetic in GCC and clang, the compilers of this path. The two
     * middle products are added to the low word one at a time, in 32-bit
     * words with the carries made explicit: GCC's int64 form of the same sum
     * took 36 instructions, this one 28 (ARMv6-M, -Os). */
    const int32_t ah = a >> 16;
    const int32_t bh = b >> 16;
    const uint32_t al = (uint32_t)a & 0xFFFFU;
    const uint32_t bl = (uint32_t)b & 0xFFFFU;
    const int32_t m1 = ah * (int32_t)bl;
    const int32_t m2 = (int32_t)al * bh;
    const uint32_t lo = al * bl;
    const uint32_t s1 = lo + ((uint32_t)m1 << 16);
    const uint32_t s2 = s1 + ((uint32_t)m2 << 16);
    const uint32_t hi = (uint32_t)(ah * bh) + (uint32_t)(m1 >> 16) + (uint32_t)(m2 >> 16) + ((s1 < lo) ? 1U : 0U) +
                        ((s2 < s1) ? 1U : 0U);
    /* The uint64 -> int64 conversion is the modulo one (see narrow16). */
    return (int64_t)(((uint64_t)hi << 32) | (uint64_t)s2);
}
#endif

/* ---- mdyn_scale (mdyn_scalar.h) ----------------------------------------- */

/* sign * mag * 2^-e normalised to a mantissa of 31 significant bits,
 * rounded to nearest (half up on the magnitude). */
static mdyn_scale scale_norm(int negative, uint64_t mag, int32_t e)
{
    mdyn_scale s = {0, 0};
    uint64_t v = mag;
    int32_t x = e;
    if (v != 0U) {
        uint32_t r = 0U;
        while ((v >> r) >= 0x80000000U) {
            ++r;
        }
        if (r > 0U) {
            /* the dropped bits rounded through the highest of them */
            const uint32_t r1 = r - 1U;
            const uint64_t round_bit = (v >> r1) & (uint64_t)1U;
            v = (v >> r) + round_bit;
            x -= (int32_t)r;
            if (v == 0x80000000U) {
                v = 0x40000000U;
                --x;
            }
        }
        while (v < 0x40000000U) {
            v <<= 1U;
            ++x;
        }
        s.m = (negative != 0) ? -(int32_t)v : (int32_t)v;
        s.e = x;
    }
    return s;
}

static uint64_t mag32(int32_t a) { return (a < 0) ? (uint64_t)(-(int64_t)a) : (uint64_t)a; }

mdyn_scale mdyn_scale_from_real(mdyn_real x)
{
    const int32_t r = MDYNI_FX_RAW(x);
    return scale_norm((r < 0) ? 1 : 0, mag32(r), MDYN_FIXED_FRAC_BITS);
}

mdyn_scale mdyn_scale_from_u32(uint32_t n) { return scale_norm(0, (uint64_t)n, 0); }

mdyn_scale mdyn_scale_mul(mdyn_scale a, mdyn_scale b)
{
    /* |a.m b.m| < 2^62: exact in uint64 */
    return scale_norm(((a.m < 0) != (b.m < 0)) ? 1 : 0, mag32(a.m) * mag32(b.m), a.e + b.e);
}

mdyn_scale mdyn_scale_div(mdyn_scale a, mdyn_scale b)
{
    mdyn_scale s = {0, 0};
    if (b.m != 0) {
        /* |a.m| 2^32 < 2^63; the quotient has 31..33 significant bits,
         * truncated here and rounded by scale_norm: within 2^-30. */
        const uint64_t q = (mag32(a.m) << 32U) / mag32(b.m);
        s = scale_norm(((a.m < 0) != (b.m < 0)) ? 1 : 0, q, (a.e - b.e) + 32);
    }
    return s;
}

/* round(p 2^-sh), ties away from zero, for |p| < 2^62; 1 when it fits
 * [-(2^31 - 1), 2^31 - 1] (then *out is set), else 0. */
static int round_shift(int64_t p, int32_t sh, int32_t *out)
{
    const uint64_t mag = (p < 0) ? (uint64_t)(-p) : (uint64_t)p;
    uint64_t r;
    int ok = 1;
    if (sh <= 0) {
        const int32_t up = -sh;
        /* a left shift that keeps the magnitude below 2^31 */
        if ((up > 31) || (mag > ((uint64_t)INT32_MAX >> (uint32_t)up))) {
            ok = 0;
            r = 0U;
        } else {
            r = mag << (uint32_t)up;
        }
    } else if (sh > 62) {
        r = 0U; /* below half a unit: mag < 2^62 */
    } else {
        const uint32_t sh1 = (uint32_t)sh - 1U;
        const uint64_t round_bit = (mag >> sh1) & (uint64_t)1U;
        r = (mag >> (uint32_t)sh) + round_bit;
    }
    if ((ok != 0) && (r > (uint64_t)INT32_MAX)) {
        ok = 0;
    }
    if (ok != 0) {
        *out = (p < 0) ? -(int32_t)r : (int32_t)r;
    }
    return ok;
}

/* A Q16.16 result of round_shift, saturating (counted) when out of range. */
static mdyn_real fx_result(int64_t p, int32_t sh)
{
    int32_t v = 0;
    if (round_shift(p, sh, &v) == 0) {
        return mdyn_fixed_saturate((p < 0) ? 1 : 0);
    }
    return MDYNI_FX_MK(v);
}

mdyn_real mdyn_scale_count(mdyn_scale k, int32_t n)
{
    /* n k 2^16 = n m 2^(16 - e) */
    return fx_result(mdyni_fx_mul64(n, k.m), k.e - MDYN_FIXED_FRAC_BITS);
}

mdyn_real mdyn_scale_apply(mdyn_scale k, mdyn_real x)
{
    if (mdyn_isfinite(x) == 0) {
        return x; /* a rail stays non-finite */
    }
    return fx_result(mdyni_fx_mul64(MDYNI_FX_RAW(x), k.m), k.e);
}

int mdyn_scale_to_count(mdyn_scale k, mdyn_real x, int32_t *n)
{
    int ok = 0;
    if (mdyn_isfinite(x) != 0) {
        /* x k = x_raw m 2^-(16 + e) */
        ok = round_shift(mdyni_fx_mul64(MDYNI_FX_RAW(x), k.m), k.e + MDYN_FIXED_FRAC_BITS, n);
    }
    return ok;
}
#else
/* ISO C wants at least one declaration in a translation unit. */
/* cppcheck-suppress misra-c2012-2.3 */
typedef int mdyn_scalar_floating_build;
#endif
