/*
 * mdyn_scalar.h - the scalar layer.
 *
 * Every arithmetic operation of the algorithms goes through these functions,
 * so that the number type can change (double, float, later fixed point)
 * without touching the algorithms. For the floating-point backends they are
 * trivial inline functions that the compiler folds away.
 *
 * libm: the library needs libm only for sin and cos (sinf and cosf in the
 * float build), and calls them only for angles beyond 1e6 rad (see
 * mdyn_sincos). It never calls sqrt, exp, pow or any other libm function.
 * In the core, real division appears only through mdyn_recip, outside the
 * per-joint hot loops except once per joint in forward dynamics (the
 * articulated inertia pivot). The CAN layer still divides reals directly
 * in seven places (the unit conversions of can_joint.c and the MIT
 * quantisation of can_mit.c); they move behind the scalar layer with the
 * fixed-point build.
 */
#ifndef MDYN_SCALAR_H
#define MDYN_SCALAR_H

#include <math.h>
#include "mdyn_config.h"

/* MDYN_SINCOS_LIBM: 1 (default) lets mdyn_sincos fall back on libm beyond its
 * reduction range; 0 gives NaN there instead and links no libm at all. */
#ifndef MDYN_SINCOS_LIBM
#define MDYN_SINCOS_LIBM 1
#endif

/* Link-time configuration guard: the symbols carry the settings (mdyn_config.h). */
#define mdyn_sincos MDYN_CORE_API(mdyn_sincos)

#if MDYN_SCALAR_IS_DOUBLE
typedef double mdyn_real;
/* A literal of type mdyn_real; usable in static initialisers. The cast
 * also rounds away excess precision (FLT_EVAL_METHOD 2, x87). */
#define MDYN_REAL_C(x) ((mdyn_real)(x))
/* Largest finite value, used for "no limit". */
#define MDYN_REAL_MAX MDYN_REAL_C(1.0e300)
/* Relative tolerance of the model checks (orthonormality, unit axes). */
#define MDYN_CHECK_TOL 1.0e-9
/* Tolerance on |axis|^2 - 1 above which an axis is rejected rather than
 * renormalised (URDF files often give axes with 4-5 significant digits). */
#define MDYN_AXIS_TOL 1.0e-6
#else
typedef float mdyn_real;
/* MISRA deviation D2 (rule 20.10, docs/MISRA.md): pasting the f suffix is
 * the only way to write a float literal usable in static initialisers. */
/* cppcheck-suppress misra-c2012-20.10 */
#define MDYN_REAL_C(x) ((mdyn_real)(x##F))
#define MDYN_REAL_MAX MDYN_REAL_C(1.0e30)
#define MDYN_CHECK_TOL 2.0e-5F
#define MDYN_AXIS_TOL 1.0e-5F
#endif

static inline mdyn_real mdyn_add(mdyn_real a, mdyn_real b) { return a + b; }
static inline mdyn_real mdyn_sub(mdyn_real a, mdyn_real b) { return a - b; }
static inline mdyn_real mdyn_mul(mdyn_real a, mdyn_real b) { return a * b; }
static inline mdyn_real mdyn_neg(mdyn_real a) { return -a; }
/* acc + a * b */
static inline mdyn_real mdyn_madd(mdyn_real acc, mdyn_real a, mdyn_real b) { return acc + (a * b); }
/* acc - a * b */
static inline mdyn_real mdyn_msub(mdyn_real acc, mdyn_real a, mdyn_real b) { return acc - (a * b); }
/* a / 2, exact (a shift in fixed point) */
static inline mdyn_real mdyn_half(mdyn_real a) { return a * MDYN_REAL_C(0.5); }
static inline mdyn_real mdyn_abs(mdyn_real a) { return (a < MDYN_REAL_C(0.0)) ? -a : a; }
/* 1 / a; the caller guarantees a != 0. The core's only real division. */
static inline mdyn_real mdyn_recip(mdyn_real a) { return MDYN_REAL_C(1.0) / a; }
/* True for every value except NaN and +-infinity. */
static inline int mdyn_isfinite(mdyn_real a) { return isfinite(a) ? 1 : 0; }

/*
 * Sine and cosine of one angle (rad): the only transcendental function of
 * the library, called once per revolute joint per algorithm call. Its own
 * implementation (src/sincos.c): Cody-Waite reduction by pi/2 and Taylor
 * polynomials on [-pi/4, pi/4], within 2 ulp of the exact values for
 * |angle| <= 1e6 rad (1e3 rad in the float build; tested against libm).
 * Larger angles, NaN and infinity go to libm's sin/cos (sinf/cosf), the
 * library's only libm calls - or, built with MDYN_SINCOS_LIBM 0 (firmware
 * that should not link libm: 4.3 KB of newlib on a Cortex-M4F), give NaN,
 * so that every algorithm reports MDYN_ERR_NONFINITE_RESULT for a joint
 * angle beyond the range. No joint reaches 1e3 rad.
 * void: cannot fail; s and c must not be NULL.
 */
void mdyn_sincos(mdyn_real angle, mdyn_real *s, mdyn_real *c);

/*
 * 1/sqrt(x) for x within a few 1e-6 of 1 (renormalising an almost-unit
 * vector): two Newton steps from 1, no libm, error below 1e-20 relative for
 * |x - 1| <= 1e-5.
 */
static inline mdyn_real mdyn_rsqrt_near_one(mdyn_real x)
{
    const mdyn_real three = MDYN_REAL_C(3.0);
    mdyn_real y = MDYN_REAL_C(1.0);
    y = mdyn_half(mdyn_mul(y, mdyn_msub(three, x, mdyn_mul(y, y))));
    y = mdyn_half(mdyn_mul(y, mdyn_msub(three, x, mdyn_mul(y, y))));
    return y;
}

#endif /* MDYN_SCALAR_H */
