/*
 * test_identities.c - physical and algebraic identities between the mdyn
 * algorithms over random models (tu_random_model: chains and trees, with and
 * without prismatic joints, up to MDYN_MAX_DOF joints) and random states.
 *
 * All comparisons are done in double, whatever mdyn_real is. Errors are
 * norm-wise relative to a stated scale; the worst error of each identity is
 * printed so that regressions in accuracy are visible, not only failures.
 *
 * Finite differences use the 5-point central stencil
 *   f'(0) ~ (f(-2h) - 8 f(-h) + 8 f(h) - f(2h)) / 12h
 * (truncation O(h^4)), so that a step large enough to keep rounding noise
 * small (eps |f| / h) still has negligible truncation error.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "test_util.h"

/* Overridable for a longer soak run: -DNMODELS=480 -DNSTATES=20. */
#ifndef NMODELS
#define NMODELS 48
#endif
#ifndef NSTATES
#define NSTATES 4
#endif
#define NMAX MDYN_MAX_DOF

/* Tolerances. FD_H: step of the finite differences (5-point stencil).
 * TOL_FD: their relative tolerance. Double: rounding noise ~ 1e-16 |f| /
 * 1e-3 ~ 1e-13 |f|, truncation ~ h^4 / 30 ~ 3e-14 relative, so 1e-8 is a
 * wide margin that still catches any wrong term. Float: h = 2e-2 keeps the
 * rounding noise at ~ 6e-8 / 2e-2 ~ 3e-6 relative and the truncation at
 * ~ 5e-8; 5e-3 leaves a margin for cancellation in the sums (a soak run
 * of 20000 states peaked at 5.5e-4) and still fails any wrong term, which
 * gives an O(1) relative error. */
#if MDYN_SCALAR_IS_DOUBLE
#define FD_H 1e-3
#define TOL_FD 1e-8
#elif MDYN_SCALAR_IS_FLOAT
#define FD_H 2e-2
#define TOL_FD 5e-3
#else
/* Fixed point (Q16.16): every evaluation of M, P or fk is off by a step
 * or two (1.5e-5 absolute) and q + h is rounded to a step, so the stencil
 * carries noise ~ 1.5 * 2e-5 / h absolute, large against the lightest
 * models' |M| |qd| ~ 0.1. h = 5e-2 balances it against the truncation
 * (h qd up to 0.1 rad); the worst measured over the suites is 1.45e-2
 * (8, power balance), then 1.17e-2 (5, skew of dM/dt - 2C), 2.6e-3 (6),
 * 2.2e-3 (4), 1.1e-3 (11); it moves by 2x with h between 3e-2 and 1e-1,
 * noise and not a trend. 3e-2 still fails any wrong term (O(1)). */
#define FD_H 5e-2
#define TOL_FD 3e-2
#endif

static mdyn_data g_data;
static mdyn_mass_data g_mdata;
static mdyn_fd_data g_fdata;
static mdyn_coriolis_data g_cdata;

static const double fd_off[4] = {-2.0, -1.0, 1.0, 2.0};
static const double fd_w[4] = {1.0 / 12.0, -8.0 / 12.0, 8.0 / 12.0, -1.0 / 12.0};

/* ---- small helpers -------------------------------------------------------- */

static double maxabs(const mdyn_real *x, int n)
{
    double m = 0.0;
    for (int i = 0; i < n; ++i) {
        double a = fabs(TD(x[i]));
        if (!(a <= m)) m = a; /* NaN propagates */
    }
    return m;
}

static double maxabs_d(const double *x, int n)
{
    double m = 0.0;
    for (int i = 0; i < n; ++i) {
        double a = fabs(x[i]);
        if (!(a <= m)) m = a;
    }
    return m;
}

static double dmax(double a, double b) { return (a > b) ? a : b; }

/* worst := max(worst, err), with NaN sticking. */
static void track(double *worst, double err)
{
    if (!(err <= *worst)) *worst = err;
}

static void ok(int rc) { assert_int_equal(rc, MDYN_OK); }

/* Model idx of the common family: n cycles through 1..NMAX, and the
 * (branched, prismatic) flags through all four combinations. */
static void family_model(int idx, mdyn_model *m)
{
    int n = 1 + idx % NMAX;
    int flags = (idx / NMAX) % 4;
    tu_seed(0x1D3A0000u + (uint64_t)idx);
    tu_random_model(m, n, flags & 1, (flags >> 1) & 1);
    ok(mdyn_model_check(m));
}

static void random_state(int n, mdyn_real *q, mdyn_real *qd, mdyn_real *qdd)
{
    tu_random_vector(q, n, 2.0);
    if (qd) tu_random_vector(qd, n, 2.0);
    if (qdd) tu_random_vector(qdd, n, 5.0);
}

/* Cholesky A = L L^T in double; returns 0 on success, -1 if a pivot is not
 * positive. */
static int cholesky(const double *A, int n, double *L)
{
    for (int i = 0; i < n * n; ++i) L[i] = 0.0;
    for (int j = 0; j < n; ++j) {
        double d = A[j * n + j];
        for (int k = 0; k < j; ++k) d -= L[j * n + k] * L[j * n + k];
        if (!(d > 0.0)) return -1;
        L[j * n + j] = sqrt(d);
        for (int i = j + 1; i < n; ++i) {
            double s = A[i * n + j];
            for (int k = 0; k < j; ++k) s -= L[i * n + k] * L[j * n + k];
            L[i * n + j] = s / L[j * n + j];
        }
    }
    return 0;
}

/* Eigenvalues of a symmetric matrix (cyclic Jacobi, double), unsorted. */
static void sym_eig(const double *A, int n, double *ev)
{
    double a[NMAX * NMAX];
    memcpy(a, A, sizeof(double) * (size_t)(n * n));
    for (int sweep = 0; sweep < 60; ++sweep) {
        double off = 0.0, tot = 0.0;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                tot += a[i * n + j] * a[i * n + j];
                if (i != j) off += a[i * n + j] * a[i * n + j];
            }
        if (off <= 1e-30 * tot) break;
        for (int p = 0; p < n; ++p)
            for (int r = p + 1; r < n; ++r) {
                double apr = a[p * n + r];
                if (apr == 0.0) continue;
                double th = (a[r * n + r] - a[p * n + p]) / (2.0 * apr);
                double t = ((th >= 0.0) ? 1.0 : -1.0) / (fabs(th) + sqrt(th * th + 1.0));
                double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < n; ++k) { /* columns p, r */
                    double akp = a[k * n + p], akr = a[k * n + r];
                    a[k * n + p] = c * akp - s * akr;
                    a[k * n + r] = s * akp + c * akr;
                }
                for (int k = 0; k < n; ++k) { /* rows p, r */
                    double apk = a[p * n + k], ark = a[r * n + k];
                    a[p * n + k] = c * apk - s * ark;
                    a[r * n + k] = s * apk + c * ark;
                }
            }
    }
    for (int i = 0; i < n; ++i) ev[i] = a[i * n + i];
}

static void mass_matrix_d(const mdyn_model *m, const mdyn_real *q, double *Md)
{
    mdyn_real M[NMAX * NMAX];
    ok(mdyn_mass_matrix(m, &g_mdata, q, M));
    for (int i = 0; i < m->n * m->n; ++i) Md[i] = TD(M[i]);
}

static double total_energy(const mdyn_model *m, const mdyn_real *q, const mdyn_real *qd)
{
    mdyn_real K, P;
    ok(mdyn_energy(m, &g_data, q, qd, &K, &P));
    return TD(K) + TD(P);
}

static void report(const char *what, double worst, double tol)
{
    printf("  [identities] %-44s worst %.3e (tol %.1e)\n", what, worst, tol);
    fflush(stdout);
}

/* ---- 1. M symmetric positive definite ------------------------------------- */

static void test_mass_matrix_spd(void **state)
{
    (void)state;
    mdyn_model m;
    double worst_sym = 0.0, worst_cond = 0.0, min_eig = HUGE_VAL;
    for (int idx = 0; idx < NMODELS; ++idx) {
        family_model(idx, &m);
        int n = m.n;
        for (int s = 0; s < NSTATES; ++s) {
            mdyn_real q[NMAX];
            double Md[NMAX * NMAX], L[NMAX * NMAX], ev[NMAX];
            random_state(n, q, NULL, NULL);
            mass_matrix_d(&m, q, Md);
            double scale = maxabs_d(Md, n * n), sym = 0.0;
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) track(&sym, fabs(Md[i * n + j] - Md[j * n + i]));
            sym /= scale;
            track(&worst_sym, sym);
            /* Symmetric to rounding (TU_TOL_TIGHT relative to max |M|). */
            assert_true(sym <= TU_TOL_TIGHT);
            /* Positive definite: Cholesky in double succeeds. */
            assert_int_equal(cholesky(Md, n, L), 0);
            sym_eig(Md, n, ev);
            double lo = HUGE_VAL, hi = 0.0;
            for (int i = 0; i < n; ++i) {
                if (ev[i] < lo) lo = ev[i];
                if (ev[i] > hi) hi = ev[i];
            }
            assert_true(lo > 0.0);
            if (lo < min_eig) min_eig = lo;
            track(&worst_cond, hi / lo);
        }
    }
    report("1 M symmetric (rel. max|M|)", worst_sym, TU_TOL_TIGHT);
    printf("  [identities]   smallest eigenvalue %.3e, largest condition %.3e\n", min_eig,
           worst_cond);
}

/* ---- 2. CRBA equals M column by column from RNEA --------------------------- */

static void test_crba_vs_rnea(void **state)
{
    (void)state;
    mdyn_model m, m0;
    const mdyn_real zero3[3] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
    double worst_g0 = 0.0, worst_g = 0.0;
    for (int idx = 0; idx < NMODELS; ++idx) {
        family_model(idx, &m);
        m0 = m;
        ok(mdyn_model_set_gravity(&m0, zero3));
        int n = m.n;
        for (int s = 0; s < NSTATES; ++s) {
            mdyn_real q[NMAX], zero[NMAX] = {MDYN_REAL_C(0.0)}, e[NMAX], tau0[NMAX], tauj[NMAX], tauz[NMAX];
            mdyn_real M[NMAX * NMAX];
            random_state(n, q, NULL, NULL);
            ok(mdyn_mass_matrix(&m, &g_mdata, q, M));
            double scaleM = maxabs(M, n * n);
            ok(mdyn_rnea(&m, &g_data, q, zero, zero, NULL, tau0));
            double scaleG = maxabs(tau0, n);
            double e0 = 0.0, eg = 0.0;
            for (int j = 0; j < n; ++j) {
                for (int k = 0; k < n; ++k) e[k] = TR((k == j) ? 1.0 : 0.0);
                /* Gravity as in the model, G subtracted. */
                ok(mdyn_rnea(&m, &g_data, q, zero, e, NULL, tauj));
                /* Zero gravity: the column directly. */
                ok(mdyn_rnea(&m0, &g_data, q, zero, e, NULL, tauz));
                for (int i = 0; i < n; ++i) {
                    double Mij = TD(M[i * n + j]);
                    track(&eg, fabs((TD(tauj[i]) - TD(tau0[i])) - Mij));
                    track(&e0, fabs(TD(tauz[i]) - Mij));
                }
            }
            /* Rounding only: TU_TOL_TIGHT relative to max |M|; with gravity,
             * relative to max(|M|, |G|) since G is subtracted out. */
            e0 /= scaleM;
            eg /= dmax(scaleM, scaleG);
            track(&worst_g0, e0);
            track(&worst_g, eg);
            assert_true(e0 <= TU_TOL_TIGHT);
            assert_true(eg <= TU_TOL_TIGHT);
        }
    }
    report("2 CRBA vs RNEA columns, g = 0 (rel |M|)", worst_g0, TU_TOL_TIGHT);
    report("2 CRBA vs RNEA(e_j)-RNEA(0) (rel |M|,|G|)", worst_g, TU_TOL_TIGHT);
}

/* ---- 3. ABA inverts RNEA --------------------------------------------------- */

static void test_aba_inverts_rnea(void **state)
{
    (void)state;
    mdyn_model m;
    double worst_fwd = 0.0, worst_bwd = 0.0, worst_rel = 0.0;
    for (int idx = 0; idx < NMODELS; ++idx) {
        family_model(idx, &m);
        int n = m.n;
        for (int s = 0; s < 2 * NSTATES; ++s) {
            mdyn_real q[NMAX], qd[NMAX], qdd[NMAX], qdd2[NMAX], tau[NMAX], tau2[NMAX];
            mdyn_real fext[6 * NMAX], zero[NMAX] = {MDYN_REAL_C(0.0)}, bias[NMAX];
            double Md[NMAX * NMAX], ev[NMAX];
            const mdyn_real *fx = (s & 1) ? fext : NULL; /* with and without fext */
            random_state(n, q, qd, qdd);
            tu_random_vector(fext, 6 * n, 5.0);
            ok(mdyn_rnea(&m, &g_data, q, qd, qdd, fx, tau));
            ok(mdyn_forward_dynamics(&m, &g_fdata, q, qd, tau, fx, qdd2));
            /* Backward error: the recovered qdd reproduces tau. */
            ok(mdyn_rnea(&m, &g_data, q, qd, qdd2, fx, tau2));
            ok(mdyn_rnea(&m, &g_data, q, qd, zero, fx, bias));
            mass_matrix_d(&m, q, Md);
            sym_eig(Md, n, ev);
            double lmin = HUGE_VAL, lmax = 0.0;
            for (int i = 0; i < n; ++i) {
                if (ev[i] < lmin) lmin = ev[i];
                if (ev[i] > lmax) lmax = ev[i];
            }
            /* Torque scale: the largest quantity rounded on the way. */
            double st = dmax(dmax(maxabs(tau, n), maxabs(bias, n)), lmax * maxabs(qdd, n));
            double bwd_abs = 0.0;
            for (int i = 0; i < n; ++i) track(&bwd_abs, fabs(TD(tau2[i]) - TD(tau[i])));
            double bwd = bwd_abs / st;
            /* Forward error: a rounding-level torque error st * eps moves
             * qdd by up to st * eps / lambda_min. */
            double fwd_abs = 0.0;
            for (int i = 0; i < n; ++i) track(&fwd_abs, fabs(TD(qdd2[i]) - TD(qdd[i])));
            double fwd = fwd_abs / (st / lmin);
            track(&worst_bwd, bwd);
            track(&worst_fwd, fwd);
            track(&worst_rel, fwd_abs / maxabs(qdd, n));
            assert_true(bwd <= TU_TOL_TIGHT);
            assert_true(fwd <= TU_TOL_TIGHT);
        }
    }
    report("3 ABA(RNEA): |dqdd| / (|tau|/lambda_min)", worst_fwd, TU_TOL_TIGHT);
    report("3 ABA(RNEA): RNEA(qdd') - tau (rel)", worst_bwd, TU_TOL_TIGHT);
    printf("  [identities]   plain relative qdd error max %.3e (not asserted)\n", worst_rel);
}

/* ---- 4. bias from the Christoffel symbols of M; gravity -------------------- */

/*
 * bias(q, qd) = C(q, qd) qd + G(q) against a computation that does not go
 * through the Newton-Euler recursion of mdyn_bias (and mdyn_rnea): the
 * Coriolis/centrifugal term from the Christoffel symbols of the CRBA mass
 * matrix,
 *   c_i = sum_{j,k} (dM_ij/dq_k - 1/2 dM_jk/dq_i) qd_j qd_k,
 * with dM/dq_k by the 5-point stencil in q_k alone, and G from mdyn_gravity
 * (its own path: subtree mass moments). The formula holds in any joint
 * coordinates, so prismatic joints (metres; M is a polynomial of degree 2
 * in each, which the stencil differentiates exactly) and branched trees
 * (M_ij = 0 across branches, and so are its differences) need no special
 * case; the armature is constant and drops out of dM/dq.
 *
 * Tolerance: the FD noise is ~ eps |M| / h per derivative (double ~ 1e-13,
 * float ~ 3e-6 |M|, see FD_H) times |qd|^2, summed over up to n^2 terms;
 * truncation h^4 / 30 times d^5 M / dq^5, at most ~ 2^5 |M| for trig
 * polynomials of degree 2 per revolute coordinate (double ~ 1e-12, float
 * ~ 2e-7); float also rounds q + h, moving the step by ~ eps |q| / h ~ 6e-6
 * relative. So the FD part is held to TOL_FD relative to the size of the
 * Coriolis terms, S_c = max_i sum_jk |Gamma_ijk qd_j qd_k| (at least
 * max|M| max|qd|^2, the scale of the noise); b and G themselves carry
 * rounding only, TU_TOL_TIGHT relative to S_g = max(|b|, |G|), which
 * decides alone where c vanishes (n = 1: M is constant and b = G). The
 * error is reported relative to max(S_c, S_g TU_TOL_TIGHT / TOL_FD), i.e.
 * against TOL_FD. A wrong Coriolis term gives an O(1) error; 1 % of it
 * (the term scaled by 1.01) already fails the float tolerance.
 */
static void christoffel_bias(const mdyn_model *m, const mdyn_real *q, const mdyn_real *qd,
                             double *c, double *size)
{
    int n = m->n;
    double dM[NMAX][NMAX * NMAX] = {{0}}; /* dM[k] = dM/dq_k */
    double Md[NMAX * NMAX];
    mdyn_real qs[NMAX];
    for (int k = 0; k < n; ++k)
        for (int s = 0; s < 4; ++s) {
            memcpy(qs, q, sizeof(mdyn_real) * (size_t)n);
            qs[k] = TR(TD(q[k]) + fd_off[s] * FD_H);
            mass_matrix_d(m, qs, Md);
            for (int e = 0; e < n * n; ++e) dM[k][e] += fd_w[s] * Md[e] / FD_H;
        }
    *size = 0.0;
    for (int i = 0; i < n; ++i) {
        double ci = 0.0, ai = 0.0;
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                double t = (dM[k][i * n + j] - 0.5 * dM[i][j * n + k]) * TD(qd[j]) *
                           TD(qd[k]);
                ci += t;
                ai += fabs(t);
            }
        c[i] = ci;
        *size = dmax(*size, ai);
    }
}

static void test_bias_gravity(void **state)
{
    (void)state;
    mdyn_model m;
    double worst_b = 0.0, worst_g = 0.0;
    for (int idx = 0; idx < NMODELS; ++idx) {
        family_model(idx, &m);
        int n = m.n;
        for (int s = 0; s < NSTATES; ++s) {
            mdyn_real q[NMAX], qd[NMAX], zero[NMAX] = {MDYN_REAL_C(0.0)};
            mdyn_real b[NMAX], g1[NMAX], g2[NMAX];
            double c[NMAX], Md[NMAX * NMAX], size_c;
            random_state(n, q, qd, NULL);
            ok(mdyn_bias(&m, &g_data, q, qd, b));
            ok(mdyn_gravity(&m, &g_data, q, g1));
            christoffel_bias(&m, q, qd, c, &size_c);
            mass_matrix_d(&m, q, Md);
            double qdmax = maxabs(qd, n);
            double sc = dmax(size_c, maxabs_d(Md, n * n) * qdmax * qdmax);
            double sg = dmax(maxabs(b, n), maxabs(g1, n));
            double eb = 0.0;
            for (int i = 0; i < n; ++i)
                track(&eb, fabs(TD(b[i]) - (TD(g1[i]) + c[i])));
            eb /= dmax(sc, sg * TU_TOL_TIGHT / TOL_FD);
            track(&worst_b, eb);
            assert_true(eb <= TOL_FD);
            /* mdyn_gravity's own path against the recursion with qd = qdd
             * = 0: rounding only; floor 1e-3 N m for models whose gravity
             * torques vanish (vertical axes). */
            ok(mdyn_rnea(&m, &g_data, q, zero, zero, NULL, g2));
            double eg = tu_rel_err(g1, g2, (size_t)n, 1e-3);
            track(&worst_g, eg);
            assert_true(eg <= TU_TOL_TIGHT);
        }
    }
    report("4 bias = Christoffel(FD of CRBA) qd qd + G", worst_b, TOL_FD);
    report("4 gravity vs rnea(q, 0, 0)", worst_g, TU_TOL_TIGHT);
}

/* ---- 5. Coriolis matrix ---------------------------------------------------- */

static void test_coriolis(void **state)
{
    (void)state;
    mdyn_model m;
    double worst_cqd = 0.0, worst_skew = 0.0;
    for (int idx = 0; idx < NMODELS; ++idx) {
        family_model(idx, &m);
        int n = m.n;
        for (int s = 0; s < NSTATES; ++s) {
            mdyn_real q[NMAX], qd[NMAX], C[NMAX * NMAX], b[NMAX], g[NMAX], qs[NMAX];
            double Md[NMAX * NMAX], Mdot[NMAX * NMAX] = {0};
            random_state(n, q, qd, NULL);
            ok(mdyn_coriolis_matrix(&m, &g_cdata, q, qd, C));
            ok(mdyn_bias(&m, &g_data, q, qd, b));
            ok(mdyn_gravity(&m, &g_data, q, g));
            mass_matrix_d(&m, q, Md);
            double qdmax = maxabs(qd, n);
            /* C qd = bias - G: rounding relative to the largest of the terms,
             * at least |M| |qd|^2 (all can vanish: one prismatic joint). */
            double e = 0.0, scale = dmax(dmax(maxabs(b, n), maxabs(g, n)),
                                         maxabs_d(Md, n * n) * qdmax * qdmax);
            for (int i = 0; i < n; ++i) {
                double cq = 0.0, acq = 0.0;
                for (int j = 0; j < n; ++j) {
                    cq += TD(C[i * n + j]) * TD(qd[j]);
                    acq += fabs(TD(C[i * n + j]) * TD(qd[j]));
                }
                scale = dmax(scale, acq);
                track(&e, fabs(cq - (TD(b[i]) - TD(g[i]))));
            }
            e /= scale;
            track(&worst_cqd, e);
            assert_true(e <= TU_TOL_TIGHT);
            /* dM/dt along qd by the 5-point stencil on M(q + h qd). */
            for (int k = 0; k < 4; ++k) {
                for (int i = 0; i < n; ++i)
                    qs[i] = TR(TD(q[i]) + fd_off[k] * FD_H * TD(qd[i]));
                mass_matrix_d(&m, qs, Md);
                for (int i = 0; i < n * n; ++i) Mdot[i] += fd_w[k] * Md[i] / FD_H;
            }
            /* N = dM/dt - 2C: N + N^T = 0, relative to the scale of dM/dt
             * and 2C. */
            double sk = 0.0, sc = dmax(maxabs_d(Mdot, n * n), 2.0 * maxabs(C, n * n));
            /* Floor |M| |qd| (per radian): the natural size of dM/dt, which
             * vanishes for n = 1 where only FD noise is left. */
            mass_matrix_d(&m, q, Md);
            sc = dmax(sc, maxabs_d(Md, n * n) * qdmax);
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    double nij = Mdot[i * n + j] - 2.0 * TD(C[i * n + j]);
                    double nji = Mdot[j * n + i] - 2.0 * TD(C[j * n + i]);
                    track(&sk, fabs(nij + nji));
                }
            sk /= sc;
            track(&worst_skew, sk);
            assert_true(sk <= TOL_FD);
        }
    }
    report("5 C qd = bias - G", worst_cqd, TU_TOL_TIGHT);
    report("5 dM/dt - 2C skew (FD)", worst_skew, TOL_FD);
}

/* ---- 6. G = dP/dq ---------------------------------------------------------- */

static void test_gravity_gradient(void **state)
{
    (void)state;
    mdyn_model m;
    double worst = 0.0;
    for (int idx = 0; idx < NMODELS; ++idx) {
        family_model(idx, &m);
        int n = m.n;
        for (int s = 0; s < NSTATES; ++s) {
            mdyn_real q[NMAX], qs[NMAX], zero[NMAX] = {MDYN_REAL_C(0.0)}, g[NMAX], P0;
            double grad[NMAX];
            random_state(n, q, NULL, NULL);
            ok(mdyn_gravity(&m, &g_data, q, g));
            ok(mdyn_energy(&m, &g_data, q, zero, NULL, &P0));
            for (int j = 0; j < n; ++j) {
                grad[j] = 0.0;
                for (int k = 0; k < 4; ++k) {
                    mdyn_real P;
                    memcpy(qs, q, sizeof(mdyn_real) * (size_t)n);
                    qs[j] = TR(TD(q[j]) + fd_off[k] * FD_H);
                    ok(mdyn_energy(&m, &g_data, qs, zero, NULL, &P));
                    grad[j] += fd_w[k] * TD(P) / FD_H;
                }
            }
            /* Scale max(|G|, |P| / 1 m, 1 N m): the FD rounding noise is
             * ~ eps |P| / h, and G can vanish (vertical axes). */
            double sc = dmax(dmax(maxabs(g, n), fabs(TD(P0))), 1.0), e = 0.0;
            for (int j = 0; j < n; ++j) track(&e, fabs(TD(g[j]) - grad[j]));
            e /= sc;
            track(&worst, e);
            assert_true(e <= TOL_FD);
        }
    }
    report("6 G = dP/dq (FD)", worst, TOL_FD);
}

/* ---- 7. K = 1/2 qd^T M qd -------------------------------------------------- */

/* Fixed point rounds K to absolute steps (1.5e-5 J), whatever its size: a
 * one-joint model at low speed has K ~ 5e-4 J, off by one step (measured
 * 1.5e-5 J, 3 % of K). Relative to at least 5e-2 J the worst measured is
 * 3e-4 (1e-4 of K for the large K of 8 joints), against TU_TOL_TIGHT. */
#if MDYN_SCALAR_IS_FIXED
#define KE_FLOOR 5e-2
#else
#define KE_FLOOR 0.0
#endif

static void test_kinetic_energy(void **state)
{
    (void)state;
    mdyn_model m;
    double worst = 0.0;
    for (int idx = 0; idx < NMODELS; ++idx) {
        family_model(idx, &m);
        int n = m.n;
        for (int s = 0; s < NSTATES; ++s) {
            mdyn_real q[NMAX], qd[NMAX], K, P;
            double Md[NMAX * NMAX], k2 = 0.0;
            random_state(n, q, qd, NULL);
            mass_matrix_d(&m, q, Md);
            ok(mdyn_energy(&m, &g_data, q, qd, &K, &P));
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j)
                    k2 += 0.5 * TD(qd[i]) * Md[i * n + j] * TD(qd[j]);
            /* M is PD so K > 0; relative to K (rounding only), at least
             * KE_FLOOR. */
            double e = fabs(TD(K) - k2) / dmax(k2, KE_FLOOR);
            track(&worst, e);
            assert_true(e <= TU_TOL_TIGHT);
            /* Either output may be NULL. */
            mdyn_real K2, P2;
            ok(mdyn_energy(&m, &g_data, q, qd, &K2, NULL));
            ok(mdyn_energy(&m, &g_data, q, qd, NULL, &P2));
            assert_true(TD(K2) == TD(K));
            assert_true(TD(P2) == TD(P));
        }
    }
    report("7 K = 1/2 qd^T M qd", worst, TU_TOL_TIGHT);
}

/* ---- 8. Power balance ------------------------------------------------------ */

static void test_power_balance(void **state)
{
    (void)state;
    mdyn_model m;
    double worst = 0.0;
    for (int idx = 0; idx < NMODELS; ++idx) {
        family_model(idx, &m); /* tu_random_model sets no friction */
        int n = m.n;
        for (int s = 0; s < NSTATES; ++s) {
            mdyn_real q[NMAX], qd[NMAX], qdd[NMAX], tau[NMAX], g[NMAX], qs[NMAX], qds[NMAX];
            /* tau from a random target acceleration keeps |qdd| <= ~5 even
             * for light links, so that the FD step suits every case. */
            random_state(n, q, qd, qdd);
            ok(mdyn_rnea(&m, &g_data, q, qd, qdd, NULL, tau));
            ok(mdyn_forward_dynamics(&m, &g_fdata, q, qd, tau, NULL, qdd));
            ok(mdyn_gravity(&m, &g_data, q, g));
            /* dE/dt along the first-order trajectory (q + h qd, qd + h qdd). */
            double dE = 0.0;
            for (int k = 0; k < 4; ++k) {
                for (int i = 0; i < n; ++i) {
                    qs[i] = TR(TD(q[i]) + fd_off[k] * FD_H * TD(qd[i]));
                    qds[i] = TR(TD(qd[i]) + fd_off[k] * FD_H * TD(qdd[i]));
                }
                dE += fd_w[k] * total_energy(&m, qs, qds) / FD_H;
            }
            /* Scale sum |qd_i| (|tau_i| + |G_i|) bounds both dK/dt =
             * qd.(tau - G) and dP/dt = qd.G; floor |E| / 1 s for rounding. */
            double pw = 0.0, sc = fabs(total_energy(&m, q, qd)) * 1e-2;
            for (int i = 0; i < n; ++i) {
                pw += TD(qd[i]) * TD(tau[i]);
                sc += fabs(TD(qd[i])) * (fabs(TD(tau[i])) + fabs(TD(g[i])));
            }
            double e = fabs(dE - pw) / sc;
            track(&worst, e);
            assert_true(e <= TOL_FD);
        }
    }
    report("8 d(K+P)/dt = qd.tau (FD)", worst, TOL_FD);
}

/* ---- 9. Energy conservation in simulation ---------------------------------- */

/* RK4 at 1 ms: local error ~ (omega dt)^5, so with the pendulum frequencies
 * of these arms (a few Hz) the drift over 10 s is ~1e-9 relative in double.
 * Float: rounding of q += dt qd alone (eps |q| per step, 1e4 steps) gives
 * up to ~1e-4 here (measured 1.4e-4), so the float build asserts only a
 * bounded drift of 2e-3. */
#if MDYN_SCALAR_IS_DOUBLE
#define TOL_RK4_ENERGY 1e-6
#elif MDYN_SCALAR_IS_FLOAT
#define TOL_RK4_ENERGY 2e-3
#else
/* Fixed point: an RK4 increment dt qd ~ 1e-3 rad is rounded to a step
 * (7.6e-6, ~1 % of it) 4 times per step, 1e4 steps; the worst drift,
 * 3.95e-3 of |K0| + |P0|, is on the lightest model (0.27 J: 1e-3 J). */
#define TOL_RK4_ENERGY 1e-2
#endif

static double simulate_drift(const mdyn_model *m, mdyn_integrator method, const mdyn_real *q0,
                             const mdyn_real *qd0, double *scale_out)
{
    mdyn_real q[NMAX], qd[NMAX], zero[NMAX] = {MDYN_REAL_C(0.0)}, K, P;
    int n = m->n;
    memcpy(q, q0, sizeof(mdyn_real) * (size_t)n);
    memcpy(qd, qd0, sizeof(mdyn_real) * (size_t)n);
    ok(mdyn_energy(m, &g_data, q, qd, &K, &P));
    double E0 = TD(K) + TD(P);
    double scale = fabs(TD(K)) + fabs(TD(P)), drift = 0.0;
    for (int step = 0; step < 10000; ++step) {
        ok(mdyn_step(m, &g_fdata, method, MDYN_REAL_C(1e-3), q, qd, zero, NULL));
        ok(mdyn_energy(m, &g_data, q, qd, &K, &P));
        track(&drift, fabs(TD(K) + TD(P) - E0));
    }
    *scale_out = scale;
    return drift / scale;
}

static void test_energy_conservation(void **state)
{
    (void)state;
    /* A few revolute-only models (a prismatic joint along gravity would
     * fall for ever), n = 2..6, serial and branched. */
    static const int sizes[4] = {2, 3, 5, 6};
    double worst_rk4 = 0.0, worst_eul = 0.0;
    for (int c = 0; c < 4; ++c) {
        mdyn_model m;
        mdyn_real q0[NMAX], qd0[NMAX];
        int n = sizes[c] <= NMAX ? sizes[c] : NMAX;
        tu_seed(0xE4E6000u + (uint64_t)c);
        tu_random_model(&m, n, c & 1, 0);
        tu_random_vector(q0, n, 1.5);
        tu_random_vector(qd0, n, 1.0); /* moderate velocities */
        double scale, d_rk4, d_eul;
        d_rk4 = simulate_drift(&m, MDYN_STEP_RK4, q0, qd0, &scale);
        d_eul = simulate_drift(&m, MDYN_STEP_SEMI_IMPLICIT_EULER, q0, qd0, &scale);
        printf("  [identities]   energy n=%d %s |K0|+|P0|=%.3g J: RK4 drift %.3e, "
               "semi-implicit Euler drift %.3e\n",
               n, (c & 1) ? "tree " : "chain", scale, d_rk4, d_eul);
        track(&worst_rk4, d_rk4);
        track(&worst_eul, d_eul);
        assert_true(d_rk4 <= TOL_RK4_ENERGY);
        /* Semi-implicit Euler: only finite and bounded (first order but
         * symplectic: the energy error oscillates, O(dt)). */
        assert_true(d_eul <= 0.5);
    }
    report("9 RK4 10 s energy drift (rel |K0|+|P0|)", worst_rk4, TOL_RK4_ENERGY);
    printf("  [identities]   semi-implicit Euler worst drift %.3e (reported only)\n", worst_eul);
}

/* ---- 10. J^T W equals RNEA's external-wrench term -------------------------- */

static void test_jacobian_transpose_wrench(void **state)
{
    (void)state;
    mdyn_model m;
    double worst = 0.0;
    for (int idx = 0; idx < NMODELS; ++idx) {
        family_model(idx, &m);
        int n = m.n;
        for (int s = 0; s < NSTATES; ++s) {
            mdyn_real q[NMAX], qd[NMAX], qdd[NMAX], t0[NMAX], t1[NMAX], J[6 * NMAX];
            mdyn_real R[9], o[3], pl[3], fext[6 * NMAX];
            double F[3], N[3], pw[3], r[3], mo[3];
            random_state(n, q, qd, qdd);
            int link = tu_randint(n);
            tu_random_vector(pl, 3, 0.5);
            for (int k = 0; k < 3; ++k) {
                F[k] = tu_uniform(-20.0, 20.0);
                N[k] = tu_uniform(-5.0, 5.0);
            }
            ok(mdyn_fk(&m, &g_data, q, link, R, o));
            ok(mdyn_jacobian(&m, &g_data, q, link, pl, J));
            /* The point in the world, then the wrench about the link origin
             * in the link frame: f = R^T F, n = R^T (N + (p - o) x F). */
            for (int k = 0; k < 3; ++k)
                pw[k] = TD(o[k]) + TD(R[3 * k]) * TD(pl[0]) +
                        TD(R[3 * k + 1]) * TD(pl[1]) + TD(R[3 * k + 2]) * TD(pl[2]);
            for (int k = 0; k < 3; ++k) r[k] = pw[k] - TD(o[k]);
            mo[0] = N[0] + r[1] * F[2] - r[2] * F[1];
            mo[1] = N[1] + r[2] * F[0] - r[0] * F[2];
            mo[2] = N[2] + r[0] * F[1] - r[1] * F[0];
            for (int k = 0; k < 6 * n; ++k) fext[k] = MDYN_REAL_C(0.0);
            for (int k = 0; k < 3; ++k) {
                fext[6 * link + k] = TR(TD(R[k]) * F[0] + TD(R[3 + k]) * F[1] +
                                                 TD(R[6 + k]) * F[2]);
                fext[6 * link + 3 + k] = TR(TD(R[k]) * mo[0] +
                                                     TD(R[3 + k]) * mo[1] +
                                                     TD(R[6 + k]) * mo[2]);
            }
            ok(mdyn_rnea(&m, &g_data, q, qd, qdd, NULL, t0));
            ok(mdyn_rnea(&m, &g_data, q, qd, qdd, fext, t1));
            /* Rounding only, relative to the largest torque involved. */
            double e = 0.0, sc = dmax(maxabs(t0, n), maxabs(t1, n));
            for (int j = 0; j < n; ++j) {
                double jt = TD(J[0 * n + j]) * F[0] + TD(J[1 * n + j]) * F[1] +
                            TD(J[2 * n + j]) * F[2] + TD(J[3 * n + j]) * N[0] +
                            TD(J[4 * n + j]) * N[1] + TD(J[5 * n + j]) * N[2];
                sc = dmax(sc, fabs(jt));
                track(&e, fabs(jt - (TD(t0[j]) - TD(t1[j]))));
            }
            e /= sc;
            track(&worst, e);
            assert_true(e <= TU_TOL_TIGHT);
        }
    }
    report("10 J^T W = rnea(0) - rnea(fext)", worst, TU_TOL_TIGHT);
}

/* ---- 11. Jacobian vs finite differences of fk ------------------------------ */

static void test_jacobian_fd(void **state)
{
    (void)state;
    mdyn_model m;
    double worst_lin = 0.0, worst_ang = 0.0;
    for (int idx = 0; idx < NMODELS; ++idx) {
        family_model(idx, &m);
        int n = m.n;
        for (int s = 0; s < NSTATES; ++s) {
            mdyn_real q[NMAX], qs[NMAX], J[6 * NMAX], pl[3], R0[9], o0[3];
            random_state(n, q, NULL, NULL);
            int link = tu_randint(n);
            tu_random_vector(pl, 3, 0.5);
            ok(mdyn_jacobian(&m, &g_data, q, link, pl, J));
            ok(mdyn_fk(&m, &g_data, q, link, R0, o0));
            /* Scale: max |J| (>= 1 for any revolute column on the path), at
             * least 1. */
            double sc = dmax(maxabs(J, 6 * n), 1.0), el = 0.0, ea = 0.0;
            for (int j = 0; j < n; ++j) {
                double dp[3] = {0, 0, 0}, dR[9] = {0};
                for (int k = 0; k < 4; ++k) {
                    mdyn_real R[9], o[3];
                    memcpy(qs, q, sizeof(mdyn_real) * (size_t)n);
                    qs[j] = TR(TD(q[j]) + fd_off[k] * FD_H);
                    ok(mdyn_fk(&m, &g_data, qs, link, R, o));
                    for (int a = 0; a < 3; ++a) {
                        double p = TD(o[a]) + TD(R[3 * a]) * TD(pl[0]) +
                                   TD(R[3 * a + 1]) * TD(pl[1]) +
                                   TD(R[3 * a + 2]) * TD(pl[2]);
                        dp[a] += fd_w[k] * p / FD_H;
                    }
                    for (int a = 0; a < 9; ++a) dR[a] += fd_w[k] * TD(R[a]) / FD_H;
                }
                /* W = dR R^T is skew; omega = vee of its skew part. */
                double W[9];
                for (int a = 0; a < 3; ++a)
                    for (int b = 0; b < 3; ++b) {
                        double acc = 0.0;
                        for (int c = 0; c < 3; ++c) acc += dR[3 * a + c] * TD(R0[3 * b + c]);
                        W[3 * a + b] = acc;
                    }
                double w[3] = {0.5 * (W[7] - W[5]), 0.5 * (W[2] - W[6]), 0.5 * (W[3] - W[1])};
                for (int a = 0; a < 3; ++a) {
                    track(&el, fabs(TD(J[a * n + j]) - dp[a]));
                    track(&ea, fabs(TD(J[(3 + a) * n + j]) - w[a]));
                }
            }
            el /= sc;
            ea /= sc;
            track(&worst_lin, el);
            track(&worst_ang, ea);
            assert_true(el <= TOL_FD);
            assert_true(ea <= TOL_FD);
        }
    }
    report("11 Jacobian linear rows vs FD of fk", worst_lin, TOL_FD);
    report("11 Jacobian angular rows vs vee(dR R^T)", worst_ang, TOL_FD);
}

/* ---- 12. Friction ---------------------------------------------------------- */

static double friction_ref(double viscous, double coulomb, double vc, double qd)
{
    double x = qd / vc, s;
    if (x >= 1.0) s = 1.0;
    else if (x <= -1.0) s = -1.0;
    else s = 0.5 * x * (3.0 - x * x);
    return viscous * qd + coulomb * s;
}

/* Scale floor of the friction comparison (N m). Fixed point rounds F to
 * an absolute step (1.5e-5 N m): with coulomb = 0 and |qd| of a few steps,
 * viscous qd ~ 2e-6 N m rounds to 0 or to 1 step (relative error 1). The
 * worst absolute error there is 7.4e-6 N m (half a step); relative to at
 * least 2e-2 N m the worst measured is 3.7e-4. */
#if MDYN_SCALAR_IS_FIXED
#define FRICTION_FLOOR 2e-2
#else
#define FRICTION_FLOOR 1e-30
#endif

static void test_friction(void **state)
{
    (void)state;
    static const double xs[] = {0.3, 0.5, 0.999, 1.0, 1.001, 2.0, 37.0, 1e-4};
    const int nx = (int)(sizeof(xs) / sizeof(xs[0]));
    double worst = 0.0, worst_odd = 0.0, worst_jump = 0.0;
    for (int idx = 0; idx < 16; ++idx) {
        mdyn_model m;
        double vis[NMAX], cou[NMAX], vc[NMAX];
        family_model(idx, &m);
        int n = m.n;
        for (int i = 0; i < n; ++i) {
            vis[i] = (tu_randint(4) == 0) ? 0.0 : tu_uniform(0.0, 2.0);
            cou[i] = (tu_randint(4) == 0) ? 0.0 : tu_uniform(0.0, 3.0);
            vc[i] = (tu_randint(3) == 0) ? TD(MDYN_DEFAULT_COULOMB_VELOCITY)
                                          : tu_uniform(0.01, 0.5);
            ok(mdyn_model_set_friction(&m, i, TR(vis[i]), TR(cou[i]),
                                       TR(vc[i])));
            /* Compare with the parameters as rounded to mdyn_real. */
            vis[i] = TD(TR(vis[i]));
            cou[i] = TD(TR(cou[i]));
            vc[i] = TD(TR(vc[i]));
        }
        /* Zero at rest. */
        mdyn_real zero[NMAX] = {MDYN_REAL_C(0.0)}, F[NMAX], Fm[NMAX], qd[NMAX], qdm[NMAX];
        ok(mdyn_friction(&m, zero, F));
        for (int i = 0; i < n; ++i) assert_true(TD(F[i]) == 0.0);
        for (int t = 0; t < nx + 4; ++t) {
            /* Documented formula at chosen x = qd / vc and random qd; each
             * joint gets a different x so that joints do not mix up. */
            for (int i = 0; i < n; ++i) {
                double x = (t < nx) ? xs[(t + i) % nx] : tu_uniform(-3.0, 3.0);
                qd[i] = TR(x * vc[i]);
                qdm[i] = TR(-TD(qd[i]));
            }
            ok(mdyn_friction(&m, qd, F));
            ok(mdyn_friction(&m, qdm, Fm));
            for (int i = 0; i < n; ++i) {
                double ref = friction_ref(vis[i], cou[i], vc[i], TD(qd[i]));
                /* Rounding relative to viscous |qd| + coulomb (the size of
                 * the terms); x = qd * (1/vc) carries one more rounding. */
                double sc = dmax(vis[i] * fabs(TD(qd[i])) + cou[i], FRICTION_FLOOR);
                double e = fabs(TD(F[i]) - ref) / sc;
                double odd = fabs(TD(F[i]) + TD(Fm[i])) / sc;
                track(&worst, e);
                track(&worst_odd, odd);
                assert_true(e <= TU_TOL_TIGHT);
                assert_true(odd <= TU_TOL_TIGHT); /* odd in qd */
            }
        }
        /* Continuity at |x| = 1: s(1 - d) = 1 - 1.5 d^2 + d^3 / 2, so the
         * jump across [vc (1 - d), vc (1 + d)] is at most
         * 2 d vc viscous + 1.5 d^2 coulomb (+ rounding). */
        const double d = 1e-3;
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            for (int i = 0; i < n; ++i) {
                qd[i] = TR(sgn * vc[i] * (1.0 - d));
                qdm[i] = TR(sgn * vc[i] * (1.0 + d));
            }
            ok(mdyn_friction(&m, qd, F));
            ok(mdyn_friction(&m, qdm, Fm));
            for (int i = 0; i < n; ++i) {
                double bound = 2.0 * d * vc[i] * vis[i] + 1.5 * d * d * cou[i];
                double jump = fabs(TD(Fm[i]) - TD(F[i]));
                double sc = vis[i] * vc[i] + cou[i];
                double slack = 10.0 * (double)TU_TOL_TIGHT * dmax(sc, 1e-30);
                track(&worst_jump, (sc > 0.0) ? jump / sc : 0.0);
                assert_true(jump <= 1.01 * bound + slack);
            }
        }
    }
    report("12 friction vs documented formula", worst, TU_TOL_TIGHT);
    report("12 friction oddness |F(qd)+F(-qd)|", worst_odd, TU_TOL_TIGHT);
    printf("  [identities]   friction jump across |x| = 1 +- 1e-3: %.3e of (b vc + fc)\n",
           worst_jump);
}

/* ---- 13. Branched tree ----------------------------------------------------- */

#if MDYN_MAX_DOF >= 6
/* Torso 0; branch A = {1, 3, 5}, branch B = {2, 4}, interleaved indices. */
static const int tree_parent[6] = {-1, 0, 0, 1, 2, 3};
static const int tree_branch[6] = {0, 1, 2, 1, 2, 1}; /* 0 torso, 1 = A, 2 = B */

static void tree_model(mdyn_model *m, int variant)
{
    mdyn_model_init(m);
    tu_seed(0x7EEE000u + (uint64_t)variant);
    for (int i = 0; i < 6; ++i) {
        mdyn_real R[9], p[3], axis[3], mass, com[3], inertia[6];
        double a[3], nn = 0.0;
        tu_random_rotation(R);
        tu_random_vector(p, 3, 0.5);
        do {
            nn = 0.0;
            for (int k = 0; k < 3; ++k) {
                a[k] = tu_uniform(-1.0, 1.0);
                nn += a[k] * a[k];
            }
        } while (nn < 0.1);
        for (int k = 0; k < 3; ++k) axis[k] = TR(a[k] / sqrt(nn));
        mdyn_joint_type type = (i > 0 && tu_randint(3) == 0) ? MDYN_JOINT_PRISMATIC
                                                             : MDYN_JOINT_REVOLUTE;
        assert_int_equal(mdyn_model_add_joint(m, tree_parent[i], type, R, p, axis), i);
        tu_random_inertia(&mass, com, inertia);
        ok(mdyn_model_set_link_inertia(m, i, mass, com, inertia));
        ok(mdyn_model_set_armature(m, i, TR(tu_uniform(0.0, 0.1))));
    }
    ok(mdyn_model_check(m));
}

static void test_branched_tree(void **state)
{
    (void)state;
    double worst_c = 0.0;
    for (int variant = 0; variant < 8; ++variant) {
        mdyn_model m;
        tree_model(&m, variant);
        const int n = 6;
        for (int s = 0; s < NSTATES; ++s) {
            mdyn_real q[NMAX], qd[NMAX], q2[NMAX], qd2[NMAX];
            mdyn_real M[NMAX * NMAX], M2[NMAX * NMAX], C[NMAX * NMAX];
            mdyn_real g1[NMAX], g2[NMAX], b1[NMAX], b2[NMAX];
            random_state(n, q, qd, NULL);
            ok(mdyn_mass_matrix(&m, &g_mdata, q, M));
            ok(mdyn_gravity(&m, &g_data, q, g1));
            ok(mdyn_bias(&m, &g_data, q, qd, b1));
            ok(mdyn_coriolis_matrix(&m, &g_cdata, q, qd, C));
            double cs = maxabs(C, n * n);
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j)
                    if (tree_branch[i] && tree_branch[j] && tree_branch[i] != tree_branch[j]) {
                        /* Different branches: no common descendant body. */
                        assert_true(TD(M[i * n + j]) == 0.0);
                        double ec = fabs(TD(C[i * n + j])) / cs;
                        track(&worst_c, ec);
                        assert_true(ec <= TU_TOL_TIGHT);
                    }
            /* Torso-branch entries are generically non-zero (sanity of the
             * model, so the zeros above mean something). */
            assert_true(TD(M[0 * n + 1]) != 0.0 || TD(M[0 * n + 3]) != 0.0);
            /* Move branch B only: branch A's gravity, bias and mass-matrix
             * block depend only on the torso and A, bit for bit (every term
             * is a sum over A's own subtree). Then the same with A and B
             * swapped. */
            for (int moved = 1; moved <= 2; ++moved) {
                memcpy(q2, q, sizeof(mdyn_real) * (size_t)n);
                memcpy(qd2, qd, sizeof(mdyn_real) * (size_t)n);
                for (int i = 0; i < n; ++i)
                    if (tree_branch[i] == moved) {
                        q2[i] = TR(TD(q[i]) + tu_uniform(0.3, 1.0));
                        qd2[i] = TR(TD(qd[i]) + tu_uniform(0.3, 1.0));
                    }
                ok(mdyn_gravity(&m, &g_data, q2, g2));
                ok(mdyn_bias(&m, &g_data, q2, qd2, b2));
                ok(mdyn_mass_matrix(&m, &g_mdata, q2, M2));
                int other = 3 - moved;
                int changed = 0;
                for (int i = 0; i < n; ++i) {
                    if (tree_branch[i] == other) {
                        assert_true(TD(g2[i]) == TD(g1[i]));
                        assert_true(TD(b2[i]) == TD(b1[i]));
                        for (int j = 0; j < n; ++j)
                            if (tree_branch[j] == other)
                                assert_true(TD(M2[i * n + j]) == TD(M[i * n + j]));
                    }
                    if (tree_branch[i] == moved &&
                        (TD(g2[i]) != TD(g1[i]) || TD(b2[i]) != TD(b1[i])))
                        changed = 1;
                }
                assert_true(changed); /* the moved branch itself did change */
            }
        }
    }
    report("13 tree: cross-branch M == 0, G/bias/M_AA exact", 0.0, 0.0);
    report("13 tree: cross-branch C (rel max|C|)", worst_c, TU_TOL_TIGHT);
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mass_matrix_spd),
        cmocka_unit_test(test_crba_vs_rnea),
        cmocka_unit_test(test_aba_inverts_rnea),
        cmocka_unit_test(test_bias_gravity),
        cmocka_unit_test(test_coriolis),
        cmocka_unit_test(test_gravity_gradient),
        cmocka_unit_test(test_kinetic_energy),
        cmocka_unit_test(test_power_balance),
        cmocka_unit_test(test_energy_conservation),
        cmocka_unit_test(test_jacobian_transpose_wrench),
        cmocka_unit_test(test_jacobian_fd),
        cmocka_unit_test(test_friction),
#if MDYN_MAX_DOF >= 6
        cmocka_unit_test(test_branched_tree),
#endif
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
