"""tools/bench-rt runs end to end: every configuration of the round robin is run and read back
from its LCM log, the counters come from robot-host's summary (a functional check: the timing
figures are the benchmark's, `make bench-rt`, not asserted here)."""
import json
import os
import subprocess

from conftest import BIN, ROOT


def test_bench_rt_runs_every_configuration(tmp_path):
    assert (BIN / "robot-host").exists(), "build/bin/robot-host missing: run make"
    out = tmp_path / "rt.json"
    p = subprocess.run([str(ROOT / ".venv/bin/python"), str(ROOT / "tools/bench-rt"), "--runs", "2", "--duration", "0.2",
                        "--spin-us", "0,100", "--rt-priority", "0", "--json", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr + p.stdout
    assert "jitter us: median" in p.stdout and "target: wake-up jitter p99 <= 100 us" in p.stdout
    fig = json.loads(out.read_text())
    cpus = sorted(os.sched_getaffinity(0))
    pins = [None] + ([cpus[-1]] if len(cpus) >= 2 else [])   # unpinned, and pinned where there are two CPUs
    assert [(r["scheduling"], r["control_cpu"], r["spin_us"]) for r in fig["rows"]] == \
        [("normal", c, s) for c in pins for s in (0, 100)]
    for r in fig["rows"]:
        assert r["cycles"] == 400 and len(r["run_p99_us"]) == 2     # 2 runs x 200 cycles, all read
        assert r["jitter_us_median"] <= r["jitter_us_p99"] <= r["jitter_us_max"]
        assert r["overruns"] >= 0 and r["missed_slots"] >= 0 and r["cpu_fraction"] > 0.0


def test_bench_rt_bad_margin_is_refused():
    p = subprocess.run([str(ROOT / ".venv/bin/python"), str(ROOT / "tools/bench-rt"), "--spin-us", "0,1000"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "0..999" in p.stderr
