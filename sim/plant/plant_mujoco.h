/* Simulation-only access to the MuJoCo plant: its model and data (for the sensor physics, the
 * plant-run check tool, tests and the benchmark). The host must not include this: it talks to
 * the world through sim/plant/plant.h only. */
#ifndef SIM_PLANT_PLANT_MUJOCO_H
#define SIM_PLANT_PLANT_MUJOCO_H

#include <mujoco/mujoco.h>

#include "sim/plant/plant.h"
#include "sim/sensors/sens.h"
#include "sim/sensors/stim_enc.h"

#define PLANT_SUBSTEPS 1u /* 1 ms physics steps, one per control step (docs/plant.md) */

const mjModel *plant_mj_model(const plant *p);
/* The data of the model in use: NULL until the first plant_reset. */
const mjData *plant_mj_data(const plant *p);
/* Sensor physics of the last step (sampled at the sensors' own rates inside plant_step). */
const sens_data *plant_sensors(const plant *p);
/* Whether the next plant_step takes a sensor sample (sens_will_sample of its sensor models). */
bool plant_next_step_samples(const plant *p);
const sens_model *plant_sensor_model(const plant *p);
/* Stimulus-bus frames (proto/stimulus.dbc) of what the sensors sampled in the last step, for
 * the cuff nodes; 0 when nothing was due. The HIL host sends them on the stimulus bus. */
uint32_t plant_stimulus(plant *p, stim_frame out[STIM_FRAMES_MAX]);
/* MuJoCo ids: body of link 0..7 (8 = payload), the flange site, obstacle slot k's geom. */
int plant_mj_link_body(const plant *p, uint32_t link);
int plant_mj_flange_site(const plant *p);
int plant_mj_obstacle_geom(const plant *p, uint32_t slot);

#endif
