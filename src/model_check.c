/*
 * model_check.c - validation of model parameters, shared by the builder
 * functions and mdyn_model_check().
 */
#include "mdyn_internal.h"

int mdyni_check_rotation(const mdyn_real R[9])
{
    /* R^T R = 1 within MDYN_CHECK_TOL, and det R = +1 (not a reflection). */
    int i;
    int j;
    mdyn_real det;
    if (!mdyni_all_finite(R, 9)) {
        return MDYN_ERR_NONFINITE_MODEL;
    }
    for (i = 0; i < 3; ++i) {
        for (j = i; j < 3; ++j) {
            mdyn_real d = mdyn_madd(mdyn_madd(mdyn_mul(R[i], R[j]), R[3 + i], R[3 + j]), R[6 + i], R[6 + j]);
            if (i == j) {
                d = mdyn_sub(d, ONE);
            }
            if (mdyn_gt(mdyn_abs(d), MDYN_CHECK_TOL)) {
                return MDYN_ERR_BAD_ROTATION;
            }
        }
    }
    det = mdyn_madd(mdyn_madd(mdyn_mul(R[0], mdyn_msub(mdyn_mul(R[4], R[8]), R[5], R[7])), R[1],
                              mdyn_msub(mdyn_mul(R[5], R[6]), R[3], R[8])),
                    R[2], mdyn_msub(mdyn_mul(R[3], R[7]), R[4], R[6]));
    if (mdyn_lt(det, ZERO)) {
        return MDYN_ERR_BAD_ROTATION;
    }
    return MDYN_OK;
}

mdyn_axis_code mdyni_classify_axis(const mdyn_real axis[3])
{
    static const mdyn_axis_code positive[3] = {MDYN_AXIS_X, MDYN_AXIS_Y, MDYN_AXIS_Z};
    static const mdyn_axis_code negative[3] = {MDYN_AXIS_NEG_X, MDYN_AXIS_NEG_Y, MDYN_AXIS_NEG_Z};
    int k;
    for (k = 0; k < 3; ++k) {
        const mdyn_real o1 = axis[(k + 1) % 3];
        const mdyn_real o2 = axis[(k + 2) % 3];
        if (mdyn_eq(o1, ZERO) && mdyn_eq(o2, ZERO)) {
            if (mdyn_eq(axis[k], ONE)) {
                return positive[k];
            }
            if (mdyn_eq(axis[k], MDYN_REAL_C(-1.0))) {
                return negative[k];
            }
        }
    }
    return MDYN_AXIS_GENERAL;
}

int mdyni_check_axis(const mdyn_real axis[3])
{
    if (!mdyni_all_finite(axis, 3)) {
        return MDYN_ERR_NONFINITE_MODEL;
    }
    if (mdyn_gt(mdyn_abs(mdyn_sub(v3_dot(axis, axis), ONE)), MDYN_AXIS_TOL)) {
        return MDYN_ERR_BAD_AXIS;
    }
    return MDYN_OK;
}

/* All principal minors of the symmetric S (packed) >= -tol * scale^k. In
 * fixed point S is first divided by its scale: the minors of a small
 * inertia (1e-2 kg m^2 has a determinant of 1e-6, below one step) would
 * otherwise round to zero and accept anything. */
static int sym3_is_psd(const mdyn_real S_in[6], mdyn_real scale_in)
{
#if MDYN_SCALAR_IS_FIXED
    mdyn_real S[6];
    const mdyn_real scale = mdyn_gt(scale_in, ZERO) ? ONE : ZERO;
    int k;
    for (k = 0; k < 6; ++k) {
        S[k] = mdyn_gt(scale_in, ZERO) ? mdyn_div(S_in[k], scale_in) : S_in[k];
    }
    /* Normalised, an inertia of 1e-2 kg m^2 carries a few steps of
     * rounding per component (0.1 % of its scale once rotated into another
     * frame): a thin rod on the triangle bound must still pass. */
    const mdyn_real tol = mdyn_mul(MDYN_REAL_C(2e-3), scale);
#else
    const mdyn_real *S = S_in;
    const mdyn_real scale = scale_in;
    const mdyn_real tol = mdyn_mul(MDYN_CHECK_TOL, scale);
#endif
    const mdyn_real tol2 = mdyn_mul(tol, scale);
    const mdyn_real tol3 = mdyn_mul(tol2, scale);
    const mdyn_real xx = S[0];
    const mdyn_real xy = S[1];
    const mdyn_real xz = S[2];
    const mdyn_real yy = S[3];
    const mdyn_real yz = S[4];
    const mdyn_real zz = S[5];
    mdyn_real det;
    if (mdyn_lt(xx, mdyn_neg(tol)) || mdyn_lt(yy, mdyn_neg(tol)) || mdyn_lt(zz, mdyn_neg(tol))) {
        return 0;
    }
    if (mdyn_lt(mdyn_msub(mdyn_mul(xx, yy), xy, xy), mdyn_neg(tol2))) {
        return 0;
    }
    if (mdyn_lt(mdyn_msub(mdyn_mul(xx, zz), xz, xz), mdyn_neg(tol2))) {
        return 0;
    }
    if (mdyn_lt(mdyn_msub(mdyn_mul(yy, zz), yz, yz), mdyn_neg(tol2))) {
        return 0;
    }
    det = mdyn_madd(
        mdyn_msub(mdyn_mul(xx, mdyn_msub(mdyn_mul(yy, zz), yz, yz)), xy, mdyn_msub(mdyn_mul(xy, zz), yz, xz)),
        xz, mdyn_msub(mdyn_mul(xy, yz), yy, xz));
    return mdyn_ge(det, mdyn_neg(tol3));
}

int mdyni_check_inertia(mdyn_real mass, const mdyn_real com[3], const mdyn_real inertia[6])
{
    mdyn_real tr;
    mdyn_real half_tr;
    mdyn_real sigma[6];
    if (!mdyn_isfinite(mass) || !mdyni_all_finite(com, 3) || !mdyni_all_finite(inertia, 6)) {
        return MDYN_ERR_NONFINITE_MODEL;
    }
    if (mdyn_lt(mass, ZERO)) {
        return MDYN_ERR_NEGATIVE_MASS;
    }
    tr = mdyn_add(mdyn_add(inertia[0], inertia[3]), inertia[5]);
    if (!sym3_is_psd(inertia, mdyn_abs(tr))) {
        return MDYN_ERR_INERTIA_NOT_PSD;
    }
    /* Triangle inequality of the principal moments <=> the second-moment
     * matrix tr(I)/2 1 - I is positive semi-definite (frame independent). */
    half_tr = mdyn_half(tr);
    sigma[0] = mdyn_sub(half_tr, inertia[0]);
    sigma[1] = mdyn_neg(inertia[1]);
    sigma[2] = mdyn_neg(inertia[2]);
    sigma[3] = mdyn_sub(half_tr, inertia[3]);
    sigma[4] = mdyn_neg(inertia[4]);
    sigma[5] = mdyn_sub(half_tr, inertia[5]);
    if (!sym3_is_psd(sigma, tr)) {
        return MDYN_ERR_INERTIA_TRIANGLE;
    }
    return MDYN_OK;
}

void mdyni_body_from_parts(const mdyn_inertia *link, const mdyn_inertia *payload, mdyn_body_inertia *body)
{
    const mdyn_inertia *part[2];
    int p;
    int k;
    part[0] = link;
    part[1] = payload;
    body->mass = ZERO;
    for (k = 0; k < 3; ++k) {
        body->h[k] = ZERO;
    }
    for (k = 0; k < 6; ++k) {
        body->inertia_o[k] = ZERO;
    }
    for (p = 0; p < 2; ++p) {
        /* About the joint origin: Ic + m (|c|^2 1 - c c^T). */
        const mdyn_real m = part[p]->mass;
        const mdyn_real *c = part[p]->com;
        const mdyn_real cc = v3_dot(c, c);
        body->mass = mdyn_add(body->mass, m);
        for (k = 0; k < 3; ++k) {
            body->h[k] = mdyn_madd(body->h[k], m, c[k]);
        }
        body->inertia_o[0] =
            mdyn_add(body->inertia_o[0], mdyn_madd(part[p]->inertia[0], m, mdyn_msub(cc, c[0], c[0])));
        body->inertia_o[1] =
            mdyn_add(body->inertia_o[1], mdyn_msub(part[p]->inertia[1], m, mdyn_mul(c[0], c[1])));
        body->inertia_o[2] =
            mdyn_add(body->inertia_o[2], mdyn_msub(part[p]->inertia[2], m, mdyn_mul(c[0], c[2])));
        body->inertia_o[3] =
            mdyn_add(body->inertia_o[3], mdyn_madd(part[p]->inertia[3], m, mdyn_msub(cc, c[1], c[1])));
        body->inertia_o[4] =
            mdyn_add(body->inertia_o[4], mdyn_msub(part[p]->inertia[4], m, mdyn_mul(c[1], c[2])));
        body->inertia_o[5] =
            mdyn_add(body->inertia_o[5], mdyn_madd(part[p]->inertia[5], m, mdyn_msub(cc, c[2], c[2])));
    }
}

static int close_to(mdyn_real a, mdyn_real b)
{
    return mdyn_le(mdyn_abs(mdyn_sub(a, b)), mdyn_mul(MDYN_CHECK_TOL, mdyn_add(ONE, mdyn_abs(b))));
}

static int joint_all_finite(const mdyn_joint *jt)
{
    const mdyn_inertia *parts[2];
    int p;
    parts[0] = &jt->link;
    parts[1] = &jt->payload;
    if (!mdyni_all_finite(jt->rot, 9) || !mdyni_all_finite(jt->pos, 3) || !mdyni_all_finite(jt->axis, 3)) {
        return 0;
    }
    for (p = 0; p < 2; ++p) {
        if (!mdyn_isfinite(parts[p]->mass) || !mdyni_all_finite(parts[p]->com, 3) ||
            !mdyni_all_finite(parts[p]->inertia, 6)) {
            return 0;
        }
    }
    if (!mdyn_isfinite(jt->body.mass) || !mdyni_all_finite(jt->body.h, 3) ||
        !mdyni_all_finite(jt->body.inertia_o, 6)) {
        return 0;
    }
    {
        const mdyn_real rest[7] = {jt->armature, jt->viscous, jt->coulomb, jt->coulomb_rate,
                                   jt->q_min,    jt->q_max,   jt->qd_max};
        if (!mdyni_all_finite(rest, 7) || !mdyn_isfinite(jt->tau_max)) {
            return 0;
        }
    }
    return 1;
}

int mdyni_check_joint_params(mdyn_real armature, mdyn_real viscous, mdyn_real coulomb, mdyn_real coulomb_rate)
{
    if (!mdyn_isfinite(armature) || !mdyn_isfinite(viscous) || !mdyn_isfinite(coulomb) ||
        !mdyn_isfinite(coulomb_rate)) {
        return MDYN_ERR_NONFINITE_MODEL;
    }
    if (mdyn_lt(armature, ZERO) || mdyn_lt(viscous, ZERO) || mdyn_lt(coulomb, ZERO) || !mdyn_gt(coulomb_rate, ZERO)) {
        return MDYN_ERR_BAD_JOINT_PARAM;
    }
    return MDYN_OK;
}

int mdyni_check_limits(mdyn_real q_min, mdyn_real q_max, mdyn_real qd_max, mdyn_real tau_max)
{
    if (!mdyn_isfinite(q_min) || !mdyn_isfinite(q_max) || !mdyn_isfinite(qd_max) || !mdyn_isfinite(tau_max)) {
        return MDYN_ERR_NONFINITE_MODEL;
    }
    if (mdyn_gt(q_min, q_max) || mdyn_lt(qd_max, ZERO) || mdyn_lt(tau_max, ZERO)) {
        return MDYN_ERR_BAD_LIMITS;
    }
    return MDYN_OK;
}

/* MDYN_OK if the derived axis code and body inertia match the parameters. */
static int check_derived(const mdyn_joint *jt)
{
    mdyn_body_inertia body;
    int rc = MDYN_OK;
    int k;
    mdyni_body_from_parts(&jt->link, &jt->payload, &body);
    if ((jt->axis_code != mdyni_classify_axis(jt->axis)) || !close_to(jt->body.mass, body.mass)) {
        rc = MDYN_ERR_STALE_MODEL;
    }
    for (k = 0; k < 3; ++k) {
        if (!close_to(jt->body.h[k], body.h[k])) {
            rc = MDYN_ERR_STALE_MODEL;
        }
    }
    for (k = 0; k < 6; ++k) {
        if (!close_to(jt->body.inertia_o[k], body.inertia_o[k])) {
            rc = MDYN_ERR_STALE_MODEL;
        }
    }
    return rc;
}

/* The checks of one joint, in the order documented for mdyn_model_check. */
static int check_joint(const mdyn_joint *jt, int index)
{
    int rc = MDYN_OK;
    if (!joint_all_finite(jt)) {
        rc = MDYN_ERR_NONFINITE_MODEL;
    } else if ((jt->parent < -1) || (jt->parent >= index)) {
        rc = MDYN_ERR_BAD_PARENT;
    } else if ((jt->type != MDYN_JOINT_REVOLUTE) && (jt->type != MDYN_JOINT_PRISMATIC)) {
        rc = MDYN_ERR_BAD_JOINT_TYPE;
    } else {
        rc = mdyni_check_rotation(jt->rot);
    }
    if (rc == MDYN_OK) {
        rc = mdyni_check_axis(jt->axis);
    }
    if (rc == MDYN_OK) {
        rc = mdyni_check_inertia(jt->link.mass, jt->link.com, jt->link.inertia);
    }
    if (rc == MDYN_OK) {
        rc = mdyni_check_inertia(jt->payload.mass, jt->payload.com, jt->payload.inertia);
    }
    if (rc == MDYN_OK) {
        rc = mdyni_check_joint_params(jt->armature, jt->viscous, jt->coulomb, jt->coulomb_rate);
    }
    if (rc == MDYN_OK) {
        rc = mdyni_check_limits(jt->q_min, jt->q_max, jt->qd_max, jt->tau_max);
    }
    if (rc == MDYN_OK) {
        rc = check_derived(jt);
    }
    return rc;
}

int mdyn_model_check(const mdyn_model *m)
{
    int rc = MDYN_OK;
    int i;
    if (m == NULL) {
        return MDYN_ERR_NULL;
    }
    if ((m->n < 0) || (m->n > MDYN_MAX_DOF)) {
        return MDYN_ERR_TOO_MANY_JOINTS;
    }
    if (!mdyni_all_finite(m->gravity, 3)) {
        return MDYN_ERR_NONFINITE_MODEL;
    }
    for (i = 0; (i < m->n) && (rc == MDYN_OK); ++i) {
        rc = check_joint(&m->joint[i], i);
    }
    return rc;
}
