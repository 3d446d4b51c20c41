/* plant-run: load a scenario, step the plant with a PD + gravity stand-in controller, print a
 * summary. Exercises every scenario before the host exists.
 *
 * usage: plant-run --scenario FILE [--set section.key=value]... [--duration S] [--model XML]
 *                  [--stim-log FILE]
 * --stim-log writes the stimulus frames in candump's log format ("(t) vcan1 ID#DATA"), which
 * python-can's CanutilsLogReader and can-utils' canplayer read. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sim/tools/pd_hold.h"

#define DEFAULT_MODEL "build/gen/sim/iiwa7_cuffs.xml"
#define SETS_MAX      64

static int usage(const char *why)
{
    fprintf(stderr,
            "plant-run: %s\nusage: plant-run --scenario FILE [--set section.key=value]... "
            "[--duration S] [--model XML] [--stim-log FILE]\n",
            why);
    return 2;
}

int main(int argc, char **argv)
{
    const char *scen_path = NULL, *model = DEFAULT_MODEL, *stim_path = NULL, *sets[SETS_MAX];
    int n_sets = 0;
    double duration = -1.0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (i + 1 >= argc) return usage("every option takes a value");
        if (!strcmp(a, "--scenario"))
            scen_path = argv[++i];
        else if (!strcmp(a, "--model"))
            model = argv[++i];
        else if (!strcmp(a, "--stim-log"))
            stim_path = argv[++i];
        else if (!strcmp(a, "--set")) {
            if (n_sets == SETS_MAX) return usage("too many --set");
            sets[n_sets++] = argv[++i];
        } else if (!strcmp(a, "--duration")) {
            char *end;
            duration = strtod(argv[++i], &end);
            if (*end != '\0' || !(duration > 0.0) || duration > 3600.0)
                return usage("--duration wants seconds in (0, 3600]");
        } else
            return usage("unknown option");
    }
    if (!scen_path) return usage("--scenario is required");

    static scen_file sf;
    char err[512];
    if (scen_file_load(&sf, scen_path, sets, (uint32_t)n_sets, err, sizeof err)) {
        fprintf(stderr, "plant-run: %s\n", err);
        return 1;
    }
    scen_scenario *sc = &sf.world;
    const host_config *hc = &sf.ctrl;
    if (duration > 0.0) sc->duration_s = duration;

    plant *p = plant_open(model, err, sizeof err);
    if (!p) {
        fprintf(stderr, "plant-run: %s\n", err);
        return 1;
    }
    if (plant_reset(p, sc, err, sizeof err)) {
        fprintf(stderr, "plant-run: %s: %s\n", scen_path, err);
        plant_close(p);
        return 1;
    }
    FILE *stim_log = NULL;
    if (stim_path && !(stim_log = fopen(stim_path, "w"))) {
        fprintf(stderr, "plant-run: %s: cannot write: %s\n", stim_path, strerror(errno));
        plant_close(p);
        return 1;
    }
    pd_settings pds;
    pd_data pd;
    pd_default_settings(&pds);
    pd_reset(&pd, p, &sf);
    uint64_t stim_frames = 0;

    const uint64_t steps = (uint64_t)llround(sc->duration_s * 1e6 / PLANT_DT_US);
    double t_first_contact = -1.0, tof_min_m = INFINITY, dist_min_m = INFINITY;
    uint64_t tof_valid = 0, tof_blind = 0;
    uint32_t cap_max = 0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (uint64_t k = 0; k < steps; k++) {
        double tau[PLANT_NJ];
        pd_torque(&pd, &pds, p, &sf, tau);
        plant_apply_torque(p, tau);
        plant_step(p);
        if (stim_log) {
            static stim_frame fr[STIM_FRAMES_MAX];
            const uint32_t n = plant_stimulus(p, fr);
            for (uint32_t f = 0; f < n; f++) {
                const uint64_t t_us = (k + 1u) * PLANT_DT_US;
                fprintf(stim_log, "(%llu.%06llu) vcan1 %03X#",
                        (unsigned long long)(t_us / 1000000u),
                        (unsigned long long)(t_us % 1000000u), (unsigned)fr[f].id);
                for (uint8_t b = 0; b < fr[f].len; b++) fprintf(stim_log, "%02X", fr[f].data[b]);
                fputc('\n', stim_log);
            }
            stim_frames += n;
        }
        plant_contact c;
        plant_get_contact(p, &c);
        if (c.n_points && t_first_contact < 0.0) {
            plant_state st;
            plant_get_state(p, &st);
            t_first_contact = st.t_s;
        }
        const sens_data *sd = plant_sensors(p);
        const sens_model *sm = plant_sensor_model(p);
        for (uint32_t i = 0; i < sm->n_modules; i++) {
            const sens_module_out *o = &sd->out[i];
            if (o->tof_new && o->tof_status == SENS_TOF_OK) {
                tof_valid++;
                tof_min_m = fmin(tof_min_m, o->tof_mm * 1e-3);
            }
            if (o->tof_new && o->tof_status == SENS_TOF_BLIND) tof_blind++;
            if (o->cap_new && o->cap_counts > cap_max) cap_max = o->cap_counts;
            dist_min_m = fmin(dist_min_m, o->truth_dist_m);
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    const double wall = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);

    plant_state st;
    plant_contact c;
    plant_stats s;
    plant_get_state(p, &st);
    plant_get_contact(p, &c);
    plant_get_stats(p, &s);
    const sens_data *sd = plant_sensors(p);
    printf("scenario        %s (%s), seed %llu\n", sc->name, scen_path,
           (unsigned long long)sc->seed);
    printf("controller      impedance %s, collision_avoidance %s, safecfg %s\n",
           hc->impedance_mode == HOST_CONFIG_IMP_VARIABLE        ? "variable"
           : hc->impedance_mode == HOST_CONFIG_IMP_CONSTANT_HIGH ? "constant_high"
                                                                 : "constant_low",
           hc->collision_avoidance ? "on" : "off", hc->safecfg ? "on" : "off");
    printf("simulated       %.3f s in %llu steps, wall %.3f s, real-time factor %.1f\n", st.t_s,
           (unsigned long long)s.steps, wall, wall > 0.0 ? st.t_s / wall : 0.0);
    printf("q_end_deg      ");
    for (uint32_t j = 0; j < PLANT_NJ; j++) printf(" %8.3f", st.q_rad[j] * 57.29577951308232);
    printf("\ntau_msr_end_nm ");
    for (uint32_t j = 0; j < PLANT_NJ; j++) printf(" %8.3f", st.tau_msr_nm[j]);
    printf("\ntracking        max error %.5f %s (PD stand-in)\n", pd.err_max,
           hc->space == HOST_CONFIG_SPACE_JOINT ? "rad (sum over joints)" : "m (flange)");
    printf("contact         first at %.3f s, peak %.2f N, impulse %.4f N s, points now %u\n",
           t_first_contact, c.peak_force_n, c.impulse_ns, (unsigned)c.n_points);
    printf("saturations    ");
    for (uint32_t j = 0; j < PLANT_NJ; j++) printf(" %llu", (unsigned long long)s.saturations[j]);
    printf("\nsensors         tof samples %llu (valid readings %llu, blind %llu, dropouts %llu), "
           "closest valid %.3f m; cap samples %llu, max counts %u; closest surface %.3f m\n",
           (unsigned long long)sd->n_tof_samples, (unsigned long long)tof_valid,
           (unsigned long long)tof_blind, (unsigned long long)sd->n_dropouts, tof_min_m,
           (unsigned long long)sd->n_cap_samples, (unsigned)cap_max, dist_min_m);
    if (stim_log) {
        const int bad = fclose(stim_log) != 0;
        printf("stimulus        %llu frames to %s\n", (unsigned long long)stim_frames, stim_path);
        if (bad) {
            fprintf(stderr, "plant-run: %s: write failed\n", stim_path);
            plant_close(p);
            return 1;
        }
    }
    printf("warnings        physics %llu, bad commands %llu\n",
           (unsigned long long)s.physics_warnings, (unsigned long long)s.bad_commands);
    plant_close(p);
    return 0;
}
