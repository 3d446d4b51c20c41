"""tools/cufffault/actionlog.py: the injection log's t_wall is t_mono on the wall clock, so
candump's wall-clock stamps can be mapped onto CLOCK_MONOTONIC (tests/can/test_faults.py)."""
import json
import time

from cufffault import actionlog


def test_offset_bracket_is_tight_and_consistent():
    off, width = actionlog.wall_minus_mono(64)
    assert 0.0 <= width < 0.005
    m0 = time.monotonic()
    w = time.time()
    m1 = time.monotonic()
    # The wall time read between two monotonic reads lies within their bracket, mapped by off.
    assert m0 + off - width - 1e-6 <= w <= m1 + off + width + 1e-6


def test_t_wall_ignores_a_stall_between_clock_reads(tmp_path, monkeypatch):
    """A write preempted between its clock reads must not shift t_wall: with a clock pair
    read in a row, the 50 ms stall below would show up in t_wall - t_mono."""
    log = actionlog.ActionLog(tmp_path / "a.jsonl", "test")
    off = log._offset
    real_time = time.time
    monkeypatch.setattr(actionlog.time, "time", lambda: real_time() + 0.050)  # a late wall read
    log.write("send", t_mono=123.0)
    log.close()
    rec = [json.loads(x) for x in (tmp_path / "a.jsonl").read_text().splitlines()][-1]
    assert rec["t_mono"] == 123.0
    assert abs(rec["t_wall"] - (123.0 + off)) < 1e-5
