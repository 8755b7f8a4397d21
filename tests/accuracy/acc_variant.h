/*
 * acc_variant.h - one scalar build of the library behind a double-only
 * interface, so that tests/accuracy/accuracy.c can hold a float and a
 * fixed-point build next to the double reference in one program (the
 * symbols of each build carry its settings, see mdyn_config.h).
 * ACC_VARIANT(name) names the functions of the build compiled in.
 */
#ifndef ACC_VARIANT_H
#define ACC_VARIANT_H

#define ACC_PASTE_(a, b) a##_##b
#define ACC_PASTE(a, b) ACC_PASTE_(a, b)
/* Names of the build compiled in (MDYN_SCALAR float or fixed). */
#ifdef MDYN_SCALAR_IS_FIXED
#if MDYN_SCALAR_IS_FIXED
#define ACC_N(name) ACC_PASTE(name, fixed)
#else
#define ACC_N(name) ACC_PASTE(name, float)
#endif
#endif

/* Declares the interface of the build `tag` (float or fixed). */
#define ACC_DECLARE(tag)                                                                              \
    /* Selects bundled robot `robot` (index as mdyn_model_name), as the const table converted from   \
     * the double build (from_table != 0) or built by the build's own builder; 0 or an mdyn code. */ \
    int ACC_PASTE(acc_select, tag)(int robot, int from_table);                                      \
    /* tau = G(q), and tau = RNEA(q, qd, qdd); 0 or the mdyn error code. */                          \
    int ACC_PASTE(acc_gravity, tag)(const double *q, double *tau);                                  \
    int ACC_PASTE(acc_rnea, tag)(const double *q, const double *qd, const double *qdd, double *tau)

ACC_DECLARE(float);
ACC_DECLARE(fixed);

#endif /* ACC_VARIANT_H */
