/*
 * test_errors.c - every documented error path returns its exact code:
 * mdyn_model_check on hand-corrupted models, the builder functions (and that
 * a failed call leaves the model byte-for-byte unchanged), every algorithm
 * (NULL pointers, non-finite inputs, bad indices, bad step arguments, a
 * singular model, overflow of huge finite inputs), and mdyn_strerror.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>

#include "mdyn/mdyn.h"
#include "test_util.h"

#define N_DYN 4     /* joints of the models used for the algorithms */
#define MAXD (MDYN_MAX_DOF + 1) /* array sizes: room for a corrupted n */

#if MDYN_SCALAR_IS_DOUBLE
/* Huge but finite: squared (velocity products) it overflows. */
#define HUGE_SQ 1e200
/* Huge but finite: a product with an O(1)..O(10) factor, or the sum of two,
 * overflows. */
#define HUGE_LIN (0.75 * DBL_MAX)
#elif MDYN_SCALAR_IS_FLOAT
#define HUGE_SQ 1e30
#define HUGE_LIN (0.75 * (double)FLT_MAX)
#else
/* Q16.16 (range +-32768): 1000 squared is 1e6, and 0.75 of the range times
 * a factor above 4/3, or doubled, leaves it. */
#define HUGE_SQ 1000.0
#define HUGE_LIN (0.75 * 32768.0)
#endif

/* The smallest negative mass: -1e-30 rounds to zero in Q16.16, so the fixed
 * build uses its most negative value above zero, one step. */
#if MDYN_SCALAR_IS_FIXED
#define TINY_NEG mdyn_neg(MDYN_REAL_EPS)
#else
#define TINY_NEG MDYN_REAL_C(-1e-30)
#endif
#define C0 MDYN_REAL_C(0.0)
/* x += v and x *= v on reals, through the scalar layer. */
#define BUMP(x, v) ((x) = mdyn_add((x), (v)))
#define SCALE(x, v) ((x) = mdyn_mul((x), (v)))
#define C1 MDYN_REAL_C(1.0)

static const mdyn_real ident[9] = {C1, C0, C0, C0, C1, C0, C0, C0, C1};
static const mdyn_real zero3[3] = {C0, C0, C0};
static const mdyn_real zero6[6] = {C0, C0, C0, C0, C0, C0};
static const mdyn_real axis_z[3] = {C0, C0, C1};

/* NaN, +inf, -inf (the rails in fixed point), filled at run time (NAN and
 * INFINITY are float). */
#define NBAD 3
static mdyn_real bad[NBAD];

static void init_bad(void)
{
    bad[0] = tu_nan();
    bad[1] = tu_inf();
    bad[2] = tu_neg_inf();
}

/* Fails printing a context string when rc != expected. */
#define EXPECT_RC(rc, expected, ...)                                                     \
    do {                                                                                 \
        int rc_ = (rc), ex_ = (expected);                                                \
        if (rc_ != ex_) {                                                                \
            print_error("%s:%d: got %d (%s), expected %d (%s): ", __FILE__, __LINE__, rc_, \
                        mdyn_strerror(rc_), ex_, mdyn_strerror(ex_));                     \
            print_error(__VA_ARGS__);                                                    \
            print_error("\n");                                                           \
            fail();                                                                      \
        }                                                                                \
    } while (0)

/* A failed builder call must leave the model byte-for-byte unchanged. */
static mdyn_model snap_model;

#define EXPECT_FAIL(m, call, expected, ...)                                              \
    do {                                                                                 \
        memcpy(&snap_model, (m), sizeof snap_model);                                     \
        EXPECT_RC((call), (expected), __VA_ARGS__);                                      \
        if (memcmp(&snap_model, (m), sizeof snap_model) != 0) {                          \
            print_error("%s:%d: model changed by a failed call: ", __FILE__, __LINE__);   \
            print_error(__VA_ARGS__);                                                    \
            print_error("\n");                                                           \
            fail();                                                                      \
        }                                                                                \
    } while (0)

static int all_zero(const mdyn_real *x, int n)
{
    for (int i = 0; i < n; ++i)
        if (!mdyn_eq(x[i], C0)) return 0;
    return 1;
}

static void fill(mdyn_real *x, int n, double v)
{
    for (int i = 0; i < n; ++i) x[i] = TR(v);
}

/* A valid model exercising every field: branched, prismatic joints,
 * friction, limits, a payload and non-default gravity. */
static void build_valid(mdyn_model *m)
{
    const mdyn_real pc[3] = {MDYN_REAL_C(0.05), MDYN_REAL_C(-0.02), MDYN_REAL_C(0.1)};
    const mdyn_real pi[6] = {MDYN_REAL_C(0.002), C0, C0, MDYN_REAL_C(0.003), C0, MDYN_REAL_C(0.004)};
    const mdyn_real g[3] = {MDYN_REAL_C(0.1), MDYN_REAL_C(-0.2), MDYN_REAL_C(-9.7)};
    tu_seed(31337);
    tu_random_model(m, N_DYN, 1, 1);
    assert_int_equal(mdyn_model_set_friction(m, 1, MDYN_REAL_C(0.1), MDYN_REAL_C(0.2),
                                             MDYN_REAL_C(0.01)), MDYN_OK);
    assert_int_equal(mdyn_model_set_limits(m, 1, MDYN_REAL_C(-1.0), C1, MDYN_REAL_C(2.0),
                                           MDYN_REAL_C(30.0)), MDYN_OK);
    assert_int_equal(mdyn_model_set_payload(m, 3, MDYN_REAL_C(0.5), pc, pi), MDYN_OK);
    assert_int_equal(mdyn_model_set_gravity(m, g), MDYN_OK);
    assert_int_equal(mdyn_model_check(m), MDYN_OK);
}

/* ---- mdyn_model_check ---------------------------------------------------- */

static mdyn_model g_valid, g_work;

/* Copies g_valid to g_work, applies `mutation` (which refers to `w`), and
 * expects mdyn_model_check to return `code`. */
#define CHECK_CORRUPT(mutation, code, ...)                                               \
    do {                                                                                 \
        memcpy(&g_work, &g_valid, sizeof g_work);                                        \
        {                                                                                \
            mdyn_model *const w = &g_work;                                               \
            mutation;                                                                    \
        }                                                                                \
        EXPECT_RC(mdyn_model_check(&g_work), (code), __VA_ARGS__);                      \
    } while (0)

/* Pointers to every real parameter of joint j, and their names. */
static int joint_fields(mdyn_model *m, int j, mdyn_real **f, const char **name)
{
    mdyn_joint *jt = &m->joint[j];
    int k = 0;
#define FIELD(expr, nm) (f[k] = &(expr), name[k] = (nm), ++k)
    for (int i = 0; i < 9; ++i) FIELD(jt->rot[i], "rot");
    for (int i = 0; i < 3; ++i) FIELD(jt->pos[i], "pos");
    for (int i = 0; i < 3; ++i) FIELD(jt->axis[i], "axis");
    FIELD(jt->link.mass, "link.mass");
    for (int i = 0; i < 3; ++i) FIELD(jt->link.com[i], "link.com");
    for (int i = 0; i < 6; ++i) FIELD(jt->link.inertia[i], "link.inertia");
    FIELD(jt->payload.mass, "payload.mass");
    for (int i = 0; i < 3; ++i) FIELD(jt->payload.com[i], "payload.com");
    for (int i = 0; i < 6; ++i) FIELD(jt->payload.inertia[i], "payload.inertia");
    FIELD(jt->body.mass, "body.mass");
    for (int i = 0; i < 3; ++i) FIELD(jt->body.h[i], "body.h");
    for (int i = 0; i < 6; ++i) FIELD(jt->body.inertia_o[i], "body.inertia_o");
    FIELD(jt->armature, "armature");
    FIELD(jt->viscous, "viscous");
    FIELD(jt->coulomb, "coulomb");
    FIELD(jt->coulomb_rate, "coulomb_rate");
    FIELD(jt->q_min, "q_min");
    FIELD(jt->q_max, "q_max");
    FIELD(jt->qd_max, "qd_max");
    FIELD(jt->tau_max, "tau_max");
#undef FIELD
    return k;
}

static void set_inertia6(mdyn_real *dst, double xx, double xy, double xz, double yy, double yz,
                         double zz)
{
    dst[0] = TR(xx);
    dst[1] = TR(xy);
    dst[2] = TR(xz);
    dst[3] = TR(yy);
    dst[4] = TR(yz);
    dst[5] = TR(zz);
}

static void test_check_valid_and_counts(void **state)
{
    static mdyn_model m;
    (void)state;
    init_bad();
    build_valid(&g_valid);
    assert_int_equal(mdyn_model_check(&g_valid), MDYN_OK);
    assert_int_equal(mdyn_model_check(NULL), MDYN_ERR_NULL);
    mdyn_model_init(&m);
    assert_int_equal(mdyn_model_check(&m), MDYN_OK); /* the empty model */
    tu_seed(5);
    tu_random_model(&m, MDYN_MAX_DOF, 1, 1);
    assert_int_equal(mdyn_model_check(&m), MDYN_OK); /* a full model */

    CHECK_CORRUPT(w->n = MDYN_MAX_DOF + 1, MDYN_ERR_TOO_MANY_JOINTS, "n = MAX_DOF + 1");
    CHECK_CORRUPT(w->n = -1, MDYN_ERR_TOO_MANY_JOINTS, "n = -1");
    CHECK_CORRUPT(w->n = INT_MIN, MDYN_ERR_TOO_MANY_JOINTS, "n = INT_MIN");
    /* slots beyond n are not part of the model */
    CHECK_CORRUPT(w->joint[N_DYN].rot[0] = bad[0], MDYN_OK, "NaN beyond n");
}

static void test_check_nonfinite(void **state)
{
    mdyn_real *f[64];
    const char *name[64];
    (void)state;
    init_bad();
    build_valid(&g_valid);
    for (int b = 0; b < NBAD; ++b) {
        for (int k = 0; k < 3; ++k)
            CHECK_CORRUPT(w->gravity[k] = bad[b], MDYN_ERR_NONFINITE_MODEL, "gravity[%d] = %g", k,
                          TD(bad[b]));
        for (int j = 0; j < N_DYN; j += 3) { /* joint 0 and joint 3 (payload) */
            int nf;
            memcpy(&g_work, &g_valid, sizeof g_work);
            nf = joint_fields(&g_work, j, f, name);
            assert_true(nf <= 64);
            for (int i = 0; i < nf; ++i) {
                memcpy(&g_work, &g_valid, sizeof g_work);
                *f[i] = bad[b];
                EXPECT_RC(mdyn_model_check(&g_work), MDYN_ERR_NONFINITE_MODEL,
                          "joint %d field %d (%s) = %g", j, i, name[i], TD(bad[b]));
            }
        }
    }
}

static void test_check_structure(void **state)
{
    (void)state;
    init_bad();
    build_valid(&g_valid);
    /* parents */
    CHECK_CORRUPT(w->joint[0].parent = 0, MDYN_ERR_BAD_PARENT, "joint 0 parent 0");
    CHECK_CORRUPT(w->joint[2].parent = 2, MDYN_ERR_BAD_PARENT, "joint 2 parent 2");
    CHECK_CORRUPT(w->joint[2].parent = 3, MDYN_ERR_BAD_PARENT, "joint 2 parent 3");
    CHECK_CORRUPT(w->joint[2].parent = INT_MAX, MDYN_ERR_BAD_PARENT, "parent INT_MAX");
    CHECK_CORRUPT(w->joint[2].parent = -2, MDYN_ERR_BAD_PARENT, "parent -2");
    CHECK_CORRUPT(w->joint[1].parent = INT_MIN, MDYN_ERR_BAD_PARENT, "parent INT_MIN");
    CHECK_CORRUPT(w->joint[3].parent = -1, MDYN_OK, "a second root is fine");
    /* joint types */
    CHECK_CORRUPT(w->joint[1].type = (mdyn_joint_type)2, MDYN_ERR_BAD_JOINT_TYPE, "type 2");
    CHECK_CORRUPT(w->joint[1].type = (mdyn_joint_type)-1, MDYN_ERR_BAD_JOINT_TYPE, "type -1");
    /* rotations */
    CHECK_CORRUPT(BUMP(w->joint[2].rot[1], MDYN_REAL_C(1e-3)), MDYN_ERR_BAD_ROTATION, "skewed");
    CHECK_CORRUPT(for (int k = 0; k < 9; ++k) SCALE(w->joint[2].rot[k], MDYN_REAL_C(1.001)),
                  MDYN_ERR_BAD_ROTATION, "scaled");
    CHECK_CORRUPT(for (int k = 0; k < 9; ++k) w->joint[2].rot[k] = C0, MDYN_ERR_BAD_ROTATION,
                  "zero");
    /* a reflection: orthonormal, det -1 (negate one column) */
    CHECK_CORRUPT(for (int k = 0; k < 3; ++k) w->joint[1].rot[3 * k] =
                      mdyn_neg(w->joint[1].rot[3 * k]),
                  MDYN_ERR_BAD_ROTATION, "reflection (column)");
    CHECK_CORRUPT(memcpy(w->joint[0].rot, ident, sizeof ident); w->joint[0].rot[8] = MDYN_REAL_C(-1.0),
                  MDYN_ERR_BAD_ROTATION, "reflection diag(1,1,-1)");
    CHECK_CORRUPT(memcpy(w->joint[0].rot, ident, sizeof ident);
                  for (int k = 0; k < 9; ++k) w->joint[0].rot[k] = mdyn_neg(w->joint[0].rot[k]),
                  MDYN_ERR_BAD_ROTATION, "point reflection -1");
    /* a tiny perturbation within MDYN_CHECK_TOL is accepted (generated
     * tables): 1 % of it, but at least one step (fixed point: the tolerance
     * is 8 steps, 1 % of it rounds to no perturbation at all) */
    CHECK_CORRUPT(BUMP(w->joint[2].rot[1],
                       mdyn_max(mdyn_div(MDYN_CHECK_TOL, MDYN_REAL_C(100.0)), MDYN_REAL_EPS)),
                  MDYN_OK, "rot within tolerance");
    /* axes (axis_code kept: the axis test comes first) */
    CHECK_CORRUPT(for (int k = 0; k < 3; ++k) w->joint[1].axis[k] = C0, MDYN_ERR_BAD_AXIS,
                  "zero axis");
    CHECK_CORRUPT(for (int k = 0; k < 3; ++k) SCALE(w->joint[1].axis[k], MDYN_REAL_C(2.0)),
                  MDYN_ERR_BAD_AXIS, "axis length 2");
    CHECK_CORRUPT(for (int k = 0; k < 3; ++k) SCALE(w->joint[2].axis[k], MDYN_REAL_C(1.01)),
                  MDYN_ERR_BAD_AXIS, "axis length 1.01");
    CHECK_CORRUPT(for (int k = 0; k < 3; ++k) SCALE(w->joint[2].axis[k], MDYN_REAL_C(0.5)),
                  MDYN_ERR_BAD_AXIS, "axis length 0.5");
}

static void test_check_inertia_and_params(void **state)
{
    (void)state;
    init_bad();
    build_valid(&g_valid);
    /* masses (body left stale: the mass test comes first) */
    CHECK_CORRUPT(w->joint[2].link.mass = MDYN_REAL_C(-1.0), MDYN_ERR_NEGATIVE_MASS, "link mass -1");
    CHECK_CORRUPT(w->joint[2].link.mass = TINY_NEG, MDYN_ERR_NEGATIVE_MASS, "link mass -1e-30");
    CHECK_CORRUPT(w->joint[3].payload.mass = MDYN_REAL_C(-0.5), MDYN_ERR_NEGATIVE_MASS,
                  "payload mass -0.5");
    /* not positive semi-definite: a negative moment, and an indefinite
     * matrix with a positive diagonal (eigenvalues 3, -1, 1) x 0.01 */
    CHECK_CORRUPT(set_inertia6(w->joint[1].link.inertia, -0.01, 0, 0, 0.02, 0, 0.02),
                  MDYN_ERR_INERTIA_NOT_PSD, "negative ixx");
    CHECK_CORRUPT(set_inertia6(w->joint[1].link.inertia, 0.01, 0.02, 0, 0.01, 0, 0.01),
                  MDYN_ERR_INERTIA_NOT_PSD, "indefinite");
    CHECK_CORRUPT(set_inertia6(w->joint[3].payload.inertia, 0.01, 0, 0.02, 0.01, 0, 0.01),
                  MDYN_ERR_INERTIA_NOT_PSD, "payload indefinite");
    /* PSD but violating the triangle inequality: diag(1, 1, 3) x 0.01, and
     * the same kind of body rotated so that its diagonal (2, 2, 2) x 0.01
     * looks fine: eigenvalues (4, 1, 1) x 0.01, 4 > 1 + 1. */
    CHECK_CORRUPT(set_inertia6(w->joint[0].link.inertia, 0.01, 0, 0, 0.01, 0, 0.03),
                  MDYN_ERR_INERTIA_TRIANGLE, "diag(1,1,3)");
    CHECK_CORRUPT(set_inertia6(w->joint[0].link.inertia, 0.02, 0.01, 0.01, 0.02, 0.01, 0.02),
                  MDYN_ERR_INERTIA_TRIANGLE, "rotated (4,1,1)");
    CHECK_CORRUPT(set_inertia6(w->joint[3].payload.inertia, 0.02, 0.01, 0.01, 0.02, 0.01, 0.02),
                  MDYN_ERR_INERTIA_TRIANGLE, "payload rotated (4,1,1)");
    /* joint parameters */
    CHECK_CORRUPT(w->joint[2].armature = MDYN_REAL_C(-0.01), MDYN_ERR_BAD_JOINT_PARAM, "armature");
    CHECK_CORRUPT(w->joint[1].viscous = MDYN_REAL_C(-0.1), MDYN_ERR_BAD_JOINT_PARAM, "viscous");
    CHECK_CORRUPT(w->joint[1].coulomb = MDYN_REAL_C(-0.1), MDYN_ERR_BAD_JOINT_PARAM, "coulomb");
    CHECK_CORRUPT(w->joint[1].coulomb_rate = C0, MDYN_ERR_BAD_JOINT_PARAM, "coulomb_rate 0");
    CHECK_CORRUPT(w->joint[1].coulomb_rate = MDYN_REAL_C(-1.0), MDYN_ERR_BAD_JOINT_PARAM,
                  "coulomb_rate < 0");
    /* limits */
    CHECK_CORRUPT(w->joint[1].q_min = MDYN_REAL_C(1.5), MDYN_ERR_BAD_LIMITS, "q_min > q_max");
    CHECK_CORRUPT(w->joint[1].qd_max = MDYN_REAL_C(-1.0), MDYN_ERR_BAD_LIMITS, "qd_max < 0");
    CHECK_CORRUPT(w->joint[1].tau_max = MDYN_REAL_C(-1.0), MDYN_ERR_BAD_LIMITS, "tau_max < 0");
    CHECK_CORRUPT(w->joint[1].q_min = w->joint[1].q_max, MDYN_OK, "q_min == q_max is fine");
    /* stale derived data */
    CHECK_CORRUPT(BUMP(w->joint[2].body.mass, MDYN_REAL_C(0.1)), MDYN_ERR_STALE_MODEL, "body.mass");
    CHECK_CORRUPT(BUMP(w->joint[2].body.h[1], MDYN_REAL_C(0.01)), MDYN_ERR_STALE_MODEL, "body.h");
    CHECK_CORRUPT(BUMP(w->joint[0].body.inertia_o[3], MDYN_REAL_C(0.01)),
                  MDYN_ERR_STALE_MODEL, "body.inertia_o");
    CHECK_CORRUPT(BUMP(w->joint[0].body.inertia_o[1], MDYN_REAL_C(0.01)),
                  MDYN_ERR_STALE_MODEL, "body.inertia_o product");
    CHECK_CORRUPT(BUMP(w->joint[2].link.com[0], MDYN_REAL_C(0.05)), MDYN_ERR_STALE_MODEL,
                  "link.com without body");
    CHECK_CORRUPT(SCALE(w->joint[3].payload.mass, MDYN_REAL_C(2.0)),
                  MDYN_ERR_STALE_MODEL, "payload without body");
    CHECK_CORRUPT(memset(&w->joint[3].payload, 0, sizeof w->joint[3].payload),
                  MDYN_ERR_STALE_MODEL, "payload removed without body");
    CHECK_CORRUPT(memcpy(w->joint[1].axis, axis_z, sizeof axis_z);
                  w->joint[1].axis_code = MDYN_AXIS_X, MDYN_ERR_STALE_MODEL, "axis code X for z");
    CHECK_CORRUPT(memcpy(w->joint[1].axis, axis_z, sizeof axis_z);
                  w->joint[1].axis_code = MDYN_AXIS_NEG_Z, MDYN_ERR_STALE_MODEL,
                  "axis code -z for z");
    CHECK_CORRUPT(memcpy(w->joint[1].axis, axis_z, sizeof axis_z);
                  w->joint[1].axis_code = MDYN_AXIS_Z, MDYN_OK, "consistent axis code");
}

/* ---- builder functions -------------------------------------------------- */

static void test_add_joint_errors(void **state)
{
    static mdyn_model m;
    mdyn_real R[9], p[3], a[3], Rb[9], pb[3], ab[3];
    (void)state;
    init_bad();
    tu_seed(77);
    mdyn_model_init(&m);
    tu_random_rotation(R);
    tu_random_vector(p, 3, 0.5);
    memcpy(a, axis_z, sizeof a);
    assert_int_equal(mdyn_model_add_joint(&m, -1, MDYN_JOINT_REVOLUTE, R, p, a), 0);
    assert_int_equal(mdyn_model_add_joint(&m, 0, MDYN_JOINT_PRISMATIC, R, p, a), 1);

    assert_int_equal(mdyn_model_add_joint(NULL, -1, MDYN_JOINT_REVOLUTE, R, p, a), MDYN_ERR_NULL);
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, -1, MDYN_JOINT_REVOLUTE, NULL, p, a), MDYN_ERR_NULL, "R");
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, -1, MDYN_JOINT_REVOLUTE, R, NULL, a), MDYN_ERR_NULL, "p");
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, -1, MDYN_JOINT_REVOLUTE, R, p, NULL), MDYN_ERR_NULL,
                "axis");
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 2, MDYN_JOINT_REVOLUTE, R, p, a), MDYN_ERR_BAD_PARENT,
                "parent == new index");
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 5, MDYN_JOINT_REVOLUTE, R, p, a), MDYN_ERR_BAD_PARENT,
                "parent 5");
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, -2, MDYN_JOINT_REVOLUTE, R, p, a), MDYN_ERR_BAD_PARENT,
                "parent -2");
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, (mdyn_joint_type)2, R, p, a),
                MDYN_ERR_BAD_JOINT_TYPE, "type 2");
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, (mdyn_joint_type)-1, R, p, a),
                MDYN_ERR_BAD_JOINT_TYPE, "type -1");
    for (int b = 0; b < NBAD; ++b) {
        for (int k = 0; k < 9; ++k) {
            memcpy(Rb, R, sizeof Rb);
            Rb[k] = bad[b];
            EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, MDYN_JOINT_REVOLUTE, Rb, p, a),
                        MDYN_ERR_NONFINITE_MODEL, "R[%d] = %g", k, TD(bad[b]));
        }
        for (int k = 0; k < 3; ++k) {
            memcpy(pb, p, sizeof pb);
            pb[k] = bad[b];
            EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, MDYN_JOINT_REVOLUTE, R, pb, a),
                        MDYN_ERR_NONFINITE_MODEL, "p[%d] = %g", k, TD(bad[b]));
            memcpy(ab, a, sizeof ab);
            ab[k] = bad[b];
            EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, MDYN_JOINT_REVOLUTE, R, p, ab),
                        MDYN_ERR_NONFINITE_MODEL, "axis[%d] = %g", k, TD(bad[b]));
        }
    }
    memcpy(Rb, R, sizeof Rb);
    BUMP(Rb[1], MDYN_REAL_C(1e-3));
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, MDYN_JOINT_REVOLUTE, Rb, p, a),
                MDYN_ERR_BAD_ROTATION, "skewed R");
    for (int k = 0; k < 3; ++k)
        Rb[3 * k] = mdyn_neg(R[3 * k]), Rb[3 * k + 1] = R[3 * k + 1], Rb[3 * k + 2] = R[3 * k + 2];
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, MDYN_JOINT_REVOLUTE, Rb, p, a),
                MDYN_ERR_BAD_ROTATION, "reflected R");
    memcpy(Rb, ident, sizeof Rb);
    Rb[8] = MDYN_REAL_C(-1.0);
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, MDYN_JOINT_REVOLUTE, Rb, p, a),
                MDYN_ERR_BAD_ROTATION, "diag(1,1,-1)");
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, MDYN_JOINT_REVOLUTE, R, p, zero3), MDYN_ERR_BAD_AXIS,
                "zero axis");
    {
        /* |a|^2 - 1 = +-4 MDYN_AXIS_TOL: beyond the renormalisation tolerance */
        const mdyn_real hi = TR(1.0 + 2.0 * TD(MDYN_AXIS_TOL));
        const mdyn_real lo = TR(1.0 - 2.0 * TD(MDYN_AXIS_TOL));
        const mdyn_real a2[3] = {C0, C0, MDYN_REAL_C(2.0)};
        const mdyn_real ah[3] = {C0, C0, hi};
        const mdyn_real al[3] = {lo, C0, C0};
        const mdyn_real ag[3] = {TR(0.6 * TD(hi)), C0, TR(0.8 * TD(hi))};
        EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, MDYN_JOINT_REVOLUTE, R, p, a2), MDYN_ERR_BAD_AXIS,
                    "axis 2z");
        EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, MDYN_JOINT_PRISMATIC, R, p, ah), MDYN_ERR_BAD_AXIS,
                    "axis (1+2tol) z");
        EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, MDYN_JOINT_REVOLUTE, R, p, al), MDYN_ERR_BAD_AXIS,
                    "axis (1-2tol) x");
        EXPECT_FAIL(&m, mdyn_model_add_joint(&m, 0, MDYN_JOINT_REVOLUTE, R, p, ag), MDYN_ERR_BAD_AXIS,
                    "general axis (1+2tol)");
    }
    /* full model: joint MDYN_MAX_DOF + 1 */
    while (m.n < MDYN_MAX_DOF) {
        const int next = m.n;
        assert_int_equal(mdyn_model_add_joint(&m, next - 1, MDYN_JOINT_REVOLUTE, R, p, a), next);
    }
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, m.n - 1, MDYN_JOINT_REVOLUTE, R, p, a),
                MDYN_ERR_TOO_MANY_JOINTS, "joint MAX_DOF + 1");
    EXPECT_FAIL(&m, mdyn_model_add_joint(&m, -1, MDYN_JOINT_REVOLUTE, R, p, a),
                MDYN_ERR_TOO_MANY_JOINTS, "joint MAX_DOF + 1 at the base");
    assert_int_equal(mdyn_model_check(&m), MDYN_OK);
}

/* The four inertia setters share one signature here; in_frame and merge use
 * a fixed valid pose (g_R, g_p). */
typedef int (*inertia_fn)(mdyn_model *m, int joint, mdyn_real mass, const mdyn_real com[3],
                          const mdyn_real in[6]);
static mdyn_real g_R[9], g_p[3];

static int in_frame_fixed(mdyn_model *m, int j, mdyn_real mass, const mdyn_real c[3],
                          const mdyn_real in[6])
{
    return mdyn_model_set_link_inertia_in_frame(m, j, g_R, g_p, mass, c, in);
}

static int merge_fixed(mdyn_model *m, int j, mdyn_real mass, const mdyn_real c[3],
                       const mdyn_real in[6])
{
    return mdyn_model_merge_fixed_body(m, j, g_R, g_p, mass, c, in);
}

static void inertia_suite(inertia_fn fn, const char *fname, int base_ok)
{
    static mdyn_model m;
    mdyn_real mass = MDYN_REAL_C(1.2), com[3] = {MDYN_REAL_C(0.1), MDYN_REAL_C(-0.05), MDYN_REAL_C(0.2)};
    mdyn_real in[6], cb[3], ib[6];
    set_inertia6(in, 0.02, 0.001, -0.002, 0.03, 0.0005, 0.025);
    build_valid(&m);
    assert_int_equal(fn(&m, 2, mass, com, in), MDYN_OK); /* the inputs are valid */
    build_valid(&m);

    assert_int_equal(fn(NULL, 0, mass, com, in), MDYN_ERR_NULL);
    EXPECT_FAIL(&m, fn(&m, 0, mass, NULL, in), MDYN_ERR_NULL, "%s com NULL", fname);
    EXPECT_FAIL(&m, fn(&m, 0, mass, com, NULL), MDYN_ERR_NULL, "%s inertia NULL", fname);
    if (!base_ok) EXPECT_FAIL(&m, fn(&m, -1, mass, com, in), MDYN_ERR_BAD_INDEX, "%s joint -1", fname);
    EXPECT_FAIL(&m, fn(&m, -2, mass, com, in), MDYN_ERR_BAD_INDEX, "%s joint -2", fname);
    EXPECT_FAIL(&m, fn(&m, N_DYN, mass, com, in), MDYN_ERR_BAD_INDEX, "%s joint n", fname);
    EXPECT_FAIL(&m, fn(&m, MDYN_MAX_DOF, mass, com, in), MDYN_ERR_BAD_INDEX, "%s joint MAX", fname);
    EXPECT_FAIL(&m, fn(&m, INT_MIN, mass, com, in), MDYN_ERR_BAD_INDEX, "%s joint INT_MIN", fname);
    for (int b = 0; b < NBAD; ++b) {
        EXPECT_FAIL(&m, fn(&m, 1, bad[b], com, in), MDYN_ERR_NONFINITE_MODEL, "%s mass %g", fname,
                    TD(bad[b]));
        for (int k = 0; k < 3; ++k) {
            memcpy(cb, com, sizeof cb);
            cb[k] = bad[b];
            EXPECT_FAIL(&m, fn(&m, 1, mass, cb, in), MDYN_ERR_NONFINITE_MODEL, "%s com[%d] %g",
                        fname, k, TD(bad[b]));
        }
        for (int k = 0; k < 6; ++k) {
            memcpy(ib, in, sizeof ib);
            ib[k] = bad[b];
            EXPECT_FAIL(&m, fn(&m, 1, mass, com, ib), MDYN_ERR_NONFINITE_MODEL, "%s inertia[%d] %g",
                        fname, k, TD(bad[b]));
        }
    }
    EXPECT_FAIL(&m, fn(&m, 1, MDYN_REAL_C(-1.0), com, in), MDYN_ERR_NEGATIVE_MASS, "%s mass -1", fname);
    EXPECT_FAIL(&m, fn(&m, 1, TINY_NEG, com, in), MDYN_ERR_NEGATIVE_MASS,
                "%s mass -1e-30", fname);
    set_inertia6(ib, -0.01, 0, 0, 0.02, 0, 0.02);
    EXPECT_FAIL(&m, fn(&m, 1, mass, com, ib), MDYN_ERR_INERTIA_NOT_PSD, "%s negative ixx", fname);
    set_inertia6(ib, 0.01, 0.02, 0, 0.01, 0, 0.01);
    EXPECT_FAIL(&m, fn(&m, 1, mass, com, ib), MDYN_ERR_INERTIA_NOT_PSD, "%s indefinite", fname);
    set_inertia6(ib, 0.01, 0, 0, 0.01, 0, 0.03);
    EXPECT_FAIL(&m, fn(&m, 1, mass, com, ib), MDYN_ERR_INERTIA_TRIANGLE, "%s diag(1,1,3)", fname);
    set_inertia6(ib, 0.02, 0.01, 0.01, 0.02, 0.01, 0.02);
    EXPECT_FAIL(&m, fn(&m, 1, mass, com, ib), MDYN_ERR_INERTIA_TRIANGLE, "%s rotated (4,1,1)", fname);
    /* a thin rod sits on the triangle bound: accepted */
    set_inertia6(ib, 0, 0, 0, 0.01, 0, 0.01);
    assert_int_equal(fn(&m, 1, mass, com, ib), MDYN_OK);
}

static void test_inertia_setter_errors(void **state)
{
    (void)state;
    init_bad();
    tu_seed(88);
    tu_random_rotation(g_R);
    tu_random_vector(g_p, 3, 0.3);
    inertia_suite(mdyn_model_set_link_inertia, "set_link_inertia", 0);
    inertia_suite(mdyn_model_set_payload, "set_payload", 0);
    inertia_suite(in_frame_fixed, "set_link_inertia_in_frame", 0);
    inertia_suite(merge_fixed, "merge_fixed_body", 1);
}

/* The frame (R, p) arguments of set_link_inertia_in_frame and merge. */
static void test_frame_arg_errors(void **state)
{
    static mdyn_model m;
    mdyn_real R[9], p[3], Rb[9], pb[3], in[6];
    const mdyn_real com[3] = {MDYN_REAL_C(0.1), C0, MDYN_REAL_C(0.05)};
    const mdyn_real mass = MDYN_REAL_C(0.7);
    (void)state;
    init_bad();
    tu_seed(99);
    tu_random_rotation(R);
    tu_random_vector(p, 3, 0.3);
    set_inertia6(in, 0.01, 0, 0, 0.012, 0, 0.015);
    build_valid(&m);
    for (int which = 0; which < 2; ++which) {
        const char *fname = which ? "merge_fixed_body" : "set_link_inertia_in_frame";
#define CALL(RR, PP)                                                                     \
    (which ? mdyn_model_merge_fixed_body(&m, 2, (RR), (PP), mass, com, in)              \
           : mdyn_model_set_link_inertia_in_frame(&m, 2, (RR), (PP), mass, com, in))
        EXPECT_FAIL(&m, CALL(NULL, p), MDYN_ERR_NULL, "%s R NULL", fname);
        EXPECT_FAIL(&m, CALL(R, NULL), MDYN_ERR_NULL, "%s p NULL", fname);
        for (int b = 0; b < NBAD; ++b) {
            for (int k = 0; k < 9; ++k) {
                memcpy(Rb, R, sizeof Rb);
                Rb[k] = bad[b];
                EXPECT_FAIL(&m, CALL(Rb, p), MDYN_ERR_NONFINITE_MODEL, "%s R[%d] %g", fname, k,
                            TD(bad[b]));
            }
            for (int k = 0; k < 3; ++k) {
                memcpy(pb, p, sizeof pb);
                pb[k] = bad[b];
                EXPECT_FAIL(&m, CALL(R, pb), MDYN_ERR_NONFINITE_MODEL, "%s p[%d] %g", fname, k,
                            TD(bad[b]));
            }
        }
        memcpy(Rb, R, sizeof Rb);
        BUMP(Rb[5], MDYN_REAL_C(1e-3));
        EXPECT_FAIL(&m, CALL(Rb, p), MDYN_ERR_BAD_ROTATION, "%s skewed R", fname);
        for (int k = 0; k < 9; ++k) Rb[k] = mdyn_neg(R[k]);
        EXPECT_FAIL(&m, CALL(Rb, p), MDYN_ERR_BAD_ROTATION, "%s -R (det -1)", fname);
        memcpy(Rb, ident, sizeof Rb);
        Rb[0] = MDYN_REAL_C(-1.0);
        EXPECT_FAIL(&m, CALL(Rb, p), MDYN_ERR_BAD_ROTATION, "%s diag(-1,1,1)", fname);
#undef CALL
    }
}

static void test_scalar_setter_errors(void **state)
{
    static mdyn_model m;
    mdyn_real g[3];
    (void)state;
    init_bad();
    build_valid(&m);
    /* gravity */
    assert_int_equal(mdyn_model_set_gravity(NULL, zero3), MDYN_ERR_NULL);
    EXPECT_FAIL(&m, mdyn_model_set_gravity(&m, NULL), MDYN_ERR_NULL, "gravity NULL");
    for (int b = 0; b < NBAD; ++b)
        for (int k = 0; k < 3; ++k) {
            memcpy(g, zero3, sizeof g);
            g[k] = bad[b];
            EXPECT_FAIL(&m, mdyn_model_set_gravity(&m, g), MDYN_ERR_NONFINITE_MODEL, "g[%d] %g", k,
                        TD(bad[b]));
        }
    /* armature */
    assert_int_equal(mdyn_model_set_armature(NULL, 0, C0), MDYN_ERR_NULL);
    EXPECT_FAIL(&m, mdyn_model_set_armature(&m, -1, C0), MDYN_ERR_BAD_INDEX, "armature joint -1");
    EXPECT_FAIL(&m, mdyn_model_set_armature(&m, N_DYN, C0), MDYN_ERR_BAD_INDEX, "armature joint n");
    EXPECT_FAIL(&m, mdyn_model_set_armature(&m, 1, MDYN_REAL_C(-0.1)), MDYN_ERR_BAD_JOINT_PARAM,
                "armature < 0");
    for (int b = 0; b < NBAD; ++b)
        EXPECT_FAIL(&m, mdyn_model_set_armature(&m, 1, bad[b]), MDYN_ERR_NONFINITE_MODEL,
                    "armature %g", TD(bad[b]));
    /* friction */
    {
        const mdyn_real v = MDYN_REAL_C(0.1), c = MDYN_REAL_C(0.2), cv = MDYN_REAL_C(0.01);
        assert_int_equal(mdyn_model_set_friction(NULL, 0, v, c, cv), MDYN_ERR_NULL);
        EXPECT_FAIL(&m, mdyn_model_set_friction(&m, -1, v, c, cv), MDYN_ERR_BAD_INDEX, "friction -1");
        EXPECT_FAIL(&m, mdyn_model_set_friction(&m, N_DYN, v, c, cv), MDYN_ERR_BAD_INDEX,
                    "friction n");
        for (int b = 0; b < NBAD; ++b) {
            EXPECT_FAIL(&m, mdyn_model_set_friction(&m, 0, bad[b], c, cv), MDYN_ERR_NONFINITE_MODEL,
                        "viscous %g", TD(bad[b]));
            EXPECT_FAIL(&m, mdyn_model_set_friction(&m, 0, v, bad[b], cv), MDYN_ERR_NONFINITE_MODEL,
                        "coulomb %g", TD(bad[b]));
            EXPECT_FAIL(&m, mdyn_model_set_friction(&m, 0, v, c, bad[b]), MDYN_ERR_NONFINITE_MODEL,
                        "coulomb_velocity %g", TD(bad[b]));
        }
        EXPECT_FAIL(&m, mdyn_model_set_friction(&m, 0, mdyn_neg(v), c, cv), MDYN_ERR_BAD_JOINT_PARAM,
                    "viscous < 0");
        EXPECT_FAIL(&m, mdyn_model_set_friction(&m, 0, v, mdyn_neg(c), cv), MDYN_ERR_BAD_JOINT_PARAM,
                    "coulomb < 0");
        EXPECT_FAIL(&m, mdyn_model_set_friction(&m, 0, v, c, C0), MDYN_ERR_BAD_JOINT_PARAM,
                    "coulomb_velocity 0");
        EXPECT_FAIL(&m, mdyn_model_set_friction(&m, 0, v, c, mdyn_neg(cv)), MDYN_ERR_BAD_JOINT_PARAM,
                    "coulomb_velocity < 0");
    }
    /* limits */
    {
        const mdyn_real lo = MDYN_REAL_C(-1.0), hi = C1, vm = MDYN_REAL_C(2.0), tm = MDYN_REAL_C(10.0);
        assert_int_equal(mdyn_model_set_limits(NULL, 0, lo, hi, vm, tm), MDYN_ERR_NULL);
        EXPECT_FAIL(&m, mdyn_model_set_limits(&m, -1, lo, hi, vm, tm), MDYN_ERR_BAD_INDEX, "limits -1");
        EXPECT_FAIL(&m, mdyn_model_set_limits(&m, N_DYN, lo, hi, vm, tm), MDYN_ERR_BAD_INDEX,
                    "limits n");
        for (int b = 0; b < NBAD; ++b) {
            EXPECT_FAIL(&m, mdyn_model_set_limits(&m, 0, bad[b], hi, vm, tm), MDYN_ERR_NONFINITE_MODEL,
                        "q_min %g", TD(bad[b]));
            EXPECT_FAIL(&m, mdyn_model_set_limits(&m, 0, lo, bad[b], vm, tm), MDYN_ERR_NONFINITE_MODEL,
                        "q_max %g", TD(bad[b]));
            EXPECT_FAIL(&m, mdyn_model_set_limits(&m, 0, lo, hi, bad[b], tm), MDYN_ERR_NONFINITE_MODEL,
                        "qd_max %g", TD(bad[b]));
            EXPECT_FAIL(&m, mdyn_model_set_limits(&m, 0, lo, hi, vm, bad[b]), MDYN_ERR_NONFINITE_MODEL,
                        "tau_max %g", TD(bad[b]));
        }
        EXPECT_FAIL(&m, mdyn_model_set_limits(&m, 0, hi, lo, vm, tm), MDYN_ERR_BAD_LIMITS,
                    "q_min > q_max");
        EXPECT_FAIL(&m, mdyn_model_set_limits(&m, 0, lo, hi, mdyn_neg(vm), tm), MDYN_ERR_BAD_LIMITS,
                    "qd_max < 0");
        EXPECT_FAIL(&m, mdyn_model_set_limits(&m, 0, lo, hi, vm, mdyn_neg(tm)), MDYN_ERR_BAD_LIMITS,
                    "tau_max < 0");
    }
    assert_int_equal(mdyn_model_check(&m), MDYN_OK);
}

static void test_dh_errors(void **state)
{
    static mdyn_model m;
    mdyn_dh_row rows[3], rb[3];
    mdyn_real R[9], p[3];
    (void)state;
    init_bad();
    for (int i = 0; i < 3; ++i) {
        rows[i].type = (i == 1) ? MDYN_JOINT_PRISMATIC : MDYN_JOINT_REVOLUTE;
        rows[i].a = MDYN_REAL_C(0.3);
        rows[i].alpha = MDYN_REAL_C(0.5);
        rows[i].d = MDYN_REAL_C(0.1);
        rows[i].theta = MDYN_REAL_C(-0.2);
    }
    mdyn_model_init(&m);
    assert_int_equal(mdyn_model_add_joint(&m, -1, MDYN_JOINT_REVOLUTE, ident, zero3, axis_z), 0);
    for (int conv = 0; conv < 2; ++conv) {
        const mdyn_dh_convention cv = (mdyn_dh_convention)conv;
        assert_int_equal(mdyn_model_add_dh_chain(NULL, cv, -1, rows, 3), MDYN_ERR_NULL);
        EXPECT_FAIL(&m, mdyn_model_add_dh_chain(&m, cv, -1, NULL, 3), MDYN_ERR_NULL, "rows NULL");
        EXPECT_FAIL(&m, mdyn_model_add_dh_chain(&m, cv, -1, rows, 0), MDYN_ERR_BAD_ARG, "count 0");
        EXPECT_FAIL(&m, mdyn_model_add_dh_chain(&m, cv, -1, rows, -1), MDYN_ERR_BAD_ARG, "count -1");
        EXPECT_FAIL(&m, mdyn_model_add_dh_chain(&m, cv, 1, rows, 3), MDYN_ERR_BAD_PARENT, "parent n");
        EXPECT_FAIL(&m, mdyn_model_add_dh_chain(&m, cv, -2, rows, 3), MDYN_ERR_BAD_PARENT,
                    "parent -2");
        /* a bad value in the last row: no joint may be added at all */
        for (int b = 0; b < NBAD; ++b)
            for (int f = 0; f < 4; ++f) {
                memcpy(rb, rows, sizeof rb);
                mdyn_real *field = (f == 0) ? &rb[2].a : (f == 1) ? &rb[2].alpha
                                 : (f == 2) ? &rb[2].d : &rb[2].theta;
                *field = bad[b];
                EXPECT_FAIL(&m, mdyn_model_add_dh_chain(&m, cv, 0, rb, 3), MDYN_ERR_NONFINITE_ARG,
                            "conv %d last row field %d = %g", conv, f, TD(bad[b]));
            }
        /* too many: MDYN_MAX_DOF joints in one call on a model with one */
        {
            mdyn_dh_row many[MDYN_MAX_DOF];
            for (int i = 0; i < MDYN_MAX_DOF; ++i) many[i] = rows[i % 3];
            EXPECT_FAIL(&m, mdyn_model_add_dh_chain(&m, cv, 0, many, MDYN_MAX_DOF),
                        MDYN_ERR_TOO_MANY_JOINTS, "conv %d MAX_DOF rows on 1 joint", conv);
        }
    }
    EXPECT_FAIL(&m, mdyn_model_add_dh_chain(&m, (mdyn_dh_convention)2, -1, rows, 3), MDYN_ERR_BAD_ARG,
                "conv 2");
    EXPECT_FAIL(&m, mdyn_model_add_dh_chain(&m, (mdyn_dh_convention)-1, -1, rows, 3),
                MDYN_ERR_BAD_ARG, "conv -1");
    assert_int_equal(m.n, 1);

    /* mdyn_dh_link_frame */
    for (int conv = 0; conv < 2; ++conv) {
        const mdyn_dh_convention cv = (mdyn_dh_convention)conv;
        assert_int_equal(mdyn_dh_link_frame(cv, &rows[0], R, p), MDYN_OK);
        assert_int_equal(mdyn_dh_link_frame(cv, NULL, R, p), MDYN_ERR_NULL);
        assert_int_equal(mdyn_dh_link_frame(cv, &rows[0], NULL, p), MDYN_ERR_NULL);
        assert_int_equal(mdyn_dh_link_frame(cv, &rows[0], R, NULL), MDYN_ERR_NULL);
        for (int b = 0; b < NBAD; ++b)
            for (int f = 0; f < 4; ++f) {
                mdyn_dh_row r = rows[0];
                mdyn_real *field = (f == 0) ? &r.a : (f == 1) ? &r.alpha : (f == 2) ? &r.d : &r.theta;
                *field = bad[b];
                EXPECT_RC(mdyn_dh_link_frame(cv, &r, R, p), MDYN_ERR_NONFINITE_ARG,
                          "dh_link_frame conv %d field %d = %g", conv, f, TD(bad[b]));
            }
        {
            mdyn_dh_row r = rows[0];
            r.type = (mdyn_joint_type)2;
            EXPECT_RC(mdyn_dh_link_frame(cv, &r, R, p), MDYN_ERR_BAD_JOINT_TYPE,
                      "dh_link_frame conv %d type 2", conv);
        }
    }
    EXPECT_RC(mdyn_dh_link_frame((mdyn_dh_convention)2, &rows[0], R, p), MDYN_ERR_BAD_ARG,
              "dh_link_frame conv 2");
    EXPECT_RC(mdyn_dh_link_frame((mdyn_dh_convention)-1, &rows[0], R, p), MDYN_ERR_BAD_ARG,
              "dh_link_frame conv -1");
}

/* A row with an unknown joint type: MDYN_ERR_BAD_JOINT_TYPE, no joint added. */
static void test_dh_bad_type(void **state)
{
    static mdyn_model m;
    mdyn_dh_row rows[3];
    (void)state;
    for (int i = 0; i < 3; ++i) {
        rows[i].type = MDYN_JOINT_REVOLUTE;
        rows[i].a = MDYN_REAL_C(0.3);
        rows[i].alpha = MDYN_REAL_C(0.5);
        rows[i].d = MDYN_REAL_C(0.1);
        rows[i].theta = MDYN_REAL_C(-0.2);
    }
    rows[2].type = (mdyn_joint_type)2;
    mdyn_model_init(&m);
    for (int conv = 0; conv < 2; ++conv)
        EXPECT_FAIL(&m, mdyn_model_add_dh_chain(&m, (mdyn_dh_convention)conv, -1, rows, 3),
                    MDYN_ERR_BAD_JOINT_TYPE, "conv %d type 2 in the last row", conv);
}

static void test_rpy_errors(void **state)
{
    mdyn_real R[9];
    (void)state;
    init_bad();
    assert_int_equal(mdyn_rpy_to_matrix(MDYN_REAL_C(0.1), MDYN_REAL_C(0.2), MDYN_REAL_C(0.3), NULL),
                     MDYN_ERR_NULL);
    for (int b = 0; b < NBAD; ++b) {
        EXPECT_RC(mdyn_rpy_to_matrix(bad[b], C0, C0, R), MDYN_ERR_NONFINITE_ARG, "roll %g",
                  TD(bad[b]));
        EXPECT_RC(mdyn_rpy_to_matrix(C0, bad[b], C0, R), MDYN_ERR_NONFINITE_ARG, "pitch %g",
                  TD(bad[b]));
        EXPECT_RC(mdyn_rpy_to_matrix(C0, C0, bad[b], R), MDYN_ERR_NONFINITE_ARG, "yaw %g",
                  TD(bad[b]));
    }
}

/* ---- algorithms --------------------------------------------------------- */

enum { A_RNEA, A_GRAV, A_BIAS, A_FRIC, A_CORI, A_MASS, A_FD, A_ENERGY, A_FK, A_JAC, A_STEP, A_COUNT };
static const char *const alg_name[A_COUNT] = {"rnea", "gravity", "bias", "friction",
                                              "coriolis_matrix", "mass_matrix",
                                              "forward_dynamics", "energy", "fk", "jacobian",
                                              "step"};
enum { IN_Q = 1, IN_QD = 2, IN_QDD = 4, IN_TAU = 8, IN_FEXT = 16, IN_POINT = 32 };
static const int alg_inputs[A_COUNT] = {
    IN_Q | IN_QD | IN_QDD | IN_FEXT, IN_Q, IN_Q | IN_QD, IN_QD, IN_Q | IN_QD, IN_Q,
    IN_Q | IN_QD | IN_TAU | IN_FEXT, IN_Q | IN_QD, IN_Q, IN_Q | IN_POINT,
    IN_Q | IN_QD | IN_TAU | IN_FEXT};
/* algorithms whose output is a torque vector (zeroed on error) */
static int alg_torque(int alg)
{
    return alg == A_RNEA || alg == A_GRAV || alg == A_BIAS || alg == A_FRIC;
}

typedef struct inputs {
    const mdyn_real *q, *qd, *qdd, *tau, *fext, *point;
    int link;
    mdyn_real dt;
    mdyn_integrator method;
} inputs;

static mdyn_data g_data;
static mdyn_mass_data g_mass;
static mdyn_fd_data g_fd;
static mdyn_coriolis_data g_cor;
static mdyn_real g_out[MAXD * MAXD + 16];
static mdyn_real g_qs[MAXD], g_qds[MAXD];
static int g_step_changed;

/* Runs one algorithm on `in`, output to g_out (prefilled with 7). mdyn_step
 * works on copies g_qs, g_qds of q, qd; g_step_changed records whether it
 * modified them. */
static int run_alg(int alg, const mdyn_model *m, const inputs *in)
{
    int rc;
    fill(g_out, MAXD * MAXD + 16, 7.0);
    switch (alg) {
    case A_RNEA: return mdyn_rnea(m, &g_data, in->q, in->qd, in->qdd, in->fext, g_out);
    case A_GRAV: return mdyn_gravity(m, &g_data, in->q, g_out);
    case A_BIAS: return mdyn_bias(m, &g_data, in->q, in->qd, g_out);
    case A_FRIC: return mdyn_friction(m, in->qd, g_out);
    case A_CORI: return mdyn_coriolis_matrix(m, &g_cor, in->q, in->qd, g_out);
    case A_MASS: return mdyn_mass_matrix(m, &g_mass, in->q, g_out);
    case A_FD: return mdyn_forward_dynamics(m, &g_fd, in->q, in->qd, in->tau, in->fext, g_out);
    case A_ENERGY: return mdyn_energy(m, &g_data, in->q, in->qd, &g_out[0], &g_out[1]);
    case A_FK: return mdyn_fk(m, &g_data, in->q, in->link, g_out, g_out + 9);
    case A_JAC: return mdyn_jacobian(m, &g_data, in->q, in->link, in->point, g_out);
    default:
        memcpy(g_qs, in->q, sizeof g_qs);
        memcpy(g_qds, in->qd, sizeof g_qds);
        rc = mdyn_step(m, &g_fd, in->method, in->dt, g_qs, g_qds, in->tau, in->fext);
        g_step_changed = memcmp(g_qs, in->q, sizeof g_qs) != 0 || memcmp(g_qds, in->qd, sizeof g_qds) != 0;
        return rc;
    }
}

static mdyn_model g_dyn;
static mdyn_real g_q[MAXD], g_qd[MAXD], g_qdd[MAXD], g_tau[MAXD], g_fext[6 * MAXD], g_point[3];

static void setup_dyn(inputs *in)
{
    build_valid(&g_dyn);
    tu_seed(4242);
    memset(g_q, 0, sizeof g_q);
    memset(g_qd, 0, sizeof g_qd);
    memset(g_qdd, 0, sizeof g_qdd);
    memset(g_tau, 0, sizeof g_tau);
    memset(g_fext, 0, sizeof g_fext);
    tu_random_vector(g_q, N_DYN, 1.0);
    tu_random_vector(g_qd, N_DYN, 1.0);
    tu_random_vector(g_qdd, N_DYN, 1.0);
    tu_random_vector(g_tau, N_DYN, 1.0);
    tu_random_vector(g_fext, 6 * N_DYN, 1.0);
    tu_random_vector(g_point, 3, 0.2);
    in->q = g_q;
    in->qd = g_qd;
    in->qdd = g_qdd;
    in->tau = g_tau;
    in->fext = g_fext;
    in->point = g_point;
    in->link = N_DYN - 1;
    in->dt = MDYN_REAL_C(1e-3);
    in->method = MDYN_STEP_RK4;
}

static void test_alg_valid_baseline(void **state)
{
    inputs in;
    (void)state;
    setup_dyn(&in);
    for (int alg = 0; alg < A_COUNT; ++alg) {
        EXPECT_RC(run_alg(alg, &g_dyn, &in), MDYN_OK, "%s on valid inputs", alg_name[alg]);
        if (alg == A_STEP) assert_true(g_step_changed);
    }
    /* fext may be NULL */
    in.fext = NULL;
    EXPECT_RC(run_alg(A_RNEA, &g_dyn, &in), MDYN_OK, "rnea fext NULL");
    EXPECT_RC(run_alg(A_FD, &g_dyn, &in), MDYN_OK, "fd fext NULL");
    EXPECT_RC(run_alg(A_STEP, &g_dyn, &in), MDYN_OK, "step fext NULL");
    in.method = MDYN_STEP_SEMI_IMPLICIT_EULER;
    EXPECT_RC(run_alg(A_STEP, &g_dyn, &in), MDYN_OK, "euler step fext NULL");
    /* either energy output may be NULL */
    assert_int_equal(mdyn_energy(&g_dyn, &g_data, g_q, g_qd, NULL, &g_out[1]), MDYN_OK);
    assert_int_equal(mdyn_energy(&g_dyn, &g_data, g_q, g_qd, &g_out[0], NULL), MDYN_OK);
}

static void test_alg_null(void **state)
{
    const mdyn_model *m = &g_dyn;
    mdyn_real *o = g_out;
    inputs in;
    (void)state;
    setup_dyn(&in);
    const mdyn_real *q = g_q, *qd = g_qd, *qdd = g_qdd, *tau = g_tau, *fx = g_fext, *pt = g_point;
    const int L = N_DYN - 1;
    const mdyn_real dt = MDYN_REAL_C(1e-3);
    const mdyn_integrator rk = MDYN_STEP_RK4;
#define NUL(call) EXPECT_RC((call), MDYN_ERR_NULL, "%s", #call)
    NUL(mdyn_rnea(NULL, &g_data, q, qd, qdd, fx, o));
    NUL(mdyn_rnea(m, NULL, q, qd, qdd, fx, o));
    NUL(mdyn_rnea(m, &g_data, NULL, qd, qdd, fx, o));
    NUL(mdyn_rnea(m, &g_data, q, NULL, qdd, fx, o));
    NUL(mdyn_rnea(m, &g_data, q, qd, NULL, fx, o));
    NUL(mdyn_rnea(m, &g_data, q, qd, qdd, fx, NULL));
    NUL(mdyn_gravity(NULL, &g_data, q, o));
    NUL(mdyn_gravity(m, NULL, q, o));
    NUL(mdyn_gravity(m, &g_data, NULL, o));
    NUL(mdyn_gravity(m, &g_data, q, NULL));
    NUL(mdyn_bias(NULL, &g_data, q, qd, o));
    NUL(mdyn_bias(m, NULL, q, qd, o));
    NUL(mdyn_bias(m, &g_data, NULL, qd, o));
    NUL(mdyn_bias(m, &g_data, q, NULL, o));
    NUL(mdyn_bias(m, &g_data, q, qd, NULL));
    NUL(mdyn_friction(NULL, qd, o));
    NUL(mdyn_friction(m, NULL, o));
    NUL(mdyn_friction(m, qd, NULL));
    NUL(mdyn_coriolis_matrix(NULL, &g_cor, q, qd, o));
    NUL(mdyn_coriolis_matrix(m, NULL, q, qd, o));
    NUL(mdyn_coriolis_matrix(m, &g_cor, NULL, qd, o));
    NUL(mdyn_coriolis_matrix(m, &g_cor, q, NULL, o));
    NUL(mdyn_coriolis_matrix(m, &g_cor, q, qd, NULL));
    NUL(mdyn_mass_matrix(NULL, &g_mass, q, o));
    NUL(mdyn_mass_matrix(m, NULL, q, o));
    NUL(mdyn_mass_matrix(m, &g_mass, NULL, o));
    NUL(mdyn_mass_matrix(m, &g_mass, q, NULL));
    NUL(mdyn_forward_dynamics(NULL, &g_fd, q, qd, tau, fx, o));
    NUL(mdyn_forward_dynamics(m, NULL, q, qd, tau, fx, o));
    NUL(mdyn_forward_dynamics(m, &g_fd, NULL, qd, tau, fx, o));
    NUL(mdyn_forward_dynamics(m, &g_fd, q, NULL, tau, fx, o));
    NUL(mdyn_forward_dynamics(m, &g_fd, q, qd, NULL, fx, o));
    NUL(mdyn_forward_dynamics(m, &g_fd, q, qd, tau, fx, NULL));
    NUL(mdyn_energy(NULL, &g_data, q, qd, &o[0], &o[1]));
    NUL(mdyn_energy(m, NULL, q, qd, &o[0], &o[1]));
    NUL(mdyn_energy(m, &g_data, NULL, qd, &o[0], &o[1]));
    NUL(mdyn_energy(m, &g_data, q, NULL, &o[0], &o[1]));
    NUL(mdyn_fk(NULL, &g_data, q, L, o, o + 9));
    NUL(mdyn_fk(m, NULL, q, L, o, o + 9));
    NUL(mdyn_fk(m, &g_data, NULL, L, o, o + 9));
    NUL(mdyn_fk(m, &g_data, q, L, NULL, o + 9));
    NUL(mdyn_fk(m, &g_data, q, L, o, NULL));
    NUL(mdyn_jacobian(NULL, &g_data, q, L, pt, o));
    NUL(mdyn_jacobian(m, NULL, q, L, pt, o));
    NUL(mdyn_jacobian(m, &g_data, NULL, L, pt, o));
    NUL(mdyn_jacobian(m, &g_data, q, L, NULL, o));
    NUL(mdyn_jacobian(m, &g_data, q, L, pt, NULL));
    memcpy(g_qs, q, sizeof g_qs);
    memcpy(g_qds, qd, sizeof g_qds);
    NUL(mdyn_step(NULL, &g_fd, rk, dt, g_qs, g_qds, tau, fx));
    NUL(mdyn_step(m, NULL, rk, dt, g_qs, g_qds, tau, fx));
    NUL(mdyn_step(m, &g_fd, rk, dt, NULL, g_qds, tau, fx));
    NUL(mdyn_step(m, &g_fd, rk, dt, g_qs, NULL, tau, fx));
    NUL(mdyn_step(m, &g_fd, rk, dt, g_qs, g_qds, NULL, fx));
    assert_memory_equal(g_qs, q, sizeof g_qs);
    assert_memory_equal(g_qds, qd, sizeof g_qds);
#undef NUL
}

static void test_alg_bad_n(void **state)
{
    static mdyn_model m;
    inputs in;
    const int ns[3] = {MDYN_MAX_DOF + 1, -1, INT_MIN};
    (void)state;
    setup_dyn(&in);
    in.link = 0;
    for (int t = 0; t < 3; ++t) {
        memcpy(&m, &g_dyn, sizeof m);
        m.n = ns[t];
        for (int alg = 0; alg < A_COUNT; ++alg) {
            EXPECT_RC(run_alg(alg, &m, &in), MDYN_ERR_TOO_MANY_JOINTS, "%s n = %d", alg_name[alg],
                      ns[t]);
            if (alg == A_STEP) assert_false(g_step_changed);
        }
    }
}

static void test_alg_nonfinite_inputs(void **state)
{
    static mdyn_real buf[6 * MAXD];
    static const struct {
        int bit, code, count;
        const char *name;
    } kinds[6] = {
        {IN_Q, MDYN_ERR_NONFINITE_Q, N_DYN, "q"},
        {IN_QD, MDYN_ERR_NONFINITE_QD, N_DYN, "qd"},
        {IN_QDD, MDYN_ERR_NONFINITE_QDD, N_DYN, "qdd"},
        {IN_TAU, MDYN_ERR_NONFINITE_TAU, N_DYN, "tau"},
        {IN_FEXT, MDYN_ERR_NONFINITE_FEXT, 6 * N_DYN, "fext"},
        {IN_POINT, MDYN_ERR_NONFINITE_ARG, 3, "point"},
    };
    inputs in;
    (void)state;
    init_bad();
    setup_dyn(&in);
    for (int alg = 0; alg < A_COUNT; ++alg)
        for (int kd = 0; kd < 6; ++kd) {
            if (!(alg_inputs[alg] & kinds[kd].bit)) continue;
            for (int b = 0; b < NBAD; ++b)
                for (int k = 0; k < kinds[kd].count; ++k) {
                    inputs bi = in;
                    const mdyn_real *src = (kd == 0) ? g_q : (kd == 1) ? g_qd : (kd == 2) ? g_qdd
                                         : (kd == 3) ? g_tau : (kd == 4) ? g_fext : g_point;
                    memcpy(buf, src, sizeof(mdyn_real) * (size_t)((kd == 4) ? 6 * MAXD : (kd == 5) ? 3 : MAXD));
                    buf[k] = bad[b];
                    switch (kd) {
                    case 0: bi.q = buf; break;
                    case 1: bi.qd = buf; break;
                    case 2: bi.qdd = buf; break;
                    case 3: bi.tau = buf; break;
                    case 4: bi.fext = buf; break;
                    default: bi.point = buf; break;
                    }
                    for (int meth = 0; meth < ((alg == A_STEP) ? 2 : 1); ++meth) {
                        bi.method = (mdyn_integrator)meth;
                        EXPECT_RC(run_alg(alg, &g_dyn, &bi), kinds[kd].code, "%s %s[%d] = %g (method %d)",
                                  alg_name[alg], kinds[kd].name, k, TD(bad[b]), meth);
                        if (alg_torque(alg) && !all_zero(g_out, N_DYN)) {
                            print_error("%s: torque output not zeroed after %s[%d] = %g\n",
                                        alg_name[alg], kinds[kd].name, k, TD(bad[b]));
                            fail();
                        }
                        if (alg == A_STEP && g_step_changed) {
                            print_error("step changed q/qd after %s[%d] = %g\n", kinds[kd].name, k,
                                        TD(bad[b]));
                            fail();
                        }
                    }
                }
        }
}

static void test_alg_bad_link(void **state)
{
    inputs in;
    const int links[4] = {-1, N_DYN, MDYN_MAX_DOF, INT_MIN};
    (void)state;
    setup_dyn(&in);
    for (int t = 0; t < 4; ++t) {
        in.link = links[t];
        EXPECT_RC(run_alg(A_FK, &g_dyn, &in), MDYN_ERR_BAD_INDEX, "fk link %d", links[t]);
        EXPECT_RC(run_alg(A_JAC, &g_dyn, &in), MDYN_ERR_BAD_INDEX, "jacobian link %d", links[t]);
    }
}

static void test_step_bad_args(void **state)
{
    inputs in;
    (void)state;
    init_bad();
    setup_dyn(&in);
    const mdyn_real dts[3] = {C0, MDYN_REAL_C(-1e-3), mdyn_neg(C0)};
    for (int meth = 0; meth < 2; ++meth) {
        in.method = (mdyn_integrator)meth;
        for (int t = 0; t < 3; ++t) {
            in.dt = dts[t];
            EXPECT_RC(run_alg(A_STEP, &g_dyn, &in), MDYN_ERR_BAD_ARG, "dt %g", TD(dts[t]));
            assert_false(g_step_changed);
        }
        for (int b = 0; b < 2; ++b) { /* NaN, +inf */
            in.dt = bad[b];
            EXPECT_RC(run_alg(A_STEP, &g_dyn, &in), MDYN_ERR_NONFINITE_ARG, "dt %g", TD(bad[b]));
            assert_false(g_step_changed);
        }
    }
    in.dt = MDYN_REAL_C(1e-3);
    for (int meth = 2; meth <= 3; ++meth) {
        in.method = (mdyn_integrator)((meth == 3) ? -1 : meth);
        EXPECT_RC(run_alg(A_STEP, &g_dyn, &in), MDYN_ERR_BAD_ARG, "method %d", (int)in.method);
        assert_false(g_step_changed);
    }
}

/* A 2-link chain whose tip link has no inertia: with no armature the tip
 * joint drives nothing and forward dynamics is singular. */
static void test_singular(void **state)
{
    static mdyn_model m;
    inputs in;
    (void)state;
    setup_dyn(&in);
    for (int prism = 0; prism < 2; ++prism) {
        tu_seed(17);
        tu_random_model(&m, 2, 0, 0);
        m.joint[1].type = prism ? MDYN_JOINT_PRISMATIC : MDYN_JOINT_REVOLUTE;
        assert_int_equal(mdyn_model_set_link_inertia(&m, 1, C0, zero3, zero6), MDYN_OK);
        assert_int_equal(mdyn_model_set_armature(&m, 1, C0), MDYN_OK);
        assert_int_equal(mdyn_model_check(&m), MDYN_OK);
        EXPECT_RC(run_alg(A_FD, &m, &in), MDYN_ERR_SINGULAR, "fd massless tip (prismatic %d)", prism);
        for (int meth = 0; meth < 2; ++meth) {
            in.method = (mdyn_integrator)meth;
            EXPECT_RC(run_alg(A_STEP, &m, &in), MDYN_ERR_SINGULAR, "step massless tip, method %d", meth);
            assert_false(g_step_changed);
        }
        /* with armature the joint drives the rotor: fine */
        assert_int_equal(mdyn_model_set_armature(&m, 1, MDYN_REAL_C(0.01)), MDYN_OK);
        EXPECT_RC(run_alg(A_FD, &m, &in), MDYN_OK, "fd massless tip with armature");
        /* the mass matrix itself is computable (just singular) */
        assert_int_equal(mdyn_model_set_armature(&m, 1, C0), MDYN_OK);
        EXPECT_RC(run_alg(A_MASS, &m, &in), MDYN_OK, "mass matrix of the singular model");
    }
}

/* Revolute z joint, then two prismatic x joints: huge prismatic positions
 * and velocities overflow every algorithm's output. */
static void build_overflow_model(mdyn_model *m)
{
    const mdyn_real ax[3] = {C1, C0, C0};
    const mdyn_real p[3] = {MDYN_REAL_C(0.5), C0, C0};
    const mdyn_real c[3] = {MDYN_REAL_C(0.1), MDYN_REAL_C(0.05), C0};
    const mdyn_real in[6] = {MDYN_REAL_C(0.01), C0, C0, MDYN_REAL_C(0.01), C0, MDYN_REAL_C(0.01)};
    const mdyn_real g[3] = {C0, MDYN_REAL_C(-9.81), C0};
    mdyn_model_init(m);
    assert_int_equal(mdyn_model_set_gravity(m, g), MDYN_OK);
    assert_int_equal(mdyn_model_add_joint(m, -1, MDYN_JOINT_REVOLUTE, ident, zero3, axis_z), 0);
    assert_int_equal(mdyn_model_add_joint(m, 0, MDYN_JOINT_PRISMATIC, ident, p, ax), 1);
    assert_int_equal(mdyn_model_add_joint(m, 1, MDYN_JOINT_PRISMATIC, ident, p, ax), 2);
    for (int j = 0; j < 3; ++j) {
        assert_int_equal(mdyn_model_set_link_inertia(m, j, MDYN_REAL_C(2.0), c, in), MDYN_OK);
        assert_int_equal(mdyn_model_set_armature(m, j, MDYN_REAL_C(0.01)), MDYN_OK);
        assert_int_equal(mdyn_model_set_friction(m, j, MDYN_REAL_C(10.0), C0, MDYN_REAL_C(1e-3)), MDYN_OK);
    }
}

static void test_overflow(void **state)
{
    static mdyn_model m;
    static mdyn_real q0[MAXD], qlin[MAXD], qsq[MAXD], qdsq[MAXD], qdlin[MAXD], zero[6 * MAXD];
    inputs base, in;
    (void)state;
    build_overflow_model(&m);
    memset(zero, 0, sizeof zero);
    memset(q0, 0, sizeof q0);
    fill(qlin, 3, HUGE_LIN);
    qlin[0] = C0;
    fill(qsq, 3, HUGE_SQ);
    qsq[0] = C0;
    fill(qdsq, 3, HUGE_SQ);
    fill(qdlin, 3, HUGE_LIN);
    base.q = q0;
    base.qd = zero;
    base.qdd = zero;
    base.tau = zero;
    base.fext = NULL;
    base.point = zero;
    base.link = 2;
    base.dt = MDYN_REAL_C(1e-3);
    base.method = MDYN_STEP_RK4;
    for (int alg = 0; alg < A_COUNT; ++alg)
        EXPECT_RC(run_alg(alg, &m, &base), MDYN_OK, "%s baseline of the overflow model", alg_name[alg]);
    for (int alg = 0; alg < A_COUNT; ++alg) {
        const char *what;
        in = base;
        switch (alg) {
        case A_RNEA: case A_BIAS: case A_FD: case A_ENERGY: case A_STEP:
            in.qd = qdsq; what = "qd huge (velocity products)"; break;
        case A_GRAV: case A_FK: case A_JAC:
            in.q = qlin; what = "prismatic q near max (positions)"; break;
        case A_FRIC:
            in.qd = qdlin; what = "qd near max (viscous)"; break;
        case A_CORI:
            in.q = qsq; in.qd = qdsq; what = "q and qd huge (q qd products)"; break;
        default:
            in.q = qsq; what = "prismatic q huge (m q^2)"; break;
        }
        for (int meth = 0; meth < ((alg == A_STEP) ? 2 : 1); ++meth) {
            in.method = (mdyn_integrator)meth;
            EXPECT_RC(run_alg(alg, &m, &in), MDYN_ERR_NONFINITE_RESULT, "%s, %s (method %d)",
                      alg_name[alg], what, meth);
            if (alg_torque(alg) && !all_zero(g_out, 3)) {
                print_error("%s: torque output not zeroed after overflow: %g %g %g\n", alg_name[alg],
                            TD(g_out[0]), TD(g_out[1]), TD(g_out[2]));
                fail();
            }
            if (alg == A_STEP) assert_false(g_step_changed);
        }
    }
}

/* ---- mdyn_strerror ------------------------------------------------------ */

static void test_strerror(void **state)
{
    const char *msg[1 - MDYN_ERR_LAST];
    int code[1 - MDYN_ERR_LAST], n = 0;
    const char *unknown = "unknown error code";
    (void)state;
    assert_string_equal(mdyn_strerror(MDYN_OK), "ok");
    /* MDYN_OK and every defined code -2 .. MDYN_ERR_LAST (-1 is unused) */
    for (int c = MDYN_OK; c >= MDYN_ERR_LAST; --c) {
        if (c == -1) continue;
        const char *s = mdyn_strerror(c);
        assert_non_null(s);
        if (strlen(s) == 0 || strcmp(s, unknown) == 0) {
            print_error("code %d has no message of its own: \"%s\"\n", c, s);
            fail();
        }
        code[n] = c;
        msg[n++] = s;
    }
    for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b)
            if (strcmp(msg[a], msg[b]) == 0) {
                print_error("codes %d and %d share the message \"%s\"\n", code[a], code[b], msg[a]);
                fail();
            }
    assert_string_equal(mdyn_strerror(-1), unknown);
    assert_string_equal(mdyn_strerror(1), unknown);
    assert_string_equal(mdyn_strerror(MDYN_ERR_LAST - 1), unknown);
    assert_string_equal(mdyn_strerror(INT_MIN), unknown);
    assert_string_equal(mdyn_strerror(INT_MAX), unknown);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_check_valid_and_counts),
        cmocka_unit_test(test_check_nonfinite),
        cmocka_unit_test(test_check_structure),
        cmocka_unit_test(test_check_inertia_and_params),
        cmocka_unit_test(test_add_joint_errors),
        cmocka_unit_test(test_inertia_setter_errors),
        cmocka_unit_test(test_frame_arg_errors),
        cmocka_unit_test(test_scalar_setter_errors),
        cmocka_unit_test(test_dh_errors),
        cmocka_unit_test(test_dh_bad_type),
        cmocka_unit_test(test_rpy_errors),
        cmocka_unit_test(test_alg_valid_baseline),
        cmocka_unit_test(test_alg_null),
        cmocka_unit_test(test_alg_bad_n),
        cmocka_unit_test(test_alg_nonfinite_inputs),
        cmocka_unit_test(test_alg_bad_link),
        cmocka_unit_test(test_step_bad_args),
        cmocka_unit_test(test_singular),
        cmocka_unit_test(test_overflow),
        cmocka_unit_test(test_strerror),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
