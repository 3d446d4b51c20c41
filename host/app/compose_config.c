#include "host/app/compose_config.h"

#include <stdio.h>
#include <string.h>

#include "body_regions.h"

int app_config_load(app_config *cfg, const char *path, const char *const *sets, uint32_t n_sets,
                    char *err, size_t err_len)
{
    memset(cfg, 0, sizeof *cfg);
    if (scen_file_load(&cfg->sf, path, sets, n_sets, err, err_len) != 0) return -1;
    char why[320];
    if (host_config_ctrl_settings(&cfg->sf.ctrl, &cfg->ctrl, why, sizeof why) != 0) {
        snprintf(err, err_len, "%s: %s", path, why);
        return -1;
    }
    return 0;
}

void app_config_plan(const app_config *cfg, const kin_model *km, traj_plan *plan)
{
    host_config_plan(&cfg->sf.ctrl, km, cfg->sf.world.q0_rad, plan);
}

void app_config_json(const app_config *cfg, char *buf, size_t len)
{
    const scen_scenario *sc = &cfg->sf.world;
    const ctrl_settings *cs = &cfg->ctrl;
    snprintf(
        buf, len,
        "{\"scenario_file\":\"%s\",\"name\":\"%s\",\"duration_s\":%g,\"seed\":%llu,"
        "\"impedance_mode\":\"%s\",\"impedance_stability\":\"%s\",\"impedance_schedule\":\"%s\","
        "\"collision_avoidance\":%s,\"qp_max_iter\":%d,\"safecfg\":%s,"
        "\"safecfg_objective\":\"%s\",\"safecfg_gain\":%g,\"safecfg_mass_gain\":%g,"
        "\"k_high_nm_rad\":%g,\"k_low_nm_rad\":%g,\"d_far_m\":%g,\"d_near_m\":%g,"
        "\"k_rise_nm_rad_s\":%g,\"k_fall_nm_rad_s\":%g,\"zeta\":%g,\"tank_max_j\":%g,"
        "\"tank_floor_j\":%g,\"pfl\":%s,\"pfl_margin\":%g,\"pfl_distance_m\":%g,"
        "\"controller_body_region\":\"%s\",\"payload_mass_kg\":%g,\"sensor_faults\":[",
        cfg->sf.path, sc->name, sc->duration_s, (unsigned long long)sc->seed,
        imp_mode_name(cs->imp.mode), imp_stability_name(cs->imp.stability),
        imp_schedule_name(cs->imp.schedule), cs->rx.collision_avoidance ? "true" : "false",
        (int)cs->rx.qp.max_iter, cs->sc.enabled ? "true" : "false",
        sc_objective_name(cs->sc.objective), cs->sc.w2_gain, cs->sc.mu_gain,
        cs->imp.kmap.k_high_nm_rad, cs->imp.kmap.k_low_nm_rad, cs->imp.kmap.d_far_m,
        cs->imp.kmap.d_near_m, cs->imp.k_rise_nm_rad_s, cs->imp.k_fall_nm_rad_s, cs->imp.zeta,
        cs->imp.tank.t_max_j, cs->imp.tank.t_min_j, cs->pfl.enabled ? "true" : "false",
        cs->pfl.margin, cs->pfl.d_m, BODY_REGION_NAMES[cfg->sf.ctrl.body_region],
        sc->payload_mass_kg);
    /* [sensor_faultN] in use: plant-side sensor faults of this run */
    static const char *const KIND[] = {"none", "stuck_tof", "stuck_cap"};
    const char *sep = "";
    for (uint32_t i = 0; i < sc->sens.n_faults && i < SENS_FAULTS_MAX; i++) {
        const sens_fault *f = &sc->sens.fault[i];
        const size_t used = strlen(buf);
        if (f->kind == SENS_FAULT_NONE || f->kind > SENS_FAULT_STUCK_CAP || used >= len) continue;
        snprintf(buf + used, len - used,
                 "%s{\"section\":\"sensor_fault%u\",\"kind\":\"%s\",\"cuff\":%u,\"module\":%d,"
                 "\"start_s\":%g,"
                 "\"end_s\":%g,\"tof_mm\":%u,\"cap_counts\":%lu}",
                 sep, (unsigned)i, KIND[f->kind], (unsigned)f->cuff, (int)f->module,
                 (double)f->start_us * 1e-6, (double)f->end_us * 1e-6, (unsigned)f->tof_mm,
                 (unsigned long)f->cap_counts);
        sep = ",";
    }
    /* [obstacleN] in use, with the ISO/TS 15066 body region each one is ("none": an object,
     * not a person), which tools/report judges the contact against */
    size_t used = strlen(buf);
    if (used < len) snprintf(buf + used, len - used, "],\"obstacles\":[");
    sep = "";
    for (uint32_t k = 0; k < sc->n_obst && k < SCEN_OBST_MAX; k++) {
        const scen_obstacle *o = &sc->obst[k];
        used = strlen(buf);
        if (o->shape == SCEN_SHAPE_NONE || used >= len) continue;
        const int32_t r = o->body_region >= 0 && o->body_region <= (int32_t)BODY_REGION_COUNT
                              ? o->body_region
                              : 0;
        snprintf(buf + used, len - used,
                 "%s{\"section\":\"obstacle%u\",\"body_region\":\"%s\",\"contact\":\"%s\"}", sep,
                 (unsigned)k, BODY_REGION_NAMES[r],
                 o->contact == SCEN_CONTACT_CLAMPED ? "clamped" : "transient");
        sep = ",";
    }
    used = strlen(buf);
    if (used < len) snprintf(buf + used, len - used, "]}");
}
