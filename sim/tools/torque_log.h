/* torque_log: what a robot-host run commanded and measured, read back from its LCM log, so
 * that a tool can drive the plant alone along the very motion robot-host's plant ran.
 *
 * The scenario's name from the first CUFF_RUN message; from each CUFF_ROBOT_STATE message
 * (one per control cycle, in log order): tau_cmd_nm, the command of that cycle (before the
 * plant clips it, as plant_apply_torque wants it), and q_rad, the state the cycle measured.
 * The plant is deterministic, so applying cycle k's command for step k after a reset to the
 * same scenario gives cycle k + 1's state to the bit; a replay that does not is not of this
 * scenario as it stands (another file, other world settings). */
#ifndef SIM_TOOLS_TORQUE_LOG_H
#define SIM_TOOLS_TORQUE_LOG_H

#include <stddef.h>
#include <stdint.h>

#include "sim/plant/plant.h"

#define TORQUE_LOG_MAX 200000u /* cycles: 200 s of plant time */

typedef struct {
    char scenario[64]; /* run_t.scenario of the first CUFF_RUN ("" none) */
    uint32_t n;        /* cycles read */
    double tau_nm[TORQUE_LOG_MAX][PLANT_NJ];
    double q_rad[TORQUE_LOG_MAX][PLANT_NJ];
} torque_log;

/* Read path's CUFF_ROBOT_STATE messages. 0, or -1 with the reason in err (no such log, a
 * message that does not decode, cycles not one per control period from 0, more than
 * TORQUE_LOG_MAX, none at all). */
int torque_log_read(const char *path, torque_log *tl, char *err, size_t err_len);

#endif
