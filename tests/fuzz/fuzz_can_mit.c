/*
 * fuzz_can_mit.c - libFuzzer target of the MIT mode codec: every input
 * frame goes through the reply decoder (both layouts), the command decoder
 * and the special-frame test; what decodes is re-encoded and must decode to
 * the same raw fields; command values taken from the input (any bit
 * pattern, NaN and infinity included) are encoded and must stay in range.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "mdyn/mdyn_can_mit.h"
#include "fuzz_can_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static mdyn_real real_from(const uint8_t *b)
{
    double x;
    memcpy(&x, b, sizeof x);
    return mdyn_real_from_double(x); /* NaN and out of range: non-finite in every build */
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const mdyn_mit_motor *table = NULL;
    const size_t n_tab = mdyn_mit_builtin_ranges(&table);
    mdyn_can_frame f;
    size_t which = (size > 0) ? (size_t)(data[0] % n_tab) : 0;
    const mdyn_mit_range *r = &table[which].range;
    if (size >= 5 * sizeof(double)) {
        mdyn_mit_command c;
        mdyn_can_frame g;
        uint32_t mask = 0;
        int rc;
        c.p = real_from(&data[0]);
        c.v = real_from(&data[8]);
        c.kp = real_from(&data[16]);
        c.kd = real_from(&data[24]);
        c.t = real_from(&data[32]);
        memset(&g, 0, sizeof g);
        rc = mdyn_mit_encode_command(r, 1, &c, &g, &mask);
        if (rc == MDYN_OK) {
            mdyn_mit_command d;
            FZ_CHECK(g.len == 8);
            if (mdyn_mit_special_kind(&g) == 0) {
                FZ_CHECK(mdyn_mit_decode_command(r, &g, &d) == MDYN_OK);
                FZ_CHECK(mdyn_ge(d.p, r->p_min) && mdyn_le(d.p, r->p_max) && mdyn_isfinite(d.p));
                FZ_CHECK(mdyn_ge(d.t, r->t_min) && mdyn_le(d.t, r->t_max) && mdyn_isfinite(d.t));
            }
        } else {
            FZ_CHECK(rc == MDYN_ERR_NONFINITE_ARG);
            FZ_CHECK(g.len == 0);
        }
    }
    while (fz_frame(&data, &size, &f)) {
        uint32_t layout;
        mdyn_mit_command cmd;
        (void)mdyn_mit_special_kind(&f);
        (void)mdyn_mit_decode_command(r, &f, &cmd);
        for (layout = 0; layout < 2; ++layout) {
            mdyn_mit_reply rep;
            if (mdyn_mit_decode_reply(r, layout, &f, &rep) == MDYN_OK) {
                mdyn_can_frame g;
                mdyn_mit_reply back;
                FZ_CHECK(mdyn_isfinite(rep.p) && mdyn_isfinite(rep.v) && mdyn_isfinite(rep.t));
                FZ_CHECK(mdyn_mit_encode_reply(r, layout, f.id, &rep, &g) == MDYN_OK);
                FZ_CHECK(mdyn_mit_decode_reply(r, layout, &g, &back) == MDYN_OK);
                FZ_CHECK(back.motor_id == rep.motor_id);
                /* Decoded values re-encode within one raw step. */
                FZ_CHECK((back.p_raw + 1u >= rep.p_raw) && (back.p_raw <= rep.p_raw));
                FZ_CHECK((back.v_raw + 1u >= rep.v_raw) && (back.v_raw <= rep.v_raw));
                FZ_CHECK((back.t_raw + 1u >= rep.t_raw) && (back.t_raw <= rep.t_raw));
            }
        }
    }
    return 0;
}
