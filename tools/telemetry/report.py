"""tools/report: one JSON summary object per LCM telemetry log (keys: docs/telemetry.md).

usage: tools/report LOG [LOG ...] [--body-region REGION] [--pretty]

With one LOG, prints one JSON object. With several, prints one JSON object per log, one per line
(JSON Lines), in the order given; each carries its "log" path. A bad or truncated log is an error
on stderr naming the file and the byte offset; the exit status is then 1 (the other logs are still
reported). Bad arguments exit with 2.
"""
import argparse
import json
import math
import sys

import numpy as np

from . import iso15066, series
from .pctl import percentile
from .channels import CHANNELS
from .fastlog import read_log_fast
from .logread import LogError, read_log  # noqa: F401 (read_log: the reference reader, re-exported)

FAULT_KINDS = ("heartbeat_timeout", "frame_timeout", "crc", "counter", "dlc", "unknown_id", "flood",
               "stuck_sensor", "implausible", "bus_error")
# "near the obstacle" for m_c_near_mean and effective_mass_kg.near_mean (issue 14, Fig. 7)
NEAR_M = 0.1
# Fig. 7 read at these distances, each as the mean over a band of +- M_C_BAND_M
M_C_DISTANCES_M = (0.3, 0.2, 0.1)
M_C_BAND_M = 0.025
# stiffness counts as recovered at this fraction of its highest value (issue 15)
RECOVERED_FRAC = 0.95
# a joint below this stiffness counts as soft (stiffness_soft_time_s, issue 15)
SOFT_NM_RAD = 500.0
_QP = CHANNELS["CUFF_QP"]
# qp_t.mode: which command the cycle used; qp_t.exact_status / slack_status: each QP's own outcome.
QP_MODES = {"exact": _QP.MODE_EXACT, "slack": _QP.MODE_SLACK, "stop": _QP.MODE_STOP}
QP_STATUSES = {"optimal": _QP.STATUS_OPTIMAL, "infeasible": _QP.STATUS_INFEASIBLE, "max_iter": _QP.STATUS_MAX_ITER,
               "not_convex": _QP.STATUS_NOT_CONVEX, "invalid": _QP.STATUS_INVALID,
               "not_solved": _QP.STATUS_NOT_SOLVED}


def _f(x):
    """A JSON-safe float: None for missing or non-finite values."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _stats(values):
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return {"median": None, "p99": None, "max": None, "n": 0}
    median, p99 = percentile(v, (50, 99))
    return {"median": _f(median), "p99": _f(p99), "max": _f(v.max()), "n": int(v.size)}


def _run_info(log):
    # robot-host's physics_warning event: the simulator warned (the run is not the scenario)
    warned = [ev.detail for ev in log.of("CUFF_EVENT") if ev.kind == "physics_warning"]
    physics_warning = {"physics_warning": warned[0] if warned else None}
    runs = log.of("CUFF_RUN")
    if not runs:
        return {"scenario": None, "mode": None, "impedance_mode": None, "seed": None, "finished": None,
                **physics_warning}
    first, last = runs[0], runs[-1]
    return {"scenario": first.scenario, "mode": first.mode, "impedance_mode": first.impedance_mode,
            "seed": int(first.seed), "finished": bool(last.finished), **physics_warning}


def _world(log):
    """What the world counted over the run (robot-host's world_stats_t at the run's end): the
    torque commands it clipped at the joints' limits (tau_cmd_nm is logged before the clip, and
    the limits are the model's, not in the log), non-finite commands, simulator warnings. None
    for a log without it (written before 2026-12-18, or cut before the run's end)."""
    ws = log.of("CUFF_WORLD_STATS")
    if not ws:
        return None
    m = ws[-1]
    per_joint = [int(x) for x in m.torque_saturations]
    return {"steps": int(m.steps), "torque_saturations": sum(per_joint),
            "torque_saturations_per_joint": per_joint, "bad_commands": int(m.bad_commands),
            "physics_warnings": int(m.physics_warnings), "collision_skips": int(m.collision_skips)}


def _cycle_time(log, run_mode):
    cycles = log.of("CUFF_CYCLE")
    # In real-time runs the loop's wall period is the figure of merit; in lockstep and SIL runs the
    # wall period is just how fast the simulation went, so the controller's compute time is used.
    if run_mode is not None:
        realtime = "realtime" in run_mode
    else:
        realtime = bool(cycles) and bool((series.field(cycles, "cycle_us") > 0).any())
    source = "cycle_us" if realtime else "compute_us"
    v = series.field(cycles, source) if cycles else np.zeros(0)
    if realtime:
        v = v[v > 0]  # the first cycle has no previous start: robot-host reports 0
    out = _stats(v)
    out["source"] = source
    if cycles:
        out["overruns"] = int(series.field(cycles, "overrun", bool).sum())
        out["jitter_us"] = _stats(np.abs(series.field(cycles, "jitter_us")))
    return out


def _counts(values, codes):
    """How many of values have each code: {name: count} over the names of codes."""
    return {name: int((values == code).sum()) for name, code in codes.items()}


def _qp(log):
    qps = log.of("CUFF_QP")
    mode = series.field(qps, "mode", int) if qps else np.zeros(0, dtype=int)
    exact = series.field(qps, "exact_status", int) if qps else np.zeros(0, dtype=int)
    slack = series.field(qps, "slack_status", int) if qps else np.zeros(0, dtype=int)
    solve_us = series.field(qps, "solve_us") if qps else np.zeros(0)
    solved = (exact != _QP.STATUS_NOT_SOLVED) | (slack != _QP.STATUS_NOT_SOLVED)  # a QP ran this cycle
    times = _stats(solve_us[solved])
    return {
        "cycles": len(qps),
        "solves": int((exact != _QP.STATUS_NOT_SOLVED).sum() + (slack != _QP.STATUS_NOT_SOLVED).sum()),
        "mode": _counts(mode, QP_MODES),
        "exact_status": _counts(exact, QP_STATUSES),
        "slack_status": _counts(slack, QP_STATUSES),
        "slack_max_mps": _f(series.field(qps, "slack").max()) if qps else None,
        "iterations_max": int(series.field(qps, "iterations", int).max()) if qps else None,
        "solve_us": times,
        "solve_us_p99": times["p99"],
    }


def _faults(log, t0):
    out = []
    for ev in log.of("CUFF_EVENT"):
        if ev.kind in FAULT_KINDS:
            out.append({"kind": ev.kind, "node": int(ev.node), "t_s": (ev.utime - t0) / 1e6,
                        "detect_latency_ms": _f(ev.detect_latency_ms) if ev.detect_latency_ms >= 0 else None})
    return out


def _stiffness_recovery(imp, prox, recovered_frac=RECOVERED_FRAC):
    """How the stiffness comes back after the obstacles leave. A departure is an impedance sample
    at which free motion begins (every link farther than series.FREE_DISTANCE_M) after a stretch
    of near samples in which some joint's stiffness fell below recovered_frac x its highest value
    of the run (K_max). Its recovery time runs from the departure to the first sample at which
    every joint is back at recovered_frac x K_max; a departure whose obstacle returns first, or
    that the run ends before, counts as unrecovered. e_sum over the recovery windows is
    e_sum_rms_recovery_rad's (the accuracy while stiffening)."""
    out = {"n": 0, "first_s": None, "max_s": None, "unrecovered": 0}
    if not imp or not prox:
        return out, np.zeros(0, dtype=bool)
    k = series.field(imp, "k_nm_rad")
    u = series.field(imp, "utime", np.int64)
    free = series.free_mask(imp, prox)
    ok = (k >= recovered_frac * k.max()).all(axis=1)
    departures, ends, recovered = recovery_windows(free, ok)
    window = np.zeros(len(imp) + 1, dtype=np.int64)   # +1 at each start, -1 at each end
    np.add.at(window, departures[recovered], 1)
    np.add.at(window, ends[recovered], -1)
    times = (u[ends[recovered]] - u[departures[recovered]]) / 1e6
    out["unrecovered"] = int((~recovered).sum())
    if times.size:
        out.update(n=int(times.size), first_s=_f(times[0]), max_s=_f(times.max()))
    return out, np.cumsum(window[:-1]) > 0


def recovery_windows(free, ok):
    """The departures of _stiffness_recovery over samples with masks free and ok (n,): their
    indices, ascending; for each, the first sample from it on that is not free or is ok (n if
    none), and whether that sample is ok (recovered). A departure is a sample that is free after
    one that is not, where some sample of that preceding stretch of near samples was not ok.
    Vectorised: a Python loop over a run's samples (1000 a plant second) took more time than
    the rest of the report."""
    n = len(free)
    idx = np.arange(n)
    entries = np.flatnonzero(free[1:] & ~free[:-1]) + 1
    # the near stretch before an entry e begins after the last free sample before e (or at 0)
    last_free = np.maximum.accumulate(np.where(free, idx, -1))
    starts = last_free[entries - 1] + 1
    not_ok = np.concatenate([[0], np.cumsum(~ok)])
    departures = entries[not_ok[entries] - not_ok[starts] > 0]
    stops = np.flatnonzero(~free | ok)
    at = np.searchsorted(stops, departures)
    ends = np.where(at < len(stops), stops[np.minimum(at, len(stops) - 1)], n)
    recovered = ends < n
    recovered[recovered] = ok[ends[recovered]]
    return departures, ends, recovered


def _stiffness_soft_time(imp, k_soft=SOFT_NM_RAD):
    """Seconds during which some joint's stiffness is below k_soft: each impedance sample counts
    for the time to the next one."""
    if len(imp) < 2:
        return None if not imp else 0.0
    u = series.field(imp, "utime", np.int64)
    soft = (series.field(imp, "k_nm_rad") < k_soft).any(axis=1)
    return _f((np.diff(u)[soft[:-1]]).sum() / 1e6)


def _stiffness_at_contact(log, imp, states):
    """The largest stiffness among the joints that move the contact link (joints 1..i for link
    i: manip_t.link, the anticipated contact, at the newest sample at or before the first
    contact), at the newest impedance sample at or before the first contact; None without
    contact."""
    t_first = _first_contact_utime(states)
    manip = log.of("CUFF_MANIP")
    if t_first is None or not manip or not imp:
        return None
    m_before = np.flatnonzero(series.field(manip, "utime", np.int64) <= t_first)
    i_before = np.flatnonzero(series.field(imp, "utime", np.int64) <= t_first)
    if not m_before.size or not i_before.size:
        return None
    link = int(manip[m_before[-1]].link)
    if link < 1:
        return None
    return _f(max(imp[i_before[-1]].k_nm_rad[:link]))


def _first_contact_utime(states):
    """utime of the first state sample in contact (force above iso15066.CONTACT_THRESHOLD_N), or
    None without contact."""
    if not states:
        return None
    touching = np.flatnonzero(series.field(states, "contact_force_n") > iso15066.CONTACT_THRESHOLD_N)
    return int(states[touching[0]].utime) if touching.size else None


def _effective_mass(log, states, d_near_m=NEAR_M):
    """min: the smallest finite effective mass at the anticipated contact over the run;
    at_first_contact: the newest finite one at or before the first sample in contact (plant
    force above iso15066.CONTACT_THRESHOLD_N); near_mean: the mean while the nearest obstacle is
    closer than d_near_m (as m_c_near_mean); None where there is none."""
    manip = log.of("CUFF_MANIP")
    if not manip:
        return {"min": None, "at_first_contact": None, "near_mean": None}
    m_u = series.field(manip, "effective_mass_kg")
    finite = np.isfinite(m_u)
    d = series.field(manip, "distance_m")
    near = finite & np.isfinite(d) & (d < d_near_m)
    out = {"min": _f(m_u[finite].min()) if finite.any() else None, "at_first_contact": None,
           "near_mean": _f(m_u[near].mean()) if near.any() else None}
    t_first = _first_contact_utime(states)
    if t_first is not None:
        before = np.flatnonzero(finite & (series.field(manip, "utime", np.int64) <= t_first))
        if before.size:
            out["at_first_contact"] = _f(m_u[before[-1]])
    return out


def _pfl_at_first_contact(log, states):
    """Power and force limiting at the nearest closest point just before the first contact: the
    speed limit v_max and the commanded approach speed of the newest manip_t sample at or before
    the first sample in contact (m/s; v_max is +inf with PFL off, so null); None without contact."""
    manip = log.of("CUFF_MANIP")
    t_first = _first_contact_utime(states)
    out = {"v_max_m_s": None, "approach_speed_m_s": None}
    if not manip or t_first is None:
        return out
    before = np.flatnonzero(series.field(manip, "utime", np.int64) <= t_first)
    if before.size:
        m = manip[before[-1]]
        out = {"v_max_m_s": _f(m.pfl_v_max_m_s), "approach_speed_m_s": _f(m.approach_speed_m_s)}
    return out


def _scene_regions(log):
    """The body regions of the run's obstacles, from CUFF_RUN's settings ("none" left out), or
    None when the log does not list its obstacles (written before issue 13)."""
    runs = log.of("CUFF_RUN")
    if not runs:
        return None
    try:
        obstacles = json.loads(runs[0].settings_json).get("obstacles")
    except ValueError:
        return None
    if obstacles is None:
        return None
    return [o["body_region"] for o in obstacles if o.get("body_region", "none") != "none"]


def _iso_ts_15066(log, states, t0, body_region, transient_window_s):
    """Judge the contact against the region given (--body-region), else against the body region
    the scenario's obstacle is; a run whose obstacles are objects is not judged."""
    if not states:
        return None
    t_s, force = series.t_s(states, t0), series.field(states, "contact_force_n")
    if body_region is not None:
        out = iso15066.judge(t_s, force, body_region, transient_window_s)
        out["body_region_source"] = "command line"
        return out
    regions = _scene_regions(log)
    if regions is None:  # an older log: the region it was judged against then
        out = iso15066.judge(t_s, force, iso15066.DEFAULT_REGION, transient_window_s)
        out["body_region_source"] = "default (the log does not list its obstacles)"
        return out
    if not regions:
        return {"body_region": None, "body_region_source": "scenario", "pass": None,
                "not_judged": ["not a body region: the run's obstacles are objects, not a person "
                               "(give --body-region to judge the contact as one)"]}
    out = iso15066.judge(t_s, force, regions[0], transient_window_s)
    out["body_region_source"] = "scenario"
    if len(set(regions)) > 1:
        out["not_judged"].append(f"the other body regions of the scene ({', '.join(sorted(set(regions[1:])))}): "
                                 "the contact force is not told apart per obstacle")
    return out


def _m_c_near_mean(log, d_near_m=NEAR_M):
    """Mean m_c (manip_t) over the samples whose nearest obstacle is closer than d_near_m; None
    when it never is (Fig. 7's scalar near the obstacle)."""
    manip = log.of("CUFF_MANIP")
    if not manip:
        return None
    d = series.field(manip, "distance_m")
    m_c = series.field(manip, "m_c")
    near = np.isfinite(d) & (d < d_near_m)
    return _f(m_c[near].mean()) if near.any() else None


def _m_c_by_distance(log):
    """Fig. 7 read at |s| = 0.3, 0.2, 0.1 m: the mean m_c over the samples whose nearest obstacle
    lies within M_C_BAND_M of each distance (the whole run: approach and retreat); None for a
    distance never passed."""
    manip = log.of("CUFF_MANIP")
    out = {f"{s:.1f}": None for s in M_C_DISTANCES_M}
    if not manip:
        return out
    d = series.field(manip, "distance_m")
    m_c = series.field(manip, "m_c")
    for s in M_C_DISTANCES_M:
        band = np.isfinite(d) & (np.abs(d - s) <= M_C_BAND_M)
        out[f"{s:.1f}"] = _f(m_c[band].mean()) if band.any() else None
    return out


def _task_error(states, free):
    """|tcp_pos_m - tcp_ref_m|: how far the flange is from where the task wants it, rms and max
    over the run and rms in free motion (m); None without samples."""
    if not states:
        return {"rms_m": None, "max_m": None, "rms_free_m": None}
    e = np.linalg.norm(series.field(states, "tcp_pos_m") - series.field(states, "tcp_ref_m"), axis=1)
    return {"rms_m": _f(np.sqrt(np.mean(e ** 2))), "max_m": _f(e.max()),
            "rms_free_m": _f(np.sqrt(np.mean(e[free] ** 2))) if free.any() else None}


def e_sum_window(states, imp, window):
    """e_sum_rad of the state samples whose cycle (same utime as the impedance sample) lies in
    window (a mask over imp)."""
    if not states or not imp or not window.any():
        return np.zeros(0)
    keep = np.isin(series.field(states, "utime", np.int64), series.field(imp, "utime", np.int64)[window])
    return series.field(states, "e_sum_rad")[keep]


def build_report(log, body_region=None, transient_window_s=iso15066.TRANSIENT_WINDOW_S):
    """The summary dictionary of one decoded log."""
    t0, t1 = series.start_utime(log), series.end_utime(log)
    run = _run_info(log)
    states, prox, imp = log.of("CUFF_ROBOT_STATE"), log.of("CUFF_PROXIMITY"), log.of("CUFF_IMPEDANCE")

    free = series.free_mask(states, prox)
    recovery, rec_window = _stiffness_recovery(imp, prox)
    rec_e = e_sum_window(states, imp, rec_window)
    k_work = series.field(imp, "k_work_j") if imp else np.zeros(0)
    e_sum = series.field(states, "e_sum_rad") if states else np.zeros(0)
    e_free = e_sum[free]
    force = series.field(states, "contact_force_n") if states else np.zeros(0)
    k = series.field(imp, "k_nm_rad") if imp else np.zeros((0, 7))
    tank = series.field(imp, "tank_energy_j") if imp else np.zeros(0)
    floor = series.field(imp, "tank_floor_j") if imp else np.zeros(0)

    return {
        "log": log.path,
        "run": run,
        "duration_s": (t1 - t0) / 1e6,
        "samples": dict(log.counts),
        "unknown_channels": log.unknown_channels,
        "e_sum_max_free_rad": _f(e_free.max()) if e_free.size else None,
        "e_sum_rms_free_rad": _f(np.sqrt(np.mean(e_free ** 2))) if e_free.size else None,
        "free_samples": int(free.sum()),
        "e_sum_max_rad": _f(e_sum.max()) if e_sum.size else None,
        "min_distance_m": _f(series.field(prox, "min_distance_m").min()) if prox else None,
        "stiffness_min_nm_per_rad": _f(k.min()) if k.size else None,
        "stiffness_max_nm_per_rad": _f(k.max()) if k.size else None,
        "tank_energy_min_j": _f(tank.min()) if tank.size else None,
        "tank_energy_floor_j": _f(floor.min()) if floor.size else None,
        "tank_below_floor_samples": int((tank < floor).sum()) if tank.size else 0,
        "refused_increases": int(imp[-1].refused_increases) if imp else None,
        "stability": imp[0].stability if imp else None,
        "stiffness_recovery_s": recovery,
        "e_sum_rms_recovery_rad": _f(np.sqrt(np.mean(rec_e ** 2))) if rec_e.size else None,
        "stiffness_injected_j": _f(k_work[k_work > 0].sum()) if imp else None,
        "schedule": imp[0].schedule if imp else None,
        "stiffness_soft_time_s": _stiffness_soft_time(imp),
        "stiffness_at_contact_nm_per_rad": _stiffness_at_contact(log, imp, states),
        "peak_contact_force_n": _f(force.max()) if force.size else None,
        "contact_impulse_ns": _f(states[-1].contact_impulse_ns) if states else None,
        "effective_mass_kg": _effective_mass(log, states),
        "pfl_at_first_contact": _pfl_at_first_contact(log, states),
        "m_c_near_mean": _m_c_near_mean(log),
        "m_c_by_distance": _m_c_by_distance(log),
        "task_error": _task_error(states, free),
        "faults": _faults(log, t0),
        "cycle_time_us": _cycle_time(log, run["mode"]),
        "qp": _qp(log),
        "iso_ts_15066": _iso_ts_15066(log, states, t0, body_region, transient_window_s),
        "world": _world(log),
    }


def main(argv=None):
    ap = argparse.ArgumentParser(prog="tools/report", description=__doc__.split("\n\n")[0],
                                 epilog="\n\n".join(__doc__.split("\n\n")[2:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("logs", nargs="+", metavar="LOG", help="LCM log written by robot-host (--log PATH, or --lcm file://PATH?mode=w)")
    ap.add_argument("--body-region", default=None, choices=sorted(iso15066.BODY_REGIONS),
                    help="ISO/TS 15066 Annex A body region to judge the contact against (default: the "
                         "body region the scenario's obstacle is; obstacles that are objects are not judged)")
    ap.add_argument("--transient-window-s", type=float, default=iso15066.TRANSIENT_WINDOW_S,
                    help="contact longer than this counts as quasi-static (default: %(default)s s)")
    ap.add_argument("--pretty", action="store_true", help="indent the JSON (only with a single LOG)")
    args = ap.parse_args(argv)
    if args.pretty and len(args.logs) > 1:
        ap.error("--pretty needs a single LOG (several logs are printed one JSON object per line)")
    if not (args.transient_window_s > 0 and math.isfinite(args.transient_window_s)):
        ap.error(f"--transient-window-s must be a positive number of seconds, got {args.transient_window_s}")
    rc = 0
    for path in args.logs:
        try:
            rep = build_report(read_log_fast(path), args.body_region, args.transient_window_s)
        except LogError as exc:
            print(f"tools/report: error: {exc}", file=sys.stderr)
            rc = 1
            continue
        print(json.dumps(rep, allow_nan=False, indent=2 if args.pretty else None), flush=True)
    return rc


if __name__ == "__main__":
    sys.exit(main())
