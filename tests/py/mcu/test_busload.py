"""tools/busload: stuffed frame lengths, the load of the cuff bus at the design rates, exits."""
import json
import math
import pathlib
import subprocess
import sys

import cantools
import cuffdesc
import pytest
from cufftools import busload

ROOT = pathlib.Path(__file__).resolve().parents[3]
TOOL = ROOT / "tools" / "busload"


def run(*args):
    return subprocess.run([sys.executable, str(TOOL), *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)


def result(*args):
    r = run("--json", *args)
    assert r.returncode in (0, 1), r.stderr
    return r.returncode, json.loads(r.stdout)


def canbusload_worst_case_bits(dlc, extended):
    """can-utils canframelen.c, CFL_WORSTCASE: an independent statement of the same bound."""
    return (80 if extended else 55) + 10 * dlc


def test_frame_bits_match_reference_and_canbusload():
    assert busload.worst_case_bits(8, False) == 135      # the figure
    assert busload.worst_case_bits(0, False) == 55
    assert busload.worst_case_bits(8, True) == 160
    for dlc in range(9):
        for ext in (False, True):
            assert busload.worst_case_bits(dlc, ext) == canbusload_worst_case_bits(dlc, ext)
            # Never less than the unstuffed frame (44 / 64 bits of overhead + IFS 3).
            assert busload.worst_case_bits(dlc, ext) >= (67 if ext else 47) + 8 * dlc
    with pytest.raises(ValueError):
        busload.worst_case_bits(9, False)
    # About 7,400 eight-byte frames per second fit in 1 Mbit/s.
    assert math.floor(1e6 / busload.worst_case_bits(8, False)) == 7407


def test_design_load_of_the_cuff_bus():
    rc, r = result()
    assert rc == 0 and r["ok"]
    db = cantools.database.load_file(str(ROOT / "proto" / "cuff.dbc"))
    assert {m["name"] for m in r["messages"]} == {m.name for m in db.messages}
    # Proximity frames: ceil(modules / 2) per cuff, every SYNC (10 ms).
    cuffs = cuffdesc.load(ROOT / "proto" / "cuffs.json")
    prox = [m for m in r["messages"] if m["name"].startswith("PROX_")]
    assert len(prox) == sum(math.ceil(len(c.modules) / 2) for c in cuffs)
    assert len(prox) == 16                       # 12 + 12 + 8 modules, 2 per frame
    assert all(m["period_ms"] == 10 and m["frame_bits"] == 135 for m in prox)
    # Recompute with canbusload's formula from the DBC itself.
    expect = 0.0
    for m in db.messages:
        period = m.cycle_time or 10
        expect += canbusload_worst_case_bits(m.length, m.is_extended_frame) * 1000.0 / period
    assert r["bits_per_s"] == pytest.approx(expect)
    assert r["bits_per_s"] == pytest.approx(338480)  # docs/mcu.md quotes this figure
    assert r["load_pct"] == pytest.approx(33.848)
    assert r["load_pct"] <= 50.0


def test_fastest_configurable_periods_still_fit():
    rc, fast = result("--period", "HB_=10", "--period", "DIAG_=50")
    _, design = result()
    assert rc == 0
    # Heartbeats 10x and diagnostics 10x faster: 3*(100-10)*135 + 9*(20-2)*135 more bit/s.
    assert fast["bits_per_s"] - design["bits_per_s"] == pytest.approx(3 * 90 * 135 + 9 * 18 * 135)
    assert fast["load_pct"] <= 50.0


def test_over_limit_exits_1():
    rc, r = result("--bitrate", 500000)
    assert rc == 1 and not r["ok"]
    assert r["load_pct"] == pytest.approx(2 * 33.848)
    r = run("--bitrate", 500000)
    assert r.returncode == 1
    assert "OVER LIMIT" in r.stdout


@pytest.mark.parametrize("args, words", [
    (["--bitrate", "0"], "--bitrate must be positive"),
    (["--period", "HB_"], "--period wants PREFIX=MS"),
    (["--period", "HB_=-3"], "--period wants PREFIX=MS"),
    (["--period", "NOPE_=10"], "no message name starts with 'NOPE_'"),
    (["--dbc", "/nonexistent.dbc"], "DBC file not found: /nonexistent.dbc"),
    (["--event-period-ms", "0"], "--event-period-ms must be positive"),
])
def test_bad_input_exits_2(args, words):
    r = run(*args)
    assert r.returncode == 2
    assert words in r.stderr


def test_malformed_dbc_is_named(tmp_path):
    bad = tmp_path / "bad.dbc"
    bad.write_text('VERSION ""\nBO_ 12x FOO: 8 HOST\n')
    r = run("--dbc", bad)
    assert r.returncode == 2
    assert str(bad) in r.stderr
