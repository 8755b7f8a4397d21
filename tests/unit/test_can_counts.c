/*
 * test_can_counts.c - integer protocol values and SI joint units through
 * mdyn_can_joint_units: encoder counts of 12-, 16-, 19- and 24-bit encoders
 * behind gear ratios 1..100, multi-turn counts, offsets, both directions,
 * the inverses, CiA 402 per mille torque both ways, saturation at the
 * limits (an error code, never a wrapped value), bad input, and the joint
 * bus carrying such counts. References are computed in double from the
 * configuration as the build holds it (gear ratio, offset, rated torque
 * rounded to the type: TD(TR(x))), so the tolerances measure the
 * conversion alone; each states the worst value measured here.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "mdyn/mdyn_jointbus.h"
#include "test_can_util.h"
#include "test_transport.h"
#include "test_util.h"

#define STEP (1.0 / 65536.0)

/*
 * Tolerances of a converted real: ABS_TOL + REL_TOL * (|k n| + |offset|).
 * Fixed point: half a Q16.16 step for the one rounding plus the error of
 * the factor (two divisions of 31 bits, 2^-29 = 1.9e-9). Measured over
 * the sweeps below (position, velocity, torque): 7.63e-6 absolute (0.50
 * step), 7.6e-6 relative at 1 rad and above (0.00076 %, against the
 * 0.05 % asked of the integer path), and beyond half a step at most
 * 3.4e-10 (counts) and 5.8e-10 (per mille) of the value. Float: measured
 * 1.3e-7 absolute below 1, 2.1e-7 relative. Double: measured 0 for the
 * counts (2 pi / 2^bits is exact) and 3.1e-16 for per mille.
 * COUNT_REL_TOL: SI -> counts, within half a count plus this of the count;
 * measured 4.5e-10 (fixed), 1.9e-7 (float), 0 (double).
 */
#if MDYN_SCALAR_IS_DOUBLE
#define ABS_TOL 1e-15
#define REL_TOL 1e-15
#define COUNT_REL_TOL 1e-15
#elif MDYN_SCALAR_IS_FLOAT
#define ABS_TOL 1e-7
#define REL_TOL 4e-7
#define COUNT_REL_TOL 4e-7
#else
#define ABS_TOL (0.5 * STEP + 1e-12)
#define REL_TOL 1.9e-9
#define COUNT_REL_TOL 1.9e-9
#endif

static double held(double x) { return TD(TR(x)); }

static mdyn_can_joint_config cia(uint32_t bits, double gear, int dir, double offset)
{
    mdyn_can_joint_config c;
    assert_int_equal(mdyn_can_joint_config_default(&c, MDYN_CAN_PROTO_CIA402, 3), MDYN_OK);
    c.position_per_turn = 1u << bits;
    c.velocity_per_turn = 1u << bits;
    c.gear_ratio = TR(gear);
    c.direction = (int8_t)dir;
    c.zero_offset = TR(offset);
    return c;
}

/* The largest |value| the type takes as a finite result. */
#if MDYN_SCALAR_IS_FIXED
#define RANGE 32767.0
#elif MDYN_SCALAR_IS_FLOAT
#define RANGE 1e30
#else
#define RANGE 1e300
#endif

typedef struct worst {
    double abs_small; /* absolute error of values below 1 */
    double excess;    /* (error - ABS_TOL) / |value| */
    double rel;       /* error / |value| of values of 1 and above */
} worst;

/* got against want, where mag is the sum of the magnitudes of the terms
 * (|k n| + |offset|: the relative error is of the terms, not of a result
 * they cancel to). */
static void check_real(double got, double want, double mag, const char *what, long long n, worst *w)
{
    const double e = fabs(got - want);
    if ((mag < 1.0) && (e > w->abs_small)) {
        w->abs_small = e;
    }
    if ((mag > 0.0) && ((e - ABS_TOL) / mag > w->excess)) {
        w->excess = (e - ABS_TOL) / mag;
    }
    if ((mag >= 1.0) && (e / mag > w->rel)) {
        w->rel = e / mag;
    }
    if (!(e <= ABS_TOL + (REL_TOL * mag))) {
        fail_msg("%s(%lld): got %.12g want %.12g (err %.3g)", what, n, got, want, e);
    }
}

/* A count whose joint angle is within +-limit rad at factor k. */
static int32_t random_count(double k, double limit)
{
    double top = limit / fabs(k);
    if (top > 2147483647.0) {
        top = 2147483647.0;
    }
    switch (tu_randint(3)) {
    case 0: return (int32_t)floor(tu_uniform(-1000.0, 1000.0)); /* near zero */
    case 1: return (int32_t)floor(tu_uniform(-top, top) / 1000.0);
    default: return (int32_t)floor(tu_uniform(-top, top));
    }
}

/* Counts -> rad, rad/s for every encoder, gear, direction and offset. */
static void test_counts_to_si(void **state)
{
    static const uint32_t bits[4] = {12u, 16u, 19u, 24u};
    static const double gears[6] = {1.0, 6.0, 9.0, 36.7, 50.0, 100.0};
    static const double offsets[3] = {0.0, 0.1, -2.345678};
    worst w = {0.0, 0.0, 0.0};
    int b, g, o, d, i;
    (void)state;
    tu_seed(41);
    for (b = 0; b < 4; ++b) {
        for (g = 0; g < 6; ++g) {
            for (o = 0; o < 3; ++o) {
                for (d = -1; d <= 1; d += 2) {
                    const mdyn_can_joint_config c = cia(bits[b], gears[g], d, offsets[o]);
                    const double k = d * 2.0 * M_PI / (ldexp(1.0, (int)bits[b]) * held(gears[g]));
                    const double off = held(offsets[o]);
                    const int32_t per_turn = (int32_t)(1u << bits[b]);
                    mdyn_can_joint_units u;
                    assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_OK);
                    for (i = 0; i < 2000; ++i) {
                        /* fixed cases first: a motor turn, a quarter of
                         * one, multi-turn, both signs; then random */
                        const int32_t fixed[6] = {0, per_turn, -per_turn / 4, per_turn * 3 + 1, -per_turn * 5, 1};
                        const int32_t n = (i < 6) ? fixed[i] : random_count(k, 30000.0);
                        mdyn_real q = MDYN_REAL_C(0.0);
                        mdyn_real v = MDYN_REAL_C(0.0);
                        if (fabs(k * n) + fabs(off) > 30000.0) {
                            continue; /* 2^24 counts at gear 1 exceed the fixed range */
                        }
                        assert_int_equal(mdyn_can_joint_position_from_counts(&u, n, &q), MDYN_OK);
                        check_real(TD(q), (k * n) - off, fabs(k * n) + fabs(off), "position", n, &w);
                        assert_int_equal(mdyn_can_joint_velocity_from_counts(&u, n, &v), MDYN_OK);
                        check_real(TD(v), k * n, fabs(k * n), "velocity", n, &w);
                    }
                }
            }
        }
    }
    print_message("counts -> SI: worst %.3g absolute below 1 rad, %.3g relative at 1 rad and above, %.3g relative beyond "
                  "the absolute tolerance %.3g\n",
                  w.abs_small, w.rel, w.excess, ABS_TOL);
}

/* rad -> counts: round(d (q + offset) N g / 2 pi), within half a count
 * plus the factor's error (fixed: 1.9e-9 of the count, 4 counts at 2^31,
 * against the 4,000 counts that one Q16.16 step of q is worth there). */
static void test_si_to_counts(void **state)
{
    static const uint32_t bits[4] = {12u, 16u, 19u, 24u};
    static const double gears[4] = {1.0, 9.0, 50.5, 100.0};
    double excess = 0.0;
    int b, g, d, i;
    (void)state;
    tu_seed(42);
    for (b = 0; b < 4; ++b) {
        for (g = 0; g < 4; ++g) {
            for (d = -1; d <= 1; d += 2) {
                const mdyn_can_joint_config c = cia(bits[b], gears[g], d, 0.25);
                const double kout = d * ldexp(1.0, (int)bits[b]) * held(gears[g]) / (2.0 * M_PI);
                mdyn_can_joint_units u;
                assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_OK);
                for (i = 0; i < 2000; ++i) {
                    const double lim = fmin(2.14e9 / fabs(kout), 30000.0) - 0.25;
                    const double q = held(tu_uniform(-lim, lim));
                    const double want = (q + held(0.25)) * kout;
                    int32_t n = 0;
                    double e;
                    assert_int_equal(mdyn_can_joint_position_to_counts(&u, TR(q), &n), MDYN_OK);
                    e = fabs((double)n - want);
                    if ((e - 0.5) / fabs(want) > excess) {
                        excess = (e - 0.5) / fabs(want);
                    }
                    if (!(e <= 0.5 + COUNT_REL_TOL * fabs(want))) {
                        fail_msg("to counts(%.10g): got %ld want %.3f", q, (long)n, want);
                    }
                    assert_int_equal(mdyn_can_joint_velocity_to_counts(&u, TR(q), &n), MDYN_OK);
                    e = fabs((double)n - q * kout);
                    assert_true(e <= 0.5 + COUNT_REL_TOL * fabs(q * kout));
                }
            }
        }
    }
    print_message("SI -> counts: worst %.3g relative beyond half a count\n", excess);
}

/* Where one count is coarser than a step of the type, counts -> rad ->
 * counts gives the count back exactly (float: up to 300 turns, where its
 * 24-bit mantissa still resolves a 12-bit count with margin). */
#if MDYN_SCALAR_IS_FLOAT
#define TRIP_TURNS 300
#else
#define TRIP_TURNS 3000
#endif
static void test_round_trip(void **state)
{
    const mdyn_can_joint_config c = cia(12u, 1.0, -1, 0.5);
    mdyn_can_joint_units u;
    int32_t n;
    (void)state;
    assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_OK);
    for (n = -4096 * TRIP_TURNS; n <= 4096 * TRIP_TURNS; n += 4093) {
        mdyn_real q;
        int32_t back = 0;
        assert_int_equal(mdyn_can_joint_position_from_counts(&u, n, &q), MDYN_OK);
        assert_int_equal(mdyn_can_joint_position_to_counts(&u, q, &back), MDYN_OK);
        assert_int_equal(back, n);
    }
}

/* Results beyond the range: an error, the output untouched, no wrap. */
static void test_limits(void **state)
{
    mdyn_can_joint_config c = cia(16u, 1.0, 1, 0.0);
    mdyn_can_joint_units u;
    mdyn_real q = MDYN_REAL_C(1.5);
    int32_t n = 77;
    (void)state;
    assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_OK);
#if MDYN_SCALAR_IS_FIXED
    {
        /* 16 bits per turn at gear 1: 32768 rad = 341782637.8 counts. The
         * last count within the range converts; the next ones saturate,
         * are counted and refused, whatever the sign; so does INT32_MAX. */
        const uint32_t mark = mdyn_overflow_mark();
        assert_int_equal(mdyn_can_joint_position_from_counts(&u, 341782000, &q), MDYN_OK);
        assert_true(fabs(TD(q) - 341782000.0 * 2.0 * M_PI / 65536.0) <= ABS_TOL);
        assert_int_equal(mdyn_overflow_since(mark), 0);
        q = MDYN_REAL_C(1.5);
        assert_int_equal(mdyn_can_joint_position_from_counts(&u, 341782638, &q), MDYN_ERR_NONFINITE_RESULT);
        assert_int_equal(mdyn_can_joint_position_from_counts(&u, -341782638, &q), MDYN_ERR_NONFINITE_RESULT);
        assert_int_equal(mdyn_can_joint_velocity_from_counts(&u, INT32_MAX, &q), MDYN_ERR_NONFINITE_RESULT);
        assert_int_equal(mdyn_can_joint_velocity_from_counts(&u, INT32_MIN, &q), MDYN_ERR_NONFINITE_RESULT);
        assert_true(mdyn_eq(q, MDYN_REAL_C(1.5)));
        assert_true(mdyn_overflow_since(mark) != 0);
        /* in range before the offset, out of it after */
        c.zero_offset = MDYN_REAL_C(-100.0);
        assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_OK);
        assert_int_equal(mdyn_can_joint_position_from_counts(&u, 341000000, &q), MDYN_ERR_NONFINITE_RESULT);
        assert_true(mdyn_eq(q, MDYN_REAL_C(1.5)));
        /* ... and q + offset beyond the range on the way back */
        assert_int_equal(mdyn_can_joint_position_to_counts(&u, MDYN_REAL_C(-32700.0), &n), MDYN_ERR_NONFINITE_RESULT);
        assert_int_equal(n, 77);
        /* a rail is not a position */
        assert_int_equal(mdyn_can_joint_position_to_counts(&u, MDYN_REAL_SAT_MAX, &n), MDYN_ERR_NONFINITE_ARG);
    }
#else
    /* Every int32 count converts in the floating-point builds. */
    assert_int_equal(mdyn_can_joint_position_from_counts(&u, INT32_MAX, &q), MDYN_OK);
    assert_true(fabs(TD(q) - 2147483647.0 * 2.0 * M_PI / 65536.0) <= REL_TOL * 205887.0);
    assert_int_equal(mdyn_can_joint_position_from_counts(&u, INT32_MIN, &q), MDYN_OK);
    assert_true(TD(q) < -205887.0);
    assert_int_equal(mdyn_can_joint_position_to_counts(&u, tu_nan(), &n), MDYN_ERR_NONFINITE_ARG);
    assert_int_equal(mdyn_can_joint_position_to_counts(&u, tu_inf(), &n), MDYN_ERR_NONFINITE_ARG);
#endif
    /* counts beyond int32: refused, in every build */
    c = cia(24u, 100.0, 1, 0.0);
    assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_OK);
    n = 77;
    assert_int_equal(mdyn_can_joint_position_to_counts(&u, MDYN_REAL_C(8.0), &n), MDYN_OK); /* 2.14e9 */
    assert_true(fabs((double)n - 8.0 * 16777216.0 * 100.0 / (2.0 * M_PI)) <= 0.5 + COUNT_REL_TOL * 2.14e9);
    n = 77;
    assert_int_equal(mdyn_can_joint_position_to_counts(&u, MDYN_REAL_C(8.1), &n), MDYN_ERR_NONFINITE_RESULT);
    assert_int_equal(mdyn_can_joint_velocity_to_counts(&u, MDYN_REAL_C(-8.1), &n), MDYN_ERR_NONFINITE_RESULT);
    assert_int_equal(n, 77);
}

/*
 * CiA 402 torque: per mille = round(d tau 1000 / (g rated)), clamped to
 * the torque limit first and to +-32767 after. The factor's error (fixed:
 * 2.3e-9 relative, 7e-5 per mille at 30000) can only move a value that
 * close to a tie; the sweep lets those round either way and requires
 * every other one to match the correctly rounded double reference
 * exactly. Measured near-ties in 96,000 samples: fixed 10 (exact ties:
 * the held torques are multiples of 2^-16), float 1119 (its own
 * rounding), double 0. (The old fixed-point path rounded twice in
 * Q16.16 before the int16: the product g rated, then the quotient, 0.0076
 * per mille from the quotient alone.)
 */
#if MDYN_SCALAR_IS_DOUBLE
#define TIE_REL 1e-15
#elif MDYN_SCALAR_IS_FLOAT
#define TIE_REL 4e-7
#else
#define TIE_REL 2.3e-9
#endif
static void test_torque_permille(void **state)
{
    static const double rated[4] = {0.1, 0.5, 2.5, 17.3};
    static const double gears[4] = {1.0, 9.0, 50.0, 100.0};
    int r, g, d, i;
    int near_ties = 0;
    worst w = {0.0, 0.0, 0.0};
    (void)state;
    tu_seed(43);
    for (r = 0; r < 4; ++r) {
        for (g = 0; g < 4; ++g) {
            for (d = -1; d <= 1; d += 2) {
                mdyn_can_joint_config c = cia(16u, gears[g], d, 0.0);
                const double gr = held(gears[g]) * held(rated[r]);
                mdyn_can_joint_units u;
                c.rated_torque = TR(rated[r]);
                c.torque_limit = TR(fmin(30.0 * gr, 30000.0)); /* 30000 per mille, within Q16.16 */
                assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_OK);
                for (i = 0; i < 3000; ++i) {
                    const double tau = held(tu_uniform(-TD(c.torque_limit), TD(c.torque_limit)));
                    const double want = d * tau * 1000.0 / gr;
                    const double frac = fabs(want) - floor(fabs(want));
                    int16_t pm = 0;
                    int clamped = 5;
                    mdyn_real back;
                    assert_int_equal(mdyn_can_joint_torque_command_i16(&u, TR(tau), &pm, &clamped), MDYN_OK);
                    assert_int_equal(clamped, 0);
                    if (fabs(frac - 0.5) <= TIE_REL * fabs(want)) {
                        ++near_ties;
                        assert_true(fabs(pm - want) <= 0.5 + TIE_REL * fabs(want));
                    } else {
                        assert_int_equal(pm, (int)((want < 0.0) ? -floor(-want + 0.5) : floor(want + 0.5)));
                    }
                    /* and back: per mille -> joint Nm */
                    assert_int_equal(mdyn_can_joint_torque_from_counts(&u, pm, &back), MDYN_OK);
                    check_real(TD(back), d * pm * gr / 1000.0, fabs(pm * gr / 1000.0), "torque", pm, &w);
                }
            }
        }
    }
    print_message("per mille: %d near-ties; back to Nm worst %.3g below 1 Nm, %.3g relative at 1 Nm and above, %.3g relative "
                  "beyond\n",
                  near_ties, w.abs_small, w.rel, w.excess);
}

static void test_torque_clamps(void **state)
{
    mdyn_can_joint_config c = cia(16u, 1.0, 1, 0.0);
    mdyn_can_joint_units u;
    int16_t pm = 11;
    int clamped = 0;
    int32_t n = 0;
    (void)state;
    c.rated_torque = MDYN_REAL_C(2.0); /* 1 per mille = 2 mNm */
    c.torque_limit = MDYN_REAL_C(5.0);
    assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_OK);
    assert_int_equal(mdyn_can_joint_torque_command_i16(&u, MDYN_REAL_C(0.5), &pm, &clamped), MDYN_OK);
    assert_int_equal(pm, 250);
    assert_int_equal(clamped, 0);
    assert_int_equal(mdyn_can_joint_torque_command_i16(&u, MDYN_REAL_C(-9.0), &pm, &clamped), MDYN_OK);
    assert_int_equal(pm, -2500);
    assert_int_equal(clamped, 1);
    assert_int_equal(mdyn_can_joint_torque_command_i16(&u, MDYN_REAL_C(0.001), &pm, NULL), MDYN_OK);
    assert_int_equal(pm, 1); /* 0.5 per mille: a tie, away from zero */
    /* beyond int16: the protocol's range clamps (counted by the bus) */
    c.torque_limit = MDYN_REAL_C(100.0);
    assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_OK);
    assert_int_equal(mdyn_can_joint_torque_command_i16(&u, MDYN_REAL_C(70.0), &pm, &clamped), MDYN_OK);
    assert_int_equal(pm, 32767);
    assert_int_equal(clamped, 1);
    assert_int_equal(mdyn_can_joint_torque_command_i16(&u, MDYN_REAL_C(-70.0), &pm, &clamped), MDYN_OK);
    assert_int_equal(pm, -32767);
    assert_int_equal(mdyn_can_joint_torque_to_counts(&u, MDYN_REAL_C(70.0), &n), MDYN_OK);
    assert_int_equal(n, 35000); /* the unclamped conversion */
    /* non-finite torque: refused, nothing written */
    pm = 11;
    assert_int_equal(mdyn_can_joint_torque_command_i16(&u, tu_nan(), &pm, &clamped), MDYN_ERR_NONFINITE_TAU);
    assert_int_equal(mdyn_can_joint_torque_command_i16(&u, tu_inf(), &pm, &clamped), MDYN_ERR_NONFINITE_TAU);
    assert_int_equal(mdyn_can_joint_torque_command_i16(&u, tu_neg_inf(), &pm, &clamped), MDYN_ERR_NONFINITE_TAU);
    assert_int_equal(pm, 11);
    assert_int_equal(mdyn_can_joint_torque_to_counts(&u, tu_nan(), &n), MDYN_ERR_NONFINITE_ARG);
    assert_int_equal(mdyn_can_joint_torque_command_i16(NULL, MDYN_REAL_C(1.0), &pm, NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_can_joint_torque_command_i16(&u, MDYN_REAL_C(1.0), NULL, NULL), MDYN_ERR_NULL);
}

/* Bad configurations and arguments. */
static void test_bad_input(void **state)
{
    mdyn_can_joint_config c = cia(16u, 1.0, 1, 0.0);
    mdyn_can_joint_units u;
    mdyn_can_joint_units before;
    mdyn_real x = MDYN_REAL_C(0.0);
    int32_t n = 0;
    (void)state;
    assert_int_equal(mdyn_can_joint_units_init(NULL, &u), MDYN_ERR_NULL);
    assert_int_equal(mdyn_can_joint_units_init(&c, NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_OK);
    before = u;
    c.position_scale = MDYN_REAL_C(0.5); /* both a scale and counts per turn */
    assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_ERR_CAN_BAD_CONFIG);
    c = cia(16u, 1.0, 1, 0.0);
    c.velocity_per_turn = 0u; /* neither */
    assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_ERR_CAN_BAD_CONFIG);
    c = cia(16u, 1.0, 1, 0.0);
    c.gear_ratio = tu_nan();
    assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_ERR_CAN_BAD_CONFIG);
    assert_memory_equal(&u, &before, sizeof u);
    assert_int_equal(mdyn_can_joint_position_from_counts(NULL, 1, &x), MDYN_ERR_NULL);
    assert_int_equal(mdyn_can_joint_velocity_from_counts(&u, 1, NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_can_joint_torque_from_counts(NULL, 1, &x), MDYN_ERR_NULL);
    assert_int_equal(mdyn_can_joint_position_to_counts(&u, x, NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_can_joint_velocity_to_counts(NULL, x, &n), MDYN_ERR_NULL);
    assert_int_equal(mdyn_can_joint_torque_to_counts(&u, x, NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_can_joint_velocity_to_counts(&u, tu_inf(), &n), MDYN_ERR_NONFINITE_ARG);
}

/* The real-valued API agrees with the counts for counts a real holds, and
 * MIT / ODrive joints may give counts per turn too (ODrive: 1 per turn). */
static void test_real_api_per_turn(void **state)
{
    mdyn_can_joint_config c = cia(19u, 9.0, -1, 0.3);
    mdyn_can_joint_units u;
    int32_t n;
    (void)state;
    assert_int_equal(mdyn_can_joint_units_init(&c, &u), MDYN_OK);
    for (n = -32000; n <= 32000; n += 997) {
        mdyn_real a, b;
        assert_int_equal(mdyn_can_joint_position_from_counts(&u, n, &a), MDYN_OK);
        assert_int_equal(mdyn_can_joint_position_to_si(&c, TR((double)n), &b), MDYN_OK);
        assert_true(fabs(TD(a) - TD(b)) <= 2.0 * ABS_TOL + REL_TOL * 2.0);
        assert_int_equal(mdyn_can_joint_velocity_to_si(&c, TR((double)n), &b), MDYN_OK);
        assert_true(fabs(TD(b) + n * 2.0 * M_PI / (524288.0 * 9.0)) <= ABS_TOL + REL_TOL);
        assert_int_equal(mdyn_can_joint_position_from_si(&c, a, &b), MDYN_OK);
        assert_true(fabs(TD(b) - n) <= 0.5 * 524288.0 * 9.0 / (2.0 * M_PI) * 2.0 * ABS_TOL + 1e-3);
    }
    {
        /* 1 rad/s at the joint: 750,993 increments/s, beyond a Q16.16 real */
        mdyn_real raw = MDYN_REAL_C(0.0);
        const int rc = mdyn_can_joint_velocity_from_si(&c, MDYN_REAL_C(0.04), &raw);
        assert_int_equal(rc, MDYN_OK);
        assert_true(fabs(TD(raw) + held(0.04) * 524288.0 * 9.0 / (2.0 * M_PI)) <= 0.6 * STEP + 1e-6 * 30040.0);
    }
    assert_int_equal(mdyn_can_joint_config_default(&c, MDYN_CAN_PROTO_ODRIVE, 1), MDYN_OK);
    c.position_scale = MDYN_REAL_C(0.0);
    c.position_per_turn = 1u;
    assert_int_equal(mdyn_can_joint_config_check(&c), MDYN_OK);
    {
        mdyn_real q;
        assert_int_equal(mdyn_can_joint_position_to_si(&c, MDYN_REAL_C(0.25), &q), MDYN_OK);
        assert_true(fabs(TD(q) - M_PI / 2.0) <= ABS_TOL + REL_TOL * 2.0);
    }
}

/* The bus converts CiA 402 TPDO counts through its units: a 24-bit
 * multi-turn position behind a gear, and in fixed point a position beyond
 * the range refused as a bad value with the joint's state unchanged. */
static void test_bus_counts(void **state)
{
    test_transport tt;
    mdyn_can_joint_config c = cia(24u, 50.0, -1, 0.2);
    mdyn_jointbus bus;
    mdyn_cia402_feedback fb;
    mdyn_can_frame f;
    const double k = -2.0 * M_PI / (16777216.0 * 50.0);
    (void)state;
    test_transport_init(&tt);
    assert_int_equal(mdyn_jointbus_init(&bus, &c, 1, &tt.iface), MDYN_OK);
    memset(&fb, 0, sizeof fb);
    fb.statusword = 0x0237;
    fb.position = 2000000000; /* 119 motor turns */
    fb.velocity = -123456789;
    fb.torque = -321;
    assert_int_equal(mdyn_cia402_encode_tpdo(mdyn_cia402_default_mapping(), 3, 0, &fb, &f), MDYN_OK);
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), 0);
    assert_true(fabs(TD(bus.joint[0].position) - (k * 2000000000.0 - held(0.2))) <= ABS_TOL + REL_TOL * 15.0);
    assert_int_equal(mdyn_cia402_encode_tpdo(mdyn_cia402_default_mapping(), 3, 1, &fb, &f), MDYN_OK);
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), 0);
    assert_true(fabs(TD(bus.joint[0].velocity) - k * -123456789.0) <= ABS_TOL + REL_TOL);
    /* -321 per mille of 1 Nm at the motor, times 50, direction -1 */
    assert_true(fabs(TD(bus.joint[0].torque) - 16.05) <= ABS_TOL + REL_TOL * 16.05);
#if MDYN_SCALAR_IS_FIXED
    {
        c = cia(12u, 1.0, 1, 0.0); /* 2^31 counts of 12 bits: 3.3e6 rad */
        assert_int_equal(mdyn_jointbus_init(&bus, &c, 1, &tt.iface), MDYN_OK);
        fb.position = 2147483647;
        assert_int_equal(mdyn_cia402_encode_tpdo(mdyn_cia402_default_mapping(), 3, 0, &fb, &f), MDYN_OK);
        assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_BAD_VALUE);
        assert_int_equal(bus.counters.bad_value, 1);
        assert_int_equal(bus.joint[0].have & MDYN_JOINT_HAVE_POSITION, 0);
    }
#endif
    {
        /* A command whose per mille does not fit an int32 (1 Nm at a rated
         * torque of 1e-4 Nm behind a 1e-4 gear: 1e11 per mille) is refused
         * with MDYN_ERR_NONFINITE_RESULT and nothing is sent; a finite one
         * beyond int16 goes out clamped and counted. */
        const mdyn_real one_nm = MDYN_REAL_C(1.0);
        c = cia(16u, 1.0, 1, 0.0);
        c.rated_torque = MDYN_REAL_C(0.0001);
        c.gear_ratio = MDYN_REAL_C(0.0001);
        c.torque_limit = MDYN_REAL_C(100.0);
        test_transport_init(&tt);
        assert_int_equal(mdyn_jointbus_init(&bus, &c, 1, &tt.iface), MDYN_OK);
        assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, one_nm), MDYN_ERR_NONFINITE_RESULT);
        assert_int_equal(tt.n_sent, 0);
        c.gear_ratio = MDYN_REAL_C(1.0);
        assert_int_equal(mdyn_jointbus_init(&bus, &c, 1, &tt.iface), MDYN_OK);
        assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, one_nm), MDYN_OK); /* 1e7 per mille */
        assert_int_equal(tt.n_sent, 1);
        assert_int_equal(test_transport_sent(&tt, 0)->data[2], 0xFF); /* 32767 */
        assert_int_equal(test_transport_sent(&tt, 0)->data[3], 0x7F);
        assert_int_equal(bus.counters.clamped_commands, 1);
        assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, tu_nan()), MDYN_ERR_NONFINITE_TAU);
        assert_int_equal(tt.n_sent, 1);
        assert_int_equal(bus.counters.nonfinite_commands, 1);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_counts_to_si),   cmocka_unit_test(test_si_to_counts),
        cmocka_unit_test(test_round_trip),     cmocka_unit_test(test_limits),
        cmocka_unit_test(test_torque_permille), cmocka_unit_test(test_torque_clamps),
        cmocka_unit_test(test_bad_input),      cmocka_unit_test(test_real_api_per_turn),
        cmocka_unit_test(test_bus_counts),
    };
    return cmocka_run_group_tests_name("can_counts", tests, NULL, NULL);
}
