/* cuff_node.c: a cuff node as a Linux process on SocketCAN (the HIL mode of docs/can-bus.md).
 * The firmware logic is the same code as on the MCU; this file adds arguments, signals and
 * the clock, the only place (with lx_hal.c) that has them. */
#include <errno.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cuff_desc.h"
#include "firmware/core/fw_num.h"
#include "firmware/node/fw_app.h"
#include "firmware/port/linux/lx_hal.h"

#if FW_FIXED
#define BUILD_NAME  "fixed"
#define OTHER_BUILD "cuff-node-float"
#define OTHER_FLAG  "--float"
#else
#define BUILD_NAME  "float"
#define OTHER_BUILD "cuff-node"
#define OTHER_FLAG  "--fixed"
#endif

#define STEP_MS   1        /* poll timeout: the loop runs at least every millisecond */
#define DT_MAX_US 1000000u /* a stall (debugger, VM pause) counts as one second at most */

static volatile sig_atomic_t g_stop;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static void usage(FILE *out, const char *prog)
{
    fprintf(out,
            "usage: %s --cuff N --bus IF --stim IF [--fixed|--float] [--clock wall|plant]\n"
            "  Run cuff N (1..%u, from proto/cuffs.json) as a cuff node on SocketCAN.\n"
            "  --cuff N         which cuff (node id and module count from the cuff description)\n"
            "  --bus IF         cuff bus interface (e.g. vcan0): SYNC, commands, config in;\n"
            "                   proximity, heartbeat, diagnostics out (proto/cuff.dbc)\n"
            "  --stim IF        stimulus bus interface (e.g. vcan1): raw sensor readings from\n"
            "                   the plant (proto/stimulus.dbc)\n"
            "  --fixed|--float  firmware build: integer Q-format (build/bin/cuff-node) or float\n"
            "                   (build/bin/cuff-node-float); the other one is exec'd from the\n"
            "                   same directory. This binary is the %s build.\n"
            "  --clock wall     elapsed time from CLOCK_MONOTONIC (default)\n"
            "  --clock plant    elapsed time from the plant's STIM_TIME frames (lockstep runs,\n"
            "                   emulated machines slower than real time)\n"
            "  SIGTERM or SIGINT ends the node cleanly; a counter summary goes to stderr.\n"
            "  Exit status: 0 after a signal, 1 on a runtime error, 2 on bad arguments.\n",
            prog, (unsigned)CUFF_COUNT, BUILD_NAME);
}

static int bad_args(const char *prog, const char *what, const char *arg)
{
    fprintf(stderr, "%s: %s%s%s%s\n", prog, what, arg ? " '" : "", arg ? arg : "", arg ? "'" : "");
    usage(stderr, prog);
    return 2;
}

static uint64_t now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

/* Exec the other build, found next to this binary, with the same arguments. */
static int exec_other(char **argv)
{
    char self[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) {
        fprintf(stderr, "%s: cannot find my own path (%s)\n", argv[0], strerror(errno));
        return 1;
    }
    self[n] = '\0';
    char *slash = strrchr(self, '/');
    size_t dir_len = slash ? (size_t)(slash - self) + 1u : 0u;
    char other[PATH_MAX];
    if (dir_len + sizeof OTHER_BUILD > sizeof other) {
        fprintf(stderr, "%s: path too long\n", argv[0]);
        return 1;
    }
    memcpy(other, self, dir_len);
    memcpy(other + dir_len, OTHER_BUILD, sizeof OTHER_BUILD);
    execv(other, argv);
    fprintf(stderr, "%s: cannot run the other build %s (%s)\n", argv[0], other, strerror(errno));
    return 1;
}

int main(int argc, char **argv)
{
    const char *prog = "cuff-node";
    long cuff = 0;
    const char *bus = NULL, *stim = NULL;
    int want_other = 0, plant_clock = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout, prog);
            return 0;
        }
        if (!strcmp(a, "--fixed") || !strcmp(a, "--float")) {
            want_other = !strcmp(a, OTHER_FLAG);
            continue;
        }
        if (strcmp(a, "--cuff") && strcmp(a, "--bus") && strcmp(a, "--stim") &&
            strcmp(a, "--clock")) {
            return bad_args(prog, "unknown argument", a);
        }
        if (i + 1 >= argc) {
            return bad_args(prog, "missing value after", a);
        }
        const char *v = argv[++i];
        if (!strcmp(a, "--cuff")) {
            char *end = NULL;
            errno = 0;
            cuff = strtol(v, &end, 10);
            if (errno || !end || *end || end == v || cuff < 1 || cuff > (long)CUFF_COUNT) {
                char what[64];
                snprintf(what, sizeof what, "--cuff wants 1..%u, got", (unsigned)CUFF_COUNT);
                return bad_args(prog, what, v);
            }
        } else if (!strcmp(a, "--bus")) {
            bus = v;
        } else if (!strcmp(a, "--stim")) {
            stim = v;
        } else if (!strcmp(v, "wall") || !strcmp(v, "plant")) {
            plant_clock = !strcmp(v, "plant");
        } else {
            return bad_args(prog, "--clock wants wall or plant, got", v);
        }
    }
    if (cuff == 0) {
        return bad_args(prog, "missing --cuff N", NULL);
    }
    if (!bus || !*bus || !stim || !*stim) {
        return bad_args(prog, "missing --bus IF or --stim IF", NULL);
    }
    if (want_other) {
        return exec_other(argv);
    }

    const cuff_desc *d = &CUFF_DESC[cuff - 1];
    static lx_hal lx; /* static: the node's memory is sized up front, nothing on the heap */
    static fw_app app;
    char err[256];
    if (lx_hal_open(&lx, bus, stim, d->node_id, d->module_count, err, sizeof err) != 0) {
        fprintf(stderr, "%s: %s\n", prog, err);
        return 1;
    }
    fw_hal hal;
    lx_hal_bind(&lx, &hal);
    fw_app_init(&app, &hal, (uint8_t)cuff);
    fw_node_set_time_base(&app.node, plant_clock ? FW_TIME_PLANT : FW_TIME_OWN);

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);

    fprintf(stderr, "%s: cuff %ld (node %u, %u modules), %s build, bus %s, stimulus %s, %s clock\n",
            prog, cuff, d->node_id, d->module_count, BUILD_NAME, bus, stim,
            plant_clock ? "plant" : "wall");
    uint64_t last = now_us();
    uint64_t last_plant = 0;
    int plant_started = 0;
    int rc = 0;
    while (!g_stop) {
        struct pollfd pfd[2] = {{lx.cuff_fd, POLLIN, 0}, {lx.stim_fd, POLLIN, 0}};
        if (poll(pfd, 2, STEP_MS) < 0 && errno != EINTR) {
            fprintf(stderr, "%s: poll: %s\n", prog, strerror(errno));
            rc = 1;
            break;
        }
        uint64_t t = now_us();
        uint64_t dt = t - last;
        last = t;
        if (plant_clock) {
            if (lx.stim.plant_time_seen && !plant_started) {
                last_plant = lx.stim.plant_time_us;
                plant_started = 1;
            }
            dt = (plant_started && lx.stim.plant_time_us > last_plant)
                     ? lx.stim.plant_time_us - last_plant
                     : 0u;
            last_plant = plant_started ? lx.stim.plant_time_us : 0u;
        }
        fw_app_step(&app, dt > DT_MAX_US ? DT_MAX_US : (uint32_t)dt);
    }
    const fw_node_counters *c = &app.node.cnt;
    fprintf(stderr,
            "%s: cuff %ld stopping: state %u accepted %u syncs %u wrong_dlc %u bad_crc %u "
            "unknown_id %u repeated %u wrong_seq %u lost %u flood %u tx_fail %u "
            "stim_frames %u stim_bad %u\n",
            prog, cuff, app.node.nmt.state, c->accepted, c->syncs, c->wrong_dlc, c->bad_crc,
            c->unknown_id, c->repeated, c->wrong_seq, c->lost, c->flood, c->tx_fail, lx.stim.frames,
            lx.stim.bad);
    lx_hal_close(&lx);
    return rc;
}
