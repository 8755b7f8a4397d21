/*
 * test_models.c - the bundled robot models and the joint-table builder:
 * every model builds and passes mdyn_model_check; the lecture arms give the
 * lecture's numbers and equal the test suite's own constructions; the PUMA's
 * motor terms are the published ones reflected through the gears; the
 * DH-built Panda plus the hand of Franka's URDF equals the URDF-built Panda;
 * the bundled MIT arm equals the one generated from its URDF; the registry
 * and mdyn_model_from_desc reject what they must.
 *
 * Tolerances: 1e-12 relative in double (different construction paths of the
 * same model: rounding only), 1e-5 in float; the lecture numbers to 1e-12
 * (2e-5 float); fixed point below.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>

#include "mdyn/mdyn.h"
#include "mdyn/mdyn_models.h"
#include "test_util.h"

#include "data/model_panda_urdf.c"
#include "data/model_mit_arm3_urdf.c"

#if MDYN_SCALAR_IS_DOUBLE
#define SAME_TOL 1e-12
#define LECTURE_TOL 1e-12
#define PUMA_TOL 1e-12
#define MASS_TOL 1e-5
#define TCP_TOL 1e-12
#elif MDYN_SCALAR_IS_FLOAT
#define SAME_TOL 1e-5
#define LECTURE_TOL 2e-5
#define PUMA_TOL 1e-6
#define MASS_TOL 1e-5
#define TCP_TOL 1e-6
#else
/* fixed (Q16.16, step 1.5e-5): SAME_TOL 4e-4 (measured 1.3e-4, the Panda
 * built two ways: the hand merged at run time, the fingers' inertias below
 * one step; 0 for the lecture arms and the MIT arm). LECTURE_TOL 5e-6
 * (measured 3.1e-7). PUMA_TOL 8e-6, half a step: each term is one rounded
 * constant (measured 4.1e-6). MASS_TOL 4e-5, five rounded masses (measured
 * 3.1e-6). TCP_TOL 5e-5 (measured 1.4e-5, one step). */
#define SAME_TOL 4e-4
#define LECTURE_TOL 5e-6
#define PUMA_TOL 8e-6
#define MASS_TOL 4e-5
#define TCP_TOL 5e-5
#endif
#define C0 MDYN_REAL_C(0.0)

static mdyn_model ma;
static mdyn_model mb;
static mdyn_data da;
static mdyn_mass_data mda;

/* Worst relative difference of RNEA, gravity, mass matrix and every link's
 * pose between two models at `count` random states. */
static double compare_models(const mdyn_model *a, const mdyn_model *b, int count)
{
    mdyn_real q[MDYN_MAX_DOF], qd[MDYN_MAX_DOF], qdd[MDYN_MAX_DOF], ta[MDYN_MAX_DOF], tb[MDYN_MAX_DOF];
    mdyn_real Ma[MDYN_MAX_DOF * MDYN_MAX_DOF], Mb[MDYN_MAX_DOF * MDYN_MAX_DOF];
    mdyn_real Ra[9], pa[3], Rb[9], pb[3];
    double worst = 0.0;
    int s, i, n = a->n;
    assert_int_equal(a->n, b->n);
    for (s = 0; s < count; ++s) {
        tu_random_vector(q, n, 3.0);
        tu_random_vector(qd, n, 2.0);
        tu_random_vector(qdd, n, 5.0);
        assert_int_equal(mdyn_rnea(a, &da, q, qd, qdd, NULL, ta), MDYN_OK);
        assert_int_equal(mdyn_rnea(b, &da, q, qd, qdd, NULL, tb), MDYN_OK);
        worst = fmax(worst, tu_rel_err(ta, tb, (size_t)n, 1e-6));
        assert_int_equal(mdyn_gravity(a, &da, q, ta), MDYN_OK);
        assert_int_equal(mdyn_gravity(b, &da, q, tb), MDYN_OK);
        worst = fmax(worst, tu_rel_err(ta, tb, (size_t)n, 1e-6));
        assert_int_equal(mdyn_mass_matrix(a, &mda, q, Ma), MDYN_OK);
        assert_int_equal(mdyn_mass_matrix(b, &mda, q, Mb), MDYN_OK);
        worst = fmax(worst, tu_rel_err(Ma, Mb, (size_t)(n * n), 1e-6));
        for (i = 0; i < n; ++i) {
            assert_int_equal(mdyn_fk(a, &da, q, i, Ra, pa), MDYN_OK);
            assert_int_equal(mdyn_fk(b, &da, q, i, Rb, pb), MDYN_OK);
            worst = fmax(worst, tu_rel_err(Ra, Rb, 9, 1.0));
            worst = fmax(worst, tu_rel_err(pa, pb, 3, 1.0));
        }
    }
    return worst;
}

static void test_every_model_builds(void **state)
{
    int i;
    (void)state;
    assert_int_equal(mdyn_model_count(), 6);
    for (i = 0; i < mdyn_model_count(); ++i) {
        const char *name = mdyn_model_name(i);
        assert_non_null(name);
        assert_int_equal(mdyn_model_by_name(name, &ma), MDYN_OK);
        assert_int_equal(mdyn_model_check(&ma), MDYN_OK);
        assert_true(ma.n >= 2);
        printf("  %-20s %d joints\n", name, ma.n);
    }
    assert_null(mdyn_model_name(-1));
    assert_null(mdyn_model_name(6));
    assert_int_equal(mdyn_model_by_name("no_such_robot", &ma), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_model_by_name("ur5", &ma), MDYN_ERR_BAD_ARG); /* a prefix of ur5e */
    assert_int_equal(mdyn_model_by_name("ur5ee", &ma), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_model_by_name(NULL, &ma), MDYN_ERR_NULL);
    assert_int_equal(mdyn_model_by_name("ur5e", NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_model_lecture_point_mass(NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_model_lecture_distributed(NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_model_puma560(NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_model_ur5e(NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_model_panda(NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_model_mit_arm3(NULL), MDYN_ERR_NULL);
}

/* Lecture section 1.3, pose 1: q = (pi/2, 0): M = [[5, 2], [2, 1]], G = (29.4, 9.8). */
static void test_lecture_numbers(void **state)
{
    static const double M_ref[4] = {5.0, 2.0, 2.0, 1.0};
    static const double G_ref[2] = {29.4, 9.8};
    const double tol = LECTURE_TOL;
    mdyn_real q[2] = {MDYN_REAL_C(1.5707963267948966), C0};
    mdyn_real M[4], G[2];
    (void)state;
    assert_int_equal(mdyn_model_lecture_point_mass(&ma), MDYN_OK);
    assert_int_equal(mdyn_mass_matrix(&ma, &mda, q, M), MDYN_OK);
    assert_int_equal(mdyn_gravity(&ma, &da, q, G), MDYN_OK);
    assert_true(tu_rel_err_d(M, M_ref, 4, 1.0) <= tol);
    assert_true(tu_rel_err_d(G, G_ref, 2, 1.0) <= tol);
}

static void test_lecture_equals_test_util(void **state)
{
    double e1, e2;
    (void)state;
    tu_seed(41);
    assert_int_equal(mdyn_model_lecture_point_mass(&ma), MDYN_OK);
    tu_lecture_point_mass(&mb, 1.0, 1.0, 1.0, 1.0, 9.8);
    e1 = compare_models(&ma, &mb, 100);
    assert_int_equal(mdyn_model_lecture_distributed(&ma), MDYN_OK);
    tu_lecture_distributed(&mb, 1.0, 1.0, 1.0, 1.0, 9.8);
    e2 = compare_models(&ma, &mb, 100);
    printf("  lecture arms vs test_util: %.1e, %.1e\n", e1, e2);
    assert_true(e1 <= SAME_TOL);
    assert_true(e2 <= SAME_TOL);
}

/* Corke & Armstrong-Helouvry: armature Jm G^2, viscous B G^2, Coulomb
 * |G| (|Tc+| + |Tc-|) / 2; joint 1: Jm = 200e-6, G = -62.6111, B = 1.48e-3,
 * Tc = (0.395, -0.435); joint 6: Jm = 33e-6, G = 76.686, B = 36.7e-6,
 * Tc = (3.96e-3, -10.5e-3); limits of joint 2: -45..225 deg. */
static void test_puma_motor_terms(void **state)
{
    const double tol = PUMA_TOL;
    (void)state;
    assert_int_equal(mdyn_model_puma560(&ma), MDYN_OK);
    assert_int_equal(ma.n, 6);
    assert_true(fabs(TD(ma.joint[0].armature) - 200e-6 * 62.6111 * 62.6111) <= tol * 1.0);
    assert_true(fabs(TD(ma.joint[0].viscous) - 1.48e-3 * 62.6111 * 62.6111) <= tol * 10.0);
    assert_true(fabs(TD(ma.joint[0].coulomb) - 62.6111 * 0.415) <= tol * 30.0);
    assert_true(fabs(TD(ma.joint[5].armature) - 33e-6 * 76.686 * 76.686) <= tol);
    assert_true(fabs(TD(ma.joint[5].coulomb) - 76.686 * 0.5 * (3.96e-3 + 10.5e-3)) <= tol);
    assert_true(fabs(TD(ma.joint[1].q_min) + 45.0 * 0.017453292519943295) <= tol);
    assert_true(fabs(TD(ma.joint[1].q_max) - 225.0 * 0.017453292519943295) <= tol);
    /* Mass 17.4 + 4.8 + 0.82 + 0.34 + 0.09 beyond joint 1. */
    assert_true(fabs(TD(ma.joint[1].link.mass) + TD(ma.joint[2].link.mass) + TD(ma.joint[3].link.mass) +
                     TD(ma.joint[4].link.mass) + TD(ma.joint[5].link.mass) - 23.45) <= MASS_TOL);
}

/*
 * The DH-built Panda (Franka's modified DH, Gaz et al. parameters) and the
 * Panda of example-robot-data's URDF (whose link frames are the DH frames
 * and whose inertials are the same Gaz et al. values) describe the same arm;
 * the URDF also has the hand and fingers, welded by urdf2mdyn into link 7.
 * Adding them to the DH model with mdyn_model_merge_fixed_body, with the
 * URDF's numbers (flange 0.107 m along z7, hand turned -pi/4 about z;
 * hand 0.73 kg at (-0.01, 0, 0.03), I = diag(0.001, 0.0025, 0.0017);
 * fingers 0.015 kg each 0.0584 m above the hand, I = diag(2.375e-6,
 * 2.375e-6, 7.5e-7)) must give the URDF model.
 */
static void test_panda_dh_equals_urdf(void **state)
{
    static const mdyn_real hand_com[3] = {MDYN_REAL_C(-0.01), C0, MDYN_REAL_C(0.03)};
    static const mdyn_real hand_I[6] = {MDYN_REAL_C(0.001), C0, C0,
                                        MDYN_REAL_C(0.0025), C0, MDYN_REAL_C(0.0017)};
    static const mdyn_real finger_com[3] = {C0, C0, C0};
    static const mdyn_real finger_I[6] = {MDYN_REAL_C(2.375e-6), C0, C0,
                                          MDYN_REAL_C(2.375e-6), C0, MDYN_REAL_C(7.5e-7)};
    static const mdyn_real hand_p[3] = {C0, C0, MDYN_REAL_C(0.107)};
    static const mdyn_real finger_p[3] = {C0, C0, MDYN_REAL_CE(0.107 + 0.0584)};
    mdyn_real R[9];
    double e;
    (void)state;
    tu_seed(42);
    assert_int_equal(mdyn_model_panda(&ma), MDYN_OK);
    assert_int_equal(mdyn_rpy_to_matrix(C0, C0, MDYN_REAL_C(-0.7853981633974483), R), MDYN_OK);
    assert_int_equal(mdyn_model_merge_fixed_body(&ma, 6, R, hand_p, MDYN_REAL_C(0.73), hand_com, hand_I),
                     MDYN_OK);
    assert_int_equal(mdyn_model_merge_fixed_body(&ma, 6, R, finger_p, MDYN_REAL_C(0.015), finger_com, finger_I),
                     MDYN_OK);
    assert_int_equal(mdyn_model_merge_fixed_body(&ma, 6, R, finger_p, MDYN_REAL_C(0.015), finger_com, finger_I),
                     MDYN_OK);
    assert_int_equal(mdyn_model_panda_urdf(&mb), MDYN_OK);
    e = compare_models(&ma, &mb, 200);
    printf("  panda: DH + hand vs URDF: %.1e\n", e);
    assert_true(e <= SAME_TOL);
    /* Limits carried over from the URDF equal Franka's specification. */
    assert_true(fabs(TD(ma.joint[3].q_max) - TD(mb.joint[3].q_max)) <= 1e-7);
    assert_true(fabs(TD(ma.joint[6].tau_max) - TD(mb.joint[6].tau_max)) <= 1e-7);
    assert_true(fabs(TD(ma.joint[0].qd_max) - TD(mb.joint[0].qd_max)) <= 1e-7);
}

/* The bundled MIT arm and the one tools/urdf2mdyn made from tests/urdf/mit_arm3.urdf. */
static void test_mit_arm3_equals_urdf(void **state)
{
    double e;
    int i;
    (void)state;
    tu_seed(43);
    assert_int_equal(mdyn_model_mit_arm3(&ma), MDYN_OK);
    assert_int_equal(mdyn_model_mit_arm3_urdf(&mb), MDYN_OK);
    e = compare_models(&ma, &mb, 200);
    printf("  mit_arm3: bundled vs URDF: %.1e\n", e);
    assert_true(e <= SAME_TOL);
    for (i = 0; i < 3; ++i) {
        assert_true(mdyn_eq(ma.joint[i].armature, mb.joint[i].armature));
        assert_true(mdyn_eq(ma.joint[i].viscous, mb.joint[i].viscous));
        assert_true(mdyn_eq(ma.joint[i].coulomb, mb.joint[i].coulomb));
        assert_true(mdyn_eq(ma.joint[i].tau_max, mb.joint[i].tau_max));
        assert_true(mdyn_eq(ma.joint[i].q_min, mb.joint[i].q_min));
    }
    assert_string_equal(mdyn_model_mit_arm3_urdf_joints[1].name, "shoulder_pitch");
    assert_string_equal(mdyn_model_mit_arm3_urdf_tips[0].name, "forearm");
}

/* The TCP of the URDF Panda at q = 0: flange at (0.088, 0, 0.926), z down,
 * and the TCP 0.1034 m further along it (Franka's documentation). */
static void test_frame_pose(void **state)
{
    static const double p_ref[3] = {0.088, 0.0, 0.926 - 0.1034};
    mdyn_real q[7] = {C0, C0, C0, C0, C0, C0, C0};
    mdyn_real R[9], p[3];
    mdyn_frame_desc bad;
    (void)state;
    assert_int_equal(mdyn_model_panda_urdf(&ma), MDYN_OK);
    assert_int_equal(mdyn_frame_pose(&ma, &da, q, &mdyn_model_panda_urdf_tips[0], R, p), MDYN_OK);
    assert_true(tu_rel_err_d(p, p_ref, 3, 1.0) <= TCP_TOL);
    assert_true(fabs(TD(R[8]) + 1.0) <= 1e-6); /* tool z points down */
    assert_int_equal(mdyn_frame_pose(&ma, &da, q, NULL, R, p), MDYN_ERR_NULL);
    assert_int_equal(mdyn_frame_pose(&ma, &da, q, &mdyn_model_panda_urdf_tips[0], NULL, p), MDYN_ERR_NULL);
    assert_int_equal(mdyn_frame_pose(&ma, &da, q, &mdyn_model_panda_urdf_tips[0], R, NULL), MDYN_ERR_NULL);
    bad = mdyn_model_panda_urdf_tips[0];
    bad.joint = 7;
    assert_int_equal(mdyn_frame_pose(&ma, &da, q, &bad, R, p), MDYN_ERR_BAD_INDEX);
}

static void test_from_desc_errors(void **state)
{
    mdyn_joint_desc rows[2];
    static const mdyn_real g[3] = {C0, C0, MDYN_REAL_C(-9.81)};
    mdyn_real bad_g[3];
    (void)state;
    bad_g[0] = MDYN_REAL_C(0.0);
    bad_g[1] = MDYN_REAL_C(0.0);
    bad_g[2] = tu_inf();
    rows[0] = mdyn_model_mit_arm3_urdf_joints[0];
    rows[1] = mdyn_model_mit_arm3_urdf_joints[1];
    assert_int_equal(mdyn_model_from_desc(NULL, g, rows, 2), MDYN_ERR_NULL);
    assert_int_equal(mdyn_model_from_desc(&ma, g, NULL, 2), MDYN_ERR_NULL);
    assert_int_equal(mdyn_model_from_desc(&ma, g, rows, 0), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_model_from_desc(&ma, g, rows, MDYN_MAX_DOF + 1), MDYN_ERR_TOO_MANY_JOINTS);
    assert_int_equal(mdyn_model_from_desc(&ma, g, rows, 2), MDYN_OK);
    assert_int_equal(ma.n, 2);
    assert_int_equal(mdyn_model_from_desc(&ma, bad_g, rows, 2), MDYN_ERR_NONFINITE_MODEL);
    assert_int_equal(ma.n, 0);
    /* Each failing step of a row leaves an empty model. */
    rows[1].rot[0] = MDYN_REAL_C(2.0); /* not a rotation */
    assert_int_equal(mdyn_model_from_desc(&ma, g, rows, 2), MDYN_ERR_BAD_ROTATION);
    assert_int_equal(ma.n, 0);
    rows[1] = mdyn_model_mit_arm3_urdf_joints[1];
    rows[1].mass = MDYN_REAL_C(-1.0);
    assert_int_equal(mdyn_model_from_desc(&ma, g, rows, 2), MDYN_ERR_NEGATIVE_MASS);
    assert_int_equal(ma.n, 0);
    rows[1] = mdyn_model_mit_arm3_urdf_joints[1];
    rows[1].armature = MDYN_REAL_C(-1.0);
    assert_int_equal(mdyn_model_from_desc(&ma, g, rows, 2), MDYN_ERR_BAD_JOINT_PARAM);
    rows[1] = mdyn_model_mit_arm3_urdf_joints[1];
    rows[1].coulomb_velocity = MDYN_REAL_C(-1.0);
    assert_int_equal(mdyn_model_from_desc(&ma, g, rows, 2), MDYN_ERR_BAD_JOINT_PARAM);
    rows[1] = mdyn_model_mit_arm3_urdf_joints[1];
    rows[1].q_min = MDYN_REAL_C(3.0);
    rows[1].q_max = MDYN_REAL_C(2.0);
    assert_int_equal(mdyn_model_from_desc(&ma, g, rows, 2), MDYN_ERR_BAD_LIMITS);
    assert_int_equal(ma.n, 0);
    /* NULL gravity keeps the default. */
    rows[1] = mdyn_model_mit_arm3_urdf_joints[1];
    assert_int_equal(mdyn_model_from_desc(&ma, NULL, rows, 2), MDYN_OK);
    assert_true(mdyn_eq(ma.gravity[2], MDYN_REAL_C(-9.81)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_model_builds),
        cmocka_unit_test(test_lecture_numbers),
        cmocka_unit_test(test_lecture_equals_test_util),
        cmocka_unit_test(test_puma_motor_terms),
        cmocka_unit_test(test_panda_dh_equals_urdf),
        cmocka_unit_test(test_mit_arm3_equals_urdf),
        cmocka_unit_test(test_frame_pose),
        cmocka_unit_test(test_from_desc_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
