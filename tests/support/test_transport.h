/*
 * test_transport.h - the in-memory CAN transport of the tests: an
 * implementation of the mdyn_can_transport contract (mdyn/mdyn_can.h) with
 * a receive queue the test fills, a log of the frames sent, a clock the test
 * sets, injectable send and receive failures, a log of the timeouts the
 * receive calls asked for, and an optional peer: a simulated device called
 * on every frame sent, which answers by pushing frames.
 *
 * Misuse and overflow fail the running CMocka test (fail_msg) instead of
 * losing frames silently. Frame helpers (tc_frame, tc_expect_frame) are in
 * test_can_util.h.
 *
 * Use:
 *     static test_transport tt;          (about 170 kB: static or in a rig)
 *     test_transport_init(&tt);
 *     mdyn_jointbus_init(&bus, joints, n, &tt.iface);
 *     tt.now = 1000;                     the clock the code under test sees
 *     test_transport_push(&tt, &reply);  what the next receive() returns
 *     test_transport_sent(&tt, 0)        the first frame sent
 */
#ifndef MDYN_TEST_TRANSPORT_H
#define MDYN_TEST_TRANSPORT_H

#include <stdint.h>

#include "mdyn/mdyn_can.h"

/* Frames waiting for receive(). Generous: the longest burst of the suites
 * (seven joints answering, the CiA 402 drive's PDOs) is far below it. */
#define TEST_TRANSPORT_QUEUE 1024
/* Sent frames and receive timeouts kept: the most recent ones. Long loops
 * (seconds of 1 kHz control) send far more; only reading a frame that has
 * been overwritten fails. */
#define TEST_TRANSPORT_LOG 1024

typedef struct test_transport test_transport;

/*
 * A simulated device on the bus: called by send() on every frame it
 * accepts (after logging it; not for an injected failure), with the peer
 * pointer given to test_transport_set_peer. It answers by pushing frames
 * onto t (test_transport_push) and must not call send().
 */
typedef void (*test_transport_peer_fn)(void *peer, const mdyn_can_frame *f, test_transport *t);

struct test_transport {
    /* The transport to hand to the code under test; its ctx points here. */
    mdyn_can_transport iface;
    /* The clock: now_us() returns it, push stamps with it. Only the test
     * moves it (receive never waits, so time does not pass by itself). */
    uint64_t now;
    /* Counters the tests read (never write). */
    int n_sent;        /* frames send() accepted (logged) */
    int send_calls;    /* send() calls, failed ones included */
    int receive_calls; /* receive() calls, failed ones included */
    /* Private: use the functions below. */
    int fail_send_at;    /* index (in send_calls) of the send that fails; -1: none */
    int fail_send_rc;    /* its code */
    int fail_receive_rc; /* non-zero: the next receive returns it */
    test_transport_peer_fn on_send;
    void *peer;
    int rx_head; /* frames popped so far */
    int rx_tail; /* frames pushed so far */
    mdyn_can_frame rx[TEST_TRANSPORT_QUEUE];
    mdyn_can_frame sent[TEST_TRANSPORT_LOG];  /* ring: frame k at k % LOG */
    uint32_t timeouts[TEST_TRANSPORT_LOG];    /* ring: receive call k at k % LOG */
};

/*
 * Empties *t: no frames, clock 0, no failures armed, no peer; sets
 * t->iface to t's send, receive and now_us. The transport's behaviour:
 * - send() fails the test on a malformed frame (length beyond 8, or 64 for
 *   FD; an ID beyond 11 or 29 bits; the error flag; RTR with FD), returns
 *   an armed failure's code without logging, else logs the frame, calls the
 *   peer, and returns MDYN_OK.
 * - receive() logs timeout_us, returns an armed failure's code once, else
 *   pops the oldest pushed frame (1) or returns 0 at once when none waits.
 * - now_us() returns t->now.
 */
void test_transport_init(test_transport *t);

/* Sets the simulated device called on every frame sent (NULL: none). */
void test_transport_set_peer(test_transport *t, test_transport_peer_fn on_send, void *peer);

/*
 * Queues *f for receive(), stamped with t->now when its timestamp_us is 0
 * (as a driver stamps arrival; a non-zero stamp is kept). Fails the test
 * when TEST_TRANSPORT_QUEUE frames are already waiting.
 */
void test_transport_push(test_transport *t, const mdyn_can_frame *f);

/* Frames pushed and not yet received. */
int test_transport_pending(const test_transport *t);

/*
 * Arms a send failure: the n-th send() call from now (1: the next one)
 * returns rc (negative) and does not log the frame; one call only. n = 0
 * disarms. Fails the test for n < 0 or rc >= 0.
 */
void test_transport_fail_send(test_transport *t, int n, int rc);

/* The next receive() call returns rc (negative) once, before any frame.
 * Fails the test for rc >= 0. */
void test_transport_fail_receive(test_transport *t, int rc);

/*
 * The k-th frame send() accepted (0-based, counting since init). Fails the
 * test unless 0 <= k < n_sent and the frame is still in the log (k >=
 * n_sent - TEST_TRANSPORT_LOG). The pointer is valid until the next send.
 */
const mdyn_can_frame *test_transport_sent(const test_transport *t, int k);

/*
 * For a device that handles the sent frames later than send() time (a bus
 * with latency): the frame at *cursor, advancing *cursor, or NULL when the
 * device has seen every frame sent. Start with *cursor = 0 (or n_sent).
 * Fails like test_transport_sent when the device fell behind the log.
 */
const mdyn_can_frame *test_transport_next_sent(const test_transport *t, int *cursor);

/* The timeout_us of the k-th receive() call (0-based); fails the test
 * unless it was made and is still in the log (as test_transport_sent). */
uint32_t test_transport_timeout(const test_transport *t, int k);

#endif /* MDYN_TEST_TRANSPORT_H */
