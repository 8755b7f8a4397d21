/*
 * fuzz_can_odrive.c - libFuzzer target of the ODrive CANSimple codec and
 * the binary32 packing: every input frame goes through every decoder; what
 * decodes re-encodes to the same bytes. Every 4-byte window of the input
 * is a binary32 pattern that must survive get -> put bit for bit, and every
 * 8-byte window a double whose encoding must equal the compiler's (float);
 * in the fixed-point build, decoding and encoding must equal the compiler's
 * rounding of the exact values.
 */
#include <math.h>
#include <float.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "mdyn/mdyn_can_odrive.h"
#include "fuzz_can_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    mdyn_can_frame f;
    size_t k;
#if !MDYN_SCALAR_IS_FIXED
    for (k = 0; k + 4 <= size; k += 4) {
        mdyn_real x = MDYN_REAL_C(0.0);
        uint8_t b[4];
        if (mdyn_can_get_f32le(&data[k], &x) == MDYN_OK) {
            FZ_CHECK(mdyn_can_put_f32le(x, b) == MDYN_OK);
            FZ_CHECK(memcmp(b, &data[k], 4) == 0);
        } else {
            FZ_CHECK(((data[k + 3] & 0x7Fu) == 0x7Fu) && ((data[k + 2] & 0x80u) != 0));
        }
    }
    for (k = 0; k + 8 <= size; k += 8) {
        double d;
        uint8_t b[4];
        memcpy(&d, &data[k], sizeof d);
        if (isfinite(d) && (fabs(d) <= (double)FLT_MAX) && isfinite((double)(mdyn_real)d)) {
            float ref = (float)(mdyn_real)d;
            uint32_t u;
            memcpy(&u, &ref, sizeof u);
            FZ_CHECK(mdyn_can_put_f32le((mdyn_real)d, b) == MDYN_OK);
            FZ_CHECK(((uint32_t)b[0] | ((uint32_t)b[1] << 8) | ((uint32_t)b[2] << 16) |
                      ((uint32_t)b[3] << 24)) == u);
        }
    }
#else
    /* Q16.16 <-> binary32 by integer arithmetic, against the compiler's
     * floating point: decoding rounds the binary32 value times 2^16 to the
     * nearest step (ties away from zero) and refuses what is not finite or
     * beyond the range; encoding equals the compiler's rounding of the
     * exact value to float (nearest, ties to even). */
    for (k = 0; k + 4 <= size; k += 4) {
        mdyn_real x = MDYN_REAL_C(0.0);
        uint32_t u = (uint32_t)data[k] | ((uint32_t)data[k + 1] << 8) | ((uint32_t)data[k + 2] << 16) |
                     ((uint32_t)data[k + 3] << 24);
        float fv;
        double y;
        double r;
        memcpy(&fv, &u, sizeof fv);
        y = (double)fv * 65536.0;
        r = (y < 0.0) ? -floor(-y + 0.5) : floor(y + 0.5);
        if (isfinite(y) && (fabs(r) < 2147483647.0)) {
            FZ_CHECK(mdyn_can_get_f32le(&data[k], &x) == MDYN_OK);
            FZ_CHECK((double)MDYNI_FX_RAW(x) == r);
        } else {
            FZ_CHECK(mdyn_can_get_f32le(&data[k], &x) == MDYN_ERR_CAN_BAD_VALUE);
        }
    }
    for (k = 0; k + 4 <= size; k += 4) {
        int32_t raw;
        uint32_t u;
        uint8_t b[4];
        memcpy(&raw, &data[k], sizeof raw);
        if ((raw != INT32_MAX) && (raw != INT32_MIN)) {
            const float ref = (float)((double)raw / 65536.0);
            memcpy(&u, &ref, sizeof u);
            FZ_CHECK(mdyn_can_put_f32le(MDYNI_FX_MK(raw), b) == MDYN_OK);
            FZ_CHECK(((uint32_t)b[0] | ((uint32_t)b[1] << 8) | ((uint32_t)b[2] << 16) |
                      ((uint32_t)b[3] << 24)) == u);
        } else {
            FZ_CHECK(mdyn_can_put_f32le(MDYNI_FX_MK(raw), b) == MDYN_ERR_NONFINITE_ARG);
        }
    }
#endif
    while (fz_frame(&data, &size, &f)) {
        mdyn_real p = MDYN_REAL_C(0.0);
        mdyn_real v = MDYN_REAL_C(0.0);
        mdyn_odrive_heartbeat hb;
        uint32_t node = 0;
        uint32_t cmd = 0;
        uint32_t a = 0;
        uint32_t b = 0;
        mdyn_can_frame g;
        (void)mdyn_odrive_split_id(&f, &node, &cmd);
        (void)mdyn_odrive_is_encoder_request(&f);
        if (mdyn_odrive_decode_encoder_estimates(&f, &p, &v) == MDYN_OK) {
            FZ_CHECK(mdyn_isfinite(p) && mdyn_isfinite(v));
            FZ_CHECK(mdyn_odrive_encode_encoder_estimates(f.id >> 5, p, v, &g) == MDYN_OK);
#if !MDYN_SCALAR_IS_FIXED
            FZ_CHECK((g.id == f.id) && (memcmp(g.data, f.data, 8) == 0));
#else
            /* Q16.16 holds fewer bits than binary32 near 0 and more far
             * from it: what decodes, re-encodes to what decodes the same. */
            {
                mdyn_real p2 = MDYN_REAL_C(0.0);
                mdyn_real v2 = MDYN_REAL_C(0.0);
                FZ_CHECK(g.id == f.id);
                FZ_CHECK(mdyn_odrive_decode_encoder_estimates(&g, &p2, &v2) == MDYN_OK);
                FZ_CHECK(mdyn_eq(p2, p) && mdyn_eq(v2, v));
            }
#endif
        }
        if (mdyn_odrive_decode_heartbeat(&f, &hb) == MDYN_OK) {
            FZ_CHECK(hb.axis_state <= MDYN_ODRIVE_STATE_MAX);
            FZ_CHECK(mdyn_odrive_encode_heartbeat(f.id >> 5, &hb, &g) == MDYN_OK);
            FZ_CHECK(memcmp(g.data, f.data, 5) == 0);
        }
        if (mdyn_odrive_decode_set_input_torque(&f, &p) == MDYN_OK) {
            FZ_CHECK(mdyn_odrive_encode_set_input_torque(f.id >> 5, p, &g) == MDYN_OK);
#if !MDYN_SCALAR_IS_FIXED
            FZ_CHECK(memcmp(g.data, f.data, 4) == 0);
#else
            {
                mdyn_real p2 = MDYN_REAL_C(0.0);
                FZ_CHECK(mdyn_odrive_decode_set_input_torque(&g, &p2) == MDYN_OK);
                FZ_CHECK(mdyn_eq(p2, p));
            }
#endif
        }
        (void)mdyn_odrive_decode_set_axis_state(&f, &a);
        (void)mdyn_odrive_decode_set_controller_mode(&f, &a, &b);
    }
    return 0;
}
