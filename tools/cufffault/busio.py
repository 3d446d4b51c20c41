"""Opening SocketCAN buses and sending on them with python-can, with clear errors, and
Link: one bus that a tool keeps using while its interface goes down and comes back.

An interface that goes down (ip link set IF down) does not end a tool: a raw CAN socket stays
bound to it, the kernel reports the event once as ENETDOWN (the socket's pending error, at
its next receive or send; select() sees the socket readable until then), every send fails
with ENETDOWN while the interface is down, and the same socket sends and receives again once
it is up. An interface that is deleted (ip link del) unbinds the socket (ENODEV once at a
receive, ENXIO at every send): the socket is dead, so Link reopens it once an interface of
that name exists again. Link logs each gap once in the action log: "bus_down" when it first
sees the error, "bus_up" (with the gap's length and the frames lost in it) at the first frame
sent or received after it; the counts go into the tool's "end" record.
"""
from __future__ import annotations

import errno
import time

import can


class ToolError(RuntimeError):
    """A run-time failure (bus missing, send failing): message printed, exit status 1."""


class LinkDown(ToolError):
    """The interface is down or gone (ENETDOWN, ENODEV, ENXIO): a gap, not the end of a run."""

    def __init__(self, message, code):
        super().__init__(message)
        self.errno = code


# What a raw CAN socket reports while its interface is down (ENETDOWN) or after it was deleted
# (ENODEV at a receive, ENXIO at a send: the socket was unbound).
DOWN_ERRNOS = (errno.ENETDOWN, errno.ENODEV, errno.ENXIO)
GONE_ERRNOS = (errno.ENODEV, errno.ENXIO)


def open_bus(channel: str, receive_own: bool = False, can_filters=None):
    """can_filters: python-can's (kernel) receive filters; None passes everything."""
    try:
        return can.Bus(interface="socketcan", channel=channel, receive_own_messages=receive_own,
                       can_filters=can_filters)
    except (OSError, can.CanError, ValueError) as e:
        raise ToolError(f"cannot open SocketCAN interface '{channel}': {e} "
                        "(is it up? tools/vcan-up, or run inside tools/canvm)") from e


def send(bus, msg, retries: int = 200) -> float:
    """Send, waiting out a full transmit queue (ENOBUFS) for up to ~1 s; a flood from
    Python can outrun the kernel's queue on a real interface. Returns time.monotonic() taken
    just before the write that succeeded: the injection time to log (taken after the write,
    a slow machine would log the action later than a fast receiver sees it).
    Raises LinkDown when the interface is down or gone, ToolError on any other failure."""
    for _ in range(retries):
        try:
            t_sent = time.monotonic()
            bus.send(msg)
            return t_sent
        except can.CanOperationError as e:
            code = getattr(e, "error_code", None)
            # Issue 11's dead gateway: this used to wait out ENOBUFS only and raise ToolError
            # for any other errno, so the ENETDOWN that every write gets while the interface
            # is down (af_can's can_send checks IFF_UP) ended the run: gateway.run did not
            # catch it, and cuff-fault exited 1 with "send on socketcan channel 'vcan0':
            # Failed to transmit: Network is down [Error Code 100]" (reproduced in the CAN VM
            # with the gateway of 7bbc10a) and so forwarded nothing after the link came back.
            # The socket itself was fine: it stays bound through down and up and sends again
            # after up. The injectors died the same way. Now it is a gap (Link), not an end.
            if code in DOWN_ERRNOS:
                raise LinkDown(f"send on {bus.channel_info}: {e}", code) from e
            if code not in (errno.ENOBUFS, None):   # None: python-can's "Transmit buffer full"
                raise ToolError(f"send on {bus.channel_info}: {e}") from e
            time.sleep(0.005)
    raise ToolError(f"send on {bus.channel_info}: transmit queue stayed full")


class Link:
    """A bus (python-can SocketcanBus) that survives its interface going down and up.

    send() returns the send time, or None when the frame was lost to a gap; recv() returns a
    frame or None. Neither raises for a link that is down; both raise ToolError for other
    failures. An interface missing at the start is an error (ToolError from open_bus).
    Totals: gaps (bus_down events), lost (frames send() could not deliver), down_s."""

    REOPEN_S = 0.1   # while the interface is gone, look for it again this often

    def __init__(self, channel: str, log, can_filters=None):
        self.channel = channel
        self.log = log
        self.can_filters = can_filters
        self.bus = open_bus(channel, can_filters=can_filters)
        self.down_at = None      # t_mono the current gap was first seen, None while up
        self.gone = False        # the socket was unbound (interface deleted): reopen it
        self._reopen_at = 0.0
        self.gap_lost = 0
        self.gaps = 0
        self.lost = 0
        self.down_s = 0.0

    def fileno(self) -> int:
        return self.bus.fileno()

    def send(self, msg) -> float | None:
        if self.gone:
            self.poll()
        try:
            t = send(self.bus, msg)
        except LinkDown as e:
            return self._send_in_gap(msg, e)
        if self.down_at is not None:
            self._up(t)
        return t

    def _send_in_gap(self, msg, e):
        self._down(e, e.errno)
        # A socket keeps the ENETDOWN of a link that went down until its next operation, so
        # the first send after a bounce can fail on a link that is up again: one retry tells
        # a stale error (the retry goes out, nothing lost) from a link that is still down.
        try:
            t = send(self.bus, msg)
        except LinkDown as e:
            self._down(e, e.errno)
            self.lost += 1
            self.gap_lost += 1
            return None
        self._up(t)
        return t

    def recv(self, timeout: float):
        if self.gone:
            self.poll()
        try:
            m = self.bus.recv(timeout)
        except can.CanOperationError as e:
            code = getattr(e, "error_code", None)
            if code not in DOWN_ERRNOS:
                raise ToolError(f"receive on {self.bus.channel_info}: {e}") from e
            self._down(e, code)
            return None
        if m is not None and self.down_at is not None:
            self._up(time.monotonic())
        return m

    def poll(self):
        """Reopen the socket if its interface was deleted and a new one of that name exists
        (send and recv do this themselves)."""
        if not self.gone or time.monotonic() < self._reopen_at:
            return
        self._reopen_at = time.monotonic() + self.REOPEN_S
        try:
            bus = open_bus(self.channel, can_filters=self.can_filters)
        except ToolError:
            return
        self.bus.shutdown()
        self.bus = bus
        self.gone = False
        self.log.write("bus_reopen", bus=self.channel)

    def _down(self, e, code):
        self.gone = self.gone or code in GONE_ERRNOS
        if self.down_at is not None:
            return
        self.down_at = time.monotonic()
        self.gaps += 1
        self.log.write("bus_down", t_mono=self.down_at, bus=self.channel, errno=code, error=str(e))

    def _up(self, t):
        gap = t - self.down_at
        self.down_s += gap
        self.log.write("bus_up", t_mono=t, bus=self.channel, gap_s=round(gap, 6), lost=self.gap_lost)
        self.down_at = None
        self.gap_lost = 0

    def totals(self) -> dict:
        """gaps, lost, down_s (an open gap counted up to now), and down_at_end if still down."""
        t = {"gaps": self.gaps, "lost": self.lost, "down_s": self.down_s}
        if self.down_at is not None:
            t["down_s"] += time.monotonic() - self.down_at
            t["down_at_end"] = True
        t["down_s"] = round(t["down_s"], 6)
        return t

    def shutdown(self):
        self.bus.shutdown()


class Stop:
    """The stop of a tool's run: set by a signal handler (SIGTERM, SIGINT) or by another thread,
    read by the loops. Not a threading.Event: Event.set() takes the lock of a Condition, and a
    handler that runs while the main thread holds that very lock (inside Event.wait, between
    taking it and waiting) deadlocks the process for good; a signal arriving there under load
    left `cuff-fault flood` hanging after SIGTERM in a fresh-clone run. A bool assignment takes
    no lock; wait() sleeps in short steps, which a signal interrupts."""

    POLL_S = 0.02

    def __init__(self):
        self._set = False

    def set(self):
        self._set = True

    def is_set(self) -> bool:
        return self._set

    def wait(self, timeout_s: float) -> bool:
        """True once set, False when timeout_s passed first."""
        end = time.monotonic() + timeout_s
        while not self._set:
            left = end - time.monotonic()
            if left <= 0.0:
                return False
            time.sleep(min(left, self.POLL_S))
        return True


class Pacer:
    """Release i-th action at start + i / rate_hz (rate 0: as fast as possible), and tell
    when --count or --duration is exhausted or `stop` (a Stop, or a threading.Event) is set; a wait for
    the next action ends as soon as `stop` is set."""

    def __init__(self, rate_hz: float, count: int | None, duration_s: float | None, stop):
        self.period = 1.0 / rate_hz if rate_hz > 0 else 0.0
        self.count = count
        self.duration = duration_s
        self.stop = stop
        self.start = time.monotonic()
        self.i = 0

    def __iter__(self):
        return self

    def __next__(self):
        if self.stop.is_set() or (self.count is not None and self.i >= self.count):
            raise StopIteration
        now = time.monotonic()
        if self.duration is not None and now - self.start >= self.duration:
            raise StopIteration
        if self.period:
            due = self.start + self.i * self.period
            if due > now and self.stop.wait(due - now):
                raise StopIteration
        self.i += 1
        return self.i - 1
