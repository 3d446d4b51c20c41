/* robot-host's real-time pacing (host/app/rt_pace.c) driven by a fake clock: the sleep aims at
 * the slot's start minus the spin margin, the spin ends exactly at the slot's start, a margin of
 * 0 is a pure sleep, a wake more than a period late counts the lost slots and re-anchors the
 * schedule, and a clock that never advances cannot hold the spin forever. Pinning to a CPU. */
#define _GNU_SOURCE /* sched_getcpu, CPU_SET */
#include <sched.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "host/app/rt_pace.h"

#define US 1000u
#define MS 1000000u

/* A clock that advances step_ns per read; a sleep to a future target ends wake_late_ns after it
 * (or early_ns before it: a signal), one to a past target returns at once. */
typedef struct {
    uint64_t t_ns, step_ns, wake_late_ns, early_ns;
    uint64_t slept_to[16];
    uint32_t n_sleeps, reads;
} fake_clock;

static uint64_t fake_now(void *ctx)
{
    fake_clock *f = ctx;
    const uint64_t t = f->t_ns;
    f->t_ns += f->step_ns;
    f->reads++;
    return t;
}

static void fake_sleep_until(void *ctx, uint64_t t_ns)
{
    fake_clock *f = ctx;
    if (f->n_sleeps < 16) f->slept_to[f->n_sleeps] = t_ns;
    f->n_sleeps++;
    if (t_ns > f->t_ns) f->t_ns = t_ns + f->wake_late_ns - f->early_ns;
}

/* One pacing on a fake clock: period 1 ms, the given margin, the schedule started at the clock. */
typedef struct {
    fake_clock f;
    rt_clock clk;
    rt_pace_settings s;
    rt_pace p;
} rig;

static void rig_init(rig *r, fake_clock f, uint64_t spin_ns)
{
    r->f = f;
    r->clk = (rt_clock){.now_ns = fake_now, .sleep_until_ns = fake_sleep_until, .ctx = &r->f};
    rt_pace_settings_default(&r->s, 1 * MS, spin_ns);
    rt_pace_init(&r->p, f.t_ns);
}

static rt_wake rig_wait(rig *r)
{
    return rt_pace_wait(&r->p, &r->s, &r->clk);
}

static void test_spin_ends_exactly_at_the_slot(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, (fake_clock){.t_ns = 5 * MS, .step_ns = 1, .wake_late_ns = 50 * US}, 200 * US);
    for (uint64_t k = 1; k <= 5; k++) {
        const rt_wake w = rig_wait(&r);
        assert_int_equal(w.sched_ns, 5 * MS + k * MS);
        assert_int_equal(w.wake_ns, w.sched_ns); /* the first read at the slot's start */
        assert_true(w.jitter_us == 0.0);
        assert_int_equal(w.missed_slots, 0);
        assert_false(w.spin_cut);
        assert_int_equal(w.spin_reads, 150 * US + 1); /* woke 150 us early, one read per ns */
        r.f.t_ns += 300 * US;                         /* the cycle's work */
    }
    /* A clock whose reads land between nanoseconds of the slot: the first read at or after it. */
    r.f.step_ns = 7;
    const rt_wake w = rig_wait(&r);
    assert_true(w.wake_ns >= w.sched_ns && w.wake_ns < w.sched_ns + 7);
    assert_true(w.jitter_us >= 0.0 && w.jitter_us < 0.007);
}

static void test_sleep_aims_at_the_slot_minus_the_margin(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, (fake_clock){.t_ns = 0, .step_ns = 3, .wake_late_ns = 10 * US}, 120 * US);
    for (uint64_t k = 1; k <= 8; k++) {
        rig_wait(&r);
        r.f.t_ns += 400 * US;
    }
    assert_int_equal(r.f.n_sleeps, 8);
    for (uint64_t k = 1; k <= 8; k++) assert_int_equal(r.f.slept_to[k - 1], k * MS - 120 * US);
}

static void test_late_beyond_the_margin_wakes_late_without_spinning(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, (fake_clock){.t_ns = 0, .step_ns = 1, .wake_late_ns = 300 * US}, 200 * US);
    const rt_wake w = rig_wait(&r);
    assert_int_equal(w.wake_ns, 1 * MS + 100 * US);
    assert_true(w.jitter_us == 100.0);
    assert_int_equal(w.spin_reads, 1);
    assert_int_equal(w.missed_slots, 0);
}

static void test_margin_zero_is_a_pure_sleep(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, (fake_clock){.t_ns = 0, .step_ns = 1, .wake_late_ns = 42 * US}, 0);
    for (uint64_t k = 1; k <= 4; k++) {
        const uint32_t reads = r.f.reads;
        const rt_wake w = rig_wait(&r);
        assert_int_equal(r.f.slept_to[k - 1], k * MS); /* sleeps to the slot itself */
        assert_int_equal(r.f.reads - reads, 1);        /* one read after it: no spin */
        assert_int_equal(w.spin_reads, 1);
        assert_int_equal(w.wake_ns, k * MS + 42 * US);
        assert_true(w.jitter_us == 42.0);
        r.f.t_ns += 200 * US;
    }
}

static void test_missed_slots_counted_and_schedule_reanchored(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, (fake_clock){.t_ns = 0, .step_ns = 1, .wake_late_ns = 3500 * US}, 100 * US);
    /* Slot at 1 ms, sleep to 0.9 ms wakes at 4.4 ms: 3.4 periods late, three slots lost. */
    rt_wake w = rig_wait(&r);
    assert_int_equal(w.sched_ns, 1 * MS);
    assert_int_equal(w.wake_ns, 4400 * US);
    assert_int_equal(w.missed_slots, 3);
    assert_true(w.jitter_us == 3400.0);
    /* The schedule goes on from the wake, not from the lost slots. */
    r.f.wake_late_ns = 0;
    w = rig_wait(&r);
    assert_int_equal(w.sched_ns, 5400 * US);
    assert_int_equal(r.f.slept_to[1], 5300 * US);
    assert_int_equal(w.wake_ns, 5400 * US);
    assert_int_equal(w.missed_slots, 0);
    /* Exactly one period late loses no slot (as before: only more than a period does), and
     * keeps the schedule. */
    r.f.wake_late_ns = 1100 * US;
    w = rig_wait(&r);
    assert_int_equal(w.sched_ns, 6400 * US);
    assert_int_equal(w.wake_ns, 7400 * US);
    assert_int_equal(w.missed_slots, 0);
    r.f.wake_late_ns = 0;
    r.f.t_ns = 7 * MS + 450 * US; /* this cycle's work ran into the next slot: no sleep, no spin */
    w = rig_wait(&r);
    assert_int_equal(w.sched_ns, 7400 * US);
    assert_int_equal(w.wake_ns, 7450 * US);
    assert_int_equal(w.spin_reads, 1);
    assert_int_equal(w.missed_slots, 0);
    w = rig_wait(&r);
    assert_int_equal(w.sched_ns, 8400 * US);
    assert_int_equal(w.wake_ns, 8400 * US);
}

static void test_early_wake_is_spun_to_the_slot(void **state)
{
    (void)state;
    /* A signal ends the sleep 250 us before its target; margin 0: the spin still ends at the
     * slot. */
    rig r;
    rig_init(&r, (fake_clock){.t_ns = 0, .step_ns = 1, .early_ns = 250 * US}, 0);
    const rt_wake w = rig_wait(&r);
    assert_int_equal(w.wake_ns, 1 * MS);
    assert_int_equal(w.spin_reads, 250 * US + 1);
}

static void test_a_clock_that_never_advances_ends_the_spin(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, (fake_clock){.t_ns = 0, .step_ns = 0}, 200 * US);
    assert_int_equal(r.s.max_spin_reads, RT_PACE_SPIN_READS_MAX);
    r.s.max_spin_reads = 5000;
    r.f.early_ns = 800 * US; /* the sleep "ends" at 0: the clock stays where it was */
    const rt_wake w = rig_wait(&r);
    assert_true(w.spin_cut);
    assert_int_equal(w.spin_reads, 5000);
    assert_int_equal(r.f.reads, 5000);
    assert_int_equal(w.wake_ns, 0);
    assert_true(w.jitter_us == -1000.0);
    assert_int_equal(w.missed_slots, 0);
}

static void test_margin_of_a_period_or_more_is_clamped(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, (fake_clock){.t_ns = 0, .step_ns = 1}, 5 * MS);
    const rt_wake w = rig_wait(&r);
    assert_int_equal(r.f.slept_to[0], 0); /* no earlier than the previous slot */
    assert_int_equal(w.wake_ns, 1 * MS);
}

/* The real clock: whatever the machine's latency, a spinning wait never returns before its slot. */
static void test_monotonic_clock_spin_returns_at_or_after_the_slot(void **state)
{
    (void)state;
    rt_pace_settings s;
    rt_pace_settings_default(&s, 1 * MS, 300 * US);
    rt_pace p;
    rt_pace_init(&p, rt_clock_monotonic.now_ns(rt_clock_monotonic.ctx));
    for (int k = 0; k < 3; k++) {
        const rt_wake w = rt_pace_wait(&p, &s, &rt_clock_monotonic);
        assert_false(w.spin_cut);
        assert_true(w.wake_ns >= w.sched_ns);
        assert_true(w.spin_reads >= 1);
    }
}

static void test_pin_to_the_highest_cpu_or_a_named_one(void **state)
{
    (void)state;
    cpu_set_t allowed;
    assert_int_equal(sched_getaffinity(0, sizeof allowed, &allowed), 0);
    int hi = CPU_SETSIZE - 1;
    while (!CPU_ISSET(hi, &allowed)) hi--;
    assert_int_equal(rt_cpus_allowed(), CPU_COUNT(&allowed));
    assert_false(rt_cpu_usable(-1));
    assert_false(rt_cpu_usable(CPU_SETSIZE));
    assert_true(rt_cpu_usable(hi) == (CPU_COUNT(&allowed) >= 2));
    char err[128] = "";
    assert_int_equal(rt_pin_cpu(CPU_SETSIZE, err, sizeof err), -1);
    assert_non_null(strstr(err, "is not one this process may run on"));
    assert_int_equal(rt_pin_cpu(-1, err, sizeof err), hi);
    assert_int_equal(sched_getcpu(), hi);
    assert_int_equal(rt_cpus_allowed(), 1);
    assert_false(rt_cpu_usable(hi)); /* its only CPU now */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_spin_ends_exactly_at_the_slot),
        cmocka_unit_test(test_sleep_aims_at_the_slot_minus_the_margin),
        cmocka_unit_test(test_late_beyond_the_margin_wakes_late_without_spinning),
        cmocka_unit_test(test_margin_zero_is_a_pure_sleep),
        cmocka_unit_test(test_missed_slots_counted_and_schedule_reanchored),
        cmocka_unit_test(test_early_wake_is_spun_to_the_slot),
        cmocka_unit_test(test_a_clock_that_never_advances_ends_the_spin),
        cmocka_unit_test(test_margin_of_a_period_or_more_is_clamped),
        cmocka_unit_test(test_monotonic_clock_spin_returns_at_or_after_the_slot),
        cmocka_unit_test(test_pin_to_the_highest_cpu_or_a_named_one),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
