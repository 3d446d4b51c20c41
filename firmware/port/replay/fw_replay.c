/* fw_replay.c: feed raw sensor readings from stdin through the firmware's ToF and
 * capacitive processing (default configuration) and print the outputs: the harness of the
 * fixed/float equivalence test (tests/py/firmware/test_fixed_float.py). Built twice from
 * this one source: build/bin/fw-replay-fixed and build/bin/fw-replay-float.
 *
 * input, one reading per line:   T <module> <dev_status> <raw_mm>
 *                                C <module> <raw_counts>
 * output, one line per reading:  T <module> <status> <range_mm>
 *                                C <module> <flag> <delta> <strength>
 * A malformed line is reported on stderr with its line number and the exit status is 1.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cuff_desc.h"
#include "firmware/cap/fw_cap.h"
#include "firmware/node/fw_cfg.h"
#include "firmware/tof/fw_tof.h"

static int parse_u(const char *s, unsigned long max, unsigned long *out)
{
    char *end = NULL;
    if (!s || *s == '-') {
        return -1;
    }
    unsigned long v = strtoul(s, &end, 10);
    if (end == s || *end || v > max) {
        return -1;
    }
    *out = v;
    return 0;
}

int main(int argc, char **argv)
{
    (void)argv;
    if (argc != 1) {
        fprintf(stderr, "usage: fw-replay-{fixed,float} < readings  (see the source header)\n");
        return 2;
    }
    static fw_tof tof[CUFF_MODULES_MAX];
    static fw_cap cap[CUFF_MODULES_MAX];
    fw_cfg cfg;
    fw_cfg_defaults(&cfg);
    fw_cap_settings cs = {cfg.cap_on_counts, cfg.cap_off_counts, cfg.cap_debounce,
                          cfg.cap_base_shift};
    for (unsigned m = 0; m < CUFF_MODULES_MAX; m++) {
        fw_tof_init(&tof[m]);
        fw_cap_init(&cap[m]);
    }
    char line[128];
    unsigned long lineno = 0;
    while (fgets(line, sizeof line, stdin)) {
        lineno++;
        char *save = NULL;
        char *kind = strtok_r(line, " \t\n", &save);
        char *a = strtok_r(NULL, " \t\n", &save);
        char *b = strtok_r(NULL, " \t\n", &save);
        char *c = strtok_r(NULL, " \t\n", &save);
        char *extra = strtok_r(NULL, " \t\n", &save);
        unsigned long m, x, y;
        if (kind && !strcmp(kind, "T") && !extra && !parse_u(a, CUFF_MODULES_MAX - 1u, &m) &&
            !parse_u(b, 255u, &x) && !parse_u(c, 65535u, &y)) {
            fw_tof_settings ts = {cfg.tof_offset_mm[m], cfg.tof_min_mm, cfg.tof_max_mm,
                                  cfg.tof_alpha_q8};
            fw_tof_process(&tof[m], &ts, (uint8_t)x, (uint16_t)y);
            printf("T %lu %u %u\n", m, (unsigned)fw_tof_status(&tof[m]),
                   (unsigned)fw_tof_range_mm(&tof[m]));
        } else if (kind && !strcmp(kind, "C") && !c && !parse_u(a, CUFF_MODULES_MAX - 1u, &m) &&
                   !parse_u(b, FW_CAP_COUNTS_MAX, &x)) {
            fw_cap_process(&cap[m], &cs, (uint32_t)x);
            printf("C %lu %u %ld %u\n", m, (unsigned)fw_cap_flag(&cap[m]),
                   (long)cap[m].delta_counts, (unsigned)fw_cap_strength(&cap[m]));
        } else {
            fprintf(stderr,
                    "fw-replay: line %lu: expected 'T module status mm' or 'C module counts'\n",
                    lineno);
            return 1;
        }
    }
    return 0;
}
