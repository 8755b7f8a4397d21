/*
 * rnea.c - inverse dynamics by the recursive Newton-Euler algorithm
 * (Featherstone, "Rigid Body Dynamics Algorithms", 2008, ch. 5), in link
 * coordinates with gravity folded in as a base acceleration.
 */
#include "mdyn_internal.h"

void mdyni_rnea_core(const mdyn_model *model, mdyn_data *data, const mdyn_real *q, const mdyn_real *qd,
                    const mdyn_real *qdd, const mdyn_real *fext, mdyn_real *tau)
{
    const int n = model->n;
    int i;

    /* Forward pass: velocities, accelerations and the net body wrenches. */
    for (i = 0; i < n; ++i) {
        const mdyn_joint *jt = &model->joint[i];
        const mdyn_xform *X = &data->X[i];
        mdyn_real *v = data->v[i];
        mdyn_real *a = data->a[i];
        mdyn_real *f = data->f[i];
        mdyn_real t[3];
        mdyn_real Iv[6];
        mdyni_joint_xform(jt, q[i], &data->X[i]);
        if (jt->parent < 0) {
            /* Base at rest, accelerating upwards at -g. */
            mdyn_real g[3];
            v3_scale(MDYN_REAL_C(-1.0), model->gravity, g);
            v[0] = ZERO;
            v[1] = ZERO;
            v[2] = ZERO;
            v[3] = ZERO;
            v[4] = ZERO;
            v[5] = ZERO;
            m3_mul_v3(X->rot, g, a);
            a[3] = ZERO;
            a[4] = ZERO;
            a[5] = ZERO;
        } else {
            xform_motion(X, data->v[jt->parent], v);
            xform_motion(X, data->a[jt->parent], a);
        }
        /* a += v x (S qd), before v takes its own joint's rate (S x S = 0). */
        v3_scale(qd[i], jt->axis, t);
        if (jt->type == MDYN_JOINT_REVOLUTE) {
            v3_cross_add(v, t, a);         /* lin: v_lin x w_j */
            v3_cross_add(&v[3], t, &a[3]); /* ang: w x w_j */
        } else {
            v3_cross_add(&v[3], t, a); /* lin: w x v_j */
        }
        joint_add_subspace(jt, qd[i], v);
        if (qdd != NULL) {
            joint_add_subspace(jt, qdd[i], a);
        }

        inertia_mul(&jt->body, a, f);
        inertia_mul(&jt->body, v, Iv);
        force_cross_add(v, Iv, f);
        if (fext != NULL) {
            int k;
            for (k = 0; k < 6; ++k) {
                f[k] = mdyn_sub(f[k], fext[(6 * i) + k]);
            }
        }
    }

    /* Backward pass: project on the joint axes and hand wrenches to parents. */
    for (i = n - 1; i >= 0; --i) {
        const mdyn_joint *jt = &model->joint[i];
        mdyn_real t = joint_project(jt, data->f[i]);
        if (qdd != NULL) {
            t = mdyn_madd(t, jt->armature, qdd[i]);
        }
        tau[i] = t;
        if (jt->parent >= 0) {
            xform_force_add(&data->X[i], data->f[i], data->f[jt->parent]);
        }
    }
}

int mdyn_rnea(const mdyn_model *model, mdyn_data *data, const mdyn_real *q, const mdyn_real *qd,
              const mdyn_real *qdd, const mdyn_real *fext, mdyn_real *tau)
{
    const uint32_t mark = mdyn_overflow_mark();
    int rc = check_model_ptr(model, data);
    int n;
    if (rc != MDYN_OK) {
        return rc;
    }
    if ((q == NULL) || (qd == NULL) || (qdd == NULL) || (tau == NULL)) {
        return MDYN_ERR_NULL;
    }
    n = model->n;
    rc = mdyni_first_nonfinite(n, q, qd, qdd, NULL, fext);
    if (rc == MDYN_OK) {
        mdyni_rnea_core(model, data, q, qd, qdd, fext, tau);
        if (result_bad(mark, tau, n) != 0) {
            rc = MDYN_ERR_NONFINITE_RESULT;
        }
    }
    if (rc != MDYN_OK) {
        mdyni_zero(tau, n);
    }
    return rc;
}
