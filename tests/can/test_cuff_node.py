"""HIL test of the cuff node process on SocketCAN: python-can plays the plant (stimulus on
vcan1) and the host (SYNC, commands, configuration on vcan0) to a running build/bin/cuff-node
and checks, decoded with cantools from proto/cuff.dbc and E2E-checked with the autosar-e2e
package, the proximity frames, heartbeats, counters and CRCs it sends; a configuration round
trip; and that 10,000 malformed frames at its receive ids leave it running with every one
of them counted. Runs natively where the kernel has vcan, else inside tools/canvm.
"""
import pathlib
import random
import signal
import subprocess
import time

import can
import cantools
import pytest
from e2e.p11 import e2e_p11_check, e2e_p11_protect

pytestmark = pytest.mark.vcan

ROOT = pathlib.Path(__file__).resolve().parents[2]
DB = cantools.database.load_file(ROOT / "proto" / "cuff.dbc")
STIM = cantools.database.load_file(ROOT / "proto" / "stimulus.dbc")
BUS, STIM_BUS = "vcan0", "vcan1"
BASE_COUNTS = 5_000_000


class Host:
    """The host side of the cuff bus for one node: E2E counters out, E2E checks in."""

    def __init__(self, node_id):
        self.n = node_id
        self.bus = can.Bus(interface="socketcan", channel=BUS, receive_own_messages=False)
        self.stim = can.Bus(interface="socketcan", channel=STIM_BUS, receive_own_messages=False)
        self.tx_counter = {}
        self.rx_counter = {}
        self.e2e_errors = []
        self.frames = []  # (t, name, decoded) of every node frame, in order
        self.stim_seq = 0

    def close(self):
        self.bus.shutdown()
        self.stim.shutdown()

    def send(self, name, **signals):
        msg = DB.get_message_by_name(name)
        c = self.tx_counter.get(msg.frame_id, 0)
        data = bytearray(msg.encode({"crc": 0, "counter": c, **signals}))
        e2e_p11_protect(data, msg.frame_id, length=msg.length, increment_counter=False)
        self.tx_counter[msg.frame_id] = (c + 1) % 15
        self.bus.send(can.Message(arbitration_id=msg.frame_id, data=bytes(data), is_extended_id=False))

    def sync(self, cycle):
        self.send("SYNC", cycle=cycle)

    def cmd(self, cmd):
        self.send(f"CMD_N{self.n}", cmd=cmd)

    def stimulus(self, module, tof_mm=None, tof_status=0, cap=None, strict=True):
        msg = STIM.get_message_by_name(f"STIM_N{self.n}")
        data = msg.encode(strict=strict, data={"module": module, "tof_new": int(tof_mm is not None),
                           "cap_new": int(cap is not None), "tof_status": tof_status,
                           "tof_mm": tof_mm or 0, "cap_counts": cap or 0,
                           "seq": self.stim_seq % 256})
        self.stim_seq += 1
        self.stim.send(can.Message(arbitration_id=msg.frame_id, data=data, is_extended_id=False))

    def pump(self, seconds, until=None, since=0.0):
        """Receive node frames for up to `seconds`, checking CRC and counter sequence;
        `until` sees only frames the kernel timestamped at or after `since` (time.time())."""
        end = time.monotonic() + seconds
        while True:
            left = end - time.monotonic()
            m = self.bus.recv(timeout=max(0.0, min(0.1, left)))
            if m is None:
                if left <= 0:
                    break
                continue
            try:
                dm = DB.get_message_by_frame_id(m.arbitration_id)
            except KeyError:
                continue
            if not dm.senders or dm.senders[0] != f"CUFF{self.n}":
                continue
            data = bytearray(m.data)
            assert len(data) == dm.length, f"{dm.name}: DLC {len(data)}"
            if not e2e_p11_check(data, dm.frame_id, length=dm.length):
                self.e2e_errors.append((dm.name, bytes(m.data).hex()))
            ctr = data[1] & 0x0F
            prev = self.rx_counter.get(dm.frame_id)
            if prev is not None and ctr != (prev + 1) % 15:
                self.e2e_errors.append((dm.name, f"counter {prev} -> {ctr}"))
            self.rx_counter[dm.frame_id] = ctr
            dec = dm.decode(bytes(m.data), decode_choices=False)
            self.frames.append((time.monotonic(), dm.name, dec))
            if until and m.timestamp >= since and until(dm.name, dec):
                return dm.name, dec
        return None

    def expect(self, name, seconds=5.0, where=lambda d: True, since=0.0):
        got = self.pump(seconds, until=lambda nm, d: nm == name and where(d), since=since)
        assert got is not None, f"no {name} within {seconds} s"
        return got[1]

    def cfg(self, op, param, value=0, index=0):
        self.send(f"CFG_REQ_N{self.n}", op=op, param=param, index=index, value=value)
        return self.expect(f"CFG_RSP_N{self.n}", where=lambda d: d["param"] == param)


def start_node(cuff, build, clock="wall"):
    args = [str(ROOT / "build" / "bin" / "cuff-node"), "--cuff", str(cuff), "--bus", BUS,
            "--stim", STIM_BUS, f"--{build}", "--clock", clock]
    return subprocess.Popen(args, stderr=subprocess.PIPE, text=True)


def stop_node(p):
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=20)
    assert p.returncode == 0, err
    assert "stopping" in err
    return err


@pytest.fixture
def rig(request):
    cuff, build, *clock = request.param
    node_id = cuff  # proto/cuffs.json: node ids equal cuff numbers
    host = Host(node_id)
    proc = start_node(cuff, build, *clock)
    yield host, proc
    if proc.poll() is None:  # the test failed before stopping it: show what the node counted
        proc.send_signal(signal.SIGTERM)
        try:
            print(proc.communicate(timeout=10)[1])
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
    host.close()


def boot(host):
    hb = host.expect(f"HB_N{host.n}", seconds=15.0)
    assert hb["state"] in (0, 1)  # BOOT first, then PRE_OPERATIONAL
    host.expect(f"HB_N{host.n}", where=lambda d: d["state"] == 1)


@pytest.mark.parametrize("rig", [(1, "fixed"), (3, "float")], indirect=True)
def test_stimulus_sync_proximity(rig):
    host, proc = rig
    boot(host)
    n = host.n
    modules = 12 if n in (1, 2) else 8
    # Lockstep-friendly timeouts for a slow (emulated) machine, via the config interface.
    assert host.cfg(1, 13, 10000)["result"] == 0          # DATA_TIMEOUT_MS
    assert host.cfg(1, 12, 0)["result"] == 0              # SYNC_TIMEOUT_MS off
    for rnd in range(4):
        for m in range(modules):
            near = m == 1
            host.stimulus(m, tof_mm=300 + 10 * m, cap=BASE_COUNTS + (150_000 if near and rnd else 0))
    host.stimulus(0, cap=BASE_COUNTS)                        # cap-only reading
    bad = can.Message(arbitration_id=0x100 + n, data=b"\x00\x01", is_extended_id=False)
    host.stim.send(bad)                                      # malformed stimulus: counted
    host.stimulus(modules, tof_mm=100, strict=False)         # no such module: counted
    host.pump(0.5)
    host.sync(1)
    host.pump(0.5)
    assert not [f for f in host.frames if f[1].startswith("PROX")], "PROX in PRE_OPERATIONAL"
    host.cmd(1)                                               # START
    host.expect(f"HB_N{n}", where=lambda d: d["state"] == 2)
    host.sync(0x2A)
    pairs = (modules + 1) // 2
    seen = {}
    host.pump(3.0, until=lambda nm, d: nm.startswith("PROX") and (seen.setdefault(nm, d) or True)
              and len(seen) == pairs)
    assert len(seen) == pairs
    for p in range(pairs):
        d = seen[f"PROX_N{n}_P{p}"]
        assert d["cycle"] == 0x2A & 0xF
        for j in range(2):
            m = 2 * p + j
            assert d[f"m{j}_status"] == 0, (m, d)
            assert abs(d[f"m{j}_range"] - (300 + 10 * m)) <= 1
            assert d[f"m{j}_cap"] == (1 if m == 1 else 0), (m, d)
    assert seen[f"PROX_N{n}_P0"]["m1_cap_strength"] == (150_000 // 4096) * 4096
    hb = host.expect(f"HB_N{n}")
    assert hb["state"] == 2 and hb["cfg_gen"] == 2
    host.cmd(2)                                               # STOP
    host.expect(f"HB_N{n}", where=lambda d: d["state"] == 1)
    assert not host.e2e_errors, host.e2e_errors[:5]
    hbs = [t for t, nm, _ in host.frames if nm == f"HB_N{n}"]
    assert len(hbs) >= 5
    err = stop_node(proc)
    assert "stim_bad 2" in err, err
    build = "float" if n == 3 else "fixed"      # --float exec'd build/bin/cuff-node-float
    assert f"{build} build" in err, err


@pytest.mark.parametrize("rig", [(2, "fixed")], indirect=True)
def test_config_round_trip(rig):
    host, proc = rig
    boot(host)
    r = host.cfg(1, 1, 55_000)                  # CAP_ON_COUNTS
    assert (r["result"], r["value"]) == (0, 55_000)
    r = host.cfg(0, 1)
    assert (r["result"], r["value"]) == (0, 55_000)
    r = host.cfg(1, 8, -9, index=11)            # TOF_OFFSET_MM of module 11
    assert (r["result"], r["index"], r["value"]) == (0, 11, -9)
    r = host.cfg(1, 9, 3)                       # HB_PERIOD_MS below its range
    assert (r["result"], r["value"]) == (3, 100)
    r = host.cfg(1, 2, 60_000)                  # off above on: refused, on kept
    assert r["result"] == 3
    r = host.cfg(0, 77)
    assert r["result"] == 1
    assert host.expect(f"HB_N{host.n}")["cfg_gen"] == 2
    assert not host.e2e_errors
    stop_node(proc)


def _known_ids():
    return {m.frame_id for m in DB.messages if "HOST" in m.senders}


@pytest.mark.parametrize("rig", [(2, "fixed")], indirect=True)
def test_10000_malformed_frames_counted(rig):
    host, proc = rig
    boot(host)
    n = host.n
    mine = {0x080: 4, 0x0A0 + n: 3, 0x300 + n: 8}            # id -> DLC of our receive messages
    unknown = [i for i in list(range(0x080, 0x100)) + list(range(0x300, 0x380))
               if i not in _known_ids()]
    rng = random.Random(3)
    frames, expect = [], {"wrong_dlc": 0, "bad_crc": 0, "unknown_id": 0}
    while len(frames) < 10_000:
        kind = rng.randrange(3)
        if kind == 0:
            fid, dlc = rng.choice(unknown), rng.randrange(9)
            expect["unknown_id"] += 1
        else:
            fid = rng.choice(list(mine))
            if kind == 1:
                dlc = rng.choice([d for d in range(9) if d != mine[fid]])
                expect["wrong_dlc"] += 1
            else:
                dlc = mine[fid]
                expect["bad_crc"] += 1
        data = bytearray(rng.randrange(256) for _ in range(dlc))
        if kind == 2:
            good = bytearray(data)
            e2e_p11_protect(good, fid, length=dlc, increment_counter=False)
            if good[0] == data[0]:
                data[0] ^= 0x55                               # make sure the CRC is wrong
        frames.append(can.Message(arbitration_id=fid, data=bytes(data), is_extended_id=False))
    for i in range(0, len(frames), 20):                       # ~20 frames per 10 ms window
        for f in frames[i:i + 20]:
            host.bus.send(f)
        time.sleep(0.01)
        if i % 200 == 0:
            host.pump(0)  # keep reading (and checking) the node's frames meanwhile
    assert proc.poll() is None, "node died under malformed frames"
    # A valid request after the flood: the node still works and its state is intact. While
    # the node still drains a backlog the request may itself be dropped as flood (counted);
    # the host retries, as a real host would.
    host.pump(1.0)        # read what the node sent during the flood (E2E-checked too)
    attempts, r = 0, None
    while r is None and attempts < 10:
        attempts += 1
        host.send(f"CFG_REQ_N{n}", op=0, param=1, index=0, value=0)
        got = host.pump(1.0, until=lambda nm, d: nm == f"CFG_RSP_N{n}")
        r = got[1] if got else None
    assert r is not None, "no answer to a valid request after the flood"
    assert (r["result"], r["value"]) == (0, 40_000)
    host.pump(2.0)        # later answers to the retried requests, if any
    t0 = time.time()      # DIAG frames sent from now on count everything that arrived before
    rx = host.expect(f"DIAG_RX_N{n}", seconds=5.0, since=t0)
    hw = host.expect(f"DIAG_HW_N{n}", seconds=5.0, since=t0)
    total = rx["wrong_dlc"] + rx["bad_crc"] + rx["unknown_id"] + hw["flood"]
    print(f"counted: {rx} flood {hw['flood']}; sent {expect}")
    print(f"valid requests sent after the flood: {attempts}")
    assert total == 10_000 + attempts - 1
    for k in expect:
        assert expect[k] - hw["flood"] <= rx[k] <= expect[k]
    hb = host.expect(f"HB_N{n}")
    assert hb["state"] == 1 and hb["cfg_gen"] == 0
    assert not host.e2e_errors, host.e2e_errors[:5]
    err = stop_node(proc)
    assert f"accepted {attempts} " in err                     # only the valid requests


@pytest.mark.parametrize("rig", [(3, "float", "plant")], indirect=True)
def test_plant_clock_drives_node_time(rig):
    """--clock plant: the node's time is the plant's (STIM_TIME), not the wall clock."""
    host, proc = rig
    hb = host.expect("HB_N3", seconds=15.0)
    assert hb["state"] == 0                       # boot-up heartbeat needs no time
    host.pump(1.5)                                # 1.5 s of wall time, no plant time
    assert [nm for _, nm, _ in host.frames].count("HB_N3") == 1
    msg = STIM.get_message_by_name("STIM_TIME")
    for k in range(101):                          # plant time 0 .. 1000 ms in 10 ms steps
        host.stim.send(can.Message(arbitration_id=msg.frame_id, is_extended_id=False,
                                   data=msg.encode({"time": 10_000 * k})))
        time.sleep(0.005)
    host.pump(1.0)
    hbs = [d for _, nm, d in host.frames if nm == "HB_N3"][1:]
    assert 9 <= len(hbs) <= 11, len(hbs)          # 100 ms heartbeat period in plant time
    assert 900 <= hbs[-1]["uptime"] <= 1000
    assert all(d["state"] == 1 for d in hbs)
    assert not host.e2e_errors
    stop_node(proc)
