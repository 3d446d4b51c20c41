"""Synthetic robot-host telemetry logs with known ground truth, written with lcm.EventLog.

write_run(path, ...) writes one run (every channel of proto/telemetry.lcm, plant time from 0) and
returns the ground truth the tests check tools/report and the Java decoder against.
"""
import json

import lcm
import numpy as np
from cuffsafe import (cycle_t, event_t, impedance_t, manip_t, node_health_t, proximity_t, qp_t,
                      robot_state_t, run_t)

T0_US = 5_000_000  # plant time need not start at 0: the tools measure from the first message
K_HIGH, K_LOW, K_MIN = 500.0, 60.0, 25.0

FAULTS = [  # (t_s, kind, node, detect_latency_ms)
    (0.40, "heartbeat_timeout", 2, 12.5),
    (0.41, "recovered", 2, -1.0),        # not a fault kind: must not be listed
    (0.90, "crc", 1, -1.0),              # latency unknown -> null
    (1.20, "stuck_sensor", 3, 250.0),
]


def distance_m(t_s, duration_s):
    """Closest obstacle distance: from 0.8 m down to 0.1 m at mid-run and back."""
    return 0.8 - 0.7 * np.sin(np.pi * t_s / duration_s)


def write_run(path, duration_s=2.0, impedance_mode="variable", safecfg_on=False, peak_force_n=120.0,
              plateau_force_n=0.0, realtime=False, seed=7, prox_period_ms=10, e_scale=1.0,
              safecfg_objective="manipulability", schedule="distance"):
    rng = np.random.default_rng(seed)
    n = int(round(duration_s * 1000))
    t = np.arange(n) / 1000.0
    d = distance_m(t, duration_s)
    e = e_scale * (0.02 + 0.01 * np.sin(2 * np.pi * t) + np.where(d < 0.3, 0.2 * (0.3 - d), 0.0))
    # contact: a 15 ms wide pulse at mid-run, optionally followed by a 0.8 s clamping plateau
    tc = duration_s / 2
    force = peak_force_n * np.exp(-0.5 * ((t - tc) / 0.015) ** 2)
    force[force < 0.2] = 0.0
    if plateau_force_n > 0:
        force = np.where((t >= tc) & (t < tc + 0.8), np.maximum(force, plateau_force_n), force)
    impulse = np.cumsum(force) * 1e-3
    if impedance_mode == "variable":
        k_joint = np.round(K_MIN + (K_HIGH - K_MIN) * np.clip((d - 0.1) / 0.4, 0, 1), -1)  # stepwise
    else:
        k_joint = np.full(n, K_HIGH if impedance_mode == "constant_high" else K_LOW)
    k = np.outer(k_joint, np.linspace(1.0, 0.5, 7))
    tank = 5.0 - 3.5 * np.sin(np.pi * t / duration_s) ** 2   # min 1.5 J at mid-run
    tank_floor = 0.5
    compute_us = rng.lognormal(np.log(80.0), 0.2, n)
    cycle_us = 1000.0 + rng.normal(0.0, 5.0, n) if realtime else np.zeros(n)
    cycle_us[0] = 0.0  # as robot-host: the first cycle has no period
    # the QP of each cycle as robot-host publishes it (qp_t): mostly the exact QP's answer; 5
    # cycles where it was infeasible and the slack QP answered, 2 where the slack QP hit its step
    # bound too (a stop), 1 with non-finite input (a stop without any QP, solve_us 0)
    qp_mode = np.full(n, qp_t.MODE_EXACT)
    qp_exact = np.full(n, qp_t.STATUS_OPTIMAL)
    qp_slack_status = np.full(n, qp_t.STATUS_NOT_SOLVED)
    slack_i, stop_i, bad_i = np.split(rng.choice(n, 8, replace=False), [5, 7])
    qp_mode[slack_i], qp_exact[slack_i], qp_slack_status[slack_i] = qp_t.MODE_SLACK, qp_t.STATUS_INFEASIBLE, qp_t.STATUS_OPTIMAL
    qp_mode[stop_i], qp_exact[stop_i], qp_slack_status[stop_i] = qp_t.MODE_STOP, qp_t.STATUS_MAX_ITER, qp_t.STATUS_MAX_ITER
    qp_mode[bad_i], qp_exact[bad_i] = qp_t.MODE_STOP, qp_t.STATUS_NOT_SOLVED
    qp_slack = np.zeros(n)
    qp_slack[slack_i] = rng.uniform(0.01, 0.05, slack_i.size)
    qp_iter = rng.integers(1, 12, n)
    qp_solve_us = rng.lognormal(np.log(20.0), 0.3, n)
    qp_solve_us[bad_i] = 0.0
    m_c = (0.4 + 0.5 * d) if safecfg_on else (0.1 + 1.2 * d)

    log = lcm.EventLog(str(path), "w", overwrite=True)
    seq = [0]

    def pub(channel, msg, utime):
        log.write_event(utime, channel, msg.encode())
        seq[0] += 1

    mode = ("hil" if realtime else "sil") + ("/realtime" if realtime else "/lockstep")
    r = run_t()
    r.utime, r.scenario, r.mode, r.impedance_mode, r.seed = T0_US, "approach", mode, impedance_mode, seed
    r.finished, r.settings_json = False, json.dumps({"impedance": {"mode": impedance_mode}})
    pub("CUFF_RUN", r, T0_US)
    ev_i = 0
    prox_utimes, prox_link = [], []
    for i in range(n):
        u = T0_US + i * 1000
        if i % prox_period_ms == 0:
            p = proximity_t()
            p.utime = u
            p.n_points = 2
            p.points_m = [[0.5, 0.0, float(0.5 + d[i])], [0.5, 0.1, float(0.5 + d[i])]]
            p.point_cuff = [3, 2]
            p.point_kind = [0, 1]
            links = [float(d[i] + 0.1 * (6 - j)) for j in range(7)]
            p.link_distance_m = links
            p.link_dir = [[0.0, 0.0, 1.0]] * 7
            p.min_distance_m = float(min(links))
            pub("CUFF_PROXIMITY", p, u)
            prox_utimes.append(u)
            prox_link.append(links)
        s = robot_state_t()
        s.utime = u
        s.q_rad = [0.1 * j + 0.001 * i for j in range(7)]
        s.qd_rad_s = [0.01] * 7
        s.q_des_rad = [0.1 * j + 0.001 * i + e[i] / 7 for j in range(7)]
        s.qd_des_rad_s = [0.0] * 7
        s.tau_cmd_nm = [1.0] * 7
        s.tau_ext_nm = [0.0] * 7
        s.e_sum_rad = float(e[i])
        s.tcp_pos_m = [0.5, 0.0, 0.8]
        s.contact_force_n = float(force[i])
        s.contact_impulse_ns = float(impulse[i])
        pub("CUFF_ROBOT_STATE", s, u)
        im = impedance_t()
        im.utime, im.mode = u, impedance_mode
        im.k_nm_rad = [float(x) for x in k[i]]
        im.k_target_nm_rad = [float(x) for x in k[i]]
        im.d_nms_rad = [float(2 * np.sqrt(x)) for x in k[i]]
        im.tank_energy_j, im.tank_floor_j, im.tank_max_j = float(tank[i]), tank_floor, 5.0
        im.refused_increases = i // 400
        im.stability, im.schedule, im.k_work_j = "tank", schedule, 0.0
        closing = 0.7 if schedule == "ttc" else float("nan")
        im.closing_m_s = [closing] * 7
        im.ttc_s = [float(d[i]) / 0.7 if schedule == "ttc" else float("nan")] * 7
        pub("CUFF_IMPEDANCE", im, u)
        q = qp_t()
        q.utime, q.mode, q.exact_status, q.slack_status = u, int(qp_mode[i]), int(qp_exact[i]), int(qp_slack_status[i])
        q.iterations, q.solve_us = int(qp_iter[i]), float(qp_solve_us[i])
        q.n_constraints, q.n_active, q.active_set, q.slack = 14, 2, [3, 9], float(qp_slack[i])
        pub("CUFF_QP", q, u)
        c = cycle_t()
        c.utime, c.cycle_us, c.compute_us = u, float(cycle_us[i]), float(compute_us[i])
        c.jitter_us, c.sensor_to_torque_us, c.overrun = float(cycle_us[i] - 1000.0) if realtime else 0.0, 300.0, False
        pub("CUFF_CYCLE", c, u)
        if i % 10 == 0:
            m = manip_t()
            m.utime, m.m_c, m.distance_m, m.link, m.safecfg_on = u, float(m_c[i]), float(d[i]), 7, safecfg_on
            m.safecfg_objective, m.effective_mass_kg = safecfg_objective, float(2.0 + d[i])
            pub("CUFF_MANIP", m, u)
        if i % 100 == 0:
            for node in (1, 2, 3):
                h = node_health_t()
                h.utime, h.node, h.state, h.trusted = u, node, 2, True
                h.frames_ok, h.frames_lost, h.frames_repeated, h.frames_wrong_sequence = i, 0, 0, 0
                h.frames_bad_crc, h.frames_bad_dlc, h.frames_unknown_id, h.frames_late = 0, 0, 0, 0
                h.heartbeat_age_ms = 10
                pub("CUFF_NODE_HEALTH", h, u)
        while ev_i < len(FAULTS) and FAULTS[ev_i][0] * 1000 <= i:
            ft, kind, node, lat = FAULTS[ev_i]
            ev = event_t()
            ev.utime, ev.kind, ev.node, ev.detect_latency_ms, ev.detail = u, kind, node, lat, f"synthetic {kind}"
            pub("CUFF_EVENT", ev, u)
            ev_i += 1
    r.utime, r.finished = T0_US + (n - 1) * 1000, True
    pub("CUFF_RUN", r, r.utime)
    log.close()
    return {
        "n": n, "t_s": t, "distance_m": d, "e_sum_rad": e, "force_n": force, "impulse_ns": impulse,
        "k_nm_rad": k, "tank_j": tank, "tank_floor_j": tank_floor, "compute_us": compute_us,
        "cycle_us": cycle_us, "qp_mode": qp_mode, "qp_exact_status": qp_exact, "qp_slack_status": qp_slack_status,
        "qp_slack": qp_slack, "qp_iter": qp_iter, "qp_solve_us": qp_solve_us,
        "m_c": m_c, "prox_utimes": np.array(prox_utimes), "prox_link_m": np.array(prox_link),
        "state_utimes": T0_US + np.arange(n) * 1000, "events": seq[0],
    }


def event_starts(path):
    """Byte offset of every event, from lcm.EventLog on the intact file."""
    log = lcm.EventLog(str(path), "r")
    starts = []
    while True:
        pos = log.tell()
        if log.read_next_event() is None:
            break
        starts.append(pos)
    log.close()
    return starts
