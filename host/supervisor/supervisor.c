#include "host/supervisor/supervisor.h"

#include <assert.h>
#include <stdio.h>
#include <string.h>

#include "cuff.h"

/* Wire values from proto/cuff.dbc (cantools' constants; the same for every node and module). */
#define NODE_OPERATIONAL CUFF_HB_N1_STATE_OPERATIONAL_CHOICE
#define TOF_VALID        CUFF_PROX_N1_P0_M0_STATUS_VALID_CHOICE
#define TOF_NO_TARGET    CUFF_PROX_N1_P0_M0_STATUS_NO_TARGET_CHOICE
#define TOF_STUCK        CUFF_PROX_N1_P0_M0_STATUS_STUCK_CHOICE
#define TOF_TOO_CLOSE    CUFF_PROX_N1_P0_M0_STATUS_TOO_CLOSE_CHOICE

static const char *const KIND_NAMES[SUP_KIND_COUNT] = {
    "heartbeat_timeout", "frame_timeout", "crc",          "counter",     "dlc",
    "unknown_id",        "flood",         "stuck_sensor", "implausible", "bus_error"};

const char *sup_kind_name(sup_kind k)
{
    return k < SUP_KIND_COUNT ? KIND_NAMES[k] : "?";
}

void sup_settings_default(sup_settings *s)
{
    s->hb_timeout_us = 300000u;
    s->recover_us = 500000u;
    s->degraded_speed = 0.3;
    s->range_rate_max_m_s = 5.0;
    s->cap_tof_far_mm = 300u;
    s->implausible_cycles = 5u;
    s->stuck_cycles = 50u;
}

void sup_init(supervisor *sv, const sup_settings *s)
{
    memset(sv, 0, sizeof *sv);
    sv->set = *s;
    sv->speed = 1.0;
}

static void add_event(supervisor *sv, uint64_t t_us, const char *kind, int8_t node,
                      double latency_ms, const char *detail)
{
    assert(sv->events.n < SUP_EVENTS_MAX && "the application clears the events after every call");
    sup_event *e = &sv->events.ev[sv->events.n++];
    *e = (sup_event){.t_us = t_us, .kind = kind, .node = node, .latency_ms = latency_ms};
    snprintf(e->detail, sizeof e->detail, "%s", detail);
}

void sup_events_clear(supervisor *sv)
{
    sv->events.n = 0;
}

static void raise_fault(supervisor *sv, uint32_t i, sup_kind k, uint64_t t_us, double latency_ms,
                        const char *detail)
{
    sup_node *n = &sv->node[i];
    n->last_bad_us = t_us;
    if (n->active[k]) return;
    n->active[k] = true;
    n->since_us[k] = t_us;
    n->faults++;
    sv->faults_total++;
    add_event(sv, t_us, sup_kind_name(k), (int8_t)CUFF_DESC[i].cuff, latency_ms, detail);
}

void sup_bus_error(supervisor *sv, uint64_t t_us, const char *what)
{
    sv->bus_errors++;
    for (uint32_t i = 0; i < CUFF_COUNT; i++) raise_fault(sv, i, SUP_BUS_ERROR, t_us, -1.0, what);
}

/* Counter deltas since the last cycle: each increase is a fault of its kind. */
static void check_counters(supervisor *sv, uint32_t i, const canrx_node *cn, uint64_t t_us)
{
    sup_node *n = &sv->node[i];
    const canrx_counters *c = &cn->cnt, *s = &n->seen;
    char d[96];
#define DELTA(field, kind, label)                                               \
    if (c->field > s->field) {                                                  \
        snprintf(d, sizeof d, "%u %s", (unsigned)(c->field - s->field), label); \
        raise_fault(sv, i, kind, t_us, -1.0, d);                                \
    }
    DELTA(missing, SUP_FRAME_TIMEOUT, "PROX frames missing at the deadline")
    DELTA(bad_crc, SUP_CRC, "frames with a bad E2E CRC")
    DELTA(repeated, SUP_COUNTER, "repeated E2E counters")
    DELTA(wrong_seq, SUP_COUNTER, "out-of-sequence E2E counters")
    DELTA(lost, SUP_COUNTER, "frames lost per E2E counter gaps")
    DELTA(bad_dlc, SUP_DLC, "frames with a wrong DLC")
    DELTA(unknown_id, SUP_UNKNOWN_ID, "frames at unknown ids in the node's range")
    DELTA(flood, SUP_FLOOD, "frames dropped above the node's rate bound")
    DELTA(bad_value, SUP_IMPLAUSIBLE, "signals outside their DBC range")
#undef DELTA
    n->seen = *c;
}

/* Plausibility of the module data of the current SYNC cycle. */
static void check_modules(supervisor *sv, uint32_t i, const canrx_node *cn, uint8_t modules,
                          uint64_t t_us)
{
    sup_node *n = &sv->node[i];
    /* A ToF of this cuff that sees something within cap_tof_far_mm, or something too close to
     * range, corroborates a capacitive "near" of the other modules: an electrode senses all
     * round, a ToF only in its narrow cone, so an object beside a module (or the body a cuff
     * touches, which its other modules' electrodes feel) is near for one and unseen by the
     * other. A stuck electrode with nothing around stays uncorroborated. */
    bool corroborated = false;
    for (uint32_t m = 0; m < modules; m++) {
        const canrx_module *md = &cn->module[m];
        if (md->seen && (md->tof_status == TOF_TOO_CLOSE ||
                         (md->tof_status == TOF_VALID && md->range_mm <= sv->set.cap_tof_far_mm)))
            corroborated = true;
    }
    for (uint32_t m = 0; m < modules; m++) {
        const canrx_module *md = &cn->module[m];
        if (!md->seen || md->cycle == n->prev_cycle[m]) continue;
        char d[96];
        if (md->tof_status == TOF_VALID && n->prev_rx_us[m] != 0 && md->rx_us > n->prev_rx_us[m]) {
            const double dt_s = 1e-6 * (double)(md->rx_us - n->prev_rx_us[m]);
            const double rate = 1e-3 *
                                (double)(md->range_mm > n->prev_range_mm[m]
                                             ? md->range_mm - n->prev_range_mm[m]
                                             : n->prev_range_mm[m] - md->range_mm) /
                                (dt_s > 0.005 ? dt_s : 0.005);
            if (n->prev_range_mm[m] != 0 && rate > sv->set.range_rate_max_m_s) {
                snprintf(d, sizeof d, "module %u range jumped %u -> %u mm", (unsigned)m,
                         (unsigned)n->prev_range_mm[m], (unsigned)md->range_mm);
                raise_fault(sv, i, SUP_IMPLAUSIBLE, t_us, -1.0, d);
            }
        }
        /* Stuck: the ToF's noise (some mm) moves a real module's filtered range within a few
         * samples; the same valid value for stuck_cycles SYNC cycles (25 ToF samples) is a part
         * that no longer measures. Any other status ends the run. The node's own STUCK status
         * counts at once. */
        if (md->tof_status != 0) {
            n->same_cycles[m] = 0;
        } else if (n->same_cycles[m] > 0 && md->range_mm == n->same_range_mm[m]) {
            if (n->same_cycles[m] < UINT32_MAX) n->same_cycles[m]++;
        } else {
            n->same_range_mm[m] = md->range_mm;
            n->same_cycles[m] = 1;
        }
        if (md->tof_status == TOF_STUCK || n->same_cycles[m] >= sv->set.stuck_cycles) {
            snprintf(d, sizeof d, "module %u ToF %s at %u mm", (unsigned)m,
                     md->tof_status == TOF_STUCK ? "reported stuck" : "unchanged",
                     (unsigned)n->same_range_mm[m]);
            raise_fault(sv, i, SUP_STUCK_SENSOR, t_us, -1.0, d);
        }
        /* Capacitive near means something within a few cm; a ToF that sees nothing in its
         * whole range (NO_TARGET) or something beyond cap_tof_far_mm contradicts it, unless a
         * ToF of the same cuff corroborates it (above). */
        const bool contradict = md->cap && !corroborated &&
                                ((md->tof_status == TOF_VALID &&
                                  md->range_mm > sv->set.cap_tof_far_mm) ||
                                 md->tof_status == TOF_NO_TARGET);
        n->contradict_cycles[m] = contradict ? n->contradict_cycles[m] + 1 : 0;
        if (n->contradict_cycles[m] >= sv->set.implausible_cycles) {
            snprintf(d, sizeof d, "module %u capacitive near while ToF reads %u mm", (unsigned)m,
                     (unsigned)md->range_mm);
            raise_fault(sv, i, SUP_IMPLAUSIBLE, t_us, -1.0, d);
        }
        n->prev_range_mm[m] = md->tof_status == TOF_VALID ? md->range_mm : 0;
        n->prev_cycle[m] = md->cycle;
        n->prev_rx_us[m] = md->rx_us;
    }
}

void sup_step(supervisor *sv, const canrx_config *rxc, const canrx_state *rx, uint64_t bus_dropped,
              uint64_t t_us, uint64_t now_us, bool link_forced_near[7])
{
    if (bus_dropped > sv->seen_dropped) {
        sv->seen_dropped = bus_dropped;
        sup_bus_error(sv, t_us, "frames dropped or not written by the bus");
    }
    const bool bus_unknown = rx->unknown_id > sv->node[0].seen_bus_unknown;
    const bool bus_flood = rx->flood > sv->node[0].seen_bus_flood;
    sv->n_untrusted = 0;
    for (uint32_t i = 0; i < rxc->node_count && i < CUFF_COUNT; i++) {
        sup_node *n = &sv->node[i];
        const canrx_node *cn = &rx->node[i];
        check_counters(sv, i, cn, t_us);
        if (bus_unknown)
            raise_fault(sv, i, SUP_UNKNOWN_ID, t_us, -1.0, "frames at ids unknown on the cuff bus");
        if (bus_flood) raise_fault(sv, i, SUP_FLOOD, t_us, -1.0, "cuff bus flooded");
        const uint64_t hb_age = cn->hb_seen && now_us > cn->hb_rx_us ? now_us - cn->hb_rx_us : 0;
        if (cn->hb_seen && hb_age > sv->set.hb_timeout_us) {
            char d[64];
            snprintf(d, sizeof d, "no heartbeat for %.0f ms", 1e-3 * (double)hb_age);
            /* latency from the first heartbeat that did not come (one period after the last) */
            raise_fault(sv, i, SUP_HEARTBEAT_TIMEOUT, t_us,
                        1e-3 * (double)(hb_age - SUP_HB_PERIOD_US), d);
        }
        if (cn->hb_seen && cn->state != NODE_OPERATIONAL) {
            raise_fault(sv, i, SUP_HEARTBEAT_TIMEOUT, t_us, -1.0, "node not operational");
        }
        if (cn->diag_stuck_mask) {
            char d[64];
            snprintf(d, sizeof d, "stuck module mask 0x%03x", (unsigned)cn->diag_stuck_mask);
            raise_fault(sv, i, SUP_STUCK_SENSOR, t_us, -1.0, d);
        }
        check_modules(sv, i, cn, rxc->node[i].module_count, t_us);

        bool any = false;
        for (uint32_t k = 0; k < SUP_KIND_COUNT; k++) any |= n->active[k];
        if (any && t_us - n->last_bad_us >= sv->set.recover_us) {
            for (uint32_t k = 0; k < SUP_KIND_COUNT; k++) n->active[k] = false;
            any = false;
            sv->recoveries_total++;
            add_event(sv, t_us, "recovered", (int8_t)CUFF_DESC[i].cuff, -1.0, "healthy again");
        }
        n->untrusted = any;
        if (any) {
            sv->n_untrusted++;
            const uint8_t link = CUFF_DESC[i].link;
            if (link >= 1 && link <= 7) link_forced_near[link - 1] = true;
        }
    }
    sv->node[0].seen_bus_unknown = rx->unknown_id;
    sv->node[0].seen_bus_flood = rx->flood;
    const bool stop = sv->n_untrusted > 1;
    if (stop != sv->stop)
        add_event(sv, t_us, stop ? "soft_stop" : "soft_stop_end", 0, -1.0,
                  stop ? "more than one cuff untrusted: controlled soft stop"
                       : "at most one cuff untrusted");
    sv->stop = stop;
    sv->speed = stop ? 0.0 : sv->n_untrusted ? sv->set.degraded_speed : 1.0;
}

bool sup_awaited(const supervisor *sv, const canrx_state *rx, uint32_t i, uint64_t now_us)
{
    const canrx_node *cn = &rx->node[i];
    return !(cn->hb_seen && now_us > cn->hb_rx_us && now_us - cn->hb_rx_us > sv->set.hb_timeout_us);
}
