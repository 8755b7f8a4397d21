/*
 * test_can_util.h - helpers of the CAN tests: frames from byte lists, frame
 * comparison with a readable dump, and an in-memory transport (a receive
 * queue the test fills, a log of sent frames, a settable clock, injectable
 * send and receive failures). Header-only (static inline) so that every
 * test program stays one file.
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

/* ---- in-memory transport ---- */
#define TC_QUEUE 256

typedef struct tc_bus {
    mdyn_can_frame rx[TC_QUEUE]; /* frames receive() hands out, in order */
    int rx_head;
    int rx_tail;
    mdyn_can_frame tx[TC_QUEUE]; /* frames send() accepted */
    int n_tx;
    uint64_t now;     /* the clock */
    int fail_send_at; /* the send with this index (0-based count of calls) fails; -1 never */
    int send_calls;
    int send_rc;                 /* code of the failing send */
    int receive_rc;              /* if non-zero, the next receive returns it once */
    uint32_t timeouts[TC_QUEUE]; /* timeout of each receive call */
    int receive_calls;
} tc_bus;

static inline int tc_send(void *ctx, const mdyn_can_frame *f)
{
    tc_bus *b = (tc_bus *)ctx;
    int call = b->send_calls++;
    if (call == b->fail_send_at) {
        return b->send_rc;
    }
    if (b->n_tx < TC_QUEUE) {
        b->tx[b->n_tx++] = *f;
    }
    return MDYN_OK;
}

static inline int tc_receive(void *ctx, mdyn_can_frame *f, uint32_t timeout_us)
{
    tc_bus *b = (tc_bus *)ctx;
    if (b->receive_calls < TC_QUEUE) {
        b->timeouts[b->receive_calls] = timeout_us;
    }
    b->receive_calls++;
    if (b->receive_rc != 0) {
        int rc = b->receive_rc;
        b->receive_rc = 0;
        return rc;
    }
    if (b->rx_head == b->rx_tail) {
        return 0;
    }
    *f = b->rx[b->rx_head % TC_QUEUE];
    b->rx_head++;
    return 1;
}

static inline uint64_t tc_now(void *ctx)
{
    return ((tc_bus *)ctx)->now;
}

static inline void tc_init(tc_bus *b, mdyn_can_transport *t)
{
    memset(b, 0, sizeof *b);
    b->fail_send_at = -1;
    b->send_rc = MDYN_ERR_CAN_TX_FULL;
    t->ctx = b;
    t->send = tc_send;
    t->receive = tc_receive;
    t->now_us = tc_now;
}

static inline void tc_push(tc_bus *b, const mdyn_can_frame *f)
{
    b->rx[b->rx_tail % TC_QUEUE] = *f;
    b->rx_tail++;
}

#endif /* MDYN_TEST_CAN_UTIL_H */
