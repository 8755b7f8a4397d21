/*
 * mdyn_candump.h - candump log files: write, parse, and replay them into a
 * joint bus, offline or onto a live bus.
 *
 * The format is the one `candump -l` / `candump -L` write and `canplayer`
 * reads (can-utils), one frame per line:
 *
 *     (1436509052.249713) vcan0 123#DEADBEEF
 *     (1436509052.250112) can0 12345678#0011
 *     (1436509052.250500) can0 123#R          remote frame, DLC 0
 *     (1436509052.250501) can0 123#R4         remote frame, DLC 4
 *     (1436509052.250900) can0 123##1001122   CAN FD: flags nibble (1 = BRS), then data
 *     (1436509052.251000) can0 20000040#0000000000000000   error frame (bus-off)
 *
 * (seconds.microseconds) since the epoch; the interface name; the ID in 3
 * hex digits (standard) or 8 (extended; an 8-digit ID with bit 29 set is an
 * error frame whose class bits are the remaining ones), '#', and the data in
 * hex, two digits per byte. The parser also accepts what can-utils' own
 * parser accepts: lower-case hex, '.' between data bytes, a "_D" DLC suffix
 * after 8 data bytes (ignored), 1 to 9 fractional digits of the timestamp
 * (9 = nanoseconds, truncated to microseconds), a trailing direction token
 * (" R" / " T", ignored), and, as extensions, blank lines and lines whose
 * first non-blank character is '#' (comments). Anything else is an error
 * that names the line and the column.
 *
 * Host code (stdio); allocates nothing.
 */
#ifndef MDYN_CANDUMP_H
#define MDYN_CANDUMP_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "mdyn/mdyn_programs_config.h"
#include "mdyn/mdyn_can.h"
#include "mdyn/mdyn_socketcan.h"

/* Link-time configuration guard: the symbols carry the settings (mdyn_config.h). */
#define mdyn_candump_parse_line MDYN_PROGRAMS_API(mdyn_candump_parse_line)
#define mdyn_candump_format_frame MDYN_PROGRAMS_API(mdyn_candump_format_frame)
#define mdyn_candump_format MDYN_PROGRAMS_API(mdyn_candump_format)
#define mdyn_candump_write MDYN_PROGRAMS_API(mdyn_candump_write)
#define mdyn_candump_reader_init MDYN_PROGRAMS_API(mdyn_candump_reader_init)
#define mdyn_candump_read MDYN_PROGRAMS_API(mdyn_candump_read)
#define mdyn_candump_error_text MDYN_PROGRAMS_API(mdyn_candump_error_text)
#define mdyn_candump_parse_buffer MDYN_PROGRAMS_API(mdyn_candump_parse_buffer)
#define mdyn_candump_replay_init MDYN_PROGRAMS_API(mdyn_candump_replay_init)
#define mdyn_candump_replay_transport MDYN_PROGRAMS_API(mdyn_candump_replay_transport)
#define mdyn_candump_play MDYN_PROGRAMS_API(mdyn_candump_play)

/* Longest accepted line in characters, without the newline (an FD frame
 * with 64 bytes and a 15-character interface name needs about 180). */
#define MDYN_CANDUMP_LINE_MAX 255u

/* One log line. */
typedef struct mdyn_candump_record {
    uint64_t time_us;                      /* the timestamp, microseconds since the epoch */
    char iface[MDYN_SOCKETCAN_IFNAMSIZ];   /* interface name as logged */
    mdyn_can_frame frame;                  /* frame.timestamp_us = time_us */
} mdyn_candump_record;

/* Where and why a line was rejected. */
typedef struct mdyn_candump_error {
    unsigned long line;   /* 1-based line number (0 when parsing one line alone) */
    unsigned int column;  /* 1-based column of the offending character */
    char message[120];    /* English, without file or line */
} mdyn_candump_error;

/*
 * Parses one line (len characters, no NUL needed; a trailing "\n" or "\r\n"
 * is allowed). Returns 1 with *rec filled; 0 for a blank or comment line;
 * MDYN_ERR_NULL; MDYN_ERR_CAN_BAD_FRAME with *err filled (err may be NULL).
 * O(len).
 */
int mdyn_candump_parse_line(const char *text, size_t len, mdyn_candump_record *rec, mdyn_candump_error *err);

/*
 * Formats a frame as candump's "ID#DATA" text (what `cansend` takes), into
 * buf (NUL-terminated). FD frames print their flags nibble as 0 or 1 (BRS).
 * Returns the length, MDYN_ERR_NULL, MDYN_ERR_CAN_BAD_FRAME (invalid ID or
 * length), or MDYN_ERR_BAD_ARG when buf is too small (136 always suffices).
 * O(len).
 */
int mdyn_candump_format_frame(const mdyn_can_frame *frame, char *buf, size_t size);

/*
 * Formats a whole log line "(sec.usec) iface ID#DATA" without newline; as
 * above; MDYN_ERR_CAN_BAD_CONFIG for an empty or too long interface name.
 * 180 characters always suffice. O(len).
 */
int mdyn_candump_format(const mdyn_candump_record *rec, char *buf, size_t size);

/*
 * Appends one log line (with newline) for frame on iface at time_us to f.
 * MDYN_OK; the codes of mdyn_candump_format; MDYN_ERR_CAN_OS when the write
 * fails (errno kept by stdio).
 */
int mdyn_candump_write(FILE *f, uint64_t time_us, const char *iface, const mdyn_can_frame *frame);

/* Reads a log line by line. */
typedef struct mdyn_candump_reader {
    FILE *f;
    const char *name; /* for messages: the file name (not copied) */
    unsigned long line;
    mdyn_candump_error err;
} mdyn_candump_reader;

/* Starts reading f (not closed by the reader); name is used in messages. */
void mdyn_candump_reader_init(mdyn_candump_reader *r, FILE *f, const char *name);

/*
 * The next record, skipping blank and comment lines. Returns 1 with *rec,
 * 0 at the end of the file, MDYN_ERR_NULL, MDYN_ERR_CAN_BAD_FRAME (a bad
 * line, or one longer than MDYN_CANDUMP_LINE_MAX; r->err names line and
 * column; reading may continue with the next line), MDYN_ERR_CAN_OS (read
 * error). O(line length).
 */
int mdyn_candump_read(mdyn_candump_reader *r, mdyn_candump_record *rec);

/*
 * Formats r->err as "NAME:LINE:COLUMN: MESSAGE" into buf (NUL-terminated,
 * truncated to fit). Returns buf.
 */
const char *mdyn_candump_error_text(const mdyn_candump_reader *r, char *buf, size_t size);

/*
 * Parses a whole buffer (n bytes, lines separated by '\n'; the last line
 * needs no newline). Stops at the first bad line. Returns the number of
 * records (>= 0) or MDYN_ERR_NULL / MDYN_ERR_CAN_BAD_FRAME with *err naming
 * the line. If sink is not NULL it gets every record; a non-zero return
 * from it stops parsing and is returned. O(n).
 */
int mdyn_candump_parse_buffer(const char *data, size_t n, int (*sink)(void *ctx, const mdyn_candump_record *rec),
                              void *ctx, mdyn_candump_error *err);

/*
 * Offline replay: a transport (mdyn_can_transport) whose receive() returns
 * the logged frames of one interface in order, on a virtual clock that is
 * the log's time. receive(timeout) delivers the next frame when it is due
 * within timeout (advancing the clock to its time), otherwise advances the
 * clock by timeout and returns 0 - so a joint bus sees the same freshness
 * and staleness as it would have live, with no waiting. The clock starts at
 * the first frame's time. Frames the bus sends are counted and, if `sent`
 * is not NULL, written to it as candump lines on the virtual clock.
 * The first bad line makes receive() return MDYN_ERR_CAN_BAD_FRAME once
 * (the message is in reader.err), after which the replay ends as at EOF.
 */
typedef struct mdyn_candump_replay {
    mdyn_candump_reader reader;
    const char *iface; /* only this interface's records; NULL = all */
    FILE *sent;
    uint64_t now_us;
    int started;
    int have_next;
    int finished; /* 1 at the end of the log (or after an error) */
    int status;   /* MDYN_OK, or the error that ended it */
    mdyn_candump_record next;
    unsigned long delivered;
    unsigned long sent_count;
    unsigned long skipped; /* records of other interfaces */
} mdyn_candump_replay;

/* Sets up a replay of log (named name in messages) for iface (NULL = all).
 * MDYN_OK or MDYN_ERR_NULL. O(1). */
int mdyn_candump_replay_init(mdyn_candump_replay *rp, FILE *log, const char *name, const char *iface, FILE *sent);
/* The transport over rp (ctx = rp). MDYN_OK or MDYN_ERR_NULL. */
int mdyn_candump_replay_transport(mdyn_candump_replay *rp, mdyn_can_transport *t);

/*
 * Live replay, like canplayer: sends every record of `from_iface` (NULL =
 * all) through t, in order. With paced != 0 it keeps the logged spacing
 * (sleeping on t's clock... via nanosleep), otherwise sends as fast as t
 * accepts. *n_sent (may be NULL) counts frames sent. Returns MDYN_OK, the
 * reader's error codes (r->err tells the line), or the first send failure.
 */
int mdyn_candump_play(mdyn_candump_reader *r, const char *from_iface, const mdyn_can_transport *t, int paced,
                      unsigned long *n_sent);

#endif /* MDYN_CANDUMP_H */
