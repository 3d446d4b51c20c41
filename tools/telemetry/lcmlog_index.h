/* Where the events of an LCM log lie in memory, for programs that reduce many logs
 * (tools/telemetry/fastlog.py loads it with ctypes from build/lib/liblcmlog_index.so).
 *
 * An LCM log is a chain of events, each a 28-byte big-endian header (sync word 0xEDA1DA01,
 * int64 event number, int64 timestamp, int32 channel length, int32 data length), the channel
 * name and the payload. lcm's own reader (lcm_eventlog_read_event) copies every event into
 * buffers it allocates; this walks the chain over the bytes already in memory and only records
 * where each channel name and payload are, and which distinct channel each event is on.
 *
 * It accepts exactly the logs whose framing is regular: the first event at offset 0, every
 * event starting with the sync word where the one before ends, channel lengths 1..999 (what
 * lcm's reader accepts), data lengths >= 0, the last event ending at the end of the buffer.
 * Anything else is LLI_IRREGULAR and judged by the caller's full reader, which says where the
 * log is broken. No allocation; the loop is bounded by the caller's array sizes. */
#ifndef TOOLS_TELEMETRY_LCMLOG_INDEX_H
#define TOOLS_TELEMETRY_LCMLOG_INDEX_H

#include <stdint.h>

#define LLI_HEADER_BYTES 28
#define LLI_SYNC         0xEDA1DA01u
#define LLI_CHANNEL_MAX  999 /* the longest channel name lcm's reader accepts */

typedef enum {
    LLI_OK = 0,
    LLI_IRREGULAR = 1,         /* not exactly LCM's framing (or an empty buffer) */
    LLI_TOO_MANY_EVENTS = 2,   /* more events than the arrays hold */
    LLI_TOO_MANY_CHANNELS = 3, /* more distinct channels than max_channels */
} lli_status;

/* The event arrays, all sized max_events by the caller: for event i in log order, its payload
 * at log[payload_off[i]] of payload_len[i] bytes, on distinct channel channel[i]. */
typedef struct {
    int64_t max_events;
    int64_t *payload_off;
    int32_t *payload_len;
    int32_t *channel;
} lli_events;

/* The distinct channels in order of first appearance, arrays sized max_channels: channel c's
 * name at log[name_off[c]] of name_len[c] bytes. */
typedef struct {
    int32_t max_channels;
    int64_t *name_off;
    int32_t *name_len;
} lli_channels;

/* The most events a log of `size` bytes can hold (each is at least a header and a one-byte
 * channel name): event arrays of this many entries always suffice. A function, not a macro,
 * so that callers through ctypes size their arrays by the same rule. */
int64_t lli_max_events(int64_t size);

/* Walks log[0, size); on LLI_OK, *n_events events and *n_channels channels are filled in. */
lli_status lli_index(const uint8_t *log, int64_t size, lli_events *ev, lli_channels *ch,
                     int64_t *n_events, int32_t *n_channels);

#endif
