"""Fixed-point and float firmware builds on the same long generated input (noise, drift,
spikes, dropouts, approach and retreat): ToF status identical and range within 1 mm;
capacitive flags identical except within FLAG_MARGIN counts of a threshold.

Both builds are the same source (firmware/tof, firmware/cap) compiled with FW_FIXED=1 and
FW_FIXED=0, driven through build/bin/fw-replay-{fixed,float}.
"""
import pathlib
import subprocess

import pytest

from fw_signals import readings

ROOT = pathlib.Path(__file__).resolve().parents[3]
BIN = ROOT / "build" / "bin"
CAP_ON, CAP_OFF, DEBOUNCE = 40_000, 25_000, 3   # firmware defaults (fw_cfg.c)
FLAG_MARGIN = 64        # counts: where the builds' baselines may round to opposite sides
DURATION_S = 240.0
MODULES = 4


def run(build, text):
    exe = BIN / f"fw-replay-{build}"
    if not exe.exists():
        pytest.fail(f"{exe} is missing: run make")
    p = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True)
    return [ln.split() for ln in p.stdout.splitlines()]


@pytest.fixture(scope="module")
def outputs():
    rs = readings(DURATION_S, MODULES, seed=7)
    text = "".join(f"T {m} {a} {b}\n" if k == "T" else f"C {m} {a}\n" for _, k, m, a, b in rs)
    fx, fl = run("fixed", text), run("float", text)
    assert len(fx) == len(fl) == len(rs)
    return rs, fx, fl


def test_input_covers_the_cases(outputs):
    rs, fx, _ = outputs
    statuses = {int(o[2]) for o in fx if o[0] == "T"}
    assert {0, 1, 2, 3} <= statuses   # valid, too close, no target, sensor error all seen
    flags = [int(o[2]) for o in fx if o[0] == "C"]
    assert 0 < sum(flags) < len(flags)
    assert len(rs) > 100_000


def test_tof_status_identical_range_within_1mm(outputs):
    _, fx, fl = outputs
    worst = 0
    n = 0
    for a, b in zip(fx, fl):
        if a[0] != "T":
            continue
        assert a[:3] == b[:3], f"ToF status differs: fixed {a} float {b}"
        if a[2] == "0":
            worst = max(worst, abs(int(a[3]) - int(b[3])))
            n += 1
    assert n > 10_000
    print(f"ToF: {n} valid ranges, max |fixed - float| = {worst} mm")
    assert worst <= 1


def test_cap_flags_identical_except_near_threshold(outputs):
    _, fx, fl = outputs
    recent_near = {}   # module -> samples since either build's delta was within the margin
    mismatches = allowed = 0
    worst_delta = 0
    for a, b in zip(fx, fl):
        if a[0] != "C":
            continue
        m = a[1]
        da, db = int(a[3]), int(b[3])
        worst_delta = max(worst_delta, abs(da - db))
        near = any(abs(d - thr) <= FLAG_MARGIN for d in (da, db) for thr in (CAP_ON, CAP_OFF))
        recent_near[m] = 0 if near else recent_near.get(m, 10**9) + 1
        if a[2] != b[2]:
            mismatches += 1
            # a mismatch may last through the debounce after a near-threshold sample
            assert recent_near[m] <= DEBOUNCE, f"flag differs away from a threshold: {a} {b}"
            allowed += 1
    print(f"capacitive: max |delta fixed - float| = {worst_delta} counts, "
          f"{mismatches} flag mismatches, all within {FLAG_MARGIN} counts of a threshold")
    assert worst_delta <= FLAG_MARGIN // 4
