/* plant_thread: the plant stepped on a thread of its own, beside the control thread.
 *
 * A real robot moves while its controller computes; in a lockstep SIL run the plant and the
 * controller take turns on one thread instead. Their data dependencies leave room: the
 * controller's cycle t + dt needs the state and the sensors at t + dt (plant_step_dynamics,
 * plant_step_sense), not the rest of MuJoCo's position and velocity stage (plant_step_finish),
 * which is the first half of the next step. So the plant thread runs a step's three parts as
 * soon as the torques for it are posted, and the control thread waits only for the part whose
 * results it reads: the same computations in the same order on the same data as plant_step,
 * so the run is the same to the bit; only its wall time is shorter.
 *
 * The control thread owns the order: plant_thread_step posts step n (its torques); after it,
 * plant_thread_wait(PT_DYNAMICS) before reading the state or the contact, PT_SENSED before
 * reading the sensors, PT_DONE before the stats or anything else of the plant. Between a post
 * and the wait for a part, the control thread must not touch what that part writes.
 *
 * Each wait spins for up to 50 microseconds (a lockstep step's parts take a few to tens), then
 * sleeps on a condition variable: an idle plant thread (bring-up, the end of a run) costs no
 * CPU, a busy one no system call per step. Nothing here allocates after plant_thread_start.
 *
 * The cost: both CPUs are busy while a run steps (one waits by spinning), and robot-host's
 * telemetry writer thread, which in a one-thread run has the second CPU to itself, now takes
 * its time from one of the two: --threads 2 is for a single run on an otherwise idle machine,
 * not for many runs at once (a campaign runs one per CPU with one thread each). */
#ifndef SIM_RIG_PLANT_THREAD_H
#define SIM_RIG_PLANT_THREAD_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>

#include "sim/plant/plant.h"

typedef enum {
    PT_DYNAMICS = 1, /* state and contact at t + dt */
    PT_SENSED = 2,   /* and the sensors */
    PT_DONE = 3      /* and the whole step (stats, warnings) */
} plant_thread_part;

/* A counter one side raises and the other waits on (spin, then sleep). */
typedef struct {
    _Alignas(64) _Atomic uint64_t value; /* a cache line of its own: the other side spins on it */
    _Alignas(64) _Atomic uint32_t sleepers;
    pthread_mutex_t mu;
    pthread_cond_t cv;
} pt_counter;

typedef struct {
    plant *p;
    pthread_t thread;
    int running;
    double tau_nm[PLANT_NJ]; /* the posted step's command: written before the post, read after */
    uint64_t posted;         /* steps posted (control thread only) */
    pt_counter go;           /* steps posted, as the plant thread sees them */
    pt_counter progress;     /* 3 (n - 1) + part: how far step n has got */
    _Atomic int quit;
} plant_thread;

/* Start the thread that steps p. 0, or an errno (the thread could not be made). */
int plant_thread_start(plant_thread *t, plant *p);
/* Post the next step with these torques (applied as plant_apply_torque would). */
void plant_thread_step(plant_thread *t, const double tau_nm[PLANT_NJ]);
/* Wait until the last posted step has done `part` (at once when none was posted). */
void plant_thread_wait(plant_thread *t, plant_thread_part part);
/* Finish the posted step, stop and join the thread. */
void plant_thread_stop(plant_thread *t);

#endif
