/* The plant interface: torque saturation and bad commands are counted, a gravity-compensated
 * arm holds still and its torque sensors read gravity, contact is measured and the external
 * torques equal MuJoCo's contact constraint forces, runs are deterministic bit for bit, and a
 * run on the binary model `make` compiles is the run on the XML. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "tests/unit/sim/plant_fixture.h"
#include "tests/unit/sim/sim_assert.h"

#include "sim/plant/plant_mujoco.h"
#include "sim/tools/pd_hold.h"

static void test_open_errors_are_reported(void **state)
{
    (void)state;
    char e[256] = "";
    assert_null(plant_open("/nonexistent.xml", e, sizeof e));
    assert_non_null(strstr(e, "/nonexistent.xml"));
    /* the robot-only model lacks the cuff sites: refused, naming the first one */
    assert_null(plant_open("sim/models/iiwa7.xml", e, sizeof e));
    assert_non_null(strstr(e, "cuff1_m0"));
}

static void test_q0_outside_range_is_refused(void **state)
{
    (void)state;
    load(p, "sim/scenarios/free_motion.ini");
    sf.world.q0_rad[5] = 2.2; /* A6 range is +-120 deg = 2.094 rad */
    assert_int_not_equal(plant_reset(p, &sf.world, err, sizeof err), 0);
    assert_non_null(strstr(err, "A6"));
}

static void test_saturation_and_bad_commands_counted(void **state)
{
    (void)state;
    load(p, "sim/scenarios/free_motion.ini");
    double tau[PLANT_NJ] = {500, -500, 0, 0, 0, 39.9, NAN};
    plant_apply_torque(p, tau);
    plant_stats s;
    plant_get_stats(p, &s);
    assert_int_equal(s.saturations[0], 1);
    assert_int_equal(s.saturations[1], 1);
    assert_int_equal(s.saturations[5], 0);
    assert_int_equal(s.bad_commands, 1);
    const mjData *d = plant_mj_data(p);
    assert_near(d->ctrl[0], 176.0, 0.0);
    assert_near(d->ctrl[1], -176.0, 0.0);
    assert_near(d->ctrl[6], 0.0, 0.0);
    double lim[PLANT_NJ];
    plant_torque_limits(p, lim);
    assert_near(lim[6], 40.0, 0.0);
}

static void test_gravity_hold_and_torque_sensors(void **state)
{
    (void)state;
    load(p, "sim/scenarios/free_motion.ini");
    sf.world.tau_noise_nm = 0.0;
    assert_int_equal(plant_reset(p, &sf.world, err, sizeof err), 0);
    plant_state st;
    for (int k = 0; k < 500; k++) {
        const mjData *d = plant_mj_data(p);
        double tau[PLANT_NJ];
        for (uint32_t j = 0; j < PLANT_NJ; j++) tau[j] = d->qfrc_bias[j];
        plant_apply_torque(p, tau);
        plant_step(p);
    }
    plant_get_state(p, &st);
    assert_near(st.t_s, 0.5, 1e-12);
    for (uint32_t j = 0; j < PLANT_NJ; j++) {
        assert_near(st.q_rad[j], sf.world.q0_rad[j], 1e-4);
        assert_near(st.qd_rad_s[j], 0.0, 1e-3);
        /* at rest the link-side torque is what holds the arm: gravity */
        assert_near(st.tau_msr_nm[j], plant_mj_data(p)->qfrc_bias[j], 0.02);
        assert_near(st.tau_ext_nm[j], 0.0, 0.0);
    }
    /* A2 carries the arm: a large torque, so the check above is not vacuous */
    assert_true(fabs(st.tau_msr_nm[1]) > 20.0);
}

static void test_payload_from_scenario(void **state)
{
    (void)state;
    load(p, "sim/scenarios/free_motion.ini");
    sf.world.payload_mass_kg = 0.0;
    assert_int_equal(plant_reset(p, &sf.world, err, sizeof err), 0);
    const double g_bare = plant_mj_data(p)->qfrc_bias[1];
    sf.world.payload_mass_kg = 1.0;
    sf.world.payload_com_m[0] = 0.05, sf.world.payload_com_m[1] = 0.0,
    sf.world.payload_com_m[2] = 0.1;
    assert_int_equal(plant_reset(p, &sf.world, err, sizeof err), 0);
    const mjModel *m = plant_mj_model(p);
    const mjData *d = plant_mj_data(p);
    const int pb = plant_mj_link_body(p, 8);
    assert_near(m->body_mass[pb], 1.0, 0.0);
    /* A2 lifts the payload's weight at its horizontal lever: the COM's x from A2's axis */
    const double lever = d->xipos[3 * pb] - d->xanchor[3 * 1];
    assert_true(lever > 0.3);
    assert_near(fabs(d->qfrc_bias[1] - g_bare), 1.0 * 9.81 * lever, 1e-9);
    /* the COM sits where the scenario put it: flange + R_flange * com (tool pointing down) */
    const mjtNum *fl = d->site_xpos + 3 * plant_mj_flange_site(p);
    assert_near(d->xipos[3 * pb + 2], fl[2] - 0.1, 1e-9);
}

/* qfrc_constraint without the joint-friction rows: what the contacts alone push. */
static void contact_joint_force(const mjModel *m, const mjData *d, double out[PLANT_NJ])
{
    for (uint32_t j = 0; j < PLANT_NJ; j++) out[j] = d->qfrc_constraint[j];
    for (int i = 0; i < d->nefc; i++) {
        if (d->efc_type[i] == mjCNSTR_FRICTION_DOF)
            out[d->efc_id[i]] -= d->efc_force[i];
        else
            assert_true(d->efc_type[i] == mjCNSTR_CONTACT_PYRAMIDAL ||
                        d->efc_type[i] == mjCNSTR_CONTACT_ELLIPTIC ||
                        d->efc_type[i] == mjCNSTR_LIMIT_JOINT);
    }
    (void)m;
}

static void test_impact_contact_and_external_torque(void **state)
{
    (void)state;
    load(p, "sim/scenarios/impact.ini");
    pd_settings pds;
    pd_data pd;
    pd_default_settings(&pds);
    pd_reset(&pd, p, &sf);
    int touched = 0, compared = 0;
    double t_first = -1.0;
    for (int k = 0; k < 5000; k++) {
        double tau[PLANT_NJ];
        pd_torque(&pd, &pds, p, &sf, tau);
        plant_apply_torque(p, tau);
        plant_step(p);
        plant_contact c;
        plant_state st;
        plant_get_contact(p, &c);
        plant_get_state(p, &st);
        if (c.n_points == 0) {
            assert_int_equal(c.link, -1);
            continue;
        }
        if (t_first < 0.0) t_first = st.t_s;
        touched++;
        assert_int_equal(c.world, 0);            /* the block, not the floor */
        assert_true(c.link >= 7 && c.link <= 8); /* cuff 3 on link 7, or the payload */
        assert_true(c.point_m[0] > 0.80 && c.point_m[0] < 0.86); /* at the block's near face */
        double ref[PLANT_NJ];
        contact_joint_force(plant_mj_model(p), plant_mj_data(p), ref);
        double scale = 0.0;
        for (uint32_t j = 0; j < PLANT_NJ; j++) {
            assert_near(st.tau_ext_nm[j], ref[j], 1e-6 * (1.0 + fabs(ref[j])));
            scale += fabs(ref[j]);
        }
        compared += scale > 1.0;
    }
    plant_contact c;
    plant_get_contact(p, &c);
    printf("  first contact %.3f s, %d steps in contact, peak %.1f N, impulse %.3f N s\n", t_first,
           touched, c.peak_force_n, c.impulse_ns);
    assert_true(t_first > 1.5 && t_first < 4.0); /* on the way to the target, not before */
    assert_true(touched > 100);
    assert_true(compared > 100);
    assert_true(c.peak_force_n > 10.0);
    assert_true(c.impulse_ns > 1.0);
}

static double impact_peak_n(double timeconst_s)
{
    load(p, "sim/scenarios/impact.ini");
    sf.world.obst[0].solref[0] = timeconst_s;
    assert_int_equal(plant_reset(p, &sf.world, err, sizeof err), 0);
    assert_near(plant_mj_model(p)->geom_solref[mjNREF * plant_mj_obstacle_geom(p, 0)], timeconst_s,
                0.0);
    pd_settings pds;
    pd_data pd;
    pd_default_settings(&pds);
    pd_reset(&pd, p, &sf);
    for (int k = 0; k < 4500; k++) {
        double tau[PLANT_NJ];
        pd_torque(&pd, &pds, p, &sf, tau);
        plant_apply_torque(p, tau);
        plant_step(p);
    }
    plant_contact c;
    plant_get_contact(p, &c);
    return c.peak_force_n;
}

static void test_softer_obstacle_lower_peak(void **state)
{
    (void)state;
    const double hard = impact_peak_n(0.02), soft = impact_peak_n(0.2);
    printf("  impact peak: %.1f N (solref 0.02 s), %.1f N (0.2 s)\n", hard, soft);
    assert_true(soft > 10.0);
    assert_true(soft < 0.9 * hard);
}

/* steps of the scenario in sf, reset on pl, under the PD stand-in */
static void pd_run(plant *pl, int steps)
{
    pd_settings pds;
    pd_data pd;
    pd_default_settings(&pds);
    pd_reset(&pd, pl, &sf);
    for (int k = 0; k < steps; k++) {
        double tau[PLANT_NJ];
        pd_torque(&pd, &pds, pl, &sf, tau);
        plant_apply_torque(pl, tau);
        plant_step(pl);
    }
}

static void run_scenario(plant *pl, uint64_t seed, int steps, plant_state *st, sens_data *sd)
{
    load(pl, "sim/scenarios/moving_obstacle.ini");
    sf.world.seed = seed;
    assert_int_equal(plant_reset(pl, &sf.world, err, sizeof err), 0);
    pd_run(pl, steps);
    plant_get_state(pl, st);
    *sd = *plant_sensors(pl);
}

/* plant_open makes no mjData: plant_reset makes the one of the model its scenario runs on.
 * A plant that ran a body-region scenario (its own model and data) and is reset to a plain one
 * runs that exactly as a fresh plant does, and back again. */
static void test_data_made_for_the_model_in_use(void **state)
{
    (void)state;
    plant *fresh = plant_open(MODEL, err, sizeof err), *q = plant_open(MODEL, err, sizeof err);
    assert_non_null(fresh);
    assert_non_null(q);
    assert_null(plant_mj_data(q));
    static sens_data sa, sb;
    plant_state a, b;
    run_scenario(fresh, 5, 500, &a, &sa);
    load(q, "sim/scenarios/impact_hand.ini");
    const mjModel *body = plant_mj_model(q);
    assert_non_null(plant_mj_data(q));
    assert_true(body->nbody > plant_mj_model(fresh)->nbody); /* the surrogates' bodies */
    for (int k = 0; k < 50; k++) plant_step(q);
    run_scenario(q, 5, 500, &b, &sb);
    assert_int_equal(plant_mj_model(q)->nbody, plant_mj_model(fresh)->nbody);
    assert_memory_equal(&a, &b, sizeof a);
    assert_memory_equal(&sa, &sb, sizeof sa);
    load(q, "sim/scenarios/impact_hand.ini");
    assert_ptr_equal(plant_mj_model(q), body); /* loaded once, kept */
    plant_close(fresh);
    plant_close(q);
}

static void test_deterministic_bit_for_bit(void **state)
{
    (void)state;
    plant *q = plant_open(MODEL, err, sizeof err);
    assert_non_null(q);
    static sens_data sa, sb, sc2;
    plant_state a, b, c;
    run_scenario(p, 5, 3000, &a, &sa);
    run_scenario(q, 5, 3000, &b, &sb);
    assert_memory_equal(&a, &b, sizeof a);
    assert_memory_equal(&sa, &sb, sizeof sa);
    /* and again on the same plant after a reset: nothing carried over */
    run_scenario(p, 5, 3000, &c, &sc2);
    assert_memory_equal(&a, &c, sizeof a);
    assert_memory_equal(&sa, &sc2, sizeof sa);
    /* the obstacle came close enough to be seen */
    int seen = 0;
    for (uint32_t i = 0; i < SENS_MODULES; i++) seen += sa.out[i].tof_status == SENS_TOF_OK;
    assert_true(seen > 0);
    /* another seed: other noise */
    run_scenario(q, 6, 3000, &b, &sb);
    assert_memory_not_equal(&a.tau_msr_nm, &b.tau_msr_nm, sizeof a.tau_msr_nm);
    assert_memory_not_equal(&sa.out, &sb.out, sizeof sa.out);
    plant_close(q);
}

static int ends_with(const char *s, const char *tail)
{
    const size_t n = strlen(s), k = strlen(tail);
    return n >= k && !strcmp(s + n - k, tail);
}

static void copy_file(const char *from, const char *to)
{
    FILE *in = fopen(from, "rb"), *out = fopen(to, "wb");
    assert_non_null(in);
    assert_non_null(out);
    char buf[1 << 14];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, in)) > 0) assert_int_equal(fwrite(buf, 1, n, out), n);
    fclose(in);
    assert_int_equal(fclose(out), 0);
}

/* mtime of path set to t_s seconds (since the epoch) */
static void set_mtime(const char *path, time_t t_s)
{
    const struct timespec ts[2] = {{t_s, 0}, {t_s, 0}};
    assert_int_equal(utimensat(AT_FDCWD, path, ts, 0), 0);
}

static int warnings;
static void count_warning(const char *msg)
{
    (void)msg;
    ++warnings;
}

static const char *open_file_of(const char *xml)
{
    static char from[512];
    plant *q = plant_open(xml, err, sizeof err);
    assert_non_null(q);
    snprintf(from, sizeof from, "%s", plant_model_file(q));
    plant_close(q);
    return from;
}

/* The plant loads the MJB that `make` compiles beside each model (build/gen/sim/X.mjb) when it
 * is at least as new as the XML, the XML otherwise or when the MJB does not load; a run on the
 * binary model is the run on the XML to the bit. */
static void test_binary_model_is_the_xml_bit_for_bit(void **state)
{
    (void)state;
    load(p, "sim/scenarios/free_motion.ini");
    assert_true(ends_with(plant_model_file(p), "build/gen/sim/iiwa7_cuffs.mjb"));
    load(p, "sim/scenarios/impact_hand.ini"); /* a body region: the surrogates' model */
    assert_true(ends_with(plant_model_file(p), "build/gen/sim/iiwa7_cuffs_body.mjb"));

    char dir[] = "/tmp/plant-mjb-XXXXXX", xml[64], mjb[64];
    assert_non_null(mkdtemp(dir));
    snprintf(xml, sizeof xml, "%s/m.xml", dir);
    snprintf(mjb, sizeof mjb, "%s/m.mjb", dir);
    copy_file(MODEL, xml);
    assert_string_equal(open_file_of(xml), xml); /* no MJB beside it */
    plant *q = plant_open(xml, err, sizeof err);
    assert_non_null(q);
    static sens_data sa, sb;
    plant_state a, b;
    run_scenario(p, 5, 3000, &a, &sa);
    run_scenario(q, 5, 3000, &b, &sb);
    assert_true(ends_with(plant_model_file(p), ".mjb"));
    assert_string_equal(plant_model_file(q), xml);
    assert_memory_equal(&a, &b, sizeof a);
    assert_memory_equal(&sa, &sb, sizeof sa);
    plant_close(q);

    copy_file("build/gen/sim/iiwa7_cuffs.mjb", mjb);
    set_mtime(xml, 2000000000);
    set_mtime(mjb, 2000000000 - 1); /* older than the XML: stale, not used */
    assert_string_equal(open_file_of(xml), xml);
    set_mtime(mjb, 2000000000); /* as new: used */
    assert_string_equal(open_file_of(xml), mjb);
    FILE *f = fopen(mjb, "wb"); /* not a model: MuJoCo warns, the XML is loaded */
    assert_non_null(f);
    fputs("not a MuJoCo binary model", f);
    fclose(f);
    set_mtime(mjb, 2000000001);
    void (*was)(const char *) = mju_user_warning;
    mju_user_warning = count_warning;
    warnings = 0;
    assert_string_equal(open_file_of(xml), xml);
    mju_user_warning = was;
    assert_true(warnings > 0);
    assert_int_equal(remove(mjb), 0);
    assert_int_equal(remove(xml), 0);
    assert_int_equal(rmdir(dir), 0);
}

/* steps of impact under the PD stand-in on plant pl; its stats at the end */
static plant_stats impact_steps(plant *pl, int steps)
{
    load(pl, "sim/scenarios/impact.ini");
    pd_run(pl, steps);
    plant_stats st;
    plant_get_stats(pl, &st);
    return st;
}

/* MuJoCo's warnings in a step are counted with the first one's text and time: the model with
 * room for 8 constraint rows (7 are the joints' friction loss) warns from impact's first contact
 * on, every step in contact; the shipped model does not, and a reset starts the count anew. */
static void test_simulator_warnings_counted_with_the_first(void **state)
{
    (void)state;
    char dir[] = "/tmp/plant-warn-XXXXXX", xml[64];
    assert_non_null(mkdtemp(dir));
    snprintf(xml, sizeof xml, "%s/m.xml", dir);
    static char text[1 << 16];
    FILE *f = fopen(MODEL, "rb");
    assert_non_null(f);
    const size_t n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    assert_true(n > 0 && n < sizeof text - 1);
    text[n] = '\0';
    char *at = strstr(text, "njmax=\"500\"");
    assert_non_null(at);
    memcpy(at, "njmax=\"8\"  ", 11); /* same length: the rest of the file unchanged */
    f = fopen(xml, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, n, f), n);
    assert_int_equal(fclose(f), 0);

    plant *small = plant_open(xml, err, sizeof err);
    assert_non_null(small);
    const plant_stats ok = impact_steps(p, 5000), bad = impact_steps(small, 5000);
    assert_int_equal(ok.physics_warnings, 0);
    assert_string_equal(ok.first_warning, "");
    assert_true(bad.physics_warnings > 100);
    assert_non_null(strstr(bad.first_warning, "constraint buffer is full"));
    assert_true(bad.first_warning_t_s > 1.0 && bad.first_warning_t_s < 5.0);
    /* a reset starts the count anew: 100 steps, before the contact, warn of nothing */
    const plant_stats again = impact_steps(small, 100);
    assert_int_equal(again.physics_warnings, 0);
    assert_string_equal(again.first_warning, "");
    plant_close(small);
    assert_int_equal(remove(xml), 0);
    assert_int_equal(rmdir(dir), 0);
}

/* The contact cull skips MuJoCo's collision pass only where no contact can come of it: with
 * it and without it, every step of a run with contacts (impact) and of one with a moving
 * obstacle is the same to the bit, and it did skip. */
static void cull_compare(const char *scenario, int steps, int want_contact)
{
    plant *off = plant_open(MODEL, err, sizeof err);
    assert_non_null(off);
    plant_set_contact_cull(off, 0);
    load(p, scenario);
    load(off, scenario);
    pd_settings pds;
    pd_data pa, pb;
    pd_default_settings(&pds);
    pd_reset(&pa, p, &sf);
    pd_reset(&pb, off, &sf);
    int touched = 0;
    for (int k = 0; k < steps; k++) {
        double ta[PLANT_NJ], tb[PLANT_NJ];
        pd_torque(&pa, &pds, p, &sf, ta);
        pd_torque(&pb, &pds, off, &sf, tb);
        plant_apply_torque(p, ta);
        plant_apply_torque(off, tb);
        plant_step(p);
        plant_step(off);
        plant_state sa, sb;
        plant_contact ca, cb;
        plant_get_state(p, &sa);
        plant_get_state(off, &sb);
        plant_get_contact(p, &ca);
        plant_get_contact(off, &cb);
        if (memcmp(&sa, &sb, sizeof sa) != 0 || memcmp(&ca, &cb, sizeof ca) != 0)
            fail_msg("%s: step %d differs with the contact cull", scenario, k);
        assert_int_equal(plant_mj_data(p)->ncon, plant_mj_data(off)->ncon);
        touched += ca.n_points > 0;
    }
    plant_stats a, b;
    plant_get_stats(p, &a);
    plant_get_stats(off, &b);
    printf("  %s: %d steps, %llu collision passes skipped, %d in contact\n", scenario, steps,
           (unsigned long long)a.collision_skips, touched);
    assert_int_equal(b.collision_skips, 0);
    assert_true(a.collision_skips > (uint64_t)steps / 10);
    if (want_contact) {
        assert_true(touched > 100);
        assert_true(a.collision_skips < (uint64_t)steps - (uint64_t)touched);
    }
    plant_close(off);
}

static void test_contact_cull_changes_nothing(void **state)
{
    (void)state;
    cull_compare("sim/scenarios/impact.ini", 5000, 1);
    cull_compare("sim/scenarios/moving_obstacle.ini", 4000, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_open_errors_are_reported),
        cmocka_unit_test(test_q0_outside_range_is_refused),
        cmocka_unit_test(test_saturation_and_bad_commands_counted),
        cmocka_unit_test(test_gravity_hold_and_torque_sensors),
        cmocka_unit_test(test_payload_from_scenario),
        cmocka_unit_test(test_impact_contact_and_external_torque),
        cmocka_unit_test(test_softer_obstacle_lower_peak),
        cmocka_unit_test(test_data_made_for_the_model_in_use),
        cmocka_unit_test(test_deterministic_bit_for_bit),
        cmocka_unit_test(test_contact_cull_changes_nothing),
        cmocka_unit_test(test_binary_model_is_the_xml_bit_for_bit),
        cmocka_unit_test(test_simulator_warnings_counted_with_the_first),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
