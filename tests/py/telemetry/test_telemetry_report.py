"""tools/report on synthetic logs with known ground truth, and on bad, truncated and garbage logs."""
import bisect
import json
import math
import pathlib
import subprocess

import lcm
import numpy as np
import pytest

import telemetry_synth as synth

ROOT = pathlib.Path(__file__).resolve().parents[3]
REPORT = ROOT / "tools" / "report"


def nearest_rank(v, p):
    """numpy's nearest-rank percentile (method="inverted_cdf"): tools/report's definition."""
    return np.percentile(v, p, method="inverted_cdf")


def run_report(*args):
    return subprocess.run([str(REPORT), *map(str, args)], capture_output=True, text=True, timeout=120)


def report_of(path, *args):
    r = run_report(path, *args)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def f32(x):
    """cycle_t and qp_t carry float fields: compare against what the log holds."""
    return np.asarray(x, dtype=np.float32).astype(float)


def expected_free(truth, max_age_us=100_000, free_m=0.3):
    """Oracle of the free-motion samples, written as a plain loop (not the tool's searchsorted)."""
    pu = list(truth["prox_utimes"])
    out = []
    for u in truth["state_utimes"]:
        j = bisect.bisect_right(pu, u) - 1
        out.append(j >= 0 and u - pu[j] <= max_age_us and all(x > free_m for x in truth["prox_link_m"][j]))
    return np.array(out)


@pytest.fixture(scope="module")
def variable_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("rep") / "variable.lcm"
    truth = synth.write_run(path)
    return path, truth, report_of(path)


def test_scalar_keys_match_ground_truth(variable_run):
    _, truth, rep = variable_run
    assert rep["duration_s"] == pytest.approx((truth["n"] - 1) / 1000)
    assert rep["min_distance_m"] == pytest.approx(truth["distance_m"][::10].min())
    assert rep["min_distance_m"] < 0.11
    assert rep["stiffness_min_nm_per_rad"] == pytest.approx(truth["k_nm_rad"].min())
    assert rep["stiffness_max_nm_per_rad"] == pytest.approx(truth["k_nm_rad"].max())
    assert rep["tank_energy_min_j"] == pytest.approx(truth["tank_j"].min())
    assert rep["tank_energy_floor_j"] == pytest.approx(truth["tank_floor_j"])
    assert rep["tank_below_floor_samples"] == 0
    assert rep["peak_contact_force_n"] == pytest.approx(truth["force_n"].max())
    assert rep["contact_impulse_ns"] == pytest.approx(truth["impulse_ns"][-1])
    assert rep["run"] == {"scenario": "approach", "mode": "sil/lockstep", "impedance_mode": "variable",
                          "seed": 7, "finished": True, "physics_warning": None}
    assert rep["samples"]["CUFF_ROBOT_STATE"] == truth["n"]


@pytest.mark.parametrize("prox_period_ms", [10, 250])
def test_free_motion_error_uses_newest_fresh_proximity(tmp_path, prox_period_ms):
    path = tmp_path / "free.lcm"
    truth = synth.write_run(path, prox_period_ms=prox_period_ms)
    rep = report_of(path)
    free = expected_free(truth)
    assert 0 < free.sum() < truth["n"]
    e = truth["e_sum_rad"][free]
    assert rep["free_samples"] == int(free.sum())
    assert rep["e_sum_max_free_rad"] == pytest.approx(e.max())
    assert rep["e_sum_rms_free_rad"] == pytest.approx(math.sqrt(np.mean(e ** 2)))
    # near the obstacle e grows: the free-only figures must leave those samples out
    assert rep["e_sum_max_rad"] == pytest.approx(truth["e_sum_rad"].max())
    assert rep["e_sum_max_free_rad"] < rep["e_sum_max_rad"]
    if prox_period_ms == 250:  # 150 ms of every 250 ms have only stale proximity: not free
        assert rep["free_samples"] <= 0.41 * truth["n"]


def test_faults_listed_with_time_and_latency(variable_run):
    _, _, rep = variable_run
    assert rep["faults"] == [
        {"kind": "heartbeat_timeout", "node": 2, "t_s": pytest.approx(0.40), "detect_latency_ms": 12.5},
        {"kind": "crc", "node": 1, "t_s": pytest.approx(0.90), "detect_latency_ms": None},
        {"kind": "stuck_sensor", "node": 3, "t_s": pytest.approx(1.20), "detect_latency_ms": 250.0},
    ]


def test_cycle_time_from_compute_us_in_lockstep(variable_run):
    _, truth, rep = variable_run
    c = rep["cycle_time_us"]
    v = f32(truth["compute_us"])
    assert c["source"] == "compute_us"
    assert c["median"] == pytest.approx(nearest_rank(v, 50))
    assert c["p99"] == pytest.approx(nearest_rank(v, 99))
    assert c["max"] == pytest.approx(v.max())


def test_cycle_time_from_cycle_us_in_realtime(tmp_path):
    path = tmp_path / "rt.lcm"
    truth = synth.write_run(path, realtime=True)
    c = report_of(path)["cycle_time_us"]
    v = f32(truth["cycle_us"])[1:]  # the first cycle's 0 (no period yet) is left out
    assert c["n"] == truth["n"] - 1
    assert c["source"] == "cycle_us"
    assert c["median"] == pytest.approx(nearest_rank(v, 50)) and 990 < c["median"] < 1010
    assert c["p99"] == pytest.approx(nearest_rank(v, 99))
    assert c["max"] == pytest.approx(v.max())


def test_qp_summary(variable_run):
    _, truth, rep = variable_run
    q = rep["qp"]
    n = truth["n"]
    assert q["cycles"] == n
    # the slack QP ran in the 5 slack and the 2 max_iter cycles; no QP at all in the bad-input one
    assert q["solves"] == (n - 1) + 7
    assert q["mode"] == {"exact": n - 8, "slack": 5, "stop": 3}
    assert q["exact_status"] == {"optimal": n - 8, "infeasible": 5, "max_iter": 2, "not_convex": 0, "invalid": 0,
                                 "not_solved": 1}
    assert q["slack_status"] == {"optimal": 5, "infeasible": 0, "max_iter": 2, "not_convex": 0, "invalid": 0,
                                 "not_solved": n - 7}
    assert q["slack_max_mps"] == pytest.approx(truth["qp_slack"].max()) and q["slack_max_mps"] > 0
    assert q["iterations_max"] == int(truth["qp_iter"].max())
    ran = f32(truth["qp_solve_us"])[truth["qp_exact_status"] != -1]  # the bad-input cycle's 0 is left out
    assert q["solve_us"] == {"median": pytest.approx(nearest_rank(ran, 50)), "p99": pytest.approx(nearest_rank(ran, 99)),
                             "max": pytest.approx(ran.max()), "n": n - 1}
    assert q["solve_us_p99"] == q["solve_us"]["p99"]


def test_iso_ts_15066_hand_pass(variable_run):
    _, _, rep = variable_run
    iso = rep["iso_ts_15066"]
    assert iso["body_region"] == "hand"
    assert iso["limits"]["quasi_static_force_n"] == 140.0
    assert iso["limits"]["transient_force_n"] == 280.0
    assert iso["limits"]["effective_mass_kg"] == 0.6
    assert iso["limits"]["spring_constant_n_per_mm"] == 75.0
    assert iso["limits"]["transferred_energy_j"] == pytest.approx(280.0 ** 2 / (2 * 75e3))
    assert iso["measured"]["peak_force_n"] == pytest.approx(120.0)
    assert iso["measured"]["transferred_energy_j"] == pytest.approx(120.0 ** 2 / (2 * 75e3))
    assert iso["measured"]["contact_episodes"] == 1
    assert iso["measured"]["peak_t_s"] == pytest.approx(1.0)
    (contact,) = iso["contacts"]
    assert contact["peak_force_n"] == pytest.approx(120.0) and contact["pass"] is True
    assert 0.9 < contact["t_s"] < 1.0 and contact["duration_s"] < 0.2
    assert all(c["pass"] for c in iso["criteria"].values()) and iso["pass"] is True


def test_iso_ts_15066_clamping_fails_quasi_static_only(tmp_path):
    path = tmp_path / "clamp.lcm"
    truth = synth.write_run(path, peak_force_n=200.0, plateau_force_n=150.0)
    iso = report_of(path)["iso_ts_15066"]
    crit = iso["criteria"]
    assert crit["transient_force"]["pass"] is True            # 200 N <= 280 N
    assert crit["quasi_static_force"]["value_n"] == pytest.approx(150.0)
    assert crit["quasi_static_force"]["pass"] is False        # 150 N held for 0.8 s > 140 N
    assert iso["measured"]["longest_contact_s"] > 0.5
    assert iso["pass"] is False
    (contact,) = iso["contacts"]
    on = np.flatnonzero(truth["force_n"] > 0.5)  # one contiguous contact: rising flank, plateau
    assert np.all(np.diff(on) == 1)
    assert contact["t_s"] == pytest.approx(truth["t_s"][on[0]])
    assert contact["duration_s"] == pytest.approx(truth["t_s"][on[-1]] - truth["t_s"][on[0]])
    assert contact["pass"] is False
    assert contact["peak_force_n"] == pytest.approx(200.0)


def test_iso_ts_15066_hard_impact_fails_transient_and_energy(tmp_path):
    path = tmp_path / "hard.lcm"
    synth.write_run(path, peak_force_n=300.0)
    crit = report_of(path)["iso_ts_15066"]["criteria"]
    assert crit["transient_force"]["pass"] is False
    assert crit["transferred_energy"]["value_j"] == pytest.approx(300.0 ** 2 / 150e3)
    assert crit["transferred_energy"]["pass"] is False
    assert crit["quasi_static_force"]["pass"] is True


@pytest.mark.parametrize("region,f_qs,m_kg,k", [("lower_arm", 160, 2.0, 40), ("upper_arm", 150, 3.0, 30),
                                                ("chest", 140, 40.0, 25)])
def test_iso_ts_15066_body_region_selectable(tmp_path, region, f_qs, m_kg, k):
    path = tmp_path / "r.lcm"
    synth.write_run(path, peak_force_n=300.0)
    iso = report_of(path, "--body-region", region)["iso_ts_15066"]
    assert iso["body_region"] == region
    assert iso["limits"]["quasi_static_force_n"] == f_qs and iso["limits"]["transient_force_n"] == 2 * f_qs
    assert iso["limits"]["effective_mass_kg"] == m_kg and iso["limits"]["spring_constant_n_per_mm"] == k
    assert iso["criteria"]["transient_force"]["pass"] is (300.0 <= 2 * f_qs)


def test_unknown_body_region_is_rejected(variable_run):
    path, _, _ = variable_run
    r = run_report(path, "--body-region", "foot")
    assert r.returncode == 2 and "foot" in r.stderr and "hand" in r.stderr


event_starts = synth.event_starts


def test_truncated_log_names_file_and_offset(variable_run, tmp_path):
    path, _, _ = variable_run
    data = path.read_bytes()
    starts = event_starts(path)
    cut_event = len(starts) // 2
    bad = tmp_path / "truncated.lcm"
    bad.write_bytes(data[:starts[cut_event] + 40])  # inside that event's payload
    r = run_report(bad)
    assert r.returncode == 1 and r.stdout == ""
    assert str(bad) in r.stderr and f"byte offset {starts[cut_event]}" in r.stderr


def test_garbage_file_is_an_error(tmp_path):
    bad = tmp_path / "garbage.lcm"
    bad.write_bytes(np.random.default_rng(1).integers(0, 256, 4096, dtype=np.uint8).tobytes())
    r = run_report(bad)
    assert r.returncode == 1 and str(bad) in r.stderr and "byte offset 0" in r.stderr


def test_junk_inside_log_is_an_error(variable_run, tmp_path):
    path, _, _ = variable_run
    data = path.read_bytes()
    at = event_starts(path)[100]
    bad = tmp_path / "junk.lcm"
    bad.write_bytes(data[:at] + b"\x00junk!" + data[at:])
    r = run_report(bad)
    assert r.returncode == 1 and str(bad) in r.stderr
    offset = int(r.stderr.split("byte offset ")[1].split(":")[0])
    assert event_starts(path)[99] <= offset <= at  # the event before the junk, or the junk itself


def test_empty_missing_and_foreign_logs_are_errors(tmp_path):
    empty = tmp_path / "empty.lcm"
    empty.write_bytes(b"")
    foreign = tmp_path / "foreign.lcm"
    log = lcm.EventLog(str(foreign), "w")
    log.write_event(1, "OTHER", b"hello")
    log.close()
    for p, why in [(empty, "no LCM events"), (tmp_path / "missing.lcm", "no such file"), (foreign, "no telemetry")]:
        r = run_report(p)
        assert r.returncode == 1, p
        assert str(p) in r.stderr and why in r.stderr


def test_several_logs_give_one_object_per_line_and_errors_do_not_hide_others(variable_run, tmp_path):
    path, _, _ = variable_run
    other = tmp_path / "high.lcm"
    synth.write_run(other, impedance_mode="constant_high")
    bad = tmp_path / "bad.lcm"
    bad.write_bytes(b"not a log at all")
    r = run_report(path, bad, other)
    assert r.returncode == 1 and str(bad) in r.stderr
    objs = [json.loads(line) for line in r.stdout.splitlines()]
    assert [o["log"] for o in objs] == [str(path), str(other)]
    assert objs[1]["run"]["impedance_mode"] == "constant_high"
    assert objs[1]["stiffness_min_nm_per_rad"] == pytest.approx(synth.K_HIGH * 0.5)


def test_payload_of_the_wrong_type_is_an_error_at_its_offset(tmp_path):
    from cuffsafe import event_t, robot_state_t
    p = tmp_path / "wrongtype.lcm"
    log = lcm.EventLog(str(p), "w")
    ev = event_t()
    ev.utime, ev.kind, ev.node, ev.detect_latency_ms, ev.detail = 1, "run_start", 0, -1.0, ""
    log.write_event(1, "CUFF_EVENT", ev.encode())
    log.write_event(2, "CUFF_EVENT", robot_state_t().encode())  # right channel, wrong type
    log.write_event(3, "CUFF_EVENT", ev.encode())
    log.close()
    r = run_report(p)
    assert r.returncode == 1 and str(p) in r.stderr
    assert f"byte offset {event_starts(p)[1]}" in r.stderr and "event_t" in r.stderr


def recovery_loop(free, ok):
    """Oracle of report.recovery_windows, as the plain loop the report used to run: a departure
    is a free sample after a near one, with a not-ok sample among the near ones since the last
    departure; from it, the first sample that is not free or is ok ends it (recovered if ok)."""
    out, low = [], False
    for i in range(len(free)):
        if not free[i]:
            low = low or not ok[i]
            continue
        if i == 0 or free[i - 1] or not low:
            continue
        low = False
        j = i
        while j < len(free) and free[j] and not ok[j]:
            j += 1
        out.append((i, j, bool(j < len(free) and ok[j])))
    return out


@pytest.mark.parametrize("seed", range(40))
def test_recovery_windows_are_the_loops(seed):
    from telemetry.report import recovery_windows
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 400))
    # runs of free / near samples and of ok / not-ok ones, of random lengths, so that
    # departures with and without low samples, recoveries cut by a return and by the end occur
    free = np.repeat(rng.random(n) < 0.5, rng.integers(1, 30, n))[:n]
    ok = np.repeat(rng.random(n) < 0.5, rng.integers(1, 30, n))[:n]
    d, e, r = recovery_windows(free, ok)
    assert list(zip(d.tolist(), e.tolist(), r.tolist())) == recovery_loop(free, ok)


def test_recovery_windows_cover_every_case():
    from telemetry.report import recovery_windows
    # near and low, free and recovering, back at once (2 -> 3), near and low, free till the end
    free = np.array([0, 0, 1, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1], dtype=bool)
    ok = np.array([1, 0, 0, 1, 1, 0, 1, 0, 0, 0, 1, 0, 0], dtype=bool)
    d, e, r = recovery_windows(free, ok)
    # 2: recovered at 3; 7: cut by the near sample 9 (not ok); 11: the run ends first
    assert (d.tolist(), e.tolist(), r.tolist()) == ([2, 7, 11], [3, 9, 13], [True, False, False])
    assert recovery_loop(free, ok) == [(2, 3, True), (7, 9, False), (11, 13, False)]


@pytest.mark.parametrize("dlen", [2**31 - 1, 2**31 - 1000, -5])
def test_absurd_data_length_is_an_error_not_a_crash(variable_run, tmp_path, dlen):
    # lcm's own reader dies of SIGSEGV on a data length near 2^31: read_log checks the header first
    path, _, _ = variable_run
    data = bytearray(path.read_bytes())
    at = event_starts(path)[50]
    data[at + 24:at + 28] = dlen.to_bytes(4, "big", signed=True)
    bad = tmp_path / "absurd.lcm"
    bad.write_bytes(bytes(data))
    r = run_report(bad)
    assert r.returncode == 1 and r.stdout == "", r.stderr
    assert f"{bad} at byte offset {at}: truncated or corrupt log" in r.stderr and f"{dlen}-byte payload" in r.stderr
