/*
 * spatial.c - the per-joint transform and the spatial-inertia transforms
 * shared by the algorithms (see mdyn_internal.h for the notation).
 */
#include "mdyn_internal.h"

const unsigned char mdyni_axis_plane[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1},
                                             {0, 1, 2}, {1, 2, 0}, {2, 0, 1}};

void mdyni_joint_xform(const mdyn_joint *jt, mdyn_real qj, mdyn_xform *X)
{
    const mdyn_real *R0 = jt->rot;
    mdyn_real *E = X->rot;
    int i;

    if (jt->type == MDYN_JOINT_PRISMATIC) {
        /* E = R0^T, r = p0 + R0 axis q */
        mdyn_real d[3];
        for (i = 0; i < 3; ++i) {
            E[i] = R0[3 * i];
            E[3 + i] = R0[(3 * i) + 1];
            E[6 + i] = R0[(3 * i) + 2];
        }
        m3_mul_v3(R0, jt->axis, d);
        v3_axpy(jt->pos, qj, d, X->pos);
        return;
    }

    v3_copy(jt->pos, X->pos);
    if (jt->axis_code != MDYN_AXIS_GENERAL) {
        /* Rotation about coordinate axis k by +-q: with (k, a, b) cyclic,
         * column a of R0 Rot is c R0_a + s R0_b, column b is -s R0_a + c R0_b,
         * column k is R0_k; E = (R0 Rot)^T takes them as rows. */
        const int code = (int)jt->axis_code;
        const unsigned char *plane = mdyni_axis_plane[code];
        const int k = plane[0];
        const int a = plane[1];
        const int b = plane[2];
        mdyn_real s;
        mdyn_real c;
        mdyn_sincos(qj, &s, &c);
        if (code >= 3) {
            s = mdyn_neg(s);
        }
        for (i = 0; i < 3; ++i) {
            const mdyn_real ra = R0[(3 * i) + a];
            const mdyn_real rb = R0[(3 * i) + b];
            E[(3 * a) + i] = mdyn_dot2(c, ra, s, rb);
            E[(3 * b) + i] = mdyn_dot2n(c, rb, s, ra);
            E[(3 * k) + i] = R0[(3 * i) + k];
        }
    } else {
        /* Rodrigues: Rot = c 1 + s [u]x + (1 - c) u u^T; E = (R0 Rot)^T. */
        const mdyn_real *u = jt->axis;
        mdyn_real s;
        mdyn_real c;
        mdyn_real t;
        mdyn_real rot[9];
        int j;
        mdyn_sincos(qj, &s, &c);
        t = mdyn_sub(ONE, c);
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j) {
                rot[(3 * i) + j] = mdyn_mul(t, mdyn_mul(u[i], u[j]));
            }
        }
        rot[0] = mdyn_add(rot[0], c);
        rot[4] = mdyn_add(rot[4], c);
        rot[8] = mdyn_add(rot[8], c);
        rot[1] = mdyn_msub(rot[1], s, u[2]);
        rot[3] = mdyn_madd(rot[3], s, u[2]);
        rot[2] = mdyn_madd(rot[2], s, u[1]);
        rot[6] = mdyn_msub(rot[6], s, u[1]);
        rot[5] = mdyn_msub(rot[5], s, u[0]);
        rot[7] = mdyn_madd(rot[7], s, u[0]);
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j) {
                E[(3 * j) + i] =
                    mdyn_dot3(R0[3 * i], rot[j], R0[(3 * i) + 1], rot[3 + j], R0[(3 * i) + 2], rot[6 + j]);
            }
        }
    }
}

void mdyni_sym3_rotate_t(const mdyn_real E[9], const mdyn_real S[6], mdyn_real out[6])
{
    mdyn_real T[9]; /* T = S E */
    mdyn_real col[3];
    int j;
    for (j = 0; j < 3; ++j) {
        const mdyn_real e[3] = {E[j], E[3 + j], E[6 + j]};
        sym3_mul_v3(S, e, col);
        T[j] = col[0];
        T[3 + j] = col[1];
        T[6 + j] = col[2];
    }
    /* out_ij = sum_k E_ki T_kj */
    out[0] = mdyn_dot3(E[0], T[0], E[3], T[3], E[6], T[6]);
    out[1] = mdyn_dot3(E[0], T[1], E[3], T[4], E[6], T[7]);
    out[2] = mdyn_dot3(E[0], T[2], E[3], T[5], E[6], T[8]);
    out[3] = mdyn_dot3(E[1], T[1], E[4], T[4], E[7], T[7]);
    out[4] = mdyn_dot3(E[1], T[2], E[4], T[5], E[7], T[8]);
    out[5] = mdyn_dot3(E[2], T[2], E[5], T[5], E[8], T[8]);
}

void mdyni_inertia_to_parent_add(const mdyn_xform *X, const mdyn_body_inertia *I, mdyn_body_inertia *acc)
{
    /* With h' = E^T h and Io' = E^T Io E (child origin, parent axes):
     * h_p = h' + m r and, by the parallel-axis theorem written without
     * dividing by m, Io_p = Io' + m(|r|^2 1 - r r^T) + 2 (r.h') 1 - h' r^T - r h'^T. */
    const mdyn_real *r = X->pos;
    mdyn_real h[3];
    mdyn_real Io[6];
    mdyn_real rr;
    mdyn_real rh2;
    m3t_mul_v3(X->rot, I->h, h);
    mdyni_sym3_rotate_t(X->rot, I->inertia_o, Io);
    rr = v3_dot(r, r);
    rh2 = mdyn_mul(MDYN_REAL_C(2.0), v3_dot(r, h));
    acc->mass = mdyn_add(acc->mass, I->mass);
    acc->h[0] = mdyn_add(acc->h[0], mdyn_madd(h[0], I->mass, r[0]));
    acc->h[1] = mdyn_add(acc->h[1], mdyn_madd(h[1], I->mass, r[1]));
    acc->h[2] = mdyn_add(acc->h[2], mdyn_madd(h[2], I->mass, r[2]));
    {
        /* packed index -> (row, col) */
        static const int row[6] = {0, 0, 0, 1, 1, 2};
        static const int col[6] = {0, 1, 2, 1, 2, 2};
        int k;
        for (k = 0; k < 6; ++k) {
            const int i = row[k];
            const int j = col[k];
            mdyn_real t = mdyn_msub(mdyn_msub(Io[k], h[i], r[j]), r[i], h[j]);
            t = mdyn_msub(t, I->mass, mdyn_mul(r[i], r[j]));
            if (i == j) {
                t = mdyn_add(t, mdyn_madd(rh2, I->mass, rr));
            }
            acc->inertia_o[k] = mdyn_add(acc->inertia_o[k], t);
        }
    }
}

void mdyni_inertia_to_mat6(const mdyn_body_inertia *I, mdyn_real A[36])
{
    /* [[m 1, -[h]x], [[h]x, Io]] in [lin; ang] order */
    const mdyn_real *h = I->h;
    const mdyn_real *S = I->inertia_o;
    int k;
    for (k = 0; k < 36; ++k) {
        A[k] = ZERO;
    }
    A[0] = I->mass;
    A[7] = I->mass;
    A[14] = I->mass;
    /* -[h]x in rows 0-2, cols 3-5 */
    A[4] = h[2];
    A[5] = mdyn_neg(h[1]);
    A[9] = mdyn_neg(h[2]);
    A[11] = h[0];
    A[15] = h[1];
    A[16] = mdyn_neg(h[0]);
    /* [h]x in rows 3-5, cols 0-2 */
    A[19] = mdyn_neg(h[2]);
    A[20] = h[1];
    A[24] = h[2];
    A[26] = mdyn_neg(h[0]);
    A[30] = mdyn_neg(h[1]);
    A[31] = h[0];
    A[21] = S[0];
    A[22] = S[1];
    A[23] = S[2];
    A[27] = S[1];
    A[28] = S[3];
    A[29] = S[4];
    A[33] = S[2];
    A[34] = S[4];
    A[35] = S[5];
}

/* Block (bi, bj) of a 6x6 row-major matrix, as 3x3. */
static void block_get(const mdyn_real A[36], int bi, int bj, mdyn_real Z[9])
{
    int i;
    int j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            Z[(3 * i) + j] = A[(6 * ((3 * bi) + i)) + (3 * bj) + j];
        }
    }
}

static void block_add(mdyn_real A[36], int bi, int bj, const mdyn_real Z[9])
{
    int i;
    int j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            mdyn_real *dst = &A[(6 * ((3 * bi) + i)) + (3 * bj) + j];
            *dst = mdyn_add(*dst, Z[(3 * i) + j]);
        }
    }
}

/* out = E^T Z E */
static void m3_rotate_t(const mdyn_real E[9], const mdyn_real Z[9], mdyn_real out[9])
{
    mdyn_real T[9];
    mdyn_real Et[9];
    int i;
    int j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            Et[(3 * i) + j] = E[(3 * j) + i];
        }
    }
    m3_mul_m3(Z, E, T);
    m3_mul_m3(Et, T, out);
}

/* out = [r]x Z (columns are r x z_j) */
static void skew_left(const mdyn_real r[3], const mdyn_real Z[9], mdyn_real out[9])
{
    int j;
    for (j = 0; j < 3; ++j) {
        const mdyn_real z[3] = {Z[j], Z[3 + j], Z[6 + j]};
        mdyn_real w[3];
        v3_cross(r, z, w);
        out[j] = w[0];
        out[3 + j] = w[1];
        out[6 + j] = w[2];
    }
}

/* out = Z [r]x (rows are z_i x r) */
static void skew_right(const mdyn_real Z[9], const mdyn_real r[3], mdyn_real out[9])
{
    int i;
    for (i = 0; i < 3; ++i) {
        v3_cross(&Z[3 * i], r, &out[3 * i]);
    }
}

void mdyni_mat6_to_parent_add(const mdyn_xform *X, const mdyn_real A[36], mdyn_real acc[36])
{
    /* X^T A X with X = Rot(E) T(r): rotate every block (E^T Z E), then with
     * R = [r]x: (0,0) += A00, (0,1) += A01 - A00 R, (1,0) += A10 + R A00,
     * (1,1) += A11 + R A01 - A10 R - R A00 R. */
    const mdyn_real *r = X->pos;
    mdyn_real Z[9];
    mdyn_real A00[9];
    mdyn_real A01[9];
    mdyn_real A10[9];
    mdyn_real A11[9];
    mdyn_real T[9];
    mdyn_real U[9];
    int k;
    block_get(A, 0, 0, Z);
    m3_rotate_t(X->rot, Z, A00);
    block_get(A, 0, 1, Z);
    m3_rotate_t(X->rot, Z, A01);
    block_get(A, 1, 0, Z);
    m3_rotate_t(X->rot, Z, A10);
    block_get(A, 1, 1, Z);
    m3_rotate_t(X->rot, Z, A11);

    block_add(acc, 0, 0, A00);

    skew_right(A00, r, T); /* A00 R */
    for (k = 0; k < 9; ++k) {
        Z[k] = mdyn_sub(A01[k], T[k]);
    }
    block_add(acc, 0, 1, Z);

    skew_left(r, A00, U); /* R A00 */
    for (k = 0; k < 9; ++k) {
        Z[k] = mdyn_add(A10[k], U[k]);
    }
    block_add(acc, 1, 0, Z);

    skew_right(U, r, T); /* R A00 R */
    for (k = 0; k < 9; ++k) {
        Z[k] = mdyn_sub(A11[k], T[k]);
    }
    skew_left(r, A01, T); /* R A01 */
    for (k = 0; k < 9; ++k) {
        Z[k] = mdyn_add(Z[k], T[k]);
    }
    skew_right(A10, r, T); /* A10 R */
    for (k = 0; k < 9; ++k) {
        Z[k] = mdyn_sub(Z[k], T[k]);
    }
    block_add(acc, 1, 1, Z);
}

/* out = E^T Z E for a symmetric Z: only the upper triangle is computed. */
static void m3_rotate_t_sym(const mdyn_real E[9], const mdyn_real Z[9], mdyn_real out[9])
{
    mdyn_real T[9];
    int i;
    int j;
    m3_mul_m3(Z, E, T);
    for (i = 0; i < 3; ++i) {
        for (j = i; j < 3; ++j) {
            const mdyn_real v =
                mdyn_dot3(E[i], T[j], E[3 + i], T[3 + j], E[6 + i], T[6 + j]);
            out[(3 * i) + j] = v;
            out[(3 * j) + i] = v;
        }
    }
}

void mdyni_sym6_to_parent_add(const mdyn_xform *X, const mdyn_real A[36], mdyn_real acc[36])
{
    /* As mdyni_mat6_to_parent_add, using A10 = A01^T and the symmetry of A00
     * and A11: with P = R A01, (1,1) += A11 + P + P^T - R A00 R, and the
     * (1,0) block is the transpose of the (0,1) block. */
    const mdyn_real *r = X->pos;
    mdyn_real Z[9];
    mdyn_real A00[9];
    mdyn_real A01[9];
    mdyn_real A11[9];
    mdyn_real T[9];
    mdyn_real U[9];
    mdyn_real P[9];
    int i;
    int j;
    block_get(A, 0, 0, Z);
    m3_rotate_t_sym(X->rot, Z, A00);
    block_get(A, 0, 1, Z);
    m3_rotate_t(X->rot, Z, A01);
    block_get(A, 1, 1, Z);
    m3_rotate_t_sym(X->rot, Z, A11);

    skew_right(A00, r, T); /* A00 R */
    skew_left(r, A00, U);  /* R A00 */
    skew_left(r, A01, P);  /* R A01 */
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            const mdyn_real b01 = mdyn_sub(A01[(3 * i) + j], T[(3 * i) + j]);
            mdyn_real *a00 = &acc[(6 * i) + j];
            mdyn_real *a01 = &acc[(6 * i) + 3 + j];
            mdyn_real *a10 = &acc[(6 * (3 + j)) + i];
            *a00 = mdyn_add(*a00, A00[(3 * i) + j]);
            *a01 = mdyn_add(*a01, b01);
            *a10 = mdyn_add(*a10, b01);
        }
    }
    skew_right(U, r, T); /* R A00 R, symmetric */
    for (i = 0; i < 3; ++i) {
        for (j = i; j < 3; ++j) {
            const mdyn_real b11 = mdyn_sub(
                mdyn_add(mdyn_add(A11[(3 * i) + j], P[(3 * i) + j]), P[(3 * j) + i]), T[(3 * i) + j]);
            mdyn_real *a11 = &acc[(6 * (3 + i)) + 3 + j];
            *a11 = mdyn_add(*a11, b11);
            if (j != i) {
                mdyn_real *a11t = &acc[(6 * (3 + j)) + 3 + i];
                *a11t = mdyn_add(*a11t, b11);
            }
        }
    }
}

int mdyni_all_finite(const mdyn_real *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!mdyn_isfinite(x[i])) {
            return 0;
        }
    }
    return 1;
}

int mdyni_first_nonfinite(int n, const mdyn_real *q, const mdyn_real *qd, const mdyn_real *qdd,
                         const mdyn_real *tau, const mdyn_real *fext)
{
    int rc = MDYN_OK;
    if ((q != NULL) && !mdyni_all_finite(q, n)) {
        rc = MDYN_ERR_NONFINITE_Q;
    } else if ((qd != NULL) && !mdyni_all_finite(qd, n)) {
        rc = MDYN_ERR_NONFINITE_QD;
    } else if ((qdd != NULL) && !mdyni_all_finite(qdd, n)) {
        rc = MDYN_ERR_NONFINITE_QDD;
    } else if ((tau != NULL) && !mdyni_all_finite(tau, n)) {
        rc = MDYN_ERR_NONFINITE_TAU;
    } else if ((fext != NULL) && !mdyni_all_finite(fext, 6 * n)) {
        rc = MDYN_ERR_NONFINITE_FEXT;
    }
    return rc;
}

void mdyni_zero(mdyn_real *out, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        out[i] = ZERO;
    }
}
