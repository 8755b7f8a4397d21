/* test_transport.c - see test_transport.h. */
#include "test_transport.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

/* A frame the library puts on the bus must be one a controller can send;
 * checking here catches an encoder bug in every test that sends. */
static void check_sendable(const mdyn_can_frame *f)
{
    const int fd = (f->flags & MDYN_CAN_FLAG_FD) != 0U;
    const int ext = (f->flags & MDYN_CAN_FLAG_EXT) != 0U;
    const uint32_t id_max = ext ? MDYN_CAN_EXT_ID_MAX : MDYN_CAN_STD_ID_MAX;
    if ((f->len > (fd ? MDYN_CAN_MAX_DLEN : MDYN_CAN_CLASSIC_DLEN)) || (f->id > id_max) ||
        ((f->flags & MDYN_CAN_FLAG_ERR) != 0U) || (fd && ((f->flags & MDYN_CAN_FLAG_RTR) != 0U))) {
        fail_msg("test_transport: send of a malformed frame: id %X flags %02X len %u", (unsigned)f->id,
                 (unsigned)f->flags, (unsigned)f->len);
    }
}

static int tt_send(void *ctx, const mdyn_can_frame *f)
{
    test_transport *t = (test_transport *)ctx;
    const int call = t->send_calls++;
    assert_non_null(f);
    check_sendable(f);
    if (call == t->fail_send_at) {
        t->fail_send_at = -1;
        return t->fail_send_rc;
    }
    t->sent[t->n_sent % TEST_TRANSPORT_LOG] = *f;
    t->n_sent++;
    if (t->on_send != NULL) {
        t->on_send(t->peer, f, t);
    }
    return MDYN_OK;
}

static int tt_receive(void *ctx, mdyn_can_frame *f, uint32_t timeout_us)
{
    test_transport *t = (test_transport *)ctx;
    assert_non_null(f);
    t->timeouts[t->receive_calls % TEST_TRANSPORT_LOG] = timeout_us;
    t->receive_calls++;
    if (t->fail_receive_rc != 0) {
        const int rc = t->fail_receive_rc;
        t->fail_receive_rc = 0;
        return rc;
    }
    if (t->rx_head == t->rx_tail) {
        return 0;
    }
    *f = t->rx[t->rx_head % TEST_TRANSPORT_QUEUE];
    t->rx_head++;
    return 1;
}

static uint64_t tt_now(void *ctx) { return ((const test_transport *)ctx)->now; }

void test_transport_init(test_transport *t)
{
    memset(t, 0, sizeof *t);
    t->fail_send_at = -1;
    t->iface.ctx = t;
    t->iface.send = tt_send;
    t->iface.receive = tt_receive;
    t->iface.now_us = tt_now;
}

void test_transport_set_peer(test_transport *t, test_transport_peer_fn on_send, void *peer)
{
    t->on_send = on_send;
    t->peer = peer;
}

void test_transport_push(test_transport *t, const mdyn_can_frame *f)
{
    mdyn_can_frame *slot;
    if (t->rx_tail - t->rx_head >= TEST_TRANSPORT_QUEUE) {
        fail_msg("test_transport: receive queue full (%d frames waiting): the code under test "
                 "does not drain it, or TEST_TRANSPORT_QUEUE is too small",
                 TEST_TRANSPORT_QUEUE);
    }
    slot = &t->rx[t->rx_tail % TEST_TRANSPORT_QUEUE];
    *slot = *f;
    if (slot->timestamp_us == 0U) {
        slot->timestamp_us = t->now;
    }
    t->rx_tail++;
}

int test_transport_pending(const test_transport *t) { return t->rx_tail - t->rx_head; }

void test_transport_fail_send(test_transport *t, int n, int rc)
{
    if ((n < 0) || (rc >= 0)) {
        fail_msg("test_transport_fail_send(n %d, rc %d): want n >= 0 and a negative code", n, rc);
    }
    t->fail_send_rc = rc;
    t->fail_send_at = (n == 0) ? -1 : (t->send_calls + n - 1);
}

void test_transport_fail_receive(test_transport *t, int rc)
{
    if (rc >= 0) {
        fail_msg("test_transport_fail_receive(rc %d): want a negative code", rc);
    }
    t->fail_receive_rc = rc;
}

/* Fails unless entry k of a log that has seen n entries is still kept. */
static void check_logged(const char *what, int k, int n)
{
    if ((k < 0) || (k >= n)) {
        fail_msg("test_transport: %s %d asked for, %d so far", what, k, n);
    }
    if (k < n - TEST_TRANSPORT_LOG) {
        fail_msg("test_transport: %s %d overwritten (the log keeps the last %d of %d)", what, k,
                 TEST_TRANSPORT_LOG, n);
    }
}

const mdyn_can_frame *test_transport_sent(const test_transport *t, int k)
{
    check_logged("sent frame", k, t->n_sent);
    return &t->sent[k % TEST_TRANSPORT_LOG];
}

const mdyn_can_frame *test_transport_next_sent(const test_transport *t, int *cursor)
{
    if (*cursor >= t->n_sent) {
        return NULL;
    }
    return test_transport_sent(t, (*cursor)++);
}

uint32_t test_transport_timeout(const test_transport *t, int k)
{
    check_logged("receive call", k, t->receive_calls);
    return t->timeouts[k % TEST_TRANSPORT_LOG];
}
