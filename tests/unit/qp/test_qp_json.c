/* Unit tests of the qp-solve line format: every kind of malformed line is named. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "common/xrng.h"
#include "host/qp/qp_json.h"

static qp_problem P;
static char err[256];

static void expect_error(const char *line, const char *fragment)
{
    err[0] = '\0';
    assert_false(qp_json_parse(line, &P, err, sizeof err));
    if (!strstr(err, fragment)) fail_msg("line %s: error '%s' lacks '%s'", line, err, fragment);
}

static void test_full_problem(void **st)
{
    (void)st;
    assert_true(qp_json_parse("{\"H\":[[2,1],[1,3]],\"f\":[1,-1],\"A\":[[1,1],[0.5,-2]],"
                              "\"b\":[1,2],\"lb\":[-1,null],\"ub\":[null,4]}",
                              &P, err, sizeof err));
    assert_int_equal(P.n, 2);
    assert_int_equal(P.m, 2);
    assert_true(P.H[0][1] == 1.0 && P.H[1][1] == 3.0);
    assert_true(P.f[1] == -1.0);
    assert_true(P.A[1][0] == 0.5 && P.A[1][1] == -2.0 && P.b[1] == 2.0);
    assert_true(P.lb[0] == -1.0 && P.lb[1] == -INFINITY);
    assert_true(P.ub[0] == INFINITY && P.ub[1] == 4.0);
}

static void test_optional_parts(void **st)
{
    (void)st;
    assert_true(qp_json_parse("{\"H\":[[1]],\"f\":[0]}", &P, err, sizeof err));
    assert_int_equal(P.m, 0);
    assert_true(P.lb[0] == -INFINITY && P.ub[0] == INFINITY);
    assert_true(qp_json_parse("{\"H\":[[1]],\"f\":[0],\"A\":[],\"b\":[]}", &P, err, sizeof err));
    assert_int_equal(P.m, 0);
}

static void test_malformed(void **st)
{
    (void)st;
    expect_error("{\"H\":[[1]],\"f\":[0]", "bad JSON");
    expect_error("not json", "bad JSON");
    expect_error("[1,2]", "JSON object");
    expect_error("{\"f\":[0]}", "missing H");
    expect_error("{\"H\":[[1]]}", "missing f");
    expect_error("{\"H\":[[1,0],[0,1]],\"f\":[0]}", "f has 1 entries, want 2");
    expect_error("{\"H\":[[1,0],[0]],\"f\":[0,0]}", "H row 1 has 1 entries, want 2");
    expect_error("{\"H\":[[1,2],[0,1]],\"f\":[0,0]}", "not symmetric");
    expect_error("{\"H\":[[1]],\"f\":[\"a\"]}", "f[0] is not a number");
    expect_error("{\"H\":[[1]],\"f\":[0],\"A\":[[1]]}", "A given without b");
    expect_error("{\"H\":[[1]],\"f\":[0],\"b\":[1]}", "b given without A");
    expect_error("{\"H\":[[1]],\"f\":[0],\"A\":[[1,2]],\"b\":[1]}",
                 "A row 0 has 2 entries, want 1");
    expect_error("{\"H\":[[1]],\"f\":[0],\"A\":[[1]],\"b\":[1,2]}", "b has 2 entries, want 1");
    expect_error("{\"H\":[[1]],\"f\":[0],\"lb\":[0,0]}", "lb has 2 entries");
    expect_error("{\"H\":[[1]],\"f\":[null]}", "f[0] is not a number");
    expect_error("{\"H\":[],\"f\":[]}", "H is empty");
    expect_error("{\"H\":[[1]],\"f\":[0],\"c\":1}", "unknown key \"c\"");
    expect_error("{\"H\":[[1]],\"f\":[1e999]}", "f[0] is not finite");
    /* limits: n <= 16, m <= 64 */
    char big[4096];
    size_t o = 0;
    o += (size_t)snprintf(big + o, sizeof big - o, "{\"H\":[");
    for (int i = 0; i < 17; ++i)
        o += (size_t)snprintf(big + o, sizeof big - o, "%s[1]", i ? "," : "");
    snprintf(big + o, sizeof big - o, "],\"f\":[0]}");
    expect_error(big, "more than the limit n <= 16");
    o = 0;
    o += (size_t)snprintf(big + o, sizeof big - o, "{\"H\":[[1]],\"f\":[0],\"A\":[");
    for (int i = 0; i < 65; ++i)
        o += (size_t)snprintf(big + o, sizeof big - o, "%s[1]", i ? "," : "");
    snprintf(big + o, sizeof big - o, "],\"b\":[0]}");
    expect_error(big, "more than the limit m <= 64");
}

static void test_result_line(void **st)
{
    (void)st;
    assert_true(qp_json_parse("{\"H\":[[1,0],[0,1]],\"f\":[-1,-0.1]}", &P, err, sizeof err));
    qp_result r;
    memset(&r, 0, sizeof r);
    r.status = QP_INFEASIBLE;
    r.x[0] = 0.1;
    r.x[1] = -2.5;
    r.iterations = 7;
    char out[512];
    assert_true(qp_json_result(&P, &r, out, sizeof out));
    assert_string_equal(out, "{\"status\":\"infeasible\",\"x\":[0.1,-2.5],\"iterations\":7}");
    assert_true(qp_json_error("H is not positive definite", out, sizeof out));
    assert_string_equal(out, "{\"error\":\"H is not positive definite\"}");
    assert_false(qp_json_result(&P, &r, out, 10));
}

static void test_problem_round_trip(void **st)
{
    (void)st;
    const char *line = "{\"H\":[[2,1],[1,3]],\"f\":[0.1,-1],\"A\":[[1,1]],\"b\":[1],"
                       "\"lb\":[-1,null],\"ub\":[null,0.30000000000000004]}";
    assert_true(qp_json_parse(line, &P, err, sizeof err));
    char out[1024];
    assert_true(qp_json_problem(&P, out, sizeof out));
    assert_string_equal(out, line);
    qp_problem q;
    assert_true(qp_json_parse(out, &q, err, sizeof err));
    assert_memory_equal(&q, &P, sizeof q);
}

static void test_mutated_lines(void **st)
{
    (void)st;
    /* 20000 random edits of a good line, under ASan/UBSan: each one either parses into a
     * problem the solver accepts or not, or fails with a message; nothing crashes */
    static const char good[] = "{\"H\":[[2,1],[1,3]],\"f\":[1,-1],\"A\":[[1,1],[0.5,-2]],"
                               "\"b\":[1,2],\"lb\":[-1,null],\"ub\":[null,4]}";
    static const char alphabet[] = "[]{},:\"0123456789.-eEnul ";
    xrng g;
    xrng_seed(&g, 1, 0);
    int32_t n_ok = 0, n_err = 0;
    for (int32_t t = 0; t < 20000; ++t) {
        char line[256];
        size_t len = sizeof good - 1;
        memcpy(line, good, len + 1);
        int32_t edits = 1 + (int32_t)(t % 4);
        for (int32_t e = 0; e < edits; ++e) {
            const uint64_t x = xrng_next(&g);
            size_t k = (size_t)(x % len);
            char c = alphabet[(x >> 20) % (sizeof alphabet - 1)];
            switch ((x >> 40) % 3) {
            case 0:
                memmove(line + k, line + k + 1, len - k);
                --len;
                break;
            case 1:
                if (len + 2 < sizeof line) {
                    memmove(line + k + 1, line + k, len - k + 1);
                    line[k] = c;
                    ++len;
                }
                break;
            default: line[k] = c; break;
            }
        }
        err[0] = '\0';
        if (qp_json_parse(line, &P, err, sizeof err)) {
            static qp_settings s;
            static qp_workspace w;
            static qp_result r;
            qp_settings_default(&s);
            qp_workspace_init(&w);
            qp_status q = qp_solve(&P, &s, &w, &r);
            assert_true(q >= QP_OPTIMAL && q <= QP_INVALID);
            ++n_ok;
        } else {
            assert_true(strlen(err) > 5);
            ++n_err;
        }
    }
    assert_true(n_ok > 100 && n_err > 10000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_full_problem),       cmocka_unit_test(test_optional_parts),
        cmocka_unit_test(test_malformed),          cmocka_unit_test(test_result_line),
        cmocka_unit_test(test_problem_round_trip), cmocka_unit_test(test_mutated_lines),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
