/* telem: robot-host's telemetry on LCM (types in proto/telemetry.lcm, channels below).
 *
 * The URL is LCM's: NULL or "" for LCM's default (udpm://239.255.76.67:7667?ttl=0, or
 * $LCM_DEFAULT_URL), "file:///path/run.lcmlog?mode=w" to write a log through LCM's file
 * provider, "memq://" for tests; or telem_open_log writes the same log without a provider.
 *
 * The control loop only encodes: each telem_* call encodes its message into a ring sized at
 * open (no allocation per message) and returns; a writer thread hands the messages to LCM in
 * order (a sendto per message for udpm, buffered writes for a log), at most 2 ms later. So
 * sockets and file I/O never sit in the 1 kHz cycle, and on a machine with a second core they
 * cost the loop nothing, provided the writer runs on another core: on a kernel without
 * preemption a write() in progress on the loop's core delays the loop's wake-up until it ends
 * (robot-host --rt-cpu, telem_writer_avoid_cpu). When the ring is full: a lossless telem
 * (lockstep runs, whose logs must be complete) waits for the writer; otherwise (real-time
 * runs, where the cycle must not wait) the message is dropped. Drops and messages LCM refused
 * are counted (telem_failures), never fatal.
 */
#ifndef HOST_APP_TELEM_H
#define HOST_APP_TELEM_H
#include <stdbool.h>
#include <stdint.h>

#include "cuffsafe_cycle_t.h"
#include "cuffsafe_event_t.h"
#include "cuffsafe_impedance_t.h"
#include "cuffsafe_manip_t.h"
#include "cuffsafe_node_health_t.h"
#include "cuffsafe_proximity_t.h"
#include "cuffsafe_qp_t.h"
#include "cuffsafe_robot_state_t.h"
#include "cuffsafe_run_t.h"
#include "cuffsafe_world_stats_t.h"

#define TELEM_CH_ROBOT_STATE "CUFF_ROBOT_STATE"
#define TELEM_CH_PROXIMITY   "CUFF_PROXIMITY"
#define TELEM_CH_IMPEDANCE   "CUFF_IMPEDANCE"
#define TELEM_CH_QP          "CUFF_QP"
#define TELEM_CH_MANIP       "CUFF_MANIP"
#define TELEM_CH_NODE_HEALTH "CUFF_NODE_HEALTH"
#define TELEM_CH_CYCLE       "CUFF_CYCLE"
#define TELEM_CH_EVENT       "CUFF_EVENT"
#define TELEM_CH_RUN         "CUFF_RUN"
#define TELEM_CH_WORLD_STATS "CUFF_WORLD_STATS"

typedef struct telem telem;

/* NULL with a message in err when LCM cannot be opened with that URL. lossless: see above. */
telem *telem_open(const char *url, int lossless, char *err, uint32_t err_len);
/* The same telemetry written straight to an LCM log file at path (created or truncated) with
 * LCM's own log writer (lcm_eventlog, the format lcm-logger writes), as "file://path?mode=w"
 * would, for less of the writer's CPU: a write() per batch the writer takes from the ring, no
 * allocation or lock per event.
 * NULL with a message in err when the file cannot be created. */
telem *telem_open_log(const char *path, int lossless, char *err, uint32_t err_len);
/* Publishes everything queued, then stops the writer and closes LCM. */
void telem_close(telem *t);
/* Returns once the writer has handed every message queued so far to LCM (a log: written to
 * the file, a failure counted in telem_failures). */
void telem_flush(telem *t);
/* Keep the writer thread off CPU cpu (robot-host's control thread has it: host/app/rt_pace.h).
 * 0, or an errno value (EINVAL: no other CPU left to it). */
int telem_writer_avoid_cpu(telem *t, int cpu);
/* Let the writer run only on a CPU that has nothing else to do (SCHED_IDLE): for a lossless
 * run whose own threads keep every CPU busy (robot-host --threads 2 on two CPUs), where a
 * writer of normal priority takes its time from one of them in the middle of a step. It still
 * gets its turn: when the ring is full the loop waits for it, and telem_flush does. Not for
 * real-time runs, which drop what the writer has not taken. 0, or an errno value. */
int telem_writer_background(telem *t);
/* Messages dropped (ring full, real-time) or refused by LCM, and a log's failed writes, since
 * open. */
uint64_t telem_failures(const telem *t);
/* The errno of the first write to the log (telem_open_log) that failed, e.g. ENOSPC for a full
 * disk; 0 when none failed, or the telemetry is not a log. */
int telem_log_errno(const telem *t);

void telem_robot_state(telem *t, const cuffsafe_robot_state_t *m);
void telem_proximity(telem *t, const cuffsafe_proximity_t *m);
void telem_impedance(telem *t, const cuffsafe_impedance_t *m);
void telem_qp(telem *t, const cuffsafe_qp_t *m);
void telem_manip(telem *t, const cuffsafe_manip_t *m);
void telem_node_health(telem *t, const cuffsafe_node_health_t *m);
void telem_cycle(telem *t, const cuffsafe_cycle_t *m);
void telem_run(telem *t, const cuffsafe_run_t *m);
void telem_world_stats(telem *t, const cuffsafe_world_stats_t *m);
/* An event; kind and detail are copied by LCM's encoder before return. */
void telem_event(telem *t, int64_t utime, const char *kind, int8_t node, double detect_latency_ms,
                 const char *detail);

#endif
