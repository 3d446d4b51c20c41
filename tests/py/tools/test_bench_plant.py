"""bench-plant (tools/bench-sil's plant-alone reference): it runs the scenario for its duration,
as robot-host does, so that both time the same phases of it; --steps overrides; a bad --steps is
refused with a message."""
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
BENCH_PLANT = ROOT / "build" / "bin" / "bench-plant"
SCEN = ROOT / "sim" / "scenarios"


def run(*args):
    assert BENCH_PLANT.exists(), "build/bin/bench-plant missing: run make"
    return subprocess.run([str(BENCH_PLANT), *map(str, args)], capture_output=True, text=True, timeout=120, cwd=ROOT)


def test_default_is_the_scenarios_duration():
    r = run("--scenario", SCEN / "fast_obstacle.ini")   # duration_s = 4
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("bench-plant: 4000 control steps of 1000 us"), r.stdout
    assert "plant alone (sensors at their rates):" in r.stdout and "bare mj_step" in r.stdout


def test_steps_overrides_it():
    r = run("--scenario", SCEN / "fast_obstacle.ini", "--steps", 150)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("bench-plant: 150 control steps"), r.stdout


@pytest.mark.parametrize("bad", ["12x", "50", "-5", "300000"])
def test_bad_steps_refused(bad):
    r = run("--steps", bad)
    assert r.returncode == 2
    assert f"--steps {bad}: want a whole number 100..200000" in r.stderr


ROBOT_HOST = ROOT / "build" / "bin" / "robot-host"


def host_log(tmp_path, scenario, *sets):
    log = tmp_path / f"{scenario}.lcmlog"
    cmd = [str(ROBOT_HOST), "--sil", "--lockstep", "--quiet", "--scenario", str(SCEN / f"{scenario}.ini"),
           "--duration", "0.6", "--log", str(log)]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return log


def test_replay_runs_the_logged_cycles(tmp_path):
    """--replay: robot-host's own torques, as many cycles as it logged (600), the state checked
    against the log at every one (a controller setting changes the torques, not the plant: its
    log replays too)."""
    for sets in ((), ("impedance.mode=constant_high",)):
        r = run("--scenario", SCEN / "impact_hand.ini", "--replay", host_log(tmp_path, "impact_hand", *sets))
        assert r.returncode == 0, r.stderr
        assert r.stdout.startswith("bench-plant: 600 control steps"), r.stdout
        assert "replay robot-host's torques (--replay)" in r.stdout


def test_replay_of_another_run_refused(tmp_path):
    r = run("--scenario", SCEN / "impact.ini", "--replay", host_log(tmp_path, "impact_hand"))
    assert r.returncode == 1
    assert "is a run of scenario 'impact_hand', not of" in r.stderr
    # the same scenario with another payload: the motion differs from the first cycle on
    log = host_log(tmp_path, "impact_hand", "robot.payload_mass_kg=2.5")
    r = run("--scenario", SCEN / "impact_hand.ini", "--replay", log)
    assert r.returncode == 1
    assert "the plant's joint positions differ from the logged ones" in r.stderr


def test_replay_errors(tmp_path):
    r = run("--scenario", SCEN / "impact_hand.ini", "--replay", tmp_path / "none.lcmlog")
    assert r.returncode == 1 and "cannot open as an LCM log" in r.stderr
    r = run("--scenario", SCEN / "impact_hand.ini", "--replay", host_log(tmp_path, "impact_hand"), "--steps", 200)
    assert r.returncode == 2 and "--replay runs the log's cycles; it takes no --steps" in r.stderr
