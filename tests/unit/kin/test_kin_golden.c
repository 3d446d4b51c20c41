/* host/kin against the independent numpy oracle (tests/py/kin/iiwa_oracle.py, itself checked
 * against the DH table): frame poses, COMs, flange Jacobian, g(q) by Jacobian transpose and M(q)
 * by the Jacobian sum formula, at q = 0, three known poses and 24 random configurations. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "host/kin/kin.h"
#include "tests/unit/kin/assert_near.h"
#include "kin_golden.h"

static void test_frames_and_coms(void **state)
{
    (void)state;
    for (uint32_t n = 0; n < KIN_GOLDEN_N; ++n) {
        kin_data d;
        kin_forward(&kin_iiwa7, kin_golden_q[n], &d);
        for (uint32_t f = 0; f < KIN_NFRAME; ++f) {
            for (uint32_t r = 0; r < 3; ++r) {
                assert_near(d.pos_m[f][r], kin_golden_pos[n][f][r], 1e-12);
                for (uint32_t c = 0; c < 3; ++c) {
                    assert_near(d.rot[f][r][c], kin_golden_rot[n][f][r][c], 1e-12);
                }
            }
        }
        for (uint32_t l = 0; l < KIN_NLINK; ++l) {
            for (uint32_t r = 0; r < 3; ++r) {
                assert_near(d.com_m[l][r], kin_golden_com[n][l][r], 1e-12);
            }
        }
    }
}

static void test_flange_jacobian(void **state)
{
    (void)state;
    for (uint32_t n = 0; n < KIN_GOLDEN_N; ++n) {
        kin_data d;
        double J[6][KIN_NJ];
        kin_forward(&kin_iiwa7, kin_golden_q[n], &d);
        kin_jac_flange(&d, J);
        for (uint32_t r = 0; r < 6; ++r) {
            for (uint32_t c = 0; c < KIN_NJ; ++c) {
                assert_near(J[r][c], kin_golden_jflange[n][r][c], 1e-12);
            }
        }
    }
}

static void test_gravity_and_mass(void **state)
{
    (void)state;
    for (uint32_t n = 0; n < KIN_GOLDEN_N; ++n) {
        kin_data d;
        double g[KIN_NJ], M[KIN_NJ][KIN_NJ];
        kin_forward(&kin_iiwa7, kin_golden_q[n], &d);
        kin_gravity(&kin_iiwa7, &d, g);
        kin_mass_matrix(&kin_iiwa7, &d, M);
        for (uint32_t i = 0; i < KIN_NJ; ++i) {
            assert_near(g[i], kin_golden_g[n][i], 1e-10);
            for (uint32_t j = 0; j < KIN_NJ; ++j) {
                assert_near(M[i][j], kin_golden_mass[n][i][j], 1e-12);
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_frames_and_coms),
        cmocka_unit_test(test_flange_jacobian),
        cmocka_unit_test(test_gravity_and_mass),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
