"""Bring-up with cuff nodes on their own clocks (issue 11), as real cuff firmware runs:

- the README's by-hand commands, exactly as written there (three wall-clock cuff-node
  processes, robot-host --realtime): the run ends with exit 0 and counts its overruns and
  missed slots;
- the same nodes with robot-host's default --lockstep: refused at once (exit 2, the message
  says to start the nodes with --clock plant), never the 10 s bring-up timeout;
- nodes started after robot-host;
- a node killed and restarted during bring-up;
- nodes left OPERATIONAL (started, no SYNC yet) and nodes left in FAULT (SYNC timeout) by an
  earlier host that died.

Every bus frame is watched with python-can and decoded with cantools (proto/cuff.dbc), so
each test also asserts what the NMT master did on the bus. Runs natively where the kernel has
vcan, else inside tools/canvm. On failure the nodes' and robot-host's output is kept under
build/test-results/bringup/<test>/.
"""
import pathlib
import re
import shlex
import signal
import subprocess
import threading
import time

import can
import cantools
import pytest

from conftest import failed, keep_logs
from test_cuff_node import Host  # E2E-protected host frames

pytestmark = pytest.mark.vcan

ROOT = pathlib.Path(__file__).resolve().parents[2]
DB = cantools.database.load_file(ROOT / "proto" / "cuff.dbc")
KEEP = ROOT / "build" / "test-results" / "bringup"
HOST_TIMEOUT_S = 1500      # a 10 s real-time run in the emulated CAN VM takes minutes
SHORT = ["--duration", "0.3"]   # plant seconds for the runs that only test bring-up
START, RESET, CLEAR_FAULT = 1, 3, 4


def readme_commands():
    """The by-hand block of README.md: three cuff-node lines ending in '&', one robot-host line."""
    text = (ROOT / "README.md").read_text()
    block = text.split("or by hand, one process per node", 1)[1].split("```sh\n", 1)[1].split("```", 1)[0]
    nodes, host = [], None
    for line in block.splitlines():
        cmd = line.split("#", 1)[0].strip()
        if cmd.startswith("build/bin/cuff-node"):
            assert cmd.endswith("&"), f"README: a node line that does not go to the background: {line}"
            nodes.append(shlex.split(cmd[:-1]))
        elif cmd.startswith("build/bin/robot-host"):
            host = shlex.split(cmd)
    assert len(nodes) == 3 and host, f"README's by-hand block changed shape:\n{block}"
    return nodes, host


NODE_CMDS, HOST_CMD = readme_commands()


class Watch:
    """Every cuff-bus frame robot-host and the nodes exchange, decoded, in a thread."""

    def __init__(self):
        self.bus = can.Bus(interface="socketcan", channel="vcan0", receive_own_messages=False)
        self.frames = []   # (time.monotonic(), name, decoded)
        self.lock = threading.Lock()
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        while not self.stop.is_set():
            m = self.bus.recv(timeout=0.1)
            if m is None or m.is_error_frame:
                continue
            try:
                dm = DB.get_message_by_frame_id(m.arbitration_id)
                d = dm.decode(bytes(m.data), decode_choices=False)
            except (KeyError, ValueError, cantools.database.errors.DecodeError):
                continue
            with self.lock:
                self.frames.append((time.monotonic(), dm.name, d))

    def seen(self, name, where=lambda d: True, since=0.0):
        with self.lock:
            return [(t, d) for t, n, d in self.frames if n == name and t >= since and where(d)]

    def wait(self, name, where=lambda d: True, seconds=60.0, since=0.0):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            got = self.seen(name, where, since)
            if got:
                return got[0][0]
            time.sleep(0.05)
        raise AssertionError(f"no {name} within {seconds} s")

    def close(self):
        self.stop.set()
        self.thread.join(timeout=5)
        self.bus.shutdown()


class Rig:
    """The nodes as the README starts them, and robot-host runs, with their output kept."""

    def __init__(self, d):
        self.dir = d
        self.nodes = {}
        self.watch = Watch()

    def node(self, cuff):
        argv = NODE_CMDS[cuff - 1]
        assert argv[argv.index("--cuff") + 1] == str(cuff)
        out = open(self.dir / f"cuff-node-{cuff}.log", "ab")
        self.nodes[cuff] = subprocess.Popen(argv, cwd=ROOT, stdout=out, stderr=out)
        return self.nodes[cuff]

    def host(self, argv, name):
        out = open(self.dir / f"{name}.log", "wb")
        return subprocess.Popen(argv, cwd=ROOT, stdout=out, stderr=subprocess.STDOUT)

    def finish(self, p, name, timeout=HOST_TIMEOUT_S):
        p.wait(timeout=timeout)
        return p.returncode, (self.dir / f"{name}.log").read_text()

    def close(self):
        for cuff, p in self.nodes.items():
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        self.watch.close()


@pytest.fixture
def rig(request, tmp_path):
    r = Rig(tmp_path)
    yield r
    r.close()
    if failed(request):
        keep_logs(tmp_path, KEEP, request)


def hb_state(cuff, state):
    return f"HB_N{cuff}", (lambda d: d["state"] == state)


def assert_nodes_ended_cleanly(r):
    for cuff, p in r.nodes.items():
        assert p.poll() is None, f"cuff-node {cuff} died (exit {p.returncode})"
        p.send_signal(signal.SIGTERM)
        assert p.wait(timeout=20) == 0, f"cuff-node {cuff}: exit {p.returncode} on SIGTERM"


@pytest.mark.timeout(HOST_TIMEOUT_S + 120)
def test_readme_by_hand_commands_realtime(rig):
    """Exactly the README's lines: wall-clock nodes first, then robot-host --realtime, the
    scenario's whole duration. Its summary (kept in build/test-results/bringup/) is what the
    emulated CPU achieves."""
    for cuff in (1, 2, 3):
        rig.node(cuff)
    t0 = time.monotonic()
    rc, out = rig.finish(rig.host(HOST_CMD, "robot-host"), "robot-host")
    wall = time.monotonic() - t0
    KEEP.mkdir(parents=True, exist_ok=True)
    (KEEP / "readme-realtime.txt").write_text(f"wall {wall:.1f} s\n{out}")
    assert rc == 0, out[-3000:]
    assert "cuff nodes operational after" in out, out[-3000:]
    assert re.search(r"10\.000 s plant time", out), out[-3000:]
    m = re.search(r"overruns\s+(\d+) \(work past the next slot\), missed slots (\d+)", out)
    assert m, f"no overrun / missed-slot count in the summary:\n{out[-3000:]}"
    # the run really ran on the bus: every node answered SYNCs with proximity frames
    for cuff in (1, 2, 3):
        assert rig.watch.seen(f"PROX_N{cuff}_P0"), f"no PROX frame of cuff {cuff}"
    assert_nodes_ended_cleanly(rig)


@pytest.mark.timeout(600)
def test_readme_nodes_with_lockstep_are_refused_at_once(rig):
    for cuff in (1, 2, 3):
        rig.node(cuff)
    argv = [a for a in HOST_CMD if a != "--realtime"] + ["--lockstep"]
    rc, out = rig.finish(rig.host(argv, "robot-host"), "robot-host", timeout=300)
    assert rc == 2, out
    assert "--clock plant" in out and "own clock" in out, out
    assert "not operational after" not in out, out
    # refused before any START: the nodes were never told to run
    assert not rig.watch.seen("CMD_N1", lambda d: d["cmd"] == START), "START sent before refusing"
    assert_nodes_ended_cleanly(rig)


@pytest.mark.timeout(900)
def test_nodes_started_after_the_host(rig):
    p = rig.host(HOST_CMD + SHORT, "robot-host")
    # robot-host is in bring-up: it pokes the nodes it never heard from with RESET
    for cuff in (1, 2, 3):
        rig.watch.wait(f"CMD_N{cuff}", lambda d: d["cmd"] == RESET, seconds=300)
    for cuff in (1, 2, 3):
        rig.node(cuff)
    rc, out = rig.finish(p, "robot-host")
    assert rc == 0, out[-3000:]
    for cuff in (1, 2, 3):
        assert rig.watch.seen(*hb_state(cuff, 2)), f"cuff {cuff} never OPERATIONAL"
        assert rig.watch.seen(f"PROX_N{cuff}_P0"), f"no PROX frame of cuff {cuff}"
    assert_nodes_ended_cleanly(rig)


@pytest.mark.timeout(900)
def test_node_killed_and_restarted_during_bringup(rig):
    rig.node(1)
    rig.node(3)
    p = rig.host(HOST_CMD + SHORT, "robot-host")
    # cuff 3 is started by the host, which still waits for cuff 2: kill cuff 3 then
    rig.watch.wait(*hb_state(3, 2), seconds=300)
    assert p.poll() is None, "robot-host ended without cuff 2"
    rig.nodes[3].kill()
    rig.nodes[3].wait()
    t_restart = time.monotonic()
    rig.node(3)
    rig.watch.wait(*hb_state(3, 0), since=t_restart, seconds=60)      # boot-up heartbeat
    rig.watch.wait(*hb_state(3, 2), since=t_restart, seconds=60)      # started again
    rig.node(2)
    rc, out = rig.finish(p, "robot-host")
    assert rc == 0, out[-3000:]
    assert rig.watch.seen("CMD_N3", lambda d: d["cmd"] == START, since=t_restart), \
        "no START for the restarted cuff 3"
    assert rig.watch.seen("PROX_N3_P0", since=t_restart)
    assert_nodes_ended_cleanly(rig)


@pytest.mark.timeout(900)
def test_nodes_left_operational_by_an_earlier_master(rig):
    """An earlier master started the nodes and died before its first SYNC: OPERATIONAL, their
    watch not armed. robot-host takes them as they are."""
    for cuff in (1, 2, 3):
        rig.node(cuff)
        rig.watch.wait(f"HB_N{cuff}", seconds=60)
        h = Host(cuff)
        try:
            h.cmd(START)
        finally:
            h.close()
        rig.watch.wait(*hb_state(cuff, 2), seconds=60)
    time.sleep(1.5)   # longer than the nodes' 1 s SYNC timeout: still OPERATIONAL (not armed)
    for cuff in (1, 2, 3):
        assert not rig.watch.seen(*hb_state(cuff, 3)), f"cuff {cuff} faulted without any SYNC"
    t0 = time.monotonic()
    rc, out = rig.finish(rig.host(HOST_CMD + SHORT, "robot-host"), "robot-host")
    assert rc == 0, out[-3000:]
    for cuff in (1, 2, 3):
        assert rig.watch.seen(f"PROX_N{cuff}_P0", since=t0), f"no PROX frame of cuff {cuff}"
    assert_nodes_ended_cleanly(rig)


@pytest.mark.timeout(HOST_TIMEOUT_S)
def test_nodes_left_in_fault_by_an_earlier_run(rig):
    """robot-host killed in the middle of a run: its nodes miss SYNC and fall to FAULT
    (SYNC_TIMEOUT); the next robot-host clears them and runs."""
    for cuff in (1, 2, 3):
        rig.node(cuff)
    first = rig.host(HOST_CMD + ["--duration", "60"], "robot-host-killed")
    rig.watch.wait("SYNC", seconds=600)
    first.kill()
    first.wait()
    t_kill = time.monotonic()
    for cuff in (1, 2, 3):
        rig.watch.wait(*hb_state(cuff, 3), since=t_kill, seconds=60)
    t0 = time.monotonic()
    rc, out = rig.finish(rig.host(HOST_CMD + SHORT, "robot-host"), "robot-host")
    assert rc == 0, out[-3000:]
    for cuff in (1, 2, 3):
        assert rig.watch.seen(f"CMD_N{cuff}", lambda d: d["cmd"] == CLEAR_FAULT, since=t0), \
            f"no CLEAR_FAULT for cuff {cuff}"
        assert rig.watch.seen(f"PROX_N{cuff}_P0", since=t0), f"no PROX frame of cuff {cuff}"
    assert_nodes_ended_cleanly(rig)
