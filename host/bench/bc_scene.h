/* bc_scene: the proximity readings a scenario's obstacles give the 32 cuff modules, computed
 * analytically from the module poses (no MuJoCo model, no plant): the input half of the
 * control-cycle benchmark's kinematic replay.
 *
 * ToF: a ray from each module along its viewing direction against every obstacle primitive
 * (MuJoCo's mju_rayGeom: the same ray-primitive intersection the plant's mj_ray uses), nearest
 * hit; noise as the plant's sensor model (sim/sensors/sens.h: constant + proportional Gaussian,
 * seeded dropouts), quantised to the bus's 1 mm, beyond tof_max "no target". The floor is not
 * seen (the plant's default, tof_see_floor off). Sampled every tof_period_us and held between
 * samples, as the host holds the newest frame per module.
 * Capacitive: on when the plant's electrode model (base + gain * material * (d0 / (d + d0))^2,
 * d the analytic distance to the nearest obstacle surface) exceeds the firmware's default
 * on-threshold (firmware/node/fw_cfg.c); drift, noise and debounce are left out. Sampled every
 * cap_period_us.
 *
 * Obstacles move along their scenario paths (piecewise linear, as the plant moves them).
 */
#ifndef HOST_BENCH_BC_SCENE_H
#define HOST_BENCH_BC_SCENE_H
#include <stddef.h>
#include <stdint.h>

#include "common/xrng.h"
#include "host/perception/perc.h"
#include "sim/scenario/scen.h"

typedef struct {
    const scen_scenario *sc;      /* world, sensor settings, obstacle paths (not owned) */
    double mat[SCEN_OBST_MAX][9]; /* obstacle orientation, row-major (MuJoCo geom_xmat) */
    double cap_on_counts;         /* firmware's capacitive on-threshold above baseline */
} bc_scene;

typedef struct {
    xrng rng_tof;
    uint64_t next_tof_us, next_cap_us;
    perc_reading rd[PERC_NMOD];     /* held readings */
    double true_range_m[PERC_NMOD]; /* noise-free ToF range of the last sample (-1: no hit) */
    uint64_t n_tof_hits;            /* module samples with a target in range */
    uint64_t n_cap_on;              /* module samples with the electrode on */
    uint64_t n_ray_checked;         /* ToF hits checked against the surface distance */
    uint64_t n_ray_off_surface;     /* hits not on an obstacle surface: the two analytic models
                                       (ray cast, surface distance) disagree, a broken invariant */
} bc_sensors;

/* 0, or -1 with the reason in err (an obstacle shape the ray caster does not know). */
int bc_scene_init(bc_scene *s, const scen_scenario *sc, char *err, size_t err_len);
void bc_sensors_init(bc_sensors *ss, const bc_scene *s);
/* Obstacle k's position at plant time t_s. */
void bc_obstacle_pos(const scen_obstacle *o, double t_s, double pos_m[3]);
/* Nearest ToF hit of the ray p + r dir (dir unit) among the obstacles at t_s; -1 if none. */
double bc_ray(const bc_scene *s, double t_s, const double p_m[3], const double dir[3]);
/* Distance from p to the nearest obstacle surface at t_s (INFINITY: no obstacle); its material
 * factor in *material. */
double bc_surface_dist(const bc_scene *s, double t_s, const double p_m[3], double *material);
/* Advance the sensors to plant time t_us for module poses pc (perc_cloud_begin at the measured
 * configuration): samples whatever is due, leaves ss->rd holding the newest readings. */
void bc_sensors_update(bc_sensors *ss, const bc_scene *s, const perc_cloud *pc, uint64_t t_us);

#endif
