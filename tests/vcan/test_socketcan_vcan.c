/*
 * test_socketcan_vcan.c - the SocketCAN transport against the kernel's CAN
 * stack on vcan0: two endpoints (two sockets) exchange classic and FD
 * frames; kernel filters; timeouts; timestamps; error frames (injected with
 * a raw socket, since vcan itself never produces them); the drop counter;
 * the bounded retry on a full queue; interface down/up and delete/re-add.
 * Needs vcan0 up; the down/up cases need root (skipped otherwise).
 */
#define _GNU_SOURCE 1

#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/socket.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include <cmocka.h>

#include "mdyn/mdyn_socketcan.h"

#define IFACE "vcan0"

static int sh(const char *fmt, ...)
{
    char cmd[256];
    va_list ap;
    va_start(ap, fmt);
    (void)vsnprintf(cmd, sizeof(cmd), fmt, ap);
    va_end(ap);
    return system(cmd);
}

static void open_ep(mdyn_socketcan *s, const char *ifname, int want_fd, const mdyn_socketcan_filter *f, size_t nf)
{
    mdyn_socketcan_options o;
    int rc;
    mdyn_socketcan_options_init(&o, ifname);
    o.want_fd = want_fd;
    o.filters = f;
    o.n_filters = nf;
    rc = mdyn_socketcan_open(s, &o);
    if (rc != MDYN_OK) {
        print_error("open %s: %s (errno %d %s)\n", ifname, mdyn_can_strerror(rc), mdyn_socketcan_errno(s),
                    strerror(mdyn_socketcan_errno(s)));
    }
    assert_int_equal(rc, MDYN_OK);
}

/* Reads and discards whatever is queued. */
static void drain(mdyn_socketcan *s)
{
    mdyn_can_frame f;
    while (mdyn_socketcan_receive(s, &f, 0u) == 1) {
    }
}

static mdyn_can_frame mk(uint32_t id, uint8_t flags, uint8_t len, uint8_t seed)
{
    mdyn_can_frame f;
    unsigned int i;
    memset(&f, 0, sizeof(f));
    f.id = id;
    f.flags = flags;
    f.len = len;
    for (i = 0u; i < len; i++) {
        f.data[i] = (uint8_t)(seed + (i * 17u));
    }
    return f;
}

static void assert_same(const mdyn_can_frame *a, const mdyn_can_frame *b)
{
    assert_int_equal(a->id, b->id);
    assert_int_equal(a->flags, b->flags);
    assert_int_equal(a->len, b->len);
    if ((a->flags & MDYN_CAN_FLAG_RTR) == 0u) {
        assert_memory_equal(a->data, b->data, a->len);
    }
}

static int is_root(void)
{
    return geteuid() == 0;
}

/* Sends a raw kernel error frame on ifname through a plain socket. */
static void inject_error(const char *ifname, uint32_t cls, const uint8_t data[8])
{
    struct sockaddr_can addr;
    struct can_frame k;
    struct ifreq ifr;
    int sock = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    assert_true(sock >= 0);
    memset(&ifr, 0, sizeof(ifr));
    (void)snprintf(ifr.ifr_name, sizeof(ifr.ifr_name), "%s", ifname);
    assert_int_equal(ioctl(sock, SIOCGIFINDEX, &ifr), 0);
    memset(&addr, 0, sizeof(addr));
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    assert_int_equal(bind(sock, (struct sockaddr *)&addr, sizeof(addr)), 0);
    memset(&k, 0, sizeof(k));
    k.can_id = CAN_ERR_FLAG | cls;
    k.len = CAN_ERR_DLC;
    memcpy(k.data, data, 8u);
    assert_int_equal(write(sock, &k, sizeof(k)), (int)sizeof(k));
    close(sock);
}

/* Two endpoints exchange classic, extended, remote and FD frames, byte-exact. */
static void test_exchange(void **state)
{
    mdyn_socketcan a;
    mdyn_socketcan b;
    mdyn_can_frame out[6];
    mdyn_can_frame in;
    unsigned int i;
    (void)state;
    open_ep(&a, IFACE, 1, NULL, 0u);
    open_ep(&b, IFACE, 1, NULL, 0u);
    assert_int_equal(mdyn_socketcan_is_fd(&a), 1);
    out[0] = mk(0x123u, 0u, 8u, 1u);
    out[1] = mk(0x1ABCDEF0u & MDYN_CAN_EXT_ID_MAX, MDYN_CAN_FLAG_EXT, 3u, 7u);
    out[2] = mk(0x7FFu, MDYN_CAN_FLAG_RTR, 4u, 0u);
    out[3] = mk(0x001u, 0u, 0u, 0u);
    out[4] = mk(0x321u, MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_BRS, 64u, 9u);
    out[5] = mk(0x10000u, MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_EXT, 12u, 3u);
    for (i = 0u; i < 6u; i++) {
        assert_int_equal(mdyn_socketcan_send(&a, &out[i]), MDYN_OK);
    }
    for (i = 0u; i < 6u; i++) {
        assert_int_equal(mdyn_socketcan_receive(&b, &in, 1000000u), 1);
        assert_same(&in, &out[i]);
    }
    /* a's own frames do not come back (recv_own_msgs off) */
    assert_int_equal(mdyn_socketcan_receive(&a, &in, 0u), 0);
    assert_int_equal(mdyn_socketcan_get_stats(&a)->tx_frames, 6u);
    assert_int_equal(mdyn_socketcan_get_stats(&b)->rx_frames, 6u);
    /* invalid frames are refused before the kernel sees them */
    in = mk(0x800u, 0u, 1u, 0u);
    assert_int_equal(mdyn_socketcan_send(&a, &in), MDYN_ERR_CAN_BAD_FRAME);
    in = mk(0x100u, MDYN_CAN_FLAG_FD, 13u, 0u);
    assert_int_equal(mdyn_socketcan_send(&a, &in), MDYN_ERR_CAN_BAD_FRAME);
    in = mk(0x100u, 0u, 9u, 0u);
    assert_int_equal(mdyn_socketcan_send(&a, &in), MDYN_ERR_CAN_BAD_FRAME);
    in = mk(0x100u, MDYN_CAN_FLAG_ERR, 8u, 0u);
    assert_int_equal(mdyn_socketcan_send(&a, &in), MDYN_ERR_CAN_BAD_FRAME);
    mdyn_socketcan_close(&a);
    mdyn_socketcan_close(&b);
    mdyn_socketcan_close(&b); /* harmless twice */
}

/* Kernel filters pass exactly the configured IDs (ID and std/ext kind). */
static void test_filters(void **state)
{
    static const mdyn_socketcan_filter f[3] = {
        {0x123u, 0u, 0u}, {0x1ABCDEu, 0u, MDYN_CAN_FLAG_EXT}, {0x200u, 0x7F0u, 0u}};
    mdyn_socketcan a;
    mdyn_socketcan b;
    mdyn_can_frame in;
    mdyn_can_frame fr;
    static const uint32_t ids[8] = {0x124u, 0x123u, 0x123u, 0x1ABCDEu, 0x1ABCDFu, 0x205u, 0x210u, 0x20Fu};
    static const uint8_t fl[8] = {0u, MDYN_CAN_FLAG_EXT, 0u, MDYN_CAN_FLAG_EXT, MDYN_CAN_FLAG_EXT, 0u, 0u, 0u};
    static const int pass[8] = {0, 0, 1, 1, 0, 1, 0, 1};
    unsigned int i;
    (void)state;
    open_ep(&a, IFACE, 0, NULL, 0u);
    open_ep(&b, IFACE, 0, f, 3u);
    for (i = 0u; i < 8u; i++) {
        fr = mk(ids[i], fl[i], 2u, (uint8_t)i);
        assert_int_equal(mdyn_socketcan_send(&a, &fr), MDYN_OK);
    }
    for (i = 0u; i < 8u; i++) {
        if (pass[i] != 0) {
            assert_int_equal(mdyn_socketcan_receive(&b, &in, 1000000u), 1);
            assert_int_equal(in.id, ids[i]);
            assert_int_equal(in.flags, fl[i]);
            assert_int_equal(in.data[0], i);
        }
    }
    assert_int_equal(mdyn_socketcan_receive(&b, &in, 20000u), 0);
    mdyn_socketcan_close(&a);
    mdyn_socketcan_close(&b);
}

/* A receive on an idle bus returns 0 after its timeout; 0 polls. */
static void test_timeout(void **state)
{
    mdyn_socketcan b;
    mdyn_can_frame in;
    uint64_t t0;
    uint64_t t1;
    (void)state;
    open_ep(&b, IFACE, 0, NULL, 0u);
    drain(&b);
    t0 = mdyn_socketcan_now_us();
    assert_int_equal(mdyn_socketcan_receive(&b, &in, 30000u), 0);
    t1 = mdyn_socketcan_now_us();
    assert_true((t1 - t0) >= 30000u);
    assert_true((t1 - t0) < 2000000u); /* generous: emulated guests are slow */
    assert_int_equal(mdyn_socketcan_receive(&b, &in, 0u), 0);
    assert_int_equal(mdyn_socketcan_receive(NULL, &in, 0u), MDYN_ERR_NULL);
    mdyn_socketcan_close(&b);
    assert_int_equal(mdyn_socketcan_receive(&b, &in, 0u), MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(mdyn_socketcan_send(&b, &in), MDYN_ERR_CAN_IFACE_DOWN);
}

/* Kernel timestamps fall between the send and the receive on our clock. */
static void test_timestamps(void **state)
{
    mdyn_socketcan a;
    mdyn_socketcan b;
    mdyn_can_frame fr = mk(0x55u, 0u, 1u, 0u);
    mdyn_can_frame in;
    uint64_t t0;
    uint64_t t1;
    uint64_t prev = 0u;
    unsigned int i;
    (void)state;
    open_ep(&a, IFACE, 0, NULL, 0u);
    open_ep(&b, IFACE, 0, NULL, 0u);
    for (i = 0u; i < 20u; i++) {
        t0 = mdyn_socketcan_now_us();
        assert_int_equal(mdyn_socketcan_send(&a, &fr), MDYN_OK);
        assert_int_equal(mdyn_socketcan_receive(&b, &in, 1000000u), 1);
        t1 = mdyn_socketcan_now_us();
        /* 1 ms slack for the realtime-to-monotonic mapping */
        assert_true(in.timestamp_us + 1000u >= t0);
        assert_true(in.timestamp_us <= t1 + 1000u);
        assert_true(in.timestamp_us + 1000u >= prev);
        prev = in.timestamp_us;
    }
    /* frames queued for a while carry their arrival time, not the read time */
    assert_int_equal(mdyn_socketcan_send(&a, &fr), MDYN_OK);
    t0 = mdyn_socketcan_now_us();
    usleep(50000);
    assert_int_equal(mdyn_socketcan_receive(&b, &in, 1000000u), 1);
    assert_true(in.timestamp_us <= t0 + 20000u);
    mdyn_socketcan_close(&a);
    mdyn_socketcan_close(&b);
}

/* Error frames: delivered when enabled (also to an FD socket), counted, and
 * the bus-off state follows bus-off and restart reports. */
static void test_error_frames(void **state)
{
    mdyn_socketcan b;
    mdyn_socketcan quiet;
    mdyn_socketcan_options o;
    mdyn_can_frame in;
    char text[128];
    static const uint8_t zero[8] = {0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u};
    static const uint8_t passive[8] = {0u, CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE, 0u, 0u, 0u, 0u, 0u, 0u};
    (void)state;
    open_ep(&b, IFACE, 1, NULL, 0u); /* FD socket: error frames are 16-byte reads */
    mdyn_socketcan_options_init(&o, IFACE);
    o.err_mask = 0u;
    assert_int_equal(mdyn_socketcan_open(&quiet, &o), MDYN_OK);
    drain(&b);
    inject_error(IFACE, CAN_ERR_BUSOFF, zero);
    assert_int_equal(mdyn_socketcan_receive(&b, &in, 1000000u), 1);
    assert_int_equal(in.flags, MDYN_CAN_FLAG_ERR);
    assert_int_equal(in.id, MDYN_SOCKETCAN_ERR_BUSOFF);
    assert_int_equal(in.len, 8u);
    assert_int_equal(mdyn_socketcan_is_bus_off(&b), 1);
    assert_int_equal(mdyn_socketcan_get_stats(&b)->bus_off, 1u);
    assert_true(mdyn_socketcan_describe_error(&in, text, sizeof(text)) > 0);
    assert_string_equal(text, "bus-off");
    inject_error(IFACE, CAN_ERR_CRTL, passive);
    assert_int_equal(mdyn_socketcan_receive(&b, &in, 1000000u), 1);
    assert_int_equal(in.id, MDYN_SOCKETCAN_ERR_CRTL);
    assert_int_equal(in.data[1], CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE);
    assert_true(mdyn_socketcan_describe_error(&in, text, sizeof(text)) > 0);
    assert_string_equal(text, "controller: rx-passive tx-passive");
    inject_error(IFACE, CAN_ERR_RESTARTED, zero);
    assert_int_equal(mdyn_socketcan_receive(&b, &in, 1000000u), 1);
    assert_int_equal(in.id, MDYN_SOCKETCAN_ERR_RESTARTED);
    assert_int_equal(mdyn_socketcan_is_bus_off(&b), 0);
    assert_int_equal(mdyn_socketcan_get_stats(&b)->rx_error_frames, 3u);
    assert_int_equal(mdyn_socketcan_get_stats(&b)->ctrl_problems, 1u);
    assert_int_equal(mdyn_socketcan_get_stats(&b)->restarts, 1u);
    /* the socket with error frames disabled saw none of them */
    assert_int_equal(mdyn_socketcan_receive(&quiet, &in, 20000u), 0);
    mdyn_socketcan_close(&b);
    mdyn_socketcan_close(&quiet);
}

/* A receive queue too small for a burst: the kernel's drop counter is read
 * and reported as an RX-overflow error frame; nothing is lost silently. */
static void test_drops(void **state)
{
    mdyn_socketcan a;
    mdyn_socketcan b;
    mdyn_socketcan_options o;
    mdyn_can_frame fr;
    mdyn_can_frame in;
    unsigned int i;
    unsigned int got = 0u;
    unsigned int reports = 0u;
    uint32_t reported = 0u;
    int rc;
    (void)state;
    open_ep(&a, IFACE, 0, NULL, 0u);
    mdyn_socketcan_options_init(&o, IFACE);
    o.rcvbuf_bytes = 1; /* the kernel's minimum */
    assert_int_equal(mdyn_socketcan_open(&b, &o), MDYN_OK);
    for (i = 0u; i < 400u; i++) {
        fr = mk(0x300u, 0u, 8u, (uint8_t)i);
        assert_int_equal(mdyn_socketcan_send(&a, &fr), MDYN_OK);
    }
    while ((rc = mdyn_socketcan_receive(&b, &in, 20000u)) == 1) {
        if ((in.flags & MDYN_CAN_FLAG_ERR) != 0u) {
            assert_int_equal(in.id, MDYN_SOCKETCAN_ERR_CRTL);
            assert_int_equal(in.data[1], MDYN_SOCKETCAN_CRTL_RX_OVERFLOW);
            reported += ((uint32_t)in.data[4] << 24) | ((uint32_t)in.data[5] << 16) | ((uint32_t)in.data[6] << 8) |
                        (uint32_t)in.data[7];
            reports++;
        } else {
            got++;
        }
    }
    assert_int_equal(rc, 0);
    /* The kernel hands the drop count over with the next frame it queues. */
    fr = mk(0x301u, 0u, 1u, 0u);
    assert_int_equal(mdyn_socketcan_send(&a, &fr), MDYN_OK);
    while ((rc = mdyn_socketcan_receive(&b, &in, 20000u)) == 1) {
        if ((in.flags & MDYN_CAN_FLAG_ERR) != 0u) {
            reported += ((uint32_t)in.data[4] << 24) | ((uint32_t)in.data[5] << 16) | ((uint32_t)in.data[6] << 8) |
                        (uint32_t)in.data[7];
            reports++;
        } else {
            got++;
        }
    }
    print_message("drops: %u received, %u dropped (%u reports)\n", got, (unsigned int)reported, reports);
    assert_true(reports >= 1u);
    assert_true(got >= 1u);
    assert_int_equal(got + reported, 401u);
    assert_int_equal(mdyn_socketcan_get_stats(&b)->rx_dropped, reported);
    mdyn_socketcan_close(&a);
    mdyn_socketcan_close(&b);
}

static int enobufs_left;
static long full_write(void *user, int sock, const void *buf, size_t len)
{
    (void)user;
    if (enobufs_left != 0) {
        if (enobufs_left > 0) {
            enobufs_left--;
        }
        errno = ENOBUFS;
        return -1;
    }
    return (long)write(sock, buf, len);
}

/* A full transmit queue is retried a bounded number of times and counted. */
static void test_tx_full(void **state)
{
    mdyn_socketcan a;
    mdyn_socketcan b;
    mdyn_can_frame fr = mk(0x42u, 0u, 2u, 5u);
    mdyn_can_frame in;
    static const uint8_t zero[8] = {0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u};
    (void)state;
    open_ep(&a, IFACE, 0, NULL, 0u);
    open_ep(&b, IFACE, 0, NULL, 0u);
    mdyn_socketcan_set_write_fn(&a, full_write, NULL);
    enobufs_left = 2;
    assert_int_equal(mdyn_socketcan_send(&a, &fr), MDYN_OK);
    assert_int_equal(mdyn_socketcan_get_stats(&a)->tx_retries, 2u);
    assert_int_equal(mdyn_socketcan_receive(&b, &in, 1000000u), 1);
    assert_same(&in, &fr);
    enobufs_left = -1; /* always full */
    assert_int_equal(mdyn_socketcan_send(&a, &fr), MDYN_ERR_CAN_TX_FULL);
    assert_int_equal(mdyn_socketcan_errno(&a), ENOBUFS);
    assert_int_equal(mdyn_socketcan_get_stats(&a)->tx_retries, 5u);
    assert_int_equal(mdyn_socketcan_get_stats(&a)->tx_full, 1u);
    /* while the controller reports bus-off, a full queue says so */
    inject_error(IFACE, CAN_ERR_BUSOFF, zero);
    assert_int_equal(mdyn_socketcan_receive(&a, &in, 1000000u), 1);
    assert_int_equal(mdyn_socketcan_send(&a, &fr), MDYN_ERR_CAN_BUS_OFF);
    enobufs_left = 0;
    mdyn_socketcan_set_write_fn(&a, NULL, NULL);
    assert_int_equal(mdyn_socketcan_send(&a, &fr), MDYN_OK);
    mdyn_socketcan_close(&a);
    mdyn_socketcan_close(&b);
}

/* Waits (bounded) until a frame arrives on s, sending probes from tx. */
static int recover_and_receive(mdyn_socketcan *tx, mdyn_socketcan *rx, mdyn_can_frame *in)
{
    mdyn_can_frame fr = mk(0x77u, 0u, 1u, 0x5Au);
    int i;
    for (i = 0; i < 200; i++) {
        (void)mdyn_socketcan_send(tx, &fr);
        if (mdyn_socketcan_receive(rx, in, 10000u) == 1) {
            return 1;
        }
    }
    return 0;
}

/* ip link set down / up: noticed, reported, reopened, traffic resumes. */
static void test_down_up(void **state)
{
    mdyn_socketcan a;
    mdyn_socketcan b;
    mdyn_can_frame fr = mk(0x66u, 0u, 1u, 1u);
    mdyn_can_frame in;
    int rc;
    (void)state;
    if (!is_root()) {
        skip();
    }
    open_ep(&a, IFACE, 0, NULL, 0u);
    open_ep(&b, IFACE, 0, NULL, 0u);
    assert_int_equal(sh("ip link set " IFACE " down"), 0);
    rc = mdyn_socketcan_receive(&b, &in, 50000u);
    assert_int_equal(rc, MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(mdyn_socketcan_is_down(&b), 1);
    assert_int_equal(mdyn_socketcan_send(&a, &fr), MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(mdyn_socketcan_receive(&b, &in, 0u), MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(sh("ip link set " IFACE " up"), 0);
    assert_int_equal(recover_and_receive(&a, &b, &in), 1);
    assert_int_equal(in.id, 0x77u);
    assert_int_equal(mdyn_socketcan_is_down(&b), 0);
    assert_true(mdyn_socketcan_get_stats(&b)->iface_down >= 1u);
    assert_true(mdyn_socketcan_get_stats(&b)->reopens >= 1u);
    /* down and up again between two calls: still recovered */
    assert_int_equal(sh("ip link set " IFACE " down && ip link set " IFACE " up"), 0);
    assert_int_equal(recover_and_receive(&a, &b, &in), 1);
    mdyn_socketcan_close(&a);
    mdyn_socketcan_close(&b);
}

/* The interface deleted and created again (a USB adapter unplugged and
 * plugged back): the handle rebinds to the new interface. Also a classic-only
 * interface (MTU 16) keeps an FD request classic. */
static void test_delete_readd(void **state)
{
    mdyn_socketcan a;
    mdyn_socketcan b;
    mdyn_can_frame fr = mk(0x100u, MDYN_CAN_FLAG_FD, 16u, 1u);
    mdyn_can_frame in;
    (void)state;
    if (!is_root() || (sh("ip link add dev vcan9 type vcan 2>/dev/null && ip link set vcan9 mtu 16 && ip link set vcan9 up") != 0)) {
        skip();
    }
    open_ep(&a, "vcan9", 1, NULL, 0u);
    open_ep(&b, "vcan9", 1, NULL, 0u);
    assert_int_equal(mdyn_socketcan_is_fd(&a), 0);
    assert_int_equal(mdyn_socketcan_send(&a, &fr), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(sh("ip link del dev vcan9"), 0);
    assert_int_equal(mdyn_socketcan_receive(&b, &in, 20000u), MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(sh("ip link add dev vcan9 type vcan && ip link set vcan9 up"), 0);
    assert_int_equal(recover_and_receive(&a, &b, &in), 1);
    assert_int_equal(in.id, 0x77u);
    /* the new interface has the default MTU 72: the reopened handle is FD */
    assert_int_equal(mdyn_socketcan_is_fd(&a), 1);
    assert_int_equal(mdyn_socketcan_send(&a, &fr), MDYN_OK);
    mdyn_socketcan_close(&a);
    mdyn_socketcan_close(&b);
    (void)sh("ip link del dev vcan9");
}

/* Open failures are codes with errno kept. */
static void test_open_errors(void **state)
{
    mdyn_socketcan s;
    mdyn_socketcan_options o;
    mdyn_socketcan_filter many[MDYN_SOCKETCAN_MAX_FILTERS + 1u];
    (void)state;
    memset(many, 0, sizeof(many));
    mdyn_socketcan_options_init(&o, "mdynnone0");
    assert_int_equal(mdyn_socketcan_open(&s, &o), MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(mdyn_socketcan_errno(&s), ENODEV);
    mdyn_socketcan_close(&s);
    o.ifname = "";
    assert_int_equal(mdyn_socketcan_open(&s, &o), MDYN_ERR_CAN_BAD_CONFIG);
    o.ifname = "a-very-long-interface-name";
    assert_int_equal(mdyn_socketcan_open(&s, &o), MDYN_ERR_CAN_BAD_CONFIG);
    o.ifname = IFACE;
    o.filters = many;
    o.n_filters = MDYN_SOCKETCAN_MAX_FILTERS + 1u;
    assert_int_equal(mdyn_socketcan_open(&s, &o), MDYN_ERR_CAN_BAD_CONFIG);
    many[0].id = 0x800u;
    o.n_filters = 1u;
    assert_int_equal(mdyn_socketcan_open(&s, &o), MDYN_ERR_CAN_BAD_CONFIG);
    many[0].id = 0x7FFu;
    many[0].flags = MDYN_CAN_FLAG_RTR;
    assert_int_equal(mdyn_socketcan_open(&s, &o), MDYN_ERR_CAN_BAD_CONFIG);
    many[0].flags = 0u;
    o.err_mask = 0x400u;
    assert_int_equal(mdyn_socketcan_open(&s, &o), MDYN_ERR_CAN_BAD_CONFIG);
    o.err_mask = MDYN_SOCKETCAN_ERR_ALL;
    assert_int_equal(mdyn_socketcan_open(&s, &o), MDYN_OK);
    mdyn_socketcan_close(&s);
    assert_int_equal(mdyn_socketcan_open(&s, NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_socketcan_open(NULL, &o), MDYN_ERR_NULL);
    if (is_root()) {
        assert_int_equal(sh("ip link add dev vcan8 type vcan"), 0); /* created down */
        o.ifname = "vcan8";
        o.n_filters = 0u;
        assert_int_equal(mdyn_socketcan_open(&s, &o), MDYN_ERR_CAN_IFACE_DOWN);
        assert_int_equal(mdyn_socketcan_errno(&s), ENETDOWN);
        (void)sh("ip link del dev vcan8");
    }
}

/* The transport contract over the handle. */
static void test_transport(void **state)
{
    mdyn_socketcan a;
    mdyn_socketcan b;
    mdyn_can_transport ta;
    mdyn_can_transport tb;
    mdyn_can_frame fr = mk(0x11u, 0u, 4u, 2u);
    mdyn_can_frame in;
    uint64_t t0;
    (void)state;
    open_ep(&a, IFACE, 0, NULL, 0u);
    open_ep(&b, IFACE, 0, NULL, 0u);
    assert_int_equal(mdyn_socketcan_transport(&a, &ta), MDYN_OK);
    assert_int_equal(mdyn_socketcan_transport(&b, &tb), MDYN_OK);
    assert_int_equal(mdyn_socketcan_transport(NULL, &tb), MDYN_ERR_NULL);
    t0 = ta.now_us(ta.ctx);
    assert_int_equal(ta.send(ta.ctx, &fr), MDYN_OK);
    assert_int_equal(tb.receive(tb.ctx, &in, 1000000u), 1);
    assert_same(&in, &fr);
    assert_true(tb.now_us(tb.ctx) >= t0);
    mdyn_socketcan_close(&a);
    mdyn_socketcan_close(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exchange),     cmocka_unit_test(test_filters),      cmocka_unit_test(test_timeout),
        cmocka_unit_test(test_timestamps),   cmocka_unit_test(test_error_frames), cmocka_unit_test(test_drops),
        cmocka_unit_test(test_tx_full),      cmocka_unit_test(test_down_up),      cmocka_unit_test(test_delete_readd),
        cmocka_unit_test(test_open_errors),  cmocka_unit_test(test_transport),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
