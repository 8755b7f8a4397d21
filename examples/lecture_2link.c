/*
 * lecture_2link.c - the worked examples of the dynamics lecture (section
 * 1.3), computed by mdyn: a planar 2-link arm with point masses m1 = m2 = 1
 * at the link ends, l1 = l2 = 1, g = 9.8, q = 0 hanging straight down.
 */
#include <stdio.h>
#include <stdlib.h>

#include "mdyn/mdyn.h"

#define PI_2 MDYN_REAL_C(1.5707963267948966)
#define ZERO MDYN_REAL_C(0.0)
#define ONE MDYN_REAL_C(1.0)

/* mdyn returns 0 (or a joint index) on success, a negative code on failure. */
static void check(int rc, const char *what)
{
    if (rc < 0) {
        fprintf(stderr, "%s: %s\n", what, mdyn_strerror(rc));
        exit(1);
    }
}

static void print2(const char *label, const mdyn_real v[2])
{
    printf("  %-44s (%8.3f, %8.3f)\n", label, mdyn_real_to_double(v[0]), mdyn_real_to_double(v[1]));
}

int main(void)
{
    /* Every constant through MDYN_REAL_C, so that the sample compiles with
     * any scalar type (a bare 1 would be 2^-16 in fixed point). */
    static const mdyn_real eye[9] = {ONE, ZERO, ZERO, ZERO, ONE, ZERO, ZERO, ZERO, ONE};
    static const mdyn_real z_axis[3] = {ZERO, ZERO, ONE};
    static const mdyn_real origin[3] = {ZERO, ZERO, ZERO};
    static const mdyn_real elbow[3] = {ZERO, MDYN_REAL_C(-1.0), ZERO}; /* link 1 hangs along -y */
    static const mdyn_real tip[3] = {ZERO, MDYN_REAL_C(-1.0), ZERO};   /* point mass at the link end */
    static const mdyn_real no_inertia[6] = {ZERO, ZERO, ZERO, ZERO, ZERO, ZERO};
    static const mdyn_real gravity[3] = {ZERO, MDYN_REAL_C(-9.8), ZERO};
    static mdyn_model model;
    static mdyn_data data;
    static mdyn_mass_data mass_data;
    static mdyn_fd_data fd_data;
    mdyn_real q[2], qd[2], qdd[2], tau[2], M[4];

    mdyn_model_init(&model);
    check(mdyn_model_set_gravity(&model, gravity), "gravity");
    check(mdyn_model_add_joint(&model, -1, MDYN_JOINT_REVOLUTE, eye, origin, z_axis), "joint 1");
    check(mdyn_model_add_joint(&model, 0, MDYN_JOINT_REVOLUTE, eye, elbow, z_axis), "joint 2");
    check(mdyn_model_set_link_inertia(&model, 0, ONE, tip, no_inertia), "link 1");
    check(mdyn_model_set_link_inertia(&model, 1, ONE, tip, no_inertia), "link 2");
    check(mdyn_model_check(&model), "model");

    printf("Pose 1: q = (pi/2, 0), arm horizontal, at rest\n");
    q[0] = PI_2;
    q[1] = ZERO;
    check(mdyn_mass_matrix(&model, &mass_data, q, M), "mass matrix");
    printf("  M = [[%.3f, %.3f], [%.3f, %.3f]]                (lecture: [[5, 2], [2, 1]])\n",
           mdyn_real_to_double(M[0]), mdyn_real_to_double(M[1]), mdyn_real_to_double(M[2]),
           mdyn_real_to_double(M[3]));
    check(mdyn_gravity(&model, &data, q, tau), "gravity");
    print2("G(q)                    (lecture 29.4, 9.8)", tau);
    qd[0] = qd[1] = ZERO;
    tau[0] = MDYN_REAL_C(29.4);
    tau[1] = MDYN_REAL_C(19.6);
    check(mdyn_forward_dynamics(&model, &fd_data, q, qd, tau, NULL, qdd), "forward dynamics");
    print2("qdd for tau = (29.4, 19.6)  (-19.6, 49.0)", qdd);
    qdd[0] = ZERO;
    qdd[1] = MDYN_REAL_C(25.0);
    check(mdyn_rnea(&model, &data, q, qd, qdd, NULL, tau), "rnea");
    print2("tau for qdd = (0, 25)       (79.4, 34.8)", tau);

    printf("Pose 2: q = (pi/2, pi/2)\n");
    q[1] = PI_2;
    qdd[0] = qdd[1] = ZERO;
    check(mdyn_rnea(&model, &data, q, qd, qdd, NULL, tau), "rnea");
    print2("tau at rest                 (19.6, 0)", tau);
    qd[1] = MDYN_REAL_C(2.0);
    check(mdyn_rnea(&model, &data, q, qd, qdd, NULL, tau), "rnea");
    print2("tau with qd = (0, 2)        (15.6, 0)", tau);
    return 0;
}
