/*
 * test_jointbus.c - the joint bus over an in-memory transport: SI
 * conversions (gear, direction, offset, scaling), ID checks at init, ID
 * filtering (a foreign frame with a plausible payload is never decoded),
 * every anomaly counter, freshness and staleness, torque commands (bit-exact
 * frames, clamping, non-finite refusal, transmit failures), the enable and
 * disable sequences of each protocol against simulated drives.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <math.h>
#include <string.h>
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
/* Q16.16: measured at most 1.75e-5 (q of test_decode_mit: half a step from
 * the MIT decode, halved by the gear, plus the offset 0.1 held as
 * 6554 * 2^-16, 6.1e-6 off); about three steps. */
#define TOL 5e-5
#endif

static void expect_near(double got, double want, double tol, const char *what)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("%s: got %.12g want %.12g (tol %g)\n", what, got, want, tol);
        fail();
    }
}

/* Encoder increments per turn of the CiA 402 joints of these tests: the
 * default, a 16-bit encoder, in every build (exact counts per turn). */
#define CIA_COUNTS_PER_TURN 65536.0

static mdyn_can_joint_config joint(uint32_t proto, uint32_t node)
{
    mdyn_can_joint_config c;
    assert_int_equal(mdyn_can_joint_config_default(&c, proto, node), MDYN_OK);
    return c;
}

/* ------------------------------------------------------ conversions -- */

/* gear 2, direction -1, offset 0.1 rad, ODrive turns (2 pi rad per unit):
 *   q = -1 * 2pi * 0.5 / 2 - 0.1 = -pi/2 - 0.1; qd = -1 * 2pi * 1 / 2 = -pi;
 *   torque command 3 Nm -> raw = -1 * 3 / (2 * 1) = -1.5 Nm at the motor. */
static void test_conversions(void **state)
{
    mdyn_can_joint_config c = joint(MDYN_CAN_PROTO_ODRIVE, 1);
    mdyn_real x = MDYN_REAL_C(0.0);
    mdyn_real y = MDYN_REAL_C(0.0);
    int clamped = 7;
    int16_t pm = 0;
    (void)state;
    c.gear_ratio = MDYN_REAL_C(2.0);
    c.direction = -1;
    c.zero_offset = MDYN_REAL_C(0.1);
    c.torque_limit = MDYN_REAL_C(5.0);
    assert_int_equal(mdyn_can_joint_config_check(&c), MDYN_OK);
    assert_int_equal(mdyn_can_joint_position_to_si(&c, MDYN_REAL_C(0.5), &x), MDYN_OK);
    expect_near(TD(x), -PI / 2 - 0.1, TOL, "q");
    assert_int_equal(mdyn_can_joint_position_from_si(&c, x, &y), MDYN_OK);
    expect_near(TD(y), 0.5, TOL, "raw p back");
    assert_int_equal(mdyn_can_joint_velocity_to_si(&c, MDYN_REAL_C(1.0), &x), MDYN_OK);
    expect_near(TD(x), -PI, TOL, "qd");
    assert_int_equal(mdyn_can_joint_velocity_from_si(&c, x, &y), MDYN_OK);
    expect_near(TD(y), 1, TOL, "raw v back");
    assert_int_equal(mdyn_can_joint_torque_command(&c, MDYN_REAL_C(3.0), &x, &clamped), MDYN_OK);
    expect_near(TD(x), -1.5, TOL, "raw t");
    assert_int_equal(clamped, 0);
    assert_int_equal(mdyn_can_joint_torque_to_si(&c, x, &y), MDYN_OK);
    expect_near(TD(y), 3, TOL, "tau back");
    assert_int_equal(mdyn_can_joint_torque_command(&c, MDYN_REAL_C(100.0), &x, &clamped), MDYN_OK);
    expect_near(TD(x), -2.5, TOL, "clamped raw t");
    assert_int_equal(clamped, 1);
    assert_int_equal(mdyn_can_joint_torque_command(&c, tu_nan(), &x, NULL), MDYN_ERR_NONFINITE_TAU);
    assert_int_equal(mdyn_can_joint_position_to_si(&c, tu_inf(), &x), MDYN_ERR_NONFINITE_ARG);
    assert_int_equal(mdyn_can_joint_velocity_from_si(&c, tu_nan(), &x), MDYN_ERR_NONFINITE_ARG);
    assert_int_equal(mdyn_can_joint_torque_from_si(&c, tu_nan(), &x), MDYN_ERR_NONFINITE_ARG);
    assert_int_equal(mdyn_can_joint_torque_from_si(NULL, MDYN_REAL_C(1.0), &x), MDYN_ERR_NULL);
    /* Rounding to int16 per mille. */
    assert_int_equal(mdyn_can_round_i16(MDYN_REAL_C(249.5), &pm, &clamped), MDYN_OK);
    assert_int_equal(pm, 250);
    assert_int_equal(mdyn_can_round_i16(MDYN_REAL_C(-249.5), &pm, &clamped), MDYN_OK);
    assert_int_equal(pm, -250);
    assert_int_equal(mdyn_can_round_i16(MDYN_REAL_C(-0.4), &pm, &clamped), MDYN_OK);
    assert_int_equal(pm, 0);
    assert_int_equal(clamped, 0);
#if MDYN_SCALAR_IS_FIXED
    /* 40000 is beyond Q16.16 (its rail, refused as non-finite): saturate
     * from just above the int16 range instead. */
    assert_int_equal(mdyn_can_round_i16(TR(32767.5), &pm, &clamped), MDYN_OK);
    assert_int_equal(pm, 32767);
    assert_int_equal(clamped, 1);
    assert_int_equal(mdyn_can_round_i16(MDYN_REAL_LOWEST, &pm, &clamped), MDYN_OK);
    assert_int_equal(pm, -32767);
    assert_int_equal(clamped, 1);
    assert_int_equal(mdyn_can_round_i16(TR(32767.0), &pm, &clamped), MDYN_OK);
    assert_int_equal(pm, 32767);
    assert_int_equal(clamped, 0);
    assert_int_equal(mdyn_can_round_i16(TR(40000.0), &pm, &clamped), MDYN_ERR_NONFINITE_ARG);
#else
    assert_int_equal(mdyn_can_round_i16(TR(40000.0), &pm, &clamped), MDYN_OK);
    assert_int_equal(pm, 32767);
    assert_int_equal(clamped, 1);
    assert_int_equal(mdyn_can_round_i16(TR(-40000.0), &pm, &clamped), MDYN_OK);
    assert_int_equal(pm, -32767);
#endif
    assert_int_equal(mdyn_can_round_i16(tu_nan(), &pm, NULL), MDYN_ERR_NONFINITE_ARG);
    assert_int_equal(mdyn_can_round_i16(MDYN_REAL_C(1.0), NULL, NULL), MDYN_ERR_NULL);
}

/* A finite raw value whose SI value overflows the type is refused. */
static void test_conversion_overflow(void **state)
{
    mdyn_can_joint_config c = joint(MDYN_CAN_PROTO_ODRIVE, 1);
    mdyn_real x = MDYN_REAL_C(0.0);
    (void)state;
    c.gear_ratio = MDYN_REAL_C(2.0);
    c.direction = -1;
#if MDYN_SCALAR_IS_DOUBLE
    assert_int_equal(mdyn_can_joint_velocity_to_si(&c, 1e308, &x), MDYN_ERR_NONFINITE_RESULT);
#elif MDYN_SCALAR_IS_FLOAT
    assert_int_equal(mdyn_can_joint_velocity_to_si(&c, 1e38F, &x), MDYN_ERR_NONFINITE_RESULT);
#else
    /* -2 pi * 30000 saturates; the division by the gear (2) brings the rail
     * back to a finite -16384 (the true value is -94248 rad/s): the
     * saturation must still be reported, not a wrong finite value. */
    assert_int_equal(mdyn_can_joint_velocity_to_si(&c, MDYN_REAL_C(30000.0), &x),
                     MDYN_ERR_NONFINITE_RESULT);
    /* (30000 + 0.1) * 2 saturates before the division by 2 pi. */
    c.zero_offset = MDYN_REAL_C(0.1);
    assert_int_equal(mdyn_can_joint_position_from_si(&c, MDYN_REAL_C(30000.0), &x),
                     MDYN_ERR_NONFINITE_RESULT);
#endif
}

/* CiA 402 units: per mille of the rated torque, encoder increments. */
static void test_conversions_cia402(void **state)
{
    mdyn_can_joint_config c;
    mdyn_real x = MDYN_REAL_C(0.0);
    (void)state;
    /* CiA 402: rated torque 2 Nm -> 1 per mille = 0.002 Nm. 0.5 Nm -> 250. */
    c = joint(MDYN_CAN_PROTO_CIA402, 3);
    c.rated_torque = MDYN_REAL_C(2.0);
    assert_int_equal(mdyn_can_joint_torque_command(&c, MDYN_REAL_C(0.5), &x, NULL), MDYN_OK);
    expect_near(TD(x), 250, 1e-3, "per mille");
    assert_int_equal(mdyn_can_joint_torque_to_si(&c, MDYN_REAL_C(500.0), &x), MDYN_OK);
    expect_near(TD(x), 1, TOL, "per mille to Nm");
    /* 65536 increments per turn by default: 16384 increments = pi/2. */
    assert_int_equal(mdyn_can_joint_position_to_si(&c, MDYN_REAL_CE(CIA_COUNTS_PER_TURN / 4.0), &x), MDYN_OK);
    expect_near(TD(x), PI / 2, TOL, "increments");
}

static void test_config_checks(void **state)
{
    mdyn_can_joint_config c;
    (void)state;
    assert_int_equal(mdyn_can_joint_config_default(&c, 9, 1), MDYN_ERR_BAD_ARG);
    assert_int_equal(c.protocol, MDYN_CAN_PROTO_NONE);
    assert_int_equal(mdyn_can_joint_config_check(&c), MDYN_ERR_CAN_BAD_CONFIG);
    assert_int_equal(mdyn_can_joint_config_default(NULL, 1, 1), MDYN_ERR_NULL);
    assert_int_equal(mdyn_can_joint_config_check(NULL), MDYN_ERR_NULL);
#define BAD(proto, node, stmt)                                                                               \
    do {                                                                                                     \
        c = joint(proto, node);                                                                              \
        stmt;                                                                                                \
        assert_int_equal(mdyn_can_joint_config_check(&c), MDYN_ERR_CAN_BAD_CONFIG);                          \
    } while (0)
    BAD(MDYN_CAN_PROTO_MIT, 1, c.direction = 0);
    BAD(MDYN_CAN_PROTO_MIT, 1, c.gear_ratio = MDYN_REAL_C(0.0));
    BAD(MDYN_CAN_PROTO_MIT, 1, c.gear_ratio = tu_nan());
    BAD(MDYN_CAN_PROTO_MIT, 1, c.position_scale = MDYN_REAL_C(-1.0));
    BAD(MDYN_CAN_PROTO_MIT, 1, c.velocity_scale = MDYN_REAL_C(0.0));
    /* exactly one of scale and counts per turn */
    BAD(MDYN_CAN_PROTO_MIT, 1, c.position_per_turn = 4096U);
    BAD(MDYN_CAN_PROTO_ODRIVE, 1, c.velocity_per_turn = 1U);
    BAD(MDYN_CAN_PROTO_CIA402, 1, c.position_per_turn = 0U);
    BAD(MDYN_CAN_PROTO_CIA402, 1, c.velocity_per_turn = 0U);
    BAD(MDYN_CAN_PROTO_CIA402, 1, c.position_scale = MDYN_REAL_C(1.0));
    BAD(MDYN_CAN_PROTO_CIA402, 1, c.velocity_scale = MDYN_REAL_C(0.5));
#if MDYN_SCALAR_IS_FIXED
    /* a real scale below 1000 Q16.16 steps is still refused */
    BAD(MDYN_CAN_PROTO_CIA402, 1, (c.position_per_turn = 0U, c.position_scale = MDYN_REAL_C(0.01)));
#endif
    BAD(MDYN_CAN_PROTO_MIT, 1, c.torque_limit = MDYN_REAL_C(0.0));
    BAD(MDYN_CAN_PROTO_MIT, 1, c.zero_offset = tu_inf());
    BAD(MDYN_CAN_PROTO_MIT, 1, c.stale_after_us = 0);
    BAD(MDYN_CAN_PROTO_MIT, 0, (void)0);
    BAD(MDYN_CAN_PROTO_MIT, 256, (void)0);
    BAD(MDYN_CAN_PROTO_MIT, 1, c.reply_id = 0x800);
    BAD(MDYN_CAN_PROTO_MIT, 1, c.mit_range.t_max = c.mit_range.t_min);
    BAD(MDYN_CAN_PROTO_MIT_DAMIAO, 0x10, (void)0);
    BAD(MDYN_CAN_PROTO_MIT_DAMIAO, 0x800, (void)0);
    BAD(MDYN_CAN_PROTO_ODRIVE, 64, (void)0);
    BAD(MDYN_CAN_PROTO_CIA402, 0, (void)0);
    BAD(MDYN_CAN_PROTO_CIA402, 128, (void)0);
    BAD(MDYN_CAN_PROTO_CIA402, 1, c.rated_torque = MDYN_REAL_C(0.0));
    BAD(MDYN_CAN_PROTO_CIA402, 1, c.cia402_mode = 8);
#undef BAD
    c = joint(MDYN_CAN_PROTO_MIT_DAMIAO, 0x7F1);
    assert_int_equal(mdyn_can_joint_config_check(&c), MDYN_OK);
    c = joint(MDYN_CAN_PROTO_ODRIVE, 0);
    assert_int_equal(mdyn_can_joint_config_check(&c), MDYN_OK);
}

/* ------------------------------------------------------------- init -- */

static int init2(mdyn_can_joint_config a, mdyn_can_joint_config b)
{
    mdyn_can_joint_config j[2];
    mdyn_jointbus bus;
    j[0] = a;
    j[1] = b;
    return mdyn_jointbus_init(&bus, j, 2, NULL);
}

static mdyn_can_joint_config mit(uint32_t node, uint32_t reply)
{
    mdyn_can_joint_config c = joint(MDYN_CAN_PROTO_MIT, node);
    c.reply_id = (uint16_t)reply;
    return c;
}

static mdyn_can_joint_config damiao(uint32_t node, uint32_t reply)
{
    mdyn_can_joint_config c = joint(MDYN_CAN_PROTO_MIT_DAMIAO, node);
    c.reply_id = (uint16_t)reply;
    c.mit_range = *mdyn_mit_find_range(NULL, 0, "dm4310");
    return c;
}

static void test_init_checks(void **state)
{
    mdyn_jointbus bus;
    mdyn_can_joint_config j[MDYN_JOINTBUS_MAX_JOINTS + 1];
    int k;
    (void)state;
    for (k = 0; k <= MDYN_JOINTBUS_MAX_JOINTS; ++k) {
        j[k] = mit((uint32_t)k + 1, 0);
    }
    assert_int_equal(mdyn_jointbus_init(&bus, j, MDYN_JOINTBUS_MAX_JOINTS, NULL), MDYN_OK);
    assert_int_equal(mdyn_jointbus_init(&bus, j, MDYN_JOINTBUS_MAX_JOINTS + 1, NULL),
                     MDYN_ERR_TOO_MANY_JOINTS);
    assert_int_equal(mdyn_jointbus_init(&bus, j, 0, NULL), MDYN_ERR_TOO_MANY_JOINTS);
    assert_int_equal(mdyn_jointbus_init(NULL, j, 1, NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_jointbus_init(&bus, NULL, 1, NULL), MDYN_ERR_NULL);
    j[1].direction = 0;
    assert_int_equal(mdyn_jointbus_init(&bus, j, 2, NULL), MDYN_ERR_CAN_BAD_CONFIG);
    /* Shared MIT reply IDs: distinct motor IDs of one layout are fine. */
    assert_int_equal(init2(mit(1, 0), mit(2, 0)), MDYN_OK);
    assert_int_equal(init2(mit(1, 0), mit(1, 0x10)), MDYN_ERR_CAN_BAD_CONFIG); /* same command ID */
    assert_int_equal(init2(mit(1, 0x10), mit(2, 0x10)), MDYN_OK);
    assert_int_equal(init2(damiao(1, 0x10), damiao(2, 0x10)), MDYN_OK);
    assert_int_equal(init2(damiao(1, 0x10), damiao(0x11, 0x10)), MDYN_ERR_CAN_BAD_CONFIG); /* same nibble */
    assert_int_equal(init2(mit(1, 0x10), damiao(2, 0x10)), MDYN_ERR_CAN_BAD_CONFIG);       /* mixed layouts */
    assert_int_equal(init2(mit(1, 0x10), mit(0x10, 0x20)),
                     MDYN_ERR_CAN_BAD_CONFIG); /* reply = a command ID */
    /* ODrive blocks and CiA 402 IDs. */
    assert_int_equal(init2(joint(MDYN_CAN_PROTO_ODRIVE, 1), joint(MDYN_CAN_PROTO_ODRIVE, 1)),
                     MDYN_ERR_CAN_BAD_CONFIG);
    assert_int_equal(init2(joint(MDYN_CAN_PROTO_ODRIVE, 1), joint(MDYN_CAN_PROTO_ODRIVE, 2)), MDYN_OK);
    assert_int_equal(init2(joint(MDYN_CAN_PROTO_ODRIVE, 1), mit(0x21, 0x100)), MDYN_ERR_CAN_BAD_CONFIG);
    assert_int_equal(init2(joint(MDYN_CAN_PROTO_CIA402, 1), joint(MDYN_CAN_PROTO_CIA402, 2)), MDYN_OK);
    assert_int_equal(init2(joint(MDYN_CAN_PROTO_CIA402, 1), joint(MDYN_CAN_PROTO_CIA402, 1)),
                     MDYN_ERR_CAN_BAD_CONFIG);
    assert_int_equal(init2(joint(MDYN_CAN_PROTO_CIA402, 1), mit(0x181, 0x10)), MDYN_ERR_CAN_BAD_CONFIG);
    assert_int_equal(init2(joint(MDYN_CAN_PROTO_CIA402, 1), mit(0x20, 0x181)), MDYN_ERR_CAN_BAD_CONFIG);
    /* With CANopen on the bus, MIT replies must not come on NMT or SYNC. */
    assert_int_equal(init2(joint(MDYN_CAN_PROTO_CIA402, 1), mit(0x20, 0)), MDYN_ERR_CAN_BAD_CONFIG);
    assert_int_equal(init2(joint(MDYN_CAN_PROTO_CIA402, 1), mit(0x20, 0x80)), MDYN_ERR_CAN_BAD_CONFIG);
    assert_int_equal(init2(joint(MDYN_CAN_PROTO_CIA402, 1), mit(0x20, 0x7E0)), MDYN_OK);
}

/* ------------------------------------------------------- reception -- */

typedef struct rig {
    test_transport tt;
    mdyn_can_joint_config cfg[4];
    mdyn_jointbus bus;
} rig;

/* Joint 0: MIT original motor 1 on reply ID 0, gear 2, direction -1,
 * offset 0.1, limit 5 Nm. Joint 1: MIT original motor 2 on reply ID 0.
 * Joint 2: ODrive node 5. Joint 3: Damiao motor 3 replying on 0x13. */
static void rig_mixed(rig *r)
{
    test_transport_init(&r->tt);
    r->cfg[0] = mit(1, 0);
    r->cfg[0].gear_ratio = MDYN_REAL_C(2.0);
    r->cfg[0].direction = -1;
    r->cfg[0].zero_offset = MDYN_REAL_C(0.1);
    r->cfg[0].torque_limit = MDYN_REAL_C(5.0);
    r->cfg[1] = mit(2, 0);
    r->cfg[1].torque_limit = MDYN_REAL_C(100.0);
    r->cfg[2] = joint(MDYN_CAN_PROTO_ODRIVE, 5);
    r->cfg[2].torque_limit = MDYN_REAL_C(10.0);
    r->cfg[3] = damiao(3, 0x13);
    assert_int_equal(mdyn_jointbus_init(&r->bus, r->cfg, 4, &r->tt.iface), MDYN_OK);
}

/*
 * Joint 0 (gear 2, direction -1, offset 0.1) receives 01 | 80 00 | 80 | 08 | 00:
 *   p = 0.000190737773708705, v = 0.0158730158730123, t = 0.0043956043956044 (test_can_mit)
 *   q = -p / 2 - 0.1, qd = -v / 2, tau = -t * 2.
 */
static void test_decode_mit(void **state)
{
    static const uint8_t b[6] = {0x01, 0x80, 0x00, 0x80, 0x08, 0x00};
    rig r;
    mdyn_can_frame f = tc_frame(0, 6, b);
    (void)state;
    rig_mixed(&r);
    f.timestamp_us = 777;
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1000), 0);
    expect_near(TD(r.bus.joint[0].position), -0.000190737773708705 / 2 - 0.1, TOL, "q");
    expect_near(TD(r.bus.joint[0].velocity), -0.0158730158730123 / 2, TOL, "qd");
    expect_near(TD(r.bus.joint[0].torque), -0.0043956043956044 * 2, TOL, "tau");
    assert_int_equal(r.bus.joint[0].have,
                     MDYN_JOINT_HAVE_POSITION | MDYN_JOINT_HAVE_VELOCITY | MDYN_JOINT_HAVE_TORQUE);
    assert_int_equal(r.bus.joint[0].last_rx_us, 777); /* the frame's timestamp wins */
    assert_int_equal(r.bus.joint[0].feedback_count, 1);
    assert_int_equal(r.bus.joint[1].rx_count, 0);
    /* Motor 2 on the same reply ID; no timestamp: now_us is used. */
    f.data[0] = 2;
    f.timestamp_us = 0;
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1000), 1);
    assert_int_equal(r.bus.joint[1].last_rx_us, 1000);
    expect_near(TD(r.bus.joint[1].position), 0.000190737773708705, TOL, "q motor 2");
    assert_int_equal(r.bus.counters.rx_decoded, 2);
    /* Damiao on 0x13: motor nibble 3, state 1, temperatures. */
    {
        static const uint8_t d[8] = {0x13, 0x7F, 0xFF, 0x7F, 0xF7, 0xFF, 0x28, 0x2D};
        f = tc_frame(0x13, 8, d);
        assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 2000), 3);
        assert_int_equal(r.bus.joint[3].drive_state, 1);
        assert_int_equal(r.bus.joint[3].temperature[0], 40);
        assert_int_equal(r.bus.joint[3].temperature[1], 45);
        expect_near(TD(r.bus.joint[3].velocity), -0.0073260073260073, TOL, "Damiao qd");
    }
}

/* ODrive node 5: encoder estimates 0x0A9 (pos 1 turn, vel -0.5 turn/s ->
 * 2 pi rad, -pi rad/s), heartbeat 0x0A1. */
static void test_decode_odrive(void **state)
{
    static const uint8_t e[8] = {0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0xBF};
    static const uint8_t h[8] = {0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00};
    rig r;
    mdyn_can_frame f = tc_frame(0xA9, 8, e);
    (void)state;
    rig_mixed(&r);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 10), 2);
    expect_near(TD(r.bus.joint[2].position), 2 * PI, TOL, "q");
    expect_near(TD(r.bus.joint[2].velocity), -PI, TOL, "qd");
    assert_int_equal(r.bus.joint[2].have & MDYN_JOINT_HAVE_TORQUE, 0);
    f = tc_frame(0xA1, 8, h);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 20), 2);
    assert_int_equal(r.bus.joint[2].drive_state, 1);
    assert_int_equal(r.bus.joint[2].last_heartbeat_us, 20);
    assert_int_equal(r.bus.joint[2].last_feedback_us, 10); /* a heartbeat is not feedback */
    assert_int_equal(r.bus.joint[2].last_rx_us, 20);
}

/* A foreign frame with a plausible payload is never decoded. */
static void test_id_filtering(void **state)
{
    static const uint8_t mitp[6] = {0x01, 0x80, 0x00, 0x80, 0x08, 0x00};
    static const uint8_t e[8] = {0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0xBF};
    rig r;
    mdyn_can_frame f;
    mdyn_joint_state before[4];
    (void)state;
    rig_mixed(&r);
    memcpy(before, r.bus.joint, sizeof before);
    f = tc_frame(0x7F3, 6, mitp); /* a MIT reply layout with motor ID 1 on a foreign ID */
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 5), MDYN_ERR_CAN_UNKNOWN_ID);
    f = tc_frame(0x001, 6, mitp); /* motor 1's own command ID */
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 5), MDYN_ERR_CAN_UNKNOWN_ID);
    f = tc_frame(0x000, 6, mitp);
    f.data[0] = 9; /* the shared reply ID, an unconfigured motor */
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 5), MDYN_ERR_CAN_UNKNOWN_ID);
    f = tc_frame(0x129, 8, e); /* encoder estimates of ODrive node 9 */
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 5), MDYN_ERR_CAN_UNKNOWN_ID);
    f = tc_frame(0xA9, 8, e); /* node 5's ID, but extended */
    f.flags = MDYN_CAN_FLAG_EXT;
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 5), MDYN_ERR_CAN_UNKNOWN_ID);
    f = tc_frame(0x000, 6, mitp); /* reply ID 0 but extended */
    f.flags = MDYN_CAN_FLAG_EXT;
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 5), MDYN_ERR_CAN_UNKNOWN_ID);
    assert_int_equal(r.bus.counters.unknown_id, 6);
    assert_int_equal(r.bus.counters.rx_decoded, 0);
    assert_memory_equal(before, r.bus.joint, sizeof before);
    assert_int_equal(mdyn_jointbus_find(&r.bus, &f), MDYN_ERR_CAN_UNKNOWN_ID);
    assert_int_equal(mdyn_jointbus_find(NULL, &f), MDYN_ERR_NULL);
}

/* Every anomaly counter. */
static void test_counters(void **state)
{
    static const uint8_t mitp[8] = {0x01, 0x80, 0x00, 0x80, 0x08, 0x00, 0, 0};
    static const uint8_t nanp[8] = {0x00, 0x00, 0xC0, 0x7F, 0x00, 0x00, 0x00, 0x00};
    static const uint8_t hb[8] = {0, 0, 0, 0, 99, 0, 0, 0};
    rig r;
    mdyn_can_frame f;
    (void)state;
    rig_mixed(&r);
    f = tc_frame(0, 8, mitp); /* reply ID 0 expects DLC 6/7 */
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_BAD_FRAME);
    f = tc_frame(0, 0, NULL); /* no motor byte on a shared ID */
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(r.bus.counters.bad_length, 2);
    f = tc_frame(0, 6, mitp);
    f.flags = MDYN_CAN_FLAG_RTR;
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_BAD_FRAME);
    f = tc_frame(0xA1, 8, hb);
    f.flags = MDYN_CAN_FLAG_FD;
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(r.bus.counters.bad_flags, 2);
    f = tc_frame(0xA9, 8, nanp); /* NaN position */
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_BAD_VALUE);
    f = tc_frame(0xA1, 8, hb); /* axis state 99 */
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_BAD_VALUE);
    {
        static const uint8_t d[8] = {0x15, 0x7F, 0xFF, 0x7F, 0xF7, 0xFF, 0x28, 0x2D};
        f = tc_frame(0x13, 8, d); /* Damiao's dedicated ID, but motor nibble 5 */
        assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_BAD_VALUE);
    }
    assert_int_equal(r.bus.counters.bad_value, 3);
    f = tc_frame(0xAE, 4, nanp); /* a Set_Input_Torque to node 5 from another host */
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_WRONG_MESSAGE);
    f = tc_frame(0xA9, 0, NULL); /* someone's encoder request */
    f.flags = MDYN_CAN_FLAG_RTR;
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_WRONG_MESSAGE);
    assert_int_equal(r.bus.counters.ignored, 2);
    /* Error frames. */
    memset(&f, 0, sizeof f);
    f.flags = MDYN_CAN_FLAG_ERR;
    f.len = 8;
    f.id = MDYN_CAN_ERR_BUSOFF;
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_BUS_OFF);
    f.id = MDYN_CAN_ERR_CRTL;
    f.data[1] = MDYN_CAN_ERR_CRTL_RX_OVERFLOW;
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_RX_OVERRUN);
    f.data[1] = MDYN_CAN_ERR_CRTL_RX_PASSIVE;
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_ERROR_FRAME);
    f.id = 0x000; /* an error frame on ID 0 is never a reply */
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1), MDYN_ERR_CAN_ERROR_FRAME);
    assert_int_equal(r.bus.counters.error_frames, 4);
    assert_int_equal(r.bus.counters.bus_off, 1);
    assert_int_equal(r.bus.counters.rx_overruns, 1);
    assert_int_equal(r.bus.counters.rx_frames, 13);
    assert_int_equal(r.bus.counters.rx_decoded, 0);
    /* Through poll: a receive overrun code and a receive error. */
    test_transport_fail_receive(&r.tt, MDYN_ERR_CAN_RX_OVERRUN);
    f = tc_frame(0, 6, mitp);
    test_transport_push(&r.tt, &f);
    assert_int_equal(mdyn_jointbus_poll(&r.bus, 100, 10), 1);
    assert_int_equal(r.bus.counters.rx_overruns, 2);
    test_transport_fail_receive(&r.tt, MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(mdyn_jointbus_poll(&r.bus, 100, 10), MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(r.bus.counters.rx_errors, 1);
    assert_int_equal(mdyn_jointbus_handle_frame(NULL, &f, 1), MDYN_ERR_NULL);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, NULL, 1), MDYN_ERR_NULL);
}

/* poll waits only for the first frame and stops at max_frames. */
static void test_poll(void **state)
{
    static const uint8_t mitp[6] = {0x01, 0x80, 0x00, 0x80, 0x08, 0x00};
    rig r;
    mdyn_can_frame f = tc_frame(0, 6, mitp);
    int k;
    (void)state;
    rig_mixed(&r);
    for (k = 0; k < 5; ++k) {
        test_transport_push(&r.tt, &f);
    }
    r.tt.now = 4242;
    assert_int_equal(mdyn_jointbus_poll(&r.bus, 1000, 3), 3);
    assert_int_equal(r.tt.receive_calls, 3);
    assert_int_equal(test_transport_timeout(&r.tt, 0), 1000);
    assert_int_equal(test_transport_timeout(&r.tt, 1), 0);
    assert_int_equal(test_transport_timeout(&r.tt, 2), 0);
    assert_int_equal(r.bus.joint[0].last_rx_us, 4242);
    assert_int_equal(mdyn_jointbus_poll(&r.bus, 1000, 10), 2); /* then the queue is empty */
    assert_int_equal(test_transport_timeout(&r.tt, 3), 1000);
    assert_int_equal(mdyn_jointbus_poll(&r.bus, 1000, 0), 0);
    assert_int_equal(r.bus.joint[0].rx_count, 5);
    {
        mdyn_jointbus offline;
        assert_int_equal(mdyn_jointbus_init(&offline, r.cfg, 4, NULL), MDYN_OK);
        assert_int_equal(mdyn_jointbus_poll(&offline, 0, 1), MDYN_ERR_NULL);
        assert_int_equal(mdyn_jointbus_handle_frame(&offline, &f, 1), 0); /* decoding works offline */
        assert_int_equal(mdyn_jointbus_send_torque(&offline, 0, MDYN_REAL_C(1.0)), MDYN_ERR_NULL);
    }
}

static void test_staleness(void **state)
{
    static const uint8_t mitp[6] = {0x01, 0x80, 0x00, 0x80, 0x08, 0x00};
    rig r;
    mdyn_can_frame f = tc_frame(0, 6, mitp);
    (void)state;
    rig_mixed(&r);
    assert_int_equal(mdyn_jointbus_is_fresh(&r.bus, 0, 0), 0); /* never heard from */
    assert_int_equal(mdyn_jointbus_stale_mask(&r.bus, 0), 0xF);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1000), 0);
    assert_int_equal(mdyn_jointbus_is_fresh(&r.bus, 0, 1000), 1);
    assert_int_equal(mdyn_jointbus_is_fresh(&r.bus, 0, 51000), 1); /* exactly the deadline (50 ms) */
    assert_int_equal(mdyn_jointbus_is_fresh(&r.bus, 0, 51001), 0);
    assert_int_equal(mdyn_jointbus_is_fresh(&r.bus, 0, 500), 1); /* a clock behind the timestamp */
    assert_int_equal(mdyn_jointbus_stale_mask(&r.bus, 2000), 0xE);
    assert_int_equal(mdyn_jointbus_stale_mask(&r.bus, 60000), 0xF);
    assert_int_equal(mdyn_jointbus_stale_mask(NULL, 0), 0);
    assert_int_equal(mdyn_jointbus_is_fresh(&r.bus, 4, 0), MDYN_ERR_BAD_INDEX);
    assert_int_equal(mdyn_jointbus_is_fresh(&r.bus, -1, 0), MDYN_ERR_BAD_INDEX);
    assert_int_equal(mdyn_jointbus_is_fresh(NULL, 0, 0), MDYN_ERR_NULL);
    {
        mdyn_real q[4];
        mdyn_real qd[4];
        assert_int_equal(mdyn_jointbus_read(&r.bus, q, qd, NULL), MDYN_OK);
        expect_near(TD(q[0]), TD(r.bus.joint[0].position), 0, "read");
        assert_int_equal(mdyn_jointbus_read(NULL, q, qd, NULL), MDYN_ERR_NULL);
    }
}

/* CiA 402 freshness needs an operational heartbeat within its timeout.
 * TPDO1: statusword 0x0237 (operation enabled), position 123456 = 0x0001E240
 * increments. */
static void test_cia402_heartbeat(void **state)
{
    static const uint8_t t1[6] = {0x37, 0x02, 0x40, 0xE2, 0x01, 0x00};
    test_transport tt;
    mdyn_can_joint_config c = joint(MDYN_CAN_PROTO_CIA402, 3);
    mdyn_jointbus bus;
    mdyn_can_frame f;
    double q;
    double q_want = 123456.0 * 2 * PI / CIA_COUNTS_PER_TURN;
    (void)state;
    test_transport_init(&tt);
    assert_int_equal(mdyn_jointbus_init(&bus, &c, 1, &tt.iface), MDYN_OK);
    f = tc_frame(0x183, 6, t1);
    /* 123456 increments (beyond the +-32767 a Q16.16 real holds as a
     * count) convert in every build: the bus converts the int32 itself. */
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), 0);
    q = TD(bus.joint[0].position); /* checked last: the heartbeat does not depend on it */
    assert_int_equal(bus.joint[0].drive_state, MDYN_CIA402_STATE_OPERATION_ENABLED);
    assert_int_equal(mdyn_jointbus_is_fresh(&bus, 0, 1000), 0); /* no heartbeat yet */
    f = tc_frame(0x703, 1, (const uint8_t[]){0x7F});
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), 0);
    assert_int_equal(mdyn_jointbus_is_fresh(&bus, 0, 1000), 0); /* pre-operational */
    f.data[0] = 0x05;
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1000), 0);
    assert_int_equal(mdyn_jointbus_is_fresh(&bus, 0, 1000), 1);
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &(mdyn_can_frame){.id = 0x183, .len = 6}, 40000), 0);
    assert_int_equal(mdyn_jointbus_is_fresh(&bus, 0, 301000), 0); /* heartbeat 300 ms old + 1 us */
    /* EMCY */
    f = tc_frame(0x083, 8, (const uint8_t[]){0x10, 0x23, 0x01, 0, 0, 0, 0, 0});
    assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, 1), 0);
    assert_int_equal(bus.joint[0].emcy_code, 0x2310);
    assert_int_equal(bus.counters.emcy, 1);
    expect_near(q, q_want, 1e-9 * 123456 + TOL, "q");
}

/* --------------------------------------------------------- commands -- */

/*
 * send_torques on the mixed rig: tau = (-3, 3, 1.5, 0)
 *   joint 0: raw = -1 * -3 / 2 = 1.5 Nm; t = trunc(19.5 * 4095 / 36) =
 *     trunc(2218.125) = 2218 = 0x8AA -> 7F FF 7F F0 00 00 08 AA on ID 1
 *   joint 1: t = 3 -> 2388 = 0x954 -> 7F FF 7F F0 00 00 09 54 on ID 2
 *   joint 2: ODrive node 5 Set_Input_Torque 1.5 -> ID 0xAE, 00 00 C0 3F
 *   joint 3: Damiao DM4310 (T +-10): t = trunc(10 * 4095 / 20) = 2047
 *     -> 7F FF (p) 7F F0 (v = 0 over +-30: 2047) 00 00 07 FF on ID 3
 */
static void test_send_torques(void **state)
{
    static const uint8_t w0[8] = {0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x08, 0xAA};
    static const uint8_t w1[8] = {0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x09, 0x54};
    static const uint8_t w2[4] = {0x00, 0x00, 0xC0, 0x3F};
    static const uint8_t w3[8] = {0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF};
    rig r;
    const mdyn_real tau[4] = {MDYN_REAL_C(-3.0), MDYN_REAL_C(3.0), MDYN_REAL_C(1.5), MDYN_REAL_C(0.0)};
    mdyn_real bad[4] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
    (void)state;
    rig_mixed(&r);
    assert_int_equal(mdyn_jointbus_send_torques(&r.bus, tau), MDYN_OK);
    assert_int_equal(r.tt.n_sent, 4); /* no CiA 402 joint: no SYNC */
    tc_expect_frame(test_transport_sent(&r.tt, 0), 1, 0, 8, w0, "joint 0");
    tc_expect_frame(test_transport_sent(&r.tt, 1), 2, 0, 8, w1, "joint 1");
    tc_expect_frame(test_transport_sent(&r.tt, 2), 0xAE, 0, 4, w2, "joint 2");
    tc_expect_frame(test_transport_sent(&r.tt, 3), 3, 0, 8, w3, "joint 3");
    assert_int_equal(r.bus.counters.tx_frames, 4);
    assert_int_equal(r.bus.counters.clamped_commands, 0);
    /* A NaN anywhere: nothing at all is sent. */
    bad[2] = tu_nan();
    assert_int_equal(mdyn_jointbus_send_torques(&r.bus, bad), MDYN_ERR_NONFINITE_TAU);
    bad[2] = MDYN_REAL_C(0.0);
    bad[0] = tu_neg_inf();
    assert_int_equal(mdyn_jointbus_send_torques(&r.bus, bad), MDYN_ERR_NONFINITE_TAU);
    assert_int_equal(mdyn_jointbus_send_torque(&r.bus, 1, tu_nan()), MDYN_ERR_NONFINITE_TAU);
    assert_int_equal(r.tt.n_sent, 4);
    assert_int_equal(r.bus.counters.nonfinite_commands, 3);
    /* Clamping: joint 0 limit 5 Nm (raw 2.5); joint 1 limit 100 but T range 18. */
    bad[0] = MDYN_REAL_C(50.0);
    bad[1] = MDYN_REAL_C(50.0);
    bad[2] = MDYN_REAL_C(0.0);
    assert_int_equal(mdyn_jointbus_send_torques(&r.bus, bad), MDYN_OK);
    assert_int_equal(r.bus.counters.clamped_commands, 2);
    assert_int_equal(test_transport_sent(&r.tt, 5)->data[6] & 0x0F, 0x0F); /* joint 1 at T max: 0xFFF */
    assert_int_equal(test_transport_sent(&r.tt, 5)->data[7], 0xFF);
    /* A transmit failure is counted; the other joints still go out. */
    test_transport_fail_send(&r.tt, 2, MDYN_ERR_CAN_TX_FULL); /* the second send from now */
    assert_int_equal(mdyn_jointbus_send_torques(&r.bus, tau), MDYN_ERR_CAN_TX_FULL);
    assert_int_equal(r.bus.counters.tx_failures, 1);
    assert_int_equal(r.tt.n_sent, 8 + 3);
    assert_int_equal(mdyn_jointbus_send_torque(&r.bus, 4, MDYN_REAL_C(0.0)), MDYN_ERR_BAD_INDEX);
    assert_int_equal(mdyn_jointbus_send_torque(NULL, 0, MDYN_REAL_C(0.0)), MDYN_ERR_NULL);
    assert_int_equal(mdyn_jointbus_send_torques(&r.bus, NULL), MDYN_ERR_NULL);
}

/*
 * The hold command (the drive's own PD), bit for bit over the default MIT
 * range (p +-12.5 in 16 bits, v +-65, kp 0..500, kd 0..5, t +-18 in 12 bits:
 * u = trunc((x - min) (2^bits - 1) / (max - min))):
 *   joint 1 (gear 1): q 0.5, qd 0, kp 101, kd 2.1, tau 3 -> p 34078.2,
 *     v 2047.5 (0 in +-65), kp 827.19, kd 1719.9, t 2388.75: 85 1E | 7F F | 3 3B | 6B 7 | 9 54;
 *   joint 0 (gear 2, direction -1, offset 0.1): q 0.4 -> p = -(0.4 + 0.1) 2
 *     = -1 (30146.1), qd 0.2 -> v -0.4 (2034.92), kp 101 / 2^2 = 25.25
 *     (206.7975), kd 2.1 / 4 = 0.525 (429.975), tau 3.1 -> t -1.55
 *     (1871.1875): 75 C2 | 7F 2 | 0 CE | 1A D | 7 4F;
 *   a joint with torque scale 1.25 (gear 1): kp 101 / 1.25 = 80.8 (661.752),
 *     kd 1.68 (1375.92), tau 3 -> t 2.4 (2320.5): 85 1E 7F F2 95 55 F9 10.
 */
static void test_send_hold(void **state)
{
    static const uint8_t w1[8] = {0x85, 0x1E, 0x7F, 0xF3, 0x3B, 0x6B, 0x79, 0x54};
    static const uint8_t w0[8] = {0x75, 0xC2, 0x7F, 0x20, 0xCE, 0x1A, 0xD7, 0x4F};
    static const uint8_t ws[8] = {0x85, 0x1E, 0x7F, 0xF2, 0x95, 0x55, 0xF9, 0x10};
    static mdyn_jointbus one;
    static test_transport tt1;
    mdyn_can_joint_config c1[1];
    rig r;
    mdyn_joint_hold h = {MDYN_REAL_C(0.5), MDYN_REAL_C(0.0), MDYN_REAL_C(101.0), MDYN_REAL_C(2.1), MDYN_REAL_C(3.0)};
    (void)state;
    rig_mixed(&r);
    assert_int_equal(mdyn_jointbus_has_hold(&r.bus, 0), 1);
    assert_int_equal(mdyn_jointbus_has_hold(&r.bus, 1), 1);
    assert_int_equal(mdyn_jointbus_has_hold(&r.bus, 2), 0); /* ODrive */
    assert_int_equal(mdyn_jointbus_has_hold(&r.bus, 3), 1); /* Damiao */
    assert_int_equal(mdyn_jointbus_has_hold(&r.bus, 4), 0);
    assert_int_equal(mdyn_jointbus_has_hold(NULL, 0), 0);
    assert_int_equal(mdyn_jointbus_send_hold(&r.bus, 1, &h), MDYN_OK);
    tc_expect_frame(test_transport_sent(&r.tt, 0), 2, 0, 8, w1, "joint 1 hold");
    h.q = MDYN_REAL_C(0.4);
    h.qd = MDYN_REAL_C(0.2);
    h.tau = MDYN_REAL_C(3.1);
    assert_int_equal(mdyn_jointbus_send_hold(&r.bus, 0, &h), MDYN_OK);
    tc_expect_frame(test_transport_sent(&r.tt, 1), 1, 0, 8, w0, "joint 0 hold (gear 2, direction -1, offset)");
    assert_int_equal(r.bus.counters.clamped_commands, 0);
    /* over joint 0's 5 N m limit: the feed-forward clamped, counted */
    h.tau = MDYN_REAL_C(50.0);
    assert_int_equal(mdyn_jointbus_send_hold(&r.bus, 0, &h), MDYN_OK);
    assert_int_equal(r.bus.counters.clamped_commands, 1);
    /* refused, nothing sent: no drive-side PD, not finite, negative gains */
    assert_int_equal(mdyn_jointbus_send_hold(&r.bus, 2, &h), MDYN_ERR_UNSUPPORTED);
    h.tau = MDYN_REAL_C(0.0);
    h.kd = tu_nan();
    assert_int_equal(mdyn_jointbus_send_hold(&r.bus, 1, &h), MDYN_ERR_NONFINITE_TAU);
    assert_int_equal(r.bus.counters.nonfinite_commands, 1);
    h.kd = MDYN_REAL_C(-1.0);
    assert_int_equal(mdyn_jointbus_send_hold(&r.bus, 1, &h), MDYN_ERR_BAD_ARG);
    assert_int_equal(r.tt.n_sent, 3);
    assert_int_equal(mdyn_jointbus_send_hold(&r.bus, 4, &h), MDYN_ERR_BAD_INDEX);
    assert_int_equal(mdyn_jointbus_send_hold(NULL, 0, &h), MDYN_ERR_NULL);
    assert_int_equal(mdyn_jointbus_send_hold(&r.bus, 0, NULL), MDYN_ERR_NULL);
    /* the torque scale divides the gains and the feed-forward */
    test_transport_init(&tt1);
    c1[0] = mit(2, 0);
    c1[0].torque_scale = MDYN_REAL_C(1.25);
    c1[0].torque_limit = MDYN_REAL_C(100.0);
    assert_int_equal(mdyn_jointbus_init(&one, c1, 1, &tt1.iface), MDYN_OK);
    h.q = MDYN_REAL_C(0.5);
    h.qd = MDYN_REAL_C(0.0);
    h.kd = MDYN_REAL_C(2.1);
    h.tau = MDYN_REAL_C(3.0);
    assert_int_equal(mdyn_jointbus_send_hold(&one, 0, &h), MDYN_OK);
    tc_expect_frame(test_transport_sent(&tt1, 0), 2, 0, 8, ws, "torque scale 1.25");
}

/* The safe command: pure damping on the MIT joints (kd = damping / g^2 at
 * the motor, everything else zero), zero torque on the others, SYNC after a
 * CiA 402 joint; with damping 0 the same frames as zero torques. */
static void test_send_safe(void **state)
{
    rig r;
    rig zero;
    const mdyn_real zeros[4] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
    mdyn_mit_command cmd;
    int k;
    (void)state;
    rig_mixed(&r);
    assert_int_equal(mdyn_jointbus_send_safe(&r.bus, MDYN_REAL_C(2.0)), MDYN_OK);
    assert_int_equal(r.tt.n_sent, 4); /* no CiA 402 joint: no SYNC */
    /* Joint 0: gear 2, so kd 2 / 4 = 0.5 at the motor (kd quantum 5/4095). */
    assert_int_equal(mdyn_mit_decode_command(&r.cfg[0].mit_range, test_transport_sent(&r.tt, 0), &cmd), MDYN_OK);
    expect_near(TD(cmd.kd), 0.5, 5.0 / 4095.0, "joint 0 kd");
    expect_near(TD(cmd.kp), 0.0, 500.0 / 4095.0, "joint 0 kp");
    expect_near(TD(cmd.t), 0.0, 2.0 * TD(r.cfg[0].mit_range.t_max) / 4095.0, "joint 0 t");
    /* Joint 1: gear 1, kd 2. */
    assert_int_equal(mdyn_mit_decode_command(&r.cfg[1].mit_range, test_transport_sent(&r.tt, 1), &cmd), MDYN_OK);
    expect_near(TD(cmd.kd), 2.0, 5.0 / 4095.0, "joint 1 kd");
    /* Joint 2 (ODrive): Set_Input_Torque(0). Joint 3 (Damiao MIT): damping too. */
    assert_int_equal(test_transport_sent(&r.tt, 2)->id, 0xAEu);
    for (k = 0; k < 4; ++k) {
        assert_int_equal(test_transport_sent(&r.tt, 2)->data[k], 0);
    }
    assert_int_equal(mdyn_mit_decode_command(&r.cfg[3].mit_range, test_transport_sent(&r.tt, 3), &cmd), MDYN_OK);
    expect_near(TD(cmd.kd), 2.0, 5.0 / 4095.0, "joint 3 kd");
    assert_int_equal(r.bus.counters.tx_frames, 4);
    /* Damping 0: exactly the frames of zero torques. */
    rig_mixed(&zero);
    assert_int_equal(mdyn_jointbus_send_torques(&zero.bus, zeros), MDYN_OK);
    assert_int_equal(mdyn_jointbus_send_safe(&r.bus, MDYN_REAL_C(0.0)), MDYN_OK);
    for (k = 0; k < 4; ++k) {
        const mdyn_can_frame *want = test_transport_sent(&zero.tt, k);
        tc_expect_frame(test_transport_sent(&r.tt, 4 + k), want->id, want->flags, want->len, want->data, "damping 0");
    }
    /* Refused: nothing sent. */
    assert_int_equal(mdyn_jointbus_send_safe(&r.bus, MDYN_REAL_C(-1.0)), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_jointbus_send_safe(&r.bus, tu_nan()), MDYN_ERR_BAD_ARG);
    assert_int_equal(r.tt.n_sent, 8);
    assert_int_equal(mdyn_jointbus_send_safe(NULL, MDYN_REAL_C(0.0)), MDYN_ERR_NULL);
    /* A failed send is counted and returned; the others still go out. */
    test_transport_fail_send(&r.tt, 1, MDYN_ERR_CAN_TX_FULL);
    assert_int_equal(mdyn_jointbus_send_safe(&r.bus, MDYN_REAL_C(1.0)), MDYN_ERR_CAN_TX_FULL);
    assert_int_equal(r.tt.n_sent, 11);
    assert_int_equal(r.bus.counters.tx_failures, 1);
    /* The clock: the transport's, or the fallback without one. */
    r.tt.now = 12345u;
    assert_int_equal(mdyn_jointbus_now_us(&r.bus, 7u), 12345u);
    assert_int_equal(mdyn_jointbus_now_us(NULL, 7u), 7u);
}

/* CiA 402 with the safe command: zero torque, then SYNC. */
static void test_send_safe_cia402(void **state)
{
    test_transport tt;
    mdyn_can_joint_config c = joint(MDYN_CAN_PROTO_CIA402, 3);
    mdyn_jointbus bus;
    (void)state;
    c.rated_torque = MDYN_REAL_C(2.0);
    test_transport_init(&tt);
    assert_int_equal(mdyn_jointbus_init(&bus, &c, 1, &tt.iface), MDYN_OK);
    assert_int_equal(mdyn_jointbus_send_safe(&bus, MDYN_REAL_C(1.0)), MDYN_OK);
    assert_int_equal(tt.n_sent, 2);
    assert_int_equal(test_transport_sent(&tt, 0)->id, 0x203u);
    assert_int_equal(test_transport_sent(&tt, 0)->data[2], 0); /* torque 0 */
    assert_int_equal(test_transport_sent(&tt, 0)->data[3], 0);
    assert_int_equal(test_transport_sent(&tt, 1)->id, 0x080u);
    /* Without a transport nothing can go out: an error, not silence. */
    assert_int_equal(mdyn_jointbus_init(&bus, &c, 1, NULL), MDYN_OK);
    assert_int_equal(mdyn_jointbus_send_safe(&bus, MDYN_REAL_C(0.0)), MDYN_ERR_NULL);
}

/* CiA 402: rated 2 Nm, tau 0.5 Nm -> 0.5 / 0.002 = 250 per mille = 0x00FA;
 * before enable the controlword is 0 (disable voltage). RPDO1 0x203:
 * cw 00 00 | torque FA 00 | mode 0A, then SYNC (0x080, DLC 0). */
static void test_send_cia402(void **state)
{
    static const uint8_t w[5] = {0x00, 0x00, 0xFA, 0x00, 0x0A};
    test_transport tt;
    mdyn_can_joint_config c = joint(MDYN_CAN_PROTO_CIA402, 3);
    mdyn_jointbus bus;
    const mdyn_real tau[1] = {MDYN_REAL_C(0.5)};
    (void)state;
    c.rated_torque = MDYN_REAL_C(2.0);
    test_transport_init(&tt);
    assert_int_equal(mdyn_jointbus_init(&bus, &c, 1, &tt.iface), MDYN_OK);
    assert_int_equal(mdyn_jointbus_send_torques(&bus, tau), MDYN_OK);
    assert_int_equal(tt.n_sent, 2);
    tc_expect_frame(test_transport_sent(&tt, 0), 0x203, 0, 5, w, "RPDO");
    tc_expect_frame(test_transport_sent(&tt, 1), 0x080, 0, 0, NULL, "SYNC");
    bus.use_sync = 0;
    assert_int_equal(mdyn_jointbus_send_torques(&bus, tau), MDYN_OK);
    assert_int_equal(tt.n_sent, 3);
}

static void test_set_zero_request(void **state)
{
    static const uint8_t z[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE};
    rig r;
    (void)state;
    rig_mixed(&r);
    assert_int_equal(mdyn_jointbus_set_zero(&r.bus, 1), MDYN_OK);
    tc_expect_frame(test_transport_sent(&r.tt, 0), 2, 0, 8, z, "set zero");
    assert_int_equal(mdyn_jointbus_set_zero(&r.bus, 2), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_jointbus_request_feedback(&r.bus, 2), MDYN_OK);
    tc_expect_frame(test_transport_sent(&r.tt, 1), 0xA9, MDYN_CAN_FLAG_RTR, 0, NULL, "request");
    assert_int_equal(mdyn_jointbus_request_feedback(&r.bus, 0), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_jointbus_set_zero(&r.bus, 9), MDYN_ERR_BAD_INDEX);
    assert_int_equal(mdyn_jointbus_request_feedback(NULL, 0), MDYN_ERR_NULL);
}

/* -------------------------------------------------------- sequences -- */

static mdyn_can_frame mit_reply(uint32_t reply_id, uint8_t b0)
{
    static const uint8_t b[6] = {0x00, 0x80, 0x00, 0x80, 0x08, 0x00};
    mdyn_can_frame f = tc_frame(reply_id, 6, b);
    f.data[0] = b0;
    return f;
}

static mdyn_can_frame damiao_reply(uint32_t reply_id, uint8_t b0)
{
    static const uint8_t b[8] = {0x00, 0x7F, 0xFF, 0x7F, 0xF7, 0xFF, 0x28, 0x2D};
    mdyn_can_frame f = tc_frame(reply_id, 8, b);
    f.data[0] = b0;
    return f;
}

static void test_sequence_mit(void **state)
{
    static const uint8_t fc[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC};
    static const uint8_t fd[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD};
    rig r;
    mdyn_can_frame f;
    (void)state;
    rig_mixed(&r);
    /* Joint 0: enable, FC goes out, the reply completes it. */
    assert_int_equal(mdyn_jointbus_enable(&r.bus, 0, 1000), MDYN_OK);
    assert_int_equal(r.bus.joint[0].mode, MDYN_JOINT_ENABLING);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 1000), 1);
    assert_int_equal(r.tt.n_sent, 1);
    tc_expect_frame(test_transport_sent(&r.tt, 0), 1, 0, 8, fc, "enter");
    assert_int_equal(mdyn_jointbus_service(&r.bus, 1500), 1); /* not yet due again */
    assert_int_equal(r.tt.n_sent, 1);
    f = mit_reply(0, 1);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1600), 0);
    assert_int_equal(r.bus.joint[0].mode, MDYN_JOINT_ENABLED);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 2000), 0);
    /* Disable: FD, then the reply. */
    assert_int_equal(mdyn_jointbus_disable(&r.bus, 0, 3000), MDYN_OK);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 3000), 1);
    tc_expect_frame(test_transport_sent(&r.tt, 1), 1, 0, 8, fd, "exit");
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 3100), 0);
    assert_int_equal(r.bus.joint[0].mode, MDYN_JOINT_DISABLED);
    /* Joint 1 never answers: resent every 20 ms, lost after 1 s (not a
     * drive fault: nothing answered). */
    assert_int_equal(mdyn_jointbus_enable(&r.bus, 1, 10000), MDYN_OK);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 10000), 1);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 29999), 1);
    assert_int_equal(r.tt.n_sent, 3);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 30000), 1);
    assert_int_equal(r.tt.n_sent, 4);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 1010001), 0);
    assert_int_equal(r.bus.joint[1].mode, MDYN_JOINT_LOST);
    assert_int_equal(r.bus.counters.sequence_timeouts, 1);
    assert_int_equal(r.bus.counters.drive_faults, 0);
    assert_int_equal(r.bus.counters.lost, 1);
    /* Damiao joint 3: state 0 keeps it enabling, state 1 enables, error 8 faults. */
    assert_int_equal(mdyn_jointbus_enable(&r.bus, 3, 20000), MDYN_OK);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 20000), 1);
    f = damiao_reply(0x13, 0x03);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 20100), 3);
    assert_int_equal(r.bus.joint[3].mode, MDYN_JOINT_ENABLING);
    f = damiao_reply(0x13, 0x13);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 20200), 3);
    assert_int_equal(r.bus.joint[3].mode, MDYN_JOINT_ENABLED);
    f = damiao_reply(0x13, 0x83);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 20300), 3);
    assert_int_equal(r.bus.joint[3].mode, MDYN_JOINT_FAULT);
    assert_int_equal(r.bus.joint[3].drive_error, 8);
    assert_int_equal(r.bus.counters.drive_faults, 1);
    /* Enable all: every joint not enabled starts again; the faulted Damiao
     * joint first has its error cleared (FF..FB), then FC. */
    assert_int_equal(mdyn_jointbus_enable(&r.bus, -1, 30000), MDYN_OK);
    assert_int_equal(r.bus.joint[3].mode, MDYN_JOINT_ENABLING);
    assert_int_equal(r.bus.joint[1].mode, MDYN_JOINT_ENABLING);
    {
        static const uint8_t fb[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFB};
        const int before = r.tt.n_sent;
        int k;
        int found_fb = -1;
        int found_fc = -1;
        (void)mdyn_jointbus_service(&r.bus, 30000);
        for (k = before; k < r.tt.n_sent; ++k) {
            const mdyn_can_frame *s3 = test_transport_sent(&r.tt, k);
            if ((s3->id == 0x03u) && (s3->data[7] == 0xFBu)) found_fb = k;
            if ((s3->id == 0x03u) && (s3->data[7] == 0xFCu)) found_fc = k;
        }
        assert_true(found_fb >= 0);
        assert_true(found_fc > found_fb);
        tc_expect_frame(test_transport_sent(&r.tt, found_fb), 3, 0, 8, fb, "clear error");
        /* a joint that was lost (not faulted) gets no clear-error frame */
        for (k = before; k < r.tt.n_sent; ++k) {
            const mdyn_can_frame *s1 = test_transport_sent(&r.tt, k);
            assert_false((s1->id == 0x02u) && (s1->data[7] == 0xFBu));
        }
    }
    assert_int_equal(mdyn_jointbus_enable(&r.bus, 4, 0), MDYN_ERR_BAD_INDEX);
    assert_int_equal(mdyn_jointbus_disable(&r.bus, -2, 0), MDYN_ERR_BAD_INDEX);
    assert_int_equal(mdyn_jointbus_enable(NULL, 0, 0), MDYN_ERR_NULL);
    assert_int_equal(mdyn_jointbus_service(NULL, 0), MDYN_ERR_NULL);
}

/* An enabled joint whose feedback stops becomes LOST one microsecond after
 * its stale_after_us (50 ms by default); heard again it stays LOST (an MIT
 * motor that lost power answers out of motor mode) until enabled again. */
static void test_lost_when_stale(void **state)
{
    rig r;
    mdyn_can_frame f;
    (void)state;
    rig_mixed(&r);
    assert_int_equal(mdyn_jointbus_enable(&r.bus, 0, 1000), MDYN_OK);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 1000), 1);
    f = mit_reply(0, 1);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1600), 0);
    assert_int_equal(r.bus.joint[0].mode, MDYN_JOINT_ENABLED);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 1600 + 50000), 0);
    assert_int_equal(r.bus.joint[0].mode, MDYN_JOINT_ENABLED);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 1600 + 50001), 0);
    assert_int_equal(r.bus.joint[0].mode, MDYN_JOINT_LOST);
    assert_int_equal(r.bus.counters.lost, 1);
    assert_int_equal(r.bus.counters.drive_faults, 0);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 60000), 0);
    assert_int_equal(r.bus.joint[0].mode, MDYN_JOINT_LOST);
    assert_int_equal(mdyn_jointbus_is_fresh(&r.bus, 0, 60000), 1);
    assert_int_equal(mdyn_jointbus_enable(&r.bus, 0, 60000), MDYN_OK);
    assert_int_equal(r.bus.joint[0].mode, MDYN_JOINT_ENABLING);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 60000), 1);
    assert_int_equal(test_transport_sent(&r.tt, r.tt.n_sent - 1)->data[7], 0xFC);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 60100), 0);
    assert_int_equal(r.bus.joint[0].mode, MDYN_JOINT_ENABLED);
    /* The clock of an enabled joint restarts at the end of its sequence:
     * no feedback after it for 50 ms is lost too. */
    assert_int_equal(mdyn_jointbus_service(&r.bus, 60100 + 50000), 0);
    assert_int_equal(r.bus.joint[0].mode, MDYN_JOINT_ENABLED);
}

/* An original-layout reply of motor `motor` at position p (rad). */
static mdyn_can_frame mit_reply_at(const mdyn_can_joint_config *c, uint32_t motor, double p)
{
    mdyn_mit_reply r;
    mdyn_can_frame f;
    memset(&r, 0, sizeof r);
    r.motor_id = (uint8_t)motor;
    r.p = TR(p);
    assert_int_equal(mdyn_mit_encode_reply(&c->mit_range, MDYN_MIT_REPLY_ORIGINAL, c->reply_id, &r, &f), MDYN_OK);
    return f;
}

/* Each plausibility check refuses the frame it names, counts it, keeps the
 * last plausible state, and with MDYN_PLAUSIBILITY_FAULT faults the joint. */
static void test_plausibility(void **state)
{
    rig r;
    mdyn_joint_plausibility k[2];
    mdyn_can_frame f;
    int i;
    (void)state;
    test_transport_init(&r.tt);
    r.cfg[0] = mit(1, 0);
    r.cfg[1] = damiao(3, 0x13);
    assert_int_equal(mdyn_jointbus_init(&r.bus, r.cfg, 2, &r.tt.iface), MDYN_OK);
    memset(k, 0, sizeof k);
    k[0].position_min = MDYN_REAL_C(-1.0);
    k[0].position_max = MDYN_REAL_C(1.0);
    k[0].position_margin = MDYN_REAL_C(0.05);
    k[0].max_velocity = MDYN_REAL_C(10.0);
    k[1].temperature_max = 80;
    k[1].action = MDYN_PLAUSIBILITY_FAULT;
    k[0].position_margin = MDYN_REAL_C(-0.1);
    assert_int_equal(mdyn_jointbus_set_plausibility(&r.bus, k), MDYN_ERR_BAD_ARG);
    assert_null(r.bus.plausibility);
    k[0].position_margin = MDYN_REAL_C(0.05);
    assert_int_equal(mdyn_jointbus_set_plausibility(&r.bus, k), MDYN_OK);
    assert_int_equal(mdyn_jointbus_set_plausibility(NULL, k), MDYN_ERR_NULL);
    /* the first frame: in range, no jump to judge */
    f = mit_reply_at(&r.cfg[0], 1, 0.5);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1000), 0);
    /* 1 ms later: 0.5 -> 0.9 is 0.4 rad, more than 10 rad/s * 1 ms + 0.05 */
    f = mit_reply_at(&r.cfg[0], 1, 0.9);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 2000), MDYN_ERR_CAN_BAD_VALUE);
    assert_int_equal(r.bus.counters.implausible_jump, 1);
    assert_int_equal(r.bus.joint[0].implausible, MDYN_JOINT_IMPLAUSIBLE_JUMP);
    expect_near(TD(r.bus.joint[0].position), 0.5, 4e-4, "kept");
    assert_int_equal(r.bus.joint[0].mode, MDYN_JOINT_DISABLED); /* ignored, not faulted */
    /* 0.5 -> 0.555 in 1 ms is within 0.06 */
    f = mit_reply_at(&r.cfg[0], 1, 0.555);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 2000), 0);
    /* 40 ms later the same 0.9 is plausible (0.45 allowed) */
    f = mit_reply_at(&r.cfg[0], 1, 0.9);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 42000), 0);
    /* outside [-1.05, 1.05], however slowly */
    f = mit_reply_at(&r.cfg[0], 1, 1.1);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 900000), MDYN_ERR_CAN_BAD_VALUE);
    assert_int_equal(r.bus.counters.implausible_range, 1);
    assert_int_equal(r.bus.joint[0].implausible, MDYN_JOINT_IMPLAUSIBLE_RANGE);
    /* two motors on ID 1: two replies per command; the 41st reply, after
     * 21 commands, closes the window as a duplicate */
    for (i = 0; i < 21; ++i) {
        assert_int_equal(mdyn_jointbus_send_torque(&r.bus, 0, MDYN_REAL_C(0.0)), MDYN_OK);
        f = mit_reply_at(&r.cfg[0], 1, 0.9);
        (void)mdyn_jointbus_handle_frame(&r.bus, &f, 900000u + (uint64_t)i * 1000u);
        (void)mdyn_jointbus_handle_frame(&r.bus, &f, 900000u + (uint64_t)i * 1000u);
    }
    assert_int_equal(r.bus.counters.implausible_duplicate, 1);
    /* one reply per command: never */
    for (i = 0; i < 200; ++i) {
        assert_int_equal(mdyn_jointbus_send_torque(&r.bus, 0, MDYN_REAL_C(0.0)), MDYN_OK);
        f = mit_reply_at(&r.cfg[0], 1, 0.9);
        assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 1000000u + (uint64_t)i * 1000u), 0);
    }
    assert_int_equal(r.bus.counters.implausible_duplicate, 1);
    /* Damiao at 45 and 40 C (bytes 6, 7 of damiao_reply): fine; at 90 C: faulted */
    f = damiao_reply(0x13, 0x13);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 2000000), 1);
    f.data[7] = 90;
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 2001000), MDYN_ERR_CAN_BAD_VALUE);
    assert_int_equal(r.bus.counters.implausible_hot, 1);
    assert_int_equal(r.bus.joint[1].mode, MDYN_JOINT_FAULT);
    assert_int_equal(r.bus.joint[1].implausible, MDYN_JOINT_IMPLAUSIBLE_HOT);
    /* no checks: anything decodable is stored */
    assert_int_equal(mdyn_jointbus_set_plausibility(&r.bus, NULL), MDYN_OK);
    f = mit_reply_at(&r.cfg[0], 1, -5.0);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 2002000), 0);
}

static mdyn_can_frame odrive_hb(uint32_t node, uint32_t error, uint8_t st)
{
    mdyn_odrive_heartbeat hb;
    mdyn_can_frame f;
    hb.axis_error = error;
    hb.axis_state = st;
    assert_int_equal(mdyn_odrive_encode_heartbeat(node, &hb, &f), MDYN_OK);
    return f;
}

static void test_sequence_odrive(void **state)
{
    static const uint8_t mode[8] = {1, 0, 0, 0, 1, 0, 0, 0};
    static const uint8_t zero[4] = {0, 0, 0, 0};
    static const uint8_t closed[4] = {8, 0, 0, 0};
    static const uint8_t idle[4] = {1, 0, 0, 0};
    rig r;
    mdyn_can_frame f;
    (void)state;
    rig_mixed(&r);
    assert_int_equal(mdyn_jointbus_enable(&r.bus, 2, 100), MDYN_OK);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 100), 1);
    assert_int_equal(r.tt.n_sent, 3);
    tc_expect_frame(test_transport_sent(&r.tt, 0), 0xAB, 0, 8, mode, "controller mode");
    tc_expect_frame(test_transport_sent(&r.tt, 1), 0xAE, 0, 4, zero, "zero torque");
    tc_expect_frame(test_transport_sent(&r.tt, 2), 0xA7, 0, 4, closed, "closed loop");
    f = odrive_hb(5, 0, MDYN_ODRIVE_STATE_IDLE);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 200), 2);
    assert_int_equal(r.bus.joint[2].mode, MDYN_JOINT_ENABLING);
    f = odrive_hb(5, 0, MDYN_ODRIVE_STATE_CLOSED_LOOP);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 300), 2);
    assert_int_equal(r.bus.joint[2].mode, MDYN_JOINT_ENABLED);
    /* Disable: requested state idle until the heartbeat says so. */
    assert_int_equal(mdyn_jointbus_disable(&r.bus, 2, 400), MDYN_OK);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 400), 1);
    tc_expect_frame(test_transport_sent(&r.tt, 3), 0xA7, 0, 4, idle, "idle");
    f = odrive_hb(5, 0, MDYN_ODRIVE_STATE_IDLE);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 500), 2);
    assert_int_equal(r.bus.joint[2].mode, MDYN_JOINT_DISABLED);
    /* An axis error while enabled: fault. */
    assert_int_equal(mdyn_jointbus_enable(&r.bus, 2, 600), MDYN_OK);
    assert_int_equal(mdyn_jointbus_service(&r.bus, 600), 1);
    f = odrive_hb(5, 0, MDYN_ODRIVE_STATE_CLOSED_LOOP);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 700), 2);
    assert_int_equal(r.bus.joint[2].mode, MDYN_JOINT_ENABLED);
    f = odrive_hb(5, 0x40, MDYN_ODRIVE_STATE_IDLE);
    assert_int_equal(mdyn_jointbus_handle_frame(&r.bus, &f, 800), 2);
    assert_int_equal(r.bus.joint[2].mode, MDYN_JOINT_FAULT);
    assert_int_equal(r.bus.joint[2].drive_error, 0x40);
    assert_int_equal(r.bus.counters.drive_faults, 1);
    /* Enabling again from the fault: Clear_Errors (0x18, DLC 1, 00) first. */
    {
        static const uint8_t clear[1] = {0};
        const int before = r.tt.n_sent;
        assert_int_equal(mdyn_jointbus_enable(&r.bus, 2, 900), MDYN_OK);
        assert_int_equal(mdyn_jointbus_service(&r.bus, 900), 1);
        assert_int_equal(r.tt.n_sent, before + 4);
        tc_expect_frame(test_transport_sent(&r.tt, before), 0xB8, 0, 1, clear, "clear errors");
        tc_expect_frame(test_transport_sent(&r.tt, before + 3), 0xA7, 0, 4, closed, "closed loop");
    }
}

/* A simulated CiA 402 drive on the in-memory bus (the transport's peer):
 * applies each RPDO's controlword and answers each SYNC with TPDO1 and TPDO2. */
typedef struct drive {
    uint16_t sw;
    uint16_t last_cw;
    int started;
    uint32_t node;
    uint16_t cw[64]; /* the controlwords received, in order */
    int n_cw;
} drive;

static void drive_on_send(void *peer, const mdyn_can_frame *f, test_transport *tt)
{
    drive *d = (drive *)peer;
    const mdyn_cia402_mapping *m = mdyn_cia402_default_mapping();
    const uint32_t node = d->node;
    mdyn_cia402_command c;
    if ((f->id == 0) && (f->len == 2) && (f->data[0] == MDYN_CANOPEN_NMT_START) && (f->data[1] == node)) {
        mdyn_can_frame hb;
        d->started = 1;
        assert_int_equal(mdyn_canopen_encode_heartbeat(node, MDYN_CANOPEN_HB_OPERATIONAL, &hb), MDYN_OK);
        test_transport_push(tt, &hb);
    } else if (mdyn_cia402_decode_rpdo(m, node, f, &c) == MDYN_OK) {
        assert_true(d->n_cw < (int)(sizeof d->cw / sizeof d->cw[0]));
        d->cw[d->n_cw++] = c.controlword;
        d->sw = mdyn_cia402_simulate(d->sw, c.controlword, d->last_cw);
        d->last_cw = c.controlword;
    } else if ((f->id == 0x80) && d->started) {
        mdyn_cia402_feedback fb;
        mdyn_can_frame t;
        memset(&fb, 0, sizeof fb);
        fb.statusword = d->sw;
        fb.position = 1000;
        fb.velocity = -10;
        assert_int_equal(mdyn_cia402_encode_tpdo(m, node, 0, &fb, &t), MDYN_OK);
        test_transport_push(tt, &t);
        assert_int_equal(mdyn_cia402_encode_tpdo(m, node, 1, &fb, &t), MDYN_OK);
        test_transport_push(tt, &t);
    }
}

static void test_sequence_cia402(void **state)
{
    test_transport tt;
    mdyn_can_joint_config c = joint(MDYN_CAN_PROTO_CIA402, 3);
    mdyn_jointbus bus;
    drive d;
    const uint16_t *cw = d.cw;
    int k;
    uint64_t t = 1000;
    (void)state;
    memset(&d, 0, sizeof d);
    d.sw = 0x0208; /* starts in fault */
    d.last_cw = 0x000F;
    d.node = 3;
    test_transport_init(&tt);
    test_transport_set_peer(&tt, drive_on_send, &d);
    assert_int_equal(mdyn_jointbus_init(&bus, &c, 1, &tt.iface), MDYN_OK);
    assert_int_equal(mdyn_jointbus_enable(&bus, 0, t), MDYN_OK);
    for (k = 0; (k < 20) && (bus.joint[0].mode != MDYN_JOINT_ENABLED); ++k) {
        tt.now = t; /* the bus and the transport share one clock */
        assert_true(mdyn_jointbus_service(&bus, t) >= 0); /* the drive answers as frames go out */
        assert_true(mdyn_jointbus_poll(&bus, 0, 16) >= 0);
        t += 1000;
    }
    assert_int_equal(bus.joint[0].mode, MDYN_JOINT_ENABLED);
    assert_int_equal(test_transport_sent(&tt, 0)->id, 0x000); /* NMT start first */
    assert_int_equal(test_transport_sent(&tt, 0)->data[0], 0x01);
    assert_int_equal(test_transport_sent(&tt, 0)->data[1], 3);
    /* Controlwords: 0 (no status yet), fault reset 0x80, shutdown, switch on, enable. */
    assert_int_equal(d.n_cw, 5);
    assert_int_equal(cw[0], 0x00);
    assert_int_equal(cw[1], 0x80);
    assert_int_equal(cw[2], 0x06);
    assert_int_equal(cw[3], 0x07);
    assert_int_equal(cw[4], 0x0F);
    assert_int_equal(mdyn_jointbus_is_fresh(&bus, 0, t), 1);
    /* Torque commands now carry "enable operation". */
    assert_int_equal(mdyn_jointbus_send_torque(&bus, 0, MDYN_REAL_C(0.0)), MDYN_OK);
    assert_int_equal(test_transport_sent(&tt, tt.n_sent - 1)->data[0], 0x0F);
    /* Disable: shutdown, and the drive reports ready to switch on. */
    assert_int_equal(mdyn_jointbus_disable(&bus, 0, t), MDYN_OK);
    for (k = 0; (k < 5) && (bus.joint[0].mode != MDYN_JOINT_DISABLED); ++k) {
        tt.now = t; /* the bus and the transport share one clock */
        assert_true(mdyn_jointbus_service(&bus, t) >= 0); /* the drive answers as frames go out */
        assert_true(mdyn_jointbus_poll(&bus, 0, 16) >= 0);
        t += 1000;
    }
    assert_int_equal(bus.joint[0].mode, MDYN_JOINT_DISABLED);
    assert_int_equal(cw[d.n_cw - 1], 0x06);
    assert_int_equal(bus.joint[0].drive_state, MDYN_CIA402_STATE_READY_TO_SWITCH_ON);
    /* Enabled, then the drive faults on its own: the joint goes to fault. */
    assert_int_equal(mdyn_jointbus_enable(&bus, 0, t), MDYN_OK);
    for (k = 0; (k < 10) && (bus.joint[0].mode != MDYN_JOINT_ENABLED); ++k) {
        tt.now = t; /* the bus and the transport share one clock */
        assert_true(mdyn_jointbus_service(&bus, t) >= 0); /* the drive answers as frames go out */
        assert_true(mdyn_jointbus_poll(&bus, 0, 16) >= 0);
        t += 1000;
    }
    assert_int_equal(bus.joint[0].mode, MDYN_JOINT_ENABLED);
    d.sw = 0x0208;
    /* drive answers */
    assert_int_equal(mdyn_jointbus_send_torques(&bus, (const mdyn_real[]){MDYN_REAL_C(0.0)}), MDYN_OK);
    d.sw = 0x0208;
    {
        mdyn_can_frame f;
        mdyn_cia402_feedback fb;
        memset(&fb, 0, sizeof fb);
        fb.statusword = 0x0208;
        assert_int_equal(mdyn_cia402_encode_tpdo(mdyn_cia402_default_mapping(), 3, 0, &fb, &f), MDYN_OK);
        assert_int_equal(mdyn_jointbus_handle_frame(&bus, &f, t), 0);
    }
    assert_int_equal(bus.joint[0].mode, MDYN_JOINT_FAULT);
    assert_int_equal(bus.counters.drive_faults, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_conversions),      cmocka_unit_test(test_conversion_overflow),
        cmocka_unit_test(test_conversions_cia402), cmocka_unit_test(test_config_checks),
        cmocka_unit_test(test_init_checks),      cmocka_unit_test(test_decode_mit),
        cmocka_unit_test(test_decode_odrive),    cmocka_unit_test(test_id_filtering),
        cmocka_unit_test(test_counters),         cmocka_unit_test(test_poll),
        cmocka_unit_test(test_staleness),        cmocka_unit_test(test_cia402_heartbeat),
        cmocka_unit_test(test_send_torques),     cmocka_unit_test(test_send_cia402),
        cmocka_unit_test(test_send_hold),
        cmocka_unit_test(test_send_safe),        cmocka_unit_test(test_send_safe_cia402),
        cmocka_unit_test(test_set_zero_request), cmocka_unit_test(test_sequence_mit),
        cmocka_unit_test(test_lost_when_stale),
        cmocka_unit_test(test_plausibility),
        cmocka_unit_test(test_sequence_odrive),  cmocka_unit_test(test_sequence_cia402),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
