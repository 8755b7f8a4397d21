/*
 * fuzz_can_odrive.c - libFuzzer target of the ODrive CANSimple codec and
 * the binary32 packing: every input frame goes through every decoder; what
 * decodes re-encodes to the same bytes. Every 4-byte window of the input
 * is a binary32 pattern that must survive get -> put bit for bit, and every
 * 8-byte window a double whose encoding must equal the compiler's (float).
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
    for (k = 0; k + 4 <= size; k += 4) {
        mdyn_real x = 0;
        uint8_t b[4];
        if (mdyn_can_get_f32le(&data[k], &x) == MDYN_OK) {
            FZ_CHECK(mdyn_can_put_f32le(x, b) == MDYN_OK);
            FZ_CHECK(memcmp(b, &data[k], 4) == 0);
        } else {
            FZ_CHECK((data[k + 3] & 0x7Fu) == 0x7Fu && (data[k + 2] & 0x80u) != 0);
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
    while (fz_frame(&data, &size, &f)) {
        mdyn_real p = 0;
        mdyn_real v = 0;
        mdyn_odrive_heartbeat hb;
        uint32_t node = 0;
        uint32_t cmd = 0;
        uint32_t a = 0;
        uint32_t b = 0;
        mdyn_can_frame g;
        (void)mdyn_odrive_split_id(&f, &node, &cmd);
        (void)mdyn_odrive_is_encoder_request(&f);
        if (mdyn_odrive_decode_encoder_estimates(&f, &p, &v) == MDYN_OK) {
            FZ_CHECK(isfinite(p) && isfinite(v));
            FZ_CHECK(mdyn_odrive_encode_encoder_estimates(f.id >> 5, p, v, &g) == MDYN_OK);
            FZ_CHECK((g.id == f.id) && (memcmp(g.data, f.data, 8) == 0));
        }
        if (mdyn_odrive_decode_heartbeat(&f, &hb) == MDYN_OK) {
            FZ_CHECK(hb.axis_state <= MDYN_ODRIVE_STATE_MAX);
            FZ_CHECK(mdyn_odrive_encode_heartbeat(f.id >> 5, &hb, &g) == MDYN_OK);
            FZ_CHECK(memcmp(g.data, f.data, 5) == 0);
        }
        if (mdyn_odrive_decode_set_input_torque(&f, &p) == MDYN_OK) {
            FZ_CHECK(mdyn_odrive_encode_set_input_torque(f.id >> 5, p, &g) == MDYN_OK);
            FZ_CHECK(memcmp(g.data, f.data, 4) == 0);
        }
        (void)mdyn_odrive_decode_set_axis_state(&f, &a);
        (void)mdyn_odrive_decode_set_controller_mode(&f, &a, &b);
    }
    return 0;
}
