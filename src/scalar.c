/*
 * scalar.c - the out-of-line part of the fixed-point scalar layer: the
 * sticky overflow count and the saturation slow path (mdyn_scalar.h).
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
     * are arithmetic in GCC and clang, the compilers of this path. */
    const int32_t ah = a >> 16;
    const int32_t bh = b >> 16;
    const uint32_t al = (uint32_t)a & 0xFFFFU;
    const uint32_t bl = (uint32_t)b & 0xFFFFU;
    const int64_t mid = (int64_t)(ah * (int32_t)bl) + (int64_t)((int32_t)al * bh);
    return ((int64_t)(ah * bh) * 4294967296LL) + (mid * 65536) + (int64_t)(al * bl);
}
#endif
#else
/* ISO C wants at least one declaration in a translation unit. */
/* cppcheck-suppress misra-c2012-2.3 */
typedef int mdyn_scalar_floating_build;
#endif
