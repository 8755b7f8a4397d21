/*
 * test_real.h - the tests' boundary between doubles and mdyn_real.
 *
 * Tests write every value as a double and convert at the boundary with
 * TR(), and read results back with TD(): never a cast, which in the
 * fixed-point build would take the raw integer (make check-opaque compiles
 * the tests with mdyn_real an opaque struct, which makes a stray cast, an
 * operator or a bare literal on a real a compile error). Constants in
 * static initialisers use MDYN_REAL_C / MDYN_REAL_CE.
 */
#ifndef MDYN_TEST_REAL_H
#define MDYN_TEST_REAL_H

#include <math.h>
#include "mdyn/mdyn.h"

#define TR(x) mdyn_real_from_double(x)
#define TD(x) mdyn_real_to_double(x)

/* Values every build refuses as non-finite: NaN and +-infinity in the
 * floating-point builds, the saturation rails in fixed point. */
static inline mdyn_real tu_nan(void)
{
#if MDYN_SCALAR_IS_FIXED
    return MDYN_REAL_SAT_MIN;
#else
    return (mdyn_real)NAN;
#endif
}
static inline mdyn_real tu_inf(void)
{
#if MDYN_SCALAR_IS_FIXED
    return MDYN_REAL_SAT_MAX;
#else
    return (mdyn_real)INFINITY;
#endif
}
static inline mdyn_real tu_neg_inf(void)
{
#if MDYN_SCALAR_IS_FIXED
    return MDYN_REAL_SAT_MIN;
#else
    return (mdyn_real)-INFINITY;
#endif
}

#endif /* MDYN_TEST_REAL_H */
