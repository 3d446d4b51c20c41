/* The telemetry ring and its writer thread (host/app/telem.c): a lossless telem delivers every
 * message, in order and unchanged, through many wrap-arounds of the ring, variable sizes
 * mixed, to an LCM URL (file://) or to a log written directly (telem_open_log), the two logs
 * alike but for LCM's wall-clock stamps; flush returns only once all of it is with LCM (a
 * log's failed write counted by then); a bad URL or log path is an error, not a crash; the
 * writer thread can be kept off a CPU (robot-host's control thread's). */
#define _GNU_SOURCE /* sched_getaffinity of another thread, CPU_SET */
#include <dirent.h>
#include <errno.h>
#include <sched.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cmocka.h>

#include <lcm/lcm.h>

#include "host/app/telem.h"

#define N_MSG 30000 /* ~1 KB each with the proximity ones: several times the 4 MiB ring */

static char path[64];

static double pts[64][3];
static double *rows[64]; /* LCM's C type: a variable-length 2-D array is row pointers */
static int8_t cuff[64], kind[64];

/* N_MSG messages, robot state and proximity mixed (every third, of varying size), flushed. */
static void publish_all(telem *t)
{
    for (int k = 0; k < 64; k++) rows[k] = pts[k];
    for (int i = 0; i < N_MSG; i++) {
        if (i % 3 == 2) { /* proximity, its size varying with the point count */
            const int16_t n = (int16_t)(i % 64);
            for (int k = 0; k < n; k++) pts[k][0] = pts[k][1] = pts[k][2] = (double)i;
            cuffsafe_proximity_t m = {.utime = i,
                                      .n_points = n,
                                      .points_m = rows,
                                      .point_cuff = cuff,
                                      .point_kind = kind,
                                      .min_distance_m = (double)i};
            telem_proximity(t, &m);
        } else {
            cuffsafe_robot_state_t m = {.utime = i, .e_sum_rad = (double)i};
            telem_robot_state(t, &m);
        }
    }
    telem_flush(t);
}

/* The log at p holds publish_all's messages, in order and unchanged. */
static void check_log(const char *p)
{
    lcm_eventlog_t *log = lcm_eventlog_create(p, "r");
    assert_non_null(log);
    int i = 0;
    for (lcm_eventlog_event_t *ev; (ev = lcm_eventlog_read_next_event(log)) != NULL; i++) {
        assert_int_equal(ev->eventnum, i);
        if (i % 3 == 2) {
            assert_string_equal(ev->channel, TELEM_CH_PROXIMITY);
            cuffsafe_proximity_t m;
            assert_true(cuffsafe_proximity_t_decode(ev->data, 0, (int)ev->datalen, &m) > 0);
            assert_int_equal(m.utime, i);
            assert_int_equal(m.n_points, i % 64);
            if (m.n_points > 0) assert_true(m.points_m[m.n_points - 1][2] == (double)i);
            assert_true(m.min_distance_m == (double)i);
            cuffsafe_proximity_t_decode_cleanup(&m);
        } else {
            assert_string_equal(ev->channel, TELEM_CH_ROBOT_STATE);
            cuffsafe_robot_state_t m;
            assert_true(cuffsafe_robot_state_t_decode(ev->data, 0, (int)ev->datalen, &m) > 0);
            assert_int_equal(m.utime, i);
            assert_true(m.e_sum_rad == (double)i);
        }
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(log);
    assert_int_equal(i, N_MSG);
}

static void test_lossless_in_order_through_wraps(void **state)
{
    (void)state;
    snprintf(path, sizeof path, "/tmp/test_telem_%d.lcmlog", (int)getpid());
    char url[96], err[256] = "";
    snprintf(url, sizeof url, "file://%s?mode=w", path);
    telem *t = telem_open(url, 1, err, sizeof err);
    assert_non_null(t);
    publish_all(t);
    assert_int_equal(telem_failures(t), 0);
    telem_close(t);
    check_log(path);
    unlink(path);
}

/* telem_open_log: the same messages, the same log as LCM's file provider writes but for the
 * events' wall-clock stamps. */
static void test_log_written_directly(void **state)
{
    (void)state;
    char direct[64], via[64], url[96], err[256] = "";
    snprintf(direct, sizeof direct, "/tmp/test_telem_direct_%d.lcmlog", (int)getpid());
    snprintf(via, sizeof via, "/tmp/test_telem_via_%d.lcmlog", (int)getpid());
    telem *t = telem_open_log(direct, 1, err, sizeof err);
    assert_non_null(t);
    publish_all(t);
    assert_int_equal(telem_failures(t), 0);
    telem_close(t);
    check_log(direct);

    snprintf(url, sizeof url, "file://%s?mode=w", via);
    t = telem_open(url, 1, err, sizeof err);
    assert_non_null(t);
    publish_all(t);
    telem_close(t);
    /* event for event through LCM's reader (number, channel, data; only the wall-clock stamp
     * may differ), and files of the same size: nothing else in between */
    lcm_eventlog_t *la = lcm_eventlog_create(direct, "r"), *lb = lcm_eventlog_create(via, "r");
    assert_non_null(la);
    assert_non_null(lb);
    int events = 0;
    for (;; events++) {
        lcm_eventlog_event_t *ea = lcm_eventlog_read_next_event(la);
        lcm_eventlog_event_t *eb = lcm_eventlog_read_next_event(lb);
        assert_true((ea == NULL) == (eb == NULL));
        if (!ea) break;
        assert_int_equal(ea->eventnum, eb->eventnum);
        assert_string_equal(ea->channel, eb->channel);
        assert_int_equal(ea->datalen, eb->datalen);
        assert_memory_equal(ea->data, eb->data, (size_t)ea->datalen);
        lcm_eventlog_free_event(ea);
        lcm_eventlog_free_event(eb);
    }
    lcm_eventlog_destroy(la);
    lcm_eventlog_destroy(lb);
    assert_int_equal(events, N_MSG);
    struct stat sa, sb;
    assert_int_equal(stat(direct, &sa), 0);
    assert_int_equal(stat(via, &sb), 0);
    assert_int_equal(sa.st_size, sb.st_size);
    unlink(direct);
    unlink(via);
}

static void test_bad_log_path_is_an_error(void **state)
{
    (void)state;
    char err[256] = "";
    assert_null(telem_open_log("/nonexistent-dir/x.lcmlog", 1, err, sizeof err));
    assert_non_null(strstr(err, "/nonexistent-dir/x.lcmlog"));
    assert_non_null(strstr(err, strerror(ENOENT)));
}

/* A log whose writes fail (a full disk: /dev/full) loses messages, counted by telem_flush,
 * with the first write's errno kept to name it; a log written in full has neither. */
static void test_failed_log_write_is_counted(void **state)
{
    (void)state;
    char err[256] = "";
    telem *t = telem_open_log("/dev/full", 1, err, sizeof err);
    assert_non_null(t);
    assert_int_equal(telem_log_errno(t), 0);
    cuffsafe_robot_state_t m = {.utime = 1};
    telem_robot_state(t, &m);
    telem_flush(t);
    assert_true(telem_failures(t) >= 1);
    assert_int_equal(telem_log_errno(t), ENOSPC);
    telem_close(t);

    char ok_path[] = "/tmp/test_telem_ok_XXXXXX";
    const int fd = mkstemp(ok_path);
    assert_true(fd >= 0);
    close(fd);
    t = telem_open_log(ok_path, 1, err, sizeof err);
    assert_non_null(t);
    telem_robot_state(t, &m);
    telem_flush(t);
    assert_int_equal(telem_failures(t), 0);
    assert_int_equal(telem_log_errno(t), 0);
    telem_close(t);
    unlink(ok_path);
}

static void test_bad_url_is_an_error(void **state)
{
    (void)state;
    char err[256] = "";
    assert_null(telem_open("nosuchprovider://x", 1, err, sizeof err));
    assert_non_null(strstr(err, "nosuchprovider://x"));
}

static void test_writer_kept_off_a_cpu(void **state)
{
    (void)state;
    cpu_set_t mine;
    assert_int_equal(sched_getaffinity(0, sizeof mine, &mine), 0);
    if (CPU_COUNT(&mine) < 2) skip(); /* nowhere else to put it */
    int cpu = CPU_SETSIZE - 1;
    while (!CPU_ISSET(cpu, &mine)) cpu--;
    char err[256] = "";
    telem *t = telem_open("memq://", 0, err, sizeof err);
    assert_non_null(t);
    assert_int_equal(telem_writer_avoid_cpu(t, -1), EINVAL);
    assert_int_equal(telem_writer_avoid_cpu(t, CPU_SETSIZE), EINVAL);
    assert_int_equal(telem_writer_avoid_cpu(t, cpu), 0);
    /* Every thread of this process but the test's own is the writer's: none may run on cpu. */
    DIR *d = opendir("/proc/self/task");
    assert_non_null(d);
    int others = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        const int tid = atoi(e->d_name);
        if (tid <= 0 || tid == (int)getpid()) continue;
        cpu_set_t set;
        assert_int_equal(sched_getaffinity(tid, sizeof set, &set), 0);
        assert_false(CPU_ISSET(cpu, &set));
        others++;
    }
    closedir(d);
    assert_true(others >= 1);
    assert_true(sched_getaffinity(0, sizeof mine, &mine) == 0 &&
                CPU_ISSET(cpu, &mine)); /* the caller keeps it */
    telem_close(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lossless_in_order_through_wraps),
        cmocka_unit_test(test_log_written_directly),
        cmocka_unit_test(test_bad_log_path_is_an_error),
        cmocka_unit_test(test_failed_log_write_is_counted),
        cmocka_unit_test(test_bad_url_is_an_error),
        cmocka_unit_test(test_writer_kept_off_a_cpu),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
