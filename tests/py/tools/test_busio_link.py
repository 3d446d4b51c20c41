"""tools/cufffault/busio.Link without SocketCAN: a fake python-can bus that fails the way a raw
CAN socket does when its interface goes down (ENETDOWN once as the socket's pending error,
then at every send), comes back, or is deleted (ENODEV, then ENXIO: the socket is dead).
The real thing is tested on vcan in tests/can/test_cuff_fault.py."""
import errno
import json
import pathlib
import threading
import time

import can
import pytest

from cufffault import busio, cli
from cufffault.actionlog import ActionLog


class FakeBus:
    """One socket on an interface whose state the test sets: up, down or gone."""

    def __init__(self, iface):
        self.iface = iface
        self.sent = []
        self.pending = None     # the error the next operation reports (sk_err)
        self.closed = False
        iface.sockets.append(self)

    channel_info = "fake channel 'vcan9'"

    def fileno(self):
        return 99

    def _fail(self, code):
        raise can.CanOperationError(f"fake: {errno.errorcode[code]}", code)

    def send(self, msg):
        if self.pending:
            code, self.pending = self.pending, None
            self._fail(code)
        if self.iface.state != "up" or self not in self.iface.bound:
            self._fail(errno.ENETDOWN if self.iface.state == "down" else errno.ENXIO)
        self.sent.append(msg)

    def recv(self, timeout=None):
        if self.pending:
            code, self.pending = self.pending, None
            self._fail(code)
        if self.iface.rx and self in self.iface.bound:
            return self.iface.rx.pop(0)
        return None

    def shutdown(self):
        self.closed = True


class FakeInterface:
    def __init__(self):
        self.state = "up"
        self.sockets = []
        self.bound = []
        self.rx = []

    def open(self, channel, receive_own=False, can_filters=None):
        if self.state == "gone":
            raise busio.ToolError(f"cannot open SocketCAN interface '{channel}': no such device")
        b = FakeBus(self)
        self.bound.append(b)
        return b

    def set(self, state):
        if state in ("down", "gone"):
            for b in self.bound:
                b.pending = errno.ENETDOWN if state == "down" else errno.ENODEV
        if state == "gone":
            self.bound = []     # deleting the interface unbinds its sockets
        self.state = state


@pytest.fixture
def iface(monkeypatch):
    f = FakeInterface()
    monkeypatch.setattr(busio, "open_bus", f.open)
    return f


def records(path):
    return [json.loads(x) for x in pathlib.Path(path).read_text().splitlines()]


def frame(k):
    return can.Message(arbitration_id=0x10, data=bytes([k]), is_extended_id=False)


def test_gap_logged_once_lost_counted_sending_resumes(iface, tmp_path):
    log = ActionLog(tmp_path / "l.jsonl", "test")
    link = busio.Link("vcan9", log)
    assert link.send(frame(0)) is not None
    iface.set("down")
    assert [link.send(frame(k)) for k in (1, 2, 3)] == [None] * 3
    iface.set("up")
    assert link.send(frame(4)) is not None
    log.close()
    recs = records(tmp_path / "l.jsonl")
    assert [r["action"] for r in recs] == ["bus_down", "bus_up"]
    down, up = recs
    assert down["bus"] == "vcan9" and down["errno"] == errno.ENETDOWN
    assert up["lost"] == 3 and up["gap_s"] == pytest.approx(up["t_mono"] - down["t_mono"], abs=1e-5)
    assert [m.data[0] for m in iface.sockets[0].sent] == [0, 4]   # the same socket, kept
    assert link.totals() == {"gaps": 1, "lost": 3, "down_s": pytest.approx(up["gap_s"], abs=1e-5)}


def test_stale_error_after_a_quick_bounce_loses_nothing(iface, tmp_path):
    """Down and up again between two sends: the socket still holds the ENETDOWN; the retry
    delivers the frame, and the log still tells the link was down."""
    log = ActionLog(tmp_path / "l.jsonl", "test")
    link = busio.Link("vcan9", log)
    iface.set("down")
    iface.set("up")
    assert link.send(frame(1)) is not None
    log.close()
    assert [m.data[0] for m in iface.sockets[0].sent] == [1]
    assert [(r["action"], r.get("lost")) for r in records(tmp_path / "l.jsonl")] == \
        [("bus_down", None), ("bus_up", 0)]
    assert link.totals()["lost"] == 0 and link.totals()["gaps"] == 1


def test_receive_side_gap_ends_at_the_next_frame(iface, tmp_path):
    log = ActionLog(tmp_path / "l.jsonl", "test")
    link = busio.Link("vcan9", log)
    iface.set("down")
    assert link.recv(0.0) is None          # the pending ENETDOWN, taken, not raised
    assert link.recv(0.0) is None
    iface.set("up")
    iface.rx.append(frame(7))
    assert link.recv(0.0).data[0] == 7
    log.close()
    assert [r["action"] for r in records(tmp_path / "l.jsonl")] == ["bus_down", "bus_up"]


def test_deleted_interface_is_reopened_when_it_exists_again(iface, tmp_path, monkeypatch):
    monkeypatch.setattr(busio.Link, "REOPEN_S", 0.0)
    log = ActionLog(tmp_path / "l.jsonl", "test")
    link = busio.Link("vcan9", log)
    iface.set("gone")
    assert link.recv(0.0) is None                  # ENODEV: the socket is unbound now
    assert link.send(frame(1)) is None             # no interface to reopen on yet
    iface.state = "up"                             # ip link add ... && ip link set ... up
    assert link.send(frame(2)) is not None
    log.close()
    old, new = iface.sockets
    assert old.closed and not old.sent and [m.data[0] for m in new.sent] == [2]
    assert [(r["action"], r.get("errno"), r.get("lost")) for r in records(tmp_path / "l.jsonl")] == \
        [("bus_down", errno.ENODEV, None), ("bus_reopen", None, None), ("bus_up", None, 1)]


def test_other_send_errors_still_end_the_run(iface, tmp_path):
    link = busio.Link("vcan9", ActionLog(None, "test"))

    def einval(msg):
        raise can.CanOperationError("fake: EINVAL", errno.EINVAL)
    iface.sockets[0].send = einval
    with pytest.raises(busio.ToolError, match="EINVAL") as e:
        link.send(frame(0))
    assert not isinstance(e.value, busio.LinkDown)


def test_flood_counts_frames_due_and_the_end_record_carries_the_gap(iface, tmp_path, monkeypatch):
    """flood --count 20: frames 5..9 fall into a gap; 15 sent, 5 lost, one gap, run goes on."""
    real, fails = FakeBus.send, []

    def send(self, msg):
        if len(self.sent) == 5 and not fails:
            self.iface.set("down")
        if len(fails) == 10:            # 5 frames lost, two tries each (the stale-error retry)
            self.iface.set("up")
        try:
            real(self, msg)
        except can.CanOperationError:
            fails.append(msg)
            raise
    monkeypatch.setattr(FakeBus, "send", send)
    path = tmp_path / "flood.jsonl"
    rc = cli.main(["--log", str(path), "flood", "--bus", "vcan9", "--count", "20"], "cuff-fault", "")
    assert rc == 0
    recs = records(path)
    assert [r["action"] for r in recs if r["action"] != "send"] == ["start", "bus_down", "bus_up", "end"]
    assert len([r for r in recs if r["action"] == "send"]) == 15
    end = recs[-1]
    assert (end["frames"], end["lost"], end["gaps"]) == (15, 5, 1)
    assert next(r for r in recs if r["action"] == "bus_up")["lost"] == 5


def test_missing_interface_at_start_is_an_error(tmp_path, monkeypatch):
    def missing(channel, receive_own=False, can_filters=None):
        raise busio.ToolError(f"cannot open SocketCAN interface '{channel}': No such device")
    monkeypatch.setattr(busio, "open_bus", missing)
    path = tmp_path / "l.jsonl"
    assert cli.main(["--log", str(path), "flood", "--bus", "vcan9", "--count", "1"], "cuff-fault", "") == 1
    assert records(path)[-1]["action"] == "error" and "vcan9" in records(path)[-1]["message"]


def test_stop_ends_a_paced_wait_at_once():
    """A slow --rate-hz: the wait for the next action ends when stop is set, not at its due time."""
    stop = busio.Stop()
    threading.Timer(0.2, stop.set).start()
    t0 = time.monotonic()
    assert list(busio.Pacer(0.1, None, 600.0, stop)) == [0]     # the first is due at once
    assert time.monotonic() - t0 < 2.0                           # the second was due at 10 s


@pytest.mark.parametrize("argv", [
    ["flood", "--bus", "vcan9", "--rate-hz", "200", "--duration", "600"],
    ["stuck-tof", "--node", "2", "--module", "4", "--follow", "--rate-hz", "200", "--duration", "600"],
])
def test_stop_ends_an_injector_with_its_end_record(iface, tmp_path, argv):
    """Run in a thread as tests and hil-faults do, a tool ends when stop is set (SIGTERM does
    the same for the process), long before its --duration, with an end record counting every
    frame it sent."""
    path, stop = tmp_path / "l.jsonl", threading.Event()
    th = threading.Thread(target=cli.main, args=(["--log", str(path), *argv], "cuff-fault", ""),
                          kwargs={"stop": stop}, daemon=True)
    th.start()
    t_end = time.monotonic() + 30
    while not (path.exists() and path.read_text().count("\n") >= 10) and time.monotonic() < t_end:
        time.sleep(0.02)
    stop.set()
    th.join(timeout=5)
    assert not th.is_alive()
    recs = records(path)
    sends = [r for r in recs if r["action"] == "send"]
    assert recs[-1]["action"] == "end" and recs[-1]["frames"] == len(sends) >= 9
    assert sum(len(b.sent) for b in iface.sockets) == len(sends)


def test_stop_set_by_a_signal_ends_a_wait():
    """SIGALRM's handler sets the stop while the main thread waits on it: the wait ends at once
    (a threading.Event set from a handler can deadlock on its own lock, which once left
    `cuff-fault flood` hanging after SIGTERM)."""
    import signal
    stop = busio.Stop()
    before = signal.signal(signal.SIGALRM, lambda *_: stop.set())
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.1)
        t0 = time.monotonic()
        assert stop.wait(10.0) is True
        assert time.monotonic() - t0 < 2.0
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, before)
    assert stop.is_set()
    fresh = busio.Stop()
    t0 = time.monotonic()
    assert fresh.wait(0.05) is False and time.monotonic() - t0 >= 0.05
