/*
 * step.c - one simulation step under constant torques, with joint friction.
 */
#include "mdyn_internal.h"

/* qdd = FD(q, qd, tau - F(qd), fext) */
static int accel(const mdyn_model *model, mdyn_fd_data *data, const mdyn_real *q, const mdyn_real *qd,
                 const mdyn_real *tau, const mdyn_real *fext, mdyn_real *qdd)
{
    mdyn_real net[MDYN_MAX_DOF];
    const int n = model->n;
    int i;
    int rc = mdyn_friction(model, qd, net);
    if (rc != MDYN_OK) {
        return rc;
    }
    for (i = 0; i < n; ++i) {
        /* a non-finite tau passes unchanged: in fixed point, rail - friction would be finite */
        net[i] = mdyn_isfinite(tau[i]) ? mdyn_sub(tau[i], net[i]) : tau[i];
    }
    return mdyn_forward_dynamics(model, data, q, qd, net, fext, qdd);
}

/* Symplectic Euler: qd' = qd + dt qdd(q, qd), q' = q + dt qd'. */
static int euler_step(const mdyn_model *model, mdyn_fd_data *data, mdyn_real dt, const mdyn_real *q,
                      const mdyn_real *qd, const mdyn_real *tau, const mdyn_real *fext, mdyn_real *qn,
                      mdyn_real *qdn)
{
    mdyn_real qdd[MDYN_MAX_DOF];
    int rc = accel(model, data, q, qd, tau, fext, qdd);
    if (rc == MDYN_OK) {
        int i;
        for (i = 0; i < model->n; ++i) {
            qdn[i] = mdyn_madd(qd[i], dt, qdd[i]);
            qn[i] = mdyn_madd(q[i], dt, qdn[i]);
        }
    }
    return rc;
}

/* Classical RK4 on x = (q, qd), x' = (qd, qdd); kq[s], kv[s] are the slopes
 * of stage s. */
static int rk4_step(const mdyn_model *model, mdyn_fd_data *data, mdyn_real dt, const mdyn_real *q,
                    const mdyn_real *qd, const mdyn_real *tau, const mdyn_real *fext, mdyn_real *qn,
                    mdyn_real *qdn)
{
    static const mdyn_real stage_frac[4] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.5), MDYN_REAL_C(0.5),
                                            MDYN_REAL_C(1.0)};
    mdyn_real kq[4][MDYN_MAX_DOF];
    mdyn_real kv[4][MDYN_MAX_DOF];
    mdyn_real qs[MDYN_MAX_DOF];
    mdyn_real vs[MDYN_MAX_DOF];
    const mdyn_real sixth = mdyn_mul(dt, MDYN_REAL_C(0.16666666666666666));
    int rc = MDYN_OK;
    int s;
    int i;
    for (s = 0; (s < 4) && (rc == MDYN_OK); ++s) {
        const mdyn_real h = mdyn_mul(stage_frac[s], dt);
        const int prev = (s == 0) ? 0 : (s - 1); /* stage 0 uses h = 0 */
        for (i = 0; i < model->n; ++i) {
            qs[i] = (s == 0) ? q[i] : mdyn_madd(q[i], h, kq[prev][i]);
            vs[i] = (s == 0) ? qd[i] : mdyn_madd(qd[i], h, kv[prev][i]);
            kq[s][i] = vs[i];
        }
        rc = accel(model, data, qs, vs, tau, fext, kv[s]);
    }
    if (rc == MDYN_OK) {
        for (i = 0; i < model->n; ++i) {
            const mdyn_real dq = mdyn_add(mdyn_add(kq[0][i], kq[3][i]),
                                          mdyn_mul(MDYN_REAL_C(2.0), mdyn_add(kq[1][i], kq[2][i])));
            const mdyn_real dv = mdyn_add(mdyn_add(kv[0][i], kv[3][i]),
                                          mdyn_mul(MDYN_REAL_C(2.0), mdyn_add(kv[1][i], kv[2][i])));
            qn[i] = mdyn_madd(q[i], sixth, dq);
            qdn[i] = mdyn_madd(qd[i], sixth, dv);
        }
    }
    return rc;
}

int mdyn_step(const mdyn_model *model, mdyn_fd_data *data, mdyn_integrator method, mdyn_real dt, mdyn_real *q,
              mdyn_real *qd, const mdyn_real *tau, const mdyn_real *fext)
{
    const uint32_t mark = mdyn_overflow_mark();
    mdyn_real qn[MDYN_MAX_DOF];
    mdyn_real qdn[MDYN_MAX_DOF];
    int rc = check_model_ptr(model, data);
    if (rc != MDYN_OK) {
        return rc;
    }
    if ((q == NULL) || (qd == NULL) || (tau == NULL)) {
        return MDYN_ERR_NULL;
    }
    if (!mdyn_isfinite(dt)) {
        return MDYN_ERR_NONFINITE_ARG;
    }
    if (!mdyn_gt(dt, ZERO)) {
        return MDYN_ERR_BAD_ARG;
    }
    if (method == MDYN_STEP_SEMI_IMPLICIT_EULER) {
        rc = euler_step(model, data, dt, q, qd, tau, fext, qn, qdn);
    } else if (method == MDYN_STEP_RK4) {
        rc = rk4_step(model, data, dt, q, qd, tau, fext, qn, qdn);
    } else {
        rc = MDYN_ERR_BAD_ARG;
    }
    if ((rc == MDYN_OK) && ((result_bad(mark, qn, model->n) != 0) || !mdyni_all_finite(qdn, model->n))) {
        rc = MDYN_ERR_NONFINITE_RESULT;
    }
    if (rc == MDYN_OK) {
        int i;
        for (i = 0; i < model->n; ++i) {
            q[i] = qn[i];
            qd[i] = qdn[i];
        }
    }
    return rc;
}
