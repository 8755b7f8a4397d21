/*
 * test_sincos_nolibm.c - the build option MDYN_SINCOS_LIBM 0 (firmware that
 * links no libm): mdyn_sincos is compiled here with it (this program's own
 * copy replaces the library's, and the library's algorithms call it), so
 * that within the reduction range it gives the same values as the default
 * build, beyond it NaN, and the algorithms then report
 * MDYN_ERR_NONFINITE_RESULT with their outputs zeroed instead of a torque.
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
#else
#define BEYOND 2.0e3
#define TOL 2.4e-7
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

static void test_beyond_range_is_nan(void **state)
{
    mdyn_real s;
    mdyn_real c;
    (void)state;
    mdyn_sincos(TR(BEYOND), &s, &c);
    assert_true(isnan(s) && isnan(c));
    mdyn_sincos(TR(-BEYOND), &s, &c);
    assert_true(isnan(s) && isnan(c));
    mdyn_sincos(tu_inf(), &s, &c);
    assert_true(isnan(s) && isnan(c));
}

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
    assert_int_equal(mdyn_gravity(&m, &d, q, tau), MDYN_ERR_NONFINITE_RESULT);
    for (j = 0; j < m.n; ++j) assert_true(tau[j] == MDYN_REAL_C(0.0));
    assert_int_equal(mdyn_rnea(&m, &d, q, qd, qd, NULL, tau), MDYN_ERR_NONFINITE_RESULT);
    for (j = 0; j < m.n; ++j) assert_true(tau[j] == MDYN_REAL_C(0.0));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_in_range_unchanged),
        cmocka_unit_test(test_beyond_range_is_nan),
        cmocka_unit_test(test_algorithms_report_it),
    };
    return cmocka_run_group_tests_name("sincos_nolibm", tests, NULL, NULL);
}
