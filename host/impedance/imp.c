/* Variable joint impedance with energy tank: one control cycle (see imp.h). */
#include "host/impedance/imp.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#define N IMP_NJ

void imp_settings_default(imp_settings *set)
{
    *set = (imp_settings){
        .mode = IMP_MODE_VARIABLE,
        .stability = IMP_STAB_TANK,
        .schedule = IMP_SCHED_DISTANCE,
        .kmap = {.k_high_nm_rad = 1000.0, .k_low_nm_rad = 25.0, .d_far_m = 0.30, .d_near_m = 0.15},
        .k_rise_nm_rad_s = 1000.0,
        .k_fall_nm_rad_s = 200000.0,
        .zeta = 0.7,
        .armature_kgm2 = {0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05},
        .damping = IMP_DAMP_MODAL,
        .tank_on = true,
        .tank = {.t_max_j = 0.2, .t_min_j = 0.002, .t_init_j = 0.2, .refund = true},
    };
    imp_ttc_settings_default(&set->ttc);
}

const char *imp_schedule_name(imp_schedule schedule)
{
    return schedule == IMP_SCHED_TTC ? "ttc" : "distance";
}

const char *imp_stability_name(imp_stability stability)
{
    return stability == IMP_STAB_KRONANDER ? "kronander" : "tank";
}

const char *imp_mode_name(imp_mode mode)
{
    switch (mode) {
    case IMP_MODE_VARIABLE: return "variable";
    case IMP_MODE_CONSTANT_HIGH: return "constant_high";
    case IMP_MODE_CONSTANT_LOW: return "constant_low";
    }
    return "?";
}

static imp_status bad(char *err, size_t len, const char *what)
{
    if (err && len) snprintf(err, len, "impedance settings: %s", what);
    return IMP_E_SETTINGS;
}

imp_status imp_settings_check(const imp_settings *s, char *err, size_t len)
{
    const imp_kmap *m = &s->kmap;
    if (s->mode != IMP_MODE_VARIABLE && s->mode != IMP_MODE_CONSTANT_HIGH &&
        s->mode != IMP_MODE_CONSTANT_LOW)
        return bad(err, len, "mode is not variable, constant_high or constant_low");
    if (!(m->k_low_nm_rad > 0.0 && isfinite(m->k_low_nm_rad)))
        return bad(err, len, "kmap.k_low_nm_rad must be finite and > 0");
    if (!(m->k_high_nm_rad >= m->k_low_nm_rad && isfinite(m->k_high_nm_rad)))
        return bad(err, len, "kmap.k_high_nm_rad must be finite and >= k_low_nm_rad");
    if (!(m->d_near_m >= 0.0 && isfinite(m->d_near_m)))
        return bad(err, len, "kmap.d_near_m must be finite and >= 0");
    if (!(m->d_far_m > m->d_near_m && isfinite(m->d_far_m)))
        return bad(err, len, "kmap.d_far_m must be finite and > d_near_m");
    if (!(s->k_rise_nm_rad_s > 0.0 && isfinite(s->k_rise_nm_rad_s)))
        return bad(err, len, "k_rise_nm_rad_s must be finite and > 0");
    if (!(s->k_fall_nm_rad_s > 0.0 && isfinite(s->k_fall_nm_rad_s)))
        return bad(err, len, "k_fall_nm_rad_s must be finite and > 0");
    if (!(s->zeta >= 0.0 && isfinite(s->zeta)))
        return bad(err, len, "zeta must be finite and >= 0");
    for (int i = 0; i < N; ++i)
        if (!(s->armature_kgm2[i] >= 0.0 && isfinite(s->armature_kgm2[i])))
            return bad(err, len, "armature_kgm2 entries must be finite and >= 0");
    if (s->stability != IMP_STAB_TANK && s->stability != IMP_STAB_KRONANDER)
        return bad(err, len, "stability is not tank or kronander");
    if (s->stability == IMP_STAB_KRONANDER && !(s->zeta > 0.0))
        return bad(err, len, "zeta must be > 0 with stability kronander (its bound needs damping)");
    if (s->schedule != IMP_SCHED_DISTANCE && s->schedule != IMP_SCHED_TTC)
        return bad(err, len, "schedule is not distance or ttc");
    char why[96];
    if (imp_ttc_settings_check(&s->ttc, why, sizeof why)) return bad(err, len, why);
    if (s->damping != IMP_DAMP_DIAG && s->damping != IMP_DAMP_MODAL)
        return bad(err, len, "damping is not diag or modal");
    if (!(s->tank.t_min_j > 0.0 && isfinite(s->tank.t_min_j)))
        return bad(err, len, "tank.t_min_j (epsilon) must be finite and > 0");
    if (!(s->tank.t_max_j > s->tank.t_min_j && isfinite(s->tank.t_max_j)))
        return bad(err, len, "tank.t_max_j must be finite and > t_min_j");
    if (!(s->tank.t_init_j >= s->tank.t_min_j && s->tank.t_init_j <= s->tank.t_max_j))
        return bad(err, len, "tank.t_init_j must lie in [t_min_j, t_max_j]");
    if (err && len) err[0] = '\0';
    return IMP_OK;
}

static double mode_k(const imp_settings *s, imp_mode mode)
{
    return mode == IMP_MODE_CONSTANT_LOW ? s->kmap.k_low_nm_rad : s->kmap.k_high_nm_rad;
}

imp_status imp_init(imp_ws *ws, const imp_settings *set, char *err, size_t err_len)
{
    imp_status st = imp_settings_check(set, err, err_len);
    if (st != IMP_OK) return st;
    memset(ws, 0, sizeof *ws);
    ws->set = *set;
    ws->mode = set->mode;
    for (int i = 0; i < N; ++i) ws->k_nm_rad[i] = mode_k(set, set->mode);
    imp_tank_init(&ws->tank, &set->tank);
    return IMP_OK;
}

void imp_set_mode(imp_ws *ws, imp_mode mode)
{
    assert(mode == IMP_MODE_VARIABLE || mode == IMP_MODE_CONSTANT_HIGH ||
           mode == IMP_MODE_CONSTANT_LOW);
    ws->mode = mode;
}

static bool all_finite(const double *v, int n)
{
    for (int i = 0; i < n; ++i)
        if (!isfinite(v[i])) return false;
    return true;
}

static bool input_ok(const imp_in *in)
{
    if (!all_finite(in->q_rad, N) || !all_finite(in->qd_rad_s, N) ||
        !all_finite(in->q_des_rad, N) || !all_finite(in->qd_des_rad_s, N) ||
        !all_finite(in->g_nm, N) || !all_finite(in->m_kgm2, N * N))
        return false;
    for (int i = 0; i < N; ++i)
        if (!(in->m_kgm2[i * N + i] > 0.0)) return false;
    return true;
}

imp_status imp_process(imp_ws *ws, const imp_in *in, imp_out *out, uint32_t dt_us)
{
    assert(dt_us > 0);
    const imp_settings *s = &ws->set;
    const double dt_s = (double)dt_us * 1e-6;

    if (!input_ok(in)) {
        ++ws->n_bad_input;
        memcpy(out->tau_nm, ws->tau_last_nm, sizeof out->tau_nm);
        memcpy(out->k_nm_rad, ws->k_nm_rad, sizeof out->k_nm_rad);
        out->tank_j = ws->tank.t_j;
        out->tank_x = imp_tank_x(&ws->tank);
        out->refused_mask = 0; /* nothing was exchanged this cycle */
        out->dk_work_j = out->diss_j = out->heat_j = 0.0;
        out->status = IMP_E_INPUT;
        return IMP_E_INPUT;
    }

    double qe[N], qde[N]; /* q~ = q_des - q, qdot~ = qdot_des - qdot */
    for (int i = 0; i < N; ++i) {
        qe[i] = in->q_des_rad[i] - in->q_rad[i];
        qde[i] = in->qd_des_rad_s[i] - in->qd_rad_s[i];
    }

    /* 1. target */
    imp_kmap_joint_dist(in->dist_link_m, out->dist_joint_m, &ws->n_bad_dist);
    for (int i = 0; i < N; ++i)
        out->k_target_nm_rad[i] = (ws->mode == IMP_MODE_VARIABLE)
                                      ? imp_kmap_eval(&s->kmap, out->dist_joint_m[i])
                                      : mode_k(s, ws->mode);

    /* 2. slew limit */
    double k_new[N];
    const double up = s->k_rise_nm_rad_s * dt_s, down = s->k_fall_nm_rad_s * dt_s;
    const bool kron = s->stability == IMP_STAB_KRONANDER;
    for (int i = 0; i < N; ++i) {
        double dk = out->k_target_nm_rad[i] - ws->k_nm_rad[i];
        double up_i = up;
        if (kron) { /* 2b. Kronander & Billard's rate at the old stiffness (imp_kronander.h) */
            const double m_i = in->m_kgm2[i * N + i] + s->armature_kgm2[i];
            const double r = imp_kronander_rate(s->zeta, s->kmap.k_low_nm_rad, m_i,
                                                ws->k_nm_rad[i]) *
                             dt_s;
            if (r < up_i) up_i = r;
        }
        if (dk > up_i) dk = up_i;
        if (dk < -down) dk = -down;
        k_new[i] = ws->k_nm_rad[i] + dk;
    }
    const bool tank_on = s->tank_on && !kron;

    /* 3. energy tank: decreases first so that their release can fund this cycle's increases. */
    double heat = 0.0, dk_work = 0.0;
    out->refused_mask = 0;
    for (int i = 0; i < N; ++i) {
        if (k_new[i] >= ws->k_nm_rad[i]) continue;
        double e = 0.5 * qe[i] * qe[i] * (ws->k_nm_rad[i] - k_new[i]);
        if (tank_on)
            heat += imp_tank_release(&ws->tank, &s->tank, e);
        else
            heat += e;
        dk_work -= e;
        ws->k_nm_rad[i] = k_new[i];
    }
    for (int i = 0; i < N; ++i) {
        if (k_new[i] <= ws->k_nm_rad[i]) continue;
        double cost = 0.5 * qe[i] * qe[i] * (k_new[i] - ws->k_nm_rad[i]);
        if (tank_on && !imp_tank_pay(&ws->tank, &s->tank, cost)) {
            ++ws->n_refused[i];
            out->refused_mask |= (uint8_t)(1u << i);
            continue; /* held at the old value */
        }
        dk_work += cost;
        ws->k_nm_rad[i] = k_new[i];
    }

    /* 4. damping, on the inertia the joint really has: links plus reflected rotor */
    double m_eff[N * N]; /* symmetrised: a rounding-level asymmetry of M must not bias D */
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j)
            m_eff[i * N + j] = 0.5 * (in->m_kgm2[i * N + j] + in->m_kgm2[j * N + i]);
    for (int i = 0; i < N; ++i) m_eff[i * N + i] += s->armature_kgm2[i];
    if (imp_damping(s->damping, s->zeta, ws->k_nm_rad, m_eff, out->d_nms_rad, &ws->dws) ==
        IMP_DAMP_FELL_BACK)
        ++ws->n_damp_fallback;

    /* 5. fill from this cycle's damper dissipation dt qdot~^T D qdot~ (>= 0: D is PSD; the
     * clamp only removes rounding below zero). */
    double diss = 0.0;
    for (int i = 0; i < N; ++i) {
        double row = 0.0;
        for (int j = 0; j < N; ++j) row += out->d_nms_rad[i * N + j] * qde[j];
        diss += qde[i] * row;
        out->tau_nm[i] = in->g_nm[i] + ws->k_nm_rad[i] * qe[i] + row; /* 6. the law */
    }
    diss = diss > 0.0 ? diss * dt_s : 0.0;
    if (tank_on)
        heat += imp_tank_fill(&ws->tank, &s->tank, diss);
    else
        heat += diss;

    double spring = 0.0;
    for (int i = 0; i < N; ++i) spring += 0.5 * ws->k_nm_rad[i] * qe[i] * qe[i];

    memcpy(out->k_nm_rad, ws->k_nm_rad, sizeof out->k_nm_rad);
    memcpy(ws->tau_last_nm, out->tau_nm, sizeof out->tau_nm);
    out->tank_j = ws->tank.t_j;
    out->tank_x = imp_tank_x(&ws->tank);
    out->spring_j = spring;
    out->dk_work_j = dk_work;
    out->diss_j = diss;
    out->heat_j = heat;
    out->status = IMP_OK;
    ++ws->n_cycles;
    return IMP_OK;
}
