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
