/*
 * test_scalar.c - the scalar layer: mdyn_sincos against libm over the range
 * joint angles take and beyond, and the near-one reciprocal square root.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "test_util.h"

#if MDYN_SCALAR_IS_DOUBLE
/* 2 ulp of a value of magnitude <= 1, measured as an absolute error. */
#define SINCOS_TOL (4.5e-16)
#define RANGE 1.0e6
#else
#define SINCOS_TOL (2.5e-7)
#define RANGE 1.0e3
#endif

static void check_angle(double x, double *worst)
{
    mdyn_real s, c;
    double es, ec;
    mdyn_sincos(TR(x), &s, &c);
    /* Reference: libm in double at the angle actually passed. */
    es = fabs(TD(s) - sin(TD(TR(x))));
    ec = fabs(TD(c) - cos(TD(TR(x))));
    if (es > *worst) *worst = es;
    if (ec > *worst) *worst = ec;
    if (es > SINCOS_TOL || ec > SINCOS_TOL)
        fail_msg("sincos(%.17g): sin err %.3g, cos err %.3g", x, es, ec);
}

static void test_sincos_joint_range(void **state)
{
    double worst = 0.0;
    int i;
    (void)state;
    tu_seed(11);
    for (i = 0; i < 200000; ++i) check_angle(tu_uniform(-10.0, 10.0), &worst);
    /* Quadrant boundaries, where the reduction changes k. */
    for (i = -64; i <= 64; ++i) {
        double b = i * 0.78539816339744830962;
        check_angle(b, &worst);
        check_angle(nextafter(b, 1e9), &worst);
        check_angle(nextafter(b, -1e9), &worst);
    }
    check_angle(0.0, &worst);
    check_angle(-0.0, &worst);
    check_angle(1e-300, &worst);
    print_message("sincos |x| <= 10: worst abs error %.3g\n", worst);
}

static void test_sincos_large(void **state)
{
    double worst = 0.0;
    int i;
    (void)state;
    tu_seed(12);
    for (i = 0; i < 100000; ++i) check_angle(tu_uniform(-RANGE, RANGE), &worst);
    /* Beyond the reduction range libm takes over. */
    check_angle(RANGE * 3.0, &worst);
    check_angle(-RANGE * 7.5, &worst);
    print_message("sincos |x| <= %g: worst abs error %.3g\n", RANGE, worst);
}

static void test_sincos_nonfinite(void **state)
{
    mdyn_real s, c;
    (void)state;
    mdyn_sincos(tu_nan(), &s, &c);
    assert_true(isnan(TD(s)) && isnan(TD(c)));
    mdyn_sincos(tu_inf(), &s, &c);
    assert_true(isnan(TD(s)) && isnan(TD(c)));
}

static void test_rsqrt_near_one(void **state)
{
    int i;
    (void)state;
    for (i = -100; i <= 100; ++i) {
        double x = 1.0 + i * 1e-7;
        double y = TD(mdyn_rsqrt_near_one(TR(x)));
        double ref = 1.0 / sqrt(TD(TR(x)));
        /* Two Newton steps from 1 leave only rounding: a few ulp. */
        assert_true(fabs(y - ref) <= (MDYN_SCALAR_IS_DOUBLE ? 4e-16 : 2.4e-7));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sincos_joint_range),
        cmocka_unit_test(test_sincos_large),
        cmocka_unit_test(test_sincos_nonfinite),
        cmocka_unit_test(test_rsqrt_near_one),
    };
    return cmocka_run_group_tests_name("scalar", tests, NULL, NULL);
}
