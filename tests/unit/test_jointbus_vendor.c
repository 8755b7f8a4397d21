/*
 * test_jointbus_vendor.c - Robstride / CyberGear and MyActuator RMD-X V3
 * joints on the joint bus, over the in-memory transport with simulated
 * motors (test_transport peers): configuration defaults and checks, ID
 * checks at init, extended-ID matching (a frame for another host or of a
 * host -> motor type is never decoded), SI conversions, bit-exact torque
 * and safe commands, the enable / disable sequences, faults and their
 * recovery, anomaly counters.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <math.h>
#include <string.h>
#include <stdlib.h>
#include <cmocka.h>

#include "mdyn/mdyn_jointbus.h"
#include "test_can_util.h"
#include "test_transport.h"
#include "test_real.h"

#define PI 3.14159265358979323846

#if MDYN_SCALAR_IS_DOUBLE
#define TOL 1e-9
#elif MDYN_SCALAR_IS_FLOAT
#define TOL 5e-5
#else
/* Q16.16: a decoded value within half a step, a conversion within another
 * (mdyn_can_joint.h); a few steps. */
#define TOL 5e-5
#endif

static void expect_near(double got, double want, double tol, const char *what)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("%s: got %.12g want %.12g (tol %g)\n", what, got, want, tol);
        fail();
    }
}

static mdyn_can_joint_config joint(uint32_t proto, uint32_t node)
{
    mdyn_can_joint_config c;
    assert_int_equal(mdyn_can_joint_config_default(&c, proto, node), MDYN_OK);
    return c;
}

/* Runs the bus' sequences for at most n steps of 1 ms (the simulated motors
 * answer as frames go out), until joint j reaches mode. */
static void run_until(mdyn_jointbus *bus, test_transport *tt, uint64_t *t, int j, uint32_t mode, int n)
{
    int k;
    for (k = 0; (k < n) && (bus->joint[j].mode != mode); ++k) {
        tt->now = *t;
        assert_true(mdyn_jointbus_service(bus, *t) >= 0);
        assert_true(mdyn_jointbus_poll(bus, 0, 16) >= 0);
        *t += 1000U;
    }
    assert_int_equal(bus->joint[j].mode, mode);
}

/* ------------------------------------------------------------ Robstride -- */

/* A simulated Robstride motor: answers enable, stop and operation control
 * with a feedback frame (motor mode after enable, reset mode after stop;
 * faults stay until a stop with byte 0 = 1). */
typedef struct rs_motor {
    const mdyn_mit_range *range;
    uint32_t id;
    uint32_t host;
    uint8_t mode;
    uint8_t faults;
    int clears;    /* stops with fault clear seen */
    int enables;   /* enables seen */
    double p, v;   /* reported, motor side */
    double t_last; /* the last operation command's torque */
} rs_motor;

static void rs_reply(rs_motor *m, test_transport *tt)
{
    mdyn_rs_feedback fb;
    mdyn_can_frame g;
    memset(&fb, 0, sizeof fb);
    fb.motor_id = (uint8_t)m->id;
    fb.host_id = (uint8_t)m->host;
    fb.mode = m->mode;
    fb.faults = m->faults;
    fb.temp_decidegc = 305;
    fb.p = TR(m->p);
    fb.v = TR(m->v);
    fb.t = TR(m->t_last);
    assert_int_equal(mdyn_robstride_encode_feedback(m->range, &fb, &g), MDYN_OK);
    test_transport_push(tt, &g);
}

static void rs_on_send(void *peer, const mdyn_can_frame *f, test_transport *tt)
{
    rs_motor *m = peer;
    uint32_t type = 0;
    uint32_t host = 0;
    uint32_t motor = 0;
    uint8_t b0 = 0;
    mdyn_mit_command c;
    if (mdyn_robstride_decode_request(f, &type, &host, &motor, &b0) == MDYN_OK) {
        if ((motor != m->id) || (host != m->host)) {
            return;
        }
        if (type == MDYN_RS_TYPE_ENABLE) {
            ++m->enables;
            if (m->faults == 0) {
                m->mode = MDYN_RS_MODE_RUN;
            }
        } else if (type == MDYN_RS_TYPE_STOP) {
            m->mode = MDYN_RS_MODE_RESET;
            if (b0 == 1) {
                m->faults = 0;
                ++m->clears;
            }
        }
        rs_reply(m, tt);
    } else if ((mdyn_robstride_decode_operation(m->range, f, &c, &motor) == MDYN_OK) && (motor == m->id)) {
        m->t_last = TD(c.t);
        rs_reply(m, tt);
    }
}

static void test_rs_config(void **state)
{
    static mdyn_jointbus bus;
    mdyn_can_joint_config c[2];
    (void)state;
    c[0] = joint(MDYN_CAN_PROTO_ROBSTRIDE, 0x7F);
    assert_int_equal(c[0].reply_id, 0);
    expect_near(TD(c[0].mit_range.t_max), 12, 0, "cybergear T by default");
    expect_near(TD(c[0].position_scale), 1, 0, "rad");
    assert_int_equal(mdyn_can_joint_config_check(&c[0]), MDYN_OK);
    c[0].node_id = 0;
    assert_int_equal(mdyn_can_joint_config_check(&c[0]), MDYN_ERR_CAN_BAD_CONFIG);
    c[0].node_id = 256;
    assert_int_equal(mdyn_can_joint_config_check(&c[0]), MDYN_ERR_CAN_BAD_CONFIG);
    c[0].node_id = 0x7F;
    c[0].reply_id = 0x7F; /* host ID = motor ID */
    assert_int_equal(mdyn_can_joint_config_check(&c[0]), MDYN_ERR_CAN_BAD_CONFIG);
    c[0].reply_id = 256;
    assert_int_equal(mdyn_can_joint_config_check(&c[0]), MDYN_ERR_CAN_BAD_CONFIG);
    c[0].reply_id = 0xFD;
    c[0].mit_range.kd_max = c[0].mit_range.kd_min;
    assert_int_equal(mdyn_can_joint_config_check(&c[0]), MDYN_ERR_CAN_BAD_CONFIG);
    c[0] = joint(MDYN_CAN_PROTO_ROBSTRIDE, 0x7F);
    /* two motors of one ID cannot be told apart, whatever the hosts */
    c[1] = joint(MDYN_CAN_PROTO_ROBSTRIDE, 0x7F);
    c[1].reply_id = 0xFD;
    assert_int_equal(mdyn_jointbus_init(&bus, c, 2, NULL), MDYN_ERR_CAN_BAD_CONFIG);
    c[1].node_id = 0x10;
    assert_int_equal(mdyn_jointbus_init(&bus, c, 2, NULL), MDYN_OK);
    /* extended IDs share nothing with the standard ones: an MIT motor 0x7F */
    c[1] = joint(MDYN_CAN_PROTO_MIT, 0x7F);
    assert_int_equal(mdyn_jointbus_init(&bus, c, 2, NULL), MDYN_OK);
}

/*
 * Motor 0x7F (rs03: P +-4 pi, V +-50, T +-60), host 0xFD, joint gear 2,
 * direction -1, offset 0.1 rad, torque limit 20 Nm.
 * Feedback 0x0280 7F FD: 80 00 | 7F FF | 40 00 | 01 31:
 *   p = 32768 * 8 pi / 65535 - 4 pi = 4 pi / 65535, v = 32767 * 100 / 65535 - 50 = -50 / 65535,
 *   t = 16384 * 120 / 65535 - 60 = -29.9995422
 *   q = -p / 2 - 0.1, qd = -v / 2, tau = -t * 2; temperature 305 -> 30 deg C.
 * Torque 3 Nm at the joint -> -1.5 Nm at the motor -> trunc(58.5 * 65535 / 120)
 * = trunc(31948.3125) = 31948 = 0x7CCC: ID 1 << 24 | 0x7CCC << 8 | 0x7F =
 * 0x017CCC7F, payload p = v = 0x7FFF, kp = kd = 0: 7F FF 7F FF 00 00 00 00.
 * Safe command with damping 2 Nm s/rad at the joint: kd = 2 / 2^2 = 0.5 at
 * the motor -> trunc(0.5 * 65535 / 100) = 327 = 0x0147, t = 0 -> 0x7FFF:
 * ID 0x017FFF7F, payload 7F FF 7F FF 00 00 01 47.
 */
static void test_rs_bus(void **state)
{
    static test_transport tt;
    static mdyn_jointbus bus;
    static const uint8_t fbb[8] = {0x80, 0x00, 0x7F, 0xFF, 0x40, 0x00, 0x01, 0x31};
    static const uint8_t wt[8] = {0x7F, 0xFF, 0x7F, 0xFF, 0x00, 0x00, 0x00, 0x00};
    static const uint8_t ws[8] = {0x7F, 0xFF, 0x7F, 0xFF, 0x00, 0x00, 0x01, 0x47};
    mdyn_can_joint_config c[1];
    mdyn_can_frame f;
    const double p = 4 * PI / 65535.0;
    const double v = -50.0 / 65535.0;
    const double t = 16384.0 * 120.0 / 65535.0 - 60.0;
    (void)state;
    test_transport_init(&tt);
    c[0] = joint(MDYN_CAN_PROTO_ROBSTRIDE, 0x7F);
    c[0].reply_id = 0xFD;
    c[0].mit_range = *mdyn_robstride_find_range("rs03");
    c[0].gear_ratio = TR(2.0);
    c[0].direction = -1;
    c[0].zero_offset = TR(0.1);
    c[0].torque_limit = TR(20.0);
    assert_int_equal(mdyn_jointbus_init(&bus, c, 1, &tt.iface), MDYN_OK);
    f = tc_frame(0x02807FFD, 8, fbb);
    f.flags = MDYN_CAN_FLAG_EXT;
    assert_int_equal(mdyn_jointbus_find(&bus, &f), 0);
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), 0);
    expect_near(TD(bus.joint[0].position), -p / 2 - 0.1, TOL, "q");
    expect_near(TD(bus.joint[0].velocity), -v / 2, TOL, "qd");
    expect_near(TD(bus.joint[0].torque), -t * 2, 2 * TOL, "tau");
    assert_int_equal(bus.joint[0].temperature[0], 30);
    assert_int_equal(bus.joint[0].drive_state, MDYN_RS_MODE_RUN);
    assert_int_equal(bus.joint[0].drive_error, 0);
    assert_int_equal(mdyn_jointbus_is_fresh(&bus, 0, 1000), 1);
    assert_int_equal(bus.counters.rx_decoded, 1);
    /* the same frame for another host, in a standard ID, as a host -> motor
     * type (enable from host 0x7F to motor 0xFD): never decoded */
    f.id = 0x02807F01;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_UNKNOWN_ID);
    f.id = 0x0300FD7F;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_UNKNOWN_ID);
    f.id = 0x7FD;
    f.flags = 0;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_UNKNOWN_ID);
    assert_int_equal(bus.counters.unknown_id, 3);
    /* ours, malformed: counted and dropped */
    f.id = 0x02807FFD;
    f.flags = MDYN_CAN_FLAG_EXT;
    f.len = 7;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(bus.counters.bad_length, 1);
    f.len = 8;
    f.flags = MDYN_CAN_FLAG_EXT | MDYN_CAN_FLAG_RTR;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_BAD_FRAME);
    f.flags = MDYN_CAN_FLAG_EXT | MDYN_CAN_FLAG_FD;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(bus.counters.bad_flags, 2);
    /* a get-ID reply (data = motor 0x7F, target 0xFE) is the joint's, not feedback */
    f.flags = MDYN_CAN_FLAG_EXT;
    f.id = 0x00007FFE;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_WRONG_MESSAGE);
    assert_int_equal(bus.counters.ignored, 1);
    assert_int_equal(bus.joint[0].rx_count, 1);
    /* commands */
    assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, TR(3.0)), MDYN_OK);
    tc_expect_frame(test_transport_sent(&tt, 0), 0x017CCC7F, MDYN_CAN_FLAG_EXT, 8, wt, "torque");
    assert_int_equal(mdyn_jointbus_send_safe(&bus, TR(2.0)), MDYN_OK);
    tc_expect_frame(test_transport_sent(&tt, 1), 0x017FFF7F, MDYN_CAN_FLAG_EXT, 8, ws, "safe");
    /* 100 Nm is clamped to the 20 Nm limit: -10 Nm at the motor, within T */
    assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, TR(100.0)), MDYN_OK);
    assert_int_equal(bus.counters.clamped_commands, 1);
    assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, tu_nan()), MDYN_ERR_NONFINITE_TAU);
    assert_int_equal(tt.n_sent, 3);
    /* set zero: type 6 from host 0xFD, byte 0 = 1 */
    {
        static const uint8_t one[8] = {1, 0, 0, 0, 0, 0, 0, 0};
        assert_int_equal(mdyn_jointbus_set_zero(&bus, 0), MDYN_OK);
        tc_expect_frame(test_transport_sent(&tt, 3), 0x0600FD7F, MDYN_CAN_FLAG_EXT, 8, one, "set zero");
    }
    assert_int_equal(mdyn_jointbus_request_feedback(&bus, 0), MDYN_ERR_BAD_ARG);
}

static void test_rs_sequence(void **state)
{
    static test_transport tt;
    static mdyn_jointbus bus;
    mdyn_can_joint_config c[1];
    rs_motor m;
    uint64_t t = 1000;
    mdyn_can_frame f;
    (void)state;
    test_transport_init(&tt);
    c[0] = joint(MDYN_CAN_PROTO_ROBSTRIDE, 0x7F);
    c[0].reply_id = 0xFD;
    c[0].torque_limit = TR(5.0);
    memset(&m, 0, sizeof m);
    m.range = &c[0].mit_range;
    m.id = 0x7F;
    m.host = 0xFD;
    m.p = 1.0;
    m.v = -2.0;
    test_transport_set_peer(&tt, rs_on_send, &m);
    assert_int_equal(mdyn_jointbus_init(&bus, c, 1, &tt.iface), MDYN_OK);
    /* enable: type 3 until the motor reports motor mode */
    assert_int_equal(mdyn_jointbus_enable(&bus, 0, t), MDYN_OK);
    run_until(&bus, &tt, &t, 0, MDYN_JOINT_ENABLED, 5);
    assert_int_equal(m.enables, 1);
    assert_int_equal(test_transport_sent(&tt, 0)->id, 0x0300FD7Fu);
    expect_near(TD(bus.joint[0].position), 1.0, 4 * PI / 65535.0, "q");
    /* torque out, feedback back with that torque */
    assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, TR(2.0)), MDYN_OK);
    assert_true(mdyn_jointbus_poll(&bus, 0, 16) == 1);
    /* two truncations: the command and the motor's feedback */
    expect_near(TD(bus.joint[0].torque), 2.0, 2 * 24.0 / 65535.0 + TOL, "tau echoed");
    /* the motor over-heats: fault bits while enabled -> fault */
    m.faults = MDYN_RS_FAULT_OVERTEMPERATURE;
    assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, TR(0.0)), MDYN_OK);
    assert_true(mdyn_jointbus_poll(&bus, 0, 16) == 1);
    assert_int_equal(bus.joint[0].mode, MDYN_JOINT_FAULT);
    assert_int_equal(bus.joint[0].drive_error, MDYN_RS_FAULT_OVERTEMPERATURE);
    assert_int_equal(bus.counters.drive_faults, 1);
    /* enable again: a stop with fault clear first, then enable */
    assert_int_equal(mdyn_jointbus_enable(&bus, 0, t), MDYN_OK);
    run_until(&bus, &tt, &t, 0, MDYN_JOINT_ENABLED, 5);
    assert_int_equal(m.clears, 1);
    assert_int_equal(bus.joint[0].drive_error, 0);
    /* a fault report (type 21, the manual's layout) while enabled -> fault */
    {
        static const uint8_t b[8] = {0x04, 0, 0, 0, 0, 0, 0, 0};
        f = tc_frame(0x1500FD7F, 8, b);
        f.flags = MDYN_CAN_FLAG_EXT;
        assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, t), 0);
        assert_int_equal(bus.joint[0].mode, MDYN_JOINT_FAULT);
        assert_int_equal(bus.joint[0].drive_error, 4);
    }
    /* disable: stop until reset mode */
    assert_int_equal(mdyn_jointbus_disable(&bus, 0, t), MDYN_OK);
    run_until(&bus, &tt, &t, 0, MDYN_JOINT_DISABLED, 5);
    assert_int_equal(test_transport_sent(&tt, tt.n_sent - 1)->id, 0x0400FD7Fu);
    /* a motor that never answers: the sequence times out, lost (not a fault:
     * not a frame came back) */
    test_transport_set_peer(&tt, NULL, NULL);
    assert_int_equal(mdyn_jointbus_enable(&bus, 0, t), MDYN_OK);
    bus.sequence_timeout_us = 50000U;
    {
        int k;
        for (k = 0; k < 100; ++k) {
            tt.now = t;
            (void)mdyn_jointbus_service(&bus, t);
            t += 1000U;
        }
    }
    assert_int_equal(bus.joint[0].mode, MDYN_JOINT_LOST);
    assert_int_equal(bus.counters.sequence_timeouts, 1);
}

/* ----------------------------------------------------------- MyActuator -- */

/* A simulated RMD-X: status 1 with its error flags, torque replies with
 * the commanded current, shutdown echoes, the multi-turn angle. */
typedef struct rmd {
    uint32_t id;
    uint16_t errors;
    int16_t angle_deg;
    int16_t speed_dps;
    int32_t angle_cdeg;
    int16_t iq_last;
    int n_status;
    int n_shutdown;
} rmd;

static void rmd_on_send(void *peer, const mdyn_can_frame *f, test_transport *tt)
{
    rmd *m = peer;
    uint32_t motor = 0;
    uint32_t cmd = 0;
    int16_t iq = 0;
    mdyn_myact_reply r;
    mdyn_can_frame g;
    if ((mdyn_myact_decode_request(f, &motor, &cmd, &iq) != MDYN_OK) || (motor != m->id)) {
        return;
    }
    memset(&r, 0, sizeof r);
    r.cmd = (uint8_t)cmd;
    r.temperature = 41;
    if (cmd == MDYN_MYACT_CMD_TORQUE) {
        m->iq_last = iq;
        r.iq = iq;
        r.speed_dps = m->speed_dps;
        r.angle_deg = m->angle_deg;
    } else if (cmd == MDYN_MYACT_CMD_STATUS1) {
        ++m->n_status;
        r.voltage = 480;
        r.errors = m->errors;
    } else if (cmd == MDYN_MYACT_CMD_MULTI_TURN_ANGLE) {
        r.angle_cdeg = m->angle_cdeg;
    } else if (cmd == MDYN_MYACT_CMD_SHUTDOWN) {
        ++m->n_shutdown;
    }
    assert_int_equal(mdyn_myact_encode_reply(m->id, &r, &g), MDYN_OK);
    test_transport_push(tt, &g);
}

static void test_myact_config(void **state)
{
    static mdyn_jointbus bus;
    mdyn_can_joint_config c[2];
    (void)state;
    c[0] = joint(MDYN_CAN_PROTO_MYACTUATOR, 1);
    assert_int_equal(c[0].position_per_turn, 36000);
    assert_int_equal(c[0].velocity_per_turn, 360);
    expect_near(TD(c[0].rated_torque), 1, 0, "torque constant (rated_torque) placeholder");
    assert_int_equal(mdyn_can_joint_config_check(&c[0]), MDYN_OK);
    c[0].node_id = 0;
    assert_int_equal(mdyn_can_joint_config_check(&c[0]), MDYN_ERR_CAN_BAD_CONFIG);
    c[0].node_id = 33;
    assert_int_equal(mdyn_can_joint_config_check(&c[0]), MDYN_ERR_CAN_BAD_CONFIG);
    c[0].node_id = 1;
    c[0].rated_torque = TR(0.0);
    assert_int_equal(mdyn_can_joint_config_check(&c[0]), MDYN_ERR_CAN_BAD_CONFIG);
    c[0].rated_torque = tu_nan();
    assert_int_equal(mdyn_can_joint_config_check(&c[0]), MDYN_ERR_CAN_BAD_CONFIG);
    c[0] = joint(MDYN_CAN_PROTO_MYACTUATOR, 1);
    c[1] = joint(MDYN_CAN_PROTO_MYACTUATOR, 1);
    assert_int_equal(mdyn_jointbus_init(&bus, c, 2, NULL), MDYN_ERR_CAN_BAD_CONFIG);
    c[1].node_id = 2;
    assert_int_equal(mdyn_jointbus_init(&bus, c, 2, NULL), MDYN_OK);
    /* a Damiao motor commanded on 0x141, the request ID of RMD 1 */
    c[1] = joint(MDYN_CAN_PROTO_MIT_DAMIAO, 0x141);
    c[1].reply_id = 0x11;
    assert_int_equal(mdyn_jointbus_init(&bus, c, 2, NULL), MDYN_ERR_CAN_BAD_CONFIG);
    /* an MIT reply ID on 0x241, the reply ID of RMD 1 */
    c[1] = joint(MDYN_CAN_PROTO_MIT, 5);
    c[1].reply_id = 0x241;
    assert_int_equal(mdyn_jointbus_init(&bus, c, 2, NULL), MDYN_ERR_CAN_BAD_CONFIG);
}

/*
 * Motor 1, torque constant 2.0 Nm/A, gear 1, direction +1, limit 10 Nm.
 * Torque reply A1 29 64 00 F4 01 2D 00 (see test_can_myactuator): iq 100 =
 * 1.00 A -> 2.0 Nm; 500 dps -> 500 pi / 180 = 8.72664626 rad/s; 45 deg
 * (4500 in 0.01 degree, 36000 per turn) -> pi / 4.
 * Torque 1.5 Nm -> 0.75 A -> iq 75 = 0x4B: A1 00 00 00 4B 00 00 00 on 0x141.
 * 100 Nm is clamped to 10 Nm -> 5 A -> iq 500 = 0x01F4.
 * Multi-turn angle 36000 (360.00 degrees) -> 2 pi.
 */
static void test_myact_bus(void **state)
{
    static test_transport tt;
    static mdyn_jointbus bus;
    static const uint8_t fb[8] = {0xA1, 0x29, 0x64, 0x00, 0xF4, 0x01, 0x2D, 0x00};
    static const uint8_t w1[8] = {0xA1, 0, 0, 0, 0x4B, 0x00, 0, 0};
    static const uint8_t w2[8] = {0xA1, 0, 0, 0, 0xF4, 0x01, 0, 0};
    static const uint8_t w0[8] = {0xA1, 0, 0, 0, 0, 0, 0, 0};
    static const uint8_t wa[8] = {0x92, 0, 0, 0, 0, 0, 0, 0};
    static const uint8_t an[8] = {0x92, 0, 0, 0, 0xA0, 0x8C, 0x00, 0x00};
    mdyn_can_joint_config c[1];
    mdyn_can_frame f;
    (void)state;
    test_transport_init(&tt);
    c[0] = joint(MDYN_CAN_PROTO_MYACTUATOR, 1);
    c[0].rated_torque = TR(2.0);
    c[0].torque_limit = TR(10.0);
    assert_int_equal(mdyn_jointbus_init(&bus, c, 1, &tt.iface), MDYN_OK);
    f = tc_frame(0x241, 8, fb);
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), 0);
    expect_near(TD(bus.joint[0].position), PI / 4, TOL, "q");
    expect_near(TD(bus.joint[0].velocity), 500 * PI / 180, TOL, "qd");
    expect_near(TD(bus.joint[0].torque), 2.0, TOL, "tau");
    assert_int_equal(bus.joint[0].temperature[0], 41);
    assert_int_equal(mdyn_jointbus_is_fresh(&bus, 0, 1000), 1);
    /* not ours: another motor's reply, the request ID, an extended ID */
    f.id = 0x242;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_UNKNOWN_ID);
    f.id = 0x141;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_UNKNOWN_ID);
    f.id = 0x241;
    f.flags = MDYN_CAN_FLAG_EXT;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_UNKNOWN_ID);
    /* ours, malformed: counted and dropped */
    f.flags = MDYN_CAN_FLAG_RTR;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(bus.counters.bad_flags, 1);
    f.flags = 0;
    f.len = 5;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(bus.counters.bad_length, 1);
    f.len = 8;
    f.data[0] = 0x30; /* a command this codec does not read */
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), MDYN_ERR_CAN_WRONG_MESSAGE);
    assert_int_equal(bus.counters.ignored, 1);
    assert_int_equal(bus.joint[0].rx_count, 1);
    /* commands */
    assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, TR(1.5)), MDYN_OK);
    tc_expect_frame(test_transport_sent(&tt, 0), 0x141, 0, 8, w1, "1.5 Nm");
    assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, TR(100.0)), MDYN_OK);
    tc_expect_frame(test_transport_sent(&tt, 1), 0x141, 0, 8, w2, "clamped to 10 Nm");
    assert_int_equal(bus.counters.clamped_commands, 1);
    assert_int_equal(mdyn_jointbus_send_safe(&bus, TR(2.0)), MDYN_OK);
    tc_expect_frame(test_transport_sent(&tt, 2), 0x141, 0, 8, w0, "safe: zero current");
    assert_int_equal(mdyn_jointbus_request_feedback(&bus, 0), MDYN_OK);
    tc_expect_frame(test_transport_sent(&tt, 3), 0x141, 0, 8, wa, "multi-turn angle request");
    f = tc_frame(0x241, 8, an);
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 2000), 0);
    expect_near(TD(bus.joint[0].position), 2 * PI, TOL, "multi-turn q");
    assert_int_equal(mdyn_jointbus_set_zero(&bus, 0), MDYN_ERR_BAD_ARG);
}

static void test_myact_sequence(void **state)
{
    static test_transport tt;
    static mdyn_jointbus bus;
    mdyn_can_joint_config c[1];
    rmd m;
    uint64_t t = 1000;
    (void)state;
    test_transport_init(&tt);
    c[0] = joint(MDYN_CAN_PROTO_MYACTUATOR, 7);
    c[0].rated_torque = TR(2.5);
    c[0].torque_limit = TR(10.0);
    c[0].direction = -1;
    memset(&m, 0, sizeof m);
    m.id = 7;
    m.angle_deg = -90;
    m.speed_dps = 10;
    test_transport_set_peer(&tt, rmd_on_send, &m);
    assert_int_equal(mdyn_jointbus_init(&bus, c, 1, &tt.iface), MDYN_OK);
    assert_int_equal(mdyn_jointbus_enable(&bus, 0, t), MDYN_OK);
    run_until(&bus, &tt, &t, 0, MDYN_JOINT_ENABLED, 5);
    assert_int_equal(m.n_status, 1);
    assert_int_equal(test_transport_sent(&tt, 0)->data[0], MDYN_MYACT_CMD_STATUS1);
    assert_int_equal(test_transport_sent(&tt, 1)->data[0], MDYN_MYACT_CMD_TORQUE);
    expect_near(TD(bus.joint[0].position), PI / 2, TOL, "q, direction -1");
    /* 2.5 Nm at the joint, direction -1: -1 A = iq -100 */
    assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, TR(2.5)), MDYN_OK);
    assert_int_equal(m.iq_last, -100);
    assert_true(mdyn_jointbus_poll(&bus, 0, 16) == 1);
    expect_near(TD(bus.joint[0].torque), 2.5, TOL, "tau echoed");
    /* disable: shutdown until its echo */
    assert_int_equal(mdyn_jointbus_disable(&bus, 0, t), MDYN_OK);
    run_until(&bus, &tt, &t, 0, MDYN_JOINT_DISABLED, 5);
    assert_int_equal(m.n_shutdown, 1);
    /* a motor with an error flag: enabling ends in fault */
    m.errors = 0x0004;
    assert_int_equal(mdyn_jointbus_enable(&bus, 0, t), MDYN_OK);
    run_until(&bus, &tt, &t, 0, MDYN_JOINT_FAULT, 5);
    assert_int_equal(bus.joint[0].drive_error, 4);
    assert_int_equal(bus.counters.drive_faults, 1);
    /* cleared: enabling again succeeds */
    m.errors = 0;
    assert_int_equal(mdyn_jointbus_enable(&bus, 0, t), MDYN_OK);
    run_until(&bus, &tt, &t, 0, MDYN_JOINT_ENABLED, 5);
}

/* Two RMDs on one bus: each answers its own requests. */
static void rmd_pair_on_send(void *peer, const mdyn_can_frame *f, test_transport *tt)
{
    rmd *m = peer;
    rmd_on_send(&m[0], f, tt);
    rmd_on_send(&m[1], f, tt);
}

/* A drive that faults while enabled: its torque replies carry no error, so
 * only the status reads of mdyn_jointbus_service (every status_interval_us,
 * 100 ms by default) can see it. Two RMDs: each read every 100 ms, one
 * joint per 50 ms. The error is seen at the next read of the joint, within
 * 100 ms (plus the 1 ms cycle); with status_interval_us = 0 never. */
static void test_myact_fault_while_enabled(void **state)
{
    static test_transport tt;
    static mdyn_jointbus bus;
    mdyn_can_joint_config c[2];
    rmd m[2];
    uint64_t t = 1000;
    uint64_t t_error;
    int reads;
    int k;
    (void)state;
    test_transport_init(&tt);
    c[0] = joint(MDYN_CAN_PROTO_MYACTUATOR, 1);
    c[1] = joint(MDYN_CAN_PROTO_MYACTUATOR, 2);
    memset(m, 0, sizeof m);
    m[0].id = 1;
    m[1].id = 2;
    test_transport_set_peer(&tt, rmd_pair_on_send, m);
    assert_int_equal(mdyn_jointbus_init(&bus, c, 2, &tt.iface), MDYN_OK);
    assert_int_equal(bus.status_interval_us, 100000);
    assert_int_equal(mdyn_jointbus_enable(&bus, -1, t), MDYN_OK);
    run_until(&bus, &tt, &t, 0, MDYN_JOINT_ENABLED, 5);
    run_until(&bus, &tt, &t, 1, MDYN_JOINT_ENABLED, 5);
    m[0].n_status = 0;
    m[1].n_status = 0;
    /* 1 s of 1 kHz cycles: 10 reads of each joint (+-1 for the phase) */
    for (k = 0; k < 1000; ++k) {
        tt.now = t;
        assert_int_equal(mdyn_jointbus_send_torques(&bus, (const mdyn_real[2]){TR(0.5), TR(0.5)}), MDYN_OK);
        assert_true(mdyn_jointbus_service(&bus, t) >= 0);
        assert_true(mdyn_jointbus_poll(&bus, 0, 16) >= 0);
        t += 1000U;
    }
    assert_true(abs(m[0].n_status - 10) <= 1);
    assert_true(abs(m[1].n_status - 10) <= 1);
    assert_int_equal(bus.joint[0].mode, MDYN_JOINT_ENABLED);
    /* joint 1's drive reports an over-current: FAULT within one interval */
    m[1].errors = 0x0004;
    t_error = t;
    for (k = 0; (k < 200) && (bus.joint[1].mode == (uint8_t)MDYN_JOINT_ENABLED); ++k) {
        tt.now = t;
        assert_int_equal(mdyn_jointbus_send_torques(&bus, (const mdyn_real[2]){TR(0.5), TR(0.5)}), MDYN_OK);
        assert_true(mdyn_jointbus_service(&bus, t) >= 0);
        assert_true(mdyn_jointbus_poll(&bus, 0, 16) >= 0);
        t += 1000U;
    }
    assert_int_equal(bus.joint[1].mode, MDYN_JOINT_FAULT);
    assert_true(t - t_error <= 101000U);
    assert_int_equal(bus.joint[1].drive_error, 4);
    assert_int_equal(bus.counters.drive_faults, 1);
    assert_int_equal(bus.joint[0].mode, MDYN_JOINT_ENABLED);
    /* reads off: joint 0's error goes unseen (the documented trade) */
    bus.status_interval_us = 0U;
    reads = m[0].n_status;
    m[0].errors = 0x0004;
    for (k = 0; k < 300; ++k) {
        tt.now = t;
        assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, TR(0.5)), MDYN_OK);
        assert_true(mdyn_jointbus_service(&bus, t) >= 0);
        assert_true(mdyn_jointbus_poll(&bus, 0, 16) >= 0);
        t += 1000U;
    }
    assert_int_equal(m[0].n_status, reads);
    assert_int_equal(bus.joint[0].mode, MDYN_JOINT_ENABLED);
}

/* A mixed bus: Robstride, MyActuator and MIT joints side by side, each
 * frame to its joint. */
static void test_mixed(void **state)
{
    static test_transport tt;
    static mdyn_jointbus bus;
    mdyn_can_joint_config c[3];
    rs_motor m;
    rmd a;
    mdyn_can_frame f;
    (void)state;
    test_transport_init(&tt);
    c[0] = joint(MDYN_CAN_PROTO_ROBSTRIDE, 1);
    c[1] = joint(MDYN_CAN_PROTO_MYACTUATOR, 1);
    c[2] = joint(MDYN_CAN_PROTO_MIT, 1);
    assert_int_equal(mdyn_jointbus_init(&bus, c, 3, &tt.iface), MDYN_OK);
    memset(&m, 0, sizeof m);
    m.range = &c[0].mit_range;
    m.id = 1;
    m.host = 0;
    rs_reply(&m, &tt);
    memset(&a, 0, sizeof a);
    a.id = 1;
    f = tc_frame(0x141, 8, (const uint8_t[8]){0xA1, 0, 0, 0, 0, 0, 0, 0});
    rmd_on_send(&a, &f, &tt);
    assert_int_equal(mdyn_jointbus_poll(&bus, 0, 16), 2);
    assert_int_equal(bus.joint[0].rx_count, 1);
    assert_int_equal(bus.joint[1].rx_count, 1);
    assert_int_equal(bus.joint[2].rx_count, 0);
    assert_int_equal(bus.counters.unknown_id, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rs_config),    cmocka_unit_test(test_rs_bus),
        cmocka_unit_test(test_rs_sequence),  cmocka_unit_test(test_myact_config),
        cmocka_unit_test(test_myact_bus),    cmocka_unit_test(test_myact_sequence),
        cmocka_unit_test(test_myact_fault_while_enabled), cmocka_unit_test(test_mixed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
