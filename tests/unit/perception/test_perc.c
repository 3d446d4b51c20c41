/* host/perception: module poses from the cuff description, readings to points (incl. malformed
 * ones), closest points to the link capsules against brute force, degenerate cases (no points,
 * point on the axis, inside a capsule, behind the sensor), J_c and J_a against finite
 * differences. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>

#include "common/xrng.h"
#include "cuff_geom.h"
#include "host/perception/perc.h"
#include "tests/unit/kin/assert_near.h"

static xrng rng; /* the tests' one stream, seeded in main() */
static double urand(void)
{
    return xrng_uniform(&rng);
}

static void random_q(double q[KIN_NJ])
{
    for (uint32_t j = 0; j < KIN_NJ; ++j)
        q[j] = xrng_range(&rng, kin_iiwa7.q_min_rad[j], kin_iiwa7.q_max_rad[j]);
}

static perc_model pm;
static perc_settings ps;

static int setup(void **state)
{
    (void)state;
    perc_model_init(&pm);
    perc_settings_default(&ps);
    return 0;
}

/* brute-force distance of p to the surface of link's capsule: sample the axis densely */
static double brute_dist(const kin_data *d, uint32_t link, const double p[3])
{
    const perc_capsule *c = &pm.capsule[link - 1u];
    double a[3], b[3], best = INFINITY;
    kin_frame_point(d, link, c->a_m, a);
    kin_frame_point(d, link, c->b_m, b);
    for (uint32_t i = 0; i <= 20000u; ++i) {
        const double t = i / 20000.0;
        double x[3], r[3];
        for (uint32_t k = 0; k < 3; ++k) {
            x[k] = a[k] + t * (b[k] - a[k]);
            r[k] = p[k] - x[k];
        }
        const double n = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        if (n < best) {
            best = n;
        }
    }
    return best - c->radius_m;
}

static void test_module_poses(void **state)
{
    (void)state;
    const double q0[KIN_NJ] = {0};
    kin_data d;
    perc_cloud pc;
    kin_forward(&kin_iiwa7, q0, &d);
    perc_cloud_begin(&pm, &d, &pc);
    /* q = 0: link 3's frame at z = 0.1475 + 0.1925 + 0.2075 = 0.5475; module 0 looks along +x */
    assert_near(pc.mod_pos_w[0][0], 0.08, 1e-12);
    assert_near(pc.mod_pos_w[0][1], 0.0, 1e-12);
    assert_near(pc.mod_pos_w[0][2], 0.5475 + 0.075, 1e-12);
    assert_near(pc.mod_dir_w[0][0], 1.0, 1e-12);
    /* modules 24..31 on link 7 (frame at 1.231 m), one ring at 0.07 */
    assert_near(pc.mod_pos_w[24][2], 1.231 + 0.07, 1e-12);
    assert_int_equal(pm.mod_link[0], 3);
    assert_int_equal(pm.mod_link[12], 5);
    assert_int_equal(pm.mod_link[31], 7);

    for (uint32_t trial = 0; trial < 20; ++trial) {
        double q[KIN_NJ];
        random_q(q);
        kin_forward(&kin_iiwa7, q, &d);
        perc_cloud_begin(&pm, &d, &pc);
        uint32_t k = 0;
        for (uint32_t c = 0; c < CUFF_COUNT; ++c) {
            for (uint32_t i = 0; i < CUFF_DESC[c].module_count; ++i, ++k) {
                double p[3];
                kin_frame_point(&d, CUFF_DESC[c].link, CUFF_GEOM[c].modules[i].pos_m, p);
                for (uint32_t r = 0; r < 3; ++r) {
                    assert_near(pc.mod_pos_w[k][r], p[r], 1e-12);
                }
                const double *v = pc.mod_dir_w[k];
                assert_near(v[0] * v[0] + v[1] * v[1] + v[2] * v[2], 1.0, 1e-12);
                /* every module sits outside its own link's capsule, so its rays start outside */
                assert_true(brute_dist(&d, CUFF_DESC[c].link, p) > 0.005);
            }
        }
    }
}

static void test_readings_to_points(void **state)
{
    (void)state;
    double q[KIN_NJ];
    random_q(q);
    kin_data d;
    perc_cloud pc;
    kin_forward(&kin_iiwa7, q, &d);
    perc_cloud_begin(&pm, &d, &pc);
    perc_reading rd[PERC_NMOD];
    memset(rd, 0, sizeof rd);
    rd[0] = (perc_reading){.tof_range_m = 0.4, .tof_valid = 1};
    rd[1] = (perc_reading){.tof_range_m = 0.4, .tof_valid = 0};  /* firmware: not valid: no point */
    rd[2] = (perc_reading){.tof_range_m = 0.01, .tof_valid = 1}; /* blind zone */
    rd[3] = (perc_reading){.tof_range_m = 1.5, .tof_valid = 1};  /* nothing within 1 m */
    rd[4] = (perc_reading){.tof_range_m = -0.2, .tof_valid = 1}; /* behind the sensor: malformed */
    rd[5] = (perc_reading){.tof_range_m = NAN, .tof_valid = 1};  /* malformed */
    rd[6] = (perc_reading){.tof_range_m = INFINITY, .tof_valid = 1}; /* malformed */
    rd[30] = (perc_reading){
        .tof_range_m = 0.01, .tof_valid = 1, .cap_active = 1}; /* blind, but capacitive */
    const uint32_t bad = perc_cloud_add_readings(&ps, rd, &pc);
    assert_int_equal(bad, 3);
    assert_int_equal(pc.n_bad, 3);
    assert_int_equal(pc.n_blind, 2);
    assert_int_equal(pc.n_no_target, 1);
    assert_int_equal(pc.n_pts, 2);
    assert_int_equal(pc.pt_kind[0], PERC_PT_TOF);
    assert_int_equal(pc.pt_module[0], 0);
    assert_int_equal(pc.pt_kind[1], PERC_PT_CAP);
    assert_int_equal(pc.pt_module[1], 30);
    for (uint32_t r = 0; r < 3; ++r) {
        assert_near(pc.pt_w[0][r], pc.mod_pos_w[0][r] + 0.4 * pc.mod_dir_w[0][r], 1e-12);
        assert_near(pc.pt_w[1][r], pc.mod_pos_w[30][r] + ps.cap_range_m * pc.mod_dir_w[30][r],
                    1e-12);
    }
}

static void test_no_points(void **state)
{
    (void)state;
    double q[KIN_NJ];
    random_q(q);
    kin_data d;
    perc_cloud pc;
    perc_result res;
    perc_reading rd[PERC_NMOD];
    memset(rd, 0, sizeof rd);
    const uint32_t bad = perc_cycle(&ps, &kin_iiwa7, &pm, q, rd, &d, &pc, &res);
    assert_int_equal(bad, 0);
    assert_int_equal(pc.n_pts, 0);
    assert_int_equal(res.nearest_link, 0);
    assert_true(isinf(res.min_dist_m));
    assert_near(res.wsum_m, 0.0, 0.0);
    for (uint32_t i = 0; i < KIN_NJ; ++i) {
        assert_int_equal(res.link[i].valid, 0);
        assert_near(res.ja[i], 0.0, 0.0);
    }
}

static void test_known_distance_q0(void **state)
{
    (void)state;
    const double q0[KIN_NJ] = {0};
    kin_data d;
    perc_cloud pc;
    perc_result res;
    kin_forward(&kin_iiwa7, q0, &d);
    perc_cloud_begin(&pm, &d, &pc);
    /* beside the middle of link 3 (z 0.5475 .. 0.74), 0.3 m off the axis in +x */
    const double p[3] = {0.3, 0.0, 0.64};
    assert_int_equal(perc_cloud_add_point(&pc, p), 0);
    perc_closest(&ps, &pm, &d, &pc, &res);
    assert_int_equal(res.nearest_link, 3);
    const perc_link_closest *l3 = &res.link[2];
    assert_true(l3->valid);
    assert_false(l3->inside);
    assert_near(l3->dist_m, 0.3 - 0.07, 1e-12);
    assert_near(res.min_dist_m, 0.3 - 0.07, 1e-12);
    assert_near(l3->s_hat[0], 1.0, 1e-12);
    assert_near(l3->c_w[0], 0.07, 1e-12);
    assert_near(l3->c_w[2], 0.64, 1e-12);
    /* above the top of link 7's capsule (ends at 1.231 + 0.08): the end cap is the closest part */
    const double top[3] = {0.0, 0.0, 1.5};
    perc_link_closest one;
    perc_point_to_link(&pm, &d, 7, top, NULL, &one);
    assert_near(one.dist_m, 1.5 - 1.311 - 0.05, 1e-12);
    assert_near(one.s_hat[2], 1.0, 1e-12);
    /* a point 0.1 m beyond influence gets no J_a weight */
    perc_cloud_begin(&pm, &d, &pc);
    const double far[3] = {0.07 + ps.influence_m + 0.1, 0.0, 0.64};
    perc_cloud_add_point(&pc, far);
    perc_closest(&ps, &pm, &d, &pc, &res);
    for (uint32_t j = 0; j < KIN_NJ; ++j) {
        assert_near(res.ja[j], 0.0, 0.0);
    }
}

static void test_brute_force_random(void **state)
{
    (void)state;
    for (uint32_t trial = 0; trial < 30; ++trial) {
        double q[KIN_NJ];
        random_q(q);
        kin_data d;
        perc_cloud pc;
        perc_result res;
        kin_forward(&kin_iiwa7, q, &d);
        perc_cloud_begin(&pm, &d, &pc);
        for (uint32_t k = 0; k < 8; ++k) {
            const double p[3] = {1.6 * urand() - 0.8, 1.6 * urand() - 0.8, 1.4 * urand()};
            perc_cloud_add_point(&pc, p);
        }
        perc_closest(&ps, &pm, &d, &pc, &res);
        double global = INFINITY;
        for (uint32_t i = 1; i <= KIN_NJ; ++i) {
            double best = INFINITY;
            for (uint32_t k = 0; k < pc.n_pts; ++k) {
                const double bd = brute_dist(&d, i, pc.pt_w[k]);
                best = bd < best ? bd : best;
            }
            const perc_link_closest *l = &res.link[i - 1u];
            assert_true(l->valid);
            assert_near(l->dist_m, best < 0.0 ? 0.0 : best, 2e-5);
            /* c lies on the surface, s_hat is unit and c + |s| s_hat is the obstacle point */
            assert_near(brute_dist(&d, i, l->c_w), 0.0, 2e-5);
            const double *sh = l->s_hat;
            assert_near(sh[0] * sh[0] + sh[1] * sh[1] + sh[2] * sh[2], 1.0, 1e-12);
            if (!l->inside) {
                for (uint32_t r = 0; r < 3; ++r) {
                    assert_near(l->c_w[r] + l->dist_m * sh[r], pc.pt_w[l->pt][r], 1e-9);
                }
            }
            if (l->dist_m < global) {
                global = l->dist_m;
            }
        }
        assert_near(res.min_dist_m, global, 0.0);
    }
}

static void test_point_on_axis_and_inside(void **state)
{
    (void)state;
    const double q0[KIN_NJ] = {0};
    kin_data d;
    kin_forward(&kin_iiwa7, q0, &d);
    perc_link_closest o;
    /* exactly on link 3's axis: inside, direction from the fallback, perpendicular and unit */
    const double on_axis[3] = {0.0, 0.0, 0.6};
    perc_point_to_link(&pm, &d, 3, on_axis, NULL, &o);
    assert_true(o.inside);
    assert_true(o.on_axis);
    assert_near(o.dist_m, 0.0, 0.0);
    assert_near(o.s_hat[2], 0.0, 1e-12);
    assert_near(o.s_hat[0] * o.s_hat[0] + o.s_hat[1] * o.s_hat[1], 1.0, 1e-12);
    assert_true(isfinite(o.c_w[0]) && isfinite(o.c_w[1]) && isfinite(o.c_w[2]));
    assert_near(sqrt(o.c_w[0] * o.c_w[0] + o.c_w[1] * o.c_w[1]), 0.07, 1e-12);
    /* with the viewing direction of the sensor that saw it, s_hat follows that direction */
    const double view[3] = {0.0, 0.6, 0.8};
    perc_point_to_link(&pm, &d, 3, on_axis, view, &o);
    assert_true(o.on_axis);
    assert_near(o.s_hat[1], 1.0, 1e-12);
    /* exactly at an end point of the axis (the A4 joint): same rule */
    const double at_end[3] = {0.0, 0.0, 0.74};
    perc_point_to_link(&pm, &d, 3, at_end, NULL, &o);
    assert_true(o.on_axis && o.inside);
    /* inside but off axis: |s| = 0, s_hat from the axis towards the point, c on the surface */
    const double in[3] = {0.0, -0.03, 0.6};
    perc_point_to_link(&pm, &d, 3, in, NULL, &o);
    assert_true(o.inside);
    assert_false(o.on_axis);
    assert_near(o.dist_m, 0.0, 0.0);
    assert_near(o.s_hat[1], -1.0, 1e-12);
    assert_near(o.c_w[1], -0.07, 1e-12);
    /* in a cloud, inside points are counted and the deepest wins for the link */
    perc_cloud pc;
    perc_result res;
    perc_cloud_begin(&pm, &d, &pc);
    perc_cloud_add_point(&pc, in);
    perc_cloud_add_point(&pc, on_axis);
    perc_closest(&ps, &pm, &d, &pc, &res);
    assert_int_equal(res.n_inside, 2);
    assert_int_equal(res.link[2].pt, 1);
    assert_true(res.link[2].on_axis);
    /* J_a of an inside point still points outwards: beside link 3 in +x, 0.03 m off the axis,
     * only A2 can move link 3 along x, and J_a says lowering q2 (tilting to -x) adds distance */
    perc_cloud_begin(&pm, &d, &pc);
    const double in_x[3] = {0.03, 0.0, 0.6};
    perc_cloud_add_point(&pc, in_x);
    perc_closest(&ps, &pm, &d, &pc, &res);
    assert_int_equal(res.n_inside, 1);
    assert_near(res.ja[1], -(0.6 - 0.34), 1e-12);
    assert_near(res.ja[0], 0.0, 1e-12);
    assert_near(res.ja[2], 0.0, 1e-12);
}

static void test_cloud_full_and_bad_external(void **state)
{
    (void)state;
    const double q0[KIN_NJ] = {0};
    kin_data d;
    perc_cloud pc;
    kin_forward(&kin_iiwa7, q0, &d);
    perc_cloud_begin(&pm, &d, &pc);
    const double p[3] = {1.0, 0.0, 0.5};
    for (uint32_t k = 0; k < PERC_NPTS; ++k) {
        assert_int_equal(perc_cloud_add_point(&pc, p), 0);
    }
    assert_int_equal(perc_cloud_add_point(&pc, p), -1);
    assert_int_equal(pc.n_full, 1);
    const double nan_p[3] = {NAN, 0.0, 0.0};
    assert_int_equal(perc_cloud_add_point(&pc, nan_p), -1);
    assert_int_equal(pc.n_bad, 1);
}

/* d|s|/dq = -s_hat^T J_c (point fixed in the world) and J_c = d c / dq for c fixed on the link */
static void test_jc_and_distance_gradient(void **state)
{
    (void)state;
    const double h = 1e-6;
    for (uint32_t trial = 0; trial < 40; ++trial) {
        double q[KIN_NJ];
        random_q(q);
        kin_data d;
        kin_forward(&kin_iiwa7, q, &d);
        const uint32_t link = 1u + xrng_below(&rng, 7u);
        /* a point 0.05 .. 0.35 m from the link's axis middle, in a random direction */
        double mid_l[3], mid[3], dir[3] = {urand() - 0.5, urand() - 0.5, urand() - 0.5};
        for (uint32_t r = 0; r < 3; ++r) {
            mid_l[r] = 0.5 * (pm.capsule[link - 1u].a_m[r] + pm.capsule[link - 1u].b_m[r]);
        }
        kin_frame_point(&d, link, mid_l, mid);
        const double nd = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
        const double range = pm.capsule[link - 1u].radius_m + 0.05 + 0.3 * urand();
        double p[3];
        for (uint32_t r = 0; r < 3; ++r) {
            p[r] = mid[r] + range * dir[r] / nd;
        }
        perc_link_closest o;
        perc_point_to_link(&pm, &d, link, p, NULL, &o);
        double c_loc[3], rc[3];
        for (uint32_t r = 0; r < 3; ++r) {
            rc[r] = o.c_w[r] - d.pos_m[link][r];
        }
        for (uint32_t r = 0; r < 3; ++r) { /* R^T (c - p_link) */
            c_loc[r] = d.rot[link][0][r] * rc[0] + d.rot[link][1][r] * rc[1] +
                       d.rot[link][2][r] * rc[2];
        }
        for (uint32_t j = 0; j < KIN_NJ; ++j) {
            double qp[KIN_NJ], qm[KIN_NJ];
            memcpy(qp, q, sizeof qp);
            memcpy(qm, q, sizeof qm);
            qp[j] += h;
            qm[j] -= h;
            kin_data dp, dm;
            kin_forward(&kin_iiwa7, qp, &dp);
            kin_forward(&kin_iiwa7, qm, &dm);
            perc_link_closest op, om;
            perc_point_to_link(&pm, &dp, link, p, NULL, &op);
            perc_point_to_link(&pm, &dm, link, p, NULL, &om);
            double grad = 0.0;
            double cp[3], cm[3];
            kin_frame_point(&dp, link, c_loc, cp);
            kin_frame_point(&dm, link, c_loc, cm);
            for (uint32_t r = 0; r < 3; ++r) {
                grad += o.s_hat[r] * o.jc[r][j];
                assert_near(o.jc[r][j], (cp[r] - cm[r]) / (2 * h), 1e-8);
            }
            assert_near(-grad, (op.dist_m - om.dist_m) / (2 * h), 1e-7);
        }
    }
}

/* J_a = d(sum_k w_k |s_k|)/dq with the weights held at their values at q */
static double wsum_frozen(const kin_data *d, const perc_cloud *pc, const double w[PERC_NPTS])
{
    double sum = 0.0;
    for (uint32_t k = 0; k < pc->n_pts; ++k) {
        double best = INFINITY;
        for (uint32_t i = 1; i <= KIN_NJ; ++i) {
            perc_link_closest o;
            perc_point_to_link(&pm, d, i, pc->pt_w[k], NULL, &o);
            best = o.dist_m < best ? o.dist_m : best;
        }
        sum += w[k] * best;
    }
    return sum;
}

static void test_ja_vs_finite_differences(void **state)
{
    (void)state;
    const double h = 1e-6;
    uint32_t checked = 0;
    for (uint32_t trial = 0; trial < 30; ++trial) {
        double q[KIN_NJ];
        random_q(q);
        kin_data d;
        perc_cloud pc;
        perc_result res;
        perc_reading rd[PERC_NMOD];
        memset(rd, 0, sizeof rd);
        /* real sensor points: ToF hits at 0.05 .. 0.3 m and a few capacitive detections */
        for (uint32_t k = 0; k < PERC_NMOD; ++k) {
            rd[k].tof_valid = urand() < 0.5;
            rd[k].tof_range_m = 0.05 + 0.25 * urand();
            rd[k].cap_active = urand() < 0.1;
        }
        perc_cycle(&ps, &kin_iiwa7, &pm, q, rd, &d, &pc, &res);
        if (res.n_inside != 0u || pc.n_pts == 0u) {
            continue; /* gradient of the clamp is not a finite-difference question */
        }
        double w[PERC_NPTS];
        double wsum = 0.0;
        for (uint32_t k = 0; k < pc.n_pts; ++k) {
            double best = INFINITY;
            for (uint32_t i = 1; i <= KIN_NJ; ++i) {
                perc_link_closest o;
                perc_point_to_link(&pm, &d, i, pc.pt_w[k], NULL, &o);
                best = o.dist_m < best ? o.dist_m : best;
            }
            w[k] = best < ps.influence_m ? 1.0 - best / ps.influence_m : 0.0;
            wsum += w[k] * best;
        }
        assert_near(res.wsum_m, wsum, 1e-12);
        for (uint32_t j = 0; j < KIN_NJ; ++j) {
            double qp[KIN_NJ], qm[KIN_NJ];
            memcpy(qp, q, sizeof qp);
            memcpy(qm, q, sizeof qm);
            qp[j] += h;
            qm[j] -= h;
            kin_data dp, dm;
            kin_forward(&kin_iiwa7, qp, &dp);
            kin_forward(&kin_iiwa7, qm, &dm);
            const double num = (wsum_frozen(&dp, &pc, w) - wsum_frozen(&dm, &pc, w)) / (2 * h);
            assert_near(res.ja[j], num, 1e-6);
        }
        ++checked;
    }
    assert_true(checked >= 10u);
}

int main(void)
{
    xrng_seed(&rng, 1, 0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_module_poses),
        cmocka_unit_test(test_readings_to_points),
        cmocka_unit_test(test_no_points),
        cmocka_unit_test(test_known_distance_q0),
        cmocka_unit_test(test_brute_force_random),
        cmocka_unit_test(test_point_on_axis_and_inside),
        cmocka_unit_test(test_cloud_full_and_bad_external),
        cmocka_unit_test(test_jc_and_distance_gradient),
        cmocka_unit_test(test_ja_vs_finite_differences),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
