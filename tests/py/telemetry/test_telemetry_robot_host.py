"""tools/report and tools/plot on a log recorded from robot-host itself (SIL, lockstep, short run).

Cross-checks the report against the log decoded directly with the generated Python types, so a
mismatch between what robot-host publishes and what the tools read shows up here.
"""
import json
import pathlib
import subprocess

import lcm
import numpy as np
import pytest
from cuffsafe import impedance_t, proximity_t, robot_state_t, run_t

ROOT = pathlib.Path(__file__).resolve().parents[3]
ROBOT_HOST = ROOT / "build" / "bin" / "robot-host"
DURATION_S = 0.5


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    assert ROBOT_HOST.is_file(), f"{ROBOT_HOST} missing: run 'make'"
    log = tmp_path_factory.mktemp("rh") / "approach.lcm"
    r = subprocess.run([str(ROBOT_HOST), "--scenario", str(ROOT / "sim/scenarios/approach.ini"), "--sil", "--lockstep",
                        "--duration", str(DURATION_S), "--quiet", "--lcm", f"file://{log}?mode=w"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return log


def decoded(log):
    by = {"CUFF_ROBOT_STATE": robot_state_t, "CUFF_PROXIMITY": proximity_t, "CUFF_IMPEDANCE": impedance_t,
          "CUFF_RUN": run_t}
    out = {ch: [] for ch in by}
    for ev in lcm.EventLog(str(log), "r"):
        if ev.channel in by:
            out[ev.channel].append(by[ev.channel].decode(ev.data))
    return out


def test_report_agrees_with_the_log(recorded):
    r = subprocess.run([str(ROOT / "tools/report"), str(recorded)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    d = decoded(recorded)
    assert rep["run"]["scenario"] == d["CUFF_RUN"][0].scenario and rep["run"]["finished"] is True
    assert rep["duration_s"] == pytest.approx(DURATION_S, abs=0.002)
    assert rep["samples"]["CUFF_ROBOT_STATE"] == len(d["CUFF_ROBOT_STATE"]) > 0
    assert rep["min_distance_m"] == pytest.approx(min(p.min_distance_m for p in d["CUFF_PROXIMITY"]))
    k = np.array([m.k_nm_rad for m in d["CUFF_IMPEDANCE"]])
    assert rep["stiffness_min_nm_per_rad"] == pytest.approx(k.min())
    assert rep["stiffness_max_nm_per_rad"] == pytest.approx(k.max())
    assert rep["tank_energy_min_j"] == pytest.approx(min(m.tank_energy_j for m in d["CUFF_IMPEDANCE"]))
    assert rep["tank_below_floor_samples"] == 0
    assert rep["peak_contact_force_n"] == pytest.approx(max(s.contact_force_n for s in d["CUFF_ROBOT_STATE"]))
    assert rep["cycle_time_us"]["source"] == "compute_us" and rep["cycle_time_us"]["n"] > 0
    assert rep["qp"]["solves"] > 0
    # approach's obstacle is a box, not a person: not judged against ISO/TS 15066 (issue 13)
    assert rep["iso_ts_15066"]["body_region"] is None and rep["iso_ts_15066"]["pass"] is None
    assert rep["iso_ts_15066"]["not_judged"][0].startswith("not a body region")
    # asked for a region, the report judges the contact against it
    r = subprocess.run([str(ROOT / "tools/report"), "--body-region", "lower_arm", str(recorded)],
                       capture_output=True, text=True, timeout=120)
    iso = json.loads(r.stdout)["iso_ts_15066"]
    assert iso["body_region"] == "lower_arm" and iso["body_region_source"] == "command line"
    assert iso["limits"]["transient_force_n"] == 320.0 and iso["pass"] is True


def test_plot_draws_the_recorded_run(recorded, tmp_path):
    r = subprocess.run([str(ROOT / "tools/plot"), str(recorded), "--out", str(tmp_path), "--dpi", "60"],
                       capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in tmp_path.iterdir())
    assert "fig8_approach.png" in names and "free_motion_accuracy.png" in names
    assert all((tmp_path / n).stat().st_size > 10_000 for n in names)
