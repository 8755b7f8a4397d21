/*
 * fuzz_can_cia402.c - libFuzzer target of the CiA 402 codec: a mapping
 * built from the first input bytes (checked; when valid it is used), then
 * every input frame through the heartbeat, EMCY, TPDO and RPDO decoders;
 * what decodes re-encodes to the same bytes; the state machine functions
 * on the input's 16-bit words.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "mdyn/mdyn_can_cia402.h"
#include "fuzz_can_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static const uint16_t objects[8] = {0x6040, 0x6041, 0x6060, 0x6061, 0x6064, 0x606C, 0x6071, 0x6077};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    mdyn_cia402_mapping m = *mdyn_cia402_default_mapping();
    mdyn_can_frame f;
    uint32_t node = 1;
    size_t k;
    if (size >= 16) {
        mdyn_cia402_mapping c;
        uint32_t p;
        memset(&c, 0, sizeof c);
        for (p = 0; p < 3; ++p) {
            mdyn_cia402_pdo *pdo = (p == 0) ? &c.rpdo : &c.tpdo[p - 1];
            uint32_t e;
            pdo->cob_base = (uint16_t)(0x180u + 0x80u * (data[4 * p] & 7u));
            pdo->n_entries = (uint8_t)(data[4 * p + 1] % 6u);
            for (e = 0; e < MDYN_CIA402_PDO_MAX_ENTRIES; ++e) {
                uint8_t sel = data[4 * p + 2 + (e & 1u)] >> (4u * (e >> 1));
                pdo->entry[e].index = objects[sel & 7u];
                pdo->entry[e].bits = (uint8_t)(8u << ((sel >> 3) & 1u) << (e & 1u));
            }
        }
        if (mdyn_cia402_mapping_check(&c) == MDYN_OK) {
            m = c;
        }
        node = 1u + (data[12] % 127u);
        data += 16;
        size -= 16;
    }
    for (k = 0; k + 4 <= size; k += 4) {
        uint16_t sw = (uint16_t)(data[k] | (data[k + 1] << 8));
        uint16_t cw = (uint16_t)(data[k + 2] | (data[k + 3] << 8));
        uint32_t st = mdyn_cia402_state(sw);
        FZ_CHECK(st <= MDYN_CIA402_STATE_FAULT);
        (void)mdyn_cia402_next_controlword(st, cw);
        FZ_CHECK(mdyn_cia402_state(mdyn_cia402_simulate(sw, cw, sw)) != MDYN_CIA402_STATE_UNKNOWN);
    }
    while (fz_frame(&data, &size, &f)) {
        uint32_t n = 0;
        uint32_t st = 0;
        uint16_t code = 0;
        uint8_t reg = 0;
        mdyn_cia402_feedback fb;
        mdyn_cia402_command cmd;
        mdyn_can_frame g;
        int rc;
        if (mdyn_canopen_decode_heartbeat(&f, &n, &st) == MDYN_OK) {
            FZ_CHECK(mdyn_canopen_encode_heartbeat(n, st, &g) == MDYN_OK);
            FZ_CHECK((g.id == f.id) && (g.data[0] == f.data[0]));
        }
        (void)mdyn_canopen_decode_emcy(&f, &n, &code, &reg);
        memset(&fb, 0, sizeof fb);
        rc = mdyn_cia402_decode_tpdo(&m, node, &f, &fb);
        if (rc >= 0) {
            int e;
            int unknown = 0;
            for (e = 0; e < m.tpdo[rc].n_entries; ++e) {
                uint16_t ix = m.tpdo[rc].entry[e].index;
                if ((ix != 0x6041) && (ix != 0x6064) && (ix != 0x606C) && (ix != 0x6077) && (ix != 0x6061)) {
                    unknown = 1;
                }
            }
            FZ_CHECK(mdyn_cia402_encode_tpdo(&m, node, (uint32_t)rc, &fb, &g) == MDYN_OK);
            FZ_CHECK((g.id == f.id) && (g.len == f.len));
            if (unknown == 0) {
                FZ_CHECK(memcmp(g.data, f.data, f.len) == 0);
            }
        }
        memset(&cmd, 0, sizeof cmd);
        if (mdyn_cia402_decode_rpdo(&m, node, &f, &cmd) == MDYN_OK) {
            FZ_CHECK(mdyn_cia402_encode_rpdo(&m, node, &cmd, &g) == MDYN_OK);
            FZ_CHECK((g.id == f.id) && (g.len == f.len) && (memcmp(g.data, f.data, f.len) == 0));
        }
    }
    return 0;
}
