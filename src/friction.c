/*
 * friction.c - viscous plus smoothed Coulomb joint friction. The model keeps
 * the reciprocal of the smoothing velocity, so there is no division here.
 */
#include "mdyn_internal.h"

int mdyn_friction(const mdyn_model *model, const mdyn_real *qd, mdyn_real *tau)
{
    const uint32_t mark = mdyn_overflow_mark();
    int rc = check_model_ptr(model, qd);
    int n;
    int i;
    if (rc != MDYN_OK) {
        return rc;
    }
    if (tau == NULL) {
        return MDYN_ERR_NULL;
    }
    n = model->n;
    if (!mdyni_all_finite(qd, n)) {
        mdyni_zero(tau, n);
        return MDYN_ERR_NONFINITE_QD;
    }
    for (i = 0; i < n; ++i) {
        const mdyn_joint *jt = &model->joint[i];
        mdyn_real t = mdyn_mul(jt->viscous, qd[i]);
        if (mdyn_gt(jt->coulomb, ZERO)) {
            /* s(x) = x (3 - x^2) / 2 inside |x| <= 1: odd, C1 at the edges. */
            const mdyn_real x = mdyn_mul(qd[i], jt->coulomb_rate);
            mdyn_real s;
            if (mdyn_ge(x, ONE)) {
                s = ONE;
            } else if (mdyn_le(x, MDYN_REAL_C(-1.0))) {
                s = MDYN_REAL_C(-1.0);
            } else {
                s = mdyn_half(mdyn_mul(x, mdyn_msub(MDYN_REAL_C(3.0), x, x)));
            }
            t = mdyn_madd(t, jt->coulomb, s);
        }
        tau[i] = t;
    }
    if (result_bad(mark, tau, n) != 0) {
        mdyni_zero(tau, n);
        return MDYN_ERR_NONFINITE_RESULT;
    }
    return MDYN_OK;
}
