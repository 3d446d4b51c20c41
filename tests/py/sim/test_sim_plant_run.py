"""plant-run on the shipped scenarios: summaries, errors naming file/line/reason, --set, and the
stimulus frames it logs, decoded independently with python-can (candump log) and cantools
(proto/stimulus.dbc)."""
import pathlib
import re
import subprocess
from collections import Counter, defaultdict

import can
import cantools
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
PLANT_RUN = ROOT / "build/bin/plant-run"
SCEN = ROOT / "sim/scenarios"
SCENARIOS = ["approach", "approach_safecfg", "impact", "free_motion", "moving_obstacle"]


def run(*args, check=True):
    if not PLANT_RUN.exists():
        pytest.fail(f"{PLANT_RUN} not built (make build/bin/plant-run)")
    p = subprocess.run([str(PLANT_RUN), *map(str, args)], cwd=ROOT, capture_output=True, text=True,
                       timeout=120)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def summary(out):
    contact = re.search(r"contact\s+first at (\S+) s, peak (\S+) N, impulse (\S+) N s", out)
    tof = re.search(r"valid readings (\d+), blind (\d+), dropouts (\d+)\), closest valid (\S+) m", out)
    sat = re.search(r"saturations\s+([\d ]+)", out)
    return {
        "t_contact": float(contact.group(1)), "peak_n": float(contact.group(2)),
        "impulse": float(contact.group(3)), "tof_valid": int(tof.group(1)),
        "tof_closest": float(tof.group(4)), "saturations": [int(x) for x in sat.group(1).split()],
    }


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_scenario_runs(name):
    s = summary(run("--scenario", SCEN / f"{name}.ini", "--duration", "2").stdout)
    assert s["saturations"] == [0] * 7


def test_impact_touches_and_approach_does_not():
    imp = summary(run("--scenario", SCEN / "impact.ini").stdout)
    assert 1.0 < imp["t_contact"] < 4.0 and imp["peak_n"] > 10 and imp["impulse"] > 1
    app = summary(run("--scenario", SCEN / "approach.ini").stdout)
    assert app["t_contact"] == -1 and app["peak_n"] == 0
    # the obstacle is seen, and at the target it is close (0.1 m from the flange point)
    assert app["tof_valid"] > 0 and 0.04 < app["tof_closest"] < 0.15
    free = summary(run("--scenario", SCEN / "free_motion.ini").stdout)
    assert free["tof_valid"] == 0


def test_bad_scenario_names_file_line_reason(tmp_path):
    bad = tmp_path / "bad.ini"
    bad.write_text("[scenario]\nname = x\n[robot]\nq0_deg = 0 0 0\n")
    p = run("--scenario", bad, check=False)
    assert p.returncode == 1
    assert f"{bad}:4: expected 7 value(s), got 3" in p.stderr


def test_set_overrides_and_bad_set():
    base = run("--scenario", SCEN / "free_motion.ini", "--duration", "1").stdout
    again = run("--scenario", SCEN / "free_motion.ini", "--duration", "1").stdout
    other = run("--scenario", SCEN / "free_motion.ini", "--duration", "1", "--set", "scenario.seed=99").stdout
    strip = lambda out: "\n".join(l for l in out.splitlines() if not l.startswith("simulated"))
    assert strip(base) == strip(again)          # wall time aside, the same run
    assert "seed 99" in other and strip(other) != strip(base)
    p = run("--scenario", SCEN / "free_motion.ini", "--set", "robot.payload_mass_kg=heavy", check=False)
    assert p.returncode == 1 and "--set 'robot.payload_mass_kg=heavy': 'heavy' is not a finite number" in p.stderr
    p = run("--scenario", SCEN / "free_motion.ini", "--set", "trajectory.wp1=0.1 0.5 0 0.3", check=False)
    assert p.returncode == 1 and "wp1: time 0.1 s not after wp0's" in p.stderr
    p = run("--scenario", SCEN / "free_motion.ini", "--bogus", "1", check=False)
    assert p.returncode == 2 and "unknown option" in p.stderr


def test_stimulus_log_decodes_per_dbc(tmp_path):
    log = tmp_path / "stim.log"
    run("--scenario", SCEN / "moving_obstacle.ini", "--duration", "4", "--stim-log", log)
    again = tmp_path / "stim2.log"
    run("--scenario", SCEN / "moving_obstacle.ini", "--duration", "4", "--stim-log", again)
    assert log.read_bytes() == again.read_bytes()        # same seed, same frames, bit for bit

    db = cantools.database.load_file(str(ROOT / "proto/stimulus.dbc"))
    tof_new, cap_new = Counter(), Counter()
    seq = defaultdict(list)
    ranges = []
    last_time = None
    for msg in can.CanutilsLogReader(str(log)):
        frame = db.get_message_by_frame_id(msg.arbitration_id)
        sig = frame.decode(msg.data)
        if frame.name == "STIM_TIME":
            assert abs(sig["time"] * 1e-6 - msg.timestamp) < 1e-9
            last_time = sig["time"]
            continue
        assert last_time is not None and abs(last_time * 1e-6 - msg.timestamp) < 1e-9
        node = msg.arbitration_id - 0x100
        key = (node, sig["module"])
        tof_new[key] += sig["tof_new"]
        cap_new[key] += sig["cap_new"]
        seq[node].append(sig["seq"])
        if sig["tof_new"] and sig["tof_status"] == 0:
            ranges.append(sig["tof_mm"])
    assert len(cap_new) == 32                             # every module reported
    for key, n in cap_new.items():
        assert n == 800, key                              # 200 S/s for 4 s
        assert 200 - 15 <= tof_new[key] <= 200, key       # 50 Hz for 4 s, 1 % dropouts
    for node, s in seq.items():
        assert all((b - a) % 256 == 1 for a, b in zip(s, s[1:])), node
    # the forearm comes to 0.1 m from cuff 3 (radius 0.06 m): some module measures ~100 mm
    assert ranges and 80 <= min(ranges) <= 120
