/* torque_log.c: see torque_log.h. The log is read with LCM's own event-log reader and the
 * generated decoder of robot_state_t (proto/telemetry.lcm). */
#include "sim/tools/torque_log.h"

#include <stdio.h>
#include <string.h>

#include <lcm/eventlog.h>

#include "cuffsafe_robot_state_t.h"
#include "cuffsafe_run_t.h"

_Static_assert(sizeof(((cuffsafe_robot_state_t *)0)->tau_cmd_nm) ==
                       sizeof(((torque_log *)0)->tau_nm[0]) &&
                   sizeof(((cuffsafe_robot_state_t *)0)->q_rad) ==
                       sizeof(((torque_log *)0)->q_rad[0]),
               "robot_state_t carries the plant's joints");

int torque_log_read(const char *path, torque_log *tl, char *err, size_t err_len)
{
    lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
    if (!log) {
        snprintf(err, err_len, "%s: cannot open as an LCM log", path);
        return -1;
    }
    tl->n = 0;
    tl->scenario[0] = '\0';
    int rc = 0;
    for (lcm_eventlog_event_t *ev; rc == 0 && (ev = lcm_eventlog_read_next_event(log));
         lcm_eventlog_free_event(ev)) {
        if (!strcmp(ev->channel, "CUFF_RUN") && !tl->scenario[0]) {
            cuffsafe_run_t run;
            if (cuffsafe_run_t_decode(ev->data, 0, (int)ev->datalen, &run) >= 0) {
                snprintf(tl->scenario, sizeof tl->scenario, "%s", run.scenario);
                cuffsafe_run_t_decode_cleanup(&run);
            }
            continue;
        }
        if (strcmp(ev->channel, "CUFF_ROBOT_STATE") != 0) continue;
        cuffsafe_robot_state_t m;
        if (cuffsafe_robot_state_t_decode(ev->data, 0, (int)ev->datalen, &m) < 0) {
            snprintf(err, err_len,
                     "%s: event %lld on CUFF_ROBOT_STATE does not decode as robot_state_t", path,
                     (long long)ev->eventnum);
            rc = -1;
            continue;
        }
        if (tl->n >= TORQUE_LOG_MAX) {
            snprintf(err, err_len, "%s: more than %u control cycles", path, TORQUE_LOG_MAX);
            rc = -1;
        } else if (m.utime != (int64_t)tl->n * PLANT_DT_US) {
            snprintf(err, err_len,
                     "%s: robot_state %u has utime %lld, want %llu (one per %u us cycle from 0: "
                     "a lockstep run's log)",
                     path, tl->n, (long long)m.utime, (unsigned long long)tl->n * PLANT_DT_US,
                     (unsigned)PLANT_DT_US);
            rc = -1;
        } else {
            memcpy(tl->tau_nm[tl->n], m.tau_cmd_nm, sizeof tl->tau_nm[0]);
            memcpy(tl->q_rad[tl->n], m.q_rad, sizeof tl->q_rad[0]);
            tl->n++;
        }
        cuffsafe_robot_state_t_decode_cleanup(&m);
    }
    lcm_eventlog_destroy(log);
    if (rc == 0 && tl->n == 0) {
        snprintf(err, err_len, "%s: no CUFF_ROBOT_STATE message (not a robot-host log?)", path);
        rc = -1;
    }
    return rc;
}
