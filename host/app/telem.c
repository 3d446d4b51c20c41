/* Telemetry: the control loop encodes each message into a ring sized at open; one writer
 * thread hands them to LCM (see telem.h for why and for the full-ring policy).
 *
 * Ring records, 8-byte aligned, never split across the end:
 *   u32 data_len | u16 channel_len | u16 0 | channel + NUL, padded to 8 | data, padded to 8
 * A record that does not fit before the end leaves the rest of the ring unused: a header with
 * data_len == WRAP marks it when at least a header's room is left, else the end itself does.
 * One producer (the loop), one consumer (the writer); the mutex guards head, tail and used,
 * and neither side holds it while it encodes or publishes: the producer writes only the
 * space it reserved, the consumer reads only what was committed. */
/* pthread_getaffinity_np and CPU_CLR are GNU extensions. */
#define _GNU_SOURCE
#include "host/app/telem.h"

#include "host/app/mono_clock.h"

#include <errno.h>
#include <lcm/eventlog.h>
#include <lcm/lcm.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdio_ext.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define RING_BYTES         (4u << 20) /* 4 MiB: about 3 s of every channel at 1 kHz */
#define WRAP               UINT32_MAX
#define HDR                8u
#define WAKE_FILL          (RING_BYTES / 4u) /* the loop wakes the writer early past this fill */
#define WRITER_PERIOD_NS   2000000L /* else the writer looks every 2 ms: the added latency */
#define WRITER_STACK_BYTES (256u << 10)
#define LOG_BUF_BYTES      (1u << 20) /* a log's stdio buffer: a write() per batch, not per 4 KiB */

struct telem {
    lcm_t *lcm;          /* either LCM (a URL) ... */
    lcm_eventlog_t *log; /* ... or a log file written directly (telem_open_log) */
    char *log_buf;
    int lossless;
    uint8_t *ring;
    size_t head, tail, used; /* guarded by mu */
    int stop;                /* guarded by mu */
    pthread_mutex_t mu;
    pthread_cond_t data, space; /* data: for the writer; space: for a waiting loop */
    pthread_t writer;
    atomic_uint_fast64_t failures; /* LCM refused a message, or the ring dropped one */
    atomic_int log_errno;          /* errno of the first failed write to a log; 0: none */
};

static size_t pad8(size_t n)
{
    return (n + 7u) & ~(size_t)7u;
}

static void deadline_in(struct timespec *ts, long ns)
{
    clock_gettime(CLOCK_MONOTONIC, ts);
    ts->tv_nsec += ns;
    while (ts->tv_nsec >= 1000000000L) {
        ts->tv_nsec -= 1000000000L;
        ts->tv_sec++;
    }
}

static int64_t wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

/* One message to LCM, or one event to the log stamped as LCM's file provider stamps it (the
 * wall clock when written, in us). 0, or -1 when refused. */
static int publish(telem *t, const char *channel, const uint8_t *data, uint32_t len)
{
    if (t->lcm) return lcm_publish(t->lcm, channel, data, len);
    lcm_eventlog_event_t ev = {.timestamp = wall_us(),
                               .channellen = (int32_t)strlen(channel),
                               .datalen = (int32_t)len,
                               .channel = (char *)channel, /* LCM only reads both */
                               .data = (void *)data};
    return lcm_eventlog_write_event(t->log, &ev);
}

/* A message LCM refused or a log write that failed (errno_now: its errno for a log, else 0):
 * counted, and a log's first error kept to name it (telem_log_errno). */
static void count_failure(telem *t, int errno_now)
{
    atomic_fetch_add(&t->failures, 1);
    int none = 0;
    if (t->log && errno_now) atomic_compare_exchange_strong(&t->log_errno, &none, errno_now);
}

/* Publishes the committed records from tail, up to `avail` bytes; returns the bytes taken. */
static size_t drain_span(telem *t, size_t pos, size_t avail)
{
    size_t done = 0;
    while (done < avail) {
        if (pos == RING_BYTES) {
            pos = 0;
            continue;
        }
        uint32_t len;
        uint16_t chlen;
        memcpy(&len, t->ring + pos, sizeof len);
        if (len == WRAP) {
            done += RING_BYTES - pos;
            pos = 0;
            continue;
        }
        memcpy(&chlen, t->ring + pos + 4, sizeof chlen);
        const char *channel = (const char *)(t->ring + pos + HDR);
        const uint8_t *data = t->ring + pos + HDR + pad8((size_t)chlen + 1u);
        errno = 0;
        if (publish(t, channel, data, len) != 0) count_failure(t, errno);
        const size_t rec = HDR + pad8((size_t)chlen + 1u) + pad8(len);
        pos += rec;
        done += rec;
    }
    return done;
}

/* The bytes a record at `head` takes, with the unused end of the ring if it must wrap. */
static size_t wrap_waste(size_t head, size_t rec)
{
    return RING_BYTES - head < rec ? RING_BYTES - head : 0;
}

static void *writer_main(void *arg)
{
    telem *t = arg;
    pthread_mutex_lock(&t->mu);
    for (;;) {
        while (t->used == 0 && !t->stop) {
            struct timespec ts;
            deadline_in(&ts, WRITER_PERIOD_NS);
            pthread_cond_timedwait(&t->data, &t->mu, &ts);
        }
        if (t->used == 0 && t->stop) break;
        const size_t pos = t->tail, avail = t->used;
        pthread_mutex_unlock(&t->mu);
        const size_t done = drain_span(t, pos, avail);
        /* A log is written out after each batch, as a URL's messages are sent: a reader of the
         * file is at most a batch behind, and a failure (a full disk) is counted by the time
         * telem_flush returns. */
        if (t->log && fflush(t->log->f) != 0) count_failure(t, errno);
        pthread_mutex_lock(&t->mu);
        t->tail = (pos + done) % RING_BYTES;
        t->used -= done;
        pthread_cond_broadcast(&t->space);
    }
    pthread_mutex_unlock(&t->mu);
    return NULL;
}

/* The ring and the telem around it, with no sink yet; NULL with a message when out of memory.
 * Start-up only: the allocations of the telemetry path. */
static telem *alloc_telem(int lossless, char *err, uint32_t err_len)
{
    telem *t = calloc(1, sizeof *t);
    if (t) t->ring = malloc(RING_BYTES);
    if (!t || !t->ring) {
        snprintf(err, err_len, "out of memory for the telemetry ring");
        if (t) free(t);
        return NULL;
    }
    t->lossless = lossless;
    atomic_init(&t->failures, 0);
    atomic_init(&t->log_errno, 0);
    return t;
}

/* Closes the sink, if one was opened, and frees what alloc_telem and the sink allocated; the
 * writer, if it was started, has been joined. */
static void free_telem(telem *t)
{
    if (t->lcm) lcm_destroy(t->lcm);
    if (t->log) lcm_eventlog_destroy(t->log); /* the writer has written out every batch */
    free(t->log_buf);
    free(t->ring);
    free(t);
}

/* Starts the writer on a telem with its sink open; on failure frees t (free_telem). */
static telem *start_writer(telem *t, char *err, uint32_t err_len)
{
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    pthread_mutex_init(&t->mu, NULL);
    pthread_cond_init(&t->data, &ca);
    pthread_cond_init(&t->space, NULL);
    pthread_condattr_destroy(&ca);
    /* A small stack: the writer only calls lcm_publish or lcm_eventlog_write_event. It matters
     * under --rt-priority, whose mlockall would otherwise pin the default 8 MiB thread stack. */
    pthread_attr_t ta;
    pthread_attr_init(&ta);
    pthread_attr_setstacksize(&ta, WRITER_STACK_BYTES);
    const int e = pthread_create(&t->writer, &ta, writer_main, t);
    pthread_attr_destroy(&ta);
    if (e != 0) {
        snprintf(err, err_len, "cannot start the telemetry writer thread: %s", strerror(e));
        pthread_cond_destroy(&t->data);
        pthread_cond_destroy(&t->space);
        pthread_mutex_destroy(&t->mu);
        free_telem(t);
        return NULL;
    }
    pthread_setname_np(t->writer, "telem-writer"); /* for top -H, perf, /proc: a label only */
    return t;
}

telem *telem_open(const char *url, int lossless, char *err, uint32_t err_len)
{
    telem *t = alloc_telem(lossless, err, err_len);
    if (!t) return NULL;
    t->lcm = lcm_create(url && url[0] ? url : NULL);
    if (!t->lcm) {
        snprintf(
            err, err_len,
            "cannot open LCM with URL '%s' (see lcm_create: e.g. udpm://239.255.76.67:7667?ttl=0, "
            "file:///path/log.lcmlog?mode=w, memq://); for udpm without a multicast route, run "
            "under tools/netns-run",
            url && url[0] ? url : "(LCM default)");
        free_telem(t);
        return NULL;
    }
    return start_writer(t, err, err_len);
}

telem *telem_open_log(const char *path, int lossless, char *err, uint32_t err_len)
{
    telem *t = alloc_telem(lossless, err, err_len);
    if (!t) return NULL;
    errno = 0;
    t->log = lcm_eventlog_create(path, "w");
    const int open_errno = errno;
    t->log_buf = t->log ? malloc(LOG_BUF_BYTES) : NULL;
    if (!t->log || !t->log_buf) {
        snprintf(err, err_len,
                 "cannot write the LCM log '%s': %s (is its folder there and writable?)", path,
                 t->log ? "out of memory for its buffer" : strerror(open_errno ? open_errno : EIO));
        free_telem(t);
        return NULL;
    }
    /* A MiB buffer, written out after each batch, and no stdio lock: only the writer thread
     * touches the stream until telem_close has joined it. LCM's file provider writes through a
     * default FILE (a write() per 4 KiB, a lock per field of every event) and allocates a copy
     * of each event. */
    setvbuf(t->log->f, t->log_buf, _IOFBF, LOG_BUF_BYTES);
    __fsetlocking(t->log->f, FSETLOCKING_BYCALLER);
    return start_writer(t, err, err_len);
}

void telem_flush(telem *t)
{
    pthread_mutex_lock(&t->mu);
    while (t->used > 0) {
        pthread_cond_signal(&t->data);
        pthread_cond_wait(&t->space, &t->mu);
    }
    pthread_mutex_unlock(&t->mu);
}

void telem_close(telem *t)
{
    if (!t) return;
    pthread_mutex_lock(&t->mu);
    t->stop = 1;
    pthread_cond_signal(&t->data);
    pthread_mutex_unlock(&t->mu);
    pthread_join(t->writer, NULL); /* it publishes everything still queued first */
    pthread_cond_destroy(&t->data);
    pthread_cond_destroy(&t->space);
    pthread_mutex_destroy(&t->mu);
    free_telem(t);
}

int telem_writer_avoid_cpu(telem *t, int cpu)
{
    cpu_set_t set;
    int e = pthread_getaffinity_np(t->writer, sizeof set, &set);
    if (e) return e;
    if (cpu < 0 || cpu >= CPU_SETSIZE) return EINVAL;
    CPU_CLR(cpu, &set);
    if (CPU_COUNT(&set) == 0) return EINVAL;
    return pthread_setaffinity_np(t->writer, sizeof set, &set);
}

int telem_writer_background(telem *t)
{
    const struct sched_param sp = {.sched_priority = 0};
    return pthread_setschedparam(t->writer, SCHED_IDLE, &sp);
}

uint64_t telem_failures(const telem *t)
{
    return atomic_load(&((telem *)t)->failures);
}

int telem_log_errno(const telem *t)
{
    return atomic_load(&((telem *)t)->log_errno);
}

/* Reserves room for one record of `len` data bytes on `channel` and returns where its data
 * goes (NULL: dropped and counted); telem_commit makes it the writer's. */
static uint8_t *reserve(telem *t, const char *channel, size_t len, size_t *rec_out, size_t *at_out)
{
    const size_t chlen = strlen(channel);
    const size_t rec = HDR + pad8(chlen + 1u) + pad8(len);
    if (rec > RING_BYTES / 2u || chlen > UINT16_MAX || len >= WRAP) {
        atomic_fetch_add(&t->failures, 1);
        return NULL;
    }
    pthread_mutex_lock(&t->mu);
    size_t head = t->head, waste = wrap_waste(head, rec);
    while (t->used + waste + rec > RING_BYTES) {
        if (!t->lossless) {
            pthread_mutex_unlock(&t->mu);
            atomic_fetch_add(&t->failures, 1);
            return NULL;
        }
        pthread_cond_signal(&t->data);
        pthread_cond_wait(&t->space, &t->mu);
        head = t->head;
        waste = wrap_waste(head, rec);
    }
    pthread_mutex_unlock(&t->mu);
    if (waste >= HDR) {
        const uint32_t w = WRAP;
        memcpy(t->ring + head, &w, sizeof w);
    }
    const size_t at = waste ? 0 : head;
    const uint32_t len32 = (uint32_t)len;
    const uint16_t ch16 = (uint16_t)chlen, zero = 0;
    memcpy(t->ring + at, &len32, sizeof len32);
    memcpy(t->ring + at + 4, &ch16, sizeof ch16);
    memcpy(t->ring + at + 6, &zero, sizeof zero);
    memcpy(t->ring + at + HDR, channel, chlen + 1u);
    *rec_out = waste + rec;
    *at_out = at + rec;
    return t->ring + at + HDR + pad8(chlen + 1u);
}

static void commit(telem *t, size_t rec, size_t new_head)
{
    pthread_mutex_lock(&t->mu);
    t->used += rec;
    t->head = new_head % RING_BYTES;
    if (t->used > WAKE_FILL) pthread_cond_signal(&t->data);
    pthread_mutex_unlock(&t->mu);
}

static void telem_event_msg(telem *t, const cuffsafe_event_t *m);

#define TELEM_PUBLISH(fn, type, channel)                                                \
    void fn(telem *t, const type *m)                                                    \
    {                                                                                   \
        const int len = type##_encoded_size(m);                                         \
        size_t rec, head;                                                               \
        uint8_t *buf = len > 0 ? reserve(t, channel, (size_t)len, &rec, &head) : NULL;  \
        if (!buf) {                                                                     \
            if (len <= 0) atomic_fetch_add(&t->failures, 1);                            \
            return;                                                                     \
        }                                                                               \
        if (type##_encode(buf, 0, len, m) != len) {                                     \
            /* cannot happen for a size the encoder itself gave; keep the slot empty */ \
            atomic_fetch_add(&t->failures, 1);                                          \
            memset(buf, 0, (size_t)len);                                                \
        }                                                                               \
        commit(t, rec, head);                                                           \
    }

TELEM_PUBLISH(telem_robot_state, cuffsafe_robot_state_t, TELEM_CH_ROBOT_STATE)
TELEM_PUBLISH(telem_proximity, cuffsafe_proximity_t, TELEM_CH_PROXIMITY)
TELEM_PUBLISH(telem_impedance, cuffsafe_impedance_t, TELEM_CH_IMPEDANCE)
TELEM_PUBLISH(telem_qp, cuffsafe_qp_t, TELEM_CH_QP)
TELEM_PUBLISH(telem_manip, cuffsafe_manip_t, TELEM_CH_MANIP)
TELEM_PUBLISH(telem_node_health, cuffsafe_node_health_t, TELEM_CH_NODE_HEALTH)
TELEM_PUBLISH(telem_cycle, cuffsafe_cycle_t, TELEM_CH_CYCLE)
TELEM_PUBLISH(telem_run, cuffsafe_run_t, TELEM_CH_RUN)
TELEM_PUBLISH(telem_world_stats, cuffsafe_world_stats_t, TELEM_CH_WORLD_STATS)
TELEM_PUBLISH(telem_event_msg, cuffsafe_event_t, TELEM_CH_EVENT)

void telem_event(telem *t, int64_t utime, const char *kind, int8_t node, double detect_latency_ms,
                 const char *detail)
{
    cuffsafe_event_t e = {
        .utime = utime,
        .mono_us = (int64_t)app_mono_us(),
        .kind = (char *)kind,
        .node = node,
        .detect_latency_ms = detect_latency_ms,
        .detail = (char *)detail,
    };
    telem_event_msg(t, &e);
}
