/*
 * model.c - building a model: joints, inertias, payloads, joint parameters.
 * Every function validates before it writes, so a failed call leaves the
 * model unchanged and a model built only through these functions passes
 * mdyn_model_check().
 */
#include "mdyn_internal.h"

/* An unattached joint slot: no inertia, no armature, friction or limits. */
static void joint_reset(mdyn_joint *jt)
{
    static const mdyn_real identity3[9] = {ONE, ZERO, ZERO, ZERO, ONE, ZERO, ZERO, ZERO, ONE};
    int k;
    jt->parent = -1;
    jt->type = MDYN_JOINT_REVOLUTE;
    jt->axis_code = MDYN_AXIS_Z;
    for (k = 0; k < 9; ++k) {
        jt->rot[k] = identity3[k];
    }
    for (k = 0; k < 3; ++k) {
        jt->pos[k] = ZERO;
        jt->axis[k] = (k == 2) ? ONE : ZERO;
        jt->link.com[k] = ZERO;
        jt->payload.com[k] = ZERO;
    }
    jt->link.mass = ZERO;
    jt->payload.mass = ZERO;
    for (k = 0; k < 6; ++k) {
        jt->link.inertia[k] = ZERO;
        jt->payload.inertia[k] = ZERO;
    }
    mdyni_body_from_parts(&jt->link, &jt->payload, &jt->body);
    jt->armature = ZERO;
    jt->viscous = ZERO;
    jt->coulomb = ZERO;
    jt->coulomb_rate = mdyn_recip(MDYN_DEFAULT_COULOMB_VELOCITY);
    jt->q_min = mdyn_neg(MDYN_NO_LIMIT);
    jt->q_max = MDYN_NO_LIMIT;
    jt->qd_max = MDYN_NO_LIMIT;
    jt->tau_max = MDYN_NO_LIMIT;
}

void mdyn_model_init(mdyn_model *m)
{
    int i;
    m->n = 0;
    m->gravity[0] = ZERO;
    m->gravity[1] = ZERO;
    m->gravity[2] = MDYN_REAL_C(-9.81);
    for (i = 0; i < MDYN_MAX_DOF; ++i) {
        joint_reset(&m->joint[i]);
    }
}

int mdyn_model_add_joint(mdyn_model *m, int parent, mdyn_joint_type type, const mdyn_real R[9],
                         const mdyn_real p[3], const mdyn_real axis[3])
{
    mdyn_joint *jt;
    mdyn_real u[3];
    mdyn_real scale;
    int rc;
    int k;
    int idx;
    if ((m == NULL) || (R == NULL) || (p == NULL) || (axis == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((m->n < 0) || (m->n >= MDYN_MAX_DOF)) {
        return MDYN_ERR_TOO_MANY_JOINTS;
    }
    if ((parent < -1) || (parent >= m->n)) {
        return MDYN_ERR_BAD_PARENT;
    }
    if ((type != MDYN_JOINT_REVOLUTE) && (type != MDYN_JOINT_PRISMATIC)) {
        return MDYN_ERR_BAD_JOINT_TYPE;
    }
    if (!mdyni_all_finite(R, 9) || !mdyni_all_finite(p, 3) || !mdyni_all_finite(axis, 3)) {
        return MDYN_ERR_NONFINITE_MODEL;
    }
    rc = mdyni_check_rotation(R);
    if (rc != MDYN_OK) {
        return rc;
    }
    rc = mdyni_check_axis(axis);
    if (rc != MDYN_OK) {
        return rc;
    }

    /* Renormalise so that the stored axis is unit to rounding. */
    scale = mdyn_rsqrt_near_one(v3_dot(axis, axis));
    v3_scale(scale, axis, u);
    for (k = 0; k < 3; ++k) {
        if (mdyn_eq(u[k], ZERO)) {
            u[k] = ZERO; /* no negative zero */
        }
    }
    {
        /* Snap to an exact coordinate axis when the other components are 0. */
        const mdyn_axis_code code = mdyni_classify_axis(u);
        int zeros = 0;
        int big = 0;
        for (k = 0; k < 3; ++k) {
            if (mdyn_eq(u[k], ZERO)) {
                ++zeros;
            } else {
                big = k;
            }
        }
        if ((code == MDYN_AXIS_GENERAL) && (zeros == 2)) {
            u[big] = mdyn_gt(u[big], ZERO) ? ONE : MDYN_REAL_C(-1.0);
        }
    }

    idx = m->n;
    jt = &m->joint[idx];
    joint_reset(jt);
    jt->parent = parent;
    jt->type = type;
    for (k = 0; k < 9; ++k) {
        jt->rot[k] = R[k];
    }
    for (k = 0; k < 3; ++k) {
        jt->pos[k] = p[k];
        jt->axis[k] = u[k];
    }
    jt->axis_code = mdyni_classify_axis(jt->axis);
    m->n = idx + 1;
    return idx;
}

static int joint_ptr(mdyn_model *m, int joint, mdyn_joint **out)
{
    if (m == NULL) {
        return MDYN_ERR_NULL;
    }
    if ((m->n < 0) || (m->n > MDYN_MAX_DOF)) {
        return MDYN_ERR_TOO_MANY_JOINTS;
    }
    if ((joint < 0) || (joint >= m->n)) {
        return MDYN_ERR_BAD_INDEX;
    }
    *out = &m->joint[joint];
    return MDYN_OK;
}

static int set_inertia(mdyn_inertia *dst, mdyn_real mass, const mdyn_real com[3], const mdyn_real inertia[6])
{
    int rc;
    int k;
    if ((com == NULL) || (inertia == NULL)) {
        return MDYN_ERR_NULL;
    }
    rc = mdyni_check_inertia(mass, com, inertia);
    if (rc != MDYN_OK) {
        return rc;
    }
    dst->mass = mass;
    for (k = 0; k < 3; ++k) {
        dst->com[k] = com[k];
    }
    for (k = 0; k < 6; ++k) {
        dst->inertia[k] = inertia[k];
    }
    return MDYN_OK;
}

/* Sets the link's own inertia (payload == 0) or its payload, then the
 * derived body inertia. */
static int set_body_part(mdyn_model *m, int joint, int payload, mdyn_real mass, const mdyn_real com[3],
                         const mdyn_real inertia[6])
{
    mdyn_joint *jt = NULL;
    int rc = joint_ptr(m, joint, &jt);
    if (rc != MDYN_OK) {
        return rc;
    }
    rc = set_inertia(payload ? &jt->payload : &jt->link, mass, com, inertia);
    if (rc != MDYN_OK) {
        return rc;
    }
    mdyni_body_from_parts(&jt->link, &jt->payload, &jt->body);
    return MDYN_OK;
}

int mdyn_model_set_link_inertia(mdyn_model *m, int joint, mdyn_real mass, const mdyn_real com[3],
                                const mdyn_real inertia[6])
{
    return set_body_part(m, joint, 0, mass, com, inertia);
}

int mdyn_model_set_payload(mdyn_model *m, int joint, mdyn_real mass, const mdyn_real com[3],
                           const mdyn_real inertia[6])
{
    return set_body_part(m, joint, 1, mass, com, inertia);
}

/* Expresses (com, inertia) given in frame F in the frame where F is (R, p):
 * com' = p + R com, I' = R I R^T. */
static void inertia_from_frame(const mdyn_real R[9], const mdyn_real p[3], const mdyn_real com[3],
                               const mdyn_real inertia[6], mdyn_real com_out[3], mdyn_real inertia_out[6])
{
    mdyn_real t[3];
    mdyn_real Rt[9];
    int i;
    int j;
    m3_mul_v3(R, com, t);
    v3_add(p, t, com_out);
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            Rt[(3 * i) + j] = R[(3 * j) + i];
        }
    }
    /* I' = R I R^T = (R^T)^T I (R^T) */
    mdyni_sym3_rotate_t(Rt, inertia, inertia_out);
}

static int check_frame(const mdyn_real R[9], const mdyn_real p[3], const mdyn_real com[3],
                       const mdyn_real inertia[6])
{
    int rc;
    if ((R == NULL) || (p == NULL) || (com == NULL) || (inertia == NULL)) {
        return MDYN_ERR_NULL;
    }
    if (!mdyni_all_finite(p, 3)) {
        return MDYN_ERR_NONFINITE_MODEL;
    }
    rc = mdyni_check_rotation(R);
    return rc;
}

int mdyn_model_set_link_inertia_in_frame(mdyn_model *m, int joint, const mdyn_real R[9], const mdyn_real p[3],
                                         mdyn_real mass, const mdyn_real com[3], const mdyn_real inertia[6])
{
    mdyn_joint *jt = NULL;
    mdyn_real c[3];
    mdyn_real I[6];
    int rc = joint_ptr(m, joint, &jt);
    if (rc != MDYN_OK) {
        return rc;
    }
    rc = check_frame(R, p, com, inertia);
    if (rc != MDYN_OK) {
        return rc;
    }
    rc = mdyni_check_inertia(mass, com, inertia);
    if (rc != MDYN_OK) {
        return rc;
    }
    inertia_from_frame(R, p, com, inertia, c, I);
    return mdyn_model_set_link_inertia(m, joint, mass, c, I);
}

int mdyn_model_merge_fixed_body(mdyn_model *m, int parent, const mdyn_real R[9], const mdyn_real p[3],
                                mdyn_real mass, const mdyn_real com[3], const mdyn_real inertia[6])
{
    mdyn_joint *jt = NULL;
    mdyn_real c2[3];
    mdyn_real I2[6];
    mdyn_real c[3];
    mdyn_real I[6];
    mdyn_real total;
    const mdyn_real *c1;
    const mdyn_real *I1;
    mdyn_real m1;
    int rc;
    int k;
    if (m == NULL) {
        return MDYN_ERR_NULL;
    }
    if ((m->n < 0) || (m->n > MDYN_MAX_DOF)) {
        return MDYN_ERR_TOO_MANY_JOINTS;
    }
    if ((parent < -1) || (parent >= m->n)) {
        return MDYN_ERR_BAD_INDEX;
    }
    rc = check_frame(R, p, com, inertia);
    if (rc != MDYN_OK) {
        return rc;
    }
    rc = mdyni_check_inertia(mass, com, inertia);
    if (rc != MDYN_OK) {
        return rc;
    }
    if (parent < 0) {
        return MDYN_OK; /* welded to the fixed base: no dynamics */
    }
    jt = &m->joint[parent];
    inertia_from_frame(R, p, com, inertia, c2, I2);
    m1 = jt->link.mass;
    c1 = jt->link.com;
    I1 = jt->link.inertia;
    total = mdyn_add(m1, mass);
    for (k = 0; k < 3; ++k) {
        c[k] = ZERO;
    }
    if (mdyn_gt(total, ZERO)) {
        const mdyn_real inv = mdyn_recip(total); /* build time only */
        for (k = 0; k < 3; ++k) {
            c[k] = mdyn_mul(inv, mdyn_madd(mdyn_mul(m1, c1[k]), mass, c2[k]));
        }
    }
    {
        /* Parallel-axis shift of both parts to the combined centre of mass. */
        mdyn_real d1[3];
        mdyn_real d2[3];
        mdyn_real dd1;
        mdyn_real dd2;
        v3_sub(c1, c, d1);
        v3_sub(c2, c, d2);
        dd1 = v3_dot(d1, d1);
        dd2 = v3_dot(d2, d2);
        I[0] = mdyn_add(mdyn_madd(I1[0], m1, mdyn_msub(dd1, d1[0], d1[0])),
                        mdyn_madd(I2[0], mass, mdyn_msub(dd2, d2[0], d2[0])));
        I[1] = mdyn_add(mdyn_msub(I1[1], m1, mdyn_mul(d1[0], d1[1])),
                        mdyn_msub(I2[1], mass, mdyn_mul(d2[0], d2[1])));
        I[2] = mdyn_add(mdyn_msub(I1[2], m1, mdyn_mul(d1[0], d1[2])),
                        mdyn_msub(I2[2], mass, mdyn_mul(d2[0], d2[2])));
        I[3] = mdyn_add(mdyn_madd(I1[3], m1, mdyn_msub(dd1, d1[1], d1[1])),
                        mdyn_madd(I2[3], mass, mdyn_msub(dd2, d2[1], d2[1])));
        I[4] = mdyn_add(mdyn_msub(I1[4], m1, mdyn_mul(d1[1], d1[2])),
                        mdyn_msub(I2[4], mass, mdyn_mul(d2[1], d2[2])));
        I[5] = mdyn_add(mdyn_madd(I1[5], m1, mdyn_msub(dd1, d1[2], d1[2])),
                        mdyn_madd(I2[5], mass, mdyn_msub(dd2, d2[2], d2[2])));
    }
    return mdyn_model_set_link_inertia(m, parent, total, c, I);
}

int mdyn_model_set_gravity(mdyn_model *m, const mdyn_real g[3])
{
    if ((m == NULL) || (g == NULL)) {
        return MDYN_ERR_NULL;
    }
    if (!mdyni_all_finite(g, 3)) {
        return MDYN_ERR_NONFINITE_MODEL;
    }
    v3_copy(g, m->gravity);
    return MDYN_OK;
}

int mdyn_model_set_armature(mdyn_model *m, int joint, mdyn_real armature)
{
    mdyn_joint *jt = NULL;
    int rc = joint_ptr(m, joint, &jt);
    if (rc != MDYN_OK) {
        return rc;
    }
    rc = mdyni_check_joint_params(armature, jt->viscous, jt->coulomb, jt->coulomb_rate);
    if (rc != MDYN_OK) {
        return rc;
    }
    jt->armature = armature;
    return MDYN_OK;
}

int mdyn_model_set_friction(mdyn_model *m, int joint, mdyn_real viscous, mdyn_real coulomb,
                            mdyn_real coulomb_velocity)
{
    mdyn_joint *jt = NULL;
    mdyn_real rate;
    int rc = joint_ptr(m, joint, &jt);
    if (rc != MDYN_OK) {
        return rc;
    }
    if (!mdyn_isfinite(coulomb_velocity)) {
        return MDYN_ERR_NONFINITE_MODEL;
    }
    if (!mdyn_gt(coulomb_velocity, ZERO)) {
        return MDYN_ERR_BAD_JOINT_PARAM;
    }
    rate = mdyn_recip(coulomb_velocity); /* set once, so friction needs no division */
    rc = mdyni_check_joint_params(jt->armature, viscous, coulomb, rate);
    if (rc != MDYN_OK) {
        return rc;
    }
    jt->viscous = viscous;
    jt->coulomb = coulomb;
    jt->coulomb_rate = rate;
    return MDYN_OK;
}

int mdyn_model_set_limits(mdyn_model *m, int joint, mdyn_real q_min, mdyn_real q_max, mdyn_real qd_max,
                          mdyn_real tau_max)
{
    mdyn_joint *jt = NULL;
    int rc = joint_ptr(m, joint, &jt);
    if (rc != MDYN_OK) {
        return rc;
    }
    rc = mdyni_check_limits(q_min, q_max, qd_max, tau_max);
    if (rc != MDYN_OK) {
        return rc;
    }
    jt->q_min = q_min;
    jt->q_max = q_max;
    jt->qd_max = qd_max;
    jt->tau_max = tau_max;
    return MDYN_OK;
}

void mdyn_pose_compose(const mdyn_real R1[9], const mdyn_real p1[3], const mdyn_real R2[9],
                       const mdyn_real p2[3], mdyn_real R[9], mdyn_real p[3])
{
    mdyn_real t[3];
    m3_mul_m3(R1, R2, R);
    m3_mul_v3(R1, p2, t);
    v3_add(p1, t, p);
}
