/*
 * bench_dynamics.c - nanoseconds per call of each algorithm (host only).
 *
 * Models: the lecture's 2-link arm, and synthetic arms shaped like typical
 * URDF and DH models (coordinate joint axes, rotated placements): a 6-DOF
 * serial chain, a 7-DOF serial chain, a 6-DOF chain with general (skewed)
 * axes, and an 8-DOF branched tree (a torso with two 3-joint arms and a
 * wrist). The comparison on the bundled real arms, side by side with
 * Pinocchio and KDL, is a benchmark of its own still to come.
 * Each figure is the best of 7 runs of a batch sized to ~20 ms, over 64
 * pseudo-random states, so it is a throughput figure with warm caches.
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "mdyn/mdyn.h"

#define NSTATES 64

static mdyn_model model;
static mdyn_data data;
static mdyn_mass_data mass_data;
static mdyn_fd_data fd_data;
static mdyn_coriolis_data cor_data;
static mdyn_real Q[NSTATES][MDYN_MAX_DOF], QD[NSTATES][MDYN_MAX_DOF], QDD[NSTATES][MDYN_MAX_DOF];
static mdyn_real out[MDYN_MAX_DOF * MDYN_MAX_DOF * 6];
static volatile double sink;

static unsigned long long rng = 88172645463325252ull;
static double uniform(double lo, double hi)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return lo + (hi - lo) * (double)(rng >> 11) * (1.0 / 9007199254740992.0);
}

static void must(int rc, const char *what)
{
    if (rc < 0) {
        fprintf(stderr, "bench: %s: %s\n", what, mdyn_strerror(rc));
        exit(1);
    }
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

enum algo { A_GRAVITY, A_RNEA, A_BIAS, A_MASS, A_FD, A_CORIOLIS, A_JACOBIAN, A_ENERGY, A_COUNT };
static const char *const algo_name[A_COUNT] = {"gravity", "rnea", "bias", "mass_matrix",
                                               "forward_dyn", "coriolis", "jacobian", "energy"};

static void run(enum algo a, int s)
{
    static const mdyn_real point[3] = {0, 0, MDYN_REAL_C(0.1)};
    mdyn_real k, p;
    switch (a) {
    case A_GRAVITY: must(mdyn_gravity(&model, &data, Q[s], out), "gravity"); break;
    case A_RNEA: must(mdyn_rnea(&model, &data, Q[s], QD[s], QDD[s], NULL, out), "rnea"); break;
    case A_BIAS: must(mdyn_bias(&model, &data, Q[s], QD[s], out), "bias"); break;
    case A_MASS: must(mdyn_mass_matrix(&model, &mass_data, Q[s], out), "mass"); break;
    case A_FD: must(mdyn_forward_dynamics(&model, &fd_data, Q[s], QD[s], QDD[s], NULL, out), "fd"); break;
    case A_CORIOLIS: must(mdyn_coriolis_matrix(&model, &cor_data, Q[s], QD[s], out), "coriolis"); break;
    case A_JACOBIAN: must(mdyn_jacobian(&model, &data, Q[s], model.n - 1, point, out), "jacobian"); break;
    case A_ENERGY:
        must(mdyn_energy(&model, &data, Q[s], QD[s], &k, &p), "energy");
        out[0] = k + p;
        break;
    default: break;
    }
}

static double time_algo(enum algo a)
{
    long iters = 64, i;
    double best = 1e30;
    int rep;
    for (;;) { /* size the batch to ~20 ms */
        double t0 = now_ns();
        for (i = 0; i < iters; ++i) run(a, (int)(i % NSTATES));
        if (now_ns() - t0 > 2e7 || iters > (1L << 26)) break;
        iters *= 2;
    }
    for (rep = 0; rep < 7; ++rep) {
        double t0 = now_ns(), dt;
        for (i = 0; i < iters; ++i) run(a, (int)(i % NSTATES));
        dt = (now_ns() - t0) / (double)iters;
        if (dt < best) best = dt;
        sink += (double)out[0];
    }
    return best;
}

static void inertia(int j, double mass, double len)
{
    const mdyn_real com[3] = {0, 0, (mdyn_real)(len / 2)};
    const double i_rod = mass * len * len / 12.0, i_ax = mass * 0.04 * 0.04 / 2.0;
    const mdyn_real I[6] = {(mdyn_real)i_rod, 0, 0, (mdyn_real)i_rod, 0, (mdyn_real)i_ax};
    must(mdyn_model_set_link_inertia(&model, j, (mdyn_real)mass, com, I), "inertia");
    must(mdyn_model_set_armature(&model, j, MDYN_REAL_C(0.01)), "armature");
}

/* A chain whose joints alternate about z and y, with 90-degree twists. */
static void build_chain(int n, int general_axes)
{
    int i;
    mdyn_model_init(&model);
    for (i = 0; i < n; ++i) {
        mdyn_real R[9], p[3] = {0, 0, MDYN_REAL_C(0.3)}, axis[3] = {0, 0, 1};
        must(mdyn_rpy_to_matrix((i % 2) ? MDYN_REAL_C(1.5707963267948966) : 0, 0, 0, R), "rpy");
        if (i == 0) p[2] = 0;
        if (general_axes) {
            axis[0] = MDYN_REAL_C(0.6);
            axis[1] = MDYN_REAL_C(0.0);
            axis[2] = MDYN_REAL_C(0.8);
        }
        must(mdyn_model_add_joint(&model, i - 1, MDYN_JOINT_REVOLUTE, R, p, axis), "joint");
        inertia(i, 3.0 - 0.3 * i, 0.3);
    }
}

static void build_tree(void)
{
    static const int parent[8] = {-1, 0, 1, 2, 0, 4, 5, 3};
    int i;
    mdyn_model_init(&model);
    for (i = 0; i < 8; ++i) {
        mdyn_real R[9], p[3] = {0, (i == 4) ? MDYN_REAL_C(-0.2) : ((i == 1) ? MDYN_REAL_C(0.2) : 0), MDYN_REAL_C(0.3)};
        const mdyn_real axis[3] = {0, (i % 2) ? 1 : 0, (i % 2) ? 0 : 1};
        must(mdyn_rpy_to_matrix(0, 0, (mdyn_real)(0.1 * i), R), "rpy");
        must(mdyn_model_add_joint(&model, parent[i], MDYN_JOINT_REVOLUTE, R, p, axis), "joint");
        inertia(i, 2.0, 0.3);
    }
}

static void build_lecture(void)
{
    static const mdyn_real eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    static const mdyn_real z[3] = {0, 0, 1}, o[3] = {0, 0, 0}, down[3] = {0, -1, 0};
    static const mdyn_real zero6[6] = {0, 0, 0, 0, 0, 0};
    mdyn_model_init(&model);
    must(mdyn_model_add_joint(&model, -1, MDYN_JOINT_REVOLUTE, eye, o, z), "joint");
    must(mdyn_model_add_joint(&model, 0, MDYN_JOINT_REVOLUTE, eye, down, z), "joint");
    must(mdyn_model_set_link_inertia(&model, 0, 1, down, zero6), "inertia");
    must(mdyn_model_set_link_inertia(&model, 1, 1, down, zero6), "inertia");
}

static void bench_model(const char *name)
{
    int s, j, a;
    must(mdyn_model_check(&model), "check");
    for (s = 0; s < NSTATES; ++s)
        for (j = 0; j < model.n; ++j) {
            Q[s][j] = (mdyn_real)uniform(-3, 3);
            QD[s][j] = (mdyn_real)uniform(-2, 2);
            QDD[s][j] = (mdyn_real)uniform(-5, 5);
        }
    printf("%-28s", name);
    for (a = 0; a < A_COUNT; ++a) printf(" %11.1f", time_algo((enum algo)a));
    printf("\n");
}

int main(void)
{
    int a;
    printf("mdyn %s, scalar %s, MDYN_MAX_DOF %d: nanoseconds per call (best of 7)\n",
           MDYN_VERSION_STRING, MDYN_SCALAR_IS_DOUBLE ? "double" : "float", MDYN_MAX_DOF);
    printf("%-28s", "model");
    for (a = 0; a < A_COUNT; ++a) printf(" %11s", algo_name[a]);
    printf("\n");
    build_lecture();
    bench_model("lecture 2-link");
    build_chain(6, 0);
    bench_model("6-DOF chain, coord. axes");
    build_chain(7, 0);
    bench_model("7-DOF chain, coord. axes");
    build_chain(6, 1);
    bench_model("6-DOF chain, general axes");
    if (MDYN_MAX_DOF >= 8) {
        build_tree();
        bench_model("8-DOF branched tree");
    }
    printf("(sink %g)\n", (double)sink * 0.0);
    printf("sizes at MDYN_MAX_DOF %d: mdyn_model %u B, mdyn_data %u B, mdyn_mass_data %u B, mdyn_fd_data %u B, "
           "mdyn_coriolis_data %u B\n",
           MDYN_MAX_DOF, (unsigned)sizeof(mdyn_model), (unsigned)sizeof(mdyn_data), (unsigned)sizeof(mdyn_mass_data),
           (unsigned)sizeof(mdyn_fd_data), (unsigned)sizeof(mdyn_coriolis_data));
    return 0;
}
