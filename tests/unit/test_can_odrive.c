/*
 * test_can_odrive.c - the ODrive CANSimple codec: IDs, bit-exact frames
 * worked out by hand (IEEE-754 binary32 little-endian), the binary32
 * packing against the compiler's own float representation, every
 * malformed-frame path.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <float.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>

#include "mdyn/mdyn_can_odrive.h"
#include "test_util.h"
#include "test_can_util.h"

/* The reference: the compiler's binary32 bits of (float)x. */
static uint32_t ref_bits(double x)
{
    float f = (float)x;
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static uint32_t le32(const uint8_t *b)
{
    return (uint32_t)b[0] | ((uint32_t)b[1] << 8) | ((uint32_t)b[2] << 16) | ((uint32_t)b[3] << 24);
}

/* node 3, Set_Input_Torque 0x0E: 3 << 5 | 0x0E = 0x6E. */
static void test_ids(void **state)
{
    mdyn_can_frame f;
    uint32_t node = 0;
    uint32_t cmd = 0;
    (void)state;
    assert_int_equal(mdyn_odrive_id(3, MDYN_ODRIVE_CMD_SET_INPUT_TORQUE), 0x6E);
    assert_int_equal(mdyn_odrive_id(63, 31), 0x7FF);
    assert_int_equal(mdyn_odrive_id(64, 32), 0); /* masked */
    f = tc_frame(0x6E, 0, NULL);
    assert_int_equal(mdyn_odrive_split_id(&f, &node, &cmd), MDYN_OK);
    assert_int_equal(node, 3);
    assert_int_equal(cmd, 0x0E);
    f.flags = MDYN_CAN_FLAG_EXT;
    assert_int_equal(mdyn_odrive_split_id(&f, &node, &cmd), MDYN_ERR_CAN_BAD_FRAME);
    f.flags = 0;
    f.id = 0x800;
    assert_int_equal(mdyn_odrive_split_id(&f, &node, &cmd), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(mdyn_odrive_split_id(NULL, &node, &cmd), MDYN_ERR_NULL);
}

/*
 * Set_Input_Torque, node 3 (ID 0x6E), DLC 4:
 *   1.5 = 1.1b * 2^0: sign 0, exponent 127 = 0x7F, mantissa 0.5 * 2^23 =
 *   0x400000 -> 0x3FC00000 -> LE 00 00 C0 3F
 *   -2.25 = -1.001b * 2^1: sign 1, exponent 128, mantissa 0.125 * 2^23 =
 *   0x100000 -> 0xC0100000 -> LE 00 00 10 C0
 *   0.1 -> nearest binary32 0x3DCCCCCD (0.100000001490116) -> CD CC CC 3D
 */
static void test_set_input_torque(void **state)
{
    static const uint8_t w1[4] = {0x00, 0x00, 0xC0, 0x3F};
    static const uint8_t w2[4] = {0x00, 0x00, 0x10, 0xC0};
    static const uint8_t w3[4] = {0xCD, 0xCC, 0xCC, 0x3D};
    mdyn_can_frame f;
    mdyn_real t = 0;
    (void)state;
    assert_int_equal(mdyn_odrive_encode_set_input_torque(3, MDYN_REAL_C(1.5), &f), MDYN_OK);
    tc_expect_frame(&f, 0x6E, 0, 4, w1, "torque 1.5");
    assert_int_equal(mdyn_odrive_decode_set_input_torque(&f, &t), MDYN_OK);
    assert_true(t == MDYN_REAL_C(1.5));
    assert_int_equal(mdyn_odrive_encode_set_input_torque(3, MDYN_REAL_C(-2.25), &f), MDYN_OK);
    tc_expect_frame(&f, 0x6E, 0, 4, w2, "torque -2.25");
    assert_int_equal(mdyn_odrive_encode_set_input_torque(3, MDYN_REAL_C(0.1), &f), MDYN_OK);
    tc_expect_frame(&f, 0x6E, 0, 4, w3, "torque 0.1");
    /* Nothing is encoded for non-finite or out-of-range torques, or node 64. */
    memset(&f, 0x77, sizeof f);
    {
        mdyn_can_frame before = f;
        assert_int_equal(mdyn_odrive_encode_set_input_torque(3, tu_nan(), &f), MDYN_ERR_NONFINITE_ARG);
        assert_int_equal(mdyn_odrive_encode_set_input_torque(3, tu_inf(), &f),
                         MDYN_ERR_NONFINITE_ARG);
#if MDYN_SCALAR_IS_DOUBLE
        assert_int_equal(mdyn_odrive_encode_set_input_torque(3, 1e39, &f), MDYN_ERR_CAN_BAD_VALUE);
#endif
        assert_int_equal(mdyn_odrive_encode_set_input_torque(64, 1, &f), MDYN_ERR_BAD_ARG);
        assert_int_equal(mdyn_odrive_encode_set_input_torque(3, 1, NULL), MDYN_ERR_NULL);
        assert_memory_equal(&f, &before, sizeof f);
    }
}

/*
 * Set_Axis_Requested_State node 1 (0x27) closed loop 8: 08 00 00 00.
 * Set_Controller_Mode node 1 (0x2B) torque 1, passthrough 1: 01 00 00 00 01 00 00 00.
 * Get_Encoder_Estimates request node 2 (0x49): RTR, DLC 0.
 */
static void test_commands(void **state)
{
    static const uint8_t ws[4] = {0x08, 0, 0, 0};
    static const uint8_t wm[8] = {0x01, 0, 0, 0, 0x01, 0, 0, 0};
    mdyn_can_frame f;
    uint32_t a = 0;
    uint32_t b = 0;
    (void)state;
    assert_int_equal(mdyn_odrive_encode_set_axis_state(1, MDYN_ODRIVE_STATE_CLOSED_LOOP, &f), MDYN_OK);
    tc_expect_frame(&f, 0x27, 0, 4, ws, "axis state");
    assert_int_equal(mdyn_odrive_decode_set_axis_state(&f, &a), MDYN_OK);
    assert_int_equal(a, 8);
    assert_int_equal(mdyn_odrive_encode_set_controller_mode(1, MDYN_ODRIVE_CONTROL_MODE_TORQUE,
                                                            MDYN_ODRIVE_INPUT_MODE_PASSTHROUGH, &f),
                     MDYN_OK);
    tc_expect_frame(&f, 0x2B, 0, 8, wm, "controller mode");
    assert_int_equal(mdyn_odrive_decode_set_controller_mode(&f, &a, &b), MDYN_OK);
    assert_int_equal(a, 1);
    assert_int_equal(b, 1);
    assert_int_equal(mdyn_odrive_encode_encoder_request(2, &f), MDYN_OK);
    tc_expect_frame(&f, 0x49, MDYN_CAN_FLAG_RTR, 0, NULL, "encoder request");
    assert_int_equal(mdyn_odrive_is_encoder_request(&f), 1);
    f.flags = 0; /* a data frame of DLC 0 is a request too */
    assert_int_equal(mdyn_odrive_is_encoder_request(&f), 1);
    f.len = 8;
    assert_int_equal(mdyn_odrive_is_encoder_request(&f), 0);
    f.id = 0x41;
    f.flags = MDYN_CAN_FLAG_RTR;
    assert_int_equal(mdyn_odrive_is_encoder_request(&f), 0);
    assert_int_equal(mdyn_odrive_is_encoder_request(NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_odrive_encode_set_axis_state(64, 8, &f), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_odrive_encode_set_controller_mode(64, 1, 1, &f), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_odrive_encode_encoder_request(64, &f), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_odrive_encode_set_axis_state(1, 8, NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_odrive_encode_set_controller_mode(1, 1, 1, NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_odrive_encode_encoder_request(1, NULL), MDYN_ERR_NULL);
}

/*
 * Get_Encoder_Estimates node 2 (0x49), DLC 8:
 *   pos 1.0 = 0x3F800000 -> 00 00 80 3F; vel -0.5 = 0xBF000000 -> 00 00 00 BF
 * Heartbeat node 2 (0x41): axis_error 1 (01 00 00 00), state 8 (08), 3 more bytes.
 */
static void test_feedback(void **state)
{
    static const uint8_t we[8] = {0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0xBF};
    static const uint8_t wh[8] = {0x01, 0x00, 0x00, 0x00, 0x08, 0x00, 0x00, 0x00};
    mdyn_can_frame f = tc_frame(0x49, 8, we);
    mdyn_can_frame g;
    mdyn_real p = 0;
    mdyn_real v = 0;
    mdyn_odrive_heartbeat hb;
    (void)state;
    assert_int_equal(mdyn_odrive_decode_encoder_estimates(&f, &p, &v), MDYN_OK);
    assert_true(p == 1);
    assert_true(v == MDYN_REAL_C(-0.5));
    assert_int_equal(mdyn_odrive_encode_encoder_estimates(2, 1, MDYN_REAL_C(-0.5), &g), MDYN_OK);
    tc_expect_frame(&g, 0x49, 0, 8, we, "estimates");
    f = tc_frame(0x41, 8, wh);
    assert_int_equal(mdyn_odrive_decode_heartbeat(&f, &hb), MDYN_OK);
    assert_int_equal(hb.axis_error, 1);
    assert_int_equal(hb.axis_state, 8);
    f.len = 5; /* firmware with a short heartbeat */
    assert_int_equal(mdyn_odrive_decode_heartbeat(&f, &hb), MDYN_OK);
    assert_int_equal(mdyn_odrive_encode_heartbeat(2, &hb, &g), MDYN_OK);
    tc_expect_frame(&g, 0x41, 0, 8, wh, "heartbeat");
}

static void test_malformed(void **state)
{
    static const uint8_t we[8] = {0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0xBF};
    static const uint8_t nan_pos[8] = {0x00, 0x00, 0xC0, 0x7F, 0x00, 0x00, 0x00, 0x00};
    static const uint8_t inf_vel[8] = {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0xFF};
    static const uint8_t hb_bad[8] = {0, 0, 0, 0, 200, 0, 0, 0};
    mdyn_can_frame f;
    mdyn_real p = 42;
    mdyn_real v = 43;
    mdyn_odrive_heartbeat hb = {77, 7};
    unsigned len;
    (void)state;
    for (len = 0; len < 8; ++len) {
        f = tc_frame(0x49, (uint8_t)len, we);
        assert_int_equal(mdyn_odrive_decode_encoder_estimates(&f, &p, &v),
                         len == 0 ? MDYN_ERR_CAN_WRONG_MESSAGE : MDYN_ERR_CAN_BAD_FRAME);
        f.id = 0x41;
        assert_int_equal(mdyn_odrive_decode_heartbeat(&f, &hb), len < 5 ? MDYN_ERR_CAN_BAD_FRAME : MDYN_OK);
    }
    hb.axis_error = 77;
    hb.axis_state = 7;
    f = tc_frame(0x49, 8, we);
    f.flags = MDYN_CAN_FLAG_RTR;
    assert_int_equal(mdyn_odrive_decode_encoder_estimates(&f, &p, &v), MDYN_ERR_CAN_WRONG_MESSAGE);
    f.flags = MDYN_CAN_FLAG_EXT;
    assert_int_equal(mdyn_odrive_decode_encoder_estimates(&f, &p, &v), MDYN_ERR_CAN_BAD_FRAME);
    f.flags = MDYN_CAN_FLAG_FD;
    assert_int_equal(mdyn_odrive_decode_encoder_estimates(&f, &p, &v), MDYN_ERR_CAN_BAD_FRAME);
    f.flags = MDYN_CAN_FLAG_ERR;
    assert_int_equal(mdyn_odrive_decode_encoder_estimates(&f, &p, &v), MDYN_ERR_CAN_BAD_FRAME);
    f.flags = 0;
    f.id = 0x4E; /* node 2 but Set_Input_Torque */
    assert_int_equal(mdyn_odrive_decode_encoder_estimates(&f, &p, &v), MDYN_ERR_CAN_WRONG_MESSAGE);
    assert_int_equal(mdyn_odrive_decode_heartbeat(&f, &hb), MDYN_ERR_CAN_WRONG_MESSAGE);
    f = tc_frame(0x49, 8, nan_pos);
    assert_int_equal(mdyn_odrive_decode_encoder_estimates(&f, &p, &v), MDYN_ERR_CAN_BAD_VALUE);
    f = tc_frame(0x49, 8, inf_vel);
    assert_int_equal(mdyn_odrive_decode_encoder_estimates(&f, &p, &v), MDYN_ERR_CAN_BAD_VALUE);
    f = tc_frame(0x41, 8, hb_bad);
    assert_int_equal(mdyn_odrive_decode_heartbeat(&f, &hb), MDYN_ERR_CAN_BAD_VALUE);
    f = tc_frame(0x41, 8, hb_bad);
    f.flags = MDYN_CAN_FLAG_RTR;
    assert_int_equal(mdyn_odrive_decode_heartbeat(&f, &hb), MDYN_ERR_CAN_BAD_FRAME);
    /* The outputs were never touched. */
    assert_true(p == 42);
    assert_true(v == 43);
    assert_int_equal(hb.axis_error, 77);
    assert_int_equal(hb.axis_state, 7);
    /* The axis-side decoders and encoders. */
    f = tc_frame(0x6E, 3, we);
    assert_int_equal(mdyn_odrive_decode_set_input_torque(&f, &p), MDYN_ERR_CAN_BAD_FRAME);
    f = tc_frame(0x6E, 4, nan_pos);
    assert_int_equal(mdyn_odrive_decode_set_input_torque(&f, &p), MDYN_ERR_CAN_BAD_VALUE);
    f = tc_frame(0x27, 3, we);
    {
        uint32_t a = 0;
        uint32_t b = 0;
        assert_int_equal(mdyn_odrive_decode_set_axis_state(&f, &a), MDYN_ERR_CAN_BAD_FRAME);
        f = tc_frame(0x2B, 7, we);
        assert_int_equal(mdyn_odrive_decode_set_controller_mode(&f, &a, &b), MDYN_ERR_CAN_BAD_FRAME);
        assert_int_equal(mdyn_odrive_decode_set_controller_mode(NULL, &a, &b), MDYN_ERR_NULL);
        assert_int_equal(mdyn_odrive_decode_set_axis_state(NULL, &a), MDYN_ERR_NULL);
    }
    hb.axis_state = 16;
    assert_int_equal(mdyn_odrive_encode_heartbeat(1, &hb, &f), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_odrive_encode_heartbeat(1, NULL, &f), MDYN_ERR_NULL);
    assert_int_equal(mdyn_odrive_encode_encoder_estimates(1, tu_nan(), 0, &f), MDYN_ERR_NONFINITE_ARG);
    assert_int_equal(mdyn_odrive_encode_encoder_estimates(1, 0, tu_nan(), &f), MDYN_ERR_NONFINITE_ARG);
    assert_int_equal(mdyn_odrive_encode_encoder_estimates(64, 0, 0, &f), MDYN_ERR_BAD_ARG);
    assert_int_equal(mdyn_odrive_decode_encoder_estimates(NULL, &p, &v), MDYN_ERR_NULL);
    assert_int_equal(mdyn_odrive_decode_heartbeat(NULL, &hb), MDYN_ERR_NULL);
    assert_int_equal(mdyn_odrive_decode_set_input_torque(NULL, &p), MDYN_ERR_NULL);
}

/* Special binary32 values, by hand: 2^-149 = 0x00000001 (smallest
 * subnormal), FLT_MAX = 0x7F7FFFFF, -0.0 = 0x80000000, 1e-40 ->
 * round(1e-40 / 2^-149) = 71362 = 0x000116C2 (subnormal), FLT_MIN = 0x00800000. */
static void test_f32_special(void **state)
{
    uint8_t b[4];
    mdyn_real x = 0;
    (void)state;
    assert_int_equal(mdyn_can_put_f32le(TR(FLT_MAX), b), MDYN_OK);
    assert_int_equal(le32(b), 0x7F7FFFFF);
    assert_int_equal(mdyn_can_put_f32le(-MDYN_REAL_C(0.0), b), MDYN_OK);
    assert_int_equal(le32(b), 0x80000000u);
    assert_int_equal(mdyn_can_put_f32le(0, b), MDYN_OK);
    assert_int_equal(le32(b), 0);
    assert_int_equal(mdyn_can_put_f32le(TR(FLT_MIN), b), MDYN_OK);
    assert_int_equal(le32(b), 0x00800000);
    assert_int_equal(mdyn_can_put_f32le(MDYN_REAL_C(1e-40), b), MDYN_OK);
    assert_int_equal(le32(b), 0x000116C2);
    b[0] = 1;
    b[1] = 0;
    b[2] = 0;
    b[3] = 0;
    assert_int_equal(mdyn_can_get_f32le(b, &x), MDYN_OK);
    assert_true(x == TR(ldexp(1.0, -149)));
    assert_int_equal(mdyn_can_put_f32le(x, b), MDYN_OK);
    assert_int_equal(le32(b), 1);
    assert_int_equal(mdyn_can_put_f32le(tu_nan(), b), MDYN_ERR_NONFINITE_ARG);
    assert_int_equal(mdyn_can_put_f32le(0, NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_can_get_f32le(NULL, &x), MDYN_ERR_NULL);
    assert_int_equal(mdyn_can_get_f32le(b, NULL), MDYN_ERR_NULL);
}

/* Against the compiler's representation: random bit patterns decode to the
 * value the pattern means and encode back to the same bits; random reals
 * encode to the bits of (float)x. */
static void test_f32_random(void **state)
{
    int k;
    (void)state;
    tu_seed(11);
    for (k = 0; k < 200000; ++k) {
        uint32_t u = (uint32_t)tu_randint(1 << 16) | ((uint32_t)tu_randint(1 << 16) << 16);
        uint8_t b[4];
        uint8_t c[4];
        mdyn_real x = 0;
        float ref;
        int rc;
        if ((k & 3) == 0) {
            u &= 0x807FFFFFu; /* subnormals and zeros */
        }
        b[0] = (uint8_t)u;
        b[1] = (uint8_t)(u >> 8);
        b[2] = (uint8_t)(u >> 16);
        b[3] = (uint8_t)(u >> 24);
        memcpy(&ref, &u, sizeof ref);
        rc = mdyn_can_get_f32le(b, &x);
        if (((u >> 23) & 0xFFu) == 0xFFu) {
            assert_int_equal(rc, MDYN_ERR_CAN_BAD_VALUE);
            continue;
        }
        assert_int_equal(rc, MDYN_OK);
        assert_true(TD(x) == TD(ref));
        assert_int_equal(mdyn_can_put_f32le(x, c), MDYN_OK);
        assert_int_equal(le32(c), u);
    }
    for (k = 0; k < 100000; ++k) {
        double e = tu_uniform(-140.0, 127.0);
        double x = ldexp(tu_uniform(1.0, 2.0), (int)floor(e)) * ((k & 1) ? -1.0 : 1.0);
        uint8_t b[4];
        if (fabs(x) > (double)FLT_MAX) {
            continue;
        }
        assert_int_equal(mdyn_can_put_f32le(TR(x), b), MDYN_OK);
        assert_int_equal(le32(b), ref_bits(TD(TR(x))));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ids),        cmocka_unit_test(test_set_input_torque),
        cmocka_unit_test(test_commands),   cmocka_unit_test(test_feedback),
        cmocka_unit_test(test_malformed),  cmocka_unit_test(test_f32_special),
        cmocka_unit_test(test_f32_random),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
