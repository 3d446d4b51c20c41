/* supervisor: decides, every control cycle, which cuffs' data can be trusted.
 *
 * Fault kinds (named in telemetry events and in tools/report's `faults`), each with its
 * detection bound (docs/supervisor.md has the table):
 *   heartbeat_timeout  no good heartbeat for hb_timeout_us (3 heartbeat periods)
 *   frame_timeout      a PROX frame a SYNC asked for did not come by the deadline
 *   crc                a frame failed its E2E CRC
 *   counter            repeated, skipped or out-of-sequence E2E alive counter (replay, spoof)
 *   dlc                a frame with the wrong length
 *   unknown_id         an id in a node's range that is none of its messages, or unknown on the bus
 *   flood              more frames than the bus or a node can legitimately send in a window
 *   stuck_sensor       the node's diagnostics or PROX status report a stuck module, or a
 *                      module's valid range stays the same to the mm for stuck_cycles SYNC
 *                      cycles (a real ToF's noise moves it every few samples)
 *   implausible        ToF and capacitive contradict each other (capacitive near while the
 *                      ToF sees nothing or something far), a range jumps faster than anything
 *                      physical, or a signal is outside its DBC range
 *   bus_error          the bus refused a write or went down
 * Reaction: while a cuff is faulted it is untrusted; its link is treated as touching an obstacle
 * (so the joints that move it go soft) and the task slows to `degraded_speed`; with more than
 * one cuff untrusted the robot makes a controlled, soft stop. A fault clears after the cuff has
 * been healthy for `recover_us`; stiffness then returns only as the energy tank allows (the
 * impedance controller's normal rise path). Every fault and recovery is an event.
 *
 * Events are returned, not published: each call that may raise some leaves them in
 * sv->events, in order, for the application to publish (robot-host's telemetry) and clear
 * (sup_events_clear). The supervisor sees neither LCM nor a clock.
 */
#ifndef HOST_SUPERVISOR_SUPERVISOR_H
#define HOST_SUPERVISOR_SUPERVISOR_H
#include <stdbool.h>
#include <stdint.h>

#include "cuff_desc.h"
#include "host/canrx/canrx.h"

#define SUP_HB_PERIOD_US 100000u /* the nodes' heartbeat period (proto/cuff.dbc) */

typedef enum {
    SUP_HEARTBEAT_TIMEOUT = 0,
    SUP_FRAME_TIMEOUT,
    SUP_CRC,
    SUP_COUNTER,
    SUP_DLC,
    SUP_UNKNOWN_ID,
    SUP_FLOOD,
    SUP_STUCK_SENSOR,
    SUP_IMPLAUSIBLE,
    SUP_BUS_ERROR,
    SUP_KIND_COUNT
} sup_kind;

typedef struct {
    uint32_t hb_timeout_us;      /* 300 ms: three 100 ms heartbeat periods */
    uint32_t recover_us;         /* healthy this long before a fault clears: 500 ms */
    double degraded_speed;       /* task speed with one cuff untrusted: 0.3 */
    double range_rate_max_m_s;   /* faster range changes are implausible: 5 m/s */
    uint32_t cap_tof_far_mm;     /* capacitive "touching" while ToF sees beyond this: 300 mm */
    uint32_t implausible_cycles; /* ... for this many SYNC cycles in a row: 5 */
    uint32_t stuck_cycles;       /* a valid range unchanged to the mm this many SYNC cycles: 50 */
} sup_settings;

typedef struct {
    bool active[SUP_KIND_COUNT];
    uint64_t since_us[SUP_KIND_COUNT]; /* plant time of detection */
    uint64_t last_bad_us;              /* plant time the cuff last looked faulty */
    bool untrusted;
    canrx_counters seen; /* counters at the last check */
    uint32_t seen_bus_unknown, seen_bus_flood;
    uint16_t prev_range_mm[CUFF_MODULES_MAX];
    uint32_t prev_cycle[CUFF_MODULES_MAX];
    uint64_t prev_rx_us[CUFF_MODULES_MAX];
    uint32_t contradict_cycles[CUFF_MODULES_MAX];
    uint16_t same_range_mm[CUFF_MODULES_MAX]; /* the last valid range, for the stuck check */
    uint32_t same_cycles[CUFF_MODULES_MAX];   /* SYNC cycles it has been valid and unchanged */
    uint32_t faults;                          /* faults detected since start */
} sup_node;

/* One event: a fault raised, a cuff recovered, the soft stop begun or ended. */
typedef struct {
    uint64_t t_us; /* plant time */
    /* a fault kind's name (sup_kind_name), "recovered", "soft_stop", "soft_stop_end" */
    const char *kind;
    int8_t node;       /* cuff 1..3, 0: none in particular */
    double latency_ms; /* from the cause, where known; else -1 */
    char detail[96];
} sup_event;

/* At most: every kind for every cuff, their recoveries and the stop in one sup_step, plus
 * sup_bus_error's; the application clears after each call that may add some. */
#define SUP_EVENTS_MAX (CUFF_COUNT * (SUP_KIND_COUNT + 2u) + 2u)

typedef struct {
    sup_event ev[SUP_EVENTS_MAX];
    uint32_t n;
} sup_events;

typedef struct {
    sup_settings set;
    sup_node node[CUFF_COUNT];
    uint64_t bus_errors, seen_dropped;
    uint32_t n_untrusted;
    bool stop;    /* controlled soft stop in force */
    double speed; /* task speed factor for the controller */
    uint32_t faults_total, recoveries_total;
    sup_events events; /* raised since the last sup_events_clear */
} supervisor;

void sup_settings_default(sup_settings *s);
void sup_init(supervisor *sv, const sup_settings *s);
/* A bus write failed (SYNC, command). */
void sup_bus_error(supervisor *sv, uint64_t t_us, const char *what);
/* The application has published sv->events. */
void sup_events_clear(supervisor *sv);
/* One control cycle: look at the receive side's counters and data; mark the links of untrusted
 * cuffs in link_forced_near (links 1..7 at 0..6). t_us: plant time; now_us: the clock the
 * receive times are on (plant time in SIL, the monotonic clock in HIL); bus_dropped: frames the
 * bus layer itself dropped or failed to write. */
void sup_step(supervisor *sv, const canrx_config *rxc, const canrx_state *rx, uint64_t bus_dropped,
              uint64_t t_us, uint64_t now_us, bool link_forced_near[7]);
const char *sup_kind_name(sup_kind k);
/* Lockstep: whether to wait for node i's frames after a SYNC. Not for a node whose heartbeat is
 * overdue (now_us on the receive clock): it is silent, and waiting the full bound every SYNC
 * would only slow the run while the fault is already known. */
bool sup_awaited(const supervisor *sv, const canrx_state *rx, uint32_t i, uint64_t now_us);

#endif
