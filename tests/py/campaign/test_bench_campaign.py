"""tools/bench-campaign runs end to end on a small campaign: a row per worker count with its
samples all run, figures consistent with each other, the single-run SIL factor beside them (a
functional check: the throughput figures are the benchmark's, `make bench-campaign`)."""
import json
import subprocess
import sys

import pytest

from camphelp import ROOT, small_campaign


def test_bench_campaign_measures_one_and_two_workers(tmp_path):
    camp = small_campaign(tmp_path, samples=24)
    out = tmp_path / "bench.json"
    p = subprocess.run([sys.executable, str(ROOT / "tools" / "bench-campaign"), "--campaign", str(camp), "--samples",
                        "6", "--rounds", "2", "--sil-runs", "2", "--bare-runs", "3", "--json", str(out)], capture_output=True, text=True, timeout=300,
                       cwd=ROOT)
    assert p.returncode == 0, p.stderr + p.stdout
    fig = json.loads(out.read_text())
    assert [r["workers"] for r in fig["rows"]] == [1, 2]
    for r in fig["rows"]:
        assert r["samples"] == 12   # 6 samples in each of 2 rounds
        # 12 samples of 1.5 plant seconds each over the measured wall time of both rounds
        assert r["plant_s_per_wall_s"] == pytest.approx(12 * 1.5 / r["wall_s"], rel=1e-3)
        assert r["samples_per_s"] == pytest.approx(12 / r["wall_s"])
        assert 0 < r["robot_host_s_median"] <= r["task_s_median"] and r["overhead_median"] > 0
        assert r["task_s_median"] <= r["task_s_p99"]
        assert 0 < r["cores_used"] <= r["workers"] * 1.5   # CPU time over wall time (robot-host has 2 threads)
    assert len(fig["sil_factor"]["runs"]) == 2 and fig["sil_factor"]["worst"] > 1.0
    assert fig["speedup"] == pytest.approx(fig["rows"][1]["samples_per_s"] / fig["rows"][0]["samples_per_s"])
    bare = fig["bare_robot_host"]
    assert bare["runs"] == 6   # 3 samples in each of 2 rounds, one at a time and two at once
    assert bare["one_at_a_time_per_s"] > 0 and bare["two_at_once_per_s"] > 0
    assert bare["speedup"] == pytest.approx(bare["two_at_once_per_s"] / bare["one_at_a_time_per_s"])
    assert "bound: robot-host alone (no Dask, no report), 6 runs" in p.stdout
    assert "2 rounds over the worker counts 1,2, alternating" in p.stdout
    assert "speed-up: 2 workers" in p.stdout and "single run: robot-host's SIL factor over 2" in p.stdout


def test_bench_campaign_bad_workers_is_refused():
    p = subprocess.run([sys.executable, str(ROOT / "tools" / "bench-campaign"), "--workers", "1,0"],
                       capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert p.returncode == 2 and "worker counts 1..256" in p.stderr
    p = subprocess.run([sys.executable, str(ROOT / "tools" / "bench-campaign"), "--rounds", "0"],
                       capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert p.returncode == 2 and "--rounds wants 1..20, got 0" in p.stderr
    p = subprocess.run([sys.executable, str(ROOT / "tools" / "bench-campaign"), "--bare-runs", "-1"],
                       capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert p.returncode == 2 and "--bare-runs wants 0..1000, got -1" in p.stderr
