/*
 * test_can_util.h - frame helpers of the CAN tests: frames from byte lists,
 * frame comparison with a readable dump. Header-only (static inline): the
 * codec tests need nothing else. The in-memory transport is in
 * test_transport.h.
 */
#ifndef MDYN_TEST_CAN_UTIL_H
#define MDYN_TEST_CAN_UTIL_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "mdyn/mdyn_can.h"

/* A classic standard-ID data frame with the given bytes. */
static inline mdyn_can_frame tc_frame(uint32_t id, uint8_t len, const uint8_t *bytes)
{
    mdyn_can_frame f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.len = len;
    if ((bytes != NULL) && (len > 0U)) {
        memcpy(f.data, bytes, len);
    }
    return f;
}

/* Fails with both frames printed unless id, len, flags and data[0..len) match. */
static inline void tc_expect_frame(const mdyn_can_frame *got, uint32_t id, uint8_t flags, uint8_t len,
                                   const uint8_t *bytes, const char *what)
{
    int ok = (got->id == id) && (got->len == len) && (got->flags == flags) &&
             ((len == 0U) || (memcmp(got->data, bytes, len) == 0));
    if (!ok) {
        unsigned k;
        print_error("%s: got id %03X flags %02X len %u:", what, (unsigned)got->id, (unsigned)got->flags,
                    (unsigned)got->len);
        for (k = 0; (k < got->len) && (k < 64U); ++k) {
            print_error(" %02X", (unsigned)got->data[k]);
        }
        print_error("\n%s: want id %03X flags %02X len %u:", what, (unsigned)id, (unsigned)flags,
                    (unsigned)len);
        for (k = 0; k < len; ++k) {
            print_error(" %02X", (unsigned)bytes[k]);
        }
        print_error("\n");
        fail();
    }
}

#endif /* MDYN_TEST_CAN_UTIL_H */
