"""tools/busload against can-utils canbusload on vcan0.

Two checks, both with canbusload's worst-case stuffing estimate:
- exact: one second's worth of the cuff-bus schedule of proto/cuff.dbc (every message as
  often as it is sent in one second at its design period; event messages at tools/busload's
  once-per-cycle bound) is sent frame by frame; the bits canbusload counts over the whole run
  must equal tools/busload's bit/s figure exactly, so the two agree on the load;
- live: the schedule runs periodically from the kernel's broadcast manager (python-can
  send_periodic, CAN_BCM); canbusload must see the same bits per frame and never more load
  than predicted. Its rate is only bounded from above: under software emulation
  (tools/canvm) the kernel timers lag by an amount that depends on the host's load.
Needs SocketCAN: runs natively or in tools/canvm.
"""
import contextlib
import io
import json
import pathlib
import re
import shutil
import statistics
import subprocess
import threading
import time

import can
import pytest
from cufftools import busload

pytestmark = pytest.mark.vcan

ROOT = pathlib.Path(__file__).resolve().parents[2]
CHANNEL = "vcan0"
BITRATE = 1_000_000
SECONDS = 8
LINE = re.compile(rf"^\s*{CHANNEL}@{BITRATE}\s+(\d+)\s+(\d+)\s+(\d+)\s+(\d+)%")


@pytest.fixture(scope="module")
def pred():
    # In-process and once: under software emulation a Python start plus a DBC parse is slow.
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = busload.main(["--json", "--bitrate", str(BITRATE)])
    assert rc == 0
    return json.loads(buf.getvalue())


class Canbusload:
    """canbusload on CHANNEL, its interval lines read as they come (a thread), so the test can
    wait for what it needs instead of sleeping a fixed time: in the emulated VM on a loaded
    machine, starting canbusload took more than the 1.5 s once slept for it (its first frames
    went uncounted)."""

    def __init__(self):
        # canbusload prints one block per second; line-buffer it through the pipe.
        self.proc = subprocess.Popen(["stdbuf", "-oL", "canbusload", f"{CHANNEL}@{BITRATE}"],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.lines = []
        self.cond = threading.Condition()
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.proc.stdout:
            with self.cond:
                self.lines.append(line)
                self.cond.notify_all()

    def samples(self):
        with self.cond:
            return parse("".join(self.lines))

    def wait(self, pred, timeout):
        """Until pred(samples) holds or timeout seconds pass; returns whether it held."""
        end = time.monotonic() + timeout
        with self.cond:
            while not pred(parse("".join(self.lines))):
                left = end - time.monotonic()
                if left <= 0 or self.proc.poll() is not None:
                    return False
                self.cond.wait(left)
            return True

    def stop(self):
        self.proc.terminate()
        _, err = self.proc.communicate(timeout=10)
        self.reader.join(timeout=10)
        return "".join(self.lines), err


def run_canbusload():
    return Canbusload()


def parse(out):
    return [tuple(int(g) for g in LINE.match(line).groups())
            for line in out.splitlines() if LINE.match(line)]


def send_retrying(bus, msg):
    for _ in range(1000):  # a full transmit queue (ENOBUFS) drains within microseconds
        try:
            bus.send(msg)
            return
        except can.CanOperationError:
            time.sleep(0.001)
    raise AssertionError("vcan0 transmit queue stayed full")


def test_canbusload_counts_one_design_second_exactly(pred):
    assert shutil.which("canbusload"), "can-utils canbusload is missing"
    cycle_ms = 10
    cycles = 1000 // cycle_ms
    for m in pred["messages"]:
        assert (m["period_ms"] % cycle_ms) == 0, f"{m['name']}: period not a multiple of the cycle"
    sent_frames = 0
    with can.Bus(interface="socketcan", channel=CHANNEL) as bus:
        mon = run_canbusload()
        # bound and counting: its first interval line is out (bounded wait, not a fixed sleep)
        assert mon.wait(lambda smp: len(smp) >= 1, 60), f"canbusload printed no interval: {mon.stop()}"
        for k in range(cycles):
            for m in pred["messages"]:
                if (k * cycle_ms) % int(m["period_ms"]) == 0:
                    send_retrying(bus, can.Message(arbitration_id=m["id"], data=bytes(m["dlc"]),
                                                   is_extended_id=m["extended"]))
                    sent_frames += 1
            time.sleep(cycle_ms / 1000.0)
        # until the intervals holding the last frames are printed (bounded: a miscount fails below)
        mon.wait(lambda smp: sum(x[0] for x in smp) >= sent_frames, 60)
        mon.wait(lambda smp, n=len(mon.samples()): len(smp) > n, 5)   # and one interval more
        out, err = mon.stop()
    samples = parse(out)
    assert samples, f"canbusload printed nothing:\n{out}\n{err}"
    frames = sum(s[0] for s in samples)
    bits = sum(s[1] for s in samples)
    print(f"one design second: sent {sent_frames} frames; canbusload counted {frames} frames, "
          f"{bits} bits; busload: {pred['frames_per_s']:.0f} frames, {pred['bits_per_s']:.0f} bits")
    assert sent_frames == round(pred["frames_per_s"])
    assert frames == sent_frames
    assert bits == round(pred["bits_per_s"])
    assert 100.0 * bits / BITRATE == pytest.approx(pred["load_pct"])


def test_canbusload_live_schedule_matches_busload(pred):
    assert shutil.which("canbusload"), "can-utils canbusload is missing"
    with can.Bus(interface="socketcan", channel=CHANNEL) as bus:
        tasks = []
        for m in pred["messages"]:
            msg = can.Message(arbitration_id=m["id"], is_extended_id=m["extended"],
                              data=bytes(m["dlc"]))
            tasks.append(bus.send_periodic(msg, m["period_ms"] / 1000.0))
        try:
            time.sleep(0.5)  # every BCM timer running before the measurement starts
            mon = run_canbusload()
            # SECONDS whole intervals after the first (which may start mid-second), bounded
            mon.wait(lambda smp: len(smp) >= SECONDS + 2, 4 * SECONDS + 60)
            out, err = mon.stop()
        finally:
            for t in tasks:
                t.stop()
    samples = parse(out)
    # The first interval may start mid-second and the last is cut short: drop both.
    samples = samples[1:-1]
    assert len(samples) >= 2, f"canbusload gave too few intervals:\n{out}\n{err}"
    frames = statistics.median(s[0] for s in samples)
    bits = statistics.median(s[1] for s in samples)
    pct = statistics.median(s[3] for s in samples)
    print(f"canbusload median of {len(samples)} s: {frames} frames/s, {bits} bit/s, {pct} %; "
          f"busload: {pred['frames_per_s']:.0f} frames/s, {pred['bits_per_s']:.0f} bit/s, "
          f"{pred['load_pct']:.1f} %")
    # The same mix of frames: bits per frame agree closely whatever the timers do ...
    assert bits / frames == pytest.approx(pred["bits_per_s"] / pred["frames_per_s"], rel=0.01)
    # ... and no second carries more than the schedule (window jitter aside). The rate may
    # fall short: the kernel timers lag when the emulated machine is busy (seen under TCG:
    # 6 % slow when idle, 20-50 % on a loaded host), which says nothing about the bound.
    assert max(s[0] for s in samples) <= 1.03 * pred["frames_per_s"]
    assert max(s[3] for s in samples) <= pred["load_pct"] + 1.0
    assert pct <= 50
