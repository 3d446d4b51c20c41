"""A fault campaign on the running HIL system: three cuff-node processes and robot-host
(lockstep, free_motion scenario), one fault after the other at set plant times.

usage: tools/hil-faults [--logdir DIR] [--only NAME[,NAME...]] [--lockstep-timeout-ms MS]
                        [--seed N] [--list]

Nodes 1 and 2 sit on vcan0 (the host's cuff bus); node 3 sits on vcan2 behind the faulty
gateway of tools/cuff-fault, its own process (forwarding, and dropping node 3's frames in the
frame_timeout step's plant-time window, which it reads from STIM_TIME itself). Every fault
happens at a plant time, by whichever actor can keep to it whatever the machine's speed:

  sensor faults (a stuck ToF, a stuck capacitive channel) are the sensors' physics: the plant
      produces them in its exact plant-time window (robot-host --set sensor_faultN.*, see
      docs/plant.md), and the nodes read them off the stimulus bus like any reading;
  the frame_timeout drop: the gateway, in its plant-time window;
  the flood: can-utils' cangen, a babbling node at full speed (thousands of frames per plant
      ms here, far above what any window may hold); its frames are dated from candump;
  single frames (crc, counter, dlc, unknown_id): tools/cuff-fault's injectors, run in threads
      here when the launcher sees the step's plant time in STIM_TIME on vcan1;
  process and interface faults (SIGSTOP, SIGKILL and restart, vcan0 down/up): this launcher,
      likewise.
Each injector and the launcher write JSON-lines logs (t_mono = CLOCK_MONOTONIC) to
DIR/inject-<step>.jsonl and DIR/inject-launcher.jsonl. Windows and their sizes:
docs/supervisor.md.

DIR gets: run.lcmlog (robot-host telemetry), candump-vcan0.log, cuff-node-N.log, gateway.log,
robot-host.log, inject-*.jsonl and campaign.json (the schedule, what was done, exit statuses).
Exit status: 0 when the campaign ran (the faults' effects are for tests/can/test_faults.py to
judge), 1 on a run-time failure (a bus missing, robot-host did not start), 2 on bad usage.
Needs SocketCAN with vcan0, vcan1 and vcan2 up, can-utils, and root for ip link (tools/canvm
gives all three).
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import random
import signal
import subprocess
import sys
import threading
import time

from cufffault import cli
from cufffault.actionlog import ActionLog
from cufffault.plantclock import PlantClock

from . import ROOT

SCENARIO = ROOT / "sim" / "scenarios" / "free_motion.ini"
# The flood: a babbling node, can-utils' cangen sending as fast as the kernel takes frames
# (-g 0; -i: a full queue loses frames instead of ending the tool) at id 0x000, which no node
# subscribes to (so only the host and candump see it). A C sender is thousands of frames per
# plant ms in the VM's lockstep run and natively; tools/cuff-fault's Python flooder reached
# 290 frames/s of wall time in a lightly loaded VM, too few per 10 ms window of plant time
# when the plant ran fast, and the flood went undetected. FLOOD_FRAMES is its length: a few
# hundred ms of wall time in the VM, so some tens of plant ms.
FLOOD_FRAMES = 5000
CANGEN_ARGV = ["cangen", "vcan0", "-I", "000", "-L", "8", "-D", "0000000000000000", "-g", "0", "-i",
               "-n", str(FLOOD_FRAMES)]

# The campaign. t_s / end_s: plant seconds; the window [t_s, next step's t_s) is the step's
# (detection, reaction, recovery). node: the cuff the fault concerns (0: all of them).
# inject: cuff-fault argv, a launcher action, or {"sensor_fault": keys}: the plant's sensors
# fail in [t_s, end_s) (robot-host --set sensor_faultN.KEY=VALUE, start_s and end_s from the step).
#
# Window sizes (plant time; docs/supervisor.md has the table and the reasons): a window must
# hold the fault (end_s - t_s, or the few ms of a 3-frame injection), its detection (<= 0.6 s),
# the recovery (recover_us = 0.5 s of health after the fault's end; a node that fell to FAULT
# or was restarted first needs its bring-up, <= 0.6 s measured), and the stiffness's return
# to 1000 Nm/rad on the rise slew (1000 Nm/rad/s: 0.975 s from 25 Nm/rad, measured 0.97-1.17 s),
# plus 1 s of margin for what depends on the machine: the plant time at which a Python thread
# notices end_s (it polls STIM_TIME; tens of plant ms in a loaded VM) and a restarted
# process's start. The earlier 2 s windows left 14-224 ms of that margin (docs/fault-table.md
# of 2026-12-16: frame_timeout stiff again at 12.986 s in a window ending at 13.0 s).
STEPS = [
    {"name": "crc", "kind": "crc", "node": 1, "t_s": 1.0,
     "inject": ["spoof", "--bus", "vcan0", "--node", "1", "--msg", "prox", "--e2e", "bad", "--count", "3"]},
    {"name": "counter", "kind": "counter", "node": 2, "t_s": 4.0,
     "inject": ["spoof", "--bus", "vcan0", "--node", "2", "--msg", "hb", "--e2e", "valid",
                "--counter", "fixed", "--count", "3"]},
    {"name": "dlc", "kind": "dlc", "node": 3, "t_s": 7.0,
     "inject": ["dlc", "--bus", "vcan0", "--node", "3", "--count", "3"]},
    {"name": "unknown_id", "kind": "unknown_id", "node": 1, "t_s": 10.0,
     # 0x21A: in node 1's PROX range 0x210..0x21F, but node 1 has 6 pairs (0x210..0x215)
     "inject": ["flood", "--bus", "vcan0", "--id", "0x21A", "--count", "3", "--rate-hz", "100"]},
    {"name": "flood", "kind": "flood", "node": 0, "t_s": 13.0, "inject": "cangen"},
    {"name": "frame_timeout", "kind": "frame_timeout", "node": 3, "t_s": 16.5, "end_s": 16.55,
     "inject": "gateway-drop"},
    {"name": "stuck_sensor", "kind": "stuck_sensor", "node": 2, "t_s": 20.0, "end_s": 21.0,
     "inject": {"sensor_fault": {"kind": "stuck_tof", "cuff": 2, "module": "all", "tof_mm": 500}}},
    {"name": "implausible", "kind": "implausible", "node": 1, "t_s": 24.5, "end_s": 24.9,
     "inject": {"sensor_fault": {"kind": "stuck_cap", "cuff": 1, "module": "all", "cap_counts": 5000000}}},
    {"name": "heartbeat_timeout", "kind": "heartbeat_timeout", "node": 2, "t_s": 28.5, "end_s": 28.9,
     "inject": "sigstop"},
    {"name": "node_killed", "kind": "heartbeat_timeout", "node": 1, "t_s": 32.5, "end_s": 32.9,
     "inject": "kill-restart"},
    {"name": "bus_down", "kind": "bus_error", "node": 0, "t_s": 36.5, "end_s": 36.8,
     "inject": "link-down"},
]
END_S = 40.0   # plant seconds: the last window's end


class Injector:
    """One tools/cuff-fault command run in a thread, as cufffault.cli.main would run it; stop()
    ends it early (args.stop, which every tool's loop checks), with its "end" record."""

    def __init__(self, argv, logpath, seed):
        self.argv = ["--seed", str(seed), "--log", str(logpath)] + list(argv)
        self.args = cli.parse(self.argv)
        self.error = None
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        a = self.args
        log = ActionLog(a.log, a.cmd)
        log.write("start", argv=self.argv, seed=a.seed)
        rng = random.Random(a.seed)
        try:
            log.write("end", **cli.inject(a, log, rng))   # frames, lost, gaps, down_s
        except Exception as e:  # recorded; the test sees a step without injection
            self.error = f"{type(e).__name__}: {e}"
            log.write("error", message=self.error)
        finally:
            log.close()

    def start(self):
        self.thread.start()

    def stop(self):
        self.args.stop.set()
        self.thread.join(timeout=30)


class Gateway:
    """tools/cuff-fault's gateway for node 3 (vcan2 <-> vcan0) as its own process. It drops node
    3's frames in the frame_timeout step's plant-time window, which it reads from STIM_TIME
    itself, and its vcan0 socket passes (kernel filter) only what the host sends node 3, so
    neither this launcher's threads (one GIL) nor the other nodes' traffic and a flood on vcan0
    delay cuff 3's SYNC past robot-host's lockstep wait. It rides out vcan0 going down and up
    by itself (tools/cufffault/busio.Link) and logs the gap."""

    def __init__(self, logpath, seed, window_s):
        self.log = pathlib.Path(logpath)
        self.argv = [sys.executable, str(ROOT / "tools" / "cuff-fault"), "--seed", str(seed), "--log", str(logpath),
                     "gateway", "--node", "3", "--node-bus", "vcan2", "--host-bus", "vcan0", "--direction", "up",
                     "--down-ids", "node"]
        if window_s:
            self.argv += ["--drop", "1.0", "--plant-clock", "vcan1", "--plant-window", f"{window_s[0]},{window_s[1]}"]
        self.proc = None

    def records(self):
        if not self.log.exists():
            return []
        out = []
        for line in self.log.read_text().splitlines():
            try:
                out.append(json.loads(line))
            except ValueError:   # a line being written
                pass
        return out

    def start(self, logdir):
        self.out = open(logdir / "gateway.log", "ab")
        self.proc = subprocess.Popen(self.argv, stdout=self.out, stderr=self.out)
        end = time.monotonic() + 120   # a Python start in the software-emulated VM
        while time.monotonic() < end and self.proc.poll() is None:
            if any(r.get("action") == "ready" for r in self.records()):
                return
            time.sleep(0.1)
        raise RuntimeError(f"the gateway did not start (exit {self.proc.poll()}); see {logdir / 'gateway.log'}")

    def stop(self):
        alive = self.proc.poll() is None
        terminate(self.proc, 30)
        self.out.close()
        return {"alive_at_end": alive, "exit": self.proc.returncode,
                "bus_gaps": sum(1 for r in self.records() if r.get("action") == "bus_down")}


def terminate(proc, timeout_s):
    """SIGTERM, and SIGKILL if proc has not ended within timeout_s; its exit status."""
    proc.send_signal(signal.SIGTERM)
    try:
        return proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.wait()


SIOCGIFFLAGS, SIOCSIFFLAGS, IFF_UP = 0x8913, 0x8914, 0x1


def set_link(ifname, up):
    """`ip link set IF up|down` done with the SIOCSIFFLAGS ioctl: the same kernel operation, but
    without a process start, which in the VM takes ~0.6 s of wall time (tens of plant ms) and
    would blur when the bus really went down. Falls back to ip(8)."""
    import fcntl
    import socket
    import struct
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            req = struct.pack("16sH14x", ifname.encode(), 0)
            flags = struct.unpack("16sH14x", fcntl.ioctl(s.fileno(), SIOCGIFFLAGS, req))[1]
            flags = flags | IFF_UP if up else flags & ~IFF_UP
            fcntl.ioctl(s.fileno(), SIOCSIFFLAGS, struct.pack("16sH14x", ifname.encode(), flags))
        return 0, "ioctl"
    except OSError as e:
        r = subprocess.run(["ip", "link", "set", ifname, "up" if up else "down"], capture_output=True, text=True)
        return r.returncode, f"ioctl failed ({e}); ip link: {r.stderr.strip()}"


def sensor_fault_sets(steps):
    """robot-host --set arguments for the steps whose fault is the plant's sensors'."""
    out = []
    plant = [st for st in steps if isinstance(st["inject"], dict)]
    for i, st in enumerate(plant):
        keys = dict(st["inject"]["sensor_fault"], start_s=st["t_s"], end_s=st["end_s"])
        out += [arg for k, v in keys.items() for arg in ("--set", f"sensor_fault{i}.{k}={v}")]
    return out


def start_node(n, bus, logdir):
    f = open(logdir / f"cuff-node-{n}.log", "ab")
    return subprocess.Popen([str(ROOT / "build/bin/cuff-node"), "--cuff", str(n), "--bus", bus,
                             "--stim", "vcan1", "--fixed", "--clock", "plant"], stderr=f, stdout=f)


def start_candump(logdir):
    f = open(logdir / "candump-vcan0.log", "ab")
    # -D: candump keeps running when vcan0 goes down (the bus_down step), instead of exiting
    return subprocess.Popen(["candump", "-D", "-L", "vcan0"], stdout=f, stderr=subprocess.DEVNULL)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="hil-faults", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--logdir", default=str(ROOT / "build" / "hil-faults"))
    ap.add_argument("--only", help="comma-separated step names (default: all)")
    # 3 s, not robot-host's default 1 s: in the software-emulated VM on a loaded machine the
    # gateway's two Python hops held cuff 3's answers to a SYNC for more than 1 s of wall time
    # (frame_timeouts of cuff 3 in every window, at load 8-9); a lockstep frame is missing in
    # plant time only if it never comes. The cost is the wait for a silent node until its
    # heartbeat is overdue (30 SYNCs each in the heartbeat_timeout and node_killed steps).
    ap.add_argument("--lockstep-timeout-ms", type=int, default=3000,
                    help="robot-host's bound on one lockstep wait (default 3000)")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--list", action="store_true", help="print the schedule as JSON and exit")
    a = ap.parse_args(argv)
    steps = STEPS
    if a.only:
        names = a.only.split(",")
        bad = [n for n in names if n not in {s["name"] for s in STEPS}]
        if bad:
            ap.error(f"--only: no step {', '.join(bad)} (steps: {', '.join(s['name'] for s in STEPS)})")
        steps = [s for s in STEPS if s["name"] in names]
    if a.list:
        print(json.dumps({"steps": STEPS, "end_s": END_S}, indent=1))
        return 0
    logdir = pathlib.Path(a.logdir)
    logdir.mkdir(parents=True, exist_ok=True)
    for p in logdir.glob("*"):
        if p.is_file():
            p.unlink()
    launcher = ActionLog(logdir / "inject-launcher.jsonl", "hil-faults")
    for b in ("robot-host", "cuff-node"):
        if not (ROOT / "build/bin" / b).exists():
            print(f"hil-faults: build/bin/{b} is missing; run 'make'", file=sys.stderr)
            return 1
    try:
        clock = PlantClock("vcan1")
    except Exception as e:
        print(f"hil-faults: cannot open vcan1: {e} (run inside tools/canvm)", file=sys.stderr)
        return 1
    record = {"steps": [], "end_s": END_S, "seed": a.seed}
    dump = start_candump(logdir)
    drop = next((st for st in steps if st["inject"] == "gateway-drop"), None)
    gw = Gateway(logdir / "inject-gateway.jsonl", a.seed, (drop["t_s"], drop["end_s"]) if drop else None)
    try:
        gw.start(logdir)
    except RuntimeError as e:
        print(f"hil-faults: {e}", file=sys.stderr)
        dump.terminate()
        return 1
    nodes = {1: start_node(1, "vcan0", logdir), 2: start_node(2, "vcan0", logdir),
             3: start_node(3, "vcan2", logdir)}
    host_log = open(logdir / "robot-host.log", "wb")
    host_argv = [str(ROOT / "build/bin/robot-host"), "--bus", "vcan0", "--stim", "vcan1",
                 "--scenario", str(SCENARIO), "--duration", str(END_S), "--quiet",
                 "--lockstep-timeout-ms", str(a.lockstep_timeout_ms),
                 "--log", str(logdir / "run.lcmlog"), *sensor_fault_sets(steps)]
    record["robot_host_argv"] = host_argv
    host = subprocess.Popen(host_argv, stdout=host_log, stderr=subprocess.STDOUT)
    flood = None   # the cangen process of the flood step
    pending = sorted(steps, key=lambda s: s["t_s"])
    active = []   # (end_us, step, undo)
    killed = set()
    wall0 = time.monotonic()
    try:
        while host.poll() is None:
            t_us = clock.poll(0.02)
            if t_us < 0:
                continue
            while pending and t_us >= pending[0]["t_s"] * 1e6:
                st = pending.pop(0)
                rec = {"name": st["name"], "plant_us_seen": t_us}
                undo = None
                inj = st["inject"]
                seed = a.seed + len(record["steps"])
                if isinstance(inj, dict):
                    rec["plant"] = inj   # the plant's sensors do it, in its exact window
                elif isinstance(inj, list):
                    ij = Injector(inj, logdir / f"inject-{st['name']}.jsonl", seed)
                    ij.start()
                    rec["argv"] = ij.argv
                    undo = ij.stop if "end_s" in st else None
                    if undo is None:
                        ij.thread.join(timeout=60)
                elif inj == "cangen":
                    launcher.write("flood_start", step=st["name"], argv=CANGEN_ARGV)
                    try:
                        flood = subprocess.Popen(CANGEN_ARGV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
                    except OSError as e:
                        launcher.write("error", step=st["name"], message=f"cangen: {e}")
                        rec["error"] = f"cangen: {e} (can-utils missing?)"
                elif inj == "gateway-drop":
                    pass   # the gateway drops in this window by itself (plant time from STIM_TIME)
                elif inj == "sigstop":
                    launcher.write("sigstop", node=st["node"], step=st["name"])
                    os.kill(nodes[st["node"]].pid, signal.SIGSTOP)
                    undo = lambda n=st["node"], s=st["name"]: (os.kill(nodes[n].pid, signal.SIGCONT),
                                                               launcher.write("sigcont", node=n, step=s))
                elif inj == "kill-restart":
                    n = st["node"]
                    launcher.write("kill", node=n, step=st["name"])
                    nodes[n].kill()
                    nodes[n].wait()
                    launcher.write("killed", node=n, step=st["name"], status=nodes[n].returncode)
                    killed.add(n)

                    def undo(n=n, s=st["name"]):
                        nodes[n] = start_node(n, "vcan0" if n != 3 else "vcan2", logdir)
                        launcher.write("restart", node=n, step=s, pid=nodes[n].pid)
                elif inj == "link-down":
                    launcher.write("link_down", step=st["name"])
                    rc, how = set_link("vcan0", False)
                    launcher.write("link_down_done", step=st["name"], rc=rc, how=how)

                    def undo(s=st["name"]):
                        rc, how = set_link("vcan0", True)
                        launcher.write("link_up", step=s, rc=rc, how=how)
                        nonlocal dump
                        if dump.poll() is not None:   # candump ends when its interface goes down
                            dump = start_candump(logdir)
                record["steps"].append(rec)
                if undo is not None:
                    active.append((st["end_s"] * 1e6, st, undo))
            if flood is not None and flood.poll() is not None:
                launcher.write("flood_end", step="flood", rc=flood.returncode,
                               stderr=flood.stderr.read().decode(errors="replace").strip()[-500:])
                flood.stderr.close()
                flood = None
            for item in [x for x in active if t_us >= x[0]]:
                item[2]()
                active.remove(item)
                for rec in record["steps"]:
                    if rec["name"] == item[1]["name"]:
                        rec["ended_plant_us_seen"] = t_us
    finally:
        for _, _, undo in active:   # never leave a node stopped or the bus down
            undo()
        host.wait()
        if flood is not None:   # the run ended before cangen did
            flood.kill()
            flood.wait()
            launcher.write("flood_end", step="flood", rc=flood.returncode, stderr="killed at the run's end")
    record["robot_host_rc"] = host.returncode
    record["wall_s"] = round(time.monotonic() - wall0, 1)
    record["nodes"] = {}
    for n, p in nodes.items():
        alive = p.poll() is None
        terminate(p, 20)
        record["nodes"][str(n)] = {"alive_at_end": alive, "exit": p.returncode, "restarted": n in killed}
    record["gateway"] = gw.stop()
    clock.close()
    dump.terminate()
    dump.wait()
    launcher.close()
    (logdir / "campaign.json").write_text(json.dumps(record, indent=1) + "\n")
    print(f"hil-faults: {len(record['steps'])} steps, robot-host exit {host.returncode}, "
          f"{record['wall_s']} s wall; logs in {logdir}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
