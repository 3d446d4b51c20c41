"""telemetry.fastlog.read_log_fast is logread.read_log, faster: the same messages field by field
and the same report on synthetic and real robot-host logs (variable-length proximity points,
strings, booleans, float32 fields), and on a broken log the same LogError."""
import json
import pathlib
import subprocess

import lcm
import numpy as np
import pytest

import telemetry_synth as synth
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


def test_every_message_and_field_is_the_reference_decoders(logs):
    varied = False
    for p in logs:
        ref, fast = read_log(p), read_log_fast(p)
        assert (fast.counts, fast.unknown_channels, fast.n_events, fast.size_bytes) == \
               (ref.counts, ref.unknown_channels, ref.n_events, ref.size_bytes)
        assert any(isinstance(fast.of(ch), Columns) for ch in CHANNELS), "the columnar path was not taken"
        for ch, t in CHANNELS.items():
            r, f = ref.of(ch), fast.of(ch)
            assert len(r) == len(f), (p, ch)
            for i in range(len(r)):
                for name in t.__slots__:
                    assert same(getattr(r[i], name), getattr(f[i], name)), (p.name, ch, i, name)
            if ch == "CUFF_PROXIMITY" and r:
                varied |= len({m.n_points for m in r}) > 1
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
    from cuffsafe import robot_state_t, cycle_t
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
