"""Sensor faults made by the plant's sensor physics ([sensor_faultN], given with --set), seen
by the whole SIL chain: stimulus encoder, firmware nodes, host supervisor.

A stuck ToF (cuff 2, every module at 500 mm, 2.0-3.0 s) must give stuck_sensor for cuff 2
within 600 ms of 2.0 s and recovered after 3.0 s; stuck capacitive channels (cuff 1, every
module at 5,000,000 counts, 2.0-2.4 s) implausible for cuff 1 within 80 ms (the bounds of
docs/supervisor.md) and recovered after 2.4 s. No other cuff reports anything, the run without
faults reports nothing, and before the window the run is the fault-free one to the bit.
"""
import json
import subprocess

import lcm
import numpy as np
import pytest
from cuffsafe import event_t, run_t

from hostrun import ROBOT_HOST, SCENARIOS, run_sil, series

T0_S = 2.0
FAULTS = {
    "none": [],
    "tof": ["sensor_fault0.kind=stuck_tof", "sensor_fault0.cuff=2", "sensor_fault0.start_s=2",
            "sensor_fault0.end_s=3", "sensor_fault0.tof_mm=500"],
    "cap": ["sensor_fault0.kind=stuck_cap", "sensor_fault0.cuff=1", "sensor_fault0.module=all",
            "sensor_fault0.start_s=2", "sensor_fault0.end_s=2.4", "sensor_fault0.cap_counts=5000000"],
}
# run -> (cuff, kind detected, detection bound ms, fault end s)
EXPECT = {"tof": (2, "stuck_sensor", 600.0, 3.0), "cap": (1, "implausible", 80.0, 2.4)}
RUN_EVENTS = {"run_start", "run_end"}


def read(log):
    events, runs = [], []
    for ev in lcm.EventLog(str(log), "r"):
        if ev.channel == "CUFF_EVENT":
            events.append(event_t.decode(ev.data))
        elif ev.channel == "CUFF_RUN":
            runs.append(run_t.decode(ev.data))
    return events, runs


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("sensor_faults")
    out = {}
    for name, sets in FAULTS.items():
        log = d / f"{name}.lcmlog"
        r = run_sil(log, "free_motion", *sets)
        assert r.returncode == 0, r.stderr
        out[name] = log
    return out


def test_without_faults_nothing_is_reported(runs):
    events, _ = read(runs["none"])
    assert {e.kind for e in events} == RUN_EVENTS, [(e.kind, e.node) for e in events]


@pytest.mark.parametrize("name", sorted(EXPECT))
def test_detected_within_bound_then_recovered_and_no_other_cuff(runs, name):
    cuff, kind, bound_ms, t_end_s = EXPECT[name]
    events, _ = read(runs[name])
    node_events = [e for e in events if e.kind not in RUN_EVENTS]
    assert all(e.node == cuff for e in node_events), [(e.kind, e.node, e.utime) for e in node_events]
    det = [e for e in node_events if e.kind == kind]
    assert det, f"no {kind} for cuff {cuff}: {[(e.kind, e.node) for e in node_events]}"
    latency_ms = (det[0].utime - T0_S * 1e6) / 1e3
    print(f"{name}: {kind} for cuff {cuff} at {det[0].utime / 1e6:.3f} s, {latency_ms:.1f} ms after the fault")
    assert 0.0 <= latency_ms <= bound_ms, latency_ms
    # the fault alone: the expected kind, then recovered after the window, nothing else
    assert {e.kind for e in node_events} == {kind, "recovered"}, [(e.kind, e.utime) for e in node_events]
    rec = [e for e in node_events if e.kind == "recovered"]
    assert len(rec) == 1 and rec[0].utime >= t_end_s * 1e6 and rec[0].utime > det[-1].utime
    print(f"{name}: recovered at {rec[0].utime / 1e6:.3f} s")


@pytest.mark.parametrize("name", sorted(EXPECT))
def test_same_run_before_the_fault(runs, name):
    base, faulted = series(runs["none"]), series(runs[name])
    before = base["t_s"] < T0_S
    assert before.sum() >= 1900
    assert np.array_equal(base["t_s"][before], faulted["t_s"][before])
    assert np.array_equal(base["q"][before], faulted["q"][before])
    assert np.array_equal(base["k"][before], faulted["k"][before])


def test_run_settings_list_the_faults(runs):
    _, rs = read(runs["tof"])
    faults = json.loads(rs[0].settings_json)["sensor_faults"]
    assert faults == [{"section": "sensor_fault0", "kind": "stuck_tof", "cuff": 2, "module": -1, "start_s": 2,
                       "end_s": 3, "tof_mm": 500, "cap_counts": 0}]
    _, rs = read(runs["none"])
    assert json.loads(rs[0].settings_json)["sensor_faults"] == []


@pytest.mark.parametrize("sets,needle", [
    (["sensor_fault0.kind=stuck_tof", "sensor_fault0.cuff=4"], "[sensor_fault0] cuff: '4' is not an integer in 1..3"),
    (["sensor_fault0.kind=stuck_tof", "sensor_fault0.cuff=2", "sensor_fault0.end_s=3"],
     "[sensor_fault0] missing required key 'start_s'"),
    (["sensor_fault0.kind=stuck_cap", "sensor_fault0.cuff=1", "sensor_fault0.start_s=1", "sensor_fault0.end_s=2",
      "sensor_fault0.tof_mm=500"], "key 'tof_mm' is for kind stuck_tof only"),
    (["sensor_fault5.kind=stuck_tof"], "unknown section [sensor_fault5] (sensor_fault0..sensor_fault3)"),
])
def test_bad_fault_set_named(sets, needle):
    cmd = [str(ROBOT_HOST), "--sil", "--scenario", str(SCENARIOS / "free_motion.ini")]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and needle in r.stderr, r.stderr
