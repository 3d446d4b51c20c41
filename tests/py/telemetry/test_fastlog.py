"""telemetry.fastlog.read_log_fast is logread.read_log, faster: the same messages field by field
and the same report on synthetic and real robot-host logs (variable-length proximity points,
strings, booleans, float32 fields), on logs with the sync word inside payloads (spurious event
starts, whole logs inside payloads), on logs of many channels, and on a broken log the same
LogError."""
import json
import pathlib
import struct
import subprocess

import lcm
import numpy as np
import pytest

import telemetry_synth as synth
from cuffsafe import cycle_t, impedance_t, robot_state_t
from telemetry import fastlog
from telemetry.channels import CHANNELS
from telemetry.fastlog import Columns, read_log_fast
from telemetry.logread import LogError, read_log
from telemetry.report import build_report

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    d = tmp_path_factory.mktemp("fastlog")
    out = []
    for i, kw in enumerate([{}, {"impedance_mode": "constant_high", "realtime": True, "plateau_force_n": 90.0},
                            {"safecfg_on": True, "safecfg_objective": "effective_mass"}]):
        p = d / f"synth{i}.lcm"
        synth.write_run(p, **kw)
        out.append(p)
    for scen, sets in (("approach", ["controller.collision_avoidance=on"]), ("impact_hand", []),
                       ("free_motion", ["sensor_fault0.kind=stuck_tof", "sensor_fault0.cuff=2",
                                        "sensor_fault0.start_s=0.5", "sensor_fault0.end_s=1.5"])):
        p = d / f"{scen}.lcm"
        cmd = [str(ROOT / "build" / "bin" / "robot-host"), "--sil", "--quiet", "--scenario",
               str(ROOT / "sim" / "scenarios" / f"{scen}.ini"), "--duration", "4", "--lcm", f"file://{p}?mode=w"]
        for s in sets:
            cmd += ["--set", s]
        subprocess.run(cmd, check=True, capture_output=True, timeout=300)
        out.append(p)
    return out


def same(a, b):
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        return np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float), equal_nan=True)
    return type(a) is type(b) and (a == b or (a != a and b != b))


def assert_same_log(ref, fast, p):
    """fast (read_log_fast's Log) is ref (read_log's) field by field; True if a proximity
    channel had messages of different lengths."""
    assert (fast.counts, fast.unknown_channels, fast.n_events, fast.size_bytes) == \
           (ref.counts, ref.unknown_channels, ref.n_events, ref.size_bytes), p
    assert list(fast.unknown_channels) == list(ref.unknown_channels), p   # first seen first
    varied = False
    for ch, t in CHANNELS.items():
        r, f = ref.of(ch), fast.of(ch)
        assert len(r) == len(f), (p, ch)
        for i in range(len(r)):
            for name in t.__slots__:
                assert same(getattr(r[i], name), getattr(f[i], name)), (p.name, ch, i, name)
        if ch == "CUFF_PROXIMITY" and r:
            varied |= len({m.n_points for m in r}) > 1
    return varied


def test_the_index_library_is_built_and_frames_the_logs(logs):
    # without build/lib/liblcmlog_index.so every log would go to read_log: correct, and the
    # other tests here would pass without testing the fast path
    assert fastlog.index_library() is not None, f"{fastlog.INDEX_LIBRARY} is missing: run make"
    by_channel, n = fastlog._frame(logs[3].read_bytes())
    ref = read_log(logs[3])
    assert n == ref.n_events
    assert {ch: len(starts) for ch, (starts, _) in by_channel.items()} == \
           {ch: c for ch, c in {**ref.counts, **ref.unknown_channels}.items() if c}


def test_without_the_index_library_logs_are_read_by_read_log(logs, monkeypatch):
    monkeypatch.setattr(fastlog, "index_library", lambda: None)
    fast = read_log_fast(logs[3])
    assert not any(isinstance(fast.of(ch), Columns) for ch in CHANNELS)
    assert_same_log(read_log(logs[3]), fast, logs[3])


def test_a_library_without_the_index_functions_counts_as_missing(monkeypatch):
    # an older build's library (or any other shared object at that path): not loaded, so such a
    # worker reads its logs with read_log and the campaign warns, instead of failing on a symbol
    import ctypes.util
    libm = ctypes.util.find_library("m")
    assert libm, "libm not found"
    monkeypatch.setattr(fastlog, "INDEX_LIBRARY", libm)
    fastlog.index_library.cache_clear()
    try:
        assert fastlog.index_library() is None
    finally:
        monkeypatch.undo()
        fastlog.index_library.cache_clear()
    assert fastlog.index_library() is not None


def test_a_mapped_file_reads_the_same(logs, tmp_path):
    # campaign workers map their own logs instead of reading them (no copy)
    for p in logs:
        fast = read_log_fast(p, mapped=True)
        assert isinstance(fast.of("CUFF_ROBOT_STATE"), Columns), "fell back to read_log"
        assert_same_log(read_log(p), fast, p)
    empty = tmp_path / "empty.lcm"
    empty.write_bytes(b"")
    assert _err(lambda q: read_log_fast(q, mapped=True), empty) == _err(read_log, empty)


def test_every_message_and_field_is_the_reference_decoders(logs):
    varied = False
    for p in logs:
        fast = read_log_fast(p)
        assert any(isinstance(fast.of(ch), Columns) for ch in CHANNELS), "the columnar path was not taken"
        varied |= assert_same_log(read_log(p), fast, p)
    assert varied, "no log had proximity messages of different lengths"


def test_reports_are_equal(logs):
    for p in logs:
        a = json.dumps(build_report(read_log(p)), sort_keys=True)
        b = json.dumps(build_report(read_log_fast(p)), sort_keys=True)
        assert a == b, p


def _err(reader, p):
    with pytest.raises(LogError) as e:
        reader(p)
    return str(e.value)


def test_broken_logs_give_the_reference_error(logs, tmp_path):
    data = logs[0].read_bytes()
    starts = synth.event_starts(logs[0])
    cases = {"truncated": data[:starts[len(starts) // 2] + 40],
             "junk": data[:starts[100]] + b"\x00junk!" + data[starts[100]:],
             "garbage": np.random.default_rng(1).integers(0, 256, 4096, dtype=np.uint8).tobytes(),
             "empty": b"",
             "short_tail": data + data[:20]}
    # a payload of another type on a channel with many messages (the columnar path)
    wrong = tmp_path / "wrongtype.lcm"
    log = lcm.EventLog(str(wrong), "w")
    for i in range(100):
        log.write_event(i, "CUFF_CYCLE", (cycle_t() if i != 70 else robot_state_t()).encode())
    log.close()
    paths = [wrong, tmp_path / "missing.lcm"]
    for name, b in cases.items():
        p = tmp_path / f"{name}.lcm"
        p.write_bytes(b)
        paths.append(p)
    for p in paths:
        assert _err(read_log_fast, p) == _err(read_log, p), p


SYNC_WORD = 0xEDA1DA01   # LCM's event sync word
SYNC = struct.pack(">I", SYNC_WORD)


def _event(i, channel, data):
    """One event as lcm's file provider writes it: header, channel name, payload."""
    ch = channel.encode() if isinstance(channel, str) else channel
    return struct.pack(">Iqqii", SYNC_WORD, i, 1000 * i, len(ch), len(data)) + ch + data


def _log(events):
    return b"".join(_event(i, ch, d) for i, (ch, d) in enumerate(events))


def _as_double(b):
    return struct.unpack(">d", b)[0]


def _sync_inside_log(tail=b""):
    """A log whose payloads hold the sync word at every byte alignment, fake event headers with
    random lengths, fake events that end where the next event but one starts, and whole logs
    (nested two deep) that end where their event ends; tail: the last payload's last bytes."""
    rng = np.random.default_rng(3)
    cyc = cycle_t()
    cyc.utime = 7
    inner = _log([("CUFF_CYCLE", cyc.encode())] * 3)
    nested = _log([("CUFF_CYCLE", cyc.encode()), ("RAW", inner), ("EMPTY", b"")])
    out, i = [], 0
    for k in range(200):
        s = robot_state_t()
        s.utime = k
        s.q_rad = [_as_double((b"\x11" * a + SYNC + b"\x22" * 4)[:8]) for a in range(5)] + \
                  [_as_double(b"\x33" * 6 + SYNC[:2]), _as_double(SYNC[2:] + b"\x44" * 6)]
        s.tau_ext_nm = [_as_double(SYNC + rng.bytes(4)) for _ in range(7)]
        out.append(_event(i, "CUFF_ROBOT_STATE", s.encode()))
        i += 1
        if k % 10 == 0:
            out.append(_event(i, "RAW", nested))
        elif k % 10 == 3:   # a fake header with random lengths
            out.append(_event(i, "RAW", SYNC + rng.bytes(40)))
        elif k % 10 == 6:   # a fake event over the rest of this payload and the whole next event
            nxt = _event(i + 1, "CUFF_CYCLE", cyc.encode())
            fake = struct.pack(">Iqqii", SYNC_WORD, 0, 0, 4, 32 + len(nxt)) + b"FAKE" + bytes(32)
            out += [_event(i, "RAW", fake), nxt]
            i += 1
        i += 1
    out.append(_event(i, "RAW", nested + tail))   # without a tail, the nested log ends the file
    return b"".join(out)


# the file's last bytes: the nested log's last event; the sync word where a header does not
# fit; a header of zero lengths
@pytest.mark.parametrize("tail", [b"", SYNC + b"\0" * 23, SYNC + b"\0" * 30])
def test_sync_word_inside_payloads_frames_as_read_log(tmp_path, tail):
    data = _sync_inside_log(tail)
    p = tmp_path / "sync.lcm"
    p.write_bytes(data)
    ref, fast = read_log(p), read_log_fast(p)
    assert data.count(SYNC) > 3 * ref.n_events   # the test has spurious starts
    assert isinstance(fast.of("CUFF_ROBOT_STATE"), Columns), "fell back to read_log"
    assert ref.counts["CUFF_ROBOT_STATE"] == 200 and ref.counts["CUFF_CYCLE"] == 20
    assert_same_log(ref, fast, p)


def _alike(p):
    """read_log_fast(p) does what read_log(p) does: the same Log or the same exception; the
    exception or None."""
    try:
        ref = read_log(p)
    except Exception as exc:
        with pytest.raises(type(exc)) as e:
            read_log_fast(p)
        assert str(e.value) == str(exc), p
        return exc
    assert_same_log(ref, read_log_fast(p), p)
    return None


def _set_lengths(data, start, clen=None, dlen=None):
    """data with the channel or data length of the event at start replaced."""
    b = bytearray(data)
    if clen is not None:
        b[start + 20:start + 24] = struct.pack(">i", clen)
    if dlen is not None:
        b[start + 24:start + 28] = struct.pack(">i", dlen)
    return bytes(b)


def test_broken_framing_falls_back_to_read_log(logs, tmp_path):
    data = logs[0].read_bytes()
    starts = synth.event_starts(logs[0])
    mid = starts[len(starts) // 2]
    dlen = struct.unpack_from(">i", data, mid + 24)[0]
    rng = np.random.default_rng(5)
    broken = {"truncated_last_1": data[:-1], "truncated_last_30": data[:-30],
              "truncated_header": data[:starts[-1] + 20],
              "dlen_plus_1": _set_lengths(data, mid, dlen=dlen + 1),
              "dlen_minus_1": _set_lengths(data, mid, dlen=dlen - 1),
              "dlen_negative": _set_lengths(data, mid, dlen=-4),
              "dlen_past_end": _set_lengths(data, mid, dlen=len(data)),
              "clen_0": _set_lengths(data, mid, clen=0),
              "clen_1000": _set_lengths(data, mid, clen=1000),
              "clen_negative": _set_lengths(data, mid, clen=-10),
              # well framed, but channel lengths lcm's reader refuses
              "no_channel": data[:mid] + _event(0, b"", b"xy") + data[mid:],
              "channel_1000": data + _event(0, "A" * 1000, b""),
              "garbage_tail": data + rng.integers(0, 256, 300, dtype=np.uint8).tobytes(),
              "sync_tail": data + SYNC + bytes(40),   # a header of zero lengths
              "short_sync_tail": data + SYNC + bytes(10),
              "junk_head": b"\0" + data,
              "event_tail": data + _event(0, "CUFF_CYCLE", cycle_t().encode())[:-1]}
    sync = _sync_inside_log()
    sync_starts = [0]
    while sync_starts[-1] < len(sync):
        c, d = struct.unpack_from(">ii", sync, sync_starts[-1] + 20)
        sync_starts.append(sync_starts[-1] + 28 + c + d)
    sync_starts.pop()
    raws = [s for s in sync_starts if sync[s + 28:s + 31] == b"RAW"]
    nested = max(struct.unpack_from(">i", sync, s + 24)[0] for s in raws)
    raw = [s for s in raws if struct.unpack_from(">i", sync, s + 24)[0] == nested][5]   # mid-log
    broken.update({"sync_dlen_minus_1": _set_lengths(sync, sync_starts[100], dlen=struct.unpack_from(
                       ">i", sync, sync_starts[100] + 24)[0] - 1),
                   "sync_truncated": sync[:-40], "sync_garbage_tail": sync + b"\xed\xa1\xda\x01junk"})
    for name, b in broken.items():
        p = tmp_path / f"{name}.lcm"
        p.write_bytes(b)
        assert isinstance(_alike(p), LogError), name
    # a RAW event shortened to nothing: its nested log's events are then events of the log (lcm
    # reads them so too), and they lead back to the next event
    p = tmp_path / "reframed.lcm"
    p.write_bytes(_set_lengths(sync, raw, dlen=0))
    assert _alike(p) is None
    assert read_log(p).counts["CUFF_CYCLE"] == 20 + 1


def test_many_channels_and_odd_names(tmp_path):
    cyc = cycle_t().encode()
    names = [f"X_{i:02d}" for i in range(40)] + ["A\0B", "A\0C", "A\0", "A\0\0", "Ä", "Äb", "CUFF_CYCLE_"]
    events = []
    for k in range(100):
        events.append(("CUFF_CYCLE", cyc))
        events.append((names[k % len(names)], b"" if k % 3 else bytes([k]) * k))
    p = tmp_path / "channels.lcm"
    p.write_bytes(_log(events))
    assert _alike(p) is None
    fast = read_log_fast(p)
    assert isinstance(fast.of("CUFF_CYCLE"), Columns), "fell back to read_log"
    assert len(fast.unknown_channels) == len(names)
    # more channels than MAX_CHANNELS: read_log reads it, with the same result
    many = [(f"C{i}", b"x") for i in range(fastlog.MAX_CHANNELS + 5)] + [("CUFF_CYCLE", cyc)] * 70
    p.write_bytes(_log(many))
    assert _alike(p) is None
    # a channel name that is not UTF-8: read_log's own exception
    p.write_bytes(_log([("CUFF_CYCLE", cyc)] * 70 + [(b"AB\xff", b"")]))
    assert isinstance(_alike(p), UnicodeDecodeError)


def test_strings_that_vary_within_a_channel(tmp_path):
    def read(name, strings):
        events = []
        for k in range(100):
            m = impedance_t()
            m.utime = k
            m.mode, m.schedule = strings[k % len(strings)]
            m.stability = "tank"
            m.k_nm_rad = [float(k)] * 7
            events.append(("CUFF_IMPEDANCE", m.encode()))
        p = tmp_path / f"{name}.lcm"
        p.write_bytes(_log(events))
        assert _alike(p) is None
        return read_log_fast(p).of("CUFF_IMPEDANCE")
    # "variable" and "variablf": one length, one layout, two values
    modes = [("variable", "ttc"), ("constant_high", "ttc"), ("variablf", "ttc"), ("constant_l\u00f6", "distance")]
    fast = read("modes", modes)
    assert isinstance(fast, Columns), "fell back to read_log"
    assert [(r.mode, r.schedule) for r in fast][:4] == modes
    # one payload length in two layouts (8 + 8 and 13 + 3 string bytes): read_log's messages too
    read("layouts", [("variable", "distance"), ("constant_high", "ttc")])
