"""JSON-lines log of injected actions, one object per line:

    {"t_mono": 12.345678, "t_wall": 1765689600.123456, "cmd": "flood", "action": "send",
     "bus": "vcan0", "id": 0, "dlc": 8, "data": "0000000000000000", ...}

t_mono is time.monotonic() (CLOCK_MONOTONIC, the same clock other processes on this
machine read, so detection latency = detection t_mono - first injection t_mono);
t_wall is time.time() (comparable with candump -L and python-can receive timestamps), found
as t_mono + the wall-minus-monotonic offset. The offset is measured from tight brackets
(monotonic, wall, monotonic) rather than from two clock reads in a row: a process preempted
between two reads (a loaded 2-core machine, the emulated CAN VM) would otherwise log a t_wall
milliseconds late, and every latency computed through candump's wall-clock stamps would be off
by as much.
The first line (action "start") records the command line and seed, the last ("end") the
totals. A bus whose interface goes down and comes back (busio.Link) gives one "bus_down"
record (bus, errno, error) when the tool first sees it and one "bus_up" record (bus, gap_s,
lost: frames it could not send in the gap) at the first frame through after it; "end" then
carries gaps, lost and down_s. Without --log nothing is written.
"""
from __future__ import annotations

import json
import time


def wall_minus_mono(samples: int = 16) -> tuple[float, float]:
    """(time.time() - time.monotonic(), uncertainty in s) from the tightest of `samples`
    brackets: a preempted bracket is wide and loses to an undisturbed one."""
    best = None
    for _ in range(samples):
        m0 = time.monotonic()
        w = time.time()
        m1 = time.monotonic()
        if best is None or m1 - m0 < best[1]:
            best = (w - 0.5 * (m0 + m1), m1 - m0)
    return best


class ActionLog:
    FLUSHED = ("start", "ready", "end", "error", "bus_down", "bus_up", "bus_reopen")
    REFRESH_S = 1.0   # re-measure the offset this often (NTP may slew the wall clock)

    def __init__(self, path, cmd: str):
        self.cmd = cmd
        self._f = open(path, "a", buffering=1 << 16) if path else None
        self._offset, self._offset_at = wall_minus_mono(64)[0], time.monotonic()

    def _wall(self, t_mono: float) -> float:
        now = time.monotonic()
        if now - self._offset_at > self.REFRESH_S:
            self._offset, self._offset_at = wall_minus_mono()[0], now
        return t_mono + self._offset

    def write(self, action: str, t_mono: float | None = None, **fields):
        """t_mono: when the action happened (default: now), e.g. busio.send's return value."""
        if self._f is None:
            return
        now = time.monotonic()
        t = now if t_mono is None else t_mono
        rec = {"t_mono": round(t, 6), "t_wall": round(self._wall(t), 6),
               "cmd": self.cmd, "action": action}
        rec.update(fields)
        self._f.write(json.dumps(rec, separators=(",", ":")) + "\n")
        if action in self.FLUSHED:
            self._f.flush()   # others may wait for these (a gateway's "ready", a gap's records)

    def frame(self, action: str, bus: str, msg, t_mono: float | None = None, **fields):
        self.write(action, t_mono=t_mono, bus=bus, id=msg.arbitration_id, ext=bool(msg.is_extended_id),
                   dlc=msg.dlc, data=bytes(msg.data).hex(), **fields)

    def close(self):
        if self._f is not None:
            self._f.close()
            self._f = None
