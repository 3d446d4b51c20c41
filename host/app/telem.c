#include "host/app/telem.h"

#include <lcm/lcm.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

struct telem {
    lcm_t *lcm;
    uint64_t failures;
};

telem *telem_open(const char *url, char *err, uint32_t err_len)
{
    /* Start-up only: the one allocation of the telemetry path. */
    telem *t = calloc(1, sizeof *t);
    if (!t) {
        snprintf(err, err_len, "out of memory");
        return NULL;
    }
    t->lcm = lcm_create(url && url[0] ? url : NULL);
    if (!t->lcm) {
        snprintf(err, err_len, "cannot open LCM with URL '%s' (see lcm_create: e.g. udpm://239.255.76.67:7667?ttl=0, "
                 "file:///path/log.lcmlog?mode=w, memq://); for udpm without a multicast route, run under tools/netns-run",
                 url && url[0] ? url : "(LCM default)");
        free(t);
        return NULL;
    }
    return t;
}

void telem_close(telem *t)
{
    if (!t) return;
    lcm_destroy(t->lcm);
    free(t);
}

uint64_t telem_failures(const telem *t) { return t->failures; }

#define TELEM_PUBLISH(fn, type, channel)                                  \
    void fn(telem *t, const type *m)                                       \
    {                                                                      \
        if (type##_publish(t->lcm, channel, m) != 0) t->failures++;        \
    }

TELEM_PUBLISH(telem_robot_state, cuffsafe_robot_state_t, TELEM_CH_ROBOT_STATE)
TELEM_PUBLISH(telem_proximity, cuffsafe_proximity_t, TELEM_CH_PROXIMITY)
TELEM_PUBLISH(telem_impedance, cuffsafe_impedance_t, TELEM_CH_IMPEDANCE)
TELEM_PUBLISH(telem_qp, cuffsafe_qp_t, TELEM_CH_QP)
TELEM_PUBLISH(telem_manip, cuffsafe_manip_t, TELEM_CH_MANIP)
TELEM_PUBLISH(telem_node_health, cuffsafe_node_health_t, TELEM_CH_NODE_HEALTH)
TELEM_PUBLISH(telem_cycle, cuffsafe_cycle_t, TELEM_CH_CYCLE)
TELEM_PUBLISH(telem_run, cuffsafe_run_t, TELEM_CH_RUN)

void telem_event(telem *t, int64_t utime, const char *kind, int8_t node, double detect_latency_ms,
                 const char *detail)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    cuffsafe_event_t e = {
        .utime = utime, .mono_us = (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000, .kind = (char *)kind, .node = node,
        .detect_latency_ms = detect_latency_ms, .detail = (char *)detail,
    };
    if (cuffsafe_event_t_publish(t->lcm, TELEM_CH_EVENT, &e) != 0) t->failures++;
}
