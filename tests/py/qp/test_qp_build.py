"""Build-level properties: the solver and the reactive builder allocate nothing (no heap
symbol is referenced by their objects), and the benchmark tool runs end to end with every
peer agreeing with our answers (a functional check: timing figures come from make bench-host)."""
import json
import subprocess

import pytest

from conftest import BUILD, ROOT

HEAP = {"malloc", "calloc", "realloc", "free", "aligned_alloc", "posix_memalign", "alloca"}


@pytest.mark.parametrize("obj", ["host/qp/qp.o", "host/reactive/reactive.o"])
def test_no_heap_in_cycle_code(obj):
    path = BUILD / "obj" / "native" / obj
    if not path.exists():
        subprocess.run(["make", "--no-print-directory", str(path.relative_to(ROOT))], cwd=ROOT, check=True)
    undefined = subprocess.run(["nm", "-u", str(path)], capture_output=True, text=True,
                               check=True).stdout.split()
    assert "__assert_fail" in undefined   # nm does list what the object uses
    assert not HEAP & set(undefined), f"{obj} references {HEAP & set(undefined)}"


def test_bench_tool_runs(tmp_path):
    bench = BUILD / "bin" / "qp-bench"
    assert bench.exists(), "build/bin/qp-bench missing: run make"
    out = tmp_path / "figures.json"
    p = subprocess.run([str(ROOT / ".venv/bin/python"), str(ROOT / "tools/bench-qp"), "--cycles", "1500",
                        "--rounds", "1", "--out", str(tmp_path), "--json", str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr + p.stdout
    for name in ("ours (Goldfarb-Idnani, C)", "daqp", "osqp", "quadprog", "median us", "p99 us"):
        assert name in p.stdout
    fig = json.loads(out.read_text())
    assert fig["ours"]["instances"] == 1500 and fig["ours"]["optimal"] == 1500
    assert fig["ours"]["rows_mean"] > 1.0          # the obstacles really constrain the QPs
    assert fig["ours"]["warm"]["iter_mean"] < fig["ours"]["cold"]["iter_mean"]
    assert set(fig["peers"]) >= {"daqp_cold", "daqp_warm", "osqp_cold", "osqp_warm", "quadprog_cold"}
    # the peer is really warm-started too (its sense flags from its last answer), or the
    # warm comparison would set our warm start against its cold one
    assert fig["daqp_iter_mean"]["warm"] < 0.8 * fig["daqp_iter_mean"]["cold"], fig["daqp_iter_mean"]
    assert "like for like" in p.stdout and "=> warm faster than each peer:" in p.stdout
