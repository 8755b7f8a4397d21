/*
 * test_socketcan_host.c - the SocketCAN transport's pieces that need no CAN
 * interface: kernel frame layout conversions (byte offsets of struct
 * can_frame / canfd_frame from linux/can.h), error-frame descriptions, and
 * open failing with a code and errno (never an abort) for an interface that
 * does not exist or a kernel without CAN.
 */
#define _GNU_SOURCE 1
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "mdyn/mdyn_socketcan.h"

static void test_to_from_kernel(void **state)
{
    unsigned char k[72];
    mdyn_can_frame f;
    mdyn_can_frame back;
    (void)state;
    memset(&f, 0, sizeof(f));
    f.id = 0x123u;
    f.len = 3u;
    f.data[0] = 1u;
    f.data[1] = 2u;
    f.data[2] = 3u;
    assert_int_equal(mdyn_socketcan_to_kernel(&f, 0, k), 16);
    /* can_id little-endian u32 at 0, len at 4, data at 8 */
    assert_int_equal(k[0], 0x23u);
    assert_int_equal(k[1], 0x01u);
    assert_int_equal(k[3], 0x00u);
    assert_int_equal(k[4], 3u);
    assert_int_equal(k[8], 1u);
    assert_int_equal(k[10], 3u);
    assert_int_equal(mdyn_socketcan_from_kernel(k, 16u, &back), MDYN_OK);
    assert_int_equal(back.id, 0x123u);
    assert_int_equal(back.len, 3u);
    assert_memory_equal(back.data, f.data, 3u);
    f.flags = MDYN_CAN_FLAG_EXT | MDYN_CAN_FLAG_RTR;
    f.id = 0x1FFFFFFFu;
    assert_int_equal(mdyn_socketcan_to_kernel(&f, 0, k), 16);
    assert_int_equal(k[3], 0xDFu); /* EFF 0x80000000 | RTR 0x40000000 | 0x1F... */
    assert_int_equal(mdyn_socketcan_from_kernel(k, 16u, &back), MDYN_OK);
    assert_int_equal(back.flags, MDYN_CAN_FLAG_EXT | MDYN_CAN_FLAG_RTR);
    f.flags = MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_BRS;
    f.id = 0x10u;
    f.len = 64u;
    assert_int_equal(mdyn_socketcan_to_kernel(&f, 0, k), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(mdyn_socketcan_to_kernel(&f, 1, k), 72);
    assert_int_equal(k[4], 64u);
    assert_int_equal(k[5] & 0x01u, 0x01u); /* CANFD_BRS */
    assert_int_equal(mdyn_socketcan_from_kernel(k, 72u, &back), MDYN_OK);
    assert_int_equal(back.flags, MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_BRS);
    f.len = 33u;
    assert_int_equal(mdyn_socketcan_to_kernel(&f, 1, k), MDYN_ERR_CAN_BAD_FRAME);
    /* an error frame (CAN_ERR_FLAG 0x20000000 | BUSOFF 0x40) */
    memset(k, 0, sizeof(k));
    k[0] = 0x40u;
    k[3] = 0x20u;
    k[4] = 8u;
    assert_int_equal(mdyn_socketcan_from_kernel(k, 16u, &back), MDYN_OK);
    assert_int_equal(back.flags, MDYN_CAN_FLAG_ERR);
    assert_int_equal(back.id, MDYN_SOCKETCAN_ERR_BUSOFF);
    k[4] = 9u;
    assert_int_equal(mdyn_socketcan_from_kernel(k, 16u, &back), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(mdyn_socketcan_from_kernel(k, 15u, &back), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(mdyn_socketcan_from_kernel(NULL, 16u, &back), MDYN_ERR_NULL);
}

static void test_describe(void **state)
{
    mdyn_can_frame f;
    char buf[128];
    char small[8];
    (void)state;
    memset(&f, 0, sizeof(f));
    assert_int_equal(mdyn_socketcan_describe_error(&f, buf, sizeof(buf)), MDYN_ERR_CAN_BAD_FRAME);
    f.flags = MDYN_CAN_FLAG_ERR;
    f.len = 8u;
    assert_true(mdyn_socketcan_describe_error(&f, buf, sizeof(buf)) > 0);
    assert_string_equal(buf, "unspecified error");
    f.id = MDYN_SOCKETCAN_ERR_BUSOFF | MDYN_SOCKETCAN_ERR_CRTL | MDYN_SOCKETCAN_ERR_ACK;
    f.data[1] = 0x01u | 0x20u;
    assert_true(mdyn_socketcan_describe_error(&f, buf, sizeof(buf)) > 0);
    assert_string_equal(buf, "controller: rx-overflow tx-passive; no-ack; bus-off");
    assert_int_equal(mdyn_socketcan_describe_error(&f, small, sizeof(small)), (int)strlen(buf));
    assert_string_equal(small, "control");
}

static void test_open_fails_cleanly(void **state)
{
    mdyn_socketcan s;
    mdyn_socketcan_options o;
    mdyn_can_frame f;
    int rc;
    (void)state;
    mdyn_socketcan_options_init(&o, "mdynnone0");
    rc = mdyn_socketcan_open(&s, &o);
    /* a kernel without CAN: EAFNOSUPPORT; with CAN: no such interface */
    assert_true(((rc == MDYN_ERR_CAN_OS) && (mdyn_socketcan_errno(&s) == EAFNOSUPPORT)) ||
                ((rc == MDYN_ERR_CAN_IFACE_DOWN) && (mdyn_socketcan_errno(&s) == ENODEV)));
    memset(&f, 0, sizeof(f));
    assert_int_equal(mdyn_socketcan_send(&s, &f), MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(mdyn_socketcan_receive(&s, &f, 0u), MDYN_ERR_CAN_IFACE_DOWN);
    mdyn_socketcan_close(&s);
    mdyn_socketcan_close(NULL);
    assert_int_equal(mdyn_socketcan_get_stats(NULL) == NULL, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_to_from_kernel),
        cmocka_unit_test(test_describe),
        cmocka_unit_test(test_open_fails_cleanly),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
