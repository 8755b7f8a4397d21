/*
 * coriolis.c - a Coriolis matrix with dM/dt - 2C skew-symmetric.
 *
 * In spatial algebra M = sum_b J_b^T I_b J_b, and with B_b = (v_b x*) I_b
 * the choice C = sum_b J_b^T (I_b dJ_b/dt + B_b J_b) gives both C qd = bias
 * - G and the skew property (dM/dt - 2C = Jdot^T I J - J^T I Jdot
 * + J^T ((v x)^T I - I (v x)) J, a sum of A^T - A terms). Column k of J_b
 * is S_k for every ancestor k of b, and dS_k/dt = v_k x S_k. Summing over
 * bodies, entry (j, k) with k an ancestor of j (or equal) needs only the
 * composite sums over the subtree of the deeper joint d:
 *   C[d][k] = (Ic_d S_d) . Sdot_k + (B_d^T S_d) . S_k
 *   C[k][d] = S_k . (Ic_d Sdot_d + B_d S_d)
 * evaluated by carrying the three wrench-like vectors up the path, as in
 * the composite rigid body algorithm.
 */
#include "mdyn_internal.h"

int mdyn_coriolis_matrix(const mdyn_model *model, mdyn_coriolis_data *data, const mdyn_real *q,
                         const mdyn_real *qd, mdyn_real *C)
{
    const uint32_t mark = mdyn_overflow_mark();
    int rc = check_model_ptr(model, data);
    int n;
    int i;
    int k;
    if (rc != MDYN_OK) {
        return rc;
    }
    if ((q == NULL) || (qd == NULL) || (C == NULL)) {
        return MDYN_ERR_NULL;
    }
    n = model->n;
    rc = mdyni_first_nonfinite(n, q, qd, NULL, NULL, NULL);
    if (rc != MDYN_OK) {
        mdyni_zero(C, n * n);
        return rc;
    }

    /* Forward: body twists; per-body Ic = I and B = (v x*) I. */
    for (i = 0; i < n; ++i) {
        const mdyn_joint *jt = &model->joint[i];
        mdyn_real *v = data->v[i];
        mdyn_real I6[36];
        int c;
        mdyni_joint_xform(jt, q[i], &data->X[i]);
        if (jt->parent < 0) {
            for (k = 0; k < 6; ++k) {
                v[k] = ZERO;
            }
        } else {
            xform_motion(&data->X[i], data->v[jt->parent], v);
        }
        joint_add_subspace(jt, qd[i], v);
        data->Ic[i] = jt->body;
        mdyni_inertia_to_mat6(&jt->body, I6);
        for (c = 0; c < 6; ++c) {
            mdyn_real col[6];
            mdyn_real out[6];
            for (k = 0; k < 6; ++k) {
                col[k] = I6[(6 * k) + c];
                out[k] = ZERO;
            }
            force_cross_add(v, col, out);
            for (k = 0; k < 6; ++k) {
                data->B[i][(6 * k) + c] = out[k];
            }
        }
    }
    mdyni_zero(C, n * n);

    /* Backward: composites are complete when joint i is reached. */
    for (i = n - 1; i >= 0; --i) {
        const mdyn_joint *jt = &model->joint[i];
        mdyn_real S[6];
        mdyn_real Sdot[6];
        mdyn_real F1[6];
        mdyn_real F2[6];
        mdyn_real F3[6];
        mdyn_real t[6];
        mdyn_real Fp[6];
        int j = i;
        joint_subspace(jt, S);
        motion_cross(data->v[i], S, Sdot);
        inertia_mul(&data->Ic[i], S, F1);    /* Ic S   */
        mat6t_mul(data->B[i], S, F2);        /* B^T S  */
        inertia_mul(&data->Ic[i], Sdot, F3); /* Ic Sdot + B S */
        mat6_mul(data->B[i], S, t);
        for (k = 0; k < 6; ++k) {
            F3[k] = mdyn_add(F3[k], t[k]);
        }
        C[(i * n) + i] = joint_project(jt, F3);
        while (model->joint[j].parent >= 0) {
            const mdyn_joint *jp;
            mdyn_real Sj[6];
            mdyn_real Sdotj[6];
            const mdyn_xform *X = &data->X[j];
            xform_force(X, F1, Fp);
            v6_copy(Fp, F1);
            xform_force(X, F2, Fp);
            v6_copy(Fp, F2);
            xform_force(X, F3, Fp);
            v6_copy(Fp, F3);
            j = model->joint[j].parent;
            jp = &model->joint[j];
            joint_subspace(jp, Sj);
            motion_cross(data->v[j], Sj, Sdotj);
            {
                mdyn_real cij = ZERO;
                for (k = 0; k < 6; ++k) {
                    cij = mdyn_madd(mdyn_madd(cij, F1[k], Sdotj[k]), F2[k], Sj[k]);
                }
                C[(i * n) + j] = cij;
            }
            C[(j * n) + i] = joint_project(jp, F3);
        }
        if (jt->parent >= 0) {
            mdyni_inertia_to_parent_add(&data->X[i], &data->Ic[i], &data->Ic[jt->parent]);
            mdyni_mat6_to_parent_add(&data->X[i], data->B[i], data->B[jt->parent]);
        }
    }
    if (result_bad(mark, C, n * n) != 0) {
        mdyni_zero(C, n * n);
        return MDYN_ERR_NONFINITE_RESULT;
    }
    return MDYN_OK;
}
