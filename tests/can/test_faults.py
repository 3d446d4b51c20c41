"""The fault suite (issue 7): every fault kind of the supervisor injected into the running HIL
system (three cuff-node processes, robot-host lockstep, free_motion), plus a killed node
process and the cuff bus taken down and up.

One campaign (tools/hil-faults) runs all faults at separated plant times, so the suite costs
one HIL run; each test then judges its own window [injection, next injection):
  detection  an event of exactly that kind for the right cuff, within the bound documented in
             docs/supervisor.md (latency = event plant time - injection plant time, the
             injection's t_mono mapped to plant time through cycle_t.mono_us, or for the
             plant's own sensor faults the start of their window);
  reaction   the stiffness of every joint that moves the untrusted cuff's link <= 30 Nm/rad
             within REACT_MS of the detection (impedance_t.k_nm_rad);
  recovery   a "recovered" event for that cuff after the fault ended, and every joint back at
             1000 Nm/rad before the window ends;
and for the run: robot-host exit 0, every cuff-node alive (the killed one restarted), tank >=
epsilon throughout. A failing test keeps the campaign's logs (LCM log, candump, injector
logs, node and host output) under build/test-results/faults/<test>/ (hard links to the
campaign's own directory, build/test-results/faults/campaign/). The measured table is
written to build/test-results/faults/table.json; the last test checks docs/fault-table.md
against it (tools/fault-table --check).

HIL_FAULTS_LOGDIR=DIR judges the logs of an earlier campaign instead of running one.
"""
import bisect
import json
import os
import pathlib
import shutil
import subprocess

import lcm
import pytest
from cuffsafe import cycle_t, event_t, impedance_t

pytestmark = pytest.mark.vcan

ROOT = pathlib.Path(__file__).resolve().parents[2]
KEEP = ROOT / "build" / "test-results" / "faults"
HIL_FAULTS = ROOT / "tools" / "hil-faults"
FAULT_TABLE = ROOT / "tools" / "fault-table"
PY = ROOT / ".venv" / "bin" / "python"

FAULT_KINDS = ("heartbeat_timeout", "frame_timeout", "crc", "counter", "dlc", "unknown_id",
               "flood", "stuck_sensor", "implausible", "bus_error")
CUFF_LINK = {1: 3, 2: 5, 3: 7}      # proto/cuffs.json: the link each cuff sits on
K_SOFT = 30.0                        # Nm/rad: "soft"
K_HIGH = 1000.0                      # Nm/rad: the stiff setting of free motion
REACT_MS = 10.0                      # detection -> soft: the fall slew (5 ms) plus margin
TANK_FLOOR_SLACK_J = 1e-3            # "at its floor": a rise of 1 Nm/rad at q~ ~ 0.05 rad costs ~1e-3 J

# Per step: the kinds that must be detected, each with its detection bound in plant ms
# (docs/supervisor.md), whether no other kind may appear for that cuff ("exclusive"), and the
# reaction. The bound is from the injection: the first injected frame (tools/cuff-fault log,
# cangen's flood in candump), the first dropped PROX frame (gateway), or the start of the
# plant's sensor fault (its window, exact). For a stopped or killed node and the bus taken down
# ("silence") it is from the moment the bus fell silent: the node's (the bus's) last frame in
# candump before the detection. The launcher's record of its signal or ioctl only places the
# step in its window: under load the launcher can be descheduled between writing it and acting
# (seen: 11 ms of plant time, so a heartbeat_timeout "311 ms after" a SIGSTOP that came later).
STEPS = {
    "crc": {"detect": {"crc": 2.0}, "exclusive": True},
    "counter": {"detect": {"counter": 2.0}, "exclusive": True, "ref": "second"},
    "dlc": {"detect": {"dlc": 2.0}, "exclusive": True},
    "unknown_id": {"detect": {"unknown_id": 2.0}, "exclusive": True},
    "flood": {"detect": {"flood": 21.0}, "exclusive": False},
    "frame_timeout": {"detect": {"frame_timeout": 11.0}, "exclusive": False},
    "stuck_sensor": {"detect": {"stuck_sensor": 600.0}, "exclusive": False},
    "implausible": {"detect": {"implausible": 80.0}, "exclusive": False},
    # 302 ms from the node's last frame on the bus: 300 ms of age, one cycle for the supervisor's
    # 1 ms steps and one for the host's receipt (a frame is taken by the next cycle's drain).
    "heartbeat_timeout": {"detect": {"heartbeat_timeout": 302.0}, "exclusive": False, "ref": "silence"},
    "node_killed": {"detect": {"frame_timeout": 21.0, "heartbeat_timeout": 302.0}, "exclusive": False,
                    "ref": "silence"},
    "bus_down": {"detect": {"bus_error": 11.0}, "exclusive": False, "ref": "silence"},
}
RESULTS = {}


def _reaction_text(node):
    if node == 0:
        return "all cuffs untrusted: soft_stop event, joints 1-7 <= 30 Nm/rad"
    return f"cuff {node} untrusted: joints 1-{CUFF_LINK[node]} <= 30 Nm/rad"


class Campaign:
    def __init__(self, d):
        self.dir = d
        self.record = json.loads((d / "campaign.json").read_text())
        self.sched = json.loads(subprocess.run([str(PY), str(HIL_FAULTS), "--list"], capture_output=True,
                                               text=True, check=True).stdout)
        self.cyc_mono, self.cyc_ut = [], []
        self.events, self.imp = [], []
        for ev in lcm.EventLog(str(d / "run.lcmlog"), "r"):
            if ev.channel == "CUFF_CYCLE":
                m = cycle_t.decode(ev.data)
                self.cyc_mono.append(m.mono_us)
                self.cyc_ut.append(m.utime)
            elif ev.channel == "CUFF_EVENT":
                self.events.append(event_t.decode(ev.data))
            elif ev.channel == "CUFF_IMPEDANCE":
                m = impedance_t.decode(ev.data)
                self.imp.append((m.utime, list(m.k_nm_rad), m.tank_energy_j, m.tank_floor_j))
        self.imp.sort(key=lambda x: x[0])
        self.dump = None
        self.imp_t = [x[0] for x in self.imp]

    def plant_us(self, t_mono_s):
        """Plant time of the control cycle in progress at CLOCK_MONOTONIC t_mono_s."""
        i = bisect.bisect_right(self.cyc_mono, int(t_mono_s * 1e6)) - 1
        assert i >= 0, f"t_mono {t_mono_s} before the first control cycle"
        return self.cyc_ut[i]

    def step(self, name):
        return next(s for s in self.sched["steps"] if s["name"] == name)

    def window(self, name):
        steps = sorted(self.sched["steps"], key=lambda s: s["t_s"])
        i = [s["name"] for s in steps].index(name)
        end = steps[i + 1]["t_s"] if i + 1 < len(steps) else self.sched["end_s"]
        return int(steps[i]["t_s"] * 1e6), int(end * 1e6)

    def injections(self, name):
        """Plant times (us) of the injected actions of a step, in order: the plant's sensor
        fault starts at its window's start (the scenario's start_s, exactly); the flood's first
        and last frames are cangen's as candump saw them; everything else from the injectors'
        and the launcher's logs (t_mono, mapped through cycle_t.mono_us)."""
        st = self.step(name)
        inj = st["inject"]
        if isinstance(inj, dict):
            return [int(round(st["t_s"] * 1e6))]
        if inj == "cangen":
            return [self.plant_us(t) for t in self.flood_frames(name)]
        if isinstance(inj, list):
            path, keep = self.dir / f"inject-{name}.jsonl", ("send",)
        elif inj == "gateway-drop":
            path, keep = self.dir / "inject-gateway.jsonl", ("drop",)
        else:
            path = self.dir / "inject-launcher.jsonl"
            keep = {"sigstop": ("sigstop",), "kill-restart": ("kill",), "link-down": ("link_down",)}[inj]
        out = []
        for line in path.read_text().splitlines():
            r = json.loads(line)
            if r["action"] not in keep or r.get("step", name) != name:
                continue
            if inj == "gateway-drop" and not 0x200 <= r["id"] < 0x300:
                continue   # frame_timeout is about the PROX frames a SYNC asked for
            out.append(self.on_bus(r) if r.get("bus") == "vcan0" and r["action"] == "send" else r["t_mono"])
        assert out, f"step {name}: no injected action in {path.name}"
        return [self.plant_us(t) for t in out]

    def candump(self):
        """candump-vcan0.log as {(id, data): [kernel receive time (CLOCK_REALTIME s)]}."""
        if self.dump is None:
            self.dump = {}
            for line in (self.dir / "candump-vcan0.log").read_text().splitlines():
                parts = line.split()
                if len(parts) == 3 and "#" in parts[2]:
                    cid, data = parts[2].split("#", 1)
                    self.dump.setdefault((int(cid, 16), data.lower()), []).append(float(parts[0].strip("()")))
        return self.dump

    def flood_frames(self, name):
        """CLOCK_MONOTONIC of the first and the last flood frame on vcan0 (cangen's frames, id
        0x000, which nothing else sends), through the launcher's t_wall - t_mono pair."""
        recs = [json.loads(line) for line in (self.dir / "inject-launcher.jsonl").read_text().splitlines()]
        start = next((r for r in recs if r["action"] == "flood_start" and r["step"] == name), None)
        assert start is not None, f"step {name}: the launcher did not start cangen"
        end = next((r for r in recs if r["action"] == "flood_end"), None)
        assert end is not None and end["rc"] == 0, f"step {name}: cangen ended with {end}"
        times = sorted(t for (cid, _), ts in self.candump().items() if cid == 0x000 for t in ts
                       if t >= start["t_wall"] - 0.001)
        assert times, f"step {name}: no flood frame (id 0x000) in candump-vcan0.log"
        off = start["t_wall"] - start["t_mono"]
        return [times[0] - off, times[-1] - off]

    def silence_us(self, node, before_us):
        """Plant time of the last frame on vcan0 from cuff `node` (0: from anyone) that the
        host's cycles place at or before before_us: when the node (or the bus) fell silent."""
        if not hasattr(self, "_frames"):
            self.candump()
            self._frames = sorted((t, cid) for (cid, _), ts in self.dump.items() for t in ts)
            r = json.loads((self.dir / "inject-launcher.jsonl").read_text().splitlines()[0])
            self._wall_minus_mono = r["t_wall"] - r["t_mono"]
        mine = {0x380 + node, 0x480 + node, 0x490 + node, 0x4A0 + node, 0x700 + node}   # CFG_RSP, DIAG, HB
        last = None
        for t_wall, cid in self._frames:
            if node and not (cid in mine or (0x200 <= cid < 0x300 and (cid >> 4) & 0xF == node)):
                continue   # proto/cuff.dbc: PROX 0x2n0 + pair, and the node's other frames
            if cid == 0x000:
                continue   # the flood's id
            try:
                t = self.plant_us(t_wall - self._wall_minus_mono)
            except AssertionError:
                continue   # before the first control cycle
            if t > before_us:
                break
            last = t
        assert last is not None, f"no frame of cuff {node} on vcan0 before {before_us / 1e6:.3f} s"
        return last

    def on_bus(self, r):
        """When an injected frame really was on vcan0: candump has the kernel's receive time,
        which is what the host saw (the injector stamps the moment just before its write; in a
        slow VM the write itself may take a while). The log's own t_wall - t_mono pair converts
        it to CLOCK_MONOTONIC; the copy nearest the logged time counts."""
        times = self.candump().get((r["id"], r["data"].lower()), [])
        seen = [t for t in times if abs(t - r["t_wall"]) <= 1.0]
        assert seen, f"injected frame {r['id']:#x}#{r['data']} at {r['t_wall']} not in candump-vcan0.log"
        t_bus = min(seen, key=lambda t: abs(t - r["t_wall"]))
        return r["t_mono"] - (r["t_wall"] - t_bus)

    def end_us(self, name):
        """Plant time the fault ended: the window's end of a plant sensor fault, the undo action
        (SIGCONT, restart, link up, the gateway's drop window seen to pass), or the last injected
        frame (3-frame injections, the flood)."""
        st = self.step(name)
        if isinstance(st["inject"], dict):
            return int(round(st["end_s"] * 1e6))
        rec = next(r for r in self.record["steps"] if r["name"] == name)
        if "ended_plant_us_seen" in rec:
            return rec["ended_plant_us_seen"]
        return self.injections(name)[-1]

    def faults(self, t0, t1):
        return [e for e in self.events if e.kind in FAULT_KINDS and t0 <= e.utime < t1]

    def k_at(self, t_us):
        i = bisect.bisect_right(self.imp_t, t_us) - 1
        return self.imp[i][1]


@pytest.fixture(scope="module")
def campaign():
    given = os.environ.get("HIL_FAULTS_LOGDIR")
    if given:
        return Campaign(pathlib.Path(given))
    d = KEEP / "campaign"   # the whole campaign's logs; a failing test gets hard links to them
    shutil.rmtree(d, ignore_errors=True)
    d.mkdir(parents=True)
    r = subprocess.run([str(PY), str(HIL_FAULTS), "--logdir", str(d)], capture_output=True, text=True,
                       timeout=1700, cwd=ROOT)
    (d / "hil-faults.log").write_text(r.stdout + r.stderr)
    if r.returncode != 0:
        _keep(d, "campaign")
    assert r.returncode == 0, r.stderr
    return Campaign(d)


@pytest.fixture
def keep_on_failure(request, campaign):
    yield
    rep = getattr(request.node, "rep_call", None)
    if rep is not None and rep.failed:
        _keep(campaign.dir, request.node.name)


def _link_or_copy(src, dst):
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def _keep(d, name):
    dest = KEEP / name
    if dest.resolve() == d.resolve():
        return
    shutil.rmtree(dest, ignore_errors=True)
    shutil.copytree(d, dest, copy_function=_link_or_copy)
    print(f"kept the campaign's logs in {dest}")


def check_step(c, name):
    spec = STEPS[name]
    st = c.step(name)
    node = st["node"]
    nodes = [1, 2, 3] if node == 0 else [node]
    inj = c.injections(name)
    t_inj = inj[0]
    w0, w1 = c.window(name)
    assert w0 <= t_inj < w1, f"{name}: injected at {t_inj / 1e6:.3f} s, outside its window"
    faults = c.faults(t_inj, w1)
    # Before the injection the window is clean: nothing left over from the previous step.
    stray = c.faults(w0, t_inj)
    assert not stray, f"{name}: faults before the injection: {[(e.kind, e.node) for e in stray]}"
    if node != 0:
        others = [(e.kind, e.node, e.utime) for e in faults if e.node != node]
        assert not others, f"{name}: faults of other cuffs: {others}"
    rows = []
    for n in nodes:
        mine = [e for e in faults if e.node == n]
        kinds = {e.kind for e in mine}
        for kind, bound_ms in spec["detect"].items():
            hit = [e for e in mine if e.kind == kind]
            assert hit, f"{name}: no {kind} event for cuff {n}; got {sorted(kinds)}"
            det = hit[0].utime
            lat_ms = (det - t_inj) / 1e3
            ref = (inj[1] if spec.get("ref") == "second" and len(inj) > 1
                   else c.silence_us(node, det) if spec.get("ref") == "silence" else t_inj)
            assert 0.0 <= lat_ms, f"{name}: {kind} at {det} before the injection at {t_inj}"
            assert (det - ref) / 1e3 <= bound_ms, \
                f"{name}: cuff {n} {kind} detected {lat_ms:.1f} ms after the injection (bound {bound_ms} ms)"
            # reaction: the joints that move the cuff's link are soft within REACT_MS
            joints = range(CUFF_LINK[3] if node == 0 else CUFF_LINK[n])
            soft_t = next((t for t, k, _, _ in c.imp[bisect.bisect_left(c.imp_t, det):]
                           if max(k[j] for j in joints) <= K_SOFT), None)
            assert soft_t is not None and (soft_t - det) / 1e3 <= REACT_MS, \
                f"{name}: joints 1-{len(joints)} not <= {K_SOFT} Nm/rad within {REACT_MS} ms of the detection"
            # the table's latency is the figure the bound was checked on (from ref)
            rows.append({"kind": kind, "node": n, "bound_ms": bound_ms, "latency_ms": round((det - ref) / 1e3, 1),
                         "react_ms": round((soft_t - det) / 1e3, 1)})
        if spec["exclusive"]:
            assert kinds == set(spec["detect"]), f"{name}: cuff {n} raised {sorted(kinds)}, only {set(spec['detect'])} expected"
        # recovery: after the fault ended, a "recovered" for this cuff before the window ends
        t_end = c.end_us(name)
        rec = [e for e in c.events if e.kind == "recovered" and e.node == n and t_end <= e.utime < w1]
        assert rec, f"{name}: cuff {n} not recovered between {t_end / 1e6:.3f} s and {w1 / 1e6:.3f} s"
        late = [e for e in mine if e.utime > rec[-1].utime]
        assert not late, f"{name}: cuff {n} faulted again after recovering: {[(e.kind, e.utime) for e in late]}"
        for r in rows:
            if r["node"] == n:
                r["recovered_ms"] = round((rec[-1].utime - t_end) / 1e3, 1)
    if node == 0:   # every cuff untrusted: the controlled soft stop
        stops = [e for e in c.events if e.kind == "soft_stop" and t_inj <= e.utime < w1]
        assert stops, f"{name}: no soft_stop event with every cuff untrusted"
    assert c.imp_t[-1] >= w1 - 1000, f"{name}: the run's telemetry ends at {c.imp_t[-1] / 1e6:.3f} s, before the window"
    k_end = c.k_at(w1 - 1)
    # Stiffness returns only as the energy tank allows (docs/supervisor.md, Recovery): every
    # rise is paid from it and refused at its floor, which a campaign of eleven soft/stiff
    # cycles can reach. So at the window's end every joint is stiff again, or the tank is at
    # its floor, refusing the rest (passivity first), and then the joints that are not back
    # must have risen since the fault (the rise was under way, not lost).
    _, _, tank_j, floor_j = c.imp[bisect.bisect_right(c.imp_t, w1 - 1) - 1]
    if min(k_end) < K_HIGH - 1e-6:
        assert tank_j <= floor_j + TANK_FLOOR_SLACK_J, \
            f"{name}: stiffness {min(k_end):.1f} Nm/rad at the window end, not back to {K_HIGH}, with {tank_j:.3f} J in the tank"
        k_soft = c.k_at(c.end_us(name))
        assert all(k_end[j] > k_soft[j] or k_end[j] >= K_HIGH - 1e-6 for j in range(7)), \
            f"{name}: stiffness {k_end} at the window end did not rise from {k_soft}"
        RESULTS.setdefault("_tank_limited", []).append(name)
    stiff_t = next(t for t, k, _, _ in reversed(c.imp[:bisect.bisect_left(c.imp_t, w1)]) if min(k) < K_HIGH - 1e-6)
    for r in rows:
        r["stiff_again_s"] = round(stiff_t / 1e6, 3)
        r["reaction"] = _reaction_text(node)
        r["step"] = name
    RESULTS[name] = rows


@pytest.mark.timeout(1800)
@pytest.mark.parametrize("name", list(STEPS))
def test_fault(campaign, keep_on_failure, name):
    check_step(campaign, name)


@pytest.mark.timeout(1800)
def test_no_process_crashed(campaign, keep_on_failure):
    rec = campaign.record
    assert rec["robot_host_rc"] == 0, (campaign.dir / "robot-host.log").read_text()[-2000:]
    for n, st in rec["nodes"].items():
        assert st["alive_at_end"], f"cuff-node {n} was not running at the end (exit {st['exit']})"
        assert st["exit"] == 0, f"cuff-node {n}: exit {st['exit']} on SIGTERM"
    assert rec["nodes"]["1"]["restarted"], "the kill step did not kill cuff-node 1"
    gw = rec["gateway"]
    assert gw["alive_at_end"] and gw["exit"] == 0, f"the gateway: {gw}"
    assert gw["bus_gaps"] >= 1, "the gateway logged no gap while vcan0 was down"
    ends = [e for e in campaign.events if e.kind == "run_end"]
    assert ends and ends[0].utime == int(campaign.sched["end_s"] * 1e6)


@pytest.mark.timeout(1800)
def test_tank_never_below_epsilon(campaign, keep_on_failure):
    low = [(t, e, f) for t, _, e, f in campaign.imp if e < f - 1e-12]
    assert not low, f"tank below epsilon at {len(low)} cycles, first {low[0]}"
    assert len(campaign.imp) == int(campaign.sched["end_s"] * 1000)


@pytest.mark.timeout(600)
def test_fault_table_is_current(campaign, keep_on_failure):
    """docs/fault-table.md has the kinds, nodes, bounds and reactions this suite measured
    against (the measured columns may differ run to run; tools/fault-table regenerates them)."""
    assert set(STEPS) <= set(RESULTS), f"steps without results: {sorted(set(STEPS) - set(RESULTS))}"
    KEEP.mkdir(parents=True, exist_ok=True)
    table = KEEP / "table.json"
    rows = [r for name in STEPS for r in RESULTS[name]]
    table.write_text(json.dumps({"rows": rows, "wall_s": campaign.record.get("wall_s")}, indent=1) + "\n")
    r = subprocess.run([str(PY), str(FAULT_TABLE), "--check", str(table), str(ROOT / "docs" / "fault-table.md")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
