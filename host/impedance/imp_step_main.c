/* imp-step: runs the impedance controller (host/impedance/imp.h) on scripted inputs, for oracle
 * tests, plots and telemetry replays. One JSON object per input line:
 *
 *   {"settings": {...},             optional overrides of the defaults (keys below)
 *    "steps": [ {"q":[7], "qd":[7], "q_des":[7], "qd_des":[7], "g":[7],   (default zeros)
 *                "M":[[7 x 7]],                                            (required)
 *                "dist":[7],        per link 1..7, m; null = no obstacle    (default all null)
 *                "dt_us": 1000,     cycle time                               (default 1000)
 *                "mode": "..."}     switch mode before this step            (optional)
 *              , ... ]}
 *
 * settings keys: mode ("variable" | "constant_high" | "constant_low"), k_high, k_low (Nm/rad),
 * d_far, d_near (m), k_rise, k_fall (Nm/rad/s), zeta, armature ([7], kg m^2),
 * damping ("diag" | "modal"), tank_on (bool),
 * t_max, t_min, t_init (J), refund (bool).
 *
 * Prints one line per input line: {"steps":[{"status","tau","k","k_target","d","tank","tank_x",
 * "spring","dk_work","diss","heat","refused"}...],"n_refused":[7],"n_bad_dist","n_bad_input",
 * "n_damp_fallback"}. A malformed line prints {"error":"line N: ..."} naming the problem and the
 * tool goes on; the exit status is 1 if any line was malformed, 2 on bad usage.
 *
 *   imp-step [FILE]      (no FILE or "-": standard input)
 */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "host/impedance/imp.h"

#define N         IMP_NJ
#define MAX_STEPS 1000000

typedef struct {
    char msg[256];
} step_error;

static bool fail(step_error *e, const char *fmt, const char *a, const char *b)
{
    snprintf(e->msg, sizeof e->msg, fmt, a, b);
    return false;
}

static bool get_num(const cJSON *it, const char *key, double *out, step_error *e)
{
    if (!cJSON_IsNumber(it)) return fail(e, "%s%s: want a number", key, "");
    *out = it->valuedouble;
    return true;
}

static bool get_bool(const cJSON *it, const char *key, bool *out, step_error *e)
{
    if (!cJSON_IsBool(it)) return fail(e, "%s%s: want true or false", key, "");
    *out = cJSON_IsTrue(it);
    return true;
}

static bool parse_mode(const cJSON *it, const char *key, imp_mode *out, step_error *e)
{
    const char *s = cJSON_GetStringValue(it);
    if (s && !strcmp(s, "variable"))
        *out = IMP_MODE_VARIABLE;
    else if (s && !strcmp(s, "constant_high"))
        *out = IMP_MODE_CONSTANT_HIGH;
    else if (s && !strcmp(s, "constant_low"))
        *out = IMP_MODE_CONSTANT_LOW;
    else
        return fail(e, "%s%s: want \"variable\", \"constant_high\" or \"constant_low\"", key, "");
    return true;
}

static bool get_vec(const cJSON *it, const char *key, double out[N], bool allow_null,
                    step_error *e);

static bool parse_settings(const cJSON *obj, imp_settings *s, step_error *e)
{
    if (!cJSON_IsObject(obj)) return fail(e, "settings: want an object%s%s", "", "");
    const cJSON *it;
    cJSON_ArrayForEach(it, obj)
    {
        const char *k = it->string;
        bool ok;
        if (!strcmp(k, "mode"))
            ok = parse_mode(it, "settings.mode", &s->mode, e);
        else if (!strcmp(k, "k_high"))
            ok = get_num(it, "settings.k_high", &s->kmap.k_high_nm_rad, e);
        else if (!strcmp(k, "k_low"))
            ok = get_num(it, "settings.k_low", &s->kmap.k_low_nm_rad, e);
        else if (!strcmp(k, "d_far"))
            ok = get_num(it, "settings.d_far", &s->kmap.d_far_m, e);
        else if (!strcmp(k, "d_near"))
            ok = get_num(it, "settings.d_near", &s->kmap.d_near_m, e);
        else if (!strcmp(k, "k_rise"))
            ok = get_num(it, "settings.k_rise", &s->k_rise_nm_rad_s, e);
        else if (!strcmp(k, "k_fall"))
            ok = get_num(it, "settings.k_fall", &s->k_fall_nm_rad_s, e);
        else if (!strcmp(k, "zeta"))
            ok = get_num(it, "settings.zeta", &s->zeta, e);
        else if (!strcmp(k, "t_max"))
            ok = get_num(it, "settings.t_max", &s->tank.t_max_j, e);
        else if (!strcmp(k, "t_min"))
            ok = get_num(it, "settings.t_min", &s->tank.t_min_j, e);
        else if (!strcmp(k, "t_init"))
            ok = get_num(it, "settings.t_init", &s->tank.t_init_j, e);
        else if (!strcmp(k, "tank_on"))
            ok = get_bool(it, "settings.tank_on", &s->tank_on, e);
        else if (!strcmp(k, "refund"))
            ok = get_bool(it, "settings.refund", &s->tank.refund, e);
        else if (!strcmp(k, "armature"))
            ok = get_vec(it, "settings.armature", s->armature_kgm2, false, e);
        else if (!strcmp(k, "damping")) {
            const char *v = cJSON_GetStringValue(it);
            ok = true;
            if (v && !strcmp(v, "diag"))
                s->damping = IMP_DAMP_DIAG;
            else if (v && !strcmp(v, "modal"))
                s->damping = IMP_DAMP_MODAL;
            else
                ok = fail(e, "settings.damping: want \"diag\" or \"modal\"%s%s", "", "");
        } else
            ok = fail(e, "settings: unknown key '%s'%s", k, "");
        if (!ok) return false;
    }
    return true;
}

/* A vector of 7 numbers; with allow_null, null entries become +INFINITY. */
static bool get_vec(const cJSON *it, const char *key, double out[N], bool allow_null, step_error *e)
{
    if (!cJSON_IsArray(it) || cJSON_GetArraySize(it) != N)
        return fail(e, "%s: want an array of 7 numbers%s", key, "");
    int i = 0;
    const cJSON *x;
    cJSON_ArrayForEach(x, it)
    {
        if (allow_null && cJSON_IsNull(x))
            out[i] = INFINITY;
        else if (cJSON_IsNumber(x))
            out[i] = x->valuedouble;
        else
            return fail(e, allow_null ? "%s: want numbers or null%s" : "%s: want numbers%s", key,
                        "");
        ++i;
    }
    return true;
}

static bool parse_step(const cJSON *obj, const char *where, imp_in *in, uint32_t *dt_us,
                       bool *has_mode, imp_mode *mode, step_error *e)
{
    char key[96];
    if (!cJSON_IsObject(obj)) return fail(e, "%s: want an object%s", where, "");
    memset(in, 0, sizeof *in);
    for (int i = 0; i < N; ++i) in->dist_link_m[i] = INFINITY;
    *dt_us = 1000u;
    *has_mode = false;
    bool have_m = false;
    const cJSON *it;
    cJSON_ArrayForEach(it, obj)
    {
        const char *k = it->string;
        snprintf(key, sizeof key, "%s.%s", where, k);
        bool ok = true;
        if (!strcmp(k, "q"))
            ok = get_vec(it, key, in->q_rad, false, e);
        else if (!strcmp(k, "qd"))
            ok = get_vec(it, key, in->qd_rad_s, false, e);
        else if (!strcmp(k, "q_des"))
            ok = get_vec(it, key, in->q_des_rad, false, e);
        else if (!strcmp(k, "qd_des"))
            ok = get_vec(it, key, in->qd_des_rad_s, false, e);
        else if (!strcmp(k, "g"))
            ok = get_vec(it, key, in->g_nm, false, e);
        else if (!strcmp(k, "dist"))
            ok = get_vec(it, key, in->dist_link_m, true, e);
        else if (!strcmp(k, "mode")) {
            ok = parse_mode(it, key, mode, e);
            *has_mode = true;
        } else if (!strcmp(k, "dt_us")) {
            double v = 0;
            ok = get_num(it, key, &v, e);
            if (ok && !(v >= 1.0 && v <= 1e6 && v == floor(v)))
                ok = fail(e, "%s: want an integer 1..1000000%s", key, "");
            if (ok) *dt_us = (uint32_t)v;
        } else if (!strcmp(k, "M")) {
            if (!cJSON_IsArray(it) || cJSON_GetArraySize(it) != N)
                return fail(e, "%s: want 7 rows of 7 numbers%s", key, "");
            int r = 0;
            const cJSON *row;
            cJSON_ArrayForEach(row, it)
            {
                char rk[112];
                snprintf(rk, sizeof rk, "%s[%d]", key, r);
                if (!get_vec(row, rk, &in->m_kgm2[r * N], false, e)) return false;
                ++r;
            }
            have_m = true;
        } else
            ok = fail(e, "%s: unknown key '%s'", where, k);
        if (!ok) return false;
    }
    if (!have_m) return fail(e, "%s: missing \"M\" (7 x 7 mass matrix)%s", where, "");
    return true;
}

static cJSON *vec_json(const double *v, int n)
{
    return cJSON_CreateDoubleArray(v, n);
}

static cJSON *run_line(const cJSON *root, step_error *e)
{
    if (!cJSON_IsObject(root)) {
        fail(e, "want a JSON object%s%s", "", "");
        return NULL;
    }
    imp_settings set;
    imp_settings_default(&set);
    const cJSON *it;
    cJSON_ArrayForEach(it, root)
    {
        if (strcmp(it->string, "settings") && strcmp(it->string, "steps")) {
            fail(e, "unknown key '%s'%s", it->string, "");
            return NULL;
        }
    }
    const cJSON *js = cJSON_GetObjectItemCaseSensitive(root, "settings");
    if (js && !parse_settings(js, &set, e)) return NULL;
    const cJSON *steps = cJSON_GetObjectItemCaseSensitive(root, "steps");
    if (!cJSON_IsArray(steps) || cJSON_GetArraySize(steps) < 1 ||
        cJSON_GetArraySize(steps) > MAX_STEPS) {
        fail(e, "\"steps\": want an array of 1..1000000 step objects%s%s", "", "");
        return NULL;
    }
    static imp_ws ws;
    char err[192];
    if (imp_init(&ws, &set, err, sizeof err) != IMP_OK) {
        fail(e, "%s%s", err, "");
        return NULL;
    }
    cJSON *out = cJSON_CreateObject(), *arr = cJSON_AddArrayToObject(out, "steps");
    int idx = 0;
    const cJSON *st;
    cJSON_ArrayForEach(st, steps)
    {
        char where[32];
        snprintf(where, sizeof where, "steps[%d]", idx++);
        imp_in in;
        uint32_t dt_us;
        bool has_mode;
        imp_mode mode = IMP_MODE_VARIABLE;
        if (!parse_step(st, where, &in, &dt_us, &has_mode, &mode, e)) {
            cJSON_Delete(out);
            return NULL;
        }
        if (has_mode) imp_set_mode(&ws, mode);
        imp_out o;
        imp_status rc = imp_process(&ws, &in, &o, dt_us);
        cJSON *r = cJSON_CreateObject();
        cJSON_AddStringToObject(r, "status", rc == IMP_OK ? "ok" : "bad_input");
        cJSON_AddItemToObject(r, "tau", vec_json(o.tau_nm, N));
        cJSON_AddItemToObject(r, "k", vec_json(o.k_nm_rad, N));
        if (rc == IMP_OK) {
            cJSON_AddItemToObject(r, "k_target", vec_json(o.k_target_nm_rad, N));
            cJSON *d = cJSON_AddArrayToObject(r, "d");
            for (int i = 0; i < N; ++i) cJSON_AddItemToArray(d, vec_json(&o.d_nms_rad[i * N], N));
            cJSON_AddNumberToObject(r, "spring", o.spring_j);
            cJSON_AddNumberToObject(r, "dk_work", o.dk_work_j);
            cJSON_AddNumberToObject(r, "diss", o.diss_j);
            cJSON_AddNumberToObject(r, "heat", o.heat_j);
            cJSON_AddNumberToObject(r, "refused", o.refused_mask);
        }
        cJSON_AddNumberToObject(r, "tank", o.tank_j);
        cJSON_AddNumberToObject(r, "tank_x", o.tank_x);
        cJSON_AddItemToArray(arr, r);
    }
    double nref[N];
    for (int i = 0; i < N; ++i) nref[i] = (double)ws.n_refused[i];
    cJSON_AddItemToObject(out, "n_refused", vec_json(nref, N));
    cJSON_AddNumberToObject(out, "n_bad_dist", (double)ws.n_bad_dist);
    cJSON_AddNumberToObject(out, "n_bad_input", (double)ws.n_bad_input);
    cJSON_AddNumberToObject(out, "n_damp_fallback", (double)ws.n_damp_fallback);
    return out;
}

int main(int argc, char **argv)
{
    const char *path = NULL;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            printf("usage: imp-step [FILE]\n  one JSON object per line: {\"settings\":{...},"
                   "\"steps\":[{\"q\":[7],\"M\":[[7x7]],\"dist\":[7],...}]}\n");
            return 0;
        }
        if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "imp-step: unknown option '%s'\n", argv[i]);
            return 2;
        }
        if (path) {
            fprintf(stderr, "imp-step: more than one input file given\n");
            return 2;
        }
        path = argv[i];
    }
    FILE *in = stdin;
    if (path && strcmp(path, "-")) {
        in = fopen(path, "r");
        if (!in) {
            fprintf(stderr, "imp-step: cannot open '%s': %s\n", path, strerror(errno));
            return 2;
        }
    }
    char *line = NULL;
    size_t cap = 0;
    ssize_t got;
    long lineno = 0, n_bad = 0;
    while ((got = getline(&line, &cap, in)) != -1) {
        ++lineno;
        while (got > 0 && (line[got - 1] == '\n' || line[got - 1] == '\r')) line[--got] = '\0';
        if (strspn(line, " \t") == (size_t)got) continue;
        step_error e = {{0}};
        cJSON *root = cJSON_Parse(line);
        cJSON *res = NULL;
        if (!root)
            snprintf(e.msg, sizeof e.msg, "malformed JSON");
        else
            res = run_line(root, &e);
        cJSON_Delete(root);
        if (!res) {
            char msg[320];
            snprintf(msg, sizeof msg, "line %ld: %s", lineno, e.msg);
            fprintf(stderr, "imp-step: %s\n", msg);
            cJSON *er = cJSON_CreateObject();
            cJSON_AddStringToObject(er, "error", msg);
            res = er;
            ++n_bad;
        }
        char *txt = cJSON_PrintUnformatted(res);
        puts(txt);
        cJSON_free(txt);
        cJSON_Delete(res);
    }
    free(line);
    if (in != stdin) fclose(in);
    return n_bad ? 1 : 0;
}
