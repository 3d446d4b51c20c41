/* sim/rig/plant_thread: the plant stepped on its own thread is the plant stepped in place, to
 * the bit, part by part: after each wait the part it names has been done (state and contact
 * after PT_DYNAMICS, the sensors after PT_SENSED, the stats and the whole of MuJoCo's data
 * after PT_DONE), through contact, with and without the contact cull, and when the plant
 * thread had gone to sleep between two steps; the sensor schedule tells beforehand which steps
 * sample (the rig world waits for the sensors of those only). plant_step as its three parts
 * is checked against MuJoCo's own mj_step1 here too. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include <time.h>

#include "tests/unit/sim/plant_fixture.h"

#include "sim/plant/plant_mujoco.h"
#include "sim/rig/plant_thread.h"
#include "sim/tools/pd_hold.h"

/* MuJoCo's data of the two plants agree where a step writes: state, accelerations, the
 * position stage's results, contacts and constraints. */
static void assert_same_data(const plant *a, const plant *b)
{
    const mjModel *m = plant_mj_model(a);
    const mjData *da = plant_mj_data(a), *db = plant_mj_data(b);
    assert_memory_equal(da->qpos, db->qpos, sizeof(mjtNum) * (size_t)m->nq);
    assert_memory_equal(da->qvel, db->qvel, sizeof(mjtNum) * (size_t)m->nv);
    assert_memory_equal(da->qacc, db->qacc, sizeof(mjtNum) * (size_t)m->nv);
    assert_memory_equal(da->qfrc_bias, db->qfrc_bias, sizeof(mjtNum) * (size_t)m->nv);
    assert_memory_equal(da->qM, db->qM, sizeof(mjtNum) * (size_t)m->nM);
    assert_memory_equal(da->geom_xpos, db->geom_xpos, sizeof(mjtNum) * 3u * (size_t)m->ngeom);
    assert_int_equal(da->ncon, db->ncon);
    assert_int_equal(da->nefc, db->nefc);
    assert_memory_equal(da->efc_force, db->efc_force, sizeof(mjtNum) * (size_t)da->nefc);
    assert_memory_equal(da->warning, db->warning, sizeof da->warning);
}

static void sleep_ms(long ms)
{
    const struct timespec ts = {0, ms * 1000000L};
    nanosleep(&ts, NULL);
}

/* `steps` steps of the scenario on a plant thread (over p) and in place (on q), the torques
 * pd_hold's of q's state; every part compared as soon as its wait returns. Returns the
 * steps in which the arm touched something. */
static int run_both(const char *scenario, int cull, int steps)
{
    plant *q = plant_open(MODEL, err, sizeof err);
    assert_non_null(q);
    load(p, scenario);
    load(q, scenario);
    plant_set_contact_cull(p, cull);
    plant_set_contact_cull(q, cull);
    pd_settings ps;
    pd_default_settings(&ps);
    pd_data pd;
    pd_reset(&pd, q, &sf);
    plant_thread t;
    assert_int_equal(plant_thread_start(&t, p), 0);
    plant_thread_wait(&t, PT_DONE); /* nothing posted: at once */
    int touched = 0, n_sampling = 0;
    for (int k = 0; k < steps; k++) {
        double tau[PLANT_NJ];
        pd_torque(&pd, &ps, q, &sf, tau);
        if (k % 500 == 250) sleep_ms(2); /* the plant thread falls asleep waiting for the post */
        const bool samples = plant_next_step_samples(q);
        plant_thread_step(&t, tau);
        plant_apply_torque(q, tau);
        plant_step(q);

        plant_thread_wait(&t, PT_DYNAMICS);
        plant_state sa, sb;
        plant_get_state(p, &sa);
        plant_get_state(q, &sb);
        assert_memory_equal(&sa, &sb, sizeof sa);
        plant_contact ca, cb;
        plant_get_contact(p, &ca);
        plant_get_contact(q, &cb);
        assert_memory_equal(&ca, &cb, sizeof ca);
        touched += cb.n_points > 0;

        plant_thread_wait(&t, PT_SENSED);
        assert_memory_equal(plant_sensors(p), plant_sensors(q), sizeof(sens_data));
        /* the schedule said beforehand whether the step would sample (rig_world waits on it) */
        bool sampled = false;
        for (uint32_t i = 0; i < SENS_MODULES; i++)
            sampled |= plant_sensors(q)->out[i].tof_new || plant_sensors(q)->out[i].cap_new;
        assert_int_equal(samples, sampled);
        n_sampling += sampled;

        plant_thread_wait(&t, PT_DONE);
        plant_stats ta, tb;
        plant_get_stats(p, &ta);
        plant_get_stats(q, &tb);
        assert_memory_equal(&ta, &tb, sizeof ta);
        assert_same_data(p, q);
    }
    plant_thread_stop(&t);
    plant_close(q);
    /* the cap at 200 S/s, the ToF at 50 Hz: one step in five samples */
    assert_int_equal(n_sampling, steps / 5);
    return touched;
}

static void test_threaded_is_in_place_through_contact(void **state)
{
    (void)state;
    /* a hand surrogate struck: contact on the skin's own joints, no cull */
    assert_true(run_both("sim/scenarios/impact_hand.ini", 1, 4500) > 0);
}

static void test_threaded_is_in_place_with_and_without_the_cull(void **state)
{
    (void)state;
    assert_true(run_both("sim/scenarios/impact.ini", 1, 4500) > 0);
    assert_true(run_both("sim/scenarios/impact.ini", 0, 4500) > 0);
}

/* The three parts are MuJoCo's mj_step1 at the new state: a plant stepped in parts and a copy
 * of its data stepped with mj_step2 + mj_step1 agree to the bit. */
static void test_parts_are_mj_step1(void **state)
{
    (void)state;
    load(p, "sim/scenarios/impact_hand.ini");
    plant_set_contact_cull(p, 0); /* mj_step1 alone has no cull */
    const mjModel *m = plant_mj_model(p);
    mjData *ref = mj_makeData(m);
    assert_non_null(ref);
    mj_copyData(ref, m, plant_mj_data(p));
    pd_settings ps;
    pd_default_settings(&ps);
    pd_data pd;
    pd_reset(&pd, p, &sf);
    int contacts = 0;
    for (int k = 0; k < 4500; k++) {
        double tau[PLANT_NJ];
        pd_torque(&pd, &ps, p, &sf, tau);
        plant_apply_torque(p, tau);
        mju_copy(ref->ctrl, plant_mj_data(p)->ctrl, m->nu);
        /* the plant moves its obstacles' mocap bodies between the two halves */
        plant_step(p);
        mj_step2(m, ref);
        mju_copy(ref->mocap_pos, plant_mj_data(p)->mocap_pos, 3 * m->nmocap);
        mj_step1(m, ref);
        const mjData *d = plant_mj_data(p);
        assert_memory_equal(d->qpos, ref->qpos, sizeof(mjtNum) * (size_t)m->nq);
        assert_memory_equal(d->qacc, ref->qacc, sizeof(mjtNum) * (size_t)m->nv);
        assert_memory_equal(d->qfrc_bias, ref->qfrc_bias, sizeof(mjtNum) * (size_t)m->nv);
        assert_memory_equal(d->qM, ref->qM, sizeof(mjtNum) * (size_t)m->nM);
        assert_int_equal(d->ncon, ref->ncon);
        assert_int_equal(d->nefc, ref->nefc);
        assert_memory_equal(d->efc_J, ref->efc_J, sizeof(mjtNum) * (size_t)(d->nefc * m->nv));
        contacts += d->ncon > 0;
    }
    assert_true(contacts > 0);
    mj_deleteData(ref);
}

static void test_stop_without_a_step(void **state)
{
    (void)state;
    load(p, "sim/scenarios/free_motion.ini");
    plant_thread t;
    assert_int_equal(plant_thread_start(&t, p), 0);
    sleep_ms(1); /* asleep by now */
    plant_thread_stop(&t);
    plant_thread_stop(&t); /* again: nothing */
    plant_stats s;
    plant_get_stats(p, &s);
    assert_int_equal(s.steps, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_threaded_is_in_place_through_contact),
        cmocka_unit_test(test_threaded_is_in_place_with_and_without_the_cull),
        cmocka_unit_test(test_parts_are_mj_step1),
        cmocka_unit_test(test_stop_without_a_step),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
