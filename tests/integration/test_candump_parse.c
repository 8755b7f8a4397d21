/*
 * test_candump_parse.c - the candump log format on the host (no CAN
 * interface): lines worked out by hand from the format can-utils writes,
 * every error path naming its column, format -> parse round trips, and an
 * offline replay on the virtual clock.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "mdyn/mdyn_candump.h"

static int parse(const char *s, mdyn_candump_record *r, mdyn_candump_error *e)
{
    return mdyn_candump_parse_line(s, strlen(s), r, e);
}

static void test_good_lines(void **state)
{
    mdyn_candump_record r;
    mdyn_candump_error e;
    (void)state;
    assert_int_equal(parse("(1436509052.249713) vcan0 123#DEADBEEF\n", &r, &e), 1);
    assert_true(r.time_us == 1436509052249713ULL);
    assert_string_equal(r.iface, "vcan0");
    assert_int_equal(r.frame.id, 0x123u);
    assert_int_equal(r.frame.flags, 0u);
    assert_int_equal(r.frame.len, 4u);
    assert_int_equal(r.frame.data[0], 0xDEu);
    assert_int_equal(r.frame.data[3], 0xEFu);
    assert_int_equal(parse("(1.5) can0 12345678#0011", &r, &e), 1);
    assert_true(r.time_us == 1500000u);
    assert_int_equal(r.frame.flags, MDYN_CAN_FLAG_EXT);
    assert_int_equal(r.frame.id, 0x12345678u);
    assert_int_equal(parse("(1.000001) c 123#R", &r, &e), 1);
    assert_int_equal(r.frame.flags, MDYN_CAN_FLAG_RTR);
    assert_int_equal(r.frame.len, 0u);
    assert_int_equal(parse("(1.000001) c 123#r4", &r, &e), 1);
    assert_int_equal(r.frame.len, 4u);
    assert_int_equal(parse("(1.0) c 321##1" "00112233445566778899AABB", &r, &e), 1);
    assert_int_equal(r.frame.flags, MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_BRS);
    assert_int_equal(r.frame.len, 12u);
    assert_int_equal(r.frame.data[11], 0xBBu);
    assert_int_equal(parse("(1.0) c 20000040#0000000000000000", &r, &e), 1);
    assert_int_equal(r.frame.flags, MDYN_CAN_FLAG_ERR);
    assert_int_equal(r.frame.id, 0x40u);
    assert_int_equal(parse("(1.123456789) c 7ff#aa.bb.cc T\r\n", &r, &e), 1);
    assert_true(r.time_us == 1123456u);
    assert_int_equal(r.frame.id, 0x7FFu);
    assert_int_equal(r.frame.len, 3u);
    assert_int_equal(parse("(2.0) c 001#1122334455667788_9", &r, &e), 1);
    assert_int_equal(r.frame.len, 8u);
    assert_int_equal(parse("   # a comment", &r, &e), 0);
    assert_int_equal(parse("", &r, &e), 0);
    assert_int_equal(parse("(1.0) c 123#", &r, &e), 1);
    assert_int_equal(r.frame.len, 0u);
}

static void bad(const char *line, unsigned int column, const char *words)
{
    mdyn_candump_record r;
    mdyn_candump_error e;
    if (parse(line, &r, &e) != MDYN_ERR_CAN_BAD_FRAME) {
        print_error("accepted: %s\n", line);
    }
    assert_int_equal(parse(line, &r, &e), MDYN_ERR_CAN_BAD_FRAME);
    if (e.column != column || strstr(e.message, words) == NULL) {
        print_error("'%s': column %u '%s'\n", line, e.column, e.message);
    }
    assert_int_equal(e.column, column);
    assert_non_null(strstr(e.message, words));
}

static void test_bad_lines(void **state)
{
    (void)state;
    bad("1.0) c 123#00", 1u, "'('");
    bad("(.5) c 123#00", 2u, "seconds");
    bad("(1) c 123#00", 3u, "'.'");
    bad("(1.) c 123#00", 4u, "fractional");
    bad("(1.0123456789) c 123#00", 13u, "9 fractional");
    bad("(1.0 c 123#00", 5u, "')'");
    bad("(1.0)c 123#00", 6u, "space");
    bad("(1.0) c", 8u, "frame");
    bad("(1.0) c 800#00", 9u, "7FF");
    bad("(1.0) c 40000000#00", 9u, "1FFFFFFF");
    bad("(1.0) c 1234#00", 9u, "3 hex digits");
    bad("(1.0) c 123", 12u, "'#'");
    bad("(1.0) c 123#0", 14u, "two hex digits");
    bad("(1.0) c 123#001122334455667788", 29u, "more than 8");
    bad("(1.0) c 123##", 14u, "flags");
    bad("(1.0) c 123##0112233445566778899", 15u, "CAN FD payload");
    bad("(1.0) c 123#R9", 14u, "DLC above 8");
    bad("(1.0) c 20000001#R", 18u, "remote");
    bad("(1.0) c 123#00 x", 16u, "after the frame");
    bad("(1.0) c 123#00G", 15u, "unexpected character");
    bad("(1.0) c 123#0011_9", 17u, "'_'");
    bad("(1.0) averyveryverylongname 123#00", 7u, "15 characters");
    bad("(99999999999999999999.0) c 123#00", 16u, "out of range");
}

static void test_format_roundtrip(void **state)
{
    mdyn_candump_record r;
    mdyn_candump_record back;
    char line[200];
    int n;
    unsigned int len;
    (void)state;
    memset(&r, 0, sizeof(r));
    strcpy(r.iface, "can0");
    r.time_us = 1436509052249713ULL;
    r.frame.id = 0x123u;
    r.frame.len = 4u;
    r.frame.data[0] = 0xDEu;
    r.frame.data[1] = 0xADu;
    r.frame.data[2] = 0xBEu;
    r.frame.data[3] = 0xEFu;
    n = mdyn_candump_format(&r, line, sizeof(line));
    assert_string_equal(line, "(1436509052.249713) can0 123#DEADBEEF");
    assert_int_equal(n, (int)strlen(line));
    r.time_us = 5u;
    r.frame.flags = MDYN_CAN_FLAG_EXT | MDYN_CAN_FLAG_RTR;
    r.frame.id = 0x1ABu;
    r.frame.len = 2u;
    (void)mdyn_candump_format(&r, line, sizeof(line));
    assert_string_equal(line, "(0000000000.000005) can0 000001AB#R2");
    r.frame.flags = MDYN_CAN_FLAG_ERR;
    r.frame.id = 0x40u;
    r.frame.len = 8u;
    memset(r.frame.data, 0, 8u);
    (void)mdyn_candump_format(&r, line, sizeof(line));
    assert_string_equal(line, "(0000000000.000005) can0 20000040#0000000000000000");
    for (len = 0u; len <= 64u; len++) {
        int fd_ok = (len <= 8u) || (len == 12u) || (len == 16u) || (len == 20u) || (len == 24u) || (len == 32u) ||
                    (len == 48u) || (len == 64u);
        unsigned int i;
        r.frame.flags = MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_BRS;
        r.frame.id = 0x7FFu;
        r.frame.len = (uint8_t)len;
        for (i = 0u; i < len; i++) {
            r.frame.data[i] = (uint8_t)(i * 37u);
        }
        n = mdyn_candump_format(&r, line, sizeof(line));
        if (fd_ok == 0) {
            assert_int_equal(n, MDYN_ERR_CAN_BAD_FRAME);
            continue;
        }
        assert_int_equal(mdyn_candump_parse_line(line, (size_t)n, &back, NULL), 1);
        assert_int_equal(back.frame.flags, r.frame.flags);
        assert_int_equal(back.frame.len, len);
        assert_memory_equal(back.frame.data, r.frame.data, len);
    }
    r.frame.flags = 0u;
    r.frame.id = 0x800u;
    r.frame.len = 0u;
    assert_int_equal(mdyn_candump_format(&r, line, sizeof(line)), MDYN_ERR_CAN_BAD_FRAME);
    r.frame.id = 0x1u;
    assert_int_equal(mdyn_candump_format(&r, line, 5u), MDYN_ERR_BAD_ARG);
}

static void test_reader_and_replay(void **state)
{
    static const char text[] = "(10.000000) vcan0 001#01\n"
                               "(10.000500) vcan1 002#02\n"
                               "\n"
                               "(10.001000) vcan0 003#03\n"
                               "(10.003000) vcan0 004#zz\n";
    mdyn_candump_replay rp;
    mdyn_can_transport t;
    mdyn_can_frame f;
    mdyn_candump_error e;
    char msg[200];
    FILE *fp = tmpfile();
    (void)state;
    assert_non_null(fp);
    fputs(text, fp);
    rewind(fp);
    assert_int_equal(mdyn_candump_replay_init(&rp, fp, "x.log", "vcan0", NULL), MDYN_OK);
    assert_int_equal(mdyn_candump_replay_transport(&rp, &t), MDYN_OK);
    assert_int_equal(t.receive(t.ctx, &f, 0u), 1);
    assert_int_equal(f.id, 1u);
    assert_true(t.now_us(t.ctx) == 10000000u);
    assert_int_equal(t.receive(t.ctx, &f, 400u), 0); /* next vcan0 frame is due at +1000 */
    assert_true(t.now_us(t.ctx) == 10000400u);
    assert_int_equal(t.receive(t.ctx, &f, 1000u), 1);
    assert_int_equal(f.id, 3u);
    assert_true(f.timestamp_us == 10001000u);
    assert_int_equal(rp.skipped, 1u);
    assert_int_equal(t.send(t.ctx, &f), MDYN_OK);
    assert_int_equal(rp.sent_count, 1u);
    assert_int_equal(t.receive(t.ctx, &f, 0u), MDYN_ERR_CAN_BAD_FRAME);
    (void)mdyn_candump_error_text(&rp.reader, msg, sizeof(msg));
    assert_string_equal(msg, "x.log:5:23: unexpected character in the frame");
    assert_int_equal(t.receive(t.ctx, &f, 100u), 0);
    assert_int_equal(rp.finished, 1);
    fclose(fp);
    assert_int_equal(mdyn_candump_parse_buffer(text, sizeof(text) - 1u, NULL, NULL, &e), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(e.line, 5u);
    assert_int_equal(mdyn_candump_parse_buffer(text, 75u, NULL, NULL, &e), 3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good_lines),
        cmocka_unit_test(test_bad_lines),
        cmocka_unit_test(test_format_roundtrip),
        cmocka_unit_test(test_reader_and_replay),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
