/*
 * bias.c - C(q, qd) qd + G(q): the Newton-Euler recursion with qdd = 0.
 */
#include "mdyn_internal.h"

int mdyn_bias(const mdyn_model *model, mdyn_data *data, const mdyn_real *q, const mdyn_real *qd,
              mdyn_real *tau)
{
    const uint32_t mark = mdyn_overflow_mark();
    int rc = check_model_ptr(model, data);
    int n;
    if (rc != MDYN_OK) {
        return rc;
    }
    if ((q == NULL) || (qd == NULL) || (tau == NULL)) {
        return MDYN_ERR_NULL;
    }
    n = model->n;
    rc = mdyni_first_nonfinite(n, q, qd, NULL, NULL, NULL);
    if (rc == MDYN_OK) {
        mdyni_rnea_core(model, data, q, qd, NULL, NULL, tau);
        if (result_bad(mark, tau, n) != 0) {
            rc = MDYN_ERR_NONFINITE_RESULT;
        }
    }
    if (rc != MDYN_OK) {
        mdyni_zero(tau, n);
    }
    return rc;
}
