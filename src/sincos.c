/*
 * sincos.c - sine and cosine of a joint angle without a libm call.
 *
 * x = k pi/2 + r with k the nearest integer to x 2/pi and |r| <= pi/4; pi/2
 * is split into three parts (Cody-Waite) whose leading ones have few enough
 * significant bits that k times them is exact for the |k| this range allows,
 * so r keeps full precision. On |r| <= pi/4 the Taylor series of sin to r^17
 * and of cos to r^16 (double; r^11 and r^10 for float) truncate below half an
 * ulp. The quadrant k mod 4 then swaps and negates the two.
 */
#include "mdyn_internal.h"

#if MDYN_SCALAR_IS_DOUBLE
#define REDUCE_MAX 1.0e6
#define TWO_OVER_PI 0.6366197723675814
/* pi/2 = P1 + P2 + P3 (+ 1e-37): P1 and P2 have 33 significant bits. */
#define P1 1.5707963267341256
#define P2 6.077100506303966e-11
#define P3 2.0222662487959506e-21
#else
#define REDUCE_MAX 1.0e3F
#define TWO_OVER_PI 0.63661977F
/* pi/2 = P1 + P2 + P3 (+ 2e-26): P1 and P2 have 12 significant bits. */
#define P1 1.57080078125F
#define P2 (-4.453584551811218e-06F)
#define P3 (-8.705515695504166e-10F)
#endif

void mdyn_sincos(mdyn_real angle, mdyn_real *s, mdyn_real *c)
{
    mdyn_real r;
    mdyn_real r2;
    mdyn_real sr;
    mdyn_real cr;
    mdyn_real kr;
    long k;
    if (!(mdyn_abs(angle) <= REDUCE_MAX)) {
#if !MDYN_SINCOS_LIBM
        *s = (mdyn_real)NAN;
        *c = (mdyn_real)NAN;
#elif MDYN_SCALAR_IS_DOUBLE
        *s = sin(angle);
        *c = cos(angle);
#else
        *s = sinf(angle);
        *c = cosf(angle);
#endif
        return;
    }
    kr = mdyn_mul(angle, TWO_OVER_PI);
    k = (long)((kr >= ZERO) ? mdyn_add(kr, MDYN_REAL_C(0.5)) : mdyn_sub(kr, MDYN_REAL_C(0.5)));
    kr = (mdyn_real)k;
    r = mdyn_msub(mdyn_msub(mdyn_msub(angle, kr, P1), kr, P2), kr, P3);
    r2 = mdyn_mul(r, r);
#if MDYN_SCALAR_IS_DOUBLE
    /* 1/n! for odd n up to 17 (sin) and even n up to 16 (cos), Horner form. */
    sr = mdyn_madd(-1.0 / 1307674368000.0, r2, 1.0 / 355687428096000.0);
    sr = mdyn_madd(1.0 / 6227020800.0, r2, sr);
    sr = mdyn_madd(-1.0 / 39916800.0, r2, sr);
    sr = mdyn_madd(1.0 / 362880.0, r2, sr);
    sr = mdyn_madd(-1.0 / 5040.0, r2, sr);
    sr = mdyn_madd(1.0 / 120.0, r2, sr);
    sr = mdyn_madd(-1.0 / 6.0, r2, sr);
    sr = mdyn_madd(r, mdyn_mul(r, r2), sr);
    cr = mdyn_madd(-1.0 / 87178291200.0, r2, 1.0 / 20922789888000.0);
    cr = mdyn_madd(1.0 / 479001600.0, r2, cr);
    cr = mdyn_madd(-1.0 / 3628800.0, r2, cr);
    cr = mdyn_madd(1.0 / 40320.0, r2, cr);
    cr = mdyn_madd(-1.0 / 720.0, r2, cr);
    cr = mdyn_madd(1.0 / 24.0, r2, cr);
    cr = mdyn_madd(-0.5, r2, cr);
    cr = mdyn_madd(ONE, r2, cr);
#else
    sr = mdyn_madd(1.0F / 362880.0F, r2, -1.0F / 39916800.0F);
    sr = mdyn_madd(-1.0F / 5040.0F, r2, sr);
    sr = mdyn_madd(1.0F / 120.0F, r2, sr);
    sr = mdyn_madd(-1.0F / 6.0F, r2, sr);
    sr = mdyn_madd(r, mdyn_mul(r, r2), sr);
    cr = mdyn_madd(1.0F / 40320.0F, r2, -1.0F / 3628800.0F);
    cr = mdyn_madd(-1.0F / 720.0F, r2, cr);
    cr = mdyn_madd(1.0F / 24.0F, r2, cr);
    cr = mdyn_madd(-0.5F, r2, cr);
    cr = mdyn_madd(ONE, r2, cr);
#endif
    switch ((unsigned long)k & 3U) {
    case 0:
        *s = sr;
        *c = cr;
        break;
    case 1:
        *s = cr;
        *c = mdyn_neg(sr);
        break;
    case 2:
        *s = mdyn_neg(sr);
        *c = mdyn_neg(cr);
        break;
    default:
        *s = mdyn_neg(cr);
        *c = sr;
        break;
    }
}
