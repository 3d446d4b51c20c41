"""Read an LCM log (lcm.EventLog) and decode its telemetry; refuse bad or truncated logs.

lcm.EventLog returns None both at a clean end of file and when it meets bytes that are not an
event (a truncated last event, garbage, a bad header); it also skips silently over junk until the
next sync word. So every event's framing is checked here: the reader must have consumed exactly
one event header (28 bytes: sync word, event number, timestamp, two lengths) plus the channel
name and the payload, and the end must be the end of the file. Anything else is a LogError that
names the file and the byte offset of the first event that could not be read. Before lcm reads
an event, its header's lengths are checked against the bytes left in the file: lcm's reader
crashes the process (SIGSEGV) on a data length near 2^31, so such a log is a LogError here.
"""
import dataclasses
import os
import struct

import lcm

from .channels import CHANNELS

EVENT_HEADER_BYTES = 28  # int32 sync, int64 event number, int64 timestamp, int32 channel len, int32 data len
SYNC_BYTES = b"\xed\xa1\xda\x01"


class LogError(Exception):
    """A log that is not a well-formed LCM log of our telemetry."""

    def __init__(self, path, offset, reason):
        self.path, self.offset, self.reason = str(path), offset, reason
        where = f" at byte offset {offset}" if offset is not None else ""
        super().__init__(f"{self.path}{where}: {reason}")


@dataclasses.dataclass
class Log:
    path: str
    size_bytes: int
    n_events: int
    messages: dict       # channel -> list of decoded messages, in log order (decoded channels only)
    counts: dict         # channel -> number of events, for every known channel
    unknown_channels: dict  # channel -> count of events on channels we do not know (skipped)

    def of(self, channel):
        return self.messages.get(channel, [])


def _check_lengths(raw, path, start, size):
    """LogError if the bytes at start (where an event must begin) are not an event header (lcm
    would skip them to the next sync word) or give a channel or data length that is negative
    or runs past the end of the file; a header cut short is left to lcm's reader."""
    raw.seek(start)
    h = raw.read(EVENT_HEADER_BYTES)
    if len(h) >= 4 and h[:4] != SYNC_BYTES:
        raise LogError(path, start, "bytes that are not an LCM event (no sync word where an event must begin)")
    if len(h) < EVENT_HEADER_BYTES:
        return
    clen, dlen = struct.unpack_from(">ii", h, 20)
    left = size - start - EVENT_HEADER_BYTES
    if clen < 0 or dlen < 0 or clen + dlen > left:
        raise LogError(path, start, f"truncated or corrupt log: the event here gives a {clen}-byte channel "
                                    f"name and a {dlen}-byte payload, and {left} bytes follow its header")


def read_log(path, channels=None):
    """Decode the events of the log at path; raise LogError on anything malformed.

    channels: the known channels to decode (default all); the framing of every event is
    checked and every known channel counted either way.
    """
    decode = set(CHANNELS if channels is None else channels)
    assert decode <= set(CHANNELS), f"not telemetry channels: {sorted(decode - set(CHANNELS))}"
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise LogError(path, None, "no such file")
    try:
        ev_log = lcm.EventLog(path, "r")
        raw = open(path, "rb")   # the headers, checked before lcm reads each event
    except (IOError, OSError, ValueError) as exc:
        raise LogError(path, None, f"cannot open as an LCM log: {exc}") from exc
    messages = {ch: [] for ch in CHANNELS}
    counts = {ch: 0 for ch in CHANNELS}
    unknown = {}
    n_events = 0
    try:
        size = ev_log.size()
        # The event count is bounded by the file size (every event takes at least a header).
        for _ in range(size // EVENT_HEADER_BYTES + 1):
            start = ev_log.tell()
            _check_lengths(raw, path, start, size)
            ev = ev_log.read_next_event()
            if ev is None:
                if start != size:
                    # lcm also refuses an event that is not followed by a valid header,
                    # so the fault lies at this offset or right after this event.
                    raise LogError(path, start, f"truncated or corrupt log: the event here cannot be "
                                                f"read, or is not followed by a valid event header "
                                                f"({size - start} bytes left unread)")
                break
            consumed = ev_log.tell() - start
            expected = EVENT_HEADER_BYTES + len(ev.channel.encode()) + len(ev.data)
            if consumed != expected:
                # The C reader resynchronised past bytes that were not an event.
                raise LogError(path, start, f"{consumed - expected} bytes that are not an LCM event "
                                            f"before event {ev.eventnum} on {ev.channel!r}")
            n_events += 1
            lcm_type = CHANNELS.get(ev.channel)
            if lcm_type is None:
                unknown[ev.channel] = unknown.get(ev.channel, 0) + 1
                continue
            counts[ev.channel] += 1
            if ev.channel not in decode:
                continue
            try:
                messages[ev.channel].append(lcm_type.decode(ev.data))
            except Exception as exc:  # generated decode raises ValueError or struct.error
                raise LogError(path, start, f"event {ev.eventnum} on {ev.channel} does not decode "
                                            f"as {lcm_type.__name__}: {exc}") from exc
        else:
            raise AssertionError("event loop exceeded its bound")  # each event is >= 28 bytes
    finally:
        ev_log.close()
        raw.close()
    if n_events == 0:
        raise LogError(path, 0, "contains no LCM events")
    if not any(counts.values()):
        raise LogError(path, None, f"contains no telemetry (none of {', '.join(CHANNELS)}); "
                                   f"channels found: {', '.join(sorted(unknown))}")
    return Log(path=path, size_bytes=size, n_events=n_events, messages=messages, counts=counts,
               unknown_channels=unknown)
