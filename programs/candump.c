/*
 * candump.c - candump log format: parse, write, replay (mdyn_candump.h).
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "mdyn/mdyn_candump.h"

#define ERR_FLAG_BIT 0x20000000u

static const char hex_upper[] = "0123456789ABCDEF";

static int hex_value(char c)
{
    int v = -1;
    if ((c >= '0') && (c <= '9')) {
        v = c - '0';
    } else if ((c >= 'A') && (c <= 'F')) {
        v = (c - 'A') + 10;
    } else if ((c >= 'a') && (c <= 'f')) {
        v = (c - 'a') + 10;
    } else {
        v = -1;
    }
    return v;
}

static int is_blank(char c)
{
    return ((c == ' ') || (c == '\t')) ? 1 : 0;
}

static int fd_len_ok(unsigned int n)
{
    return ((n <= 8u) || (n == 12u) || (n == 16u) || (n == 20u) || (n == 24u) || (n == 32u) || (n == 48u) ||
            (n == 64u))
               ? 1
               : 0;
}

static int fail(mdyn_candump_error *err, size_t pos, const char *msg)
{
    if (err != NULL) {
        err->column = (unsigned int)(pos + 1u);
        (void)snprintf(err->message, sizeof(err->message), "%s", msg);
    }
    return MDYN_ERR_CAN_BAD_FRAME;
}

/* Parses hex data bytes from text[*pos..len) up to max bytes, with optional
 * '.' between bytes; stops at a character that is not hex or '.'. */
static int parse_data(const char *text, size_t len, size_t *pos, uint8_t *data, unsigned int max, unsigned int *count,
                      mdyn_candump_error *err)
{
    size_t p = *pos;
    unsigned int n = 0u;
    int rc = MDYN_OK;
    int done = 0;
    while ((done == 0) && (p < len)) {
        int hi = hex_value(text[p]);
        if (hi < 0) {
            if ((text[p] == '.') && (n > 0u) && ((p + 1u) < len) && (hex_value(text[p + 1u]) >= 0)) {
                p++;
            } else {
                done = 1;
            }
        } else {
            int lo = ((p + 1u) < len) ? hex_value(text[p + 1u]) : -1;
            if (lo < 0) {
                rc = fail(err, p + 1u, "data must have two hex digits per byte");
                done = 1;
            } else if (n >= max) {
                rc = fail(err, p, (max == 8u) ? "more than 8 data bytes in a classic CAN frame"
                                              : "more than 64 data bytes in a CAN FD frame");
                done = 1;
            } else {
                data[n] = (uint8_t)((hi << 4) | lo);
                n++;
                p += 2u;
            }
        }
    }
    *pos = p;
    *count = n;
    return rc;
}

int mdyn_candump_parse_line(const char *text, size_t len, mdyn_candump_record *rec, mdyn_candump_error *err)
{
    size_t p = 0u;
    size_t start;
    uint64_t sec = 0u;
    uint64_t frac = 0u;
    unsigned int nfrac = 0u;
    uint32_t id = 0u;
    unsigned int nid = 0u;
    unsigned int count = 0u;
    mdyn_can_frame *f;
    int rc;
    if ((text == NULL) || (rec == NULL)) {
        return MDYN_ERR_NULL;
    }
    if (err != NULL) {
        err->column = 0u;
        err->message[0] = '\0';
    }
    /* Line ends. */
    if ((len > 0u) && (text[len - 1u] == '\n')) {
        len--;
    }
    if ((len > 0u) && (text[len - 1u] == '\r')) {
        len--;
    }
    while ((p < len) && (is_blank(text[p]) != 0)) {
        p++;
    }
    if ((p == len) || (text[p] == '#')) {
        return 0;
    }
    memset(rec, 0, sizeof(*rec));
    f = &rec->frame;
    /* (seconds.fraction) */
    if (text[p] != '(') {
        return fail(err, p, "expected '(' starting the timestamp (seconds.microseconds)");
    }
    p++;
    start = p;
    while ((p < len) && (text[p] >= '0') && (text[p] <= '9')) {
        if (sec > 18000000000000ULL) { /* far beyond any date; keeps sec * 1e6 in 64 bits */
            return fail(err, p, "timestamp seconds out of range");
        }
        sec = (sec * 10u) + (uint64_t)(text[p] - '0');
        p++;
    }
    if (p == start) {
        return fail(err, p, "expected the timestamp's seconds (decimal digits)");
    }
    if ((p >= len) || (text[p] != '.')) {
        return fail(err, p, "expected '.' between the timestamp's seconds and microseconds");
    }
    p++;
    start = p;
    while ((p < len) && (text[p] >= '0') && (text[p] <= '9')) {
        if (nfrac >= 9u) {
            return fail(err, p, "more than 9 fractional digits in the timestamp");
        }
        frac = (frac * 10u) + (uint64_t)(text[p] - '0');
        nfrac++;
        p++;
    }
    if (p == start) {
        return fail(err, p, "expected the timestamp's fractional digits");
    }
    if ((p >= len) || (text[p] != ')')) {
        return fail(err, p, "expected ')' closing the timestamp");
    }
    p++;
    while (nfrac < 6u) {
        frac *= 10u;
        nfrac++;
    }
    while (nfrac > 6u) {
        frac /= 10u;
        nfrac--;
    }
    rec->time_us = (sec * 1000000u) + frac;
    f->timestamp_us = rec->time_us;
    /* interface */
    if ((p >= len) || (is_blank(text[p]) == 0)) {
        return fail(err, p, "expected a space after the timestamp");
    }
    while ((p < len) && (is_blank(text[p]) != 0)) {
        p++;
    }
    start = p;
    while ((p < len) && (is_blank(text[p]) == 0)) {
        p++;
    }
    if (p == start) {
        return fail(err, p, "expected the interface name");
    }
    if ((p - start) >= MDYN_SOCKETCAN_IFNAMSIZ) {
        return fail(err, start, "interface name longer than 15 characters");
    }
    memcpy(rec->iface, &text[start], p - start);
    rec->iface[p - start] = '\0';
    if (p >= len) {
        return fail(err, p, "expected the frame (ID#DATA) after the interface name");
    }
    while ((p < len) && (is_blank(text[p]) != 0)) {
        p++;
    }
    /* ID */
    start = p;
    while ((p < len) && (hex_value(text[p]) >= 0)) {
        if (nid < 8u) {
            id = (id << 4) | (uint32_t)hex_value(text[p]);
        }
        nid++;
        p++;
    }
    if ((p >= len) || (text[p] != '#')) {
        if ((p == start) && (p < len)) {
            return fail(err, p, "expected a hex CAN ID");
        }
        return fail(err, p, "expected '#' after the CAN ID");
    }
    if (nid == 3u) {
        if (id > MDYN_CAN_STD_ID_MAX) {
            return fail(err, start, "standard CAN ID above 7FF");
        }
    } else if (nid == 8u) {
        if ((id & ERR_FLAG_BIT) != 0u) {
            if (id > (ERR_FLAG_BIT | MDYN_CAN_EXT_ID_MAX)) {
                return fail(err, start, "error-frame ID with bits 30 or 31 set");
            }
            f->flags = MDYN_CAN_FLAG_ERR;
            id &= MDYN_CAN_EXT_ID_MAX;
        } else if (id > MDYN_CAN_EXT_ID_MAX) {
            return fail(err, start, "extended CAN ID above 1FFFFFFF");
        } else {
            f->flags = MDYN_CAN_FLAG_EXT;
        }
    } else {
        return fail(err, start, "CAN ID must have 3 hex digits (standard) or 8 (extended)");
    }
    f->id = id;
    p++; /* '#' */
    if ((p < len) && ((text[p] == 'R') || (text[p] == 'r'))) {
        if ((f->flags & MDYN_CAN_FLAG_ERR) != 0u) {
            return fail(err, p, "an error frame cannot be a remote frame");
        }
        f->flags = (uint8_t)(f->flags | MDYN_CAN_FLAG_RTR);
        p++;
        if ((p < len) && (text[p] >= '0') && (text[p] <= '9')) {
            if (text[p] > '8') {
                return fail(err, p, "remote frame DLC above 8");
            }
            f->len = (uint8_t)(text[p] - '0');
            p++;
        }
    } else if ((p < len) && (text[p] == '#')) {
        int flags;
        if ((f->flags & MDYN_CAN_FLAG_ERR) != 0u) {
            return fail(err, p, "an error frame cannot be a CAN FD frame");
        }
        p++;
        flags = (p < len) ? hex_value(text[p]) : -1;
        if (flags < 0) {
            return fail(err, p, "expected the CAN FD flags hex digit after '##'");
        }
        p++;
        f->flags = (uint8_t)(f->flags | MDYN_CAN_FLAG_FD);
        if ((flags & 0x01) != 0) {
            f->flags = (uint8_t)(f->flags | MDYN_CAN_FLAG_BRS);
        }
        start = p;
        rc = parse_data(text, len, &p, f->data, MDYN_CAN_MAX_DLEN, &count, err);
        if (rc != MDYN_OK) {
            return rc;
        }
        if (fd_len_ok(count) == 0) {
            return fail(err, start, "CAN FD payload length is not one of 0-8, 12, 16, 20, 24, 32, 48, 64");
        }
        f->len = (uint8_t)count;
    } else {
        rc = parse_data(text, len, &p, f->data, MDYN_CAN_CLASSIC_DLEN, &count, err);
        if (rc != MDYN_OK) {
            return rc;
        }
        f->len = (uint8_t)count;
        if ((p < len) && (text[p] == '_')) {
            /* len8_dlc: "_D" with D = 9..F after 8 bytes */
            int dlc = ((p + 1u) < len) ? hex_value(text[p + 1u]) : -1;
            if ((count != 8u) || (dlc < 9)) {
                return fail(err, p, "a '_' DLC suffix needs 8 data bytes and a DLC of 9 to F");
            }
            p += 2u;
        }
    }
    /* Optional direction token, then nothing. */
    if ((p < len) && (is_blank(text[p]) == 0)) {
        return fail(err, p, "unexpected character in the frame");
    }
    while ((p < len) && (is_blank(text[p]) != 0)) {
        p++;
    }
    if ((p < len) && ((text[p] == 'R') || (text[p] == 'T'))) {
        p++;
        while ((p < len) && (is_blank(text[p]) != 0)) {
            p++;
        }
    }
    if (p < len) {
        return fail(err, p, "unexpected text after the frame");
    }
    return 1;
}

int mdyn_candump_format_frame(const mdyn_can_frame *frame, char *buf, size_t size)
{
    char tmp[160];
    size_t n = 0u;
    unsigned int i;
    uint32_t id;
    int digits;
    if ((frame == NULL) || (buf == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((frame->flags & MDYN_CAN_FLAG_ERR) != 0u) {
        if ((frame->id > MDYN_CAN_EXT_ID_MAX) || (frame->len > MDYN_CAN_CLASSIC_DLEN) ||
            ((frame->flags & (MDYN_CAN_FLAG_RTR | MDYN_CAN_FLAG_FD)) != 0u)) {
            return MDYN_ERR_CAN_BAD_FRAME;
        }
        id = frame->id | ERR_FLAG_BIT;
        digits = 8;
    } else if ((frame->flags & MDYN_CAN_FLAG_EXT) != 0u) {
        if (frame->id > MDYN_CAN_EXT_ID_MAX) {
            return MDYN_ERR_CAN_BAD_FRAME;
        }
        id = frame->id;
        digits = 8;
    } else {
        if (frame->id > MDYN_CAN_STD_ID_MAX) {
            return MDYN_ERR_CAN_BAD_FRAME;
        }
        id = frame->id;
        digits = 3;
    }
    while (digits > 0) {
        digits--;
        tmp[n] = hex_upper[(id >> (4 * digits)) & 0xFu];
        n++;
    }
    tmp[n] = '#';
    n++;
    if ((frame->flags & MDYN_CAN_FLAG_FD) != 0u) {
        if (((frame->flags & MDYN_CAN_FLAG_RTR) != 0u) || (fd_len_ok(frame->len) == 0)) {
            return MDYN_ERR_CAN_BAD_FRAME;
        }
        tmp[n] = '#';
        n++;
        tmp[n] = ((frame->flags & MDYN_CAN_FLAG_BRS) != 0u) ? '1' : '0';
        n++;
    } else {
        if ((frame->len > MDYN_CAN_CLASSIC_DLEN) || ((frame->flags & MDYN_CAN_FLAG_BRS) != 0u)) {
            return MDYN_ERR_CAN_BAD_FRAME;
        }
    }
    if ((frame->flags & MDYN_CAN_FLAG_RTR) != 0u) {
        tmp[n] = 'R';
        n++;
        if (frame->len > 0u) {
            tmp[n] = (char)('0' + frame->len);
            n++;
        }
    } else {
        for (i = 0u; i < frame->len; i++) {
            tmp[n] = hex_upper[frame->data[i] >> 4];
            tmp[n + 1u] = hex_upper[frame->data[i] & 0xFu];
            n += 2u;
        }
    }
    tmp[n] = '\0';
    if ((n + 1u) > size) {
        return MDYN_ERR_BAD_ARG;
    }
    memcpy(buf, tmp, n + 1u);
    return (int)n;
}

int mdyn_candump_format(const mdyn_candump_record *rec, char *buf, size_t size)
{
    char fr[160];
    char line[200];
    size_t ilen;
    int n;
    int m;
    if ((rec == NULL) || (buf == NULL)) {
        return MDYN_ERR_NULL;
    }
    ilen = strnlen(rec->iface, sizeof(rec->iface));
    if ((ilen == 0u) || (ilen >= sizeof(rec->iface))) {
        return MDYN_ERR_CAN_BAD_CONFIG;
    }
    n = mdyn_candump_format_frame(&rec->frame, fr, sizeof(fr));
    if (n < 0) {
        return n;
    }
    m = snprintf(line, sizeof(line), "(%010llu.%06llu) %s %s", (unsigned long long)(rec->time_us / 1000000u),
                 (unsigned long long)(rec->time_us % 1000000u), rec->iface, fr);
    if ((m < 0) || ((size_t)m >= sizeof(line))) {
        return MDYN_ERR_CAN_BAD_FRAME;
    }
    if ((size_t)m >= size) {
        return MDYN_ERR_BAD_ARG;
    }
    memcpy(buf, line, (size_t)m + 1u);
    return m;
}

int mdyn_candump_write(FILE *f, uint64_t time_us, const char *iface, const mdyn_can_frame *frame)
{
    mdyn_candump_record rec;
    char line[200];
    size_t ilen;
    int n;
    if ((f == NULL) || (iface == NULL) || (frame == NULL)) {
        return MDYN_ERR_NULL;
    }
    memset(&rec, 0, sizeof(rec));
    ilen = strlen(iface);
    if ((ilen == 0u) || (ilen >= sizeof(rec.iface))) {
        return MDYN_ERR_CAN_BAD_CONFIG;
    }
    memcpy(rec.iface, iface, ilen + 1u);
    rec.time_us = time_us;
    rec.frame = *frame;
    n = mdyn_candump_format(&rec, line, sizeof(line));
    if (n < 0) {
        return n;
    }
    if (fprintf(f, "%s\n", line) < 0) {
        return MDYN_ERR_CAN_OS;
    }
    return MDYN_OK;
}

void mdyn_candump_reader_init(mdyn_candump_reader *r, FILE *f, const char *name)
{
    if (r != NULL) {
        memset(r, 0, sizeof(*r));
        r->f = f;
        r->name = (name != NULL) ? name : "candump log";
    }
}

int mdyn_candump_read(mdyn_candump_reader *r, mdyn_candump_record *rec)
{
    char line[MDYN_CANDUMP_LINE_MAX + 1u];
    int rc = 0;
    int done = 0;
    if ((r == NULL) || (rec == NULL) || (r->f == NULL)) {
        return MDYN_ERR_NULL;
    }
    while (done == 0) {
        size_t len = 0u;
        int too_long = 0;
        int c = getc(r->f);
        if (c == EOF) {
            rc = (ferror(r->f) != 0) ? MDYN_ERR_CAN_OS : 0;
            done = 1;
        } else {
            r->line++;
            while ((c != EOF) && (c != '\n')) {
                if (len < MDYN_CANDUMP_LINE_MAX) {
                    line[len] = (char)c;
                    len++;
                } else {
                    too_long = 1;
                }
                c = getc(r->f);
            }
            if (too_long != 0) {
                r->err.line = r->line;
                r->err.column = (unsigned int)MDYN_CANDUMP_LINE_MAX + 1u;
                (void)snprintf(r->err.message, sizeof(r->err.message), "line longer than %u characters",
                               (unsigned int)MDYN_CANDUMP_LINE_MAX);
                rc = MDYN_ERR_CAN_BAD_FRAME;
                done = 1;
            } else {
                rc = mdyn_candump_parse_line(line, len, rec, &r->err);
                if (rc != 0) {
                    if (rc < 0) {
                        r->err.line = r->line;
                    }
                    done = 1;
                }
            }
        }
    }
    return rc;
}

const char *mdyn_candump_error_text(const mdyn_candump_reader *r, char *buf, size_t size)
{
    if ((buf != NULL) && (size > 0u)) {
        if (r == NULL) {
            buf[0] = '\0';
        } else {
            (void)snprintf(buf, size, "%s:%lu:%u: %s", r->name, r->err.line, r->err.column, r->err.message);
        }
    }
    return buf;
}

int mdyn_candump_parse_buffer(const char *data, size_t n, int (*sink)(void *ctx, const mdyn_candump_record *rec),
                              void *ctx, mdyn_candump_error *err)
{
    size_t pos = 0u;
    unsigned long line = 0u;
    int count = 0;
    int rc = MDYN_OK;
    mdyn_candump_record rec;
    if ((data == NULL) && (n > 0u)) {
        return MDYN_ERR_NULL;
    }
    while ((rc == MDYN_OK) && (pos < n)) {
        const char *nl = memchr(&data[pos], '\n', n - pos);
        size_t end = (nl != NULL) ? (size_t)(nl - data) : n;
        size_t len = end - pos;
        line++;
        if (len > MDYN_CANDUMP_LINE_MAX) {
            if (err != NULL) {
                err->line = line;
                err->column = (unsigned int)MDYN_CANDUMP_LINE_MAX + 1u;
                (void)snprintf(err->message, sizeof(err->message), "line longer than %u characters",
                               (unsigned int)MDYN_CANDUMP_LINE_MAX);
            }
            rc = MDYN_ERR_CAN_BAD_FRAME;
        } else {
            int r = mdyn_candump_parse_line(&data[pos], len, &rec, err);
            if (r < 0) {
                if (err != NULL) {
                    err->line = line;
                }
                rc = r;
            } else if (r == 1) {
                count++;
                if (sink != NULL) {
                    rc = sink(ctx, &rec);
                }
            }
        }
        pos = end + 1u;
    }
    return (rc == MDYN_OK) ? count : rc;
}

int mdyn_candump_replay_init(mdyn_candump_replay *rp, FILE *log, const char *name, const char *iface, FILE *sent)
{
    if ((rp == NULL) || (log == NULL)) {
        return MDYN_ERR_NULL;
    }
    memset(rp, 0, sizeof(*rp));
    mdyn_candump_reader_init(&rp->reader, log, name);
    rp->iface = iface;
    rp->sent = sent;
    rp->status = MDYN_OK;
    return MDYN_OK;
}

/* Reads the next record of the wanted interface into rp->next. */
static int replay_fetch(mdyn_candump_replay *rp)
{
    int rc = 1;
    while ((rp->have_next == 0) && (rp->finished == 0)) {
        rc = mdyn_candump_read(&rp->reader, &rp->next);
        if (rc <= 0) {
            rp->finished = 1;
            rp->status = rc;
        } else if ((rp->iface != NULL) && (strcmp(rp->iface, rp->next.iface) != 0)) {
            rp->skipped++;
        } else {
            rp->have_next = 1;
            if (rp->started == 0) {
                rp->started = 1;
                rp->now_us = rp->next.time_us;
            }
        }
    }
    return rc;
}

static int replay_receive(void *ctx, mdyn_can_frame *frame, uint32_t timeout_us)
{
    mdyn_candump_replay *rp = (mdyn_candump_replay *)ctx;
    int was_finished;
    int rc = 0;
    if ((rp == NULL) || (frame == NULL)) {
        return MDYN_ERR_NULL;
    }
    was_finished = rp->finished;
    (void)replay_fetch(rp);
    if ((rp->finished != 0) && (was_finished == 0) && (rp->status < 0)) {
        rc = rp->status; /* report a bad line once */
    } else if ((rp->have_next != 0) && (rp->next.time_us <= (rp->now_us + timeout_us))) {
        if (rp->next.time_us > rp->now_us) {
            rp->now_us = rp->next.time_us;
        }
        *frame = rp->next.frame;
        frame->timestamp_us = rp->now_us;
        rp->have_next = 0;
        rp->delivered++;
        rc = 1;
    } else {
        rp->now_us += timeout_us;
    }
    return rc;
}

static int replay_send(void *ctx, const mdyn_can_frame *frame)
{
    mdyn_candump_replay *rp = (mdyn_candump_replay *)ctx;
    int rc = MDYN_OK;
    if ((rp == NULL) || (frame == NULL)) {
        return MDYN_ERR_NULL;
    }
    if (rp->sent != NULL) {
        rc = mdyn_candump_write(rp->sent, rp->now_us, (rp->iface != NULL) ? rp->iface : "replay", frame);
    } else {
        char tmp[160];
        int n = mdyn_candump_format_frame(frame, tmp, sizeof(tmp)); /* validates the frame */
        rc = (n < 0) ? n : MDYN_OK;
    }
    if (rc == MDYN_OK) {
        rp->sent_count++;
    }
    return rc;
}

static uint64_t replay_now(void *ctx)
{
    const mdyn_candump_replay *rp = (const mdyn_candump_replay *)ctx;
    return (rp != NULL) ? rp->now_us : 0u;
}

int mdyn_candump_replay_transport(mdyn_candump_replay *rp, mdyn_can_transport *t)
{
    if ((rp == NULL) || (t == NULL)) {
        return MDYN_ERR_NULL;
    }
    t->ctx = rp;
    t->send = replay_send;
    t->receive = replay_receive;
    t->now_us = replay_now;
    return MDYN_OK;
}

int mdyn_candump_play(mdyn_candump_reader *r, const char *from_iface, const mdyn_can_transport *t, int paced,
                      unsigned long *n_sent)
{
    mdyn_candump_record rec;
    uint64_t first_log = 0u;
    uint64_t first_wall = 0u;
    int started = 0;
    int rc = 1;
    if ((r == NULL) || (t == NULL) || (t->send == NULL) || (t->now_us == NULL)) {
        return MDYN_ERR_NULL;
    }
    if (n_sent != NULL) {
        *n_sent = 0u;
    }
    while (rc > 0) {
        rc = mdyn_candump_read(r, &rec);
        if ((rc > 0) && ((from_iface == NULL) || (strcmp(from_iface, rec.iface) == 0))) {
            if ((paced != 0) && (started != 0) && (rec.time_us > first_log)) {
                uint64_t due = first_wall + (rec.time_us - first_log);
                uint64_t now = t->now_us(t->ctx);
                if (due > now) {
                    struct timespec ts;
                    uint64_t w = due - now;
                    ts.tv_sec = (time_t)(w / 1000000u);
                    ts.tv_nsec = (long)((w % 1000000u) * 1000u);
                    (void)nanosleep(&ts, NULL);
                }
            }
            if (started == 0) {
                started = 1;
                first_log = rec.time_us;
                first_wall = t->now_us(t->ctx);
            }
            rc = t->send(t->ctx, &rec.frame);
            if (rc == MDYN_OK) {
                if (n_sent != NULL) {
                    (*n_sent)++;
                }
                rc = 1;
            }
        }
    }
    return rc;
}
