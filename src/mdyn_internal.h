/*
 * mdyn_internal.h - helpers shared by the algorithm sources: 3-vectors,
 * 3x3 matrices, spatial (6D) operations and the per-joint transform. Not
 * installed. All arithmetic goes through the scalar layer. Functions shared
 * between sources carry the internal prefix mdyni_ (the public API is
 * mdyn_); everything else is static.
 *
 * Notation: a twist m = (lin, ang) = (m[0..2], m[3..5]); a wrench
 * f = (force, moment) = (f[0..2], f[3..5]). X = (E, r) maps parent
 * coordinates to child coordinates: E rotates parent -> child and r is the
 * child origin in the parent frame, so that for a twist
 *   ang_c = E ang_p,  lin_c = E (lin_p - r x ang_p)
 * and for a wrench going the other way (child -> parent, X^T)
 *   force_p = E^T force_c,  moment_p = E^T moment_c + r x force_p.
 */
#ifndef MDYN_INTERNAL_H
#define MDYN_INTERNAL_H

#include <stddef.h>

#include "mdyn/mdyn.h"

/* The internal symbols carry the build's settings like the public ones
 * (mdyn_config.h), so that libraries of two builds - a double reference and
 * a fixed-point one - link into one host program (tests/accuracy). */
#define mdyni_all_finite MDYN_CORE_API(mdyni_all_finite)
#define mdyni_axis_plane MDYN_CORE_API(mdyni_axis_plane)
#define mdyni_body_from_parts MDYN_CORE_API(mdyni_body_from_parts)
#define mdyni_check_axis MDYN_CORE_API(mdyni_check_axis)
#define mdyni_check_inertia MDYN_CORE_API(mdyni_check_inertia)
#define mdyni_check_joint_params MDYN_CORE_API(mdyni_check_joint_params)
#define mdyni_check_limits MDYN_CORE_API(mdyni_check_limits)
#define mdyni_check_rotation MDYN_CORE_API(mdyni_check_rotation)
#define mdyni_classify_axis MDYN_CORE_API(mdyni_classify_axis)
#define mdyni_first_nonfinite MDYN_CORE_API(mdyni_first_nonfinite)
#define mdyni_inertia_to_mat6 MDYN_CORE_API(mdyni_inertia_to_mat6)
#define mdyni_inertia_to_parent_add MDYN_CORE_API(mdyni_inertia_to_parent_add)
#define mdyni_joint_xform MDYN_CORE_API(mdyni_joint_xform)
#define mdyni_mat6_to_parent_add MDYN_CORE_API(mdyni_mat6_to_parent_add)
#define mdyni_path_to_root MDYN_CORE_API(mdyni_path_to_root)
#define mdyni_pose_step MDYN_CORE_API(mdyni_pose_step)
#define mdyni_rnea_core MDYN_CORE_API(mdyni_rnea_core)
#define mdyni_sym3_rotate_t MDYN_CORE_API(mdyni_sym3_rotate_t)
#define mdyni_sym6_to_parent_add MDYN_CORE_API(mdyni_sym6_to_parent_add)
#define mdyni_zero MDYN_CORE_API(mdyni_zero)

#define ZERO MDYN_REAL_C(0.0)
#define ONE MDYN_REAL_C(1.0)

/* ---- 3-vectors and 3x3 matrices (row-major) ---------------------------- */

static inline mdyn_real v3_dot(const mdyn_real a[3], const mdyn_real b[3])
{
    return mdyn_dot3(a[0], b[0], a[1], b[1], a[2], b[2]);
}

/* out = a x b; out may alias a or b. */
static inline void v3_cross(const mdyn_real a[3], const mdyn_real b[3], mdyn_real out[3])
{
    const mdyn_real x = mdyn_dot2n(a[1], b[2], a[2], b[1]);
    const mdyn_real y = mdyn_dot2n(a[2], b[0], a[0], b[2]);
    const mdyn_real z = mdyn_dot2n(a[0], b[1], a[1], b[0]);
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

/* out += a x b; out must not alias a or b. */
static inline void v3_cross_add(const mdyn_real a[3], const mdyn_real b[3], mdyn_real out[3])
{
    out[0] = mdyn_add_dot2n(out[0], a[1], b[2], a[2], b[1]);
    out[1] = mdyn_add_dot2n(out[1], a[2], b[0], a[0], b[2]);
    out[2] = mdyn_add_dot2n(out[2], a[0], b[1], a[1], b[0]);
}

static inline void v3_copy(const mdyn_real a[3], mdyn_real out[3])
{
    out[0] = a[0];
    out[1] = a[1];
    out[2] = a[2];
}

static inline void v3_add(const mdyn_real a[3], const mdyn_real b[3], mdyn_real out[3])
{
    out[0] = mdyn_add(a[0], b[0]);
    out[1] = mdyn_add(a[1], b[1]);
    out[2] = mdyn_add(a[2], b[2]);
}

static inline void v3_sub(const mdyn_real a[3], const mdyn_real b[3], mdyn_real out[3])
{
    out[0] = mdyn_sub(a[0], b[0]);
    out[1] = mdyn_sub(a[1], b[1]);
    out[2] = mdyn_sub(a[2], b[2]);
}

/* out = a + s b */
static inline void v3_axpy(const mdyn_real a[3], mdyn_real s, const mdyn_real b[3], mdyn_real out[3])
{
    out[0] = mdyn_madd(a[0], s, b[0]);
    out[1] = mdyn_madd(a[1], s, b[1]);
    out[2] = mdyn_madd(a[2], s, b[2]);
}

static inline void v3_scale(mdyn_real s, const mdyn_real a[3], mdyn_real out[3])
{
    out[0] = mdyn_mul(s, a[0]);
    out[1] = mdyn_mul(s, a[1]);
    out[2] = mdyn_mul(s, a[2]);
}

/* out = E a; out must not alias a. */
static inline void m3_mul_v3(const mdyn_real E[9], const mdyn_real a[3], mdyn_real out[3])
{
    out[0] = mdyn_dot3(E[0], a[0], E[1], a[1], E[2], a[2]);
    out[1] = mdyn_dot3(E[3], a[0], E[4], a[1], E[5], a[2]);
    out[2] = mdyn_dot3(E[6], a[0], E[7], a[1], E[8], a[2]);
}

/* out = E^T a; out must not alias a. */
static inline void m3t_mul_v3(const mdyn_real E[9], const mdyn_real a[3], mdyn_real out[3])
{
    out[0] = mdyn_dot3(E[0], a[0], E[3], a[1], E[6], a[2]);
    out[1] = mdyn_dot3(E[1], a[0], E[4], a[1], E[7], a[2]);
    out[2] = mdyn_dot3(E[2], a[0], E[5], a[1], E[8], a[2]);
}

/* out = A B (3x3); out must not alias A or B. */
static inline void m3_mul_m3(const mdyn_real A[9], const mdyn_real B[9], mdyn_real out[9])
{
    int i;
    int j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            out[(3 * i) + j] = mdyn_dot3(A[3 * i], B[j], A[(3 * i) + 1], B[3 + j], A[(3 * i) + 2], B[6 + j]);
        }
    }
}

/* Symmetric 3x3 in URDF order {xx, xy, xz, yy, yz, zz} times a vector. */
static inline void sym3_mul_v3(const mdyn_real S[6], const mdyn_real a[3], mdyn_real out[3])
{
    out[0] = mdyn_dot3(S[0], a[0], S[1], a[1], S[2], a[2]);
    out[1] = mdyn_dot3(S[1], a[0], S[3], a[1], S[4], a[2]);
    out[2] = mdyn_dot3(S[2], a[0], S[4], a[1], S[5], a[2]);
}

/* ---- Joint transform ---------------------------------------------------- */

/* For a coordinate axis code: the axis index k and the indices (a, b) of the
 * rotation plane, (k, a, b) cyclic. A table, because % 3 on the hot path
 * costs more than the rotation itself. */
extern const unsigned char mdyni_axis_plane[6][3]; /* defined in spatial.c */

/*
 * X = (E, r) of joint j at position qj: E = (R0 Rj(qj))^T, r = p0 (revolute)
 * or p0 + R0 axis qj (prismatic). One sin/cos for a revolute joint; 12
 * multiplications for a coordinate axis, 45 for a general one.
 */
void mdyni_joint_xform(const mdyn_joint *jt, mdyn_real qj, mdyn_xform *X);

/* Twist transform parent -> child: out = X m. out must not alias m. */
static inline void xform_motion(const mdyn_xform *X, const mdyn_real m[6], mdyn_real out[6])
{
    mdyn_real t[3];
    m3_mul_v3(X->rot, &m[3], &out[3]);
    v3_cross(X->pos, &m[3], t);
    v3_sub(m, t, t);
    m3_mul_v3(X->rot, t, out);
}

/* Wrench transform child -> parent, accumulated: acc += X^T f. */
static inline void xform_force_add(const mdyn_xform *X, const mdyn_real f[6], mdyn_real acc[6])
{
    mdyn_real fp[3];
    mdyn_real np[3];
    m3t_mul_v3(X->rot, f, fp);
    m3t_mul_v3(X->rot, &f[3], np);
    v3_cross_add(X->pos, fp, np);
    v3_add(acc, fp, acc);
    v3_add(&acc[3], np, &acc[3]);
}

/* Wrench transform child -> parent: out = X^T f. out must not alias f. */
static inline void xform_force(const mdyn_xform *X, const mdyn_real f[6], mdyn_real out[6])
{
    m3t_mul_v3(X->rot, f, out);
    m3t_mul_v3(X->rot, &f[3], &out[3]);
    v3_cross_add(X->pos, out, &out[3]);
}

/* ---- Spatial algebra ----------------------------------------------------- */

static inline void v6_copy(const mdyn_real a[6], mdyn_real out[6])
{
    int k;
    for (k = 0; k < 6; ++k) {
        out[k] = a[k];
    }
}

/* out = A x for a row-major 6x6 A. out must not alias x. */
static inline void mat6_mul(const mdyn_real A[36], const mdyn_real x[6], mdyn_real out[6])
{
    int i;
    int k;
    for (i = 0; i < 6; ++i) {
        mdyn_real acc = ZERO;
        for (k = 0; k < 6; ++k) {
            acc = mdyn_madd(acc, A[(6 * i) + k], x[k]);
        }
        out[i] = acc;
    }
}

/* out = A^T x. out must not alias x. */
static inline void mat6t_mul(const mdyn_real A[36], const mdyn_real x[6], mdyn_real out[6])
{
    int i;
    int k;
    for (i = 0; i < 6; ++i) {
        mdyn_real acc = ZERO;
        for (k = 0; k < 6; ++k) {
            acc = mdyn_madd(acc, A[(6 * k) + i], x[k]);
        }
        out[i] = acc;
    }
}

/* out = E^T S E for a symmetric S (packed ixx ixy ixz iyy iyz izz); out
 * packed. Defined in spatial.c. */
void mdyni_sym3_rotate_t(const mdyn_real E[9], const mdyn_real S[6], mdyn_real out[6]);

/* Twist cross twist: out = v x m (out must not alias). */
static inline void motion_cross(const mdyn_real v[6], const mdyn_real m[6], mdyn_real out[6])
{
    v3_cross(&v[3], m, out);
    v3_cross_add(v, &m[3], out);
    v3_cross(&v[3], &m[3], &out[3]);
}

/* Twist cross wrench, accumulated: acc += v x* f. */
static inline void force_cross_add(const mdyn_real v[6], const mdyn_real f[6], mdyn_real acc[6])
{
    v3_cross_add(&v[3], f, acc);
    v3_cross_add(&v[3], &f[3], &acc[3]);
    v3_cross_add(v, f, &acc[3]);
}

/* Body spatial inertia times twist: out = I m, with I = (mass, h, Io):
 * force = mass lin - h x ang, moment = Io ang + h x lin. */
static inline void inertia_mul(const mdyn_body_inertia *I, const mdyn_real m[6], mdyn_real out[6])
{
    mdyn_real t[3];
    v3_cross(I->h, &m[3], t);
    out[0] = mdyn_sub(mdyn_mul(I->mass, m[0]), t[0]);
    out[1] = mdyn_sub(mdyn_mul(I->mass, m[1]), t[1]);
    out[2] = mdyn_sub(mdyn_mul(I->mass, m[2]), t[2]);
    sym3_mul_v3(I->inertia_o, &m[3], &out[3]);
    v3_cross_add(I->h, m, &out[3]);
}

/* Joint motion subspace S as a twist (revolute: (0, axis); prismatic: (axis, 0)). */
static inline void joint_subspace(const mdyn_joint *jt, mdyn_real S[6])
{
    int off = 0; /* revolute: angular half of the twist */
    if (jt->type == MDYN_JOINT_REVOLUTE) {
        off = 3;
    }
    int k;
    for (k = 0; k < 6; ++k) {
        S[k] = ZERO;
    }
    S[off] = jt->axis[0];
    S[off + 1] = jt->axis[1];
    S[off + 2] = jt->axis[2];
}

/* S^T f for joint jt. */
static inline mdyn_real joint_project(const mdyn_joint *jt, const mdyn_real f[6])
{
    return v3_dot(jt->axis, (jt->type == MDYN_JOINT_REVOLUTE) ? &f[3] : f);
}

/* out += s * S (adds a multiple of the joint's motion subspace). */
static inline void joint_add_subspace(const mdyn_joint *jt, mdyn_real s, mdyn_real out[6])
{
    mdyn_real *dst = (jt->type == MDYN_JOINT_REVOLUTE) ? &out[3] : out;
    v3_axpy(dst, s, jt->axis, dst);
}

/* Transforms a body inertia from the child frame to the parent frame and
 * adds it: acc += X^T I X. */
void mdyni_inertia_to_parent_add(const mdyn_xform *X, const mdyn_body_inertia *I, mdyn_body_inertia *acc);

/* Full 6x6 spatial matrix (force <- motion, row-major, [lin; ang] blocks)
 * transformed to the parent frame and added: acc += X^T A X. */
void mdyni_mat6_to_parent_add(const mdyn_xform *X, const mdyn_real A[36], mdyn_real acc[36]);

/* The same for a symmetric A (an articulated inertia), about half the work. */
void mdyni_sym6_to_parent_add(const mdyn_xform *X, const mdyn_real A[36], mdyn_real acc[36]);

/* 6x6 form of a body inertia. */
void mdyni_inertia_to_mat6(const mdyn_body_inertia *I, mdyn_real A[36]);

/* RNEA without argument checks; qdd == NULL means zero acceleration and no
 * armature term, fext == NULL no external wrenches. Defined in rnea.c. */
void mdyni_rnea_core(const mdyn_model *model, mdyn_data *data, const mdyn_real *q, const mdyn_real *qd,
                    const mdyn_real *qdd, const mdyn_real *fext, mdyn_real *tau);

/* Fills path[] with link, its parent, ... up to the root joint; returns the
 * length. Defined in fk.c. */
int mdyni_path_to_root(const mdyn_model *model, int link, int path[MDYN_MAX_DOF]);

/* (R, p) <- (R, p) * X^-1: from the pose of a parent frame in the base to
 * that of the child frame. Defined in fk.c. */
void mdyni_pose_step(const mdyn_xform *X, mdyn_real R[9], mdyn_real p[3]);

/* ---- Model validation (model_check.c) ----------------------------------- */

/* MDYN_OK, MDYN_ERR_NONFINITE_MODEL or MDYN_ERR_BAD_ROTATION. */
int mdyni_check_rotation(const mdyn_real R[9]);
/* MDYN_OK, MDYN_ERR_NONFINITE_MODEL or MDYN_ERR_BAD_AXIS. */
int mdyni_check_axis(const mdyn_real axis[3]);
mdyn_axis_code mdyni_classify_axis(const mdyn_real axis[3]);
/* MDYN_OK, _NONFINITE_MODEL, _NEGATIVE_MASS, _INERTIA_NOT_PSD, _INERTIA_TRIANGLE. */
int mdyni_check_inertia(mdyn_real mass, const mdyn_real com[3], const mdyn_real inertia[6]);
int mdyni_check_joint_params(mdyn_real armature, mdyn_real viscous, mdyn_real coulomb, mdyn_real coulomb_rate);
int mdyni_check_limits(mdyn_real q_min, mdyn_real q_max, mdyn_real qd_max, mdyn_real tau_max);
/* Derived body inertia (about the joint origin) of link + payload. */
void mdyni_body_from_parts(const mdyn_inertia *link, const mdyn_inertia *payload, mdyn_body_inertia *body);

/* ---- Argument checks ----------------------------------------------------- */

/* 1 if every one of x[0..n-1] is finite. */
int mdyni_all_finite(const mdyn_real *x, int n);

/* 1 if a result x[0..n-1] must be refused: not finite, or something
 * saturated since mark (fixed point; mdyn_overflow_mark). */
static inline int result_bad(uint32_t mark, const mdyn_real *x, int n)
{
    return ((mdyn_overflow_since(mark) != 0) || (mdyni_all_finite(x, n) == 0)) ? 1 : 0;
}

/* Common prologue: MDYN_ERR_NULL / MDYN_ERR_TOO_MANY_JOINTS or MDYN_OK. */
static inline int check_model_ptr(const mdyn_model *model, const void *data)
{
    if ((model == NULL) || (data == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((model->n < 0) || (model->n > MDYN_MAX_DOF)) {
        return MDYN_ERR_TOO_MANY_JOINTS;
    }
    return MDYN_OK;
}

/* The code of the first non-finite input among the non-NULL arrays (q, qd,
 * qdd, tau: n reals; fext: 6n), checked in that order; MDYN_OK if none. */
int mdyni_first_nonfinite(int n, const mdyn_real *q, const mdyn_real *qd, const mdyn_real *qdd,
                         const mdyn_real *tau, const mdyn_real *fext);

/* Zeroes out[0..n-1] (torque outputs on error). */
void mdyni_zero(mdyn_real *out, int n);

#endif /* MDYN_INTERNAL_H */
