"""The emulated plant's time, as the nodes see it: the STIM_TIME frames robot-host puts on the
stimulus bus (proto/stimulus.dbc) every control cycle. Tools that act by plant time (the
fault campaign's schedule, the gateway's fault window, a flood paced per plant millisecond)
read it here, so what they do lands at the same plant time however fast or slow the machine
runs the plant."""
from __future__ import annotations

import can

from . import contract


class PlantClock:
    """Plant time in us from STIM_TIME frames on one interface (-1 until the first one). The
    socket's kernel filter passes only STIM_TIME, so a busy stimulus bus costs nothing here."""

    def __init__(self, channel: str):
        self.msg = contract.stim_db().get_message_by_name("STIM_TIME")
        self.bus = can.Bus(interface="socketcan", channel=channel,
                           can_filters=[{"can_id": self.msg.frame_id, "can_mask": 0x7FF,
                                         "extended": False}])
        self.t_us = -1

    def poll(self, timeout: float) -> int:
        """Wait up to timeout s for a STIM_TIME frame, then take every pending one; the newest
        plant time (or the last known one)."""
        try:
            m = self.bus.recv(timeout=timeout)
            while m is not None:
                if m.arbitration_id == self.msg.frame_id and not m.is_extended_id:
                    try:
                        self.t_us = int(self.msg.decode(bytes(m.data))["time"])
                    except Exception:   # not ours to judge here; the host counts it
                        pass
                m = self.bus.recv(timeout=0.0)
        except can.CanOperationError:   # the stimulus bus went down: time stands still
            pass
        return self.t_us

    def close(self):
        self.bus.shutdown()
