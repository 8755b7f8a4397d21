/*
 * test_calibrate.c - the gravity calibration sequence (mdyn_calibrate.h)
 * and the torque-scale fit (mdyn_ident.h), in memory, against the
 * simulated MIT-mode arm over an in-memory joint bus, in simulated time.
 *
 * The true arm (the simulator's plant) is the bundled Panda with every
 * link's mass x1.25, every centre of mass shifted by 2 cm, and joint 3's
 * motor giving 1.3 times the torque it reports; the calibration sees only
 * the nominal Panda. References: the true base parameters are those of
 * the plant's pi mapped by the same base map (mdyn_ident_base_params: exact
 * linear algebra on the known plant, independent of the measurements), the
 * true scale is what the simulator applies.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "test_util.h"
#include "test_transport.h"
#include "mdyn/mdyn_models.h"
#include "mdyn/mdyn_calibrate.h"
#include "mdyn/mdyn_gravcomp.h"
#include "mdyn/mdyn_simarm.h"

#if MDYN_SCALAR_IS_FLOATING

#define SCALED_JOINT 3
#define TRUE_SCALE 1.3
#define N_POSES_MAX 32

static test_transport tt;
static int arm_seen;
static mdyn_model nominal, plant, corrected;
static mdyn_simarm sim;
static mdyn_can_joint_config joints[MDYN_MAX_DOF];
static mdyn_jointbus bus;
static mdyn_gravcomp gc;
static mdyn_ident ident;
static mdyn_data data;
static mdyn_calib cal;
static mdyn_calib_result res;
static mdyn_real poses[N_POSES_MAX * MDYN_MAX_DOF];

static void arm_side(void)
{
    const mdyn_can_frame *f;
    mdyn_can_frame reply;
    while ((f = test_transport_next_sent(&tt, &arm_seen)) != NULL) {
        (void)mdyn_simarm_advance(&sim, tt.now);
        if (mdyn_simarm_handle_frame(&sim, f, tt.now, &reply) == 1) test_transport_push(&tt, &reply);
    }
    assert_int_equal(mdyn_simarm_advance(&sim, tt.now), MDYN_OK);
}

/* The true arm: masses x1.25 (inertias too), centres of mass moved 2 cm
 * (along x, y, z of the link frame in turn, alternating sign). */
static void make_plant(void)
{
    int k;
    assert_int_equal(mdyn_model_panda(&plant), MDYN_OK);
    for (k = 0; k < plant.n; ++k) {
        const mdyn_inertia *l = &plant.joint[k].link;
        mdyn_real com[3], I[6];
        int c;
        for (c = 0; c < 3; ++c) com[c] = l->com[c];
        for (c = 0; c < 6; ++c) I[c] = TR(1.25 * TD(l->inertia[c]));
        com[k % 3] = TR(TD(com[k % 3]) + (((k / 3) % 2 == 0) ? 0.02 : -0.02));
        assert_int_equal(mdyn_model_set_link_inertia(&plant, k, TR(1.25 * TD(l->mass)), com, I), MDYN_OK);
    }
}

/* Sim arm at q0 with the given friction, a bus of MIT joints (torque
 * scales scale[], NULL = 1) and the drives enabled. */
static void setup_bus(const mdyn_real *q0, double coulomb, double viscous, const mdyn_real *scale)
{
    mdyn_simarm_config scfg;
    mdyn_mit_range range = *mdyn_mit_find_range(NULL, 0, "ak80-9");
    int j;
    test_transport_init(&tt);
    arm_seen = 0;
    tt.now = 1000000u;
    range.t_min = TR(-60.0);
    range.t_max = TR(60.0);
    for (j = 0; j < plant.n; ++j) {
        assert_int_equal(mdyn_can_joint_config_default(&joints[j], MDYN_CAN_PROTO_MIT, (uint32_t)(j + 1)), MDYN_OK);
        joints[j].mit_range = range;
        joints[j].torque_limit = TR(60.0);
        joints[j].stale_after_us = 20000u;
        if (scale != NULL) joints[j].torque_scale = scale[j];
    }
    mdyn_simarm_config_default(&scfg, &range);
    scfg.coulomb = TR(coulomb);
    scfg.viscous = TR(viscous);
    assert_int_equal(mdyn_simarm_init(&sim, &plant, &scfg, q0), MDYN_OK);
    assert_int_equal(mdyn_simarm_set_torque_scale(&sim, SCALED_JOINT, TR(TRUE_SCALE)), MDYN_OK);
    assert_int_equal(mdyn_jointbus_init(&bus, joints, plant.n, &tt.iface), MDYN_OK);
    assert_int_equal(mdyn_jointbus_enable(&bus, -1, tt.now), MDYN_OK);
    for (j = 0; j < 50 && mdyn_jointbus_service(&bus, tt.now) > 0; ++j) {
        tt.now += 1000u;
        arm_side();
        (void)mdyn_jointbus_poll(&bus, 0, 256);
    }
    for (j = 0; j < plant.n; ++j) assert_int_equal((int)bus.joint[j].mode, (int)MDYN_JOINT_ENABLED);
}

/* 1: the calibrations of calibrate_and_check close the PD in the drives
 * (cfg.drive_pd) */
static int use_drive_pd;

static void test_config(mdyn_calib_config *cfg)
{
    static const double kp[7] = {300, 300, 300, 300, 80, 80, 40};
    static const double kd[7] = {12, 12, 8, 8, 1.5, 1.5, 0.5};
    int j;
    assert_int_equal(mdyn_calib_config_default(cfg, &nominal), MDYN_OK);
    for (j = 0; j < nominal.n; ++j) {
        cfg->kp[j] = TR(kp[j]);
        cfg->kd[j] = TR(kd[j]);
        cfg->torque_limit[j] = TR(55.0);
    }
    cfg->max_velocity = TR(0.8);
    cfg->max_accel = TR(2.0);
    cfg->drive_pd = (uint8_t)use_drive_pd;
}

/* Runs the sequence at 1 kHz until it is measured (or stops); returns
 * the last step's code. fault_at_s > 0: joint 2 goes silent then. */
static int run_sequence(double max_s, double fault_at_s, double *elapsed_s)
{
    const long cycles = (long)(max_s * 1000.0);
    long c;
    int rc = MDYN_CALIB_RUNNING;
    for (c = 0; c < cycles; ++c) {
        tt.now += 1000u;
        if (fault_at_s > 0.0 && c == (long)(fault_at_s * 1000.0)) assert_int_equal(mdyn_simarm_set_silent(&sim, 2, 1), MDYN_OK);
        arm_side();
        (void)mdyn_jointbus_poll(&bus, 0, 256);
        rc = mdyn_calib_step_bus(&cal, &bus, tt.now);
        if (getenv("CALIB_DEBUG") && c % 200 == 0) {
            int j;
            fprintf(stderr, "t %.1f ph %d pose %d leg %d qd:", (double)c / 1000.0, cal.phase, cal.pose, cal.leg);
            for (j = 0; j < 7; ++j) fprintf(stderr, " %+.4f", TD(bus.joint[j].velocity));
            fprintf(stderr, " | e:");
            for (j = 0; j < 7; ++j) fprintf(stderr, " %+.4f", TD(cal.to[j]) - TD(sim.q[j]));
            fprintf(stderr, "\n");
        }
        if (rc != MDYN_CALIB_RUNNING) break;
    }
    *elapsed_s = (double)c / 1000.0;
    return rc;
}

/* Holds q0 with gravcomp for `seconds` over the current bus; the largest
 * |q - q0|. */
static double hold(mdyn_model *ctl, const mdyn_real *q0, double seconds)
{
    mdyn_gravcomp_config gcfg;
    double worst = 0.0;
    long c;
    int j;
    mdyn_gravcomp_config_default(&gcfg);
    gcfg.auto_resume = 1;
    gcfg.resume_after_us = 5000u;
    assert_int_equal(mdyn_gravcomp_init(&gc, ctl, &bus, &gcfg), MDYN_OK);
    /* as the gravcomp program: wait for every joint's state before the
     * first torque command (the arm is still held: no command yet) */
    for (c = 0; c < 50 && mdyn_gravcomp_clear_fault(&gc, tt.now) != MDYN_OK; ++c) {
        tt.now += 1000u;
        (void)mdyn_jointbus_service(&bus, tt.now);
        arm_side();
        (void)mdyn_jointbus_poll(&bus, 0, 256);
    }
    assert_int_equal((int)gc.fault, 0);
    for (c = 0; c < (long)(seconds * 1000.0); ++c) {
        tt.now += 1000u;
        arm_side();
        (void)mdyn_jointbus_poll(&bus, 0, 256);
        (void)mdyn_gravcomp_step(&gc, tt.now);
        for (j = 0; j < plant.n; ++j) {
            const double d = fabs(TD(sim.q[j]) - TD(q0[j]));
            if (d > worst) worst = d;
        }
    }
    if (getenv("CALIB_DEBUG"))
        print_message("hold: %u safe cycles, %u faults\n", (unsigned)gc.stats.safe_cycles, (unsigned)gc.stats.faults);
    return worst;
}

static const mdyn_real hold_q0[7] = {MDYN_REAL_C(0.3), MDYN_REAL_C(-0.4), MDYN_REAL_C(0.2), MDYN_REAL_C(-2.0),
                                     MDYN_REAL_C(0.3), MDYN_REAL_C(1.6), MDYN_REAL_C(0.5)};

/* Calibrates with the given friction; checks the result. */
static void calibrate_and_check(double coulomb, double viscous, int N_POSES)
{
    mdyn_calib_config cfg;
    mdyn_real cond, pi[MDYN_IDENT_MAX_PARAMS], beta_true[MDYN_IDENT_MAX_PARAMS];
    mdyn_real scale[MDYN_MAX_DOF];
    double elapsed, err_max = 0.0, beta_inf = 0.0, rel_big_max = 0.0;
    int rc, j;
    assert_int_equal(mdyn_model_panda(&nominal), MDYN_OK);
    make_plant();
    test_config(&cfg);
    assert_int_equal(mdyn_calib_generate_poses(&nominal, &ident, &data, &cfg, N_POSES, 12, 12345u, poses, &cond),
                     MDYN_OK);
    print_message("generated %d poses, design condition number %.1f\n", N_POSES, TD(cond));
    setup_bus(hold_q0, coulomb, viscous, NULL);
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, N_POSES), MDYN_OK);
    /* Panda joint 0 turns about the vertical: no gravity torque, no scale. */
    assert_int_equal(cal.reference, 1);
    assert_int_equal((int)cal.scale_unseen[0], 1);
    for (j = 1; j < 7; ++j) assert_int_equal((int)cal.scale_unseen[j], 0);
    rc = run_sequence(600.0, 0.0, &elapsed);
    print_message("sequence: %d after %.1f s simulated, %d samples, %u clamped commands\n", rc, elapsed,
                  cal.n_samples, (unsigned)cal.clamped);
    assert_int_equal(rc, MDYN_CALIB_MEASURED);
    assert_int_equal(cal.n_samples, 2 * N_POSES);
    /* what the motors were sent: the PD in the frame (kp, kd, p the
     * reference), or torque alone */
    arm_side();
    for (j = 0; j < 7; ++j) {
        if (use_drive_pd) {
            assert_true(fabs(TD(sim.cmd[j].kp) - TD(cfg.kp[j])) <= 500.0 / 4095.0);
            assert_true(fabs(TD(sim.cmd[j].p) - TD(cal.hold[j].q)) <= 25.0 / 65535.0);
        } else {
            assert_true(mdyn_eq(sim.cmd[j].kp, MDYN_REAL_C(0.0)));
        }
    }
    assert_int_equal(mdyn_calib_solve(&cal, &res, &corrected), MDYN_OK);
    /* references */
    assert_int_equal(mdyn_gravity_params(&plant, pi), MDYN_OK);
    assert_int_equal(mdyn_ident_base_params(&ident, pi, beta_true), MDYN_OK);
    for (j = 0; j < res.nb; ++j) {
        const double b = fabs(TD(beta_true[j]));
        if (b > beta_inf) beta_inf = b;
    }
    for (j = 0; j < res.nb; ++j) {
        const double e = fabs(TD(res.beta[j]) - TD(beta_true[j]));
        const double rel = e / fabs(TD(beta_true[j]));
        if (e > err_max) err_max = e;
        if (fabs(TD(beta_true[j])) > 0.1 * beta_inf && rel > rel_big_max) rel_big_max = rel;
        print_message("  beta[%2d] nominal %9.5f true %9.5f fitted %9.5f  (err %.2e, %.2f %% of |true|)\n", j,
                      TD(res.beta_nominal[j]), TD(beta_true[j]), TD(res.beta[j]), e, 100.0 * rel);
    }
    for (j = 0; j < 7; ++j)
        print_message("  scale[%d] %.5f %s\n", j, TD(res.scale[j]),
                      res.scale_identified[j] ? "fitted" : (res.scale_unseen[j] ? "unseen (kept 1)" : (res.scale_weak[j] ? "weak (kept 1)" : "reference")));
    print_message("cond %.1f, rss %.3e N^2 m^2, largest residual %.4f N m; max |beta err| %.2e = %.2f %% of "
                  "max |beta_true| %.4f; worst relative error of the components above 10 %% of it: %.2f %%\n",
                  TD(res.cond), TD(res.rss), TD(res.residual_max), err_max, 100.0 * err_max / beta_inf, beta_inf,
                  100.0 * rel_big_max);
    if (getenv("CALIB_DEBUG")) {
        int k;
        for (k = 0; k < res.n_poses; ++k) {
            print_message("pose %2d q0 %+.3f res:", k, TD(cal.sample[k].q[0]));
            for (j = 0; j < 7; ++j) print_message(" %+.3f", TD(res.residual[k][j]));
            print_message("\n");
        }
    }
    /* 2 % of the largest true base parameter, for every component */
    assert_true(err_max <= 0.02 * beta_inf);
    assert_true(fabs(TD(res.scale[SCALED_JOINT]) / TRUE_SCALE - 1.0) < 0.02);
    for (j = 1; j < 7; ++j)
        if (j != SCALED_JOINT) assert_true(fabs(TD(res.scale[j]) - 1.0) < 0.02);
    assert_true(res.scale_identified[0] == 0 && res.scale_unseen[0] == 1);
    assert_true(fabs(TD(res.scale[0]) - 1.0) == 0.0); /* kept at its fixed value, flagged */
    /* The corrected model and scales hold the arm; the nominal one does not. */
    for (j = 0; j < 7; ++j) scale[j] = res.scale[j];
    setup_bus(hold_q0, coulomb, viscous, scale);
    {
        const double drift = hold(&corrected, hold_q0, 3.0);
        print_message("gravcomp, corrected model and scales, 3 s: drift %.5f rad\n", drift);
        assert_true(drift <= 0.01);
    }
    setup_bus(hold_q0, coulomb, viscous, NULL);
    {
        const double drift = hold(&nominal, hold_q0, 3.0);
        print_message("gravcomp, nominal model, 3 s: drift %.4f rad\n", drift);
        assert_true(drift > 0.2);
    }
}

static void test_calibration_recovers_the_arm(void **state)
{
    (void)state;
    /* the simulator's default friction (geared joints): 0.2 N m Coulomb,
     * 0.05 N m s/rad; without Coulomb friction nothing holds a
     * gravity-compensated arm against the 12-bit MIT torque field's
     * rounding, with the true model too (test_simarm.c) */
    calibrate_and_check(0.2, 0.05, 16);
}

/* The same calibration with the PD closed in the drives (cfg.drive_pd):
 * the same 2 % on the base parameters and the scale, and the arm held. */
static void test_calibration_with_drive_pd(void **state)
{
    (void)state;
    use_drive_pd = 1;
    calibrate_and_check(0.2, 0.05, 16);
    use_drive_pd = 0;
}

static void test_calibration_with_friction(void **state)
{
    (void)state;
    /* Gaz et al. 2019's friction near rest: 0.5 N m Coulomb, 0.6 N m s/rad */
    calibrate_and_check(0.5, 0.6, 16);
}


/* A joint falls silent mid-sequence: the step sees it stale within the
 * 20 ms deadline (+1 cycle), sends the safe command and stops for good. */
static void test_fault_stops_the_sequence(void **state)
{
    mdyn_calib_config cfg;
    mdyn_real cond;
    double elapsed;
    uint32_t commands_before;
    int rc, j, k;
    (void)state;
    assert_int_equal(mdyn_model_panda(&nominal), MDYN_OK);
    make_plant();
    test_config(&cfg);
    assert_int_equal(mdyn_calib_generate_poses(&nominal, &ident, &data, &cfg, 8, 4, 777u, poses, &cond), MDYN_OK);
    setup_bus(hold_q0, 0.2, 0.05, NULL);
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_OK);
    rc = run_sequence(60.0, 2.0, &elapsed);
    print_message("joint 2 silent at 2.000 s: the sequence stopped at %.3f s with %d, fault 0x%x joints 0x%x\n",
                  elapsed, rc, (unsigned)cal.fault, (unsigned)cal.fault_joints);
    assert_int_equal(rc, MDYN_CALIB_ERR_FAULT);
    assert_int_equal((int)cal.fault, (int)MDYN_CALIB_FAULT_STALE);
    assert_int_equal((int)cal.fault_joints, 1 << 2);
    assert_true(elapsed > 2.0 && elapsed <= 2.0 + 0.020 + 0.002);
    /* the safe command went out in that cycle: zero torque on every other
     * joint (the silent one ignores commands) */
    arm_side();
    for (j = 0; j < 7; ++j) {
        if (j == 2) continue;
        /* zero within one step of the 12-bit torque field (120 N m / 4095) */
        assert_true(fabs(TD(sim.cmd[j].t)) < 0.03 && mdyn_eq(sim.cmd[j].kp, MDYN_REAL_C(0.0)));
    }
    /* latched: the next cycles send the safe command again, never a torque */
    assert_int_equal(mdyn_simarm_set_silent(&sim, 2, 0), MDYN_OK);
    commands_before = sim.stats.commands;
    for (k = 0; k < 100; ++k) {
        tt.now += 1000u;
        arm_side();
        (void)mdyn_jointbus_poll(&bus, 0, 256);
        assert_int_equal(mdyn_calib_step_bus(&cal, &bus, tt.now), MDYN_CALIB_ERR_FAULT);
    }
    arm_side();
    assert_true(sim.stats.commands > commands_before);
    for (j = 0; j < 7; ++j) assert_true(fabs(TD(sim.cmd[j].t)) < 0.03);
    /* stopped for good: nothing to hold */
    assert_int_equal(mdyn_calib_hold(&cal), MDYN_CALIB_ERR_FAULT);
    /* what was measured before the fault is kept, but too little to fit */
    assert_int_equal(mdyn_calib_solve(&cal, &res, NULL), MDYN_ERR_TOO_FEW_POSES);
}

/* The arm over two buses (joints 0-3 on one transport, 4-6 on another, as
 * the shoulder on can0 and the wrist on can1): mdyn_calib_step_buses runs
 * the one sequence over both, to the same fit as one bus; then joint 5
 * (bus 1's second) falls silent: the fault is named in the model's
 * numbering and the safe command goes out on both buses. */
static test_transport tt2;
static int arm_seen2;
static mdyn_jointbus buses[2];
static mdyn_calib_result res_two;

static void arm_side_two(void)
{
    const mdyn_can_frame *f;
    mdyn_can_frame reply;
    tt2.now = tt.now;
    while ((f = test_transport_next_sent(&tt, &arm_seen)) != NULL) {
        (void)mdyn_simarm_advance(&sim, tt.now);
        if (mdyn_simarm_handle_frame(&sim, f, tt.now, &reply) == 1) test_transport_push(&tt, &reply);
    }
    while ((f = test_transport_next_sent(&tt2, &arm_seen2)) != NULL) {
        (void)mdyn_simarm_advance(&sim, tt.now);
        if (mdyn_simarm_handle_frame(&sim, f, tt.now, &reply) == 1) test_transport_push(&tt2, &reply);
    }
    assert_int_equal(mdyn_simarm_advance(&sim, tt.now), MDYN_OK);
}

static void test_calibration_over_two_buses(void **state)
{
    mdyn_calib_config cfg;
    mdyn_real cond;
    int rc = MDYN_CALIB_RUNNING;
    int sent0 = 0, sent1 = 0;
    long c;
    int j;
    (void)state;
    assert_int_equal(mdyn_model_panda(&nominal), MDYN_OK);
    make_plant();
    test_config(&cfg);
    assert_int_equal(mdyn_calib_generate_poses(&nominal, &ident, &data, &cfg, 8, 12, 4242u, poses, &cond), MDYN_OK);
    setup_bus(hold_q0, 0.2, 0.05, NULL); /* the sim and the joint table; the one bus is not used */
    test_transport_init(&tt2);
    arm_seen2 = 0;
    assert_int_equal(mdyn_jointbus_init(&buses[0], joints, 4, &tt.iface), MDYN_OK);
    assert_int_equal(mdyn_jointbus_init(&buses[1], &joints[4], 3, &tt2.iface), MDYN_OK);
    for (j = 0; j < 2; ++j) assert_int_equal(mdyn_jointbus_enable(&buses[j], -1, tt.now), MDYN_OK);
    for (c = 0; c < 50; ++c) {
        int pending;
        tt.now += 1000u;
        pending = mdyn_jointbus_service(&buses[0], tt.now);
        pending += mdyn_jointbus_service(&buses[1], tt.now);
        if (pending == 0) break;
        arm_side_two();
        (void)mdyn_jointbus_poll(&buses[0], 0, 256);
        (void)mdyn_jointbus_poll(&buses[1], 0, 256);
    }
    for (j = 0; j < 7; ++j)
        assert_int_equal((int)buses[(j < 4) ? 0 : 1].joint[(j < 4) ? j : j - 4].mode, (int)MDYN_JOINT_ENABLED);
    /* sizes that do not add up, a bus count out of range */
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_OK);
    assert_int_equal(mdyn_calib_step_buses(&cal, buses, 1, tt.now), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_calib_step_buses(&cal, buses, 0, tt.now), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_calib_step_buses(&cal, buses, MDYN_CALIB_MAX_BUSES + 1, tt.now), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_calib_step_buses(&cal, NULL, 2, tt.now), MDYN_ERR_NULL);
    for (c = 0; (c < 300000) && (rc == MDYN_CALIB_RUNNING); ++c) {
        tt.now += 1000u;
        arm_side_two();
        (void)mdyn_jointbus_poll(&buses[0], 0, 256);
        (void)mdyn_jointbus_poll(&buses[1], 0, 256);
        rc = mdyn_calib_step_buses(&cal, buses, 2, tt.now);
    }
    print_message("two buses: %d after %.1f s simulated, %d samples\n", rc, (double)c / 1000.0, cal.n_samples);
    assert_int_equal(rc, MDYN_CALIB_MEASURED);
    assert_int_equal(mdyn_calib_solve(&cal, &res, &corrected), MDYN_OK);
    print_message("two buses: joint %d's scale %.5f (true %.2f)\n", SCALED_JOINT, TD(res.scale[SCALED_JOINT]), TRUE_SCALE);
    assert_true(fabs(TD(res.scale[SCALED_JOINT]) / TRUE_SCALE - 1.0) < 0.02);
    res_two = res;
    /* joint 5 falls silent: stale within its 20 ms, named as joint 5 */
    assert_int_equal(mdyn_simarm_set_silent(&sim, 5, 1), MDYN_OK);
    for (c = 0; (c < 100) && (rc != MDYN_CALIB_ERR_FAULT); ++c) {
        tt.now += 1000u;
        arm_side_two();
        (void)mdyn_jointbus_poll(&buses[0], 0, 256);
        (void)mdyn_jointbus_poll(&buses[1], 0, 256);
        sent0 = tt.send_calls;
        sent1 = tt2.send_calls;
        rc = mdyn_calib_step_buses(&cal, buses, 2, tt.now);
    }
    print_message("two buses: joint 5 silent: stopped after %ld ms, fault 0x%x joints 0x%x\n", c, (unsigned)cal.fault,
                  (unsigned)cal.fault_joints);
    assert_int_equal(rc, MDYN_CALIB_ERR_FAULT);
    assert_true(c <= 22);
    assert_int_equal((int)cal.fault, (int)MDYN_CALIB_FAULT_STALE);
    assert_int_equal((int)cal.fault_joints, 1 << 5);
    /* that cycle's safe command: on both buses, zero torque on every heard joint */
    assert_true(tt.send_calls - sent0 == 4 && tt2.send_calls - sent1 == 3);
    arm_side_two();
    for (j = 0; j < 7; ++j) {
        if (j == 5) continue;
        assert_true(fabs(TD(sim.cmd[j].t)) < 0.03 && mdyn_eq(sim.cmd[j].kp, MDYN_REAL_C(0.0)));
    }
    /* the same sequence as over one bus: the same poses there give the
     * same fit, bit for bit (each cycle's frames reach the simulated arm
     * at the same instant on either bus layout) */
    {
        double elapsed, worst = 0.0;
        int k;
        setup_bus(hold_q0, 0.2, 0.05, NULL);
        assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_OK);
        assert_int_equal(run_sequence(300.0, 0.0, &elapsed), MDYN_CALIB_MEASURED);
        assert_int_equal(mdyn_calib_solve(&cal, &res, NULL), MDYN_OK);
        for (k = 0; k < res.nb; ++k) {
            const double d = fabs(TD(res_two.beta[k]) - TD(res.beta[k]));
            if (d > worst) worst = d;
        }
        print_message("two buses against one: largest base parameter difference %.3g, joint %d's scale %.3g\n",
                      worst, SCALED_JOINT, fabs(TD(res_two.scale[SCALED_JOINT]) - TD(res.scale[SCALED_JOINT])));
        assert_true(worst == 0.0);
        assert_true(TD(res_two.scale[SCALED_JOINT]) == TD(res.scale[SCALED_JOINT]));
    }
}

/* mdyn_calib_hold mid-move (an operator's SIGINT): no more moves or
 * samples, the arm held still where the profile had got to, with torque
 * (not the safe command), every step MDYN_CALIB_HELD. */
static void hold_stops_the_moves(void)
{
    mdyn_calib_config cfg;
    mdyn_real cond;
    mdyn_real q_hold[7], q_late[7];
    double elapsed, moved = 0.0, still = 0.0, t_shoulder;
    int rc, j, k, samples;
    assert_int_equal(mdyn_calib_hold(NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_model_panda(&nominal), MDYN_OK);
    make_plant();
    test_config(&cfg);
    assert_int_equal(mdyn_calib_generate_poses(&nominal, &ident, &data, &cfg, 8, 4, 777u, poses, &cond), MDYN_OK);
    setup_bus(hold_q0, 0.2, 0.05, NULL);
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_OK);
    rc = run_sequence(1.0, 0.0, &elapsed);
    assert_int_equal(rc, MDYN_CALIB_RUNNING);
    assert_int_equal(cal.phase, 1); /* mid-move (PH_MOVE), the case that matters */
    samples = cal.n_samples;
    for (j = 0; j < 7; ++j) q_hold[j] = sim.q[j];
    assert_int_equal(mdyn_calib_hold(&cal), MDYN_OK);
    for (k = 0; k < 3000; ++k) {
        tt.now += 1000u;
        arm_side();
        (void)mdyn_jointbus_poll(&bus, 0, 256);
        assert_int_equal(mdyn_calib_step_bus(&cal, &bus, tt.now), MDYN_CALIB_HELD);
        if (k == 2000) for (j = 0; j < 7; ++j) q_late[j] = sim.q[j];
    }
    for (j = 0; j < 7; ++j) {
        moved = fmax(moved, fabs(TD(sim.q[j]) - TD(q_hold[j])));
        still = fmax(still, fabs(TD(sim.q[j]) - TD(q_late[j])));
    }
    arm_side();
    t_shoulder = TD(sim.cmd[1].t);
    print_message("held mid-move (PD in %s): %.4f rad from where it was at the hold, %.5f rad in the last 1 s, "
                  "joint 1 %.2f N m\n", use_drive_pd ? "the drives" : "software", moved, still, t_shoulder);
    assert_int_equal(cal.n_samples, samples);
    assert_true(moved < 0.05);     /* stopped: braked from at most 0.8 rad/s */
    assert_true(still < 0.001);    /* and still */
    assert_true(fabs(t_shoulder) > 1.0); /* holding against gravity, not the safe command */
    /* holding again changes nothing */
    assert_int_equal(mdyn_calib_hold(&cal), MDYN_OK);
    tt.now += 1000u;
    arm_side();
    (void)mdyn_jointbus_poll(&bus, 0, 256);
    assert_int_equal(mdyn_calib_step_bus(&cal, &bus, tt.now), MDYN_CALIB_HELD);
}

/* ... with the PD in software and in the drives */
static void test_hold_stops_the_moves(void **state)
{
    (void)state;
    use_drive_pd = 0;
    hold_stops_the_moves();
    use_drive_pd = 1;
    hold_stops_the_moves();
    use_drive_pd = 0;
}

/* Non-finite measurements stop the core step with a code and zero torque. */
static void test_nonfinite_input_stops(void **state)
{
    mdyn_calib_config cfg;
    mdyn_real q[7], qd[7], tau[7];
    mdyn_real cond;
    int j;
    (void)state;
    for (j = 0; j < 7; ++j) qd[j] = TR(0.0);
    assert_int_equal(mdyn_model_panda(&nominal), MDYN_OK);
    test_config(&cfg);
    assert_int_equal(mdyn_calib_generate_poses(&nominal, &ident, &data, &cfg, 8, 6, 5u, poses, &cond), MDYN_OK);
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_OK);
    for (j = 0; j < 7; ++j) q[j] = hold_q0[j];
    assert_int_equal(mdyn_calib_step(&cal, 1000u, q, qd, NULL, tau), MDYN_CALIB_RUNNING);
    qd[4] = TR((double)NAN);
    assert_int_equal(mdyn_calib_step(&cal, 2000u, q, qd, NULL, tau), MDYN_ERR_NONFINITE_QD);
    for (j = 0; j < 7; ++j) assert_true(mdyn_eq(tau[j], MDYN_REAL_C(0.0)));
    qd[4] = TR(0.0);
    assert_int_equal(mdyn_calib_step(&cal, 3000u, q, qd, NULL, tau), MDYN_ERR_NONFINITE_QD); /* latched */
}

/* Bad poses and settings are refused with a code, the pose and the joint. */
static void test_bad_poses_refused(void **state)
{
    mdyn_calib_config cfg;
    mdyn_real cond;
    int j;
    (void)state;
    assert_int_equal(mdyn_model_panda(&nominal), MDYN_OK);
    test_config(&cfg);
    assert_int_equal(mdyn_calib_generate_poses(&nominal, &ident, &data, &cfg, 8, 2, 9u, poses, &cond), MDYN_OK);
    /* every generated pose is within the limits by the approach offset */
    for (j = 0; j < 8 * 7; ++j) {
        const mdyn_joint *jt = &nominal.joint[j % 7];
        assert_true(TD(poses[j]) - TD(cfg.approach) >= TD(jt->q_min) && TD(poses[j]) + TD(cfg.approach) <= TD(jt->q_max));
    }
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_OK);
    /* beyond a limit: pose 5, joint 3 (Panda q3 in [-3.0718, -0.0698]) */
    poses[5 * 7 + 3] = TR(-0.05);
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_ERR_BAD_ARG);
    assert_int_equal(cal.refusal, MDYN_CALIB_BAD_LIMITS);
    assert_int_equal(cal.bad_pose, 5);
    assert_int_equal(cal.bad_joint, 3);
    /* within the limit but not with the approach offset */
    poses[5 * 7 + 3] = TR(TD(nominal.joint[3].q_max) - 0.5 * TD(cfg.approach));
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_ERR_BAD_ARG);
    assert_int_equal(cal.refusal, MDYN_CALIB_BAD_LIMITS);
    poses[5 * 7 + 3] = TR((double)NAN);
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_ERR_NONFINITE_Q);
    assert_int_equal(cal.refusal, MDYN_CALIB_BAD_NONFINITE);
    poses[5 * 7 + 3] = TR(-1.5);
    /* too few: 12 base parameters + 2 scales (Panda, level base) need 2 poses of 7 rows */
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 1), MDYN_ERR_TOO_FEW_POSES);
    assert_int_equal(cal.refusal, MDYN_CALIB_BAD_TOO_FEW);
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 0), MDYN_ERR_TOO_FEW_POSES);
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, MDYN_CALIB_MAX_POSES + 1), MDYN_ERR_BAD_ARG);
    assert_int_equal(cal.refusal, MDYN_CALIB_BAD_TOO_MANY);
    /* a pose the torque limit cannot hold */
    cfg.torque_limit[1] = TR(1.0);
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_ERR_BAD_ARG);
    assert_int_equal(cal.refusal, MDYN_CALIB_BAD_TORQUE);
    assert_int_equal(cal.bad_joint, 1);
    /* settings */
    test_config(&cfg);
    cfg.max_velocity = TR(0.0);
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_ERR_BAD_ARG);
    test_config(&cfg);
    cfg.kp[2] = TR(-1.0);
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_ERR_BAD_ARG);
    test_config(&cfg);
    cfg.reference = 7;
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_ERR_BAD_ARG);
    /* a reference that sees no gravity (Panda joint 0, vertical) cannot be one */
    test_config(&cfg);
    cfg.reference = 0;
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_ERR_BAD_ARG);
    /* scales chosen by hand: joint 0's is not identifiable, and said so */
    test_config(&cfg);
    cfg.scale_auto = 0;
    cfg.scale_free[0] = 1;
    cfg.scale_free[3] = 1;
    assert_int_equal(mdyn_calib_init(&cal, &nominal, &ident, &cfg, poses, 8), MDYN_ERR_RANK_DEFICIENT);
    assert_int_equal((int)ident.scale_unseen[0], 1);
    assert_int_equal((int)ident.scale_unseen[3], 0);
    assert_int_equal(mdyn_calib_init(NULL, &nominal, &ident, &cfg, poses, 8), MDYN_ERR_NULL);
    assert_int_equal(mdyn_calib_generate_poses(&nominal, &ident, &data, &cfg, 0, 2, 9u, poses, &cond), MDYN_ERR_BAD_ARG);
}

#else




static void test_calibration_recovers_the_arm(void **state)
{
    /* fixed point: refused, as the fit is (mdyn_ident.h) */
    static mdyn_model model;
    static mdyn_ident fx_ident;
    static mdyn_calib fx_cal;
    mdyn_calib_config cfg;
    const mdyn_real q[7] = {MDYN_REAL_C(0.3), MDYN_REAL_C(-0.4), MDYN_REAL_C(0.2), MDYN_REAL_C(-2.0),
                            MDYN_REAL_C(0.3), MDYN_REAL_C(1.6), MDYN_REAL_C(0.5)};
    (void)state;
    assert_int_equal(mdyn_model_panda(&model), MDYN_OK);
    assert_int_equal(mdyn_calib_config_default(&cfg, &model), MDYN_OK);
    assert_int_equal(mdyn_calib_init(&fx_cal, &model, &fx_ident, &cfg, q, 1), MDYN_ERR_UNSUPPORTED);
}


#endif

int main(void)
{
    /* fixed point: only the refusal (the fit is refused there, mdyn_ident.h);
     * the other cases are not built rather than skipped */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_calibration_recovers_the_arm),
#if !MDYN_SCALAR_IS_FIXED
        cmocka_unit_test(test_calibration_with_friction),
        cmocka_unit_test(test_calibration_with_drive_pd),
        cmocka_unit_test(test_fault_stops_the_sequence),
        cmocka_unit_test(test_calibration_over_two_buses),
        cmocka_unit_test(test_hold_stops_the_moves),
        cmocka_unit_test(test_nonfinite_input_stops),
        cmocka_unit_test(test_bad_poses_refused),
#endif
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
