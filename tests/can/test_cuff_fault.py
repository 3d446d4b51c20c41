"""tools/cuff-fault on vcan: each subcommand's effect on the bus, seen with python-can and
decoded with cantools / checked with autosar-e2e (independently of the tool's own code).

Needs vcan0, vcan1, vcan2: natively where the kernel has SocketCAN, else inside tools/canvm:
    tools/canvm -- .venv/bin/python -m pytest -m vcan tests/can/test_cuff_fault.py
The usage-error tests need no bus and run in the ordinary (not vcan) suite.

Starting the command costs ~45 s in the software-emulated CAN VM (Python, python-can and
cantools start-up), so the flood test and the first gateway test run tools/cuff-fault as a
process (the whole command line path), the others call its main() in this process: the same
code after interpreter start-up.
"""
import json
import math
import pathlib
import subprocess
import sys
import threading
import time

import can
import cantools
import pytest
from e2e.p11 import E2E_P11_DATAID_BOTH, e2e_p11_check, e2e_p11_protect

ROOT = pathlib.Path(__file__).resolve().parents[2]
TOOL = ROOT / "tools" / "cuff-fault"
CUFF = cantools.database.load_file(str(ROOT / "proto" / "cuff.dbc"))
STIM = cantools.database.load_file(str(ROOT / "proto" / "stimulus.dbc"))

vcan = pytest.mark.vcan


from cufffault import cli, gateway
from cufffault.actionlog import ActionLog


def run_tool(*args, log=None, timeout=300, check=True, process=False, stop=None):
    """tools/cuff-fault ARGS as a process (process=True), or its main() in this process (stop:
    a threading.Event that ends it early, as SIGTERM ends the process)."""
    argv = (["--log", str(log)] if log else []) + [str(a) for a in args]
    if process:
        cmd = [sys.executable, str(TOOL)] + argv
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        rc, err = r.returncode, r.stderr
    else:
        try:
            rc = cli.main(argv, "cuff-fault", "", stop=stop)
        except SystemExit as e:
            rc = e.code
        err = ""
    if check:
        assert rc == 0, f"{argv} -> {rc}\n{err}"
    return rc, err


def read_log(path):
    return [json.loads(line) for line in pathlib.Path(path).read_text().splitlines()]


def crc_ok(frame_id, data):
    return e2e_p11_check(bytearray(data), frame_id, length=len(data), data_id_mode=E2E_P11_DATAID_BOTH)


class Collector(can.Listener):
    """Every frame on a bus from now on, read by a python-can Notifier thread (so the
    socket's receive buffer never overflows while a test sends). A Listener with on_error:
    the ENETDOWN its socket reports when the interface goes down does not end that thread."""

    def __init__(self, channel):
        self.bus = can.Bus(interface="socketcan", channel=channel, receive_own_messages=False)
        self.frames = []
        self.errors = []
        self._lock = threading.Lock()
        self.notifier = can.Notifier(self.bus, [self], timeout=0.05)

    def on_message_received(self, msg):
        if not msg.is_error_frame:
            with self._lock:
                self.frames.append(msg)

    def on_error(self, exc):
        self.errors.append(exc)
        time.sleep(0.01)

    def wait_for(self, pred, limit_s=30.0):
        """The frames so far, once pred(frames) holds or limit_s passed."""
        t_end = time.monotonic() + limit_s
        while True:
            with self._lock:
                got = list(self.frames)
            if pred(got) or time.monotonic() > t_end:
                return got
            time.sleep(0.02)

    def wait(self, n=None, quiet_s=1.5, limit_s=60.0):
        """Until n frames arrived (then a short grace for extras), or nothing new for quiet_s."""
        t_end = time.monotonic() + limit_s
        last_len, last_t = -1, time.monotonic()
        while time.monotonic() < t_end:
            with self._lock:
                k = len(self.frames)
            if k != last_len:
                last_len, last_t = k, time.monotonic()
            if n is not None and k >= n and time.monotonic() - last_t > 0.3:
                break
            if n is None and time.monotonic() - last_t > quiet_s:
                break
            if n is not None and k < n and time.monotonic() - last_t > 3 * quiet_s:
                break
            time.sleep(0.02)
        with self._lock:
            return list(self.frames)

    def close(self):
        self.notifier.stop()
        self.bus.shutdown()


@pytest.fixture
def rx0():
    c = Collector("vcan0")
    yield c
    c.close()


@pytest.fixture
def rx1():
    c = Collector("vcan1")
    yield c
    c.close()


@pytest.fixture
def rx2():
    c = Collector("vcan2")
    yield c
    c.close()


# ---------------------------------------------------------------- usage (no bus needed)

@pytest.mark.parametrize("argv", [
    [],                                                    # no subcommand
    ["bogus"],                                             # unknown subcommand
    ["flood"],                                             # --bus missing
    ["flood", "--bus", "vcan0"],                           # neither --count nor --duration
    ["flood", "--bus", "vcan0", "--count", "1", "--id", "0x800"],   # not an 11-bit id
    ["spoof", "--bus", "vcan0", "--node", "4", "--count", "1"],     # node not configured
    ["spoof", "--bus", "vcan0", "--node", "1", "--count", "1", "--range-mm", "2000"],
    ["spoof", "--bus", "vcan0", "--node", "1", "--count", "1", "--counter-start", "15"],
    ["gateway", "--node", "1", "--drop", "1.5"],
    ["gateway", "--node", "1", "--node-bus", "vcan0"],     # both sides the same bus
    ["stuck-tof", "--node", "3", "--module", "8", "--count", "1"],  # node 3 has modules 0..7
    ["stuck-tof", "--node", "1", "--mm", "70000", "--count", "1"],  # tof_mm is 16 bits
    ["noise", "--node", "1", "--burst-ms", "600", "--count", "1"],
    ["--seed", "-3", "random", "--bus", "vcan0", "--count", "1"],
])
def test_usage_errors_exit_2(argv):
    rc, err = run_tool(*argv, check=False, process=True)
    assert rc == 2, (argv, rc, err)
    assert "usage:" in err and "error:" in err


def test_help_lists_every_subcommand():
    r = subprocess.run([sys.executable, str(TOOL), "--help"], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0
    for sub in ("replay", "spoof", "flood", "dlc", "random", "gateway", "stuck-tof", "stuck-cap",
                "noise"):
        assert sub in r.stdout


# ---------------------------------------------------------------- additive faults

@vcan
def test_flood_sends_exact_frames_and_logs_each(rx0, tmp_path):
    """As a process, run until SIGTERM (as a user's kill or Ctrl-C ends it): exit 0, and the
    log's end record counts exactly the frames sent, each logged and each on the bus."""
    log = tmp_path / "flood.jsonl"
    cmd = [sys.executable, str(TOOL), "--log", str(log), "flood", "--bus", "vcan0", "--id", "0x001",
           "--dlc", "2", "--rate-hz", "500", "--duration", "600"]
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    seen = None
    try:
        seen = len(rx0.wait_for(lambda fs: len(fs) >= 300, limit_s=240))
    finally:
        proc.terminate()
        try:
            _, err = proc.communicate(timeout=120)
        except subprocess.TimeoutExpired:
            proc.kill()
            _, err = proc.communicate()
            pytest.fail(f"cuff-fault flood still running 120 s after SIGTERM ({seen} frames seen "
                        f"before it); its stderr: {err}")
    assert seen >= 300, (seen, err)
    assert proc.returncode == 0, err
    recs = read_log(log)
    assert recs[0]["action"] == "start" and recs[-1]["action"] == "end"
    sends = [r for r in recs if r["action"] == "send"]
    assert recs[-1]["frames"] == len(sends) >= 300 and {r["id"] for r in sends} == {1}
    assert f"flood: {len(sends)} frames sent" in err
    got = rx0.wait(len(sends))
    assert len(got) == len(sends)
    assert all(m.arbitration_id == 1 and m.dlc == 2 and bytes(m.data) == b"\0\0" for m in got)
    mono = [r["t_mono"] for r in recs]
    assert mono == sorted(mono)
    assert abs(recs[0]["t_wall"] - time.time()) < 300


@vcan
def test_spoof_heartbeat_with_valid_crc_and_counting_counter(rx0):
    run_tool("spoof", "--bus", "vcan0", "--node", "2", "--msg", "hb", "--count", "5",
             "--counter-start", "12", "--state", "3", "--rate-hz", "200")
    got = rx0.wait(5)
    assert [m.arbitration_id for m in got] == [0x702] * 5
    for m in got:
        sig = CUFF.decode_message(m.arbitration_id, bytes(m.data), decode_choices=False)
        assert sig["state"] == 3
        assert crc_ok(m.arbitration_id, bytes(m.data))
    assert [m.data[1] & 0x0F for m in got] == [12, 13, 14, 0, 1]


@vcan
def test_spoof_bad_crc_and_fixed_counter(rx0):
    run_tool("spoof", "--bus", "vcan0", "--node", "1", "--msg", "prox", "--count", "12",
             "--e2e", "bad", "--counter", "fixed", "--counter-start", "4", "--range-mm", "1000",
             "--rate-hz", "500")
    got = rx0.wait(12)
    prox = sorted(m.frame_id for m in CUFF.messages if m.name.startswith("PROX_N1_"))
    assert [m.arbitration_id for m in got] == prox * 2
    for m in got:
        assert not crc_ok(m.arbitration_id, bytes(m.data))
        assert m.data[1] & 0x0F == 4
        sig = CUFF.decode_message(m.arbitration_id, bytes(m.data), decode_choices=False)
        assert sig["m0_range"] == 1000 and sig["m1_range"] == 1000


@vcan
def test_dlc_sweep_gives_every_wrong_dlc(rx0):
    run_tool("dlc", "--bus", "vcan0", "--node", "3", "--msg", "hb", "--sweep", "--count", "8",
             "--rate-hz", "500")
    got = rx0.wait(8)
    assert [m.arbitration_id for m in got] == [0x703] * 8
    assert [m.dlc for m in got] == [0, 1, 2, 3, 4, 5, 6, 7]   # all but the contract's 8


@vcan
def test_random_is_reproducible_by_seed(rx0):
    run_tool("--seed", "7", "random", "--bus", "vcan0", "--count", "60", "--rate-hz", "1000")
    a = rx0.wait(60)
    rx0.frames.clear()
    run_tool("--seed", "7", "random", "--bus", "vcan0", "--count", "60", "--rate-hz", "1000")
    b = rx0.wait(60)
    key = lambda fs: [(m.arbitration_id, m.dlc, bytes(m.data)) for m in fs]  # noqa: E731
    assert len(a) == 60 and key(a) == key(b)
    ids = {m.frame_id for m in CUFF.messages}
    assert {m.arbitration_id for m in a} <= ids
    assert len({m.dlc for m in a}) > 4


@vcan
def test_replay_candump_log_in_order_and_timing(rx0, tmp_path):
    log = tmp_path / "capture.log"
    lines = [f"({100.0 + 0.02 * i:.6f}) vcan0 {0x701 + (i % 2):03X}#{i:02X}{'00' * 7}" for i in range(6)]
    log.write_text("\n".join(lines) + "\n")
    t0 = time.monotonic()
    run_tool("replay", "--bus", "vcan0", "--file", log)
    elapsed = time.monotonic() - t0
    got = rx0.wait(6)
    assert [(m.arbitration_id, m.data[0]) for m in got] == [(0x701 + (i % 2), i) for i in range(6)]
    assert elapsed >= 0.1   # five recorded gaps of 20 ms are kept (lower bound: sleeps)
    rx0.frames.clear()
    run_tool("replay", "--bus", "vcan0", "--file", log, "--node", "2", "--speed", "0", "--loop", "2")
    got = rx0.wait(6)
    assert [(m.arbitration_id, m.data[0]) for m in got] == [(0x702, i) for i in (1, 3, 5)] * 2


# ---------------------------------------------------------------- gateway

def protected_hb(node, k):
    """A node's heartbeat with a valid E2E, uptime k: every frame distinct."""
    m = CUFF.get_message_by_name(f"HB_N{node}")
    data = bytearray(m.encode({"crc": 0, "counter": k % 15, "state": 2, "fault": 0, "time_base": 0, "uptime": k,
                               "cfg_gen": 0}))
    e2e_p11_protect(data, m.frame_id, increment_counter=False, data_id_mode=E2E_P11_DATAID_BOTH)
    return can.Message(arbitration_id=m.frame_id, data=bytes(data), is_extended_id=False)


def hb_uptime(m):
    return CUFF.decode_message(m.arbitration_id, bytes(m.data), decode_choices=False)["uptime"]


class Gateway:
    """tools/cuff-fault gateway, as a process (stopped with SIGTERM) or in a thread."""
    runs = 0

    def __init__(self, tmp_path, seed, *args, process=False):
        Gateway.runs += 1
        self.log = tmp_path / f"gw{Gateway.runs}.jsonl"   # a fresh log: "ready" is this run's
        argv = ["--seed", str(seed), "--log", str(self.log), "gateway", *[str(a) for a in args]]
        self.proc = self.thread = None
        if process:
            self.proc = subprocess.Popen([sys.executable, str(TOOL), *argv],
                                         stderr=subprocess.PIPE, text=True)
        else:
            ns = cli.parse(argv)
            self.stop_event = ns.stop
            self.alog = ActionLog(ns.log, "gateway")
            import random
            self.thread = threading.Thread(target=gateway.run, daemon=True,
                                           args=(ns, self.alog, random.Random(ns.seed)))
            self.thread.start()
        t_end = time.monotonic() + 240
        while time.monotonic() < t_end:
            if self.log.exists() and any(r["action"] == "ready" for r in read_log(self.log)):
                return
            if self.proc is not None:
                assert self.proc.poll() is None, self.proc.stderr.read()
            else:
                assert self.thread.is_alive()
            time.sleep(0.05)
        raise AssertionError("gateway did not come up")

    def stop(self):
        if self.proc is not None:
            self.proc.terminate()
            _, err = self.proc.communicate(timeout=120)
            assert self.proc.returncode == 0, err
        else:
            self.stop_event.set()
            self.thread.join(timeout=120)
            assert not self.thread.is_alive()
            self.alog.close()
        recs = read_log(self.log)
        return recs, next(r for r in reversed(recs) if r["action"] == "end")


def send_paced(bus, msgs, gap_s=0.002):
    for m in msgs:
        bus.send(m)
        time.sleep(gap_s)


def binomial_ok(k, n, p, sigmas=4.0):
    return abs(k - n * p) <= sigmas * math.sqrt(n * p * (1 - p)) + 1


@vcan
def test_gateway_drop_rate_and_passthrough(rx0, rx2, tmp_path):
    gw = Gateway(tmp_path, 11, "--node", "1", "--drop", "0.3", process=True)
    n = 600
    with can.Bus(interface="socketcan", channel="vcan2") as node_side, \
         can.Bus(interface="socketcan", channel="vcan0") as host_side:
        msgs = []
        for k in range(n):
            msgs.append(protected_hb(1, k))
            if k % 6 == 0:
                msgs.append(protected_hb(2, k))        # another node: never touched
        send_paced(node_side, msgs)
        send_paced(host_side, [can.Message(arbitration_id=0x080, data=bytes([0, i, 0, 0]),
                                           is_extended_id=False) for i in range(20)])
        up = rx0.wait(quiet_s=2.0)
        down = [m for m in rx2.wait(quiet_s=2.0) if m.arbitration_id == 0x080]
    recs, end = gw.stop()
    n1 = [m for m in up if m.arbitration_id == 0x701]
    n2 = [m for m in up if m.arbitration_id == 0x702]
    assert [hb_uptime(m) for m in n2] == list(range(0, n, 6))
    dropped = n - len(n1)
    assert end["drop"] == dropped and end["target"] == n
    assert len([r for r in recs if r["action"] == "drop"]) == dropped
    assert binomial_ok(dropped, n, 0.3), dropped
    # What got through is unchanged and in order.
    up_t = [hb_uptime(m) for m in n1]
    assert up_t == sorted(up_t) and all(crc_ok(0x701, bytes(m.data)) for m in n1)
    assert [m.data[1] for m in down] == list(range(20))   # host -> node side, untouched


@vcan
def test_gateway_duplicate_and_corrupt_rates(rx0, tmp_path):
    gw = Gateway(tmp_path, 5, "--node", "3", "--dup", "0.2", "--corrupt", "0.2")
    n = 500
    sent = [protected_hb(3, k) for k in range(n)]
    with can.Bus(interface="socketcan", channel="vcan2") as node_side:
        send_paced(node_side, sent)
        got = rx0.wait(quiet_s=2.0)
    recs, end = gw.stop()
    by_bytes = {bytes(m.data): k for k, m in enumerate(sent)}
    good = [m for m in got if bytes(m.data) in by_bytes]
    bad = [m for m in got if bytes(m.data) not in by_bytes]
    dups = len(got) - n
    assert end["dup"] == dups and end["corrupt"] == len({bytes(m.data) for m in bad})
    assert binomial_ok(dups, n, 0.2) and binomial_ok(end["corrupt"], n, 0.2), (dups, end)
    for m in bad:   # one flipped bit, and the CRC sees it
        assert not crc_ok(0x703, bytes(m.data))
        assert min(bin(int.from_bytes(bytes(m.data), "big") ^ int.from_bytes(bytes(s.data), "big")
                       ).count("1") for s in sent) == 1
    assert all(crc_ok(0x703, bytes(m.data)) for m in good)
    logged = [r for r in recs if r["action"] == "corrupt"]
    assert {r["data"] for r in logged} == {bytes(m.data).hex() for m in bad}


@vcan
def test_gateway_delay_and_reorder(rx0, tmp_path):
    gw = Gateway(tmp_path, 1, "--node", "1", "--delay", "1", "--delay-ms", "300")
    with can.Bus(interface="socketcan", channel="vcan2") as node_side:
        t_sent = time.time()
        node_side.send(protected_hb(1, 1))
        node_side.send(protected_hb(2, 2))      # not delayed: overtakes
        got = rx0.wait(2)
    gw.stop()
    assert [m.arbitration_id for m in got] == [0x702, 0x701]
    # The gateway got it after t_sent and held it 300 ms (receive times are wall clock).
    assert got[1].timestamp - t_sent >= 0.295
    rx0.frames.clear()
    gw = Gateway(tmp_path, 1, "--node", "1", "--reorder", "1", "--hold-ms", "5000")
    with can.Bus(interface="socketcan", channel="vcan2") as node_side:
        for k in range(4):
            node_side.send(protected_hb(1, k))
            time.sleep(0.05)
        got = rx0.wait(4)
    recs, end = gw.stop()
    order = [hb_uptime(m) for m in got]
    assert order == [1, 0, 3, 2] and end["reorder"] == 2


# ---------------------------------------------------------------- sensor faults (vcan1)

@vcan
def test_stuck_tof_frames(rx1, tmp_path):
    log = tmp_path / "tof.jsonl"
    run_tool("stuck-tof", "--node", "1", "--module", "3", "--mm", "250", "--count", "10",
             "--rate-hz", "200", log=log)
    got = rx1.wait(10)
    assert len(got) == 10 and {m.arbitration_id for m in got} == {0x101}
    seqs = []
    for m in got:
        s = STIM.decode_message(m.arbitration_id, bytes(m.data))
        assert (s["module"], s["tof_new"], s["tof_mm"], s["tof_status"], s["cap_new"]) == (3, 1, 250, 0, 0)
        seqs.append(s["seq"])
    assert [(b - a) % 256 for a, b in zip(seqs, seqs[1:])] == [1] * 9
    assert len([r for r in read_log(log) if r["action"] == "send"]) == 10


@vcan
def test_stuck_cap_all_modules(rx1):
    run_tool("stuck-cap", "--node", "3", "--module", "all", "--counts", "4000000", "--count", "16",
             "--rate-hz", "100")
    got = rx1.wait(16)
    dec = [STIM.decode_message(m.arbitration_id, bytes(m.data)) for m in got]
    assert [d["module"] for d in dec] == list(range(8)) * 2
    assert all(d["cap_new"] == 1 and d["cap_counts"] == 4000000 and d["tof_new"] == 0 for d in dec)


@vcan
def test_noise_burst(rx1):
    run_tool("--seed", "3", "noise", "--node", "2", "--module", "5", "--count", "30",
             "--rate-hz", "500", "--burst-ms", "1000", "--every-ms", "1000", "--max-mm", "1300")
    a = [STIM.decode_message(m.arbitration_id, bytes(m.data)) for m in rx1.wait(30)]
    assert len(a) == 30
    assert all(d["module"] == 5 and 0 <= d["tof_mm"] <= 1300 and d["tof_new"] == 1 for d in a)
    assert len({d["tof_mm"] for d in a}) > 20     # noise, not a stuck value


@vcan
def test_follow_answers_each_true_reading(rx1, tmp_path):
    log = tmp_path / "follow.jsonl"
    t = threading.Thread(target=run_tool, daemon=True, kwargs={"log": log}, args=(
        "stuck-tof", "--node", "1", "--module", "2", "--mm", "123", "--follow",
        "--per-sample", "3", "--rate-hz", "0.02", "--count", "4"))
    t.start()
    first = rx1.wait(1, limit_s=120)          # the paced frame at t = 0: the tool is up
    assert len(first) == 1
    rx1.frames.clear()
    plant = STIM.get_message_by_name("STIM_N1")
    with can.Bus(interface="socketcan", channel="vcan1") as b:
        for mod in (4, 2):                      # module 4 is not the target: no answer
            b.send(can.Message(arbitration_id=plant.frame_id, is_extended_id=False,
                               data=plant.encode({"module": mod, "seq": 200, "tof_new": 1,
                                                  "cap_new": 0, "tof_status": 0,
                                                  "tof_mm": 800, "cap_counts": 0})))
            time.sleep(0.5)
        t.join(timeout=120)                     # --count 4: the paced frame + 3 answers
    assert not t.is_alive()
    got = [STIM.decode_message(m.arbitration_id, bytes(m.data)) for m in rx1.wait(quiet_s=1.0)]
    got = [d for d in got if d["tof_mm"] != 800]    # not the plant frames we sent
    assert [(d["module"], d["tof_mm"]) for d in got] == [(2, 123)] * 3
    sends = [r for r in read_log(log) if r["action"] == "send"]
    assert len(sends) == 4 and sum("follows" in r for r in sends) == 3


# ---------------------------------------------------------------- interfaces going down and up

def ip_links(state, *ifnames):
    """ip link set IF down|up for each interface, in one ip(8) process (one process start
    costs ~0.6 s in the emulated CAN VM)."""
    cmds = "".join(f"link set {i} {state}\n" for i in ifnames)
    subprocess.run(["ip", "-batch", "-"], input=cmds, text=True, check=True, timeout=60)


def bounce(*ifnames, down_s=0.3, during=None):
    """Take the interfaces down for down_s (during() runs meanwhile), then up again; returns
    the monotonic times (before down, down done, before up, up done)."""
    t0 = time.monotonic()
    ip_links("down", *ifnames)
    try:
        t1 = time.monotonic()
        if during is not None:
            during()
        time.sleep(max(0.0, t1 + down_s - time.monotonic()))
        t2 = time.monotonic()
    finally:
        ip_links("up", *ifnames)
    return t0, t1, t2, time.monotonic()


def distinct_frames(ids, n, tag):
    """n frames cycling through ids and through every DLC 0..8, the payload tagged."""
    out = []
    for k in range(n):
        dlc = k % 9
        data = bytes([tag, k, 0xA5, 0x5A, k ^ tag, 0xFF, 0x00, tag + k])[:dlc]
        out.append(can.Message(arbitration_id=ids[k % len(ids)], data=data, dlc=dlc, is_extended_id=False))
    return out


def key(msgs):
    return [(m.arbitration_id, m.dlc, bytes(m.data)) for m in msgs]


def send_fresh(channel, msgs):
    """Send on a socket opened now: one kept across a bounce would first report the old
    ENETDOWN (the kernel keeps it pending until the socket's next operation)."""
    with can.Bus(interface="socketcan", channel=channel) as b:
        send_paced(b, msgs, gap_s=0.001)


UP_IDS = [m.frame_id for m in CUFF.messages if m.senders == ["CUFF3"]]       # node 3 -> host
DOWN_IDS = [m.frame_id for m in CUFF.messages if m.receivers == {"CUFF3"}]    # host -> node 3


def assert_forwards_both_ways(rx0, rx2, tag):
    """Frames both ways through a gateway for node 3: each side gets exactly the other
    side's (id, dlc, data), in order."""
    ups, downs = distinct_frames(UP_IDS, 12, tag), distinct_frames(DOWN_IDS, 9, tag + 1)
    mark = {id(rx0): len(rx0.frames), id(rx2): len(rx2.frames)}
    send_fresh("vcan2", ups)
    send_fresh("vcan0", downs)
    for rx, ids, want in ((rx0, UP_IDS, ups), (rx2, DOWN_IDS, downs)):
        sel = lambda fs: [m for m in fs[mark[id(rx)]:] if m.arbitration_id in ids]  # noqa: E731
        got = sel(rx.wait_for(lambda fs: len(sel(fs)) >= len(want)))
        assert key(got) == key(want), (tag, rx.bus.channel_info)
    return len(ups) + len(downs)


def wait_log(path, pred, limit_s=30.0):
    """The log's records once pred(records) holds or limit_s passed."""
    t_end = time.monotonic() + limit_s
    while True:
        recs = read_log(path) if pathlib.Path(path).exists() else []
        if pred(recs) or time.monotonic() > t_end:
            return recs
        time.sleep(0.02)


def gap_records(recs, bus):
    return ([r for r in recs if r["action"] == "bus_down" and r["bus"] == bus],
            [r for r in recs if r["action"] == "bus_up" and r["bus"] == bus])


@vcan
def test_gateway_resumes_after_either_side_goes_down(rx0, rx2, tmp_path):
    """vcan0 (host side) down 0.3 s and up, then vcan2 (node side): after each bounce both
    directions forward exact frames again; what was sent into the dead side in the gap is
    either lost (counted in bus_up) or forwarded after it, in order, never changed; one
    bus_down and one bus_up per bounce."""
    gw = Gateway(tmp_path, 2, "--node", "3", "--direction", "both")

    def gap_check(down_bus, other_rx, t, gaps):
        recs = read_log(gw.log)
        downs, ups = gap_records(recs, down_bus)
        assert len(downs) == 1 and len(ups) == 1, (down_bus, downs, ups)
        assert downs[0]["errno"] == 100 and "Network is down" in downs[0]["error"]
        assert t[0] <= downs[0]["t_mono"] <= t[3]           # seen while it was down
        assert ups[0]["t_mono"] >= t[2]                      # through again only once up
        assert ups[0]["gap_s"] == pytest.approx(ups[0]["t_mono"] - downs[0]["t_mono"], abs=1e-5)
        through = [m for m in other_rx.frames if m.arbitration_id == gaps[0].arbitration_id]
        lost = ups[0]["lost"]
        assert lost >= 1 and key(through) == key(gaps[lost:])   # the first `lost` were lost
        return lost

    # Frames sent into each gap, with an id of their own.
    gaps0, gaps2 = distinct_frames([0x5F0], 8, 0x90), distinct_frames([0x5F2], 8, 0xA0)
    try:
        n = assert_forwards_both_ways(rx0, rx2, 0x10)
        t = bounce("vcan0", during=lambda: send_fresh("vcan2", gaps0))   # host side down
        n += assert_forwards_both_ways(rx0, rx2, 0x20)
        lost0 = gap_check("vcan0", rx0, t, gaps0)
        t = bounce("vcan2", during=lambda: send_fresh("vcan0", gaps2))   # node side down
        n += assert_forwards_both_ways(rx0, rx2, 0x30)
        lost2 = gap_check("vcan2", rx2, t, gaps2)
    finally:
        recs, end = gw.stop()
    assert end["gaps"] == 2 and end["lost"] == lost0 + lost2
    assert end["buses"]["vcan0"]["lost"] == lost0 and end["buses"]["vcan2"]["lost"] == lost2
    assert end["forwarded"] == n + 2 * 8 - lost0 - lost2
    assert not [r for r in recs if r["action"] == "error"]


@vcan
def test_gateway_reopens_a_deleted_interface(rx0, tmp_path):
    """vcan2 deleted and created again: the gateway's socket on it is unbound for good
    (ENODEV), so it opens a new one once vcan2 exists and forwards both ways again."""
    gw = Gateway(tmp_path, 3, "--node", "3", "--direction", "both")
    vcan2_gap = lambda action: lambda recs: [  # noqa: E731
        r for r in recs if r["action"] == action and r.get("bus") == "vcan2"]
    try:
        subprocess.run(["ip", "link", "del", "vcan2"], check=True, timeout=60)
        downs = vcan2_gap("bus_down")(wait_log(gw.log, vcan2_gap("bus_down")))
    finally:
        subprocess.run(["ip", "-batch", "-"], text=True, timeout=60, input=(
            "link add dev vcan2 type vcan\nlink set vcan2 txqueuelen 1000\nlink set vcan2 up\n"))
    assert [r["errno"] for r in downs] in ([19], [100])    # ENODEV, or ENETDOWN seen first
    assert vcan2_gap("bus_reopen")(wait_log(gw.log, vcan2_gap("bus_reopen")))
    rx2 = Collector("vcan2")        # the fixture's socket died with the old vcan2
    try:
        n = assert_forwards_both_ways(rx0, rx2, 0x40)
    finally:
        rx2.close()
    recs, end = gw.stop()
    assert len(vcan2_gap("bus_up")(recs)) == 1 and end["gaps"] == 1 and end["lost"] == 0
    assert end["forwarded"] == n


@vcan
def test_injectors_keep_sending_through_a_bounce(rx0, rx1, tmp_path):
    """A flood on vcan0 and a stuck ToF (--follow: it sits in a receive) on vcan1 run on
    while both interfaces go down for 0.3 s and up; both send again after it, the log has
    one gap each, and the end record counts what was sent and what was lost.

    They run until stopped (as SIGTERM stops the process), not for a --duration: how long
    `ip link` takes in the emulated VM under load is unknown, and a wall-clock end could come
    before the bounce (it did: the tools ended at 5 s, the bounce finished later)."""
    logs = {"vcan0": tmp_path / "flood.jsonl", "vcan1": tmp_path / "tof.jsonl"}
    cmds = {"vcan0": ("flood", "--bus", "vcan0", "--id", "0x011", "--dlc", "3", "--rate-hz", "200",
                      "--duration", "600"),
            "vcan1": ("stuck-tof", "--node", "2", "--module", "4", "--mm", "321", "--follow",
                      "--rate-hz", "200", "--duration", "600")}
    stop = threading.Event()
    ids = {"vcan0": 0x011, "vcan1": STIM.get_message_by_name("STIM_N2").frame_id}
    rxs = {"vcan0": rx0, "vcan1": rx1}
    threads = {ch: threading.Thread(target=run_tool, args=cmds[ch],
                                    kwargs={"log": logs[ch], "stop": stop}, daemon=True) for ch in cmds}
    mine = lambda ch, fs: [m for m in fs if m.arbitration_id == ids[ch]]  # noqa: E731
    for th in threads.values():
        th.start()
    for ch, rx in rxs.items():      # both are sending
        assert mine(ch, rx.wait_for(lambda fs, ch=ch: len(mine(ch, fs)) >= 5)), ch
    t = bounce("vcan0", "vcan1")
    t_up_wall = time.time()
    for ch, rx in rxs.items():      # and send again after the bounce
        assert [m for m in mine(ch, rx.wait_for(lambda fs, ch=ch: any(
            m.timestamp > t_up_wall for m in mine(ch, fs)))) if m.timestamp > t_up_wall], ch
    stop.set()
    for th in threads.values():
        th.join(timeout=60)
        assert not th.is_alive()
    for ch, path in logs.items():
        recs = read_log(path)
        end = recs[-1]
        assert end["action"] == "end", recs[-3:]
        downs, ups = gap_records(recs, ch)
        assert len(downs) == 1 and len(ups) == 1, (ch, downs, ups)
        assert t[0] <= downs[0]["t_mono"] <= t[3] and ups[0]["t_mono"] >= t[2]
        assert end["gaps"] == 1 and end["lost"] == ups[0]["lost"] >= 1, end
        sends = [r for r in recs if r["action"] == "send"]
        assert end["frames"] == len(sends)
        assert not [r for r in sends if downs[0]["t_mono"] < r["t_mono"] < ups[0]["t_mono"]]
        # Every frame sent arrived, but for any the kernel took while `ip link set down|up`
        # ran: a send can pass the interface-up check just before the interface goes down,
        # or find it up before its queue is back, and be dropped without an error.
        racing = [r for r in sends if t[0] <= r["t_mono"] <= t[1] or t[2] <= r["t_mono"] <= t[3]]
        got = mine(ch, rxs[ch].wait_for(lambda fs, ch=ch, n=len(sends) - len(racing): len(mine(ch, fs)) >= n,
                                        limit_s=10.0))   # the last ones may still be on their way
        assert len(sends) - len(racing) <= len(got) <= len(sends), (ch, len(sends), len(racing), len(got))
    tof = [STIM.decode_message(m.arbitration_id, bytes(m.data)) for m in mine("vcan1", rx1.frames)]
    assert {(d["module"], d["tof_mm"]) for d in tof} == {(4, 321)}
    assert {(m.dlc, bytes(m.data)) for m in mine("vcan0", rx0.frames)} == {(3, b"\0\0\0")}
