"""Opening SocketCAN buses and sending on them with python-can, with clear errors."""
from __future__ import annotations

import time

import can


class ToolError(RuntimeError):
    """A run-time failure (bus missing, send failing): message printed, exit status 1."""


def open_bus(channel: str, receive_own: bool = False):
    try:
        return can.Bus(interface="socketcan", channel=channel, receive_own_messages=receive_own)
    except (OSError, can.CanError, ValueError) as e:
        raise ToolError(f"cannot open SocketCAN interface '{channel}': {e} "
                        "(is it up? tools/vcan-up, or run inside tools/canvm)") from e


def send(bus, msg, retries: int = 200) -> float:
    """Send, waiting out a full transmit queue (ENOBUFS) for up to ~1 s; a flood from
    Python can outrun the kernel's queue on a real interface. Returns time.monotonic() taken
    just before the write that succeeded: the injection time to log (taken after the write,
    a slow machine would log the action later than a fast receiver sees it)."""
    for _ in range(retries):
        try:
            t_sent = time.monotonic()
            bus.send(msg)
            return t_sent
        except can.CanOperationError as e:
            if getattr(e, "error_code", None) not in (105, None):  # ENOBUFS
                raise ToolError(f"send on {bus.channel_info}: {e}") from e
            time.sleep(0.005)
    raise ToolError(f"send on {bus.channel_info}: transmit queue stayed full")


class Pacer:
    """Release i-th action at start + i / rate_hz (rate 0: as fast as possible), and tell
    when --count or --duration is exhausted."""

    def __init__(self, rate_hz: float, count: int | None, duration_s: float | None):
        self.period = 1.0 / rate_hz if rate_hz > 0 else 0.0
        self.count = count
        self.duration = duration_s
        self.start = time.monotonic()
        self.i = 0

    def __iter__(self):
        return self

    def __next__(self):
        if self.count is not None and self.i >= self.count:
            raise StopIteration
        now = time.monotonic()
        if self.duration is not None and now - self.start >= self.duration:
            raise StopIteration
        if self.period:
            due = self.start + self.i * self.period
            if due > now:
                time.sleep(due - now)
        self.i += 1
        return self.i - 1
