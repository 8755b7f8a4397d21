/* libFuzzer target: the bus configuration parser. */
#include <stddef.h>
#include <stdint.h>

#include "mdyn/mdyn_busconfig.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static mdyn_busconfig cfg;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    mdyn_busconfig_error err;
    mdyn_socketcan_filter f[64];
    mdyn_socketcan_options o;
    if (mdyn_busconfig_parse((const char *)data, size, "fuzz", &cfg, &err) == MDYN_OK) {
        (void)mdyn_busconfig_socketcan_options(&cfg, &o, f, 64u);
    }
    return 0;
}
