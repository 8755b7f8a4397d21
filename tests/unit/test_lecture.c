/*
 * test_lecture.c - mdyn against the dynamics lecture (MECEE 4602, sections
 * 1.1-1.4): the worked example poses of section 1.3, and the closed-form
 * Lagrangian models of the 2-link planar arm with point masses (eq. 22/23)
 * and with uniform rods (section 1.4, derived below), at random states and
 * random parameters.
 *
 * Tolerances (norm-wise relative, tu_rel_err):
 *   double: 1e-12 everywhere (rounding only; measured worst errors are
 *           printed by each test case);
 *   float:  5e-5 (LEC_TOL_FLOAT), 2e-4 for forward dynamics (LEC_TOL_FD);
 *           measured worst 1e-5 and 4.7e-5. The references are computed in double from
 *           the float-rounded parameters and states, so the float error is
 *           float rounding inside mdyn, amplified by cond(M) for
 *           forward dynamics;
 *   fixed:  see LEC_TOL_RAND below (quantisation is absolute).
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>

#include "mdyn/mdyn.h"
#include "test_util.h"

#if MDYN_SCALAR_IS_DOUBLE
#define LEC_TOL 1e-12
#define LEC_TOL_FD 1e-12
#elif MDYN_SCALAR_IS_FIXED
/* fixed (Q16.16, step 1.5e-5 absolute): the worked poses 2e-5 (measured
 * 3.8e-6, LEC_TOL; 9.3e-7 for forward dynamics, LEC_TOL_FD). */
#define LEC_TOL 2e-5
#define LEC_TOL_FD 2e-5
/* The random states: a quantisation error is absolute, so where a result
 * cancels to nearly zero its error against the floor (1e-3 of the scale,
 * LEC_FLOOR_FRAC) is a few steps over a floor as small as 3e-4: 5e-3
 * (measured 2.5e-3, the potential energy of a light short arm; 5.9e-4 for
 * RNEA). Forward dynamics multiplies the torque quantisation by cond(M):
 * 1e-2 (measured 4.9e-3). */
#define LEC_TOL_RAND 5e-3
#define LEC_TOL_FD_RAND 1e-2
#else
/* float: eps = 6e-8; a few hundred eps covers the O(10) roundings of each
 * output times cond(M) of these arms. */
#define LEC_TOL_FLOAT 5e-5
#define LEC_TOL LEC_TOL_FLOAT
/* Forward dynamics solves with M, so its float error is the torque rounding
 * times cond(M); 4 times the general one. */
#define LEC_TOL_FD 2e-4
#endif
#ifndef LEC_TOL_RAND
/* Floating point: the random states share the tolerances of the poses. */
#define LEC_TOL_RAND LEC_TOL
#define LEC_TOL_FD_RAND LEC_TOL_FD
#endif

/* Below this magnitude (in units of the quantity's natural scale, see
 * scale_*) a norm-wise relative error is measured against the scale
 * instead: rounding errors are relative to the terms that are summed, not to
 * a result that cancels to nearly zero. */
#define LEC_FLOOR_FRAC 1e-3

static const double lec_pi = 3.14159265358979323846;

/* ---- Parameters and helpers ------------------------------------------- */

typedef struct arm_params {
    double m1, m2, l1, l2, g;
    int distributed; /* 0: point masses at link ends (1.1), 1: rods (1.4) */
} arm_params;

/* The value the model actually stores, so that the double reference uses
 * exactly the float build's parameters too. */
static double rr(double x) { return TD(TR(x)); }

static void build_arm(mdyn_model *m, arm_params *p)
{
    p->m1 = rr(p->m1);
    p->m2 = rr(p->m2);
    p->l1 = rr(p->l1);
    p->l2 = rr(p->l2);
    p->g = rr(p->g);
    if (p->distributed)
        tu_lecture_distributed(m, p->m1, p->m2, p->l1, p->l2, p->g);
    else
        tu_lecture_point_mass(m, p->m1, p->m2, p->l1, p->l2, p->g);
    assert_int_equal(mdyn_model_check(m), MDYN_OK);
}

/* Natural magnitude of gravity torques / potential energy: every centre of
 * mass at full reach. */
static double scale_gravity(const arm_params *p)
{
    return p->g * (p->m1 * p->l1 + p->m2 * (p->l1 + p->l2));
}

/* Natural magnitude of the inertia matrix entries. */
static double scale_inertia(const arm_params *p)
{
    return (p->m1 + p->m2) * (p->l1 + p->l2) * (p->l1 + p->l2);
}

static void to_double(const mdyn_real *x, double *y, int n)
{
    for (int i = 0; i < n; ++i) y[i] = TD(x[i]);
}

static void to_real(const double *x, mdyn_real *y, int n)
{
    for (int i = 0; i < n; ++i) y[i] = TR(x[i]);
}

static void matvec2(const double A[4], const double x[2], double y[2])
{
    y[0] = A[0] * x[0] + A[1] * x[1];
    y[1] = A[2] * x[0] + A[3] * x[1];
}

/* Checks got against ref (norm-wise relative with the given floor), keeps
 * the worst error seen, and on failure prints everything needed to
 * reproduce it. */
static void check_close(const char *what, const mdyn_real *got, const double *ref, int n,
                        double floor, double tol, double *worst)
{
    double e = tu_rel_err_d(got, ref, (size_t)n, floor);
    if (!(e <= *worst)) *worst = e;
    if (!(e <= tol)) {
        print_error("%s: relative error %.3e > %.1e (floor %.3e)\n", what, e, tol, floor);
        for (int i = 0; i < n; ++i)
            print_error("  [%d] got %.17g expected %.17g\n", i, TD(got[i]), ref[i]);
        fail();
    }
}

/* ---- Closed-form models ----------------------------------------------- */

/*
 * Point masses (section 1.1), q = 0 hanging down, eq. (23):
 *   M = [[(m1+m2) l1^2 + m2 l2^2 + 2 m2 l1 l2 C2,  m2 l2^2 + m2 l1 l2 C2],
 *        [m2 l2^2 + m2 l1 l2 C2,                   m2 l2^2]]
 *   C = [[-h qd2, -h (qd1 + qd2)], [h qd1, 0]],   h = m2 l1 l2 S2
 *   G = (g (m1+m2) l1 S1 + g m2 l2 S12,  g m2 l2 S12)
 * (The intermediate steps (19)-(20) of the lecture drop an l2 and double the
 * qd2^2 term; (22)/(23) are right, and agree with the Christoffel symbols of
 * this M.)
 *
 * Uniform rods (section 1.4), q = 0 along +x. Kinetic energy from (29)-(33)
 * plus the rotations (30)-(31), with I_i = m_i l_i^2 / 12:
 *   K = 1/2 m1 l1^2/4 qd1^2 + 1/2 I1 qd1^2
 *     + 1/2 m2 [(l1^2 + l2^2/4 + l1 l2 C2) qd1^2 + l2^2/4 qd2^2
 *               + (l2^2/2 + l1 l2 C2) qd1 qd2] + 1/2 I2 (qd1 + qd2)^2.
 * Reading M off K = 1/2 qd^T M qd (the qd1 qd2 coefficient is M12):
 *   M11 = m1 l1^2/3 + m2 (l1^2 + l2^2/3 + l1 l2 C2)
 *   M12 = m2 (l2^2/3 + l1 l2 C2 / 2),   M22 = m2 l2^2 / 3.
 * Only M11 and M12 depend on q, through q2: dM11/dq2 = -2h, dM12/dq2 = -h,
 * with h = m2 l1 l2 S2 / 2. Christoffel symbols
 * c_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i):
 *   c_112 = c_121 = c_122 = -h,  c_211 = h,  all others 0,
 * so C_ij = sum_k c_ijk qd_k has the same form as (23) with this h.
 * Potential (34): P = g m1 l1/2 S1 + g m2 (l1 S1 + l2/2 S12), so
 *   G = dP/dq = (g m1 l1/2 C1 + g m2 (l1 C1 + l2/2 C12),  g m2 l2/2 C12).
 */
static void ref_mass(const arm_params *p, const double q[2], double M[4])
{
    const double c2 = cos(q[1]);
    if (!p->distributed) {
        M[0] = (p->m1 + p->m2) * p->l1 * p->l1 + p->m2 * p->l2 * p->l2 +
               2.0 * p->m2 * p->l1 * p->l2 * c2;
        M[1] = p->m2 * p->l2 * p->l2 + p->m2 * p->l1 * p->l2 * c2;
        M[3] = p->m2 * p->l2 * p->l2;
    } else {
        M[0] = p->m1 * p->l1 * p->l1 / 3.0 +
               p->m2 * (p->l1 * p->l1 + p->l2 * p->l2 / 3.0 + p->l1 * p->l2 * c2);
        M[1] = p->m2 * (p->l2 * p->l2 / 3.0 + 0.5 * p->l1 * p->l2 * c2);
        M[3] = p->m2 * p->l2 * p->l2 / 3.0;
    }
    M[2] = M[1];
}

/* dM/dt = dM/dq2 * qd2 (M depends on q2 only). */
static void ref_mass_dot(const arm_params *p, const double q[2], const double qd[2],
                         double Md[4])
{
    const double h = p->m2 * p->l1 * p->l2 * sin(q[1]) * (p->distributed ? 0.5 : 1.0);
    Md[0] = -2.0 * h * qd[1];
    Md[1] = Md[2] = -h * qd[1];
    Md[3] = 0.0;
}

static void ref_coriolis(const arm_params *p, const double q[2], const double qd[2],
                         double C[4])
{
    const double h = p->m2 * p->l1 * p->l2 * sin(q[1]) * (p->distributed ? 0.5 : 1.0);
    C[0] = -h * qd[1];
    C[1] = -h * (qd[0] + qd[1]);
    C[2] = h * qd[0];
    C[3] = 0.0;
}

static void ref_gravity(const arm_params *p, const double q[2], double G[2])
{
    if (!p->distributed) {
        const double s1 = sin(q[0]), s12 = sin(q[0] + q[1]);
        G[0] = p->g * (p->m1 + p->m2) * p->l1 * s1 + p->g * p->m2 * p->l2 * s12;
        G[1] = p->g * p->m2 * p->l2 * s12;
    } else {
        const double c1 = cos(q[0]), c12 = cos(q[0] + q[1]);
        G[0] = p->g * p->m1 * p->l1 * 0.5 * c1 + p->g * p->m2 * (p->l1 * c1 + 0.5 * p->l2 * c12);
        G[1] = p->g * p->m2 * p->l2 * 0.5 * c12;
    }
}

/* Energies straight from the lecture's expressions, not through M. */
static void ref_energy(const arm_params *p, const double q[2], const double qd[2], double *K,
                       double *P)
{
    const double c2 = cos(q[1]), w2 = qd[0] + qd[1];
    if (!p->distributed) {
        /* (15) with the sign of (12)-(13): P = -g m1 l1 C1 - g m2 (l1 C1 + l2 C12). */
        const double c1 = cos(q[0]), c12 = cos(q[0] + q[1]);
        *K = 0.5 * (p->m1 + p->m2) * p->l1 * p->l1 * qd[0] * qd[0] +
             0.5 * p->m2 * p->l2 * p->l2 * w2 * w2 +
             p->m2 * p->l1 * p->l2 * c2 * (qd[0] * qd[0] + qd[0] * qd[1]);
        *P = -p->g * p->m1 * p->l1 * c1 - p->g * p->m2 * (p->l1 * c1 + p->l2 * c12);
    } else {
        /* (29)-(33) with I_i = m_i l_i^2 / 12, and (34). */
        const double s1 = sin(q[0]), s12 = sin(q[0] + q[1]);
        const double I1 = p->m1 * p->l1 * p->l1 / 12.0, I2 = p->m2 * p->l2 * p->l2 / 12.0;
        const double v1sq = 0.25 * p->l1 * p->l1 * qd[0] * qd[0];
        const double v2sq = (p->l1 * p->l1 + 0.25 * p->l2 * p->l2 + p->l1 * p->l2 * c2) * qd[0] * qd[0] +
                            0.25 * p->l2 * p->l2 * qd[1] * qd[1] +
                            (0.5 * p->l2 * p->l2 + p->l1 * p->l2 * c2) * qd[0] * qd[1];
        *K = 0.5 * p->m1 * v1sq + 0.5 * I1 * qd[0] * qd[0] + 0.5 * p->m2 * v2sq +
             0.5 * I2 * w2 * w2;
        *P = p->g * p->m1 * 0.5 * p->l1 * s1 + p->g * p->m2 * (p->l1 * s1 + 0.5 * p->l2 * s12);
    }
}

/* qdd = M^-1 rhs for the 2x2 symmetric positive definite M (Cramer). */
static void solve2(const double M[4], const double rhs[2], double x[2])
{
    const double det = M[0] * M[3] - M[1] * M[2];
    x[0] = (M[3] * rhs[0] - M[1] * rhs[1]) / det;
    x[1] = (M[0] * rhs[1] - M[2] * rhs[0]) / det;
}

/* ---- 1.3: the worked example poses ------------------------------------- */

static mdyn_model lec_model;
static mdyn_data lec_data;
static mdyn_mass_data lec_mdata;
static mdyn_fd_data lec_fdata;
static mdyn_coriolis_data lec_cdata;

static arm_params nominal_point_mass(void)
{
    arm_params p = {1.0, 1.0, 1.0, 1.0, 9.8, 0};
    return p;
}

/* Pose 1, q = (pi/2, 0): M = [[5, 2], [2, 1]], G = (29.4, 9.8), eq. (27). */
static void test_pose1_mass_gravity(void **state)
{
    (void)state;
    arm_params p = nominal_point_mass();
    build_arm(&lec_model, &p);
    const mdyn_real q[2] = {TR(lec_pi / 2.0), MDYN_REAL_C(0.0)};
    const double M_ref[4] = {5.0, 2.0, 2.0, 1.0}, G_ref[2] = {29.4, 9.8};
    mdyn_real M[4], G[2];
    double worst = 0.0;
    assert_int_equal(mdyn_mass_matrix(&lec_model, &lec_mdata, q, M), MDYN_OK);
    check_close("pose 1 mass matrix", M, M_ref, 4, 1e-300, LEC_TOL, &worst);
    assert_int_equal(mdyn_gravity(&lec_model, &lec_data, q, G), MDYN_OK);
    check_close("pose 1 gravity", G, G_ref, 2, 1e-300, LEC_TOL, &worst);
    /* At rest the bias is the gravity load. */
    const mdyn_real qd0[2] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
    assert_int_equal(mdyn_bias(&lec_model, &lec_data, q, qd0, G), MDYN_OK);
    check_close("pose 1 bias at rest", G, G_ref, 2, 1e-300, LEC_TOL, &worst);
    print_message("pose 1 M, G: worst rel err %.3e\n", worst);
}

/* Pose 1, tau = (29.4, 19.6), qd = 0 -> qdd = (-19.6, 49.0), eq. (28). */
static void test_pose1_forward(void **state)
{
    (void)state;
    arm_params p = nominal_point_mass();
    build_arm(&lec_model, &p);
    const mdyn_real q[2] = {TR(lec_pi / 2.0), MDYN_REAL_C(0.0)};
    const mdyn_real qd[2] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
    const mdyn_real tau[2] = {MDYN_REAL_C(29.4), MDYN_REAL_C(19.6)};
    const double qdd_ref[2] = {-19.6, 49.0};
    mdyn_real qdd[2];
    double worst = 0.0;
    assert_int_equal(mdyn_forward_dynamics(&lec_model, &lec_fdata, q, qd, tau, NULL, qdd),
                     MDYN_OK);
    check_close("pose 1 forward dynamics", qdd, qdd_ref, 2, 1e-300, LEC_TOL_FD, &worst);
    print_message("pose 1 forward dynamics: worst rel err %.3e\n", worst);
}

/* Pose 1, qd = 0, qdd = (0, 25) -> tau = (79.4, 34.8). */
static void test_pose1_inverse(void **state)
{
    (void)state;
    arm_params p = nominal_point_mass();
    build_arm(&lec_model, &p);
    const mdyn_real q[2] = {TR(lec_pi / 2.0), MDYN_REAL_C(0.0)};
    const mdyn_real qd[2] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
    const mdyn_real qdd[2] = {MDYN_REAL_C(0.0), MDYN_REAL_C(25.0)};
    const double tau_ref[2] = {79.4, 34.8};
    mdyn_real tau[2];
    double worst = 0.0;
    assert_int_equal(mdyn_rnea(&lec_model, &lec_data, q, qd, qdd, NULL, tau), MDYN_OK);
    check_close("pose 1 inverse dynamics", tau, tau_ref, 2, 1e-300, LEC_TOL, &worst);
    print_message("pose 1 inverse dynamics: worst rel err %.3e\n", worst);
}

/* Pose 2, q = (pi/2, pi/2): at rest tau = (19.6, 0); qd = (0, 2) gives
 * tau = (15.6, 0) (centripetal relief of joint 1). */
static void test_pose2(void **state)
{
    (void)state;
    arm_params p = nominal_point_mass();
    build_arm(&lec_model, &p);
    const mdyn_real q[2] = {TR(lec_pi / 2.0), TR(lec_pi / 2.0)};
    const mdyn_real zero[2] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
    const mdyn_real qd[2] = {MDYN_REAL_C(0.0), MDYN_REAL_C(2.0)};
    const double tau_rest[2] = {19.6, 0.0}, tau_moving[2] = {15.6, 0.0};
    mdyn_real tau[2];
    double worst = 0.0;
    assert_int_equal(mdyn_rnea(&lec_model, &lec_data, q, zero, zero, NULL, tau), MDYN_OK);
    check_close("pose 2 at rest", tau, tau_rest, 2, 1e-300, LEC_TOL, &worst);
    assert_int_equal(mdyn_gravity(&lec_model, &lec_data, q, tau), MDYN_OK);
    check_close("pose 2 gravity", tau, tau_rest, 2, 1e-300, LEC_TOL, &worst);
    assert_int_equal(mdyn_rnea(&lec_model, &lec_data, q, qd, zero, NULL, tau), MDYN_OK);
    check_close("pose 2 qd = (0, 2)", tau, tau_moving, 2, 1e-300, LEC_TOL, &worst);
    assert_int_equal(mdyn_bias(&lec_model, &lec_data, q, qd, tau), MDYN_OK);
    check_close("pose 2 bias qd = (0, 2)", tau, tau_moving, 2, 1e-300, LEC_TOL, &worst);
    print_message("pose 2: worst rel err %.3e\n", worst);
}

/* ---- Random states against the closed forms ---------------------------- */

#define N_PARAM_SETS 5
#define N_STATES 250

typedef struct worst_errs {
    double rnea, mass, fd, grav, bias, cqd, skew, cmat, kin, pot;
} worst_errs;

static void random_params(arm_params *p, int set, int distributed)
{
    if (set == 0) {
        /* The lecture's own arm first. */
        p->m1 = p->m2 = p->l1 = p->l2 = 1.0;
        p->g = 9.8;
    } else {
        p->m1 = tu_uniform(0.3, 3.0);
        p->m2 = tu_uniform(0.3, 3.0);
        p->l1 = tu_uniform(0.3, 1.5);
        p->l2 = tu_uniform(0.3, 1.5);
        p->g = tu_uniform(1.0, 20.0);
    }
    p->distributed = distributed;
}

/* One random state (q, qd, qdd) of arm p: every algorithm against the
 * closed form. */
static void check_state(const arm_params *p, worst_errs *w)
{
    mdyn_real q[2], qd[2], qdd[2], out[2], M[4], Cm[4], tau_in[2], K, P;
    double qr[2], qdr[2], qddr[2];
    double Mr[4], Cr[4], Gr[2], Mq[2], Cq[2], tau_r[2], bias_r[2], Kr, Pr;
    const double gs = scale_gravity(p), is = scale_inertia(p);

    tu_random_vector(q, 2, lec_pi);
    tu_random_vector(qd, 2, 3.0);
    tu_random_vector(qdd, 2, 5.0);
    to_double(q, qr, 2);
    to_double(qd, qdr, 2);
    to_double(qdd, qddr, 2);

    ref_mass(p, qr, Mr);
    ref_coriolis(p, qr, qdr, Cr);
    ref_gravity(p, qr, Gr);
    matvec2(Mr, qddr, Mq);
    matvec2(Cr, qdr, Cq);
    for (int i = 0; i < 2; ++i) {
        bias_r[i] = Cq[i] + Gr[i];
        tau_r[i] = Mq[i] + bias_r[i];
    }
    /* Torque floor: the size of the terms summed into tau. */
    const double tfloor = LEC_FLOOR_FRAC * (gs + is * (5.0 + 9.0));

    /* Inverse dynamics (24): tau = M qdd + C qd + G. */
    assert_int_equal(mdyn_rnea(&lec_model, &lec_data, q, qd, qdd, NULL, out), MDYN_OK);
    check_close("rnea", out, tau_r, 2, tfloor, LEC_TOL_RAND, &w->rnea);

    /* Mass matrix (23). */
    assert_int_equal(mdyn_mass_matrix(&lec_model, &lec_mdata, q, M), MDYN_OK);
    check_close("mass matrix", M, Mr, 4, LEC_FLOOR_FRAC * is, LEC_TOL_RAND, &w->mass);

    /* Forward dynamics (26) inverts (24): qdd = M^-1 (tau - C qd - G). The
     * torque is the one that produces the random qdd; the reference qdd is
     * recomputed from the rounded torque the library actually receives. */
    to_real(tau_r, tau_in, 2);
    {
        double rhs[2], qdd_ref[2];
        for (int i = 0; i < 2; ++i) rhs[i] = TD(tau_in[i]) - bias_r[i];
        solve2(Mr, rhs, qdd_ref);
        assert_int_equal(
            mdyn_forward_dynamics(&lec_model, &lec_fdata, q, qd, tau_in, NULL, out), MDYN_OK);
        check_close("forward dynamics", out, qdd_ref, 2, LEC_FLOOR_FRAC * 5.0, LEC_TOL_FD_RAND,
                    &w->fd);
    }

    /* Gravity load G. */
    assert_int_equal(mdyn_gravity(&lec_model, &lec_data, q, out), MDYN_OK);
    check_close("gravity", out, Gr, 2, LEC_FLOOR_FRAC * gs, LEC_TOL_RAND, &w->grav);

    /* Bias C qd + G. */
    assert_int_equal(mdyn_bias(&lec_model, &lec_data, q, qd, out), MDYN_OK);
    check_close("bias", out, bias_r, 2, LEC_FLOOR_FRAC * (gs + 9.0 * is), LEC_TOL_RAND, &w->bias);

    /* Coriolis matrix: C qd must match (23); the matrices themselves need
     * not be equal (C is not unique), so only measure their difference.
     * The header also promises dM/dt - 2C skew-symmetric: check with the
     * closed-form dM/dt. */
    assert_int_equal(mdyn_coriolis_matrix(&lec_model, &lec_cdata, q, qd, Cm), MDYN_OK);
    {
        double Cmd[4], Cmq[2], Md[4], sym[4], zero4[4] = {0.0, 0.0, 0.0, 0.0};
        mdyn_real symr[4];
        const double cfloor = LEC_FLOOR_FRAC * 3.0 * is;
        to_double(Cm, Cmd, 4);
        matvec2(Cmd, qdr, Cmq);
        {
            mdyn_real Cmq_r[2];
            to_real(Cmq, Cmq_r, 2);
            /* Rounding the product back to mdyn_real adds half an ulp, far
             * below the tolerance. */
            check_close("coriolis matrix C qd", Cmq_r, Cq, 2, LEC_FLOOR_FRAC * 9.0 * is,
                        LEC_TOL_RAND, &w->cqd);
        }
        ref_mass_dot(p, qr, qdr, Md);
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                sym[2 * i + j] = (Md[2 * i + j] - 2.0 * Cmd[2 * i + j]) +
                                 (Md[2 * j + i] - 2.0 * Cmd[2 * j + i]);
        to_real(sym, symr, 4);
        /* Measured against the size of C (about is * |qd|). */
        {
            double e = tu_rel_err_d(symr, zero4, 4, 1.0) / (is * 3.0);
            if (e > w->skew) w->skew = e;
            if (!(e <= LEC_TOL_RAND)) {
                print_error("dM/dt - 2C not skew: %.3e (q %.17g %.17g qd %.17g %.17g)\n", e,
                            qr[0], qr[1], qdr[0], qdr[1]);
                fail();
            }
        }
        {
            double e = tu_rel_err_d(Cm, Cr, 4, cfloor);
            if (e > w->cmat) w->cmat = e;
        }
    }

    /* Energies (14)-(15) and (12)-(13), or (29)-(34). */
    ref_energy(p, qr, qdr, &Kr, &Pr);
    assert_int_equal(mdyn_energy(&lec_model, &lec_data, q, qd, &K, &P), MDYN_OK);
    check_close("kinetic energy", &K, &Kr, 1, LEC_FLOOR_FRAC * 9.0 * is, LEC_TOL_RAND, &w->kin);
    check_close("potential energy", &P, &Pr, 1, LEC_FLOOR_FRAC * gs, LEC_TOL_RAND, &w->pot);
    /* K = 1/2 qd^T M qd with the closed-form M: ties (15)/(29) to (23). */
    {
        double Mqd[2];
        matvec2(Mr, qdr, Mqd);
        const double K2 = 0.5 * (qdr[0] * Mqd[0] + qdr[1] * Mqd[1]);
        check_close("kinetic energy vs M", &K, &K2, 1, LEC_FLOOR_FRAC * 9.0 * is, LEC_TOL_RAND,
                    &w->kin);
    }
}

static void run_closed_form(int distributed, uint64_t seed)
{
    worst_errs w = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    const char *name = distributed ? "distributed mass" : "point mass";
    tu_seed(seed);
    for (int set = 0; set < N_PARAM_SETS; ++set) {
        arm_params p;
        random_params(&p, set, distributed);
        build_arm(&lec_model, &p);
        for (int s = 0; s < N_STATES; ++s) check_state(&p, &w);
    }
    print_message("%s, %d parameter sets x %d states, worst rel err:\n", name, N_PARAM_SETS,
                  N_STATES);
    print_message("  rnea %.3e  mass %.3e  fd %.3e  gravity %.3e  bias %.3e\n", w.rnea,
                  w.mass, w.fd, w.grav, w.bias);
    print_message("  coriolis C qd %.3e  skew(dM/dt - 2C) %.3e  kinetic %.3e  potential %.3e\n",
                  w.cqd, w.skew, w.kin, w.pot);
    print_message("  coriolis matrix vs closed-form C (not asserted): %.3e -> %s\n", w.cmat,
                  (w.cmat <= LEC_TOL_RAND) ? "equal" : "DIFFERENT");
}

/* Section 1.1 / eq. (22)-(23), general m1, m2, l1, l2, g. */
static void test_point_mass_closed_form(void **state)
{
    (void)state;
    run_closed_form(0, 0x1ec7u);
}

/* Section 1.4, uniform rods, closed form derived above. */
static void test_distributed_closed_form(void **state)
{
    (void)state;
    run_closed_form(1, 0x1ec8u);
}

/* Section 1.4 at a pose where (34) is easy by hand: q = 0, both rods
 * horizontal along +x, nominal parameters: G = (g (1/2 + 1 + 1/2), g / 2),
 * P = 0, and M = [[1/3 + 1 + 1/3 + 1, 1/3 + 1/2], [1/3 + 1/2, 1/3]]. */
static void test_distributed_horizontal(void **state)
{
    (void)state;
    arm_params p = {1.0, 1.0, 1.0, 1.0, 9.8, 1};
    build_arm(&lec_model, &p);
    const mdyn_real q[2] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
    const mdyn_real qd[2] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
    const double G_ref[2] = {2.0 * 9.8, 0.5 * 9.8};
    const double M_ref[4] = {8.0 / 3.0, 5.0 / 6.0, 5.0 / 6.0, 1.0 / 3.0};
    mdyn_real G[2], M[4], K, P;
    double worst = 0.0;
    assert_int_equal(mdyn_gravity(&lec_model, &lec_data, q, G), MDYN_OK);
    check_close("distributed q = 0 gravity", G, G_ref, 2, 1e-300, LEC_TOL, &worst);
    assert_int_equal(mdyn_mass_matrix(&lec_model, &lec_mdata, q, M), MDYN_OK);
    check_close("distributed q = 0 mass matrix", M, M_ref, 4, 1e-300, LEC_TOL, &worst);
    assert_int_equal(mdyn_energy(&lec_model, &lec_data, q, qd, &K, &P), MDYN_OK);
    /* Both energies are exactly zero here; allow rounding of O(10) N m. */
    assert_true(fabs(TD(K)) <= LEC_TOL && fabs(TD(P)) <= 10.0 * LEC_TOL);
    print_message("distributed q = 0: worst rel err %.3e\n", worst);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pose1_mass_gravity),
        cmocka_unit_test(test_pose1_forward),
        cmocka_unit_test(test_pose1_inverse),
        cmocka_unit_test(test_pose2),
        cmocka_unit_test(test_point_mass_closed_form),
        cmocka_unit_test(test_distributed_closed_form),
        cmocka_unit_test(test_distributed_horizontal),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
