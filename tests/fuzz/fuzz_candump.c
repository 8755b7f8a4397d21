/* libFuzzer target: the candump log parser (mdyn_candump_parse_buffer) and
 * a format -> parse round trip of every record it accepts. */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "mdyn/mdyn_candump.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int roundtrip(void *ctx, const mdyn_candump_record *rec)
{
    char line[256];
    mdyn_candump_record back;
    int n = mdyn_candump_format(rec, line, sizeof(line));
    (void)ctx;
    if (n > 0) {
        if ((mdyn_candump_parse_line(line, (size_t)n, &back, NULL) != 1) || (back.frame.id != rec->frame.id) ||
            (back.frame.len != rec->frame.len) || (back.time_us != rec->time_us)) {
            __builtin_trap();
        }
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    mdyn_candump_error err;
    (void)mdyn_candump_parse_buffer((const char *)data, size, roundtrip, NULL, &err);
    return 0;
}
