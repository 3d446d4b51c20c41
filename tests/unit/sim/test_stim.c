/* Stimulus encoder: frames per proto/stimulus.dbc, unpacked again with the receivers' generated
 * code (build/gen/stimulus_fw.c, the firmware's: every node's STIM_Nn shares node 1's layout). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "sim/sensors/stim_enc.h"
#include "stimulus.h"
#include "stimulus_fw.h"

static sens_model sm;
static sens_data sd;
static stim_enc enc;
static stim_frame fr[STIM_FRAMES_MAX];

/* A sensor model without MuJoCo: the module table as sens_model_init builds it. */
static void modules(void)
{
    memset(&sm, 0, sizeof sm);
    for (uint32_t c = 0; c < CUFF_COUNT; c++)
        for (uint32_t k = 0; k < CUFF_DESC[c].module_count; k++) {
            sm.cuff[sm.n_modules] = CUFF_DESC[c].cuff;
            sm.module[sm.n_modules] = (uint8_t)k;
            sm.n_modules++;
        }
    sens_reset(&sd, 1);
    stim_enc_reset(&enc);
}

static void test_nothing_sampled_no_frames(void **state)
{
    (void)state;
    modules();
    assert_int_equal(stim_enc_frames(&enc, &sd, &sm, 1000, fr), 0);
}

static void test_frames_carry_the_readings(void **state)
{
    (void)state;
    modules();
    const uint32_t last = sm.n_modules - 1u; /* cuff 3, module 7 */
    sd.out[0] = (sens_module_out){.tof_mm = 421,
                                  .tof_status = SENS_TOF_OK,
                                  .tof_new = true,
                                  .cap_counts = 2001234,
                                  .cap_new = true};
    sd.out[5] = (sens_module_out){.tof_status = SENS_TOF_NO_TARGET, .tof_new = true};
    sd.out[13] = (sens_module_out){.tof_status = SENS_TOF_DROPOUT,
                                   .tof_new = true};                            /* lost: no frame */
    sd.out[last] = (sens_module_out){.cap_counts = 30000000u, .cap_new = true}; /* beyond 24 bit */
    const uint32_t n = stim_enc_frames(&enc, &sd, &sm, 123456789012ull, fr);
    assert_int_equal(n, 4); /* time + modules 0, 5, last */

    struct stimulus_fw_stim_time_t t;
    assert_int_equal(fr[0].id, STIMULUS_STIM_TIME_FRAME_ID);
    assert_int_equal(stimulus_fw_stim_time_unpack(&t, fr[0].data, fr[0].len), 0);
    assert_int_equal(t.time, 123456789012ull);

    struct stimulus_fw_stim_n1_t a;
    assert_int_equal(fr[1].id, STIMULUS_STIM_N1_FRAME_ID);
    assert_int_equal(stimulus_fw_stim_n1_unpack(&a, fr[1].data, fr[1].len), 0);
    assert_int_equal(a.module, 0);
    assert_int_equal(a.tof_new, 1);
    assert_int_equal(a.cap_new, 1);
    assert_int_equal(a.tof_status, STIM_TOF_DEV_OK);
    assert_int_equal(a.tof_mm, 421);
    assert_int_equal(a.cap_counts, 2001234);
    assert_int_equal(a.seq, 0);

    assert_int_equal(stimulus_fw_stim_n1_unpack(&a, fr[2].data, fr[2].len), 0);
    assert_int_equal(a.module, 5);
    assert_int_equal(a.tof_status, STIM_TOF_DEV_SIGNAL_FAIL);
    assert_int_equal(a.tof_mm, 0);
    assert_int_equal(a.cap_new, 0);
    assert_int_equal(a.seq, 1); /* per node */

    struct stimulus_fw_stim_n1_t c;
    assert_int_equal(fr[3].id, STIMULUS_STIM_N3_FRAME_ID);
    assert_int_equal(stimulus_fw_stim_n1_unpack(&c, fr[3].data, fr[3].len), 0);
    assert_int_equal(c.module, CUFF_DESC[2].module_count - 1u);
    assert_int_equal(c.tof_new, 0);
    assert_int_equal(c.cap_counts, 16777215u);
    assert_int_equal(c.seq, 0);
    assert_int_equal(enc.clamped, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_nothing_sampled_no_frames),
        cmocka_unit_test(test_frames_carry_the_readings),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
