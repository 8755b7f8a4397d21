/*
 * fk.c - forward kinematics of one link, visiting only its path.
 */
#include "mdyn_internal.h"

int mdyni_path_to_root(const mdyn_model *model, int link, int path[MDYN_MAX_DOF])
{
    int len = 0;
    int j = link;
    while (j >= 0) {
        path[len] = j;
        ++len;
        j = model->joint[j].parent;
    }
    return len;
}

void mdyni_pose_step(const mdyn_xform *X, mdyn_real R[9], mdyn_real p[3])
{
    /* (R, p) <- (R, p) * (E^T, r): p += R r, R = R E^T */
    mdyn_real Rn[9];
    mdyn_real d[3];
    int i;
    int j;
    m3_mul_v3(R, X->pos, d);
    v3_add(p, d, p);
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            Rn[(3 * i) + j] =
                mdyn_dot3(R[3 * i], X->rot[3 * j], R[(3 * i) + 1], X->rot[(3 * j) + 1], R[(3 * i) + 2], X->rot[(3 * j) + 2]);
        }
    }
    for (i = 0; i < 9; ++i) {
        R[i] = Rn[i];
    }
}

int mdyn_fk(const mdyn_model *model, mdyn_data *data, const mdyn_real *q, int link, mdyn_real R[9],
            mdyn_real p[3])
{
    const uint32_t mark = mdyn_overflow_mark();
    int rc = check_model_ptr(model, data);
    int path[MDYN_MAX_DOF];
    int len;
    int k;
    if (rc != MDYN_OK) {
        return rc;
    }
    if ((q == NULL) || (R == NULL) || (p == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((link < 0) || (link >= model->n)) {
        return MDYN_ERR_BAD_INDEX;
    }
    if (!mdyni_all_finite(q, model->n)) {
        return MDYN_ERR_NONFINITE_Q;
    }
    for (k = 0; k < 9; ++k) {
        R[k] = ((k % 4) == 0) ? ONE : ZERO;
    }
    p[0] = ZERO;
    p[1] = ZERO;
    p[2] = ZERO;
    len = mdyni_path_to_root(model, link, path);
    for (k = len - 1; k >= 0; --k) {
        const int j = path[k];
        mdyni_joint_xform(&model->joint[j], q[j], &data->X[j]);
        mdyni_pose_step(&data->X[j], R, p);
    }
    if ((result_bad(mark, R, 9) != 0) || !mdyni_all_finite(p, 3)) {
        return MDYN_ERR_NONFINITE_RESULT;
    }
    return MDYN_OK;
}
