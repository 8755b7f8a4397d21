/*
 * test_model.c - building a model: defaults, joints and axis codes, axis
 * renormalisation, link inertias and their derived body inertia, RPY, pose
 * composition, inertias in other frames, fixed-body merging, payloads, DH
 * chains (standard and modified) and the parameter setters.
 *
 * References are computed here in double from the definitions in
 * mdyn_model.h, never with the library's own helpers (except where a test is
 * about the relation between two library functions).
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>

#include "mdyn/mdyn.h"
#include "test_util.h"

#if MDYN_SCALAR_IS_DOUBLE
/* Results of a handful of operations on O(1) data: a few ulps. */
#define ROUND_TOL 1e-14
/* |a|^2 - 1 of a renormalised axis. */
#define NORM_TOL 2e-15
/* DH forward kinematics over a 4-joint chain against the hand product. */
#define DH_TOL 1e-12
#elif MDYN_SCALAR_IS_FLOAT
/* float: eps = 6e-8; the same operations in float against double. */
#define ROUND_TOL 2e-6
#define NORM_TOL 5e-7
#define DH_TOL 5e-6
#else
/* fixed: one step is 1.5e-5 absolute, and the errors below are relative to
 * values of 0.2 .. 3. ROUND_TOL 3e-4 (measured worst 1.5e-4: the body of an
 * inertia re-expressed in another frame against the body of the rounded
 * hand result, with a link mass of 0.21; 7.3e-5 for the stored parameters,
 * 6.2e-5 for rpy orthonormality). NORM_TOL 4e-5 (measured 1.2e-5, about one
 * step on |a|^2). DH_TOL 4e-4 (measured 1.3e-4, four chained link frames). */
#define ROUND_TOL 3e-4
#define NORM_TOL 4e-5
#define DH_TOL 4e-4
#endif

#define PI 3.14159265358979323846

/* A tiny Coulomb smoothing velocity. Fixed point: 1e-6 rounds to zero and
 * 1 / v must stay below the range (32768), so 1e-4 (7 steps). */
#if MDYN_SCALAR_IS_FIXED
#define TINY_VEL MDYN_REAL_C(1e-4)
#else
#define TINY_VEL MDYN_REAL_C(1e-6)
#endif

#define C0 MDYN_REAL_C(0.0)
#define C1 MDYN_REAL_C(1.0)
static const mdyn_real ident[9] = {C1, C0, C0, C0, C1, C0, C0, C0, C1};
static const mdyn_real zero3[3] = {C0, C0, C0};
static const mdyn_real zero6[6] = {C0, C0, C0, C0, C0, C0};
static const mdyn_real axis_z[3] = {C0, C0, C1};

/* Fails with the measured value when err > tol (NaN fails too). */
#define ASSERT_LE(err, tol)                                                            \
    do {                                                                               \
        double e_ = (err);                                                             \
        if (!(e_ <= (double)(tol))) {                                                  \
            print_error("%s:%d: error %.3e exceeds %.3e\n", __FILE__, __LINE__, e_,    \
                        (double)(tol));                                                \
            fail();                                                                    \
        }                                                                              \
    } while (0)

static double worst_update(double *worst, double e)
{
    if (!(e <= *worst)) *worst = e;
    return e;
}

/* ---- double helpers ---------------------------------------------------- */

static void to_d(const mdyn_real *a, double *b, int n)
{
    for (int i = 0; i < n; ++i) b[i] = TD(a[i]);
}

static void to_r(const double *a, mdyn_real *b, int n)
{
    for (int i = 0; i < n; ++i) b[i] = TR(a[i]);
}

static double max_abs_diff(const mdyn_real *a, const double *b, int n)
{
    double e = 0.0;
    for (int i = 0; i < n; ++i) {
        double d = fabs(TD(a[i]) - b[i]);
        if (!(d <= e)) e = d;
    }
    return e;
}

/* C = A B, 3x3 row-major. */
static void mul33(const double *A, const double *B, double *C)
{
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double s = 0.0;
            for (int k = 0; k < 3; ++k) s += A[3 * i + k] * B[3 * k + j];
            C[3 * i + j] = s;
        }
}

/* y = A x */
static void mulv3(const double *A, const double *x, double *y)
{
    for (int i = 0; i < 3; ++i) y[i] = A[3 * i] * x[0] + A[3 * i + 1] * x[1] + A[3 * i + 2] * x[2];
}

static void sym6_to_33(const double *s, double *I)
{
    I[0] = s[0]; I[1] = s[1]; I[2] = s[2];
    I[3] = s[1]; I[4] = s[3]; I[5] = s[4];
    I[6] = s[2]; I[7] = s[4]; I[8] = s[5];
}

static void m33_to_sym6(const double *I, double *s)
{
    s[0] = I[0]; s[1] = I[1]; s[2] = I[2];
    s[3] = I[4]; s[4] = I[5]; s[5] = I[8];
}

/* I' = R I R^T, symmetric 6-vectors. */
static void rotate_inertia(const double *R, const double *in6, double *out6)
{
    double I[9], T[9], Rt[9], O[9];
    sym6_to_33(in6, I);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) Rt[3 * i + j] = R[3 * j + i];
    mul33(R, I, T);
    mul33(T, Rt, O);
    m33_to_sym6(O, out6);
}

/* in6 + m (|d|^2 1 - d d^T): inertia about a point at -d from the com. */
static void parallel_axis(double m, const double *d, const double *in6, double *out6)
{
    double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    out6[0] = in6[0] + m * (d2 - d[0] * d[0]);
    out6[1] = in6[1] - m * d[0] * d[1];
    out6[2] = in6[2] - m * d[0] * d[2];
    out6[3] = in6[3] + m * (d2 - d[1] * d[1]);
    out6[4] = in6[4] - m * d[1] * d[2];
    out6[5] = in6[5] + m * (d2 - d[2] * d[2]);
}

/* Two bodies in one frame -> one body: total mass, com, inertia about com. */
static void combine(double m1, const double *c1, const double *I1, double m2,
                    const double *c2, const double *I2, double *m, double *c, double *I)
{
    double d1[3], d2[3], A[6], B[6];
    *m = m1 + m2;
    for (int k = 0; k < 3; ++k) c[k] = (*m > 0.0) ? (m1 * c1[k] + m2 * c2[k]) / *m : 0.0;
    for (int k = 0; k < 3; ++k) {
        d1[k] = c1[k] - c[k];
        d2[k] = c2[k] - c[k];
    }
    parallel_axis(m1, d1, I1, A);
    parallel_axis(m2, d2, I2, B);
    for (int k = 0; k < 6; ++k) I[k] = A[k] + B[k];
}

/* Body (com, inertia) given in frame F with pose (R, p) -> joint frame. */
static void body_to_frame(const double *R, const double *p, const double *com, const double *in6,
                          double *com_out, double *in_out)
{
    mulv3(R, com, com_out);
    for (int k = 0; k < 3; ++k) com_out[k] += p[k];
    rotate_inertia(R, in6, in_out);
}

/* Expected derived body inertia (m, h = m c, inertia about the origin). */
static void expected_body(double m, const double *c, const double *Ic, double *out10)
{
    out10[0] = m;
    for (int k = 0; k < 3; ++k) out10[1 + k] = m * c[k];
    parallel_axis(m, c, Ic, out10 + 4);
}

static void body_to_array(const mdyn_body_inertia *b, mdyn_real *out10)
{
    out10[0] = b->mass;
    for (int k = 0; k < 3; ++k) out10[1 + k] = b->h[k];
    for (int k = 0; k < 6; ++k) out10[4 + k] = b->inertia_o[k];
}

static void inertia_to_array(const mdyn_inertia *in, mdyn_real *out10)
{
    out10[0] = in->mass;
    for (int k = 0; k < 3; ++k) out10[1 + k] = in->com[k];
    for (int k = 0; k < 6; ++k) out10[4 + k] = in->inertia[k];
}

/* Homogeneous 4x4 transforms, row-major. */
static void h_ident(double *T)
{
    for (int k = 0; k < 16; ++k) T[k] = (k % 5 == 0) ? 1.0 : 0.0;
}

static void h_mul(const double *A, const double *B, double *C)
{
    double t[16];
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            double s = 0.0;
            for (int k = 0; k < 4; ++k) s += A[4 * i + k] * B[4 * k + j];
            t[4 * i + j] = s;
        }
    memcpy(C, t, sizeof t);
}

static void h_apply(double *T, const double *B)
{
    h_mul(T, B, T);
}

static void h_rotz(double th, double *T)
{
    h_ident(T);
    T[0] = cos(th); T[1] = -sin(th);
    T[4] = sin(th); T[5] = cos(th);
}

static void h_rotx(double al, double *T)
{
    h_ident(T);
    T[5] = cos(al); T[6] = -sin(al);
    T[9] = sin(al); T[10] = cos(al);
}

static void h_trans(double x, double y, double z, double *T)
{
    h_ident(T);
    T[3] = x; T[7] = y; T[11] = z;
}

static void h_from_pose(const mdyn_real *R, const mdyn_real *p, double *T)
{
    h_ident(T);
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) T[4 * i + j] = TD(R[3 * i + j]);
        T[4 * i + 3] = TD(p[i]);
    }
}

/* Max abs difference between the pose (R, p) and the transform T. */
static double pose_err(const mdyn_real *R, const mdyn_real *p, const double *T)
{
    double e = 0.0;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            double d = fabs(TD(R[3 * i + j]) - T[4 * i + j]);
            if (!(d <= e)) e = d;
        }
        double d = fabs(TD(p[i]) - T[4 * i + 3]);
        if (!(d <= e)) e = d;
    }
    return e;
}

/* DH link transforms by their definitions (mdyn_model.h). */
static void dh_standard_h(const mdyn_dh_row *r, double q, double *T)
{
    int rev = (r->type == MDYN_JOINT_REVOLUTE);
    double th = TD(r->theta) + (rev ? q : 0.0);
    double d = TD(r->d) + (rev ? 0.0 : q);
    double A[16];
    h_rotz(th, T);
    h_trans(0.0, 0.0, d, A);
    h_apply(T, A);
    h_trans(TD(r->a), 0.0, 0.0, A);
    h_apply(T, A);
    h_rotx(TD(r->alpha), A);
    h_apply(T, A);
}

static void dh_modified_h(const mdyn_dh_row *r, double q, double *T)
{
    int rev = (r->type == MDYN_JOINT_REVOLUTE);
    double th = TD(r->theta) + (rev ? q : 0.0);
    double d = TD(r->d) + (rev ? 0.0 : q);
    double A[16];
    h_rotx(TD(r->alpha), T);
    h_trans(TD(r->a), 0.0, 0.0, A);
    h_apply(T, A);
    h_rotz(th, A);
    h_apply(T, A);
    h_trans(0.0, 0.0, d, A);
    h_apply(T, A);
}

static void random_pose(mdyn_real R[9], mdyn_real p[3])
{
    tu_random_rotation(R);
    tu_random_vector(p, 3, 0.5);
}

/* ---- tests ------------------------------------------------------------- */

static void test_init_defaults(void **state)
{
    static mdyn_model m;
    (void)state;
    memset(&m, 0x5a, sizeof m); /* init must not depend on prior contents */
    mdyn_model_init(&m);
    assert_int_equal(m.n, 0);
    assert_true(mdyn_eq(m.gravity[0], MDYN_REAL_C(0.0)));
    assert_true(mdyn_eq(m.gravity[1], MDYN_REAL_C(0.0)));
    assert_true(mdyn_eq(m.gravity[2], MDYN_REAL_C(-9.81)));
    assert_int_equal(mdyn_model_check(&m), MDYN_OK);
}

static void test_add_joint_indices_and_defaults(void **state)
{
    static mdyn_model m;
    (void)state;
    tu_seed(101);
    mdyn_model_init(&m);
    for (int i = 0; i < MDYN_MAX_DOF; ++i) {
        mdyn_real R[9], p[3];
        int parent = (i == 0 || i == 3) ? -1 : (i - 1) / 2; /* a tree with two roots */
        mdyn_joint_type type = (i % 3 == 2) ? MDYN_JOINT_PRISMATIC : MDYN_JOINT_REVOLUTE;
        random_pose(R, p);
        assert_int_equal(mdyn_model_add_joint(&m, parent, type, R, p, axis_z), i);
        assert_int_equal(m.n, i + 1);
        const mdyn_joint *j = &m.joint[i];
        double Rd[9], pd[3];
        to_d(R, Rd, 9);
        to_d(p, pd, 3);
        assert_int_equal(j->parent, parent);
        assert_int_equal(j->type, type);
        assert_int_equal(j->axis_code, MDYN_AXIS_Z);
        ASSERT_LE(max_abs_diff(j->rot, Rd, 9), ROUND_TOL);
        ASSERT_LE(max_abs_diff(j->pos, pd, 3), ROUND_TOL);
        assert_true(mdyn_eq(j->axis[0], C0) && mdyn_eq(j->axis[1], C0) && mdyn_eq(j->axis[2], C1));
        /* "zero inertia, no armature, no friction and no limits until set" */
        mdyn_real a10[10];
        inertia_to_array(&j->link, a10);
        for (int k = 0; k < 10; ++k) assert_true(mdyn_eq(a10[k], C0));
        inertia_to_array(&j->payload, a10);
        for (int k = 0; k < 10; ++k) assert_true(mdyn_eq(a10[k], C0));
        body_to_array(&j->body, a10);
        for (int k = 0; k < 10; ++k) assert_true(mdyn_eq(a10[k], C0));
        assert_true(mdyn_eq(j->armature, C0));
        assert_true(mdyn_eq(j->viscous, C0));
        assert_true(mdyn_eq(j->coulomb, C0));
        /* coulomb_rate holds 1 / coulomb_velocity */
        ASSERT_LE(fabs(TD(j->coulomb_rate) * TD(MDYN_DEFAULT_COULOMB_VELOCITY) - 1.0),
                  ROUND_TOL);
        assert_true(mdyn_eq(j->q_min, MDYN_NO_LOWER_LIMIT));
        assert_true(mdyn_eq(j->q_max, MDYN_NO_LIMIT));
        assert_true(mdyn_eq(j->qd_max, MDYN_NO_LIMIT));
        assert_true(mdyn_eq(j->tau_max, MDYN_NO_LIMIT));
    }
    assert_int_equal(mdyn_model_check(&m), MDYN_OK);
}

static void test_axis_codes(void **state)
{
    static const struct {
        mdyn_real a[3];
        mdyn_axis_code code;
    } cases[] = {
        {{C1, C0, C0}, MDYN_AXIS_X},
        {{C0, C1, C0}, MDYN_AXIS_Y},
        {{C0, C0, C1}, MDYN_AXIS_Z},
        {{MDYN_REAL_C(-1.0), C0, C0}, MDYN_AXIS_NEG_X},
        {{C0, MDYN_REAL_C(-1.0), C0}, MDYN_AXIS_NEG_Y},
        {{C0, C0, MDYN_REAL_C(-1.0)}, MDYN_AXIS_NEG_Z},
        {{MDYN_REAL_C(0.6), C0, MDYN_REAL_C(0.8)}, MDYN_AXIS_GENERAL},
        {{C0, MDYN_REAL_C(-0.6), MDYN_REAL_C(0.8)}, MDYN_AXIS_GENERAL},
        {{MDYN_REAL_C(0.48), MDYN_REAL_C(0.6), MDYN_REAL_C(-0.64)}, MDYN_AXIS_GENERAL},
    };
    static mdyn_model m;
    (void)state;
    for (int t = 0; t < 2; ++t) {
        mdyn_joint_type type = t ? MDYN_JOINT_PRISMATIC : MDYN_JOINT_REVOLUTE;
        mdyn_model_init(&m);
        for (int c = 0; c < (int)(sizeof cases / sizeof cases[0]) && c < MDYN_MAX_DOF; ++c) {
            double ad[3];
            assert_int_equal(mdyn_model_add_joint(&m, c - 1, type, ident, zero3, cases[c].a), c);
            assert_int_equal(m.joint[c].axis_code, cases[c].code);
            to_d(cases[c].a, ad, 3);
            ASSERT_LE(max_abs_diff(m.joint[c].axis, ad, 3), ROUND_TOL);
        }
        assert_int_equal(mdyn_model_check(&m), MDYN_OK);
    }
    /* the codes beyond MDYN_MAX_DOF rows, if any, on a fresh model */
    for (int c = MDYN_MAX_DOF; c < (int)(sizeof cases / sizeof cases[0]); ++c) {
        mdyn_model_init(&m);
        assert_int_equal(mdyn_model_add_joint(&m, -1, MDYN_JOINT_REVOLUTE, ident, zero3, cases[c].a), 0);
        assert_int_equal(m.joint[0].axis_code, cases[c].code);
    }
}

static void test_axis_renormalised(void **state)
{
    static const double dirs[4][3] = {
        {0.48, 0.6, -0.64}, {0.0, 0.6, -0.8}, {1.0, 0.0, 0.0}, {0.0, 0.0, -1.0}};
    /* |s u|^2 - 1 = +-MDYN_AXIS_TOL / 2: inside the tolerance. */
    const double scales[2] = {1.0 + TD(MDYN_AXIS_TOL) / 4.0, 1.0 - TD(MDYN_AXIS_TOL) / 4.0};
    static mdyn_model m;
    double worst_n = 0.0, worst_d = 0.0;
    (void)state;
    for (int d = 0; d < 4; ++d)
        for (int s = 0; s < 2; ++s) {
            mdyn_real a[3];
            double ad[3], n2 = 0.0, len;
            for (int k = 0; k < 3; ++k) a[k] = TR(dirs[d][k] * scales[s]);
            to_d(a, ad, 3);
            len = sqrt(ad[0] * ad[0] + ad[1] * ad[1] + ad[2] * ad[2]);
            for (int k = 0; k < 3; ++k) ad[k] /= len;
            mdyn_model_init(&m);
            assert_int_equal(mdyn_model_add_joint(&m, -1, MDYN_JOINT_REVOLUTE, ident, zero3, a), 0);
            for (int k = 0; k < 3; ++k) n2 += TD(m.joint[0].axis[k]) * TD(m.joint[0].axis[k]);
            ASSERT_LE(worst_update(&worst_n, fabs(n2 - 1.0)), NORM_TOL);
            /* direction kept */
            ASSERT_LE(worst_update(&worst_d, max_abs_diff(m.joint[0].axis, ad, 3)), NORM_TOL);
            assert_int_equal(mdyn_model_check(&m), MDYN_OK);
        }
    print_message("    renormalised axes: worst ||a|^2-1| %.3e, worst direction %.3e\n", worst_n,
                  worst_d);
}

static void test_set_link_inertia(void **state)
{
    static mdyn_model m;
    double worst = 0.0;
    (void)state;
    tu_seed(202);
    tu_random_model(&m, 4, 1, 1);
    for (int t = 0; t < 40; ++t) {
        int j = t % 4;
        mdyn_real mass, com[3], in[6], got[10];
        double cd[3], id[6], ref[10];
        tu_random_inertia(&mass, com, in);
        if (t == 5) mass = C0; /* massless link with zero inertia */
        if (t == 5) memcpy(in, zero6, sizeof in);
        assert_int_equal(mdyn_model_set_link_inertia(&m, j, mass, com, in), MDYN_OK);
        /* the link's own parameters are stored as given */
        assert_true(mdyn_eq(m.joint[j].link.mass, mass));
        assert_memory_equal(m.joint[j].link.com, com, sizeof com);
        assert_memory_equal(m.joint[j].link.inertia, in, sizeof in);
        to_d(com, cd, 3);
        to_d(in, id, 6);
        expected_body(TD(mass), cd, id, ref);
        body_to_array(&m.joint[j].body, got);
        ASSERT_LE(worst_update(&worst, tu_rel_err_d(got, ref, 10, 1e-12)), ROUND_TOL);
    }
    assert_int_equal(mdyn_model_check(&m), MDYN_OK);
    print_message("    derived body inertia: worst rel err %.3e\n", worst);
}

static void test_rpy_to_matrix(void **state)
{
    double worst = 0.0, worst_o = 0.0;
    mdyn_real R[9];
    (void)state;
    tu_seed(303);
    for (int t = 0; t < 60; ++t) {
        double r = tu_uniform(-PI, PI), p = tu_uniform(-PI, PI), y = tu_uniform(-PI, PI);
        if (t == 0) r = p = y = 0.0;
        if (t == 1) p = PI / 2; /* gimbal lock is still a valid rotation */
        double Rx[9] = {1, 0, 0, 0, cos(r), -sin(r), 0, sin(r), cos(r)};
        double Ry[9] = {cos(p), 0, sin(p), 0, 1, 0, -sin(p), 0, cos(p)};
        double Rz[9] = {cos(y), -sin(y), 0, sin(y), cos(y), 0, 0, 0, 1};
        double T[9], E[9], Rd[9], RRt[9], Rt[9];
        mul33(Rz, Ry, T);
        mul33(T, Rx, E);
        assert_int_equal(mdyn_rpy_to_matrix(TR(r), TR(p), TR(y), R), MDYN_OK);
        ASSERT_LE(worst_update(&worst, max_abs_diff(R, E, 9)), ROUND_TOL);
        to_d(R, Rd, 9);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) Rt[3 * i + j] = Rd[3 * j + i];
        mul33(Rd, Rt, RRt);
        for (int k = 0; k < 9; ++k) RRt[k] -= (k % 4 == 0) ? 1.0 : 0.0;
        double o = 0.0;
        for (int k = 0; k < 9; ++k) o = fmax(o, fabs(RRt[k]));
        double det = Rd[0] * (Rd[4] * Rd[8] - Rd[5] * Rd[7]) - Rd[1] * (Rd[3] * Rd[8] - Rd[5] * Rd[6]) +
                     Rd[2] * (Rd[3] * Rd[7] - Rd[4] * Rd[6]);
        o = fmax(o, fabs(det - 1.0));
        ASSERT_LE(worst_update(&worst_o, o), ROUND_TOL);
    }
    /* Convention spot checks: yaw maps x to y, roll maps y to z. */
    assert_int_equal(mdyn_rpy_to_matrix(C0, C0, TR(PI / 2), R), MDYN_OK);
    ASSERT_LE(fabs(TD(R[3]) - 1.0) + fabs(TD(R[0])) + fabs(TD(R[6])), ROUND_TOL);
    assert_int_equal(mdyn_rpy_to_matrix(TR(PI / 2), C0, C0, R), MDYN_OK);
    ASSERT_LE(fabs(TD(R[7]) - 1.0) + fabs(TD(R[1])) + fabs(TD(R[4])), ROUND_TOL);
    print_message("    rpy: worst entry err %.3e, worst orthonormality %.3e\n", worst, worst_o);
}

static void test_pose_compose(void **state)
{
    double worst = 0.0;
    (void)state;
    tu_seed(404);
    for (int t = 0; t < 30; ++t) {
        mdyn_real R1[9], p1[3], R2[9], p2[3], R[9], p[3];
        double R1d[9], R2d[9], p1d[3], p2d[3], Re[9], pe[3];
        random_pose(R1, p1);
        random_pose(R2, p2);
        mdyn_pose_compose(R1, p1, R2, p2, R, p);
        to_d(R1, R1d, 9);
        to_d(R2, R2d, 9);
        to_d(p1, p1d, 3);
        to_d(p2, p2d, 3);
        mul33(R1d, R2d, Re);
        mulv3(R1d, p2d, pe);
        for (int k = 0; k < 3; ++k) pe[k] += p1d[k];
        ASSERT_LE(worst_update(&worst, max_abs_diff(R, Re, 9)), ROUND_TOL);
        ASSERT_LE(worst_update(&worst, max_abs_diff(p, pe, 3)), ROUND_TOL);
    }
    print_message("    pose_compose: worst err %.3e\n", worst);
}

static void test_inertia_in_frame(void **state)
{
    static mdyn_model a, b;
    double worst = 0.0;
    (void)state;
    tu_seed(505);
    tu_random_model(&a, 3, 0, 1);
    memcpy(&b, &a, sizeof a);
    for (int t = 0; t < 30; ++t) {
        int j = t % 3;
        mdyn_real R[9], p[3], mass, com[3], in[6], com2[3], in2[6], ga[10], gb[10];
        double Rd[9], pd[3], cd[3], id[6], c2[3], i2[6], ref[10];
        random_pose(R, p);
        if (t == 0) memcpy(R, ident, sizeof R); /* pure translation */
        tu_random_inertia(&mass, com, in);
        to_d(R, Rd, 9);
        to_d(p, pd, 3);
        to_d(com, cd, 3);
        to_d(in, id, 6);
        body_to_frame(Rd, pd, cd, id, c2, i2);
        to_r(c2, com2, 3);
        to_r(i2, in2, 6);
        assert_int_equal(mdyn_model_set_link_inertia_in_frame(&a, j, R, p, mass, com, in), MDYN_OK);
        assert_int_equal(mdyn_model_set_link_inertia(&b, j, mass, com2, in2), MDYN_OK);
        /* stored link parameters are in the joint frame */
        inertia_to_array(&a.joint[j].link, ga);
        ref[0] = TD(mass);
        memcpy(ref + 1, c2, sizeof c2);
        memcpy(ref + 4, i2, sizeof i2);
        ASSERT_LE(worst_update(&worst, tu_rel_err_d(ga, ref, 10, 1e-12)), ROUND_TOL);
        /* and the derived body equals the hand-transformed body's */
        body_to_array(&a.joint[j].body, ga);
        body_to_array(&b.joint[j].body, gb);
        ASSERT_LE(worst_update(&worst, tu_rel_err(ga, gb, 10, 1e-12)), ROUND_TOL);
    }
    assert_int_equal(mdyn_model_check(&a), MDYN_OK);
    print_message("    inertia in frame: worst rel err %.3e\n", worst);
}

/* The link inertia of joint j of m, in double. */
static void link_d(const mdyn_model *m, int j, double *mass, double *c, double *I)
{
    *mass = TD(m->joint[j].link.mass);
    to_d(m->joint[j].link.com, c, 3);
    to_d(m->joint[j].link.inertia, I, 6);
}

static void test_merge_fixed_body(void **state)
{
    static mdyn_model a, b, snap;
    double worst = 0.0, worst_dyn = 0.0;
    (void)state;
    tu_seed(606);

    /* Parameters: merging equals the hand-lumped inertia. */
    for (int t = 0; t < 20; ++t) {
        mdyn_real R[9], p[3], mass, com[3], in[6], got[10], gb[10], cr[3], ir[6];
        double Rd[9], pd[3], cd[3], id[6], c2[3], i2[6], m1, c1[3], I1[6], mt, ct[3], It[6], ref[10];
        tu_random_model(&a, 2, 0, 1);
        memcpy(&b, &a, sizeof a);
        int j = t % 2;
        if (t == 3) /* merging into a massless link */
            assert_int_equal(mdyn_model_set_link_inertia(&a, j, C0, zero3, zero6), MDYN_OK);
        random_pose(R, p);
        tu_random_inertia(&mass, com, in);
        link_d(&a, j, &m1, c1, I1);
        to_d(R, Rd, 9);
        to_d(p, pd, 3);
        to_d(com, cd, 3);
        to_d(in, id, 6);
        body_to_frame(Rd, pd, cd, id, c2, i2);
        combine(m1, c1, I1, TD(mass), c2, i2, &mt, ct, It);
        assert_int_equal(mdyn_model_merge_fixed_body(&a, j, R, p, mass, com, in), MDYN_OK);
        inertia_to_array(&a.joint[j].link, got);
        ref[0] = mt;
        memcpy(ref + 1, ct, sizeof ct);
        memcpy(ref + 4, It, sizeof It);
        ASSERT_LE(worst_update(&worst, tu_rel_err_d(got, ref, 10, 1e-12)), ROUND_TOL);
        to_r(ct, cr, 3);
        to_r(It, ir, 6);
        assert_int_equal(mdyn_model_set_link_inertia(&b, j, TR(mt), cr, ir), MDYN_OK);
        body_to_array(&a.joint[j].body, got);
        body_to_array(&b.joint[j].body, gb);
        ASSERT_LE(worst_update(&worst, tu_rel_err(got, gb, 10, 1e-12)), ROUND_TOL);
        assert_int_equal(mdyn_model_check(&a), MDYN_OK);
    }

    /* Dynamics: a 2-link arm whose link 1 carries a merged body behaves as
     * one with the combined inertia set directly. */
    for (int t = 0; t < 10; ++t) {
        static mdyn_data d;
        static mdyn_mass_data md;
        mdyn_real R[9], p[3], mass, com[3], in[6], cr[3], ir[6];
        mdyn_real q[2], ga[2], gb[2], g0[2], Ma[4], Mb[4];
        double Rd[9], pd[3], cd[3], id[6], c2[3], i2[6], m1, c1[3], I1[6], mt, ct[3], It[6];
        tu_random_model(&a, 2, 0, t % 2);
        memcpy(&b, &a, sizeof a);
        random_pose(R, p);
        tu_random_inertia(&mass, com, in);
        link_d(&a, 1, &m1, c1, I1);
        to_d(R, Rd, 9);
        to_d(p, pd, 3);
        to_d(com, cd, 3);
        to_d(in, id, 6);
        body_to_frame(Rd, pd, cd, id, c2, i2);
        combine(m1, c1, I1, TD(mass), c2, i2, &mt, ct, It);
        to_r(ct, cr, 3);
        to_r(It, ir, 6);
        tu_random_vector(q, 2, 2.0);
        assert_int_equal(mdyn_gravity(&a, &d, q, g0), MDYN_OK);
        assert_int_equal(mdyn_model_merge_fixed_body(&a, 1, R, p, mass, com, in), MDYN_OK);
        assert_int_equal(mdyn_model_set_link_inertia(&b, 1, TR(mt), cr, ir), MDYN_OK);
        assert_int_equal(mdyn_gravity(&a, &d, q, ga), MDYN_OK);
        assert_int_equal(mdyn_gravity(&b, &d, q, gb), MDYN_OK);
        assert_true(tu_rel_err(ga, g0, 2, 1e-9) > 1e-3); /* the merge mattered */
        ASSERT_LE(worst_update(&worst_dyn, tu_rel_err(ga, gb, 2, 1e-9)), TU_TOL_TIGHT);
        assert_int_equal(mdyn_mass_matrix(&a, &md, q, Ma), MDYN_OK);
        assert_int_equal(mdyn_mass_matrix(&b, &md, q, Mb), MDYN_OK);
        ASSERT_LE(worst_update(&worst_dyn, tu_rel_err(Ma, Mb, 4, 1e-9)), TU_TOL_TIGHT);
    }

    /* A massless, inertia-free fixed body (a URDF frame) changes nothing. */
    {
        mdyn_real R[9], p[3], got[10], ref[10];
        tu_random_model(&a, 2, 0, 0);
        memcpy(&b, &a, sizeof a);
        random_pose(R, p);
        assert_int_equal(mdyn_model_merge_fixed_body(&a, 0, R, p, C0, zero3, zero6), MDYN_OK);
        inertia_to_array(&a.joint[0].link, got);
        inertia_to_array(&b.joint[0].link, ref);
        ASSERT_LE(tu_rel_err(got, ref, 10, 1e-12), ROUND_TOL);
        body_to_array(&a.joint[0].body, got);
        body_to_array(&b.joint[0].body, ref);
        ASSERT_LE(tu_rel_err(got, ref, 10, 1e-12), ROUND_TOL);
        /* ... also on a massless link: no 0/0 */
        assert_int_equal(mdyn_model_set_link_inertia(&a, 1, C0, zero3, zero6), MDYN_OK);
        assert_int_equal(mdyn_model_merge_fixed_body(&a, 1, R, p, C0, zero3, zero6), MDYN_OK);
        assert_true(mdyn_eq(a.joint[1].link.mass, C0));
        assert_int_equal(mdyn_model_check(&a), MDYN_OK);
    }

    /* parent = -1: accepted, nothing changes. */
    {
        mdyn_real R[9], p[3], mass, com[3], in[6];
        tu_random_model(&a, 3, 1, 1);
        random_pose(R, p);
        tu_random_inertia(&mass, com, in);
        memcpy(&snap, &a, sizeof a);
        assert_int_equal(mdyn_model_merge_fixed_body(&a, -1, R, p, mass, com, in), MDYN_OK);
        assert_memory_equal(&a, &snap, sizeof a);
    }
    print_message("    merge: worst parameter rel err %.3e, worst gravity/M rel err %.3e\n", worst,
                  worst_dyn);
}

static void test_payload(void **state)
{
    static mdyn_model m, c, orig, only_b;
    static mdyn_data d;
    static mdyn_mass_data md;
    double worst = 0.0;
    (void)state;
    tu_seed(707);
    for (int t = 0; t < 10; ++t) {
        mdyn_real q[4], g0[4], g1[4], g2[4], gc[4], M1[16], Mc[16], mass, com[3], in[6];
        mdyn_real cr[3], ir[6], got[10], ref[10];
        mdyn_body_inertia body0;
        double m1, c1[3], I1[6], mt, ct[3], It[6], cd[3], id[6];
        int j = 1 + t % 3;
        tu_random_model(&m, 4, t % 2, 1);
        memcpy(&c, &m, sizeof m);
        memcpy(&orig, &m, sizeof m);
        tu_random_vector(q, 4, 2.0);
        tu_random_inertia(&mass, com, in);
        assert_int_equal(mdyn_gravity(&m, &d, q, g0), MDYN_OK);
        memcpy(&body0, &m.joint[j].body, sizeof body0);

        assert_int_equal(mdyn_model_set_payload(&m, j, mass, com, in), MDYN_OK);
        assert_true(mdyn_eq(m.joint[j].payload.mass, mass));
        assert_memory_equal(m.joint[j].payload.com, com, sizeof com);
        assert_memory_equal(m.joint[j].payload.inertia, in, sizeof in);
        assert_int_equal(mdyn_model_check(&m), MDYN_OK);
        assert_int_equal(mdyn_gravity(&m, &d, q, g1), MDYN_OK);
        assert_int_equal(mdyn_mass_matrix(&m, &md, q, M1), MDYN_OK);

        /* the same mass added to the link directly */
        link_d(&c, j, &m1, c1, I1);
        to_d(com, cd, 3);
        to_d(in, id, 6);
        combine(m1, c1, I1, TD(mass), cd, id, &mt, ct, It);
        to_r(ct, cr, 3);
        to_r(It, ir, 6);
        assert_int_equal(mdyn_model_set_link_inertia(&c, j, TR(mt), cr, ir), MDYN_OK);
        assert_int_equal(mdyn_gravity(&c, &d, q, gc), MDYN_OK);
        assert_int_equal(mdyn_mass_matrix(&c, &md, q, Mc), MDYN_OK);
        ASSERT_LE(worst_update(&worst, tu_rel_err(g1, gc, 4, 1e-9)), TU_TOL_TIGHT);
        ASSERT_LE(worst_update(&worst, tu_rel_err(M1, Mc, 16, 1e-9)), TU_TOL_TIGHT);
        body_to_array(&m.joint[j].body, got);
        body_to_array(&c.joint[j].body, ref);
        ASSERT_LE(worst_update(&worst, tu_rel_err(got, ref, 10, 1e-12)), ROUND_TOL);

        /* replacing: payload A then B equals B alone */
        memcpy(&only_b, &orig, sizeof m);
        {
            mdyn_real mb, cb[3], ib[6];
            tu_random_inertia(&mb, cb, ib);
            assert_int_equal(mdyn_model_set_payload(&m, j, mb, cb, ib), MDYN_OK);
            assert_int_equal(mdyn_model_set_payload(&only_b, j, mb, cb, ib), MDYN_OK);
            body_to_array(&m.joint[j].body, got);
            body_to_array(&only_b.joint[j].body, ref);
            ASSERT_LE(worst_update(&worst, tu_rel_err(got, ref, 10, 1e-12)), ROUND_TOL);
        }

        /* removing restores the gravity torques exactly */
        assert_int_equal(mdyn_model_set_payload(&m, j, C0, zero3, zero6), MDYN_OK);
        assert_true(mdyn_eq(m.joint[j].payload.mass, C0));
        assert_int_equal(mdyn_gravity(&m, &d, q, g2), MDYN_OK);
        assert_memory_equal(g2, g0, sizeof g0);
        assert_memory_equal(&m.joint[j].body, &body0, sizeof body0);
        assert_int_equal(mdyn_model_check(&m), MDYN_OK);
    }
    print_message("    payload: worst rel err vs link-lumped %.3e\n", worst);
}

#define DH_N 4

static void random_dh_rows(mdyn_dh_row rows[DH_N])
{
    for (int i = 0; i < DH_N; ++i) {
        rows[i].type = (i == 2) ? MDYN_JOINT_PRISMATIC : MDYN_JOINT_REVOLUTE;
        rows[i].a = TR(tu_uniform(-0.5, 0.5));
        rows[i].alpha = TR(tu_uniform(-PI, PI));
        rows[i].d = TR(tu_uniform(-0.5, 0.5));
        rows[i].theta = TR(tu_uniform(-PI, PI));
    }
}

/* Frame pose reached by the library: link i's joint frame, composed with
 * mdyn_dh_link_frame of its row for the standard convention. */
static void lib_dh_frame(const mdyn_model *m, mdyn_dh_convention conv, const mdyn_dh_row *row,
                         const mdyn_real *q, int link, mdyn_real R[9], mdyn_real p[3])
{
    static mdyn_data d;
    mdyn_real Rj[9], pj[3], Rl[9], pl[3];
    assert_int_equal(mdyn_fk(m, &d, q, link, Rj, pj), MDYN_OK);
    assert_int_equal(mdyn_dh_link_frame(conv, row, Rl, pl), MDYN_OK);
    mdyn_pose_compose(Rj, pj, Rl, pl, R, p);
}

static void test_dh_chains(void **state)
{
    static mdyn_model ms, mm, mp;
    mdyn_dh_row rows[DH_N], mrows[DH_N];
    double worst = 0.0, worst_same = 0.0;
    (void)state;
    tu_seed(808);
    for (int trial = 0; trial < 5; ++trial) {
        random_dh_rows(rows);
        /* the same arm in modified DH: row i holds (a_{i-1}, alpha_{i-1}, d_i, theta_i) */
        for (int i = 0; i < DH_N; ++i) {
            mrows[i] = rows[i];
            mrows[i].a = (i == 0) ? C0 : rows[i - 1].a;
            mrows[i].alpha = (i == 0) ? C0 : rows[i - 1].alpha;
        }
        mdyn_model_init(&ms);
        mdyn_model_init(&mm);
        assert_int_equal(mdyn_model_add_dh_chain(&ms, MDYN_DH_STANDARD, -1, rows, DH_N), 0);
        assert_int_equal(mdyn_model_add_dh_chain(&mm, MDYN_DH_MODIFIED, -1, rows, DH_N), 0);
        assert_int_equal(ms.n, DH_N);
        assert_int_equal(mm.n, DH_N);
        for (int i = 0; i < DH_N; ++i) {
            assert_int_equal(ms.joint[i].type, rows[i].type);
            assert_int_equal(mm.joint[i].type, rows[i].type);
            assert_int_equal(ms.joint[i].axis_code, MDYN_AXIS_Z);
            assert_int_equal(mm.joint[i].axis_code, MDYN_AXIS_Z);
            assert_int_equal(ms.joint[i].parent, i - 1);
            assert_int_equal(mm.joint[i].parent, i - 1);
        }
        assert_int_equal(mdyn_model_check(&ms), MDYN_OK);
        assert_int_equal(mdyn_model_check(&mm), MDYN_OK);

        /* attached below an existing joint */
        mdyn_model_init(&mp);
        {
            mdyn_real R[9], p[3];
            random_pose(R, p);
            assert_int_equal(mdyn_model_add_joint(&mp, -1, MDYN_JOINT_REVOLUTE, R, p, axis_z), 0);
        }
        assert_int_equal(mdyn_model_add_dh_chain(&mp, MDYN_DH_MODIFIED, 0, rows, DH_N), 1);
        assert_int_equal(mp.n, DH_N + 1);

        for (int s = 0; s < 10; ++s) {
            mdyn_real q[DH_N + 1], R[9], p[3], R2[9], p2[3];
            double Ts[16], Tm[16], A[16];
            tu_random_vector(q, DH_N + 1, 2.0);
            h_ident(Ts);
            h_ident(Tm);
            for (int i = 0; i < DH_N; ++i) {
                dh_standard_h(&rows[i], TD(q[i]), A);
                h_apply(Ts, A);
                dh_modified_h(&rows[i], TD(q[i]), A);
                h_apply(Tm, A);
                lib_dh_frame(&ms, MDYN_DH_STANDARD, &rows[i], q, i, R, p);
                ASSERT_LE(worst_update(&worst, pose_err(R, p, Ts)), DH_TOL);
                lib_dh_frame(&mm, MDYN_DH_MODIFIED, &rows[i], q, i, R, p);
                ASSERT_LE(worst_update(&worst, pose_err(R, p, Tm)), DH_TOL);
            }
            /* below joint 0 of mp: fk(0) * modified product */
            {
                static mdyn_data d;
                mdyn_real R0[9], p0[3];
                double T0[16], Tq[16];
                assert_int_equal(mdyn_fk(&mp, &d, q, 0, R0, p0), MDYN_OK);
                h_from_pose(R0, p0, T0);
                h_ident(Tq);
                for (int i = 0; i < DH_N; ++i) {
                    dh_modified_h(&rows[i], TD(q[i + 1]), A);
                    h_apply(Tq, A);
                }
                h_mul(T0, Tq, Tq);
                assert_int_equal(mdyn_fk(&mp, &d, q, DH_N, R, p), MDYN_OK);
                ASSERT_LE(worst_update(&worst, pose_err(R, p, Tq)), DH_TOL);
            }
            /* the same arm described both ways: standard DH frame n equals
             * modified frame n followed by Tx(a_n) Rx(alpha_n) */
            {
                static mdyn_model mm2;
                mdyn_real Rt[9], pt[3];
                double Tt[16], B[16];
                mdyn_model_init(&mm2);
                assert_int_equal(mdyn_model_add_dh_chain(&mm2, MDYN_DH_MODIFIED, -1, mrows, DH_N), 0);
                lib_dh_frame(&ms, MDYN_DH_STANDARD, &rows[DH_N - 1], q, DH_N - 1, R, p);
                lib_dh_frame(&mm2, MDYN_DH_MODIFIED, &mrows[DH_N - 1], q, DH_N - 1, R2, p2);
                h_trans(TD(rows[DH_N - 1].a), 0.0, 0.0, Tt);
                h_rotx(TD(rows[DH_N - 1].alpha), B);
                h_apply(Tt, B);
                for (int i = 0; i < 3; ++i) {
                    for (int j = 0; j < 3; ++j) Rt[3 * i + j] = TR(Tt[4 * i + j]);
                    pt[i] = TR(Tt[4 * i + 3]);
                }
                mdyn_real R3[9], p3[3];
                double Tstd[16];
                mdyn_pose_compose(R2, p2, Rt, pt, R3, p3);
                h_from_pose(R, p, Tstd);
                ASSERT_LE(worst_update(&worst_same, pose_err(R3, p3, Tstd)), DH_TOL);
            }
        }
    }

    /* mdyn_dh_link_frame by its definition */
    for (int i = 0; i < DH_N; ++i) {
        mdyn_real R[9], p[3];
        double T[16], A[16];
        assert_int_equal(mdyn_dh_link_frame(MDYN_DH_MODIFIED, &rows[i], R, p), MDYN_OK);
        h_ident(T);
        ASSERT_LE(pose_err(R, p, T), 0.0);
        assert_int_equal(mdyn_dh_link_frame(MDYN_DH_STANDARD, &rows[i], R, p), MDYN_OK);
        h_trans(TD(rows[i].a), 0.0,
                (rows[i].type == MDYN_JOINT_REVOLUTE) ? TD(rows[i].d) : 0.0, T);
        h_rotx(TD(rows[i].alpha), A);
        h_apply(T, A);
        ASSERT_LE(worst_update(&worst, pose_err(R, p, T)), ROUND_TOL);
    }
    print_message("    DH: worst pose err %.3e, standard vs modified %.3e\n", worst, worst_same);
}

static void test_setters(void **state)
{
    static mdyn_model m;
    mdyn_body_inertia body[3];
    const mdyn_real g[3] = {MDYN_REAL_C(0.5), MDYN_REAL_C(-1.25), MDYN_REAL_C(9.5)};
    (void)state;
    tu_seed(909);
    tu_random_model(&m, 3, 0, 1);
    for (int j = 0; j < 3; ++j) body[j] = m.joint[j].body;

    assert_int_equal(mdyn_model_set_gravity(&m, g), MDYN_OK);
    assert_memory_equal(m.gravity, g, sizeof g);

    assert_int_equal(mdyn_model_set_armature(&m, 1, MDYN_REAL_C(0.25)), MDYN_OK);
    assert_true(mdyn_eq(m.joint[1].armature, MDYN_REAL_C(0.25)));
    assert_int_equal(mdyn_model_set_armature(&m, 2, C0), MDYN_OK);
    assert_true(mdyn_eq(m.joint[2].armature, C0));

    assert_int_equal(mdyn_model_set_friction(&m, 0, MDYN_REAL_C(0.1), MDYN_REAL_C(0.2),
                                             MDYN_REAL_C(0.03)), MDYN_OK);
    assert_true(mdyn_eq(m.joint[0].viscous, MDYN_REAL_C(0.1)));
    assert_true(mdyn_eq(m.joint[0].coulomb, MDYN_REAL_C(0.2)));
    ASSERT_LE(fabs(TD(m.joint[0].coulomb_rate) * TD(MDYN_REAL_C(0.03)) - 1.0), ROUND_TOL);
    assert_int_equal(mdyn_model_set_friction(&m, 1, C0, C0, TINY_VEL), MDYN_OK);
    assert_true(mdyn_eq(m.joint[1].viscous, C0) && mdyn_eq(m.joint[1].coulomb, C0));
    ASSERT_LE(fabs(TD(m.joint[1].coulomb_rate) * TD(TINY_VEL) - 1.0), ROUND_TOL);

    assert_int_equal(mdyn_model_set_limits(&m, 2, MDYN_REAL_C(-1.5), MDYN_REAL_C(2.5),
                                           MDYN_REAL_C(3.0), MDYN_REAL_C(40.0)), MDYN_OK);
    assert_true(mdyn_eq(m.joint[2].q_min, MDYN_REAL_C(-1.5)));
    assert_true(mdyn_eq(m.joint[2].q_max, MDYN_REAL_C(2.5)));
    assert_true(mdyn_eq(m.joint[2].qd_max, MDYN_REAL_C(3.0)));
    assert_true(mdyn_eq(m.joint[2].tau_max, MDYN_REAL_C(40.0)));
    /* no limit, a locked joint (q_min == q_max), zero velocity/torque limits */
    assert_int_equal(mdyn_model_set_limits(&m, 0, MDYN_NO_LOWER_LIMIT, MDYN_NO_LIMIT, MDYN_NO_LIMIT,
                                           MDYN_NO_LIMIT), MDYN_OK);
    assert_true(mdyn_eq(m.joint[0].q_min, MDYN_NO_LOWER_LIMIT) && mdyn_eq(m.joint[0].q_max, MDYN_NO_LIMIT));
    assert_int_equal(mdyn_model_set_limits(&m, 1, MDYN_REAL_C(0.5), MDYN_REAL_C(0.5), C0, C0), MDYN_OK);
    assert_true(mdyn_eq(m.joint[1].q_min, MDYN_REAL_C(0.5)) && mdyn_eq(m.joint[1].q_max, MDYN_REAL_C(0.5)));
    assert_true(mdyn_eq(m.joint[1].qd_max, C0) && mdyn_eq(m.joint[1].tau_max, C0));

    /* none of these touch the derived inertia */
    for (int j = 0; j < 3; ++j) assert_memory_equal(&m.joint[j].body, &body[j], sizeof body[j]);
    assert_int_equal(mdyn_model_check(&m), MDYN_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_init_defaults),
        cmocka_unit_test(test_add_joint_indices_and_defaults),
        cmocka_unit_test(test_axis_codes),
        cmocka_unit_test(test_axis_renormalised),
        cmocka_unit_test(test_set_link_inertia),
        cmocka_unit_test(test_rpy_to_matrix),
        cmocka_unit_test(test_pose_compose),
        cmocka_unit_test(test_inertia_in_frame),
        cmocka_unit_test(test_merge_fixed_body),
        cmocka_unit_test(test_payload),
        cmocka_unit_test(test_dh_chains),
        cmocka_unit_test(test_setters),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
