/* Sensor physics: analytic distances, rays at known ranges, blind zone and range limit,
 * seeded dropouts, capacitive counts monotone in distance and scaled by material, rates;
 * sensor faults (stuck ToF / capacitive) exactly inside their plant-time window, and the same
 * run to the bit outside it. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "tests/unit/sim/plant_fixture.h"
#include "tests/unit/sim/sim_assert.h"

#include "cuff_geom.h"
#include "sim/plant/plant_mujoco.h"
#include "sim/sensors/sens_dist.h"

static sens_data sd;

/* Arm straight up (q = 0), noise, drift and dropouts off, one obstacle. */
static void world(int32_t shape, const double size[3], const double pos[3], double material)
{
    scen_defaults(&sf.world);
    host_config_defaults(&sf.ctrl);
    sf.ctrl.n_wp = 1;
    sf.ctrl.wp[0].nv = 7;
    sf.ctrl.wp[0].t_s = 1.0;
    sf.world.sens.tof_sigma_m = 0.0;
    sf.world.sens.tof_sigma_rel = 0.0;
    sf.world.sens.tof_dropout_p = 0.0;
    sf.world.sens.cap_sigma_counts = 0.0;
    sf.world.sens.cap_drift_sigma = 0.0;
    if (shape != SCEN_SHAPE_NONE) {
        sf.world.n_obst = 1;
        sf.world.obst[0].shape = shape;
        sf.world.obst[0].n_size = 3;
        memcpy(sf.world.obst[0].size_m, size, sizeof sf.world.obst[0].size_m);
        memcpy(sf.world.obst[0].pos_m, pos, sizeof sf.world.obst[0].pos_m);
        sf.world.obst[0].material = material;
    }
    if (plant_reset(p, &sf.world, err, sizeof err)) fail_msg("%s", err);
    sens_reset(&sd, sf.world.seed);
}

static void sample(void)
{
    sens_sample_all(&sd, plant_sensor_model(p), &sf.world.sens, plant_mj_model(p),
                    plant_mj_data(p));
}

/* World position of module k of cuff 1 (link 3) at q = 0: link frames have base orientation. */
static void module_world_pos(uint32_t k, double out[3])
{
    const mjData *d = plant_mj_data(p);
    const int b = plant_mj_link_body(p, CUFF_DESC[0].link);
    for (int i = 0; i < 3; i++) out[i] = d->xpos[3 * b + i] + CUFF_GEOM[0].modules[k].pos_m[i];
}

static void test_distance_functions(void **state)
{
    (void)state;
    const mjtNum I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, o[3] = {0, 0, 0};
    const mjtNum s_sph[3] = {0.1, 0, 0}, s_cap[3] = {0.1, 0.2, 0}, s_box[3] = {0.1, 0.2, 0.3};
    const mjtNum p1[3] = {0.5, 0, 0}, p2[3] = {0, 0, 0.5}, p3[3] = {0.3, 0, 0.5},
                 pin[3] = {0.05, 0, 0};
    assert_near(sens_dist_geom(p1, o, I, s_sph, mjGEOM_SPHERE), 0.4, 1e-12);
    assert_near(sens_dist_geom(p2, o, I, s_cap, mjGEOM_CAPSULE), 0.2, 1e-12);
    assert_near(sens_dist_geom(p1, o, I, s_cap, mjGEOM_CAPSULE), 0.4, 1e-12);
    assert_near(sens_dist_geom(p2, o, I, s_cap, mjGEOM_CYLINDER), 0.3, 1e-12);
    assert_near(sens_dist_geom(p3, o, I, s_cap, mjGEOM_CYLINDER), hypot(0.2, 0.3), 1e-12);
    assert_near(sens_dist_geom(p1, o, I, s_box, mjGEOM_BOX), 0.4, 1e-12);
    assert_near(sens_dist_geom(p3, o, I, s_box, mjGEOM_BOX), hypot(0.2, 0.2), 1e-12);
    assert_near(sens_dist_geom(pin, o, I, s_box, mjGEOM_BOX), -0.05, 1e-12);
    assert_near(sens_dist_geom(pin, o, I, s_sph, mjGEOM_SPHERE), -0.05, 1e-12);
    /* rotated box: 90 deg about z swaps its x and y half-extents */
    const mjtNum Rz[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
    assert_near(sens_dist_geom(p1, o, Rz, s_box, mjGEOM_BOX), 0.3, 1e-12);
}

static void test_rays_hit_known_obstacle_at_known_range(void **state)
{
    (void)state;
    /* module 0 of cuff 1 looks along +x; a wall whose near face is at x = 0.5 m */
    double pm[3];
    world(SCEN_SHAPE_NONE, NULL, NULL, 1.0);
    module_world_pos(0, pm);
    const double size[3] = {0.05, 2.0, 0.5}, pos[3] = {0.55, pm[1], pm[2]};
    world(SCEN_SHAPE_BOX, size, pos, 1.0);
    sample();
    const double expect = 0.5 - pm[0];
    assert_near(sd.out[0].truth_range_m, expect, 1e-9);
    assert_int_equal(sd.out[0].tof_status, SENS_TOF_OK);
    assert_int_equal(sd.out[0].tof_mm, (uint16_t)lround(expect * 1000.0));
    /* the module looking the other way (-x, module 3) sees nothing */
    assert_int_equal(sd.out[3].tof_status, SENS_TOF_NO_TARGET);
    assert_near(sd.out[3].truth_range_m, -1.0, 0.0);
    /* module 1 looks at 60 deg: its ray meets the face at range (0.5 - x) / cos 60 */
    double pm1[3];
    module_world_pos(1, pm1);
    assert_near(sd.out[1].truth_range_m, (0.5 - pm1[0]) / 0.5, 1e-9);
    /* capacitive truth distance: to the face, perpendicular */
    assert_near(sd.out[0].truth_dist_m, expect, 1e-9);
}

static void test_blind_zone_and_range_limit(void **state)
{
    (void)state;
    double pm[3];
    world(SCEN_SHAPE_NONE, NULL, NULL, 1.0);
    module_world_pos(0, pm);
    const double size[3] = {0.05, 0.5, 0.5};
    const double near[3] = {pm[0] + 0.02 + 0.05, pm[1], pm[2]}; /* face 20 mm away */
    world(SCEN_SHAPE_BOX, size, near, 1.0);
    sample();
    assert_near(sd.out[0].truth_range_m, 0.02, 1e-9);
    assert_int_equal(sd.out[0].tof_status, SENS_TOF_BLIND);
    assert_int_equal(sd.out[0].tof_mm, 10); /* wrong (half the truth), inside the blind zone */

    const double far[3] = {pm[0] + 1.2 + 0.05, pm[1], pm[2]};
    world(SCEN_SHAPE_BOX, size, far, 1.0);
    sample();
    assert_near(sd.out[0].truth_range_m, 1.2, 1e-9);
    assert_int_equal(sd.out[0].tof_status, SENS_TOF_NO_TARGET);
    assert_int_equal(sd.out[0].tof_mm, 0);
}

static void test_dropouts_seeded(void **state)
{
    (void)state;
    double pm[3];
    world(SCEN_SHAPE_NONE, NULL, NULL, 1.0);
    module_world_pos(0, pm);
    const double size[3] = {0.05, 0.5, 0.5}, pos[3] = {pm[0] + 0.3 + 0.05, pm[1], pm[2]};
    world(SCEN_SHAPE_BOX, size, pos, 1.0);
    sf.world.sens.tof_dropout_p = 0.2;
    uint8_t first[200];
    for (int run = 0; run < 2; run++) {
        sens_reset(&sd, 99);
        for (int n = 0; n < 200; n++) {
            sample();
            if (run == 0)
                first[n] = sd.out[0].tof_status;
            else
                assert_int_equal(sd.out[0].tof_status, first[n]);
        }
    }
    /* 32 modules x 200 samples at p = 0.2: 1280 expected, 5 sigma is about +-160 */
    assert_true(sd.n_dropouts > 1120 && sd.n_dropouts < 1440);
    sens_reset(&sd, 100);
    int differ = 0;
    for (int n = 0; n < 200; n++) {
        sample();
        differ += sd.out[0].tof_status != first[n];
    }
    assert_true(differ > 0);
}

static void test_capacitive_monotone_and_material(void **state)
{
    (void)state;
    double pm[3];
    world(SCEN_SHAPE_NONE, NULL, NULL, 1.0);
    module_world_pos(0, pm);
    sample();
    const uint32_t base = sd.out[0].cap_counts;
    assert_int_equal(base, (uint32_t)lround(sf.world.sens.cap_base_counts));
    uint32_t prev = UINT32_MAX;
    const double r = 0.03;
    for (int k = 0; k <= 40; k++) {
        const double gap = 0.0025 * k * k / 4.0 + 0.001; /* 1 mm .. 1 m */
        const double size[3] = {r, 0, 0}, pos[3] = {pm[0] + gap + r, pm[1], pm[2]};
        world(SCEN_SHAPE_SPHERE, size, pos, 1.0);
        sample();
        assert_near(sd.out[0].truth_dist_m, gap, 1e-9);
        assert_true(sd.out[0].cap_counts < prev); /* strictly falling with distance */
        assert_true(sd.out[0].cap_counts > base);
        prev = sd.out[0].cap_counts;
        if (k == 8) {
            const uint32_t skin = sd.out[0].cap_counts;
            world(SCEN_SHAPE_SPHERE, size, pos, 0.5);
            sample();
            /* half the material factor: half the signal above the base */
            assert_true(labs((long)(sd.out[0].cap_counts - base) * 2 - (long)(skin - base)) <= 2);
            world(SCEN_SHAPE_SPHERE, size, pos, 1.0);
        }
    }
}

static void test_floor_seen_only_when_asked(void **state)
{
    (void)state;
    world(SCEN_SHAPE_NONE, NULL, NULL, 1.0);
    static const double q_down_deg[7] = {0, 30, 0, -90, 0, 60, 0}; /* links 3, 5 lean over */
    for (int run = 0; run < 2; run++) {
        for (uint32_t j = 0; j < PLANT_NJ; j++)
            sf.world.q0_rad[j] = q_down_deg[j] * 0.017453292519943295;
        sf.world.sens.tof_see_floor = run == 1;
        assert_int_equal(plant_reset(p, &sf.world, err, sizeof err), 0);
        sample();
        const mjData *d = plant_mj_data(p);
        const sens_model *sm = plant_sensor_model(p);
        int hits = 0;
        for (uint32_t i = 0; i < sm->n_modules; i++) {
            const int s = sm->site[i];
            const double dz = d->site_xmat[9 * s + 8], z = d->site_xpos[3 * s + 2];
            if (sd.out[i].truth_range_m < 0.0) continue;
            hits++;
            assert_near(sd.out[i].truth_range_m, z / -dz, 1e-9); /* the plane z = 0 */
        }
        if (run == 0)
            assert_int_equal(hits, 0);
        else
            assert_true(hits >= 4);
    }
}

static void test_sample_rates(void **state)
{
    (void)state;
    world(SCEN_SHAPE_NONE, NULL, NULL, 1.0);
    /* hold still under gravity compensation for 1 s of 1 kHz steps */
    for (int k = 0; k < 1000; k++) {
        const mjData *d = plant_mj_data(p);
        double tau[PLANT_NJ];
        for (uint32_t j = 0; j < PLANT_NJ; j++) tau[j] = d->qfrc_bias[j];
        plant_apply_torque(p, tau);
        plant_step(p);
    }
    const sens_data *s = plant_sensors(p);
    assert_int_equal(s->n_tof_samples, 1000000 / sf.world.sens.tof_period_us); /* 50 Hz */
    assert_int_equal(sf.world.sens.tof_period_us, 20000);
    assert_int_equal(s->n_cap_samples, 1000000 / sf.world.sens.cap_period_us); /* 200 S/s */
}

/* ---- sensor faults ---------------------------------------------------------------------- */

#define FS_DT_US 5000u /* one cap sample per call, a ToF sample every 4th */
#define FS_STEPS 100u  /* 0.5 s */
#define FS_SEED  7u
static sens_module_out base_out[FS_STEPS][SENS_MODULES], fault_out[FS_STEPS][SENS_MODULES];

static uint64_t step_t_us(uint32_t k)
{
    return (uint64_t)(k + 1u) * FS_DT_US;
}

/* A wall 0.4-0.5 m in front of the modules that look along +x, with the default noise, drift
 * and a high dropout rate, so that readings vary from sample to sample and dropouts occur. */
static void fault_world(void)
{
    const double size[3] = {0.05, 2.0, 1.5}, pos[3] = {0.55, 0.0, 0.8};
    world(SCEN_SHAPE_BOX, size, pos, 1.0);
    sens_settings dflt;
    sens_default_settings(&dflt);
    sf.world.sens = dflt;
    sf.world.sens.tof_dropout_p = 0.2;
}

/* FS_STEPS control periods of the sensors alone (the plant held where it is). */
static uint64_t record(sens_module_out out[FS_STEPS][SENS_MODULES], const sens_settings *s)
{
    sens_reset(&sd, FS_SEED);
    for (uint32_t k = 0; k < FS_STEPS; k++) {
        sens_process(&sd, plant_sensor_model(p), s, plant_mj_model(p), plant_mj_data(p), FS_DT_US);
        memcpy(out[k], sd.out, sizeof sd.out);
    }
    return sd.n_fault_samples;
}

static uint32_t module_slot(uint8_t cuff, uint8_t module)
{
    const sens_model *sm = plant_sensor_model(p);
    for (uint32_t i = 0; i < sm->n_modules; i++)
        if (sm->cuff[i] == cuff && sm->module[i] == module) return i;
    fail_msg("no module %u of cuff %u", (unsigned)module, (unsigned)cuff);
    return 0;
}

static bool same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

/* Field by field (not memcmp: padding), the truth to the bit. tof / cap: compare that kind's
 * reading if one was taken in this step (between samples the output holds the last one). */
static void assert_out_equal(const sens_module_out *a, const sens_module_out *b, bool tof, bool cap,
                             uint32_t k, uint32_t i)
{
    const bool ok = a->tof_new == b->tof_new && a->cap_new == b->cap_new &&
                    (!tof || !a->tof_new ||
                     (a->tof_mm == b->tof_mm && a->tof_status == b->tof_status)) &&
                    (!cap || !a->cap_new || a->cap_counts == b->cap_counts) &&
                    same_bits(a->truth_range_m, b->truth_range_m) &&
                    same_bits(a->truth_dist_m, b->truth_dist_m);
    if (!ok)
        fail_msg("step %u (t %llu us) module slot %u: tof %u/%u st %u/%u cap %u/%u", (unsigned)k,
                 (unsigned long long)step_t_us(k), (unsigned)i, (unsigned)a->tof_mm,
                 (unsigned)b->tof_mm, (unsigned)a->tof_status, (unsigned)b->tof_status,
                 (unsigned)a->cap_counts, (unsigned)b->cap_counts);
}

static sens_fault make_fault(uint8_t kind, uint8_t cuff, int16_t module, uint64_t start_us,
                             uint64_t end_us)
{
    return (sens_fault){
        .kind = kind, .cuff = cuff, .module = module, .start_us = start_us, .end_us = end_us};
}

static bool in_window(const sens_fault *f, uint64_t t)
{
    return t >= f->start_us && t < f->end_us;
}

static void test_fault_stuck_tof_one_module_exact_window(void **state)
{
    (void)state;
    fault_world();
    assert_int_equal(record(base_out, &sf.world.sens), 0);
    /* window on ToF sample instants: the sample at start is stuck, the one at end is not */
    sens_settings s = sf.world.sens;
    s.n_faults = 1;
    s.fault[0] = make_fault(SENS_FAULT_STUCK_TOF, 2, 3, 100000u, 300000u);
    s.fault[0].tof_mm = 500;
    const uint64_t n_over = record(fault_out, &s);
    const uint32_t slot = module_slot(2, 3);
    uint32_t stuck = 0, dropouts_replaced = 0, changed = 0;
    for (uint32_t k = 0; k < FS_STEPS; k++) {
        for (uint32_t i = 0; i < SENS_MODULES; i++) {
            const sens_module_out *b = &base_out[k][i], *f = &fault_out[k][i];
            if (i == slot && f->tof_new && in_window(&s.fault[0], step_t_us(k))) {
                assert_int_equal(f->tof_mm, 500);
                assert_int_equal(f->tof_status, SENS_TOF_OK);
                assert_out_equal(f, b, false, true, k, i); /* the truth and the cap reading stay */
                stuck++;
                dropouts_replaced += b->tof_status == SENS_TOF_DROPOUT;
                changed += b->tof_mm != 500 || b->tof_status != SENS_TOF_OK;
            } else {
                assert_out_equal(f, b, true, true, k, i);
            }
        }
    }
    assert_int_equal(stuck, 10); /* 100, 120, ..., 280 ms */
    assert_int_equal(n_over, 10);
    assert_int_equal(changed, 10);
    assert_true(dropouts_replaced >= 1); /* a stuck part still answers */
}

/* The last true ToF reading (not a dropout) of module slot i before step k0. */
static const sens_module_out *last_reading_before(uint32_t k0, uint32_t i)
{
    for (uint32_t k = k0; k-- > 0;)
        if (base_out[k][i].tof_new && base_out[k][i].tof_status != SENS_TOF_DROPOUT)
            return &base_out[k][i];
    fail_msg("module slot %u: no reading before step %u", (unsigned)i, (unsigned)k0);
    return NULL;
}

static void test_fault_frozen_tof_repeats_last_reading(void **state)
{
    (void)state;
    fault_world();
    record(base_out, &sf.world.sens);
    const uint32_t slot = module_slot(1, 0); /* looks at the wall: noisy valid ranges */
    /* 150 ms: between samples; the first sample inside is at 160 ms */
    sens_settings s = sf.world.sens;
    s.n_faults = 1;
    s.fault[0] = make_fault(SENS_FAULT_STUCK_TOF, 1, 0, 150000u, 350000u);
    record(fault_out, &s);
    const sens_module_out *frozen = last_reading_before(150000u / FS_DT_US - 1u, slot);
    assert_int_equal(frozen->tof_status, SENS_TOF_OK);
    uint32_t n = 0, differs = 0;
    for (uint32_t k = 0; k < FS_STEPS; k++) {
        for (uint32_t i = 0; i < SENS_MODULES; i++) {
            const sens_module_out *b = &base_out[k][i], *f = &fault_out[k][i];
            if (i == slot && f->tof_new && in_window(&s.fault[0], step_t_us(k))) {
                assert_int_equal(f->tof_mm, frozen->tof_mm);
                assert_int_equal(f->tof_status, frozen->tof_status);
                n++;
                differs += b->tof_mm != frozen->tof_mm;
            } else {
                assert_out_equal(f, b, true, true, k, i);
            }
        }
    }
    assert_int_equal(n, 10);   /* 160 .. 340 ms */
    assert_true(differs >= 5); /* the true readings moved on (noise, dropouts) */

    /* a window that starts right after a dropout: a dropout is no reading, the one before it
     * is frozen */
    uint32_t kd = 0;
    for (uint32_t k = 8; k < FS_STEPS - 24u && !kd; k++)
        if (base_out[k][slot].tof_new && base_out[k][slot].tof_status == SENS_TOF_DROPOUT) kd = k;
    assert_true(kd > 0);
    s.fault[0] = make_fault(SENS_FAULT_STUCK_TOF, 1, 0, step_t_us(kd) + 1u,
                            step_t_us(FS_STEPS - 1u));
    record(fault_out, &s);
    const sens_module_out *before = last_reading_before(kd, slot);
    n = 0;
    for (uint32_t k = kd + 1u; k < FS_STEPS; k++) {
        const sens_module_out *f = &fault_out[k][slot];
        if (!f->tof_new || !in_window(&s.fault[0], step_t_us(k))) continue;
        assert_int_equal(f->tof_mm, before->tof_mm);
        assert_int_equal(f->tof_status, before->tof_status);
        n++;
    }
    assert_true(n >= 5);

    /* from t = 0: nothing was read before, so the first reading inside is kept */
    s.fault[0] = make_fault(SENS_FAULT_STUCK_TOF, 1, 0, 0u, 200000u);
    record(fault_out, &s);
    const sens_module_out *first = NULL;
    for (uint32_t k = 0; k < FS_STEPS && step_t_us(k) < 200000u; k++) {
        const sens_module_out *f = &fault_out[k][slot];
        if (!f->tof_new) continue;
        if (!first) {
            assert_out_equal(f, &base_out[k][slot], true, true, k, slot);
            if (f->tof_status != SENS_TOF_DROPOUT) first = f;
        } else {
            assert_int_equal(f->tof_mm, first->tof_mm);
            assert_int_equal(f->tof_status, first->tof_status);
        }
    }
    assert_non_null(first);
}

static void test_fault_stuck_cap_set_and_frozen(void **state)
{
    (void)state;
    fault_world();
    record(base_out, &sf.world.sens);
    const uint32_t slot = module_slot(3, 2);
    for (int frozen = 0; frozen < 2; frozen++) {
        sens_settings s = sf.world.sens;
        s.n_faults = 1;
        s.fault[0] = make_fault(SENS_FAULT_STUCK_CAP, 3, 2, 100000u, 200000u);
        s.fault[0].cap_counts = frozen ? 0u : 5000000u;
        const uint64_t n_over = record(fault_out, &s);
        /* cap samples every step: the last one before the window is step 18 (95 ms) */
        const uint32_t expect = frozen ? base_out[18][slot].cap_counts : 5000000u;
        uint32_t n = 0, differs = 0;
        for (uint32_t k = 0; k < FS_STEPS; k++) {
            for (uint32_t i = 0; i < SENS_MODULES; i++) {
                const sens_module_out *b = &base_out[k][i], *f = &fault_out[k][i];
                if (i == slot && in_window(&s.fault[0], step_t_us(k))) {
                    assert_int_equal(f->cap_counts, expect);
                    assert_out_equal(f, b, true, false, k, i);
                    n++;
                    differs += b->cap_counts != expect;
                } else {
                    assert_out_equal(f, b, true, true, k, i);
                }
            }
        }
        assert_int_equal(n, 20); /* 100, 105, ..., 195 ms */
        assert_int_equal(n_over, 20);
        assert_true(differs >= 15); /* noise and drift move the true counts */
    }
}

static void test_fault_module_all_covers_the_cuff_only(void **state)
{
    (void)state;
    fault_world();
    record(base_out, &sf.world.sens);
    sens_settings s = sf.world.sens;
    s.n_faults = 3;
    s.fault[0] = make_fault(SENS_FAULT_STUCK_TOF, 2, -1, 200000u, 400000u);
    s.fault[0].tof_mm = 700;
    s.fault[1] = make_fault(SENS_FAULT_NONE, 3, -1, 0u, 500000u); /* unused slot: no effect */
    s.fault[2] = make_fault(SENS_FAULT_STUCK_CAP, 2, -1, 200000u, 400000u);
    s.fault[2].cap_counts = 123456u;
    const uint64_t n_over = record(fault_out, &s);
    const sens_model *sm = plant_sensor_model(p);
    uint32_t n_tof = 0, n_cap = 0;
    for (uint32_t k = 0; k < FS_STEPS; k++) {
        const bool in = in_window(&s.fault[0], step_t_us(k));
        for (uint32_t i = 0; i < sm->n_modules; i++) {
            const sens_module_out *b = &base_out[k][i], *f = &fault_out[k][i];
            if (sm->cuff[i] == 2 && in) {
                assert_int_equal(f->cap_counts, 123456u);
                n_cap++;
                if (f->tof_new) {
                    assert_int_equal(f->tof_mm, 700);
                    assert_int_equal(f->tof_status, SENS_TOF_OK);
                    n_tof++;
                } else {
                    assert_out_equal(f, b, true, false, k, i);
                }
            } else {
                assert_out_equal(f, b, true, true, k, i);
            }
        }
    }
    assert_int_equal(CUFF_DESC[1].module_count, 12);
    assert_int_equal(n_tof, 12u * 10u); /* 200 .. 380 ms */
    assert_int_equal(n_cap, 12u * 40u); /* 200 .. 395 ms */
    assert_int_equal(n_over, n_tof + n_cap);

    /* sens_sample_all applies them too, at sd.t_us */
    sens_reset(&sd, FS_SEED);
    sd.t_us = 250000u;
    sens_sample_all(&sd, sm, &s, plant_mj_model(p), plant_mj_data(p));
    for (uint32_t i = 0; i < sm->n_modules; i++) {
        assert_int_equal(sd.out[i].tof_mm == 700 && sd.out[i].cap_counts == 123456u,
                         sm->cuff[i] == 2);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_distance_functions),
        cmocka_unit_test(test_rays_hit_known_obstacle_at_known_range),
        cmocka_unit_test(test_blind_zone_and_range_limit),
        cmocka_unit_test(test_dropouts_seeded),
        cmocka_unit_test(test_capacitive_monotone_and_material),
        cmocka_unit_test(test_floor_seen_only_when_asked),
        cmocka_unit_test(test_sample_rates),
        cmocka_unit_test(test_fault_stuck_tof_one_module_exact_window),
        cmocka_unit_test(test_fault_frozen_tof_repeats_last_reading),
        cmocka_unit_test(test_fault_stuck_cap_set_and_frozen),
        cmocka_unit_test(test_fault_module_all_covers_the_cuff_only),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
