/*
 * gravity.c - G(q) on its own path.
 *
 * With qd = qdd = 0 every link accelerates at -g, the same physical vector,
 * so the forward pass only rotates one 3-vector per joint (a_i = E_i a_p).
 * The wrench of a whole subtree about joint i's origin is then
 * (M a_i, H x a_i), where M is the subtree's mass and H its first mass
 * moment in frame i. The backward pass carries (M, H), four numbers, instead
 * of a 6-D wrench: H_parent += E_i^T H_i + M_i r_i.
 *
 * The joint rotations E_i are never formed: a vector is rotated by the
 * constant placement R0 and then by the joint angle, in one coordinate plane
 * for a coordinate axis (4 multiplications, the common case) or by
 * Rodrigues' formula for a general one, and a placement that is a signed
 * permutation costs no multiplication (joint_to_child, mdyn_internal.h).
 */
#include "mdyn_internal.h"

/* The torque (force) of joint jt from its subtree's mass and moment mh =
 * (M, H) and the link-frame gravity acceleration a: e . (H x a) about a
 * revolute axis e, M (e . a) along a prismatic one. */
static mdyn_real joint_torque(const mdyn_joint *jt, const mdyn_real mh[4], const mdyn_real a[3])
{
    mdyn_real t;
    if ((jt->type == MDYN_JOINT_REVOLUTE) && (jt->axis_code != MDYN_AXIS_GENERAL)) {
        /* +-e_k . (H x a): one component of the cross product, the same
         * expression as v3_cross's (the sign by swapping the terms). */
        const unsigned char *plane = mdyni_axis_plane[jt->axis_code];
        const mdyn_real *h = &mh[1];
        const int ka = plane[1];
        const int kb = plane[2];
        t = (jt->axis_code < MDYN_AXIS_NEG_X) ? mdyn_dot2n(h[ka], a[kb], h[kb], a[ka])
                                               : mdyn_dot2n(h[kb], a[ka], h[ka], a[kb]);
    } else if (jt->type == MDYN_JOINT_REVOLUTE) {
        mdyn_real c[3];
        v3_cross(&mh[1], a, c);
        t = v3_dot(jt->axis, c);
    } else {
        t = mdyn_mul(mh[0], v3_dot(jt->axis, a));
    }
    return t;
}

/* acc += h + M r, skipping the products with a zero offset (most joint
 * origins have one or two zero coordinates; a product costs ~40
 * instructions on a Cortex-M0). h + M 0 is h in every build. */
static void moment_to_parent_add(const mdyn_real h[3], mdyn_real mass, const mdyn_real r[3], mdyn_real acc[3])
{
    int k;
    for (k = 0; k < 3; ++k) {
        const mdyn_real hk = mdyn_eq(r[k], ZERO) ? h[k] : mdyn_madd(h[k], mass, r[k]);
        acc[k] = mdyn_add(acc[k], hk);
    }
}

int mdyn_gravity(const mdyn_model *model, mdyn_data *data, const mdyn_real *q, mdyn_real *tau)
{
    const uint32_t mark = mdyn_overflow_mark();
    int rc = check_model_ptr(model, data);
    axis_map map[MDYN_MAX_DOF]; /* the fast joints' transforms */
    int n;
    int i;
    if (rc != MDYN_OK) {
        return rc;
    }
    if ((q == NULL) || (tau == NULL)) {
        return MDYN_ERR_NULL;
    }
    n = model->n;
    if (!mdyni_all_finite(q, n)) {
        mdyni_zero(tau, n);
        return MDYN_ERR_NONFINITE_Q;
    }

    /* Forward: link-frame gravity acceleration a_i (data->a[i][0..2]) and
     * the body's own mass and first moment (data->f[i][0], f[i][1..3]).
     * data->v[i] keeps the transform's coefficients: the axis_map's for a
     * fast joint, else (sin, cos) of the signed angle. */
    for (i = 0; i < n; ++i) {
        const mdyn_joint *jt = &model->joint[i];
        mdyn_real *a = data->a[i];
        mdyn_real *mh = data->f[i];
        mdyn_real *sc = data->v[i];
        mdyn_real g[3];
        placement pl;
        const mdyn_real *a_parent = data->a[(jt->parent < 0) ? 0 : jt->parent];
        if (jt->parent < 0) {
            v3_neg(model->gravity, g);
            a_parent = g;
        }
        sc[0] = ZERO;
        sc[1] = ONE;
        if (jt->type == MDYN_JOINT_REVOLUTE) {
            mdyn_sincos(q[i], &sc[0], &sc[1]);
            if ((jt->axis_code >= MDYN_AXIS_NEG_X) && (jt->axis_code <= MDYN_AXIS_NEG_Z)) {
                sc[0] = mdyn_neg(sc[0]);
            }
        }
        axis_map_of(jt, &map[i]);
        if (map[i].fast != 0U) {
            axis_map_coef(&map[i], sc[0], sc[1], sc);
            axis_to_child(&map[i], sc, a_parent, a);
        } else {
            placement_of(jt->rot, &pl);
            joint_to_child(jt, &pl, sc[0], sc[1], a_parent, a);
        }
        mh[0] = jt->body.mass;
        v3_copy(jt->body.h, &mh[1]);
    }
    /* Backward: subtree mass and moment, torque about/along the axis. */
    for (i = n - 1; i >= 0; --i) {
        const mdyn_joint *jt = &model->joint[i];
        const mdyn_real *mh = data->f[i];
        const mdyn_real *a = data->a[i];
        tau[i] = joint_torque(jt, mh, a);
        if (jt->parent >= 0) {
            mdyn_real *acc = data->f[jt->parent];
            mdyn_real h[3];
            mdyn_real r[3];
            v3_copy(jt->pos, r);
            if (map[i].fast != 0U) {
                axis_to_parent(&map[i], data->v[i], &mh[1], h);
            } else {
                /* the rare joints: the placement's test once more */
                placement pl;
                placement_of(jt->rot, &pl);
                joint_to_parent(jt, &pl, data->v[i][0], data->v[i][1], &mh[1], h);
                if (jt->type == MDYN_JOINT_PRISMATIC) {
                    /* r = p0 + q R0 axis */
                    mdyn_real d[3];
                    place(jt->rot, &pl, jt->axis, d);
                    v3_axpy(jt->pos, q[i], d, r);
                }
            }
            acc[0] = mdyn_add(acc[0], mh[0]);
            moment_to_parent_add(h, mh[0], r, &acc[1]);
        }
    }
    if (result_bad(mark, tau, n) != 0) {
        mdyni_zero(tau, n);
        return MDYN_ERR_NONFINITE_RESULT;
    }
    return MDYN_OK;
}
