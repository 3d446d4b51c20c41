/* Sensor physics: analytic distances, rays at known ranges, blind zone and range limit,
 * seeded dropouts, capacitive counts monotone in distance and scaled by material, rates. */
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
    scen_defaults(&sc);
    sc.n_wp = 1;
    sc.wp[0].nv = 7;
    sc.wp[0].t_s = 1.0;
    sc.sens.tof_sigma_m = 0.0;
    sc.sens.tof_sigma_rel = 0.0;
    sc.sens.tof_dropout_p = 0.0;
    sc.sens.cap_sigma_counts = 0.0;
    sc.sens.cap_drift_sigma = 0.0;
    if (shape != SCEN_SHAPE_NONE) {
        sc.n_obst = 1;
        sc.obst[0].shape = shape;
        sc.obst[0].n_size = 3;
        memcpy(sc.obst[0].size_m, size, sizeof sc.obst[0].size_m);
        memcpy(sc.obst[0].pos_m, pos, sizeof sc.obst[0].pos_m);
        sc.obst[0].material = material;
    }
    if (plant_reset(p, &sc, err, sizeof err))
        fail_msg("%s", err);
    sens_reset(&sd, sc.seed);
}

static void sample(void)
{
    sens_sample_all(&sd, plant_sensor_model(p), &sc.sens, plant_mj_model(p), plant_mj_data(p));
}

/* World position of module k of cuff 1 (link 3) at q = 0: link frames have base orientation. */
static void module_world_pos(uint32_t k, double out[3])
{
    const mjData *d = plant_mj_data(p);
    const int b = plant_mj_link_body(p, CUFF_DESC[0].link);
    for (int i = 0; i < 3; i++)
        out[i] = d->xpos[3 * b + i] + CUFF_GEOM[0].modules[k].pos_m[i];
}

static void test_distance_functions(void **state)
{
    (void)state;
    const mjtNum I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, o[3] = {0, 0, 0};
    const mjtNum s_sph[3] = {0.1, 0, 0}, s_cap[3] = {0.1, 0.2, 0}, s_box[3] = {0.1, 0.2, 0.3};
    const mjtNum p1[3] = {0.5, 0, 0}, p2[3] = {0, 0, 0.5}, p3[3] = {0.3, 0, 0.5}, pin[3] = {0.05, 0, 0};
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
    const double near[3] = {pm[0] + 0.02 + 0.05, pm[1], pm[2]};   /* face 20 mm away */
    world(SCEN_SHAPE_BOX, size, near, 1.0);
    sample();
    assert_near(sd.out[0].truth_range_m, 0.02, 1e-9);
    assert_int_equal(sd.out[0].tof_status, SENS_TOF_BLIND);
    assert_int_equal(sd.out[0].tof_mm, 10);   /* wrong (half the truth), inside the blind zone */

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
    sc.sens.tof_dropout_p = 0.2;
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
    assert_int_equal(base, (uint32_t)lround(sc.sens.cap_base_counts));
    uint32_t prev = UINT32_MAX;
    const double r = 0.03;
    for (int k = 0; k <= 40; k++) {
        const double gap = 0.0025 * k * k / 4.0 + 0.001;   /* 1 mm .. 1 m */
        const double size[3] = {r, 0, 0}, pos[3] = {pm[0] + gap + r, pm[1], pm[2]};
        world(SCEN_SHAPE_SPHERE, size, pos, 1.0);
        sample();
        assert_near(sd.out[0].truth_dist_m, gap, 1e-9);
        assert_true(sd.out[0].cap_counts < prev);   /* strictly falling with distance */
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
    static const double q_down_deg[7] = {0, 30, 0, -90, 0, 60, 0};   /* links 3, 5 lean over */
    for (int run = 0; run < 2; run++) {
        for (uint32_t j = 0; j < PLANT_NJ; j++)
            sc.q0_rad[j] = q_down_deg[j] * 0.017453292519943295;
        sc.sens.tof_see_floor = run == 1;
        assert_int_equal(plant_reset(p, &sc, err, sizeof err), 0);
        sample();
        const mjData *d = plant_mj_data(p);
        const sens_model *sm = plant_sensor_model(p);
        int hits = 0;
        for (uint32_t i = 0; i < sm->n_modules; i++) {
            const int s = sm->site[i];
            const double dz = d->site_xmat[9 * s + 8], z = d->site_xpos[3 * s + 2];
            if (sd.out[i].truth_range_m < 0.0)
                continue;
            hits++;
            assert_near(sd.out[i].truth_range_m, z / -dz, 1e-9);   /* the plane z = 0 */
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
        for (uint32_t j = 0; j < PLANT_NJ; j++)
            tau[j] = d->qfrc_bias[j];
        plant_apply_torque(p, tau);
        plant_step(p);
    }
    const sens_data *s = plant_sensors(p);
    assert_int_equal(s->n_tof_samples, 1000000 / sc.sens.tof_period_us);   /* 50 Hz */
    assert_int_equal(sc.sens.tof_period_us, 20000);
    assert_int_equal(s->n_cap_samples, 1000000 / sc.sens.cap_period_us);   /* 200 S/s */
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
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
