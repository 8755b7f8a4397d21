/*
 * fuzz_can_common.h - shared by the CAN codec fuzzers (libFuzzer): turns
 * fuzz input into frames. Layout of one frame in the input: byte 0 flags
 * (MDYN_CAN_FLAG_* bits), bytes 1-2 ID (big-endian; bit 15 selects an
 * extended ID using byte 3 too), byte 3 length (taken modulo 65), then the
 * payload bytes (missing ones are zero).
 */
#ifndef MDYN_FUZZ_CAN_COMMON_H
#define MDYN_FUZZ_CAN_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "mdyn/mdyn_can.h"

/* Takes one frame from *data / *size; 0 when the input is used up. */
static inline int fz_frame(const uint8_t **data, size_t *size, mdyn_can_frame *f)
{
    const uint8_t *d = *data;
    size_t n = *size;
    size_t len;
    size_t k;
    if (n < 4) {
        return 0;
    }
    memset(f, 0, sizeof *f);
    f->flags = (uint8_t)(d[0] & 0x1Fu);
    if ((d[1] & 0x80u) != 0) {
        f->id = (((uint32_t)d[1] & 0x1Fu) << 24) | ((uint32_t)d[2] << 16) | ((uint32_t)d[3] << 8) | d[0];
    } else {
        f->id = (((uint32_t)d[1] << 8) | d[2]) & 0x7FFu;
    }
    len = (size_t)(d[3] % 65u);
    f->len = (uint8_t)len;
    d += 4;
    n -= 4;
    for (k = 0; (k < len) && (k < n); ++k) {
        f->data[k] = d[k];
    }
    k = (len < n) ? len : n;
    *data = d + k;
    *size = n - k;
    return 1;
}

/* Invariant failure: abort so that libFuzzer reports it. */
#define FZ_CHECK(cond)                                                                                       \
    do {                                                                                                     \
        if (!(cond)) {                                                                                       \
            abort();                                                                                         \
        }                                                                                                    \
    } while (0)

#endif /* MDYN_FUZZ_CAN_COMMON_H */
