/*
 * energy.c - kinetic and potential energy.
 *
 * Kinetic: sum_i 1/2 v_i . (I_i v_i) + 1/2 armature_i qd_i^2.
 * Potential: -sum_i m_i g . c_i, computed without world poses: with g_i the
 * gravity vector in link i's frame (g_i = E_i g_parent) and s_i = g . o_i
 * for the link origin o_i (s_i = s_parent + g_parent . r_i), the body's term
 * is -(m_i s_i + g_i . h_i).
 */
#include "mdyn_internal.h"

int mdyn_energy(const mdyn_model *model, mdyn_data *data, const mdyn_real *q, const mdyn_real *qd,
                mdyn_real *kinetic, mdyn_real *potential)
{
    const uint32_t mark = mdyn_overflow_mark();
    int rc = check_model_ptr(model, data);
    int n;
    mdyn_real ke = ZERO;
    mdyn_real pe = ZERO;
    if (rc != MDYN_OK) {
        return rc;
    }
    if ((q == NULL) || (qd == NULL)) {
        return MDYN_ERR_NULL;
    }
    n = model->n;
    rc = mdyni_first_nonfinite(n, q, qd, NULL, NULL, NULL);

    if (rc == MDYN_OK) {
        int i;
        int k;
        for (i = 0; i < n; ++i) {
            const mdyn_joint *jt = &model->joint[i];
            const mdyn_xform *X = &data->X[i];
            mdyn_real *v = data->v[i];
            mdyn_real *g = data->a[i]; /* [0..2] gravity in link frame, [3] s_i */
            const mdyn_real *g_parent = (jt->parent < 0) ? model->gravity : data->a[jt->parent];
            const mdyn_real s_parent = (jt->parent < 0) ? ZERO : data->a[jt->parent][3];
            mdyn_real Iv[6];
            mdyni_joint_xform(jt, q[i], &data->X[i]);
            if (jt->parent < 0) {
                for (k = 0; k < 6; ++k) {
                    v[k] = ZERO;
                }
            } else {
                xform_motion(X, data->v[jt->parent], v);
            }
            joint_add_subspace(jt, qd[i], v);
            g[3] = mdyn_add(s_parent, v3_dot(g_parent, X->pos));
            m3_mul_v3(X->rot, g_parent, g);
            inertia_mul(&jt->body, v, Iv);
            {
                mdyn_real vIv = ZERO;
                for (k = 0; k < 6; ++k) {
                    vIv = mdyn_madd(vIv, v[k], Iv[k]);
                }
                vIv = mdyn_madd(vIv, jt->armature, mdyn_mul(qd[i], qd[i]));
                ke = mdyn_add(ke, mdyn_half(vIv));
            }
            pe = mdyn_sub(pe, mdyn_add(mdyn_mul(jt->body.mass, g[3]), v3_dot(g, jt->body.h)));
        }
        if ((mdyn_overflow_since(mark) != 0) || !mdyn_isfinite(ke) || !mdyn_isfinite(pe)) {
            rc = MDYN_ERR_NONFINITE_RESULT;
        }
    }
    if (rc != MDYN_OK) {
        ke = ZERO;
        pe = ZERO;
    }
    if (kinetic != NULL) {
        *kinetic = ke;
    }
    if (potential != NULL) {
        *potential = pe;
    }
    return rc;
}
