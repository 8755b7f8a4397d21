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

#if MDYN_SCALAR_IS_FLOATING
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
#else /* MDYN_SCALAR_IS_FIXED */

/*
 * Fixed point: a table of sin over one quadrant and linear interpolation.
 * The angle (Q16.16 rad) times 2/pi (Q2.30) gives quarter turns with 46
 * fraction bits in an int64: bits 46-47 are the quadrant, the next 8 index
 * the table and the 16 after them weight the interpolation. Every Q16.16
 * angle is reduced exactly this way (no range limit, no libm). Table:
 * round(2^30 sin(i pi/512)), i = 0..256, 1,028 bytes of const data,
 * generated with Python's math.sin. Interpolation error <= (pi/512)^2/8 =
 * 4.7e-6, plus 7.6e-6 for rounding the result to Q16.16: |error| <=
 * 1.3e-5, under one step of the type (tests/unit/test_scalar.c).
 */
volatile uint32_t mdyn_fixed_overflow_count = 0U;

static const int32_t quarter_sin_q30[257] = {
    0, 6588356, 13176464, 19764076, 26350943, 32936819, 39521455, 46104602,
    52686014, 59265442, 65842639, 72417357, 78989349, 85558366, 92124163, 98686491,
    105245103, 111799753, 118350194, 124896179, 131437462, 137973796, 144504935, 151030634,
    157550647, 164064728, 170572633, 177074115, 183568930, 190056834, 196537583, 203010932,
    209476638, 215934457, 222384147, 228825464, 235258165, 241682010, 248096755, 254502159,
    260897982, 267283981, 273659918, 280025552, 286380643, 292724951, 299058239, 305380268,
    311690799, 317989595, 324276419, 330551034, 336813204, 343062693, 349299266, 355522689,
    361732726, 367929144, 374111709, 380280190, 386434353, 392573967, 398698801, 404808624,
    410903207, 416982319, 423045732, 429093217, 435124548, 441139496, 447137835, 453119340,
    459083786, 465030947, 470960600, 476872522, 482766489, 488642281, 494499676, 500338453,
    506158392, 511959275, 517740883, 523502998, 529245404, 534967884, 540670223, 546352205,
    552013618, 557654248, 563273883, 568872310, 574449320, 580004702, 585538248, 591049748,
    596538995, 602005783, 607449906, 612871159, 618269338, 623644239, 628995660, 634323400,
    639627258, 644907034, 650162530, 655393548, 660599890, 665781362, 670937767, 676068911,
    681174602, 686254647, 691308855, 696337036, 701339000, 706314559, 711263525, 716185713,
    721080937, 725949013, 730789757, 735602987, 740388522, 745146182, 749875788, 754577161,
    759250125, 763894504, 768510122, 773096806, 777654384, 782182683, 786681534, 791150767,
    795590213, 799999706, 804379079, 808728167, 813046808, 817334838, 821592095, 825818421,
    830013654, 834177638, 838310216, 842411232, 846480531, 850517961, 854523370, 858496606,
    862437520, 866345964, 870221790, 874064853, 877875009, 881652112, 885396022, 889106597,
    892783698, 896427186, 900036924, 903612776, 907154608, 910662286, 914135678, 917574653,
    920979082, 924348837, 927683790, 930983817, 934248793, 937478595, 940673101, 943832191,
    946955747, 950043650, 953095785, 956112036, 959092290, 962036435, 964944360, 967815955,
    970651112, 973449725, 976211688, 978936898, 981625251, 984276646, 986890984, 989468165,
    992008094, 994510675, 996975812, 999403415, 1001793390, 1004145648, 1006460100, 1008736660,
    1010975242, 1013175761, 1015338134, 1017462281, 1019548121, 1021595575, 1023604567, 1025575020,
    1027506862, 1029400018, 1031254418, 1033069992, 1034846671, 1036584389, 1038283080, 1039942680,
    1041563127, 1043144360, 1044686319, 1046188946, 1047652185, 1049075980, 1050460278, 1051805027,
    1053110176, 1054375676, 1055601479, 1056787540, 1057933813, 1059040255, 1060106826, 1061133483,
    1062120190, 1063066909, 1063973603, 1064840240, 1065666786, 1066453210, 1067199483, 1067905576,
    1068571464, 1069197120, 1069782521, 1070327646, 1070832474, 1071296985, 1071721163, 1072104991,
    1072448455, 1072751542, 1073014240, 1073236540, 1073418433, 1073559913, 1073660973, 1073721611,
    1073741824,
};

/* sin(f pi/2) in Q1.30 for f = g / 2^32, g in [0, 2^32]. */
static int32_t quarter_sin(uint64_t g)
{
    const uint32_t idx = (uint32_t)(g >> 24);
    int64_t lo;
    int64_t step;
    uint32_t w;
    if (idx >= 256U) {
        return quarter_sin_q30[256];
    }
    w = (uint32_t)(g >> 8) & 0xFFFFU;
    lo = (int64_t)quarter_sin_q30[idx];
    step = (int64_t)quarter_sin_q30[idx + 1U] - lo;
    return (int32_t)(lo + ((step * (int64_t)w) / 65536));
}

/* Q1.30 -> Q16.16, rounded (non-negative inputs). */
static mdyn_real q30_to_real(int32_t x) { return MDYNI_FX_MK((x + 8192) / 16384); }

void mdyn_sincos(mdyn_real angle, mdyn_real *s, mdyn_real *c)
{
    /* round(2^30 2/pi) */
    const int64_t two_over_pi_q30 = 683565276;
    const uint64_t turns = (uint64_t)((int64_t)MDYNI_FX_RAW(angle) * two_over_pi_q30);
    const uint32_t quadrant = (uint32_t)(turns >> 46) & 3U;
    const uint64_t frac = (turns >> 14) & 0xFFFFFFFFU;
    const mdyn_real sr = q30_to_real(quarter_sin(frac));
    const mdyn_real cr = q30_to_real(quarter_sin(((uint64_t)1 << 32) - frac));
    switch (quadrant) {
    case 0U:
        *s = sr;
        *c = cr;
        break;
    case 1U:
        *s = cr;
        *c = mdyn_neg(sr);
        break;
    case 2U:
        *s = mdyn_neg(sr);
        *c = mdyn_neg(cr);
        break;
    default:
        *s = mdyn_neg(cr);
        *c = sr;
        break;
    }
}
#endif
