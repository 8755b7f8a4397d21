/*
 * model_frames.c - roll-pitch-yaw and Denavit-Hartenberg helpers. They call
 * sin/cos, but only while a model is built.
 */
#include "mdyn_internal.h"

int mdyn_rpy_to_matrix(mdyn_real roll, mdyn_real pitch, mdyn_real yaw, mdyn_real R[9])
{
    mdyn_real sr;
    mdyn_real cr;
    mdyn_real sp;
    mdyn_real cp;
    mdyn_real sy;
    mdyn_real cy;
    if (R == NULL) {
        return MDYN_ERR_NULL;
    }
    if (!mdyn_isfinite(roll) || !mdyn_isfinite(pitch) || !mdyn_isfinite(yaw)) {
        return MDYN_ERR_NONFINITE_ARG;
    }
    mdyn_sincos(roll, &sr, &cr);
    mdyn_sincos(pitch, &sp, &cp);
    mdyn_sincos(yaw, &sy, &cy);
    /* Rz(yaw) Ry(pitch) Rx(roll) */
    R[0] = mdyn_mul(cy, cp);
    R[1] = mdyn_msub(mdyn_mul(mdyn_mul(cy, sp), sr), sy, cr);
    R[2] = mdyn_madd(mdyn_mul(mdyn_mul(cy, sp), cr), sy, sr);
    R[3] = mdyn_mul(sy, cp);
    R[4] = mdyn_madd(mdyn_mul(mdyn_mul(sy, sp), sr), cy, cr);
    R[5] = mdyn_msub(mdyn_mul(mdyn_mul(sy, sp), cr), cy, sr);
    R[6] = mdyn_neg(sp);
    R[7] = mdyn_mul(cp, sr);
    R[8] = mdyn_mul(cp, cr);
    return MDYN_OK;
}

/* R = Rx(alpha) Rz(theta) */
static void rx_rz(mdyn_real alpha, mdyn_real theta, mdyn_real R[9])
{
    mdyn_real sa;
    mdyn_real ca;
    mdyn_real st;
    mdyn_real ct;
    mdyn_sincos(alpha, &sa, &ca);
    mdyn_sincos(theta, &st, &ct);
    R[0] = ct;
    R[1] = mdyn_neg(st);
    R[2] = ZERO;
    R[3] = mdyn_mul(ca, st);
    R[4] = mdyn_mul(ca, ct);
    R[5] = mdyn_neg(sa);
    R[6] = mdyn_mul(sa, st);
    R[7] = mdyn_mul(sa, ct);
    R[8] = ca;
}

static int row_valid(const mdyn_dh_row *row)
{
    if ((row->type != MDYN_JOINT_REVOLUTE) && (row->type != MDYN_JOINT_PRISMATIC)) {
        return MDYN_ERR_BAD_JOINT_TYPE;
    }
    if (!mdyn_isfinite(row->a) || !mdyn_isfinite(row->alpha) || !mdyn_isfinite(row->d) ||
        !mdyn_isfinite(row->theta)) {
        return MDYN_ERR_NONFINITE_ARG;
    }
    return MDYN_OK;
}

/* Standard DH, the part after the joint motion: Tz(d) Tx(a) Rx(alpha) for a
 * revolute row, Tx(a) Rx(alpha) for a prismatic one (d is then the motion's
 * offset and belongs before it). */
static void dh_standard_post(const mdyn_dh_row *row, mdyn_real R[9], mdyn_real p[3])
{
    rx_rz(row->alpha, ZERO, R);
    p[0] = row->a;
    p[1] = ZERO;
    p[2] = (row->type == MDYN_JOINT_REVOLUTE) ? row->d : ZERO;
}

int mdyn_dh_link_frame(mdyn_dh_convention conv, const mdyn_dh_row *row, mdyn_real R[9], mdyn_real p[3])
{
    int rc;
    if ((row == NULL) || (R == NULL) || (p == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((conv != MDYN_DH_STANDARD) && (conv != MDYN_DH_MODIFIED)) {
        return MDYN_ERR_BAD_ARG;
    }
    rc = row_valid(row);
    if (rc != MDYN_OK) {
        return rc;
    }
    if (conv == MDYN_DH_MODIFIED) {
        int k;
        for (k = 0; k < 9; ++k) {
            R[k] = ((k % 4) == 0) ? ONE : ZERO;
        }
        p[0] = ZERO;
        p[1] = ZERO;
        p[2] = ZERO;
    } else {
        dh_standard_post(row, R, p);
    }
    return MDYN_OK;
}

/* Placement of the joint built from rows[i] in its parent's joint frame. */
static void dh_placement(mdyn_dh_convention conv, const mdyn_dh_row rows[], int i, mdyn_real R[9],
                         mdyn_real p[3])
{
    const mdyn_dh_row *row = &rows[i];
    if (conv == MDYN_DH_MODIFIED) {
        /* Rx(alpha) Tx(a) Rz(theta) Tz(d): p = (a, -sin(alpha) d, cos(alpha) d) */
        rx_rz(row->alpha, row->theta, R);
        p[0] = row->a;
        p[1] = mdyn_mul(R[5], row->d);
        p[2] = mdyn_mul(R[8], row->d);
    } else {
        /* The previous row's part after its motion (identity for the first
         * row: DH frame 0 is the parent frame), then Rz(theta), and Tz(d)
         * when d is the offset of a prismatic motion. */
        mdyn_real Rp[9] = {ONE, ZERO, ZERO, ZERO, ONE, ZERO, ZERO, ZERO, ONE};
        mdyn_real pp[3] = {ZERO, ZERO, ZERO};
        mdyn_real Rz[9];
        mdyn_real pz[3];
        if (i > 0) {
            dh_standard_post(&rows[i - 1], Rp, pp);
        }
        rx_rz(ZERO, row->theta, Rz);
        pz[0] = ZERO;
        pz[1] = ZERO;
        pz[2] = (row->type == MDYN_JOINT_PRISMATIC) ? row->d : ZERO;
        mdyn_pose_compose(Rp, pp, Rz, pz, R, p);
    }
}

int mdyn_model_add_dh_chain(mdyn_model *m, mdyn_dh_convention conv, int parent, const mdyn_dh_row rows[],
                            int count)
{
    static const mdyn_real axis_z[3] = {ZERO, ZERO, ONE};
    int i;
    int rc = MDYN_OK;
    int first;
    if ((m == NULL) || (rows == NULL)) {
        return MDYN_ERR_NULL;
    }
    if (((conv != MDYN_DH_STANDARD) && (conv != MDYN_DH_MODIFIED)) || (count < 1)) {
        return MDYN_ERR_BAD_ARG;
    }
    if ((m->n < 0) || (m->n > MDYN_MAX_DOF) || (count > (MDYN_MAX_DOF - m->n))) {
        return MDYN_ERR_TOO_MANY_JOINTS;
    }
    if ((parent < -1) || (parent >= m->n)) {
        return MDYN_ERR_BAD_PARENT;
    }
    for (i = 0; (i < count) && (rc == MDYN_OK); ++i) {
        rc = row_valid(&rows[i]);
    }
    first = m->n;
    for (i = 0; (i < count) && (rc >= 0); ++i) {
        mdyn_real R[9];
        mdyn_real p[3];
        dh_placement(conv, rows, i, R, p);
        rc = mdyn_model_add_joint(m, (i == 0) ? parent : (m->n - 1), rows[i].type, R, p, axis_z);
    }
    if (rc < 0) {
        m->n = first; /* roll back: no joint of the chain stays */
        return rc;
    }
    return first;
}
