/*
 * test_sincos_nolibm.c - the build option MDYN_SINCOS_LIBM 0 (firmware that
 * links no libm): mdyn_sincos is compiled here with it (this program's own
 * copy replaces the library's, and the library's algorithms call it), so
 * that within the reduction range it gives the same values as the default
 * build, beyond it NaN, and the algorithms then report
 * MDYN_ERR_NONFINITE_RESULT with their outputs zeroed instead of a torque.
 *
 * The fixed-point sincos never calls libm and has no range limit, with or
 * without the option: there the test checks that instead - the same
 * values as libm up to the largest angles, finite at the rails, and the
 * algorithms computing normally at angles a floating-point build refuses.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#define MDYN_SINCOS_LIBM 0
#include "../../src/sincos.c"

#include "mdyn/mdyn_models.h"
#include "test_real.h"

#if MDYN_SCALAR_IS_DOUBLE
#define BEYOND 2.0e6
#define TOL 4e-16
#elif MDYN_SCALAR_IS_FLOAT
#define BEYOND 2.0e3
#define TOL 2.4e-7
#else
/* Where a float build gives NaN; 2e3 rad is well inside Q16.16. TOL: the
 * documented bound of the table sincos (measured 1.23e-5 here). */
#define BEYOND 2.0e3
#define TOL 1.3e-5
#endif

static void test_in_range_unchanged(void **state)
{
    int k;
    (void)state;
    for (k = -200; k <= 200; ++k) {
        const double a = (double)k * 0.0371;
        mdyn_real s;
        mdyn_real c;
        mdyn_sincos(TR(a), &s, &c);
        assert_true(fabs(TD(s) - sin(TD(TR(a)))) <= TOL);
        assert_true(fabs(TD(c) - cos(TD(TR(a)))) <= TOL);
    }
}

#if MDYN_SCALAR_IS_FLOATING
static void test_beyond_range_is_nan(void **state)
{
    mdyn_real s;
    mdyn_real c;
    (void)state;
    mdyn_sincos(TR(BEYOND), &s, &c);
    assert_true(isnan(TD(s)) && isnan(TD(c)));
    mdyn_sincos(TR(-BEYOND), &s, &c);
    assert_true(isnan(TD(s)) && isnan(TD(c)));
    mdyn_sincos(tu_inf(), &s, &c);
    assert_true(isnan(TD(s)) && isnan(TD(c)));
}
#else
/* No range limit: the large angles a float build refuses, up to the
 * largest finite Q16.16 angle, against libm; the rails give finite values
 * on the unit circle. */
static void test_no_range_limit(void **state)
{
    static const double angles[] = {
        BEYOND, -BEYOND, 1.0e4, -1.0e4, 2.0e4, 3.0e4, -3.0e4, 32767.99997, -32767.99997,
    };
    mdyn_real s;
    mdyn_real c;
    size_t k;
    (void)state;
    for (k = 0; k < sizeof(angles) / sizeof(angles[0]); ++k) {
        const double a = TD(TR(angles[k]));
        mdyn_sincos(TR(angles[k]), &s, &c);
        assert_true(fabs(TD(s) - sin(a)) <= TOL);
        assert_true(fabs(TD(c) - cos(a)) <= TOL);
    }
    mdyn_sincos(tu_inf(), &s, &c);
    assert_true(mdyn_isfinite(s) && mdyn_isfinite(c));
    assert_true(fabs(TD(s) * TD(s) + TD(c) * TD(c) - 1.0) <= 4.0 * TOL);
    mdyn_sincos(tu_neg_inf(), &s, &c);
    assert_true(mdyn_isfinite(s) && mdyn_isfinite(c));
    assert_true(fabs(TD(s) * TD(s) + TD(c) * TD(c) - 1.0) <= 4.0 * TOL);
}
#endif

static void test_algorithms_report_it(void **state)
{
    static mdyn_model m;
    static mdyn_data d;
    mdyn_real q[MDYN_MAX_DOF] = {0};
    mdyn_real qd[MDYN_MAX_DOF] = {0};
    mdyn_real tau[MDYN_MAX_DOF];
    int j;
    (void)state;
    assert_int_equal(mdyn_model_mit_arm3(&m), MDYN_OK);
    assert_int_equal(mdyn_gravity(&m, &d, q, tau), MDYN_OK);
    q[0] = TR(BEYOND);
#if MDYN_SCALAR_IS_FLOATING
    assert_int_equal(mdyn_gravity(&m, &d, q, tau), MDYN_ERR_NONFINITE_RESULT);
    for (j = 0; j < m.n; ++j) assert_true(mdyn_eq(tau[j], MDYN_REAL_C(0.0)));
    assert_int_equal(mdyn_rnea(&m, &d, q, qd, qd, NULL, tau), MDYN_ERR_NONFINITE_RESULT);
    for (j = 0; j < m.n; ++j) assert_true(mdyn_eq(tau[j], MDYN_REAL_C(0.0)));
#else
    /* Fixed point: BEYOND is an angle like any other. Joint 0 turns the
     * arm about the vertical, so the gravity torques equal those at the
     * same angle reduced to [-pi, pi], bit for bit: the sine and cosine
     * of joint 0 only ever multiply the zero components of the vertical
     * gravity. */
    {
        mdyn_real tau_ref[MDYN_MAX_DOF];
        mdyn_real q_ref[MDYN_MAX_DOF] = {MDYN_REAL_C(0.0)};
        q[1] = MDYN_REAL_C(0.6);
        q_ref[1] = q[1];
        q_ref[0] = TR(remainder(TD(q[0]), 2.0 * 3.14159265358979323846));
        assert_int_equal(mdyn_gravity(&m, &d, q, tau), MDYN_OK);
        assert_int_equal(mdyn_gravity(&m, &d, q_ref, tau_ref), MDYN_OK);
        for (j = 0; j < m.n; ++j) {
            assert_true(mdyn_isfinite(tau[j]));
            assert_true(mdyn_eq(tau[j], tau_ref[j]));
        }
        assert_int_equal(mdyn_rnea(&m, &d, q, qd, qd, NULL, tau), MDYN_OK);
    }
#endif
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_in_range_unchanged),
#if MDYN_SCALAR_IS_FLOATING
        cmocka_unit_test(test_beyond_range_is_nan),
#else
        cmocka_unit_test(test_no_range_limit),
#endif
        cmocka_unit_test(test_algorithms_report_it),
    };
    return cmocka_run_group_tests_name("sincos_nolibm", tests, NULL, NULL);
}
