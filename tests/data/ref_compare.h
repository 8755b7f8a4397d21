/*
 * ref_compare.h - compares an mdyn model with Pinocchio reference data
 * (ref_types.h). Header-only, shared by tests/unit/test_reference.c and the
 * programs that tests/integration/check_urdf2mdyn.sh builds from freshly generated
 * models.
 *
 * Error measure, per state and quantity: norm-wise relative,
 *   max_k |mdyn_k - ref_k| / max(max_k |ref_k|, REF_FLOOR),
 * and the worst over all states is reported. The inputs are rounded to
 * mdyn_real; in the float build the reference still holds the double
 * results, so the error includes the rounding of the inputs.
 *
 * Forward dynamics in fixed point: the error of qdd is the quantisation of
 * M and tau times cond(M), and a link inertia of a few steps (arm_prismatic's
 * spin joint, izz = 1e-4 = 6.5 steps, is stored 7 % off) dominates it
 * (measured worst 0.19). The fixed build checks the backward error instead,
 * the torque residual M_ref (qdd - qdd_ref) against tau:
 *   max_k |(M_ref (qdd - qdd_ref))_k| / max(max_k |tau_k|, REF_FLOOR),
 * which is what a Q16.16 solve can promise.
 */
#ifndef MDYN_REF_COMPARE_H
#define MDYN_REF_COMPARE_H

#include <math.h>
#include <stdio.h>

#include "mdyn/mdyn.h"
#include "ref_types.h"
/* by its path from tests/: check_urdf2mdyn.sh builds with -Itests only */
#include "support/test_real.h"

#define REF_FLOOR 1e-6

/* Tolerances (norm-wise relative, see above). double: 1e-9 everywhere, the
 * project's bound (measured worst, gcc x86-64: 2.2e-15 for RNEA, gravity,
 * mass matrix and Jacobian, 9.1e-14 for forward dynamics).
 * float: 2e-5 for RNEA, gravity, mass matrix and Jacobian (measured worst
 * 2.9e-6), 5e-4 for forward dynamics (measured 3.5e-5), which solves with M
 * and so multiplies the rounding by cond(M). */
#if MDYN_SCALAR_IS_DOUBLE
#define REF_TOL 1e-9
#define REF_TOL_ABA 1e-9
#elif MDYN_SCALAR_IS_FLOAT
#define REF_TOL 2e-5
#define REF_TOL_ABA 5e-4
#else
/* fixed: 3e-3 for RNEA, gravity, mass matrix and Jacobian (measured worst
 * 1.6e-3, the bundled Panda's gravity at a state where it is small; 1.2e-3
 * the MIT arm's mass matrix, whose entries are a few 1e-3 kg m^2; 7.3e-4
 * RNEA, 9.2e-5 Jacobian), 3e-3 for the forward dynamics torque residual
 * (measured 1.2e-3, arm_serial). */
#define REF_TOL 3e-3
#define REF_TOL_ABA 3e-3
#endif

typedef struct ref_errors {
    double rnea;
    double grav;
    double mass;
    double aba;
    double jac;
    int rc; /* first mdyn error, MDYN_OK if none */
} ref_errors;

static double ref_rel(const mdyn_real *a, const double *b, int n)
{
    double num = 0.0;
    double den = REF_FLOOR;
    int k;
    for (k = 0; k < n; ++k) {
        double e = fabs(TD(a[k]) - b[k]);
        double s = fabs(b[k]);
        if (!(e <= num)) {
            num = e; /* NaN propagates as a failure */
        }
        if (s > den) {
            den = s;
        }
    }
    return num / den;
}

#if MDYN_SCALAR_IS_FIXED
/* The torque residual of state s (see above). */
static double ref_aba_residual(const mdyn_real *qdd, const ref_robot *r, int s, int n)
{
    double num = 0.0;
    double den = REF_FLOOR;
    int i, j;
    for (i = 0; i < n; ++i) {
        double acc = 0.0;
        for (j = 0; j < n; ++j) {
            acc += r->mass[(s * n + i) * n + j] * (TD(qdd[j]) - r->aba[s * n + j]);
        }
        if (!(fabs(acc) <= num)) {
            num = fabs(acc); /* NaN propagates as a failure */
        }
        if (fabs(r->tau[s * n + i]) > den) {
            den = fabs(r->tau[s * n + i]);
        }
    }
    return num / den;
}
#endif

static void ref_max(double *worst, double e)
{
    if (!(e <= *worst)) {
        *worst = e;
    }
}

/* Worst errors of model m against r; e->rc is MDYN_OK unless a call failed
 * or the joint counts differ (MDYN_ERR_BAD_ARG). */
static void ref_compare(const mdyn_model *m, const ref_robot *r, ref_errors *e)
{
    static mdyn_data d;
    static mdyn_mass_data md;
    static mdyn_fd_data fd;
    mdyn_real q[MDYN_MAX_DOF], qd[MDYN_MAX_DOF], qdd[MDYN_MAX_DOF], tau[MDYN_MAX_DOF], out[MDYN_MAX_DOF];
    mdyn_real M[MDYN_MAX_DOF * MDYN_MAX_DOF], J[6 * MDYN_MAX_DOF], point[3];
    int s, k, n = r->n;
    e->rnea = e->grav = e->mass = e->aba = e->jac = 0.0;
    e->rc = MDYN_OK;
    if (m->n != n || n > MDYN_MAX_DOF) {
        e->rc = MDYN_ERR_BAD_ARG;
        return;
    }
    for (k = 0; k < 3; ++k) {
        point[k] = TR(r->jac_point[k]);
    }
    for (s = 0; s < r->count && e->rc == MDYN_OK; ++s) {
        for (k = 0; k < n; ++k) {
            q[k] = TR(r->q[s * n + k]);
            qd[k] = TR(r->qd[s * n + k]);
            qdd[k] = TR(r->qdd[s * n + k]);
            tau[k] = TR(r->tau[s * n + k]);
        }
        if ((e->rc = mdyn_rnea(m, &d, q, qd, qdd, NULL, out)) != MDYN_OK) {
            break;
        }
        ref_max(&e->rnea, ref_rel(out, &r->rnea[s * n], n));
        if ((e->rc = mdyn_gravity(m, &d, q, out)) != MDYN_OK) {
            break;
        }
        ref_max(&e->grav, ref_rel(out, &r->grav[s * n], n));
        if ((e->rc = mdyn_mass_matrix(m, &md, q, M)) != MDYN_OK) {
            break;
        }
        ref_max(&e->mass, ref_rel(M, &r->mass[s * n * n], n * n));
        if ((e->rc = mdyn_forward_dynamics(m, &fd, q, qd, tau, NULL, out)) != MDYN_OK) {
            break;
        }
#if MDYN_SCALAR_IS_FIXED
        ref_max(&e->aba, ref_aba_residual(out, r, s, n));
#else
        ref_max(&e->aba, ref_rel(out, &r->aba[s * n], n));
#endif
        if ((e->rc = mdyn_jacobian(m, &d, q, r->jac_link, point, J)) != MDYN_OK) {
            break;
        }
        ref_max(&e->jac, ref_rel(J, &r->jac[s * 6 * n], 6 * n));
    }
}

/* Prints one line of worst errors; returns 1 if all are within tolerance. */
static int ref_report(const char *label, const ref_errors *e)
{
    int ok = e->rc == MDYN_OK && e->rnea <= REF_TOL && e->grav <= REF_TOL && e->mass <= REF_TOL &&
             e->aba <= REF_TOL_ABA && e->jac <= REF_TOL;
    printf("  %-22s rnea %.1e  gravity %.1e  mass %.1e  aba %.1e  jacobian %.1e  %s\n", label, e->rnea,
           e->grav, e->mass, e->aba, e->jac, ok ? "ok" : (e->rc != MDYN_OK ? mdyn_strerror(e->rc) : "FAIL"));
    return ok;
}

#endif /* MDYN_REF_COMPARE_H */
