/*
 * accuracy - the float and the fixed-point builds against the double build,
 * over every bundled robot and 10,000 random states within its limits.
 *
 * States: q uniform within the joint limits ([-pi, pi] where none are set),
 * qd uniform within +-qd_max (+-3 rad/s where none is set), qdd uniform in
 * +-10 rad/s^2. Error per robot and quantity: the largest |tau_build -
 * tau_double| over all states and joints, relative to the largest |tau_double|
 * over all states and joints (the robot's largest torque of that kind).
 * Bounds (issue 10): fixed point, gravity 0.01 % and RNEA 0.1 %; float
 * 0.001 % for both. Each build's model is the const table written from the
 * double model by mdyn_model2c ("table"); the "built" columns use the build's
 * own model builders (DH and RPY arithmetic in that type) for comparison.
 * Prints one table; exit status 1 if a bound is exceeded or a call fails.
 *   accuracy [STATES]
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "mdyn/mdyn.h"
#include "acc_variant.h"

typedef int (*select_fn)(int, int);
typedef int (*gravity_fn)(const double *, double *);
typedef int (*rnea_fn)(const double *, const double *, const double *, double *);

typedef struct build {
    const char *name;
    select_fn select;
    gravity_fn gravity;
    rnea_fn rnea;
    double bound_gravity;
    double bound_rnea;
} build;

static uint64_t rng = 0x9E3779B97F4A7C15u;

static double uniform(double lo, double hi)
{
    uint64_t z = (rng += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    z ^= z >> 31;
    return lo + (hi - lo) * ((double)(z >> 11) * (1.0 / 9007199254740992.0));
}

typedef struct errors {
    double worst_g, largest_g, worst_r, largest_r;
    int failed_calls;
} errors;

static void track(errors *e, const double *ref, const double *got, int n, int grav)
{
    int k;
    for (k = 0; k < n; ++k) {
        double d = fabs(got[k] - ref[k]);
        double *worst = grav ? &e->worst_g : &e->worst_r;
        double *largest = grav ? &e->largest_g : &e->largest_r;
        if (!(d <= *worst)) *worst = d;
        if (fabs(ref[k]) > *largest) *largest = fabs(ref[k]);
    }
}

int main(int argc, char **argv)
{
    static mdyn_model m;
    static mdyn_data d;
    const build builds[2] = {
        {"float", acc_select_float, acc_gravity_float, acc_rnea_float, 1e-5, 1e-5},
        {"fixed", acc_select_fixed, acc_gravity_fixed, acc_rnea_fixed, 1e-4, 1e-3},
    };
    const int states = (argc > 1) ? atoi(argv[1]) : 10000;
    int fail = 0;
    int r;
    printf("accuracy: %d random states per robot; error = largest |tau - tau_double| / largest |tau_double|\n",
           states);
    printf("%-20s %-6s %12s %12s %12s %12s  %s\n", "robot", "build", "gravity", "(built)", "rnea", "(built)",
           "bounds g / rnea");
    for (r = 0; r < mdyn_model_count(); ++r) {
        int b;
        for (b = 0; b < 2; ++b) {
            errors e[2] = {{0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}}; /* table, built */
            int variant;
            int s;
            if (mdyn_model_by_name(mdyn_model_name(r), &m) != MDYN_OK) {
                printf("accuracy: FAIL: cannot build %s in double\n", mdyn_model_name(r));
                return 1;
            }
            for (variant = 0; variant < 2; ++variant) {
                int rc = builds[b].select(r, variant == 0);
                if (rc != MDYN_OK) {
                    printf("accuracy: FAIL: %s %s model rejected: %s\n", mdyn_model_name(r), builds[b].name,
                           mdyn_strerror(rc));
                    fail = 1;
                    e[variant].failed_calls = states;
                }
            }
            rng = 0x9E3779B97F4A7C15u * (uint64_t)(r + 1);
            for (s = 0; s < states; ++s) {
                mdyn_real qr[MDYN_MAX_DOF], qdr[MDYN_MAX_DOF], qddr[MDYN_MAX_DOF], t[MDYN_MAX_DOF];
                double q[MDYN_MAX_DOF], qd[MDYN_MAX_DOF], qdd[MDYN_MAX_DOF];
                double ref_g[MDYN_MAX_DOF], ref_r[MDYN_MAX_DOF], got[MDYN_MAX_DOF];
                int k;
                for (k = 0; k < m.n; ++k) {
                    const mdyn_joint *jt = &m.joint[k];
                    const double lo = (jt->q_min > -1e6) ? jt->q_min : -3.141592653589793;
                    const double hi = (jt->q_max < 1e6) ? jt->q_max : 3.141592653589793;
                    const double vmax = (jt->qd_max < 1e6) ? jt->qd_max : 3.0;
                    q[k] = uniform(lo, hi);
                    qd[k] = uniform(-vmax, vmax);
                    qdd[k] = uniform(-10.0, 10.0);
                    qr[k] = q[k];
                    qdr[k] = qd[k];
                    qddr[k] = qdd[k];
                }
                if (mdyn_gravity(&m, &d, qr, t) != MDYN_OK) return 1;
                for (k = 0; k < m.n; ++k) ref_g[k] = t[k];
                if (mdyn_rnea(&m, &d, qr, qdr, qddr, NULL, t) != MDYN_OK) return 1;
                for (k = 0; k < m.n; ++k) ref_r[k] = t[k];
                for (variant = 0; variant < 2; ++variant) {
                    if (e[variant].failed_calls == states) continue;
                    builds[b].select(r, variant == 0);
                    if (builds[b].gravity(q, got) != MDYN_OK) e[variant].failed_calls++;
                    else track(&e[variant], ref_g, got, m.n, 1);
                    if (builds[b].rnea(q, qd, qdd, got) != MDYN_OK) e[variant].failed_calls++;
                    else track(&e[variant], ref_r, got, m.n, 0);
                }
            }
            {
                const double g0 = e[0].worst_g / e[0].largest_g, r0 = e[0].worst_r / e[0].largest_r;
                const double g1 = e[1].worst_g / e[1].largest_g, r1 = e[1].worst_r / e[1].largest_r;
                const int ok = (e[0].failed_calls == 0) && (g0 <= builds[b].bound_gravity) &&
                               (r0 <= builds[b].bound_rnea);
                printf("%-20s %-6s %11.5f%% %11.5f%% %11.5f%% %11.5f%%  %g%% / %g%%%s", mdyn_model_name(r),
                       builds[b].name, 100.0 * g0, 100.0 * g1, 100.0 * r0, 100.0 * r1,
                       100.0 * builds[b].bound_gravity, 100.0 * builds[b].bound_rnea, ok ? "" : "  FAIL");
                if (e[0].failed_calls != 0 || e[1].failed_calls != 0) {
                    printf("  (failed calls: table %d, built %d)", e[0].failed_calls, e[1].failed_calls);
                }
                printf("\n");
                if (!ok) fail = 1;
            }
        }
    }
    printf("accuracy: %s\n", fail ? "FAIL" : "PASS");
    return fail;
}
