/*
 * test_vdrive.c - the drive side of every protocol (programs/vdrive.c, what
 * virtual_arm answers with) against the controller side of the library:
 * the joint bus (can/jointbus.c) and gravity compensation, over an
 * in-memory bus in simulated time. For mit, mit-damiao (classic and CAN
 * FD), cia402, odrive, robstride and myactuator:
 * the bus enables the drives by their own sequences and the compensated
 * arm holds its pose. Then each fault of real hardware as the bus sees it:
 * no power (silence, then "not enabled"), a drive fault and its clear,
 * another reply ID, a duplicate motor (two replies per command), an encoder
 * jump, temperatures, a torque constant that is wrong, the ODrive watchdog.
 * The references are independent of the drive code: the joint bus's own
 * decoding, the simulated arm's true state, and the protocols' documented
 * values (can-facts.md).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "test_util.h"
#include "test_transport.h"
#include "mdyn/mdyn_models.h"
#include "mdyn/mdyn_gravcomp.h"
#include "mdyn/mdyn_simarm.h"
#include "mdyn/mdyn_vdrive.h"

static test_transport tt;
static int arm_seen;
static mdyn_model plant, ctl_model;
static mdyn_simarm sim;
static mdyn_vdrive drives;
static mdyn_can_joint_config joints[MDYN_MAX_DOF];
static mdyn_jointbus bus;
static mdyn_gravcomp gc;

#define RATED 20.0 /* CiA 402 rated torque of the test drives, N m */
#define KT 2.0     /* MyActuator torque constant of the test drives, N m per A */

/* CAN FD flags of the Damiao joints of setup_drives (0: classic). */
static uint8_t fd_flags;

static const mdyn_real q0[3] = {MDYN_REAL_C(0.3), MDYN_REAL_C(-0.6), MDYN_REAL_C(0.9)};

/* The drives' frames go onto the host's receive queue. */
static int to_host(void *ctx, const mdyn_can_frame *f)
{
    test_transport_push((test_transport *)ctx, f);
    return 0;
}

/* The drives handle what the host sent, then physics and their own timers
 * run to now. */
static void arm_side(void)
{
    const mdyn_can_frame *f;
    while ((f = test_transport_next_sent(&tt, &arm_seen)) != NULL) {
        (void)mdyn_simarm_advance(&sim, tt.now);
        mdyn_vdrive_handle_frame(&drives, f, tt.now);
    }
    assert_int_equal(mdyn_simarm_advance(&sim, tt.now), MDYN_OK);
    mdyn_vdrive_tick(&drives, tt.now);
}

static uint32_t bus_protocol(const char *name)
{
    if (strcmp(name, "mit-damiao") == 0) return MDYN_CAN_PROTO_MIT_DAMIAO;
    if (strcmp(name, "cia402") == 0) return MDYN_CAN_PROTO_CIA402;
    if (strcmp(name, "odrive") == 0) return MDYN_CAN_PROTO_ODRIVE;
    if (strcmp(name, "robstride") == 0) return MDYN_CAN_PROTO_ROBSTRIDE;
    if (strcmp(name, "myactuator") == 0) return MDYN_CAN_PROTO_MYACTUATOR;
    return MDYN_CAN_PROTO_MIT;
}

/* One host cycle of 1 ms. */
static void cycle(int compensate)
{
    tt.now += 1000u;
    arm_side();
    (void)mdyn_jointbus_poll(&bus, 0, 256);
    (void)mdyn_jointbus_service(&bus, tt.now);
    if (compensate) {
        (void)mdyn_gravcomp_step(&gc, tt.now);
    }
}

/* The arm, its drives of protocol `name` and the host's bus, before the
 * enable sequences. */
static void setup_drives(const char *name)
{
    mdyn_simarm_config scfg;
    mdyn_vdrive_config vcfg;
    mdyn_gravcomp_config gcfg;
    const uint32_t proto = bus_protocol(name);
    /* Robstride: the RS03's table (+-60 N m); the others the AK80-9's */
    const mdyn_mit_range range = (proto == MDYN_CAN_PROTO_ROBSTRIDE) ? *mdyn_robstride_find_range("rs03")
                                                                     : *mdyn_mit_find_range(NULL, 0, "ak80-9");
    int j;
    test_transport_init(&tt);
    arm_seen = 0;
    tt.now = 1000000u;
    assert_int_equal(mdyn_model_by_name("mit_arm3", &plant), MDYN_OK);
    assert_int_equal(mdyn_model_by_name("mit_arm3", &ctl_model), MDYN_OK);
    mdyn_simarm_config_default(&scfg, &range);
    /* held for 0.3 s after the first command, as by a hand (the demo's
     * --hold): the heartbeats of CiA 402 and ODrive come every 100 ms */
    scfg.hold_us = 300000u;
    assert_int_equal(mdyn_simarm_init(&sim, &plant, &scfg, q0), MDYN_OK);
    mdyn_vdrive_config_default(&vcfg);
    vcfg.rated_torque = (proto == MDYN_CAN_PROTO_MYACTUATOR) ? KT : RATED;
    vcfg.watchdog_us = scfg.watchdog_us;
    vcfg.fd = (fd_flags != 0u) ? 1u : 0u;
    if (proto == MDYN_CAN_PROTO_MIT_DAMIAO) vcfg.master_id = 0x11u;
    assert_int_equal(mdyn_vdrive_init(&drives, mdyn_vdrive_find(name), &sim, &vcfg, to_host, &tt), MDYN_OK);
    for (j = 0; j < plant.n; ++j) {
        mdyn_can_joint_config *c = &joints[j];
        assert_int_equal(mdyn_can_joint_config_default(c, proto, (uint32_t)(j + 1)), MDYN_OK);
        c->mit_range = range;
        c->torque_limit = MDYN_REAL_C(18.0);
        c->stale_after_us = 30000u;
        if (proto == MDYN_CAN_PROTO_MIT_DAMIAO) c->reply_id = (uint16_t)(0x11 + j);
        if (proto == MDYN_CAN_PROTO_CIA402) c->rated_torque = TR(RATED);
        if (proto == MDYN_CAN_PROTO_MYACTUATOR) c->rated_torque = TR(KT);
        if (proto == MDYN_CAN_PROTO_MIT_DAMIAO) c->fd_flags = fd_flags;
    }
    assert_int_equal(mdyn_jointbus_init(&bus, joints, plant.n, &tt.iface), MDYN_OK);
    mdyn_gravcomp_config_default(&gcfg);
    gcfg.auto_resume = 1;
    gcfg.resume_after_us = 5000u;
    assert_int_equal(mdyn_gravcomp_init(&gc, &ctl_model, &bus, &gcfg), MDYN_OK);
}

/* Runs the enable sequences until every joint is enabled (at most 2 s). */
static int enable_all(void)
{
    int k;
    int j;
    assert_int_equal(mdyn_jointbus_enable(&bus, -1, tt.now), MDYN_OK);
    for (k = 0; k < 2000; ++k) {
        int all = 1;
        cycle(0);
        for (j = 0; j < plant.n; ++j) {
            if (bus.joint[j].mode != MDYN_JOINT_ENABLED) all = 0;
        }
        if (all) return k + 1;
    }
    return -1;
}

/* The compensated loop for `seconds`; the largest |q - q0| of the arm. */
static double hold(double seconds)
{
    double worst = 0.0;
    long c;
    int j;
    for (c = 0; c < (long)(seconds * 1000.0); ++c) {
        cycle(1);
        for (j = 0; j < plant.n; ++j) {
            const double d = fabs(TD(sim.q[j]) - TD(q0[j]));
            if (d > worst) worst = d;
        }
    }
    return worst;
}

static void holds_with(const char *name)
{
    int ms;
    double drift;
    int j;
    setup_drives(name);
    ms = enable_all();
    assert_true(ms > 0);
    for (j = 0; j < plant.n; ++j) assert_int_equal(drives.joint[j].enabled, 1);
    drift = hold(2.3); /* 0.3 s held, then 2 s free */
    print_message("%s: enabled in %d ms; compensated 2 s after the release at 1 kHz: max drift %.2e rad, %u frames from the drives\n",
                  name, ms, drift, drives.tx_frames);
    assert_true(drift < 0.01);
    assert_int_equal((int)gc.fault, 0);
    /* the bus's view of the arm is the arm's (encoder quantisation: MIT
     * 16 bits over 25 rad, Robstride 16 bits over 8 pi, CiA 402 2^16 per
     * turn, ODrive binary32 turns; MyActuator's torque reply whole degrees,
     * 0.5 degree = 8.7e-3 rad) */
    for (j = 0; j < plant.n; ++j) {
        const double tol = (strcmp(name, "myactuator") == 0) ? 8.8e-3 : 1e-3;
        assert_true(fabs(TD(bus.joint[j].position) - TD(sim.q[j])) < tol);
    }
}

static void test_mit_holds(void **state)
{
    (void)state;
    holds_with("mit");
}
static void test_damiao_holds(void **state)
{
    (void)state;
    holds_with("mit-damiao");
    /* state nibble 1 = enabled, default temperatures */
    assert_int_equal(bus.joint[0].drive_state, 1);
    assert_int_equal(bus.joint[0].temperature[0], 30);
}
static void test_cia402_holds(void **state)
{
    (void)state;
    holds_with("cia402");
    assert_int_equal(bus.joint[1].drive_state, MDYN_CIA402_STATE_OPERATION_ENABLED);
    assert_int_equal(bus.joint[1].nmt_state, MDYN_CANOPEN_HB_OPERATIONAL);
}
static void test_odrive_holds(void **state)
{
    (void)state;
    holds_with("odrive");
    assert_int_equal(bus.joint[2].drive_state, MDYN_ODRIVE_STATE_CLOSED_LOOP);
}

/* Robstride: 29-bit feedback (type 2) to host 0 in run mode (2), through the
 * host's codec. */
static void test_robstride_holds(void **state)
{
    mdyn_rs_feedback fb;
    const mdyn_can_frame *f;
    (void)state;
    holds_with("robstride");
    assert_int_equal(bus.joint[1].drive_state, MDYN_RS_MODE_RUN);
    assert_int_equal(bus.joint[1].temperature[0], 30);
    f = &tt.rx[(tt.rx_tail - 1) % TEST_TRANSPORT_QUEUE];
    assert_int_equal(f->flags, MDYN_CAN_FLAG_EXT);
    assert_int_equal((int)(f->id >> 24), MDYN_RS_TYPE_FEEDBACK);
    assert_int_equal(mdyn_robstride_decode_feedback(&joints[0].mit_range, f, &fb), MDYN_OK);
    assert_int_equal(fb.host_id, 0);
    assert_true((fb.motor_id >= 1) && (fb.motor_id <= 3));
    assert_int_equal(fb.mode, MDYN_RS_MODE_RUN);
    assert_int_equal(fb.faults, 0);
    assert_int_equal(fb.temp_decidegc, 300);
    assert_true(fabs(TD(fb.p) - TD(sim.q[fb.motor_id - 1])) < 1e-3);
}

/* MyActuator: replies on 0x240 + ID to torque commands (0xA1), through the
 * host's codec: iq = tau / KT in 0.01 A. */
static void test_myactuator_holds(void **state)
{
    mdyn_myact_reply r;
    uint32_t motor;
    const mdyn_can_frame *f;
    (void)state;
    holds_with("myactuator");
    f = &tt.rx[(tt.rx_tail - 1) % TEST_TRANSPORT_QUEUE];
    assert_int_equal(mdyn_myact_decode_reply(f, &motor, &r), MDYN_OK);
    assert_true((f->id >= 0x241u) && (f->id <= 0x243u));
    assert_int_equal(r.cmd, MDYN_MYACT_CMD_TORQUE);
    assert_int_equal(r.temperature, 30);
    assert_true(fabs(r.iq * 0.01 * KT - TD(sim.tau[motor - 1])) <= 0.5 * 0.01 * KT + 1e-9);
    assert_true(fabs(r.angle_deg - TD(sim.q[motor - 1]) * 180.0 / 3.141592653589793) <= 0.5 + 1e-9);
}

/* Damiao over CAN FD: the bus sends FD + BRS frames, the drives answer in
 * kind; without cfg.fd they ignore FD frames. */
static void test_damiao_fd_holds(void **state)
{
    int k;
    int before;
    (void)state;
    fd_flags = (uint8_t)(MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_BRS);
    holds_with("mit-damiao");
    assert_int_equal(bus.counters.fd_classic_replies, 0);
    for (k = 1; k <= 8; ++k) {
        const mdyn_can_frame *f = &tt.rx[(tt.rx_tail - k) % TEST_TRANSPORT_QUEUE];
        assert_int_equal(f->flags, MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_BRS);
        assert_int_equal(f->len, 8);
    }
    /* the same drives without cfg.fd: silent to FD frames */
    setup_drives("mit-damiao");
    drives.cfg.fd = 0u;
    before = tt.rx_tail;
    assert_int_equal(mdyn_jointbus_enable(&bus, -1, tt.now), MDYN_OK);
    for (k = 0; k < 50; ++k) cycle(0);
    assert_int_equal(tt.rx_tail, before);
    fd_flags = 0u;
}

/* The Damiao register protocol: PMAX/VMAX/TMAX read by the bus's range
 * check agree with the drive's table; a drive configured otherwise is
 * found out, and maps its frames over its own ranges. */
static void test_damiao_registers(void **state)
{
    static mdyn_jointbus_verify store[3];
    mdyn_jointbus_verify v;
    mdyn_real table[3];
    mdyn_can_frame f;
    mdyn_damiao_reg reg;
    int k;
    int j;
    (void)state;
    setup_drives("mit-damiao");
    assert_int_equal(mdyn_jointbus_verify_start(&bus, store, -1, tt.now), MDYN_OK);
    for (k = 0; (k < 200) && (mdyn_jointbus_service(&bus, tt.now) > 0); ++k) cycle(0);
    for (j = 0; j < 3; ++j) {
        assert_int_equal(mdyn_jointbus_verify_status(&bus, j, &v, table), MDYN_OK);
        assert_int_equal(v.state, MDYN_JOINT_VERIFY_OK);
        /* ak80-9: 12.5 rad, 50 rad/s, 18 N m (mdyn_can_mit.h's table) */
        assert_true(fabs(TD(v.drive[0]) - 12.5) < 1e-6);
        assert_true(fabs(TD(v.drive[1]) - 50.0) < 1e-6);
        assert_true(fabs(TD(v.drive[2]) - 18.0) < 1e-6);
    }
    assert_true(enable_all() > 0);

    /* joint 1's drive says TMAX 30: refused, the values as it said them */
    setup_drives("mit-damiao");
    assert_int_equal(mdyn_vdrive_set_damiao_range(&drives, 1, 12.5, 50.0, 30.0), MDYN_OK);
    assert_int_equal(mdyn_jointbus_verify_start(&bus, store, -1, tt.now), MDYN_OK);
    for (k = 0; (k < 200) && (mdyn_jointbus_service(&bus, tt.now) > 0); ++k) cycle(0);
    assert_int_equal(mdyn_jointbus_verify_status(&bus, 1, &v, table), MDYN_OK);
    assert_int_equal(v.state, MDYN_JOINT_VERIFY_MISMATCH);
    assert_int_equal(v.mismatch, 1u << MDYN_JOINT_VERIFY_TMAX);
    assert_true(fabs(TD(v.drive[2]) - 30.0) < 1e-6);
    assert_int_equal(mdyn_jointbus_verify_status(&bus, 0, &v, table), MDYN_OK);
    assert_int_equal(v.state, MDYN_JOINT_VERIFY_OK);
    assert_int_equal(mdyn_jointbus_enable(&bus, -1, tt.now), MDYN_ERR_CAN_RANGE_MISMATCH);
    /* its own mapping: the host's 18 N m full scale is the drive's 30 */
    assert_true(fabs(TD(drives.joint[1].range.t_max) - 30.0) < 1e-6);
    /* a register read by hand: MST_ID of drive 3 is 0x13, on 0x13 */
    assert_int_equal(mdyn_damiao_encode_read(3, MDYN_DAMIAO_RID_MST_ID, &f), MDYN_OK);
    assert_int_equal(tt.iface.send(tt.iface.ctx, &f), MDYN_OK);
    k = tt.rx_tail;
    arm_side();
    assert_int_equal(tt.rx_tail - k, 1);
    assert_int_equal((int)tt.rx[k % TEST_TRANSPORT_QUEUE].id, 0x13);
    assert_int_equal(mdyn_damiao_decode_reg_reply(&tt.rx[k % TEST_TRANSPORT_QUEUE], &reg), MDYN_OK);
    assert_int_equal(reg.motor_id, 3);
    assert_int_equal(reg.rid, MDYN_DAMIAO_RID_MST_ID);
    assert_int_equal(reg.value, 0x13);
    /* writes are not simulated: no answer */
    assert_int_equal(mdyn_damiao_encode_write(3, MDYN_DAMIAO_RID_TMAX, 0u, &f), MDYN_OK);
    assert_int_equal(tt.iface.send(tt.iface.ctx, &f), MDYN_OK);
    k = tt.rx_tail;
    arm_side();
    assert_int_equal(tt.rx_tail, k);
    assert_int_equal(mdyn_vdrive_set_damiao_range(&drives, 3, 1.0, 1.0, 1.0), MDYN_ERR_BAD_INDEX);
    assert_int_equal(mdyn_vdrive_set_damiao_range(&drives, 0, 0.0, 1.0, 1.0), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_vdrive_set_damiao_range(NULL, 0, 1.0, 1.0, 1.0), MDYN_ERR_NULL);
}

/* Not enabled, no torque: commands before the enable sequence move nothing
 * but the clock; the arm falls from the release. */
static void test_not_enabled_applies_nothing(void **state)
{
    /* (MyActuator has no enable: a torque command runs its closed loop) */
    static const char *const names[5] = {"mit", "mit-damiao", "cia402", "odrive", "robstride"};
    int p;
    (void)state;
    for (p = 0; p < 5; ++p) {
        const mdyn_mit_command c = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0),
                                    MDYN_REAL_C(5.0)};
        const mdyn_cia402_command rc = {(uint16_t)MDYN_CIA402_CW_ENABLE_OPERATION, 250, MDYN_CIA402_MODE_CST};
        mdyn_can_frame f;
        int k;
        int j;
        setup_drives(names[p]);
        if (strcmp(names[p], "cia402") == 0) {
            /* operational, but the power state machine never driven */
            assert_int_equal(mdyn_canopen_encode_nmt(MDYN_CANOPEN_NMT_START, 0, &f), MDYN_OK);
            assert_int_equal(tt.iface.send(tt.iface.ctx, &f), MDYN_OK);
        }
        for (k = 0; k < 400; ++k) {
            for (j = 0; j < 3; ++j) {
                if (p <= 1) {
                    assert_int_equal(mdyn_mit_encode_command(&sim.cfg.range, (uint32_t)(j + 1), &c, &f, NULL), MDYN_OK);
                } else if (p == 2) {
                    assert_int_equal(mdyn_cia402_encode_rpdo(mdyn_cia402_default_mapping(), (uint32_t)(j + 1), &rc, &f),
                                     MDYN_OK);
                } else if (p == 4) {
                    assert_int_equal(mdyn_robstride_encode_operation(&sim.cfg.range, (uint32_t)(j + 1), &c, &f, NULL),
                                     MDYN_OK);
                } else {
                    assert_int_equal(mdyn_odrive_encode_set_input_torque((uint32_t)(j + 1), MDYN_REAL_C(5.0), &f), MDYN_OK);
                }
                assert_int_equal(tt.iface.send(tt.iface.ctx, &f), MDYN_OK);
            }
            if (p == 2) {
                assert_int_equal(mdyn_canopen_encode_sync(&f), MDYN_OK);
                assert_int_equal(tt.iface.send(tt.iface.ctx, &f), MDYN_OK);
            }
            cycle(0);
        }
        assert_true(sim.running != 0); /* the commands arrived */
        assert_true(sim.t_us > sim.start_us); /* and the arm was released */
        for (j = 0; j < 3; ++j) {
            assert_true(mdyn_eq(sim.tau[j], MDYN_REAL_C(0.0)));
            assert_int_equal(drives.joint[j].enabled, 0);
        }
        assert_true(fabs(TD(sim.q[1]) - TD(q0[1])) > 0.01); /* it falls */
    }
}

/* Power: an unpowered drive is silent; back on, it answers not enabled. */
static void test_power(void **state)
{
    const mdyn_real zeros[3] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
    int n_before;
    (void)state;
    setup_drives("mit-damiao");
    assert_true(enable_all() > 0);
    (void)hold(0.1);
    assert_int_equal(mdyn_vdrive_set_power(&drives, -1, 0, tt.now), MDYN_OK);
    n_before = tt.rx_tail;
    (void)hold(0.1);
    assert_int_equal(tt.rx_tail, n_before); /* silent */
    assert_true(gc.fault != 0u);            /* the host sees stale joints */
    /* the host lost them (stale while enabled) and is enabling them again */
    assert_true(bus.joint[0].mode != MDYN_JOINT_ENABLED);
    assert_true(bus.counters.lost >= 3u);
    assert_int_equal(mdyn_vdrive_set_power(&drives, -1, 1, tt.now), MDYN_OK);
    /* one torque frame straight to drive 1 (the bus sends an enabling MIT
     * joint nothing but FC): it answers, not enabled (state 0) */
    {
        mdyn_can_frame z;
        mdyn_mit_command c0;
        memset(&c0, 0, sizeof c0);
        assert_int_equal(mdyn_mit_encode_command(&bus.config[0].mit_range, 1, &c0, &z, NULL), MDYN_OK);
        assert_int_equal(tt.iface.send(tt.iface.ctx, &z), MDYN_OK);
    }
    cycle(0);
    assert_true(tt.rx_tail > n_before);
    assert_int_equal(drives.joint[0].enabled, 0);
    assert_int_equal(bus.joint[0].drive_state, 0);
    assert_true(bus.joint[0].mode != MDYN_JOINT_ENABLED);
    /* the controller's own enable sequence brings them back */
    (void)hold(0.1);
    assert_int_equal(drives.joint[0].enabled, 1);
    assert_int_equal(bus.joint[0].mode, MDYN_JOINT_ENABLED);
    (void)zeros;
    assert_int_equal(mdyn_vdrive_set_power(&drives, 3, 1, tt.now), MDYN_ERR_BAD_INDEX);
    assert_int_equal(mdyn_vdrive_set_power(NULL, 0, 1, tt.now), MDYN_ERR_NULL);

    /* CiA 402: back on, a boot-up heartbeat, then pre-operational ones */
    setup_drives("cia402");
    assert_true(enable_all() > 0);
    assert_int_equal(mdyn_vdrive_set_power(&drives, 1, 0, tt.now), MDYN_OK);
    (void)hold(0.2);
    assert_int_equal(mdyn_vdrive_set_power(&drives, 1, 1, tt.now), MDYN_OK);
    n_before = tt.n_sent;
    cycle(0);
    assert_int_equal(bus.joint[1].nmt_state, MDYN_CANOPEN_HB_BOOTUP);
    assert_int_equal(drives.joint[1].nmt, MDYN_CANOPEN_HB_PREOP);
    assert_int_equal(drives.joint[1].statusword, 0x0240);
}

/* A drive fault: reported as each protocol does, no torque, cleared only by
 * the protocol's clear, then enabled again. */
static void test_drive_fault(void **state)
{
    mdyn_can_frame f;
    mdyn_real tau[3] = {MDYN_REAL_C(3.0), MDYN_REAL_C(3.0), MDYN_REAL_C(3.0)};
    int before;
    int k;
    (void)state;
    /* Damiao: state nibble 0xA; FC does not clear, FB does */
    setup_drives("mit-damiao");
    /* here the test runs the enable sequences itself: the controller's own
     * re-enabling of faulted drives (auto_resume) is off */
    gc.config.reenable_interval_us = 0u;
    assert_true(enable_all() > 0);
    (void)hold(0.35); /* past the release */
    assert_int_equal(mdyn_vdrive_drive_fault(&drives, 1, tt.now), MDYN_OK);
    (void)mdyn_jointbus_send_torques(&bus, tau);
    cycle(0);
    assert_int_equal(bus.joint[1].drive_state, 0xA);
    assert_int_equal(bus.joint[1].mode, MDYN_JOINT_FAULT);
    cycle(0);
    assert_true(mdyn_eq(sim.tau[1], MDYN_REAL_C(0.0)));
    assert_int_equal(mdyn_mit_encode_special(2, MDYN_MIT_SPECIAL_ENTER, &f), MDYN_OK);
    assert_int_equal(tt.iface.send(tt.iface.ctx, &f), MDYN_OK);
    cycle(0);
    assert_int_equal(drives.joint[1].fault, 1);
    memset(f.data, 0xFF, 8);
    f.data[7] = 0xFB;
    assert_int_equal(tt.iface.send(tt.iface.ctx, &f), MDYN_OK);
    cycle(0);
    assert_int_equal(drives.joint[1].fault, 0);
    assert_int_equal(mdyn_jointbus_enable(&bus, 1, tt.now), MDYN_OK);
    assert_true(enable_all() > 0);
    (void)mdyn_jointbus_send_torques(&bus, tau);
    cycle(0);
    cycle(0);
    assert_true(fabs(TD(sim.tau[1]) - 3.0) < 0.02);

    /* CiA 402: fault state and EMCY 0x2310; the bus's own sequence sends
     * the fault reset and enables the drive again */
    setup_drives("cia402");
    gc.config.reenable_interval_us = 0u;
    assert_true(enable_all() > 0);
    assert_int_equal(mdyn_vdrive_drive_fault(&drives, 0, tt.now), MDYN_OK);
    cycle(1);
    cycle(1);
    assert_int_equal(bus.joint[0].drive_state, MDYN_CIA402_STATE_FAULT);
    assert_int_equal(bus.joint[0].emcy_code, 0x2310);
    assert_int_equal(bus.joint[0].mode, MDYN_JOINT_FAULT);
    assert_true(mdyn_eq(sim.tau[0], MDYN_REAL_C(0.0)));
    assert_true(enable_all() > 0);
    assert_int_equal(drives.joint[0].fault, 0);
    assert_int_equal(bus.joint[0].emcy_code, 0);

    /* ODrive: axis error MOTOR_FAILED, idle; closed loop refused until
     * Clear_Errors */
    setup_drives("odrive");
    gc.config.reenable_interval_us = 0u;
    assert_true(enable_all() > 0);
    assert_int_equal(mdyn_vdrive_drive_fault(&drives, 2, tt.now), MDYN_OK);
    (void)hold(0.15); /* a heartbeat period */
    assert_true(bus.joint[2].drive_error == MDYN_VDRIVE_ODRIVE_MOTOR_FAILED);
    assert_int_equal(bus.joint[2].mode, MDYN_JOINT_FAULT);
    /* refused while the error is set: closed loop alone does not bring it
     * back (the controller keeps commanding the others, whose watchdogs it
     * feeds) */
    f.id = (3u << 5) | MDYN_ODRIVE_CMD_SET_AXIS_STATE;
    f.len = 4;
    f.flags = 0;
    memset(f.data, 0, 8);
    f.data[0] = (uint8_t)MDYN_ODRIVE_STATE_CLOSED_LOOP;
    assert_int_equal(tt.iface.send(tt.iface.ctx, &f), MDYN_OK);
    (void)hold(0.3);
    assert_int_equal(bus.joint[2].mode, MDYN_JOINT_FAULT);
    assert_int_equal(drives.joint[2].axis_state, MDYN_ODRIVE_STATE_IDLE);
    assert_int_equal(bus.joint[0].mode, MDYN_JOINT_ENABLED);
    /* the bus's enable from a fault sends Clear_Errors first: back in closed loop */
    assert_int_equal(mdyn_jointbus_enable(&bus, 2, tt.now), MDYN_OK);
    (void)hold(0.3);
    assert_int_equal(drives.joint[2].fault, 0);
    assert_int_equal(bus.joint[2].mode, MDYN_JOINT_ENABLED);
    assert_int_equal(drives.joint[2].axis_state, MDYN_ODRIVE_STATE_CLOSED_LOOP);
    assert_int_equal(mdyn_vdrive_drive_fault(NULL, 0, 0), MDYN_ERR_NULL);
    assert_int_equal(mdyn_vdrive_drive_fault(&drives, 3, 0), MDYN_ERR_BAD_INDEX);

    /* Robstride: a fault report (type 21) at once, which alone faults the
     * joint; then the over-temperature bit in the feedback, reset mode;
     * enable (type 3) refused until a stop with byte 0 = 1; the bus's
     * enable from a fault sends it */
    setup_drives("robstride");
    gc.config.reenable_interval_us = 0u;
    assert_true(enable_all() > 0);
    (void)hold(0.35); /* past the release */
    before = tt.rx_tail;
    assert_int_equal(mdyn_vdrive_drive_fault(&drives, 1, tt.now), MDYN_OK);
    assert_int_equal(tt.rx_tail - before, 1);
    assert_int_equal(tt.rx[before % TEST_TRANSPORT_QUEUE].id >> 24, MDYN_RS_TYPE_FAULT);
    assert_int_equal(mdyn_jointbus_poll(&bus, 0, 16), 1);
    assert_int_equal(bus.joint[1].mode, MDYN_JOINT_FAULT);
    assert_int_equal(bus.joint[1].drive_error, MDYN_VDRIVE_RS_FAULT_WORD);
    (void)mdyn_jointbus_send_torques(&bus, tau);
    cycle(0);
    assert_int_equal(bus.joint[1].drive_error, MDYN_RS_FAULT_OVERTEMPERATURE);
    assert_int_equal(mdyn_robstride_encode_request(MDYN_RS_TYPE_ENABLE, 0, 2, 0, &f), MDYN_OK);
    assert_int_equal(tt.iface.send(tt.iface.ctx, &f), MDYN_OK);
    cycle(0);
    assert_int_equal(drives.joint[1].enabled, 0);
    assert_int_equal(mdyn_jointbus_enable(&bus, 1, tt.now), MDYN_OK);
    assert_true(enable_all() > 0);
    assert_int_equal(drives.joint[1].fault, 0);
    assert_int_equal(bus.joint[1].drive_error, 0);
    (void)mdyn_jointbus_send_torques(&bus, tau);
    cycle(0);
    cycle(0);
    assert_true(fabs(TD(sim.tau[1]) - 3.0) < 0.01);

    /* MyActuator: error flag 0x0010 in status 1, no torque, while its
     * torque replies look as before; the bus's status reads (every 100 ms)
     * find it within 100 ms; the shutdown (0x80) clears it */
    setup_drives("myactuator");
    gc.config.reenable_interval_us = 0u;
    assert_true(enable_all() > 0);
    (void)hold(0.35); /* past the release */
    assert_int_equal(mdyn_vdrive_drive_fault(&drives, 2, tt.now), MDYN_OK);
    (void)mdyn_jointbus_send_torques(&bus, tau);
    cycle(0);
    cycle(0);
    assert_int_equal(drives.joint[2].enabled, 0);
    assert_true(mdyn_eq(sim.tau[2], MDYN_REAL_C(0.0)));
    for (k = 0; (k < 101) && (bus.joint[2].mode == (uint8_t)MDYN_JOINT_ENABLED); ++k) {
        (void)mdyn_jointbus_send_torques(&bus, tau);
        cycle(0);
    }
    assert_int_equal(bus.joint[2].mode, MDYN_JOINT_FAULT);
    assert_int_equal(bus.joint[2].drive_error, MDYN_VDRIVE_MYACT_OVERCURRENT);
    assert_int_equal(mdyn_myact_encode_command(3, MDYN_MYACT_CMD_SHUTDOWN, &f), MDYN_OK);
    assert_int_equal(tt.iface.send(tt.iface.ctx, &f), MDYN_OK);
    cycle(0);
    assert_int_equal(drives.joint[2].myact_errors, 0);
    assert_int_equal(mdyn_jointbus_enable(&bus, 2, tt.now), MDYN_OK);
    assert_true(enable_all() > 0);
    (void)mdyn_jointbus_send_torques(&bus, tau);
    cycle(0);
    cycle(0);
    assert_true(fabs(TD(sim.tau[2]) - 3.0) < 0.01);
}

/* The ODrive watchdog: frames stop for longer than watchdog_us in closed
 * loop: axis error 0x800 and idle (ODrive's documented error bit). */
static void test_odrive_watchdog(void **state)
{
    int k;
    (void)state;
    setup_drives("odrive");
    assert_true(enable_all() > 0);
    for (k = 0; k < 40; ++k) {
        tt.now += 1000u;
        arm_side(); /* the host sends nothing */
    }
    assert_int_equal(drives.joint[0].axis_state, MDYN_ODRIVE_STATE_IDLE);
    assert_true((drives.joint[0].axis_error & MDYN_VDRIVE_ODRIVE_WATCHDOG) != 0u);
    assert_int_equal(drives.joint[0].enabled, 0);
}

/* Another reply ID: the bus hears the joint nowhere (unknown IDs). A
 * duplicate: two replies per command, the second with its own state. */
static void test_reply_id_and_duplicate(void **state)
{
    mdyn_can_frame f;
    mdyn_mit_reply r;
    int before;
    const mdyn_mit_command c = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0),
                                MDYN_REAL_C(0.0)};
    (void)state;
    setup_drives("mit");
    drives.joint[1].reply_id = 0x42;
    drives.duplicate = 2;
    drives.duplicate_q = -1.0;
    before = tt.rx_tail;
    assert_int_equal(mdyn_mit_encode_command(&sim.cfg.range, 2, &c, &f, NULL), MDYN_OK);
    assert_int_equal(tt.iface.send(tt.iface.ctx, &f), MDYN_OK);
    arm_side();
    assert_int_equal(tt.rx_tail - before, 1);
    assert_int_equal((int)tt.rx[before % TEST_TRANSPORT_QUEUE].id, 0x42);
    before = tt.rx_tail;
    assert_int_equal(mdyn_mit_encode_command(&sim.cfg.range, 3, &c, &f, NULL), MDYN_OK);
    assert_int_equal(tt.iface.send(tt.iface.ctx, &f), MDYN_OK);
    arm_side();
    assert_int_equal(tt.rx_tail - before, 2);
    assert_int_equal(mdyn_mit_decode_reply(&sim.cfg.range, MDYN_MIT_REPLY_ORIGINAL, &tt.rx[before % TEST_TRANSPORT_QUEUE], &r), MDYN_OK);
    assert_true(fabs(TD(r.p) - 0.9) < 1e-3); /* the arm's joint 2 */
    assert_int_equal(mdyn_mit_decode_reply(&sim.cfg.range, MDYN_MIT_REPLY_ORIGINAL, &tt.rx[(before + 1) % TEST_TRANSPORT_QUEUE], &r), MDYN_OK);
    assert_true(fabs(TD(r.p) + 1.0) < 1e-3); /* the duplicate's own */
    assert_int_equal(r.motor_id, 3);
}

/* An encoder jump is seen by the bus, not by the arm; a temperature is
 * reported by Damiao; a wrong torque constant changes the torque the joint
 * gets, not the one reported. */
static void test_jump_temperature_torque_scale(void **state)
{
    double q_arm;
    (void)state;
    setup_drives("mit-damiao");
    assert_true(enable_all() > 0);
    (void)hold(0.05);
    drives.joint[0].encoder_offset = 0.5;
    drives.joint[2].temperature = 95;
    (void)hold(0.01);
    q_arm = TD(sim.q[0]);
    assert_true(fabs(TD(bus.joint[0].position) - (q_arm + 0.5)) < 2e-3);
    assert_int_equal(bus.joint[2].temperature[0], 95);
    assert_int_equal(bus.joint[2].temperature[1], 95);

    /* torque scale 0: the joint gets nothing whatever it is told; the
     * other joints, compensated, hold, this one falls */
    setup_drives("odrive");
    assert_int_equal(mdyn_simarm_set_torque_scale(&sim, 1, MDYN_REAL_C(0.0)), MDYN_OK);
    assert_int_equal(mdyn_simarm_set_torque_scale(&sim, 1, MDYN_REAL_C(-1.0)), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_simarm_set_torque_scale(&sim, 3, MDYN_REAL_C(1.0)), MDYN_ERR_BAD_INDEX);
    assert_true(enable_all() > 0);
    (void)hold(0.5);
    assert_true(fabs(TD(sim.tau[1])) > 1.0);                 /* commanded and reported */
    assert_true(fabs(TD(sim.q[1]) - TD(q0[1])) > 0.05);      /* but not applied */
}

/* The table, and IDs out of each protocol's range refused. */
static void test_table_and_init(void **state)
{
    const mdyn_vdrive_protocol *table;
    mdyn_vdrive_config vcfg;
    static mdyn_vdrive d;
    (void)state;
    setup_drives("mit");
    assert_int_equal((int)mdyn_vdrive_protocols(&table), 6);
    assert_int_equal((int)mdyn_vdrive_protocols(NULL), 6);
    assert_ptr_equal(mdyn_vdrive_find("odrive"), &table[3]);
    assert_ptr_equal(mdyn_vdrive_find("myactuator"), &table[5]);
    assert_null(mdyn_vdrive_find("cybergear"));
    assert_null(mdyn_vdrive_find(NULL));
    mdyn_vdrive_config_default(&vcfg);
    vcfg.first_id = 61; /* nodes 61..63: fine; 62..64: not */
    assert_int_equal(mdyn_vdrive_init(&d, mdyn_vdrive_find("odrive"), &sim, &vcfg, to_host, &tt), MDYN_OK);
    vcfg.first_id = 62;
    assert_int_equal(mdyn_vdrive_init(&d, mdyn_vdrive_find("odrive"), &sim, &vcfg, to_host, &tt), MDYN_ERR_BAD_ARG);
    vcfg.first_id = 14; /* Damiao: the motor ID is a nibble of the reply */
    assert_int_equal(mdyn_vdrive_init(&d, mdyn_vdrive_find("mit-damiao"), &sim, &vcfg, to_host, &tt), MDYN_ERR_BAD_ARG);
    vcfg.first_id = 0; /* CANopen nodes are 1..127 */
    assert_int_equal(mdyn_vdrive_init(&d, mdyn_vdrive_find("cia402"), &sim, &vcfg, to_host, &tt), MDYN_ERR_BAD_ARG);
    vcfg.first_id = 31; /* MyActuator IDs 1..32 */
    assert_int_equal(mdyn_vdrive_init(&d, mdyn_vdrive_find("myactuator"), &sim, &vcfg, to_host, &tt), MDYN_ERR_BAD_ARG);
    vcfg.first_id = 253; /* Robstride 1..255, the host ID no motor's */
    assert_int_equal(mdyn_vdrive_init(&d, mdyn_vdrive_find("robstride"), &sim, &vcfg, to_host, &tt), MDYN_OK);
    vcfg.first_id = 254;
    assert_int_equal(mdyn_vdrive_init(&d, mdyn_vdrive_find("robstride"), &sim, &vcfg, to_host, &tt), MDYN_ERR_BAD_ARG);
    vcfg.first_id = 1;
    vcfg.master_id = 2;
    assert_int_equal(mdyn_vdrive_init(&d, mdyn_vdrive_find("robstride"), &sim, &vcfg, to_host, &tt), MDYN_ERR_BAD_ARG);
    vcfg.master_id = 0;
    vcfg.rated_torque = 0.0;
    assert_int_equal(mdyn_vdrive_init(&d, mdyn_vdrive_find("cia402"), &sim, &vcfg, to_host, &tt), MDYN_ERR_BAD_ARG);
    vcfg.rated_torque = 1.0;
    assert_int_equal(mdyn_vdrive_init(&d, NULL, &sim, &vcfg, to_host, &tt), MDYN_ERR_NULL);
    assert_int_equal(mdyn_vdrive_init(&d, table, &sim, &vcfg, NULL, &tt), MDYN_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mit_holds),
        cmocka_unit_test(test_damiao_holds),
        cmocka_unit_test(test_cia402_holds),
        cmocka_unit_test(test_odrive_holds),
        cmocka_unit_test(test_robstride_holds),
        cmocka_unit_test(test_myactuator_holds),
        cmocka_unit_test(test_damiao_fd_holds),
        cmocka_unit_test(test_damiao_registers),
        cmocka_unit_test(test_not_enabled_applies_nothing),
        cmocka_unit_test(test_power),
        cmocka_unit_test(test_drive_fault),
        cmocka_unit_test(test_odrive_watchdog),
        cmocka_unit_test(test_reply_id_and_duplicate),
        cmocka_unit_test(test_jump_temperature_torque_scale),
        cmocka_unit_test(test_table_and_init),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
