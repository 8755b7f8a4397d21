/*
 * jacobian.c - geometric Jacobian of a point on a link, in the base frame.
 *
 * Walking the path from the base, each joint contributes its world axis a
 * (angular rows, revolute) and, for the linear rows, a x (p - o) with o the
 * joint origin. p is known only at the end of the walk, so the linear rows
 * first hold -a x o and receive a x p afterwards.
 */
#include "mdyn_internal.h"

int mdyn_jacobian(const mdyn_model *model, mdyn_data *data, const mdyn_real *q, int link,
                  const mdyn_real point[3], mdyn_real *J)
{
    const uint32_t mark = mdyn_overflow_mark();
    int rc = check_model_ptr(model, data);
    int path[MDYN_MAX_DOF];
    mdyn_real R[9];
    mdyn_real o[3];
    mdyn_real pw[3];
    int n;
    int len;
    int k;
    int r;
    if (rc != MDYN_OK) {
        return rc;
    }
    if ((q == NULL) || (point == NULL) || (J == NULL)) {
        return MDYN_ERR_NULL;
    }
    n = model->n;
    if ((link < 0) || (link >= n)) {
        return MDYN_ERR_BAD_INDEX;
    }
    if (!mdyni_all_finite(q, n)) {
        rc = MDYN_ERR_NONFINITE_Q;
    } else if (!mdyni_all_finite(point, 3)) {
        rc = MDYN_ERR_NONFINITE_ARG;
    }
    mdyni_zero(J, 6 * n);
    if (rc != MDYN_OK) {
        return rc;
    }

    for (k = 0; k < 9; ++k) {
        R[k] = ((k % 4) == 0) ? ONE : ZERO;
    }
    o[0] = ZERO;
    o[1] = ZERO;
    o[2] = ZERO;
    len = mdyni_path_to_root(model, link, path);
    for (k = len - 1; k >= 0; --k) {
        const int j = path[k];
        const mdyn_joint *jt = &model->joint[j];
        mdyn_real a[3];
        mdyni_joint_xform(jt, q[j], &data->X[j]);
        mdyni_pose_step(&data->X[j], R, o);
        m3_mul_v3(R, jt->axis, a);
        if (jt->type == MDYN_JOINT_REVOLUTE) {
            mdyn_real ao[3];
            v3_cross(a, o, ao);
            for (r = 0; r < 3; ++r) {
                J[(r * n) + j] = mdyn_neg(ao[r]);
                J[((3 + r) * n) + j] = a[r];
            }
        } else {
            for (r = 0; r < 3; ++r) {
                J[(r * n) + j] = a[r];
            }
        }
    }
    m3_mul_v3(R, point, pw);
    v3_add(pw, o, pw);
    for (k = 0; k < len; ++k) {
        const int j = path[k];
        if (model->joint[j].type == MDYN_JOINT_REVOLUTE) {
            const mdyn_real a[3] = {J[(3 * n) + j], J[(4 * n) + j], J[(5 * n) + j]};
            mdyn_real ap[3];
            v3_cross(a, pw, ap);
            for (r = 0; r < 3; ++r) {
                J[(r * n) + j] = mdyn_add(J[(r * n) + j], ap[r]);
            }
        }
    }
    if (result_bad(mark, J, 6 * n) != 0) {
        mdyni_zero(J, 6 * n);
        return MDYN_ERR_NONFINITE_RESULT;
    }
    return MDYN_OK;
}
