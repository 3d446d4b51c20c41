/* host/perception against numpy (tests/py/kin/gen_perc_golden.py): module poses from the Python
 * cuff loader and the 4x4 link chain, distances of random points to every link's capsule. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "host/perception/perc.h"
#include "perc_golden.h"
#include "tests/unit/kin/assert_near.h"

static void test_module_poses(void **state)
{
    (void)state;
    assert_int_equal(PERC_GOLDEN_NMOD, PERC_NMOD);
    perc_model pm;
    perc_model_init(&pm);
    for (uint32_t n = 0; n < PERC_GOLDEN_NQ; ++n) {
        kin_data d;
        perc_cloud pc;
        kin_forward(&kin_iiwa7, perc_golden_q[n], &d);
        perc_cloud_begin(&pm, &d, &pc);
        for (uint32_t k = 0; k < PERC_NMOD; ++k) {
            for (uint32_t r = 0; r < 3; ++r) {
                assert_near(pc.mod_pos_w[k][r], perc_golden_mod_pos[n][k][r], 1e-12);
                assert_near(pc.mod_dir_w[k][r], perc_golden_mod_dir[n][k][r], 1e-12);
            }
        }
    }
}

static void test_capsule_distances(void **state)
{
    (void)state;
    perc_model pm;
    perc_settings ps;
    perc_model_init(&pm);
    perc_settings_default(&ps);
    for (uint32_t n = 0; n < PERC_GOLDEN_NQ; ++n) {
        kin_data d;
        perc_cloud pc;
        perc_result res;
        kin_forward(&kin_iiwa7, perc_golden_q[n], &d);
        perc_cloud_begin(&pm, &d, &pc);
        for (uint32_t k = 0; k < PERC_GOLDEN_NP; ++k) {
            perc_cloud_add_point(&pc, perc_golden_pts[n][k]);
            for (uint32_t l = 1; l <= KIN_NJ; ++l) {
                perc_link_closest o;
                perc_point_to_link(&pm, &d, l, perc_golden_pts[n][k], NULL, &o);
                assert_near(o.dist_m, perc_golden_dist[n][k][l - 1u], 1e-12);
            }
        }
        perc_closest(&ps, &pm, &d, &pc, &res);
        for (uint32_t l = 1; l <= KIN_NJ; ++l) {
            double best = 1e9;
            for (uint32_t k = 0; k < PERC_GOLDEN_NP; ++k) {
                const double v = perc_golden_dist[n][k][l - 1u];
                best = v < best ? v : best;
            }
            assert_near(res.link[l - 1u].dist_m, best, 1e-12);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_module_poses),
        cmocka_unit_test(test_capsule_distances),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
