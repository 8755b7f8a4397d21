/* test_util.c - see test_util.h. */
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static uint64_t rng_state = 0x9E3779B97F4A7C15u;

void tu_seed(uint64_t seed) { rng_state = seed; }

static uint64_t splitmix64(void)
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

double tu_uniform(double lo, double hi)
{
    double u = (double)(splitmix64() >> 11) * (1.0 / 9007199254740992.0);
    return lo + (hi - lo) * u;
}

int tu_randint(int n) { return (int)(splitmix64() % (uint64_t)n); }

static void must(int rc, const char *what)
{
    if (rc < 0) {
        fprintf(stderr, "test_util: %s failed: %s\n", what, mdyn_strerror(rc));
        abort();
    }
}

void tu_random_rotation(mdyn_real R[9])
{
    must(mdyn_rpy_to_matrix(TR(tu_uniform(-3.1, 3.1)), TR(tu_uniform(-1.5, 1.5)),
                            TR(tu_uniform(-3.1, 3.1)), R),
         "rpy");
}

void tu_random_inertia(mdyn_real *mass, mdyn_real com[3], mdyn_real inertia[6])
{
    /* Principal second moments s_k >= 0 give principal inertias
     * (s1 + s2, s0 + s2, s0 + s1), which satisfy the triangle inequality. */
    double s[3], d[3], R[9], I[9];
    mdyn_real Rr[9];
    int i, j, k;
    for (k = 0; k < 3; ++k) s[k] = tu_uniform(0.001, 0.05);
    d[0] = s[1] + s[2];
    d[1] = s[0] + s[2];
    d[2] = s[0] + s[1];
    tu_random_rotation(Rr);
    for (k = 0; k < 9; ++k) R[k] = TD(Rr[k]);
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) {
            double acc = 0.0;
            for (k = 0; k < 3; ++k) acc += R[3 * i + k] * d[k] * R[3 * j + k];
            I[3 * i + j] = acc;
        }
    *mass = TR(tu_uniform(0.2, 3.0));
    for (k = 0; k < 3; ++k) com[k] = TR(tu_uniform(-0.3, 0.3));
    inertia[0] = TR(I[0]);
    inertia[1] = TR(I[1]);
    inertia[2] = TR(I[2]);
    inertia[3] = TR(I[4]);
    inertia[4] = TR(I[5]);
    inertia[5] = TR(I[8]);
}

static void random_axis(mdyn_real axis[3])
{
    int kind = tu_randint(8);
    axis[0] = axis[1] = axis[2] = MDYN_REAL_C(0.0);
    if (kind < 6) {
        axis[kind % 3] = TR((kind < 3) ? 1.0 : -1.0);
    } else {
        double v[3], n2 = 0.0, inv;
        int k;
        do {
            n2 = 0.0;
            for (k = 0; k < 3; ++k) {
                v[k] = tu_uniform(-1.0, 1.0);
                n2 += v[k] * v[k];
            }
        } while (n2 < 0.1);
        inv = 1.0 / sqrt(n2);
        for (k = 0; k < 3; ++k) axis[k] = TR(v[k] * inv);
    }
}

void tu_random_model(mdyn_model *m, int n, int branched, int prismatic)
{
    int i, k;
    mdyn_model_init(m);
    for (i = 0; i < n; ++i) {
        mdyn_real R[9], p[3], axis[3], mass, com[3], inertia[6];
        int parent = (i == 0) ? -1 : (branched ? tu_randint(i + 1) - 1 : i - 1);
        mdyn_joint_type type =
            (prismatic && tu_randint(3) == 0) ? MDYN_JOINT_PRISMATIC : MDYN_JOINT_REVOLUTE;
        if (tu_randint(4) == 0) {
            for (k = 0; k < 9; ++k) R[k] = TR((k % 4 == 0) ? 1.0 : 0.0);
        } else {
            tu_random_rotation(R);
        }
        for (k = 0; k < 3; ++k) p[k] = TR(tu_uniform(-0.5, 0.5));
        random_axis(axis);
        must(mdyn_model_add_joint(m, parent, type, R, p, axis), "add_joint");
        tu_random_inertia(&mass, com, inertia);
        must(mdyn_model_set_link_inertia(m, i, mass, com, inertia), "set_link_inertia");
        must(mdyn_model_set_armature(m, i, TR(tu_uniform(0.0, 0.1))), "set_armature");
    }
}

void tu_random_vector(mdyn_real *x, int n, double scale)
{
    int i;
    for (i = 0; i < n; ++i) x[i] = TR(tu_uniform(-scale, scale));
}

/* Every constant through MDYN_REAL_C: a bare 1 would be one step (2^-16)
 * in the fixed-point build. */
static const mdyn_real identity3[9] = {
    MDYN_REAL_C(1.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0),
    MDYN_REAL_C(0.0), MDYN_REAL_C(1.0), MDYN_REAL_C(0.0),
    MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(1.0),
};
static const mdyn_real axis_z[3] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(1.0)};

static void lecture_arm(mdyn_model *m, double m1, double m2, double l1, double l2,
                        double g, int distributed)
{
    /* Point masses hang along -y at q = 0; rods lie along +x. */
    const double dir[3] = {distributed ? 1.0 : 0.0, distributed ? 0.0 : -1.0, 0.0};
    const double frac = distributed ? 0.5 : 1.0;
    mdyn_real p0[3], p1[3], c1[3], c2[3], I1[6], I2[6];
    mdyn_real grav[3] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
    int k;
    grav[1] = TR(-g);
    for (k = 0; k < 6; ++k) {
        I1[k] = MDYN_REAL_C(0.0);
        I2[k] = MDYN_REAL_C(0.0);
    }
    for (k = 0; k < 3; ++k) {
        p0[k] = MDYN_REAL_C(0.0);
        p1[k] = TR(dir[k] * l1);
        c1[k] = TR(dir[k] * l1 * frac);
        c2[k] = TR(dir[k] * l2 * frac);
    }
    if (distributed) {
        /* Thin rod along x: iyy = izz = m l^2 / 12, ixx = 0. */
        I1[3] = I1[5] = TR(m1 * l1 * l1 / 12.0);
        I2[3] = I2[5] = TR(m2 * l2 * l2 / 12.0);
    }
    mdyn_model_init(m);
    must(mdyn_model_set_gravity(m, grav), "set_gravity");
    must(mdyn_model_add_joint(m, -1, MDYN_JOINT_REVOLUTE, identity3, p0, axis_z), "add_joint");
    must(mdyn_model_add_joint(m, 0, MDYN_JOINT_REVOLUTE, identity3, p1, axis_z), "add_joint");
    must(mdyn_model_set_link_inertia(m, 0, TR(m1), c1, I1), "inertia");
    must(mdyn_model_set_link_inertia(m, 1, TR(m2), c2, I2), "inertia");
}

void tu_lecture_point_mass(mdyn_model *m, double m1, double m2, double l1, double l2,
                           double g)
{
    lecture_arm(m, m1, m2, l1, l2, g, 0);
}

void tu_lecture_distributed(mdyn_model *m, double m1, double m2, double l1, double l2,
                            double g)
{
    lecture_arm(m, m1, m2, l1, l2, g, 1);
}

double tu_rel_err(const mdyn_real *a, const mdyn_real *b, size_t n, double floor)
{
    double num = 0.0, den = floor;
    size_t i;
    for (i = 0; i < n; ++i) {
        double e = fabs(TD(a[i]) - TD(b[i]));
        double s = fabs(TD(b[i]));
        if (!(e <= num)) num = e; /* NaN propagates as a failure */
        if (s > den) den = s;
    }
    return num / den;
}

double tu_rel_err_d(const mdyn_real *a, const double *b, size_t n, double floor)
{
    double num = 0.0, den = floor;
    size_t i;
    for (i = 0; i < n; ++i) {
        double e = fabs(TD(a[i]) - b[i]);
        double s = fabs(b[i]);
        if (!(e <= num)) num = e;
        if (s > den) den = s;
    }
    return num / den;
}
