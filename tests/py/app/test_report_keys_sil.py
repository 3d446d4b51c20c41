"""Every key of tools/report, checked on robot-host's own logs (issue 12, item 4).

test_telemetry_report.py checks the report's arithmetic on synthetic logs with known ground
truth; here the real program runs (SIL, lockstep, short scenarios) and every key the report gives
on its log must be present, of its type, finite, and true of that run: equal to what the log,
decoded here with the generated types, says, and to what the scenario makes physically so.

CHECKS holds one check per key (nested keys dotted, e.g. "qp.mode.stop"; lists and the
channel-keyed unknown_channels are checked whole). test_every_key_has_a_check fails when the
report gives a key that has no check here, or a check names a key the report no longer gives.

The runs (plant time; each takes well under 2 s of wall time):
  approach         2 s  towards the box, collision avoidance off: no QP rows, no contact
  impact           4 s  runs into the box at 3.16 s: contact with an object, not a person, so
                        ISO/TS 15066 is not judged (iso_ts_15066 says "not a body region")
  clamped_hand     4.5 s  impact's box made a hand backed rigidly (--set obstacle0.body_region=hand
                        contact=clamped): contact held past the transient window, ISO/TS 15066
                        judged for the scenario's hand. (Not clamp_hand.ini: its hand-sized box
                        lies beside cuff 3's ToF rays, and the supervisor reports an implausible
                        capacitive/ToF pair there, a false detection noted in issue 13's note.)
  moving_obstacle  3.5 s  collision avoidance on, a forearm comes to 0.124 m: QP rows bind
  stop             3.5 s  moving_obstacle with controller.qp_max_iter=0: a QP that needs a single
                        step fails, so each cycle with a binding row ends in the stop fallback
                        (exact and slack QP both max_iter)
No run here reaches the slack QP's answer, so qp.mode.slack is 0 and slack_max_mps 0.0: in these
runs perception reports no distance below 0.05 m (a capacitive virtual point, 0.04 m in front of
its module), where the approach limit of (3) is 0 with the default d_s = 0.05 m, so qd = 0
satisfies every row and the exact QP is feasible; host/reactive's unit tests drive the slack
path. The one null, measured.peak_t_s of the runs without contact, is null because there is no
peak to date.
"""
import math

import lcm
import numpy as np
import pytest
from cuffsafe import (cycle_t, event_t, impedance_t, manip_t, proximity_t, qp_t, robot_state_t, run_t,
                      world_stats_t)

from hostrun import ROBOT_HOST, report, run_sil

# name: (scenario file, plant seconds, --set overrides, what the run makes true)
RUNS = {
    "approach": ("approach", 2.0, (), dict(seed=1, contact=False, rows=False, stop=False, judged=False)),
    "impact": ("impact", 4.0, (), dict(seed=3, contact=True, rows=False, stop=False, judged=False)),
    "clamped_hand": ("impact", 4.5, ("obstacle0.body_region=hand", "obstacle0.contact=clamped",
                                     "obstacle0.recoil_dir=1,0,0"),
                     dict(seed=3, contact=True, rows=False, stop=False, judged=True)),
    "moving_obstacle": ("moving_obstacle", 3.5, (), dict(seed=5, contact=False, rows=True, stop=False,
                                                        judged=False)),
    "stop": ("moving_obstacle", 3.5, ("controller.qp_max_iter=0",), dict(seed=5, contact=False, rows=True, stop=True,
                                                                        judged=False)),
}
DECODE = {"CUFF_ROBOT_STATE": robot_state_t, "CUFF_PROXIMITY": proximity_t, "CUFF_IMPEDANCE": impedance_t,
          "CUFF_QP": qp_t, "CUFF_CYCLE": cycle_t, "CUFF_EVENT": event_t, "CUFF_RUN": run_t,
          "CUFF_MANIP": manip_t, "CUFF_WORLD_STATS": world_stats_t}
PER_CYCLE = ("CUFF_ROBOT_STATE", "CUFF_PROXIMITY", "CUFF_IMPEDANCE", "CUFF_QP", "CUFF_MANIP", "CUFF_CYCLE")
K_MIN, K_MAX = 25.0, 1000.0      # the scenarios' k_min_nm_rad, k_max_nm_rad
FREE_M = 0.3                     # free motion: every link farther than this (docs/telemetry.md)
HAND = dict(quasi_static_force_n=140.0, transient_force_n=280.0, effective_mass_kg=0.6,
            spring_constant_n_per_mm=75.0, transferred_energy_j=280.0 ** 2 / (2 * 75e3))
CONTACT_N = 0.5                  # iso15066: contact above this force


def m_u_at_first_contact(r):
    """The newest finite manip_t.effective_mass_kg at or before the first state in contact."""
    t_first = r.msgs["CUFF_ROBOT_STATE"][int(np.flatnonzero(r.force > CONTACT_N)[0])].utime
    return [m.effective_mass_kg for m in r.msgs["CUFF_MANIP"]
            if m.utime <= t_first and math.isfinite(m.effective_mass_kg)][-1]


def manip_at_first_contact(r):
    """The newest manip_t at or before the first state in contact."""
    t_first = r.msgs["CUFF_ROBOT_STATE"][int(np.flatnonzero(r.force > CONTACT_N)[0])].utime
    return [m for m in r.msgs["CUFF_MANIP"] if m.utime <= t_first][-1]


def finite_or_none(x):
    return x if math.isfinite(x) else None


def k_at_first_contact(r):
    """K of the joints moving the anticipated contact link, at the first contact's cycle."""
    i = int(np.flatnonzero(r.force > CONTACT_N)[0])
    return list(r.k[i][: manip_at_first_contact(r).link])


def recoveries(r, frac=0.95):
    """(recovery times s, unrecovered count, mask of the recovery cycles): from each cycle at which
    free motion begins after a near stretch with some K below frac x K_max, to the first cycle with
    every K >= frac x K_max (the obstacle returning first, or the run ending, is unrecovered)."""
    ok = (r.k >= frac * r.k.max()).all(axis=1)
    times, unrec, mask, low = [], 0, np.zeros(r.n, dtype=bool), False
    for i in range(r.n):
        if not r.free[i]:
            low = low or not ok[i]
        elif i > 0 and not r.free[i - 1] and low:
            low = False
            j = next((j for j in range(i, r.n) if not r.free[j] or ok[j]), r.n)
            if j < r.n and ok[j]:
                times.append(r.t_s[j] - r.t_s[i])
                mask[i:j] = True
            else:
                unrec += 1
    return times, unrec, mask


def m_c_in_band(r, s, band=0.025):
    """Mean manip_t.m_c over the samples within band of distance s (None if none)."""
    vals = [m.m_c for m in r.msgs["CUFF_MANIP"] if abs(m.distance_m - s) <= band]
    return float(np.mean(vals)) if vals else None


class Run:
    """One robot-host run: its report, its log decoded here, and what the scenario makes true."""

    def __init__(self, name, log, rep, scenario, duration_s, expect):
        self.name, self.log, self.rep, self.scenario, self.duration_s = name, log, rep, scenario, duration_s
        self.n = int(round(duration_s * 1000))  # control cycles of 1 ms
        self.__dict__.update(expect)
        self.msgs = {ch: [] for ch in DECODE}
        self.counts = {}
        for ev in lcm.EventLog(str(log), "r"):
            self.counts[ev.channel] = self.counts.get(ev.channel, 0) + 1
            if ev.channel in DECODE:
                self.msgs[ev.channel].append(DECODE[ev.channel].decode(ev.data))
        st, px, im, qp, cy = (self.msgs[c] for c in ("CUFF_ROBOT_STATE", "CUFF_PROXIMITY", "CUFF_IMPEDANCE",
                                                     "CUFF_QP", "CUFF_CYCLE"))
        self.near_01 = any(m.distance_m < 0.1 for m in self.msgs["CUFF_MANIP"])
        self.e_sum = np.array([m.e_sum_rad for m in st])
        self.task_err = np.array([math.dist(m.tcp_pos_m, m.tcp_ref_m) for m in st])
        self.force = np.array([m.contact_force_n for m in st])
        self.t_s = np.array([m.utime for m in st]) / 1e6
        # robot-host publishes the state and the proximity of a cycle with the same utime
        assert [m.utime for m in st] == [m.utime for m in px]
        self.free = np.array([min(m.link_distance_m) > FREE_M for m in px])
        self.k = np.array([m.k_nm_rad for m in im])
        self.tank = np.array([m.tank_energy_j for m in im])
        self.mode = np.array([m.mode for m in qp])
        self.n_rows = np.array([m.n_constraints for m in qp])
        self.exact = np.array([m.exact_status for m in qp])
        self.slack = np.array([m.slack_status for m in qp])
        self.solve_us = np.array([m.solve_us for m in qp], dtype=np.float32).astype(float)
        self.compute_us = np.array([m.compute_us for m in cy], dtype=np.float32).astype(float)
        assert [m.utime for m in qp] == [m.utime for m in cy]
        # contact episodes (runs of samples above CONTACT_N), as a plain loop: (start, end) indices
        self.episodes, start = [], None
        for i, f in enumerate(list(self.force) + [0.0]):
            if f > CONTACT_N and start is None:
                start = i
            elif f <= CONTACT_N and start is not None:
                self.episodes.append((start, i))
                start = None

    @property
    def n_stop(self):
        return int((self.mode == qp_t.MODE_STOP).sum())

    def longest_contact_s(self):
        return max((self.t_s[b - 1] - self.t_s[a] for a, b in self.episodes), default=0.0)

    def sustained_force_n(self, window_s=0.5):
        """Largest force more than window_s into a contact episode."""
        return max((f for a, b in self.episodes for t, f in zip(self.t_s[a:b], self.force[a:b])
                    if t - self.t_s[a] > window_s), default=0.0)

    def rep_at(self, dotted):
        """The report's object at a dotted key."""
        obj = self.rep
        for part in dotted.split("."):
            obj = obj[part]
        return obj


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    assert ROBOT_HOST.is_file(), f"{ROBOT_HOST} missing: run 'make'"
    d = tmp_path_factory.mktemp("reportkeys")
    out = {}
    for name, (scenario, duration_s, sets, expect) in RUNS.items():
        log = d / f"{name}.lcm"
        r = run_sil(log, scenario, *sets, duration=duration_s, timeout=120)
        assert r.returncode == 0, f"{name}: {r.stderr}"
        out[name] = Run(name, log, report(log), scenario, duration_s, expect)
    return out


def flatten(obj, prefix=""):
    """{dotted key: value} of the report's leaves: nested dicts are opened, except the one whose keys
    are data (unknown_channels: channel names); lists are leaves."""
    out = {}
    for k, v in obj.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and key != "unknown_channels":
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


# ---------------------------------------------------------------- type checks


def flt(v):
    return type(v) is float and math.isfinite(v)


def cnt(v):
    return type(v) is int and v >= 0


def nearest_rank(v, p):
    """numpy's nearest-rank percentile (method="inverted_cdf"): tools/report's definition."""
    return np.percentile(v, p, method="inverted_cdf")


def eq(a, b):
    """Equal to the log: the report computes in float64 what the log holds."""
    return flt(a) and a == pytest.approx(b, rel=1e-12, abs=1e-12)


# ---------------------------------------------------------------- checks, one per key


def contacts_ok(v, r):
    m = r.rep["iso_ts_15066"]["measured"]
    keys = {"t_s", "duration_s", "peak_force_n", "sustained_force_n", "transferred_energy_j", "pass"}
    return (type(v) is list and len(v) == m["contact_episodes"]
            and all(set(c) == keys and type(c["pass"]) is bool and all(flt(c[k]) for k in keys - {"pass"})
                    and 0.0 <= c["t_s"] <= r.duration_s and 0.0 <= c["sustained_force_n"] <= c["peak_force_n"]
                    for c in v)
            and (not v or max(c["peak_force_n"] for c in v) == m["peak_force_n"]))


def solve_us_max_ok(v, r):
    # every cycle's QP time lies inside that cycle's controller compute time (the same clock;
    # compute_us is in whole microseconds, read twice: up to 1 us short)
    return (flt(v) and v >= r.rep["qp"]["solve_us"]["p99"] and eq(v, r.solve_us.max())
            and bool((r.solve_us <= r.compute_us + 1.0).all()))


def peak_t_ok(v, r):
    if not r.contact:
        return v is None  # no contact: no peak to date
    return flt(v) and 0.0 < v < r.duration_s and v == pytest.approx(r.t_s[np.argmax(r.force)])


def iso_pass_ok(v, r):
    crit = r.rep["iso_ts_15066"]["criteria"]
    return type(v) is bool and v == all(c["pass"] for c in crit.values()) and (r.contact or v is True)


def crit(name, limit_key, limit, value):
    """The three checks of one ISO criterion: its limit, its value (from measured), its pass."""
    unit = limit_key.split("_")[1]
    return {
        f"iso_ts_15066.criteria.{name}.{limit_key}": lambda v, r: eq(v, limit),
        f"iso_ts_15066.criteria.{name}.value_{unit}": lambda v, r: eq(v, r.rep["iso_ts_15066"]["measured"][value]),
        f"iso_ts_15066.criteria.{name}.pass": lambda v, r: type(v) is bool and v == (
            r.rep["iso_ts_15066"]["measured"][value] <= limit),
    }


def status_counts(field, expected):
    """Checks of qp.<field>.<outcome>: the count of that code in the log, and what the run makes true."""
    return {f"qp.{field}.{name}": (lambda name, code: lambda v, r: cnt(v)
                                   and v == int((getattr(r, field.split("_")[0]) == code).sum())
                                   and v == expected[name](r))(name, code)
            for name, code in (("optimal", qp_t.STATUS_OPTIMAL), ("infeasible", qp_t.STATUS_INFEASIBLE),
                               ("max_iter", qp_t.STATUS_MAX_ITER), ("not_convex", qp_t.STATUS_NOT_CONVEX),
                               ("invalid", qp_t.STATUS_INVALID), ("not_solved", qp_t.STATUS_NOT_SOLVED))}


def zero(r):
    return 0


def stat_checks(prefix, values_of, lo, hi, n_of):
    """median / p99 / max / n of one _stats object: the log's figures, ordered, within [lo, hi]."""
    return {
        f"{prefix}.median": lambda v, r: flt(v) and lo <= v <= hi and eq(v, nearest_rank(values_of(r), 50)),
        f"{prefix}.p99": lambda v, r: flt(v) and v >= r.rep_at(prefix)["median"] and eq(v, nearest_rank(values_of(r), 99)),
        f"{prefix}.max": lambda v, r: flt(v) and v >= r.rep_at(prefix)["p99"] and eq(v, values_of(r).max()),
        f"{prefix}.n": lambda v, r: cnt(v) and v == n_of(r),
    }


CHECKS = {
    "log": lambda v, r: v == str(r.log),
    "run.scenario": lambda v, r: v == r.scenario == r.msgs["CUFF_RUN"][0].scenario,
    "run.mode": lambda v, r: v == "sil lockstep",
    "run.impedance_mode": lambda v, r: v == "variable",
    "run.seed": lambda v, r: type(v) is int and v == r.seed,
    "run.finished": lambda v, r: v is True and r.msgs["CUFF_RUN"][-1].finished,
    # the shipped model does not make MuJoCo warn: no physics_warning event, null
    # (test_robot_host_sil has the run that warns)
    "run.physics_warning": lambda v, r: v is None and not [
        e for e in r.msgs.get("CUFF_EVENT", []) if e.kind == "physics_warning"],
    "duration_s": lambda v, r: flt(v) and v == pytest.approx(r.duration_s, abs=1e-9),
    **{f"samples.{ch}": (lambda ch: lambda v, r: cnt(v) and v == r.n == r.counts[ch])(ch) for ch in PER_CYCLE},
    # node health at every SYNC (cycle k % 10 == 0), one per cuff
    "samples.CUFF_NODE_HEALTH": lambda v, r: cnt(v) and v == 3 * math.ceil(r.n / 10) == r.counts["CUFF_NODE_HEALTH"],
    # a clean run has two events: its start and its end
    "samples.CUFF_EVENT": lambda v, r: v == 2 and [e.kind for e in r.msgs["CUFF_EVENT"]] == ["run_start", "run_end"],
    "samples.CUFF_RUN": lambda v, r: v == 2 == len(r.msgs["CUFF_RUN"]),
    "samples.CUFF_WORLD_STATS": lambda v, r: v == 1 == len(r.msgs["CUFF_WORLD_STATS"]),
    "unknown_channels": lambda v, r: v == {} and set(r.counts) <= set(r.rep["samples"]),
    # the world's counts at the run's end (world_stats_t): a step per cycle; these runs command
    # nothing past the torque limits (test_robot_host_sil has one that does) and nothing
    # non-finite; the plant skips collision passes only where no contact is possible
    "world.steps": lambda v, r: cnt(v) and v == r.n == r.msgs["CUFF_WORLD_STATS"][0].steps,
    "world.torque_saturations": lambda v, r: v == 0 == sum(r.msgs["CUFF_WORLD_STATS"][0].torque_saturations),
    "world.torque_saturations_per_joint": lambda v, r: v == [0] * 7
    and v == list(r.msgs["CUFF_WORLD_STATS"][0].torque_saturations),
    "world.bad_commands": lambda v, r: v == 0 == r.msgs["CUFF_WORLD_STATS"][0].bad_commands,
    "world.physics_warnings": lambda v, r: v == 0 == r.msgs["CUFF_WORLD_STATS"][0].physics_warnings,
    "world.collision_skips": lambda v, r: cnt(v) and v <= r.n and v == r.msgs["CUFF_WORLD_STATS"][0].collision_skips
    and (v < r.n if r.contact else True),
    # free motion tracks the reference to a few mrad (e = sum over 7 joints)
    "e_sum_max_free_rad": lambda v, r: flt(v) and 0.0 < v < 0.01 and eq(v, r.e_sum[r.free].max()),
    "e_sum_rms_free_rad": lambda v, r: flt(v) and 0.0 < v <= r.rep["e_sum_max_free_rad"]
    and eq(v, math.sqrt(np.mean(r.e_sum[r.free] ** 2))),
    "free_samples": lambda v, r: cnt(v) and 0 < v < r.n and v == int(r.free.sum()),
    "e_sum_max_rad": lambda v, r: flt(v) and v >= r.rep["e_sum_max_free_rad"] and eq(v, r.e_sum.max()),
    # every run sees its obstacle (1e3 m would mean nothing seen); without contact it stays off it
    "min_distance_m": lambda v, r: flt(v) and 0.0 <= v < 1.0 and (r.contact or v >= 0.04)
    and eq(v, min(m.min_distance_m for m in r.msgs["CUFF_PROXIMITY"])),
    # softened towards k_min where an obstacle is near (only approach's 2 s stay nearly stiff)
    "stiffness_min_nm_per_rad": lambda v, r: flt(v) and K_MIN <= v <= K_MAX and eq(v, r.k.min())
    and (r.name == "approach" or v == K_MIN),
    "stiffness_max_nm_per_rad": lambda v, r: v == K_MAX and eq(v, r.k.max()),
    "tank_energy_min_j": lambda v, r: flt(v) and r.rep["tank_energy_floor_j"] <= v <= r.msgs["CUFF_IMPEDANCE"][0].tank_max_j
    and eq(v, r.tank.min()),
    "tank_energy_floor_j": lambda v, r: flt(v) and v > 0.0 and eq(v, min(m.tank_floor_j for m in r.msgs["CUFF_IMPEDANCE"])),
    "tank_below_floor_samples": lambda v, r: v == 0,
    "refused_increases": lambda v, r: cnt(v) and v == r.msgs["CUFF_IMPEDANCE"][-1].refused_increases,
    # issue 15: the tank guards every run here; stiffness recovery after the obstacle leaves
    "stability": lambda v, r: v == "tank" == r.msgs["CUFF_IMPEDANCE"][0].stability,
    "stiffness_injected_j": lambda v, r: flt(v) and v > 0.0 and eq(v, float(sum(
        m.k_work_j for m in r.msgs["CUFF_IMPEDANCE"] if m.k_work_j > 0))),
    "schedule": lambda v, r: v == "distance" == r.msgs["CUFF_IMPEDANCE"][0].schedule,
    # the runs that soften below 500 Nm/rad do so for a while, not for all of it
    "stiffness_soft_time_s": lambda v, r: flt(v) and 0.0 <= v < r.duration_s
    and (v > 0.0) == bool((r.k < 500.0).any())
    and v == pytest.approx(0.001 * int((r.k[:-1] < 500.0).any(axis=1).sum()), abs=1e-9),
    "stiffness_at_contact_nm_per_rad": lambda v, r: (v is None) if not r.contact else (
        flt(v) and K_MIN <= v <= K_MAX and v == max(k_at_first_contact(r))),
    "stiffness_recovery_s.n": lambda v, r: cnt(v) and v == len(recoveries(r)[0]),
    "stiffness_recovery_s.first_s": lambda v, r: (v is None) if not recoveries(r)[0] else (
        flt(v) and 0.0 <= v < r.duration_s and v == pytest.approx(recoveries(r)[0][0], abs=1e-9)),
    "stiffness_recovery_s.max_s": lambda v, r: (v is None) if not recoveries(r)[0] else (
        flt(v) and v == pytest.approx(max(recoveries(r)[0]), abs=1e-9)),
    "stiffness_recovery_s.unrecovered": lambda v, r: cnt(v) and v == recoveries(r)[1],
    "e_sum_rms_recovery_rad": lambda v, r: (v is None) if not recoveries(r)[2].any() else (
        flt(v) and eq(v, math.sqrt(np.mean(r.e_sum[recoveries(r)[2]] ** 2)))),
    "peak_contact_force_n": lambda v, r: flt(v) and eq(v, r.force.max()) and ((v > CONTACT_N) if r.contact else v == 0.0),
    "contact_impulse_ns": lambda v, r: flt(v) and eq(v, r.msgs["CUFF_ROBOT_STATE"][-1].contact_impulse_ns)
    and ((v > 0.0) if r.contact else v == 0.0),
    # m_u at the anticipated contact: every run senses its obstacle, so a finite minimum; an
    # iiwa 7 at its tool or links weighs in at between about half a kilo and a few tens of kilos
    "effective_mass_kg.min": lambda v, r: flt(v) and 0.3 < v < 50.0 and eq(v, min(
        m.effective_mass_kg for m in r.msgs["CUFF_MANIP"] if math.isfinite(m.effective_mass_kg))),
    "effective_mass_kg.at_first_contact": lambda v, r: (v is None) if not r.contact else (
        flt(v) and r.rep["effective_mass_kg"]["min"] <= v < 50.0 and eq(v, m_u_at_first_contact(r))),
    # Fig. 7's scalar near the obstacle: mean m_c while it is closer than 0.1 m (null if never)
    "m_c_near_mean": lambda v, r: (v is None) if not r.near_01 else (
        flt(v) and v > 0.0 and eq(v, float(np.mean([m.m_c for m in r.msgs["CUFF_MANIP"] if m.distance_m < 0.1])))),
    # PFL at the newest manip_t at or before the first contact (v_max inf with PFL off: null)
    "pfl_at_first_contact.v_max_m_s": lambda v, r: (v is None) if not r.contact else (
        v == finite_or_none(manip_at_first_contact(r).pfl_v_max_m_s)),
    "pfl_at_first_contact.approach_speed_m_s": lambda v, r: (v is None) if not r.contact else (
        flt(v) and v == manip_at_first_contact(r).approach_speed_m_s),
    "effective_mass_kg.near_mean": lambda v, r: (v is None) if not r.near_01 else (
        flt(v) and r.rep["effective_mass_kg"]["min"] <= v < 50.0 and eq(v, float(np.mean(
            [m.effective_mass_kg for m in r.msgs["CUFF_MANIP"] if m.distance_m < 0.1
             and math.isfinite(m.effective_mass_kg)])))),
    # Fig. 7 read at 0.3 / 0.2 / 0.1 m: the mean m_c within 25 mm of each distance
    **{f"m_c_by_distance.{s:.1f}": (lambda s: lambda v, r: eq(v, m_c_in_band(r, s)) if m_c_in_band(r, s)
                                    is not None else v is None)(s) for s in (0.3, 0.2, 0.1)},
    # the flange's distance from the task's reference: a few mm in free motion, more where the
    # robot turned soft near the obstacle (or touched it); max >= rms
    "task_error.rms_m": lambda v, r: flt(v) and 0.0 < v < 0.1 and eq(v, math.sqrt(np.mean(r.task_err ** 2))),
    "task_error.max_m": lambda v, r: flt(v) and v >= r.rep["task_error"]["rms_m"] and eq(v, r.task_err.max()),
    "task_error.rms_free_m": lambda v, r: flt(v) and 0.0 < v < 0.01
    and eq(v, math.sqrt(np.mean(r.task_err[r.free] ** 2))),
    "faults": lambda v, r: v == [],  # nothing injected: a fault here would be a false detection
    # lockstep: the controller's compute time, well inside the 1 ms cycle
    **stat_checks("cycle_time_us", lambda r: r.compute_us, 0.5, 1000.0, lambda r: r.n),
    "cycle_time_us.source": lambda v, r: v == "compute_us",
    "cycle_time_us.overruns": lambda v, r: v == 0,
    # lockstep has no schedule: robot-host reports no jitter
    "cycle_time_us.jitter_us.median": lambda v, r: v == 0.0,
    "cycle_time_us.jitter_us.p99": lambda v, r: v == 0.0,
    "cycle_time_us.jitter_us.max": lambda v, r: v == 0.0,
    "cycle_time_us.jitter_us.n": lambda v, r: v == r.n,
    # the QP: one qp_t a cycle; the three modes and each QP's outcomes each add up to the cycles
    "qp.cycles": lambda v, r: v == r.n == len(r.msgs["CUFF_QP"])
    and all(sum(r.rep["qp"][f].values()) == v for f in ("mode", "exact_status", "slack_status")),
    # the exact QP every cycle (the input is finite), the slack QP in each stop cycle
    "qp.solves": lambda v, r: cnt(v) and v == r.n + r.n_stop
    and v == int((r.exact != qp_t.STATUS_NOT_SOLVED).sum() + (r.slack != qp_t.STATUS_NOT_SOLVED).sum()),
    "qp.mode.exact": lambda v, r: cnt(v) and v == int((r.mode == qp_t.MODE_EXACT).sum()) == r.n - r.n_stop,
    "qp.mode.slack": lambda v, r: v == 0 == int((r.mode == qp_t.MODE_SLACK).sum()),  # see the docstring
    # qp_max_iter=0: a stop whenever a row binds, so only in cycles with obstacle rows and in a
    # good part of them (640 of the 1940 cycles with rows, 3500 in all, since issue 14 gated the
    # safe-configuration term; 0.1 n is the floor); otherwise none
    "qp.mode.stop": lambda v, r: cnt(v) and v == r.n_stop and (
        (0.1 * r.n < v <= int((r.n_rows > 0).sum()) and not ((r.mode == qp_t.MODE_STOP) & (r.n_rows == 0)).any())
        if r.stop else v == 0),
    **status_counts("exact_status", {"optimal": lambda r: r.n - r.n_stop, "infeasible": zero,
                                     "max_iter": lambda r: r.n_stop, "not_convex": zero, "invalid": zero,
                                     "not_solved": zero}),
    **status_counts("slack_status", {"optimal": zero, "infeasible": zero, "max_iter": lambda r: r.n_stop,
                                     "not_convex": zero, "invalid": zero, "not_solved": lambda r: r.n - r.n_stop}),
    "qp.slack_max_mps": lambda v, r: v == 0.0 and max(m.slack for m in r.msgs["CUFF_QP"]) == 0.0,
    # a binding row takes the solver a step; with no rows (or no step allowed) none is taken
    "qp.iterations_max": lambda v, r: cnt(v) and v == max(m.iterations for m in r.msgs["CUFF_QP"])
    and ((1 <= v <= 50) if r.rows and not r.stop else v == 0),
    # measured (0 on real logs before issue 12): a solve takes ~0.2-1 us here; a median outside
    # 0.01-100 us would be a unit or clock error, a p99 over a whole 1 ms cycle a real problem
    "qp.solve_us.median": lambda v, r: flt(v) and 0.01 < v < 100.0 and eq(v, nearest_rank(r.solve_us, 50)),
    "qp.solve_us.p99": lambda v, r: flt(v) and r.rep["qp"]["solve_us"]["median"] <= v < 1000.0
    and eq(v, nearest_rank(r.solve_us, 99)),
    "qp.solve_us.max": solve_us_max_ok,
    "qp.solve_us.n": lambda v, r: v == r.n and bool((r.solve_us > 0.0).all()),  # every cycle solved and timed
    "qp.solve_us_p99": lambda v, r: v == r.rep["qp"]["solve_us"]["p99"],
    # ISO/TS 15066 for the body region of the scenario's obstacle (clamp_hand: the hand); the
    # others' obstacles are objects: not judged, and the report says so
    "iso_ts_15066.body_region": lambda v, r: v == "hand" if r.judged else v is None,
    "iso_ts_15066.body_region_source": lambda v, r: v == "scenario",
    "iso_ts_15066.body_region_description": lambda v, r: v == "hands and fingers",
    "iso_ts_15066.source": lambda v, r: type(v) is str and v.startswith("ISO/TS 15066:2016, Annex A: Table A.2")
    and v.endswith("values as commonly published"),
    **{f"iso_ts_15066.limits.{k}": (lambda x: lambda v, r: eq(v, x))(x) for k, x in HAND.items()},
    "iso_ts_15066.measured.peak_force_n": lambda v, r: eq(v, r.rep["peak_contact_force_n"]),
    "iso_ts_15066.measured.peak_t_s": peak_t_ok,
    # impact pushes on after the hit: force held beyond the 0.5 s transient window
    "iso_ts_15066.measured.sustained_force_n": lambda v, r: flt(v) and 0.0 <= v <= r.rep["peak_contact_force_n"]
    and eq(v, r.sustained_force_n()) and ((v > CONTACT_N) if r.contact else v == 0.0),
    "iso_ts_15066.measured.transferred_energy_j": lambda v, r: eq(v, r.rep["peak_contact_force_n"] ** 2 / (2 * 75e3)),
    "iso_ts_15066.measured.contact_episodes": lambda v, r: cnt(v) and v == len(r.episodes)
    and ((v >= 1) if r.contact else v == 0),
    "iso_ts_15066.measured.longest_contact_s": lambda v, r: flt(v) and eq(v, r.longest_contact_s())
    and ((0.5 < v <= r.duration_s) if r.contact else v == 0.0),
    "iso_ts_15066.contacts": contacts_ok,
    "iso_ts_15066.transient_window_s": lambda v, r: v == 0.5,
    "iso_ts_15066.contact_threshold_n": lambda v, r: v == CONTACT_N,
    **crit("transient_force", "limit_n", HAND["transient_force_n"], "peak_force_n"),
    **crit("quasi_static_force", "limit_n", HAND["quasi_static_force_n"], "sustained_force_n"),
    **crit("transferred_energy", "limit_j", HAND["transferred_energy_j"], "transferred_energy_j"),
    "iso_ts_15066.pass": lambda v, r: iso_pass_ok(v, r) if r.judged else v is None,
    "iso_ts_15066.not_judged": lambda v, r: type(v) is list and len(v) == 1
    and v[0].startswith("pressure" if r.judged else "not a body region"),
}
# Keys of a judged contact only; the four of ISO_BOTH are in either report.
ISO_BOTH = {f"iso_ts_15066.{k}" for k in ("body_region", "body_region_source", "pass", "not_judged")}
JUDGED_ONLY = {k for k in CHECKS if k.startswith("iso_ts_15066.")} - ISO_BOTH


def checked_keys(r):
    return set(CHECKS) - (set() if r.judged else JUDGED_ONLY)


@pytest.mark.parametrize("name", RUNS)
def test_every_key_has_a_check(runs, name):
    keys, want = set(flatten(runs[name].rep)), checked_keys(runs[name])
    assert not keys - want, f"report keys without a check here: {sorted(keys - want)}"
    assert not want - keys, f"checks of keys the report does not give: {sorted(want - keys)}"


@pytest.mark.parametrize("name", RUNS)
def test_every_key_is_true_of_the_run(runs, name):
    r = runs[name]
    bad = {k: v for k, v in flatten(r.rep).items() if k in CHECKS and not CHECKS[k](v, r)}
    assert not bad, f"{name}: keys whose value is not what the run makes true: {bad}"


def wrong(v):
    """A value that differs from v (and is of v's type where it has one)."""
    if v is None:
        return 0.0
    if type(v) is bool:
        return not v
    if type(v) is int:
        return v + 1
    if type(v) is float:
        return 1.5 * v + 1.0
    if type(v) is str:
        return v + "?"
    if type(v) is list:
        return v + [{"kind": "bogus"}]
    return {**v, "BOGUS": 1}


@pytest.mark.parametrize("name", RUNS)
def test_no_check_accepts_a_wrong_value(runs, name):
    """The checks are not vacuous: each rejects its key's value changed."""
    r = runs[name]
    lax = [k for k, v in flatten(r.rep).items() if k in CHECKS and CHECKS[k](wrong(v), r)]
    assert not lax, f"{name}: checks that accept a wrong value: {lax}"
