/* The generated cuff description headers agree with the paper's cuffs and are self-consistent. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "cuff_geom.h"

static void test_counts_match_paper(void **state)
{
    (void)state;
    assert_int_equal(CUFF_COUNT, 3);
    assert_int_equal(CUFF_DESC[0].module_count, 12);
    assert_int_equal(CUFF_DESC[1].module_count, 12);
    assert_int_equal(CUFF_DESC[2].module_count, 8);
    assert_int_equal(CUFF_MODULES_TOTAL, 32);
    assert_int_equal(CUFF_MODULES_MAX, 12);
}

static void test_node_ids_unique_and_links_valid(void **state)
{
    (void)state;
    for (uint32_t i = 0; i < CUFF_COUNT; i++) {
        assert_int_equal(CUFF_DESC[i].cuff, i + 1);
        assert_in_range(CUFF_DESC[i].link, 1, 7);
        for (uint32_t j = i + 1; j < CUFF_COUNT; j++)
            assert_int_not_equal(CUFF_DESC[i].node_id, CUFF_DESC[j].node_id);
    }
}

static void test_modules_look_outward_from_the_surface(void **state)
{
    (void)state;
    for (uint32_t i = 0; i < CUFF_COUNT; i++) {
        for (uint32_t k = 0; k < CUFF_DESC[i].module_count; k++) {
            const cuff_module_geom *m = &CUFF_GEOM[i].modules[k];
            const double n = sqrt(m->dir[0] * m->dir[0] + m->dir[1] * m->dir[1] +
                                  m->dir[2] * m->dir[2]);
            assert_true(fabs(n - 1.0) < 1e-12);
            const double r = sqrt(m->pos_m[0] * m->pos_m[0] + m->pos_m[1] * m->pos_m[1]);
            assert_true(fabs(r - CUFF_GEOM[i].radius_m) < 1e-12);
            /* radial: direction parallel to the in-plane position */
            assert_true(fabs(m->pos_m[0] * m->dir[1] - m->pos_m[1] * m->dir[0]) < 1e-12);
            assert_true(m->pos_m[0] * m->dir[0] + m->pos_m[1] * m->dir[1] > 0.0);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_counts_match_paper),
        cmocka_unit_test(test_node_ids_unique_and_links_valid),
        cmocka_unit_test(test_modules_look_outward_from_the_surface),
    };
    return cmocka_run_group_tests_name("cuff_desc", tests, NULL, NULL);
}
