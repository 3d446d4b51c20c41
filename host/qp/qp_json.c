/* JSON <-> qp_problem / qp_result with cJSON (Debian libcjson-dev). Tool-side code: it
 * allocates (cJSON does), so it is never used inside the control cycle. */
#include "host/qp/qp_json.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static bool fail(char *err, size_t len, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, len, fmt, ap);
    va_end(ap);
    return false;
}

/* Reads a JSON array of exactly `want` numbers (want < 0: any length up to cap) into out.
 * null entries become `null_value` when allow_null, else are an error. */
static bool read_vec(const cJSON *a, const char *name, int32_t want, int32_t cap, double *out,
                     int32_t *len, bool allow_null, double null_value, char *err, size_t el)
{
    if (!cJSON_IsArray(a)) return fail(err, el, "%s must be an array of numbers", name);
    int32_t k = (int32_t)cJSON_GetArraySize(a);
    if (want >= 0 && k != want) return fail(err, el, "%s has %d entries, want %d", name, k, want);
    if (k > cap) return fail(err, el, "%s has %d entries, more than the limit %d", name, k, cap);
    int32_t i = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, a)
    {
        if (cJSON_IsNull(e) && allow_null) {
            out[i] = null_value;
        } else if (cJSON_IsNumber(e)) {
            out[i] = e->valuedouble;
            if (!isfinite(out[i])) return fail(err, el, "%s[%d] is not finite", name, i);
        } else {
            return fail(err, el, "%s[%d] is not a number%s", name, i, allow_null ? " or null" : "");
        }
        ++i;
    }
    if (len) *len = k;
    return true;
}

bool qp_json_parse(const char *line, qp_problem *p, char *err, size_t el)
{
    memset(p, 0, sizeof(*p));
    const char *endp = NULL;
    cJSON *root = cJSON_ParseWithOpts(line, &endp, 1);
    if (!root) {
        const char *at = cJSON_GetErrorPtr();
        long off = (at && at >= line) ? (long)(at - line) : -1;
        return fail(err, el, "bad JSON near character %ld", off);
    }
    bool ok = false;
    if (!cJSON_IsObject(root)) {
        fail(err, el, "a problem must be a JSON object");
        goto out;
    }
    const cJSON *H = cJSON_GetObjectItemCaseSensitive(root, "H");
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(root, "f");
    const cJSON *A = cJSON_GetObjectItemCaseSensitive(root, "A");
    const cJSON *b = cJSON_GetObjectItemCaseSensitive(root, "b");
    const cJSON *lb = cJSON_GetObjectItemCaseSensitive(root, "lb");
    const cJSON *ub = cJSON_GetObjectItemCaseSensitive(root, "ub");
    const cJSON *it;
    cJSON_ArrayForEach(it, root)
    {
        const char *k = it->string;
        if (strcmp(k, "H") && strcmp(k, "f") && strcmp(k, "A") && strcmp(k, "b") &&
            strcmp(k, "lb") && strcmp(k, "ub")) {
            fail(err, el, "unknown key \"%s\"", k);
            goto out;
        }
    }
    if (!H) {
        fail(err, el, "missing H");
        goto out;
    }
    if (!f) {
        fail(err, el, "missing f");
        goto out;
    }
    if (!cJSON_IsArray(H)) {
        fail(err, el, "H must be an array of rows");
        goto out;
    }
    int32_t n = (int32_t)cJSON_GetArraySize(H);
    if (n < 1) {
        fail(err, el, "H is empty");
        goto out;
    }
    if (n > QP_N_MAX) {
        fail(err, el, "H has %d rows, more than the limit n <= %d", n, QP_N_MAX);
        goto out;
    }
    p->n = n;
    int32_t i = 0;
    char name[32];
    cJSON_ArrayForEach(it, H)
    {
        snprintf(name, sizeof name, "H row %d", i);
        if (!read_vec(it, name, n, QP_N_MAX, p->H[i], NULL, false, 0.0, err, el)) goto out;
        ++i;
    }
    for (i = 0; i < n; ++i)
        for (int32_t j = 0; j < i; ++j) {
            double a = p->H[i][j], c = p->H[j][i];
            if (fabs(a - c) > 1e-9 * fmax(1.0, fmax(fabs(a), fabs(c)))) {
                fail(err, el, "H is not symmetric: H[%d][%d] = %g but H[%d][%d] = %g", i, j, a, j,
                     i, c);
                goto out;
            }
        }
    if (!read_vec(f, "f", n, QP_N_MAX, p->f, NULL, false, 0.0, err, el)) goto out;
    if ((A == NULL) != (b == NULL)) {
        fail(err, el, A ? "A given without b" : "b given without A");
        goto out;
    }
    if (A) {
        if (!cJSON_IsArray(A)) {
            fail(err, el, "A must be an array of rows");
            goto out;
        }
        int32_t m = (int32_t)cJSON_GetArraySize(A);
        if (m > QP_M_MAX) {
            fail(err, el, "A has %d rows, more than the limit m <= %d", m, QP_M_MAX);
            goto out;
        }
        p->m = m;
        i = 0;
        cJSON_ArrayForEach(it, A)
        {
            snprintf(name, sizeof name, "A row %d", i);
            if (!read_vec(it, name, n, QP_N_MAX, p->A[i], NULL, false, 0.0, err, el)) goto out;
            ++i;
        }
        if (!read_vec(b, "b", m, QP_M_MAX, p->b, NULL, false, 0.0, err, el)) goto out;
    }
    for (i = 0; i < n; ++i) {
        p->lb[i] = -INFINITY;
        p->ub[i] = INFINITY;
    }
    if (lb && !read_vec(lb, "lb", n, QP_N_MAX, p->lb, NULL, true, -INFINITY, err, el)) goto out;
    if (ub && !read_vec(ub, "ub", n, QP_N_MAX, p->ub, NULL, true, INFINITY, err, el)) goto out;
    ok = true;
out:
    cJSON_Delete(root);
    return ok;
}

static bool print_into(cJSON *o, char *out, size_t len)
{
    bool ok = o && cJSON_PrintPreallocated(o, out, (int)len, 0);
    cJSON_Delete(o);
    return ok;
}

/* cJSON prints 15 digits and accepts that when it is within an epsilon of the value; we
 * want the double back exactly, so print the shortest of %.15g/%.16g/%.17g that round-trips. */
static cJSON *exact_number(double v)
{
    char buf[40];
    for (int prec = 15; prec <= 17; ++prec) {
        snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (strtod(buf, NULL) == v) break;
    }
    return cJSON_CreateRaw(buf);
}

static cJSON *number_array(const double *v, int32_t n, bool inf_as_null)
{
    cJSON *a = cJSON_CreateArray();
    for (int32_t i = 0; a && i < n; ++i)
        cJSON_AddItemToArray(a, (inf_as_null && isinf(v[i])) ? cJSON_CreateNull()
                                                             : exact_number(v[i]));
    return a;
}

bool qp_json_result(const qp_problem *p, const qp_result *r, char *out, size_t len)
{
    cJSON *o = cJSON_CreateObject();
    if (!o) return false;
    cJSON_AddStringToObject(o, "status", qp_status_name(r->status));
    cJSON *x = cJSON_AddArrayToObject(o, "x");
    for (int32_t i = 0; x && i < p->n; ++i) cJSON_AddItemToArray(x, exact_number(r->x[i]));
    cJSON_AddNumberToObject(o, "iterations", r->iterations);
    return print_into(o, out, len);
}

bool qp_json_problem(const qp_problem *p, char *out, size_t len)
{
    cJSON *o = cJSON_CreateObject();
    if (!o) return false;
    cJSON *H = cJSON_AddArrayToObject(o, "H");
    for (int32_t i = 0; H && i < p->n; ++i) {
        double row[QP_N_MAX];
        for (int32_t j = 0; j < p->n; ++j) row[j] = i >= j ? p->H[i][j] : p->H[j][i];
        cJSON_AddItemToArray(H, number_array(row, p->n, false));
    }
    cJSON_AddItemToObject(o, "f", number_array(p->f, p->n, false));
    if (p->m > 0) {
        cJSON *A = cJSON_AddArrayToObject(o, "A");
        for (int32_t i = 0; A && i < p->m; ++i)
            cJSON_AddItemToArray(A, number_array(p->A[i], p->n, false));
        cJSON_AddItemToObject(o, "b", number_array(p->b, p->m, false));
    }
    cJSON_AddItemToObject(o, "lb", number_array(p->lb, p->n, true));
    cJSON_AddItemToObject(o, "ub", number_array(p->ub, p->n, true));
    return print_into(o, out, len);
}

bool qp_json_error(const char *msg, char *out, size_t len)
{
    cJSON *o = cJSON_CreateObject();
    if (!o) return false;
    cJSON_AddStringToObject(o, "error", msg);
    return print_into(o, out, len);
}
