/* plant_thread.c: see plant_thread.h. */
#define _GNU_SOURCE /* pthread_setname_np */
#include "sim/rig/plant_thread.h"

#include <assert.h>
#include <string.h>
#include <time.h>

/* How long a wait spins before it sleeps: longer than a lockstep step's parts (a few to tens
 * of microseconds), short beside an idle plant thread's wait (bring-up, the run's end). Timed,
 * not counted: a pause takes 11 ns on this machine's CPU and 40 on others. */
#define PT_SPIN_NS    50000u
#define PT_SPIN_CHECK 64u /* pauses between two looks at the clock */

static uint64_t mono_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static inline void cpu_relax(void)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    __asm__ __volatile__("yield");
#endif
}

static int counter_init(pt_counter *c)
{
    atomic_init(&c->value, 0);
    atomic_init(&c->sleepers, 0);
    int rc = pthread_mutex_init(&c->mu, NULL);
    if (rc) return rc;
    rc = pthread_cond_init(&c->cv, NULL);
    if (rc) pthread_mutex_destroy(&c->mu);
    return rc;
}

static void counter_destroy(pt_counter *c)
{
    pthread_cond_destroy(&c->cv);
    pthread_mutex_destroy(&c->mu);
}

/* Raise the counter; wake a waiter that went to sleep. Both sides use sequentially consistent
 * atomics: either the waiter's sleepers increment is seen here, or the waiter's re-check under
 * the mutex sees the new value; a wake-up cannot be lost. */
static void counter_set(pt_counter *c, uint64_t v)
{
    atomic_store(&c->value, v);
    if (atomic_load(&c->sleepers)) {
        pthread_mutex_lock(&c->mu);
        pthread_cond_broadcast(&c->cv);
        pthread_mutex_unlock(&c->mu);
    }
}

static void counter_wait(pt_counter *c, uint64_t at_least)
{
    if (atomic_load(&c->value) >= at_least) return;
    const uint64_t until = mono_ns() + PT_SPIN_NS;
    do {
        for (uint32_t i = 0; i < PT_SPIN_CHECK; i++) {
            if (atomic_load(&c->value) >= at_least) return;
            cpu_relax();
        }
    } while (mono_ns() < until);
    pthread_mutex_lock(&c->mu);
    atomic_fetch_add(&c->sleepers, 1u);
    while (atomic_load(&c->value) < at_least) pthread_cond_wait(&c->cv, &c->mu);
    atomic_fetch_sub(&c->sleepers, 1u);
    pthread_mutex_unlock(&c->mu);
}

static void *plant_main(void *arg)
{
    plant_thread *t = arg;
    for (uint64_t n = 1;; n++) {
        counter_wait(&t->go, n);
        if (atomic_load(&t->quit)) break;
        plant_apply_torque(t->p, t->tau_nm);
        plant_step_dynamics(t->p);
        counter_set(&t->progress, 3u * (n - 1u) + PT_DYNAMICS);
        plant_step_sense(t->p);
        counter_set(&t->progress, 3u * (n - 1u) + PT_SENSED);
        plant_step_finish(t->p);
        counter_set(&t->progress, 3u * (n - 1u) + PT_DONE);
    }
    return NULL;
}

int plant_thread_start(plant_thread *t, plant *p)
{
    memset(t, 0, sizeof *t);
    t->p = p;
    atomic_init(&t->quit, 0);
    int rc = counter_init(&t->go);
    if (rc) return rc;
    rc = counter_init(&t->progress);
    if (rc) {
        counter_destroy(&t->go);
        return rc;
    }
    rc = pthread_create(&t->thread, NULL, plant_main, t);
    if (rc) {
        counter_destroy(&t->progress);
        counter_destroy(&t->go);
        return rc;
    }
    pthread_setname_np(t->thread, "plant-thread"); /* for top -H, perf, /proc: a label only */
    t->running = 1;
    return 0;
}

void plant_thread_step(plant_thread *t, const double tau_nm[PLANT_NJ])
{
    assert(t->running);
    /* the plant thread reads the command at its next step's start, after its previous step */
    plant_thread_wait(t, PT_DONE);
    memcpy(t->tau_nm, tau_nm, sizeof t->tau_nm);
    t->posted++;
    counter_set(&t->go, t->posted);
}

void plant_thread_wait(plant_thread *t, plant_thread_part part)
{
    if (t->posted == 0) return;
    counter_wait(&t->progress, 3u * (t->posted - 1u) + (uint64_t)part);
}

void plant_thread_stop(plant_thread *t)
{
    if (!t->running) return;
    plant_thread_wait(t, PT_DONE);
    atomic_store(&t->quit, 1);
    counter_set(&t->go, t->posted + 1u);
    pthread_join(t->thread, NULL);
    counter_destroy(&t->progress);
    counter_destroy(&t->go);
    t->running = 0;
}
