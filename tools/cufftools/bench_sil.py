"""SIL speed benchmark (issue 6): how fast robot-host runs a scenario in SIL lockstep, against
the target of 50x real time, with the MuJoCo plant alone on the same machine beside it.

  tools/bench-sil [--runs N] [--scenario NAME ...] [--json OUT]

For each scenario (default: every sim/scenarios/*.ini), N runs (default 9) of

    build/bin/robot-host --scenario sim/scenarios/NAME.ini --sil --lockstep --lcm URL

with two telemetry sinks: file://LOG (the LCM log `make demo`, the report and the tests read)
and memq:// (every message encoded and handed to LCM's in-memory queue, which nobody reads, so
it only grows: a sink with no I/O, but not free). Printed per row:
the real-time factor (plant time / wall time of the cycle loop, as robot-host reports it),
median and worst of the N runs, and from the logged runs the wall time of one whole cycle
(cycle_t.cycle_us: stimulus, firmware, bus, controller, physics, telemetry), median and p99
over every cycle of every run. The reference row "plant only" is `bench-plant`: the MuJoCo
plant of the same model and scenario with its sensors, no controller, no firmware, no
telemetry (its mean wall time per step): the floor under any SIL cycle.

A tool, not a test: it prints what it measured and exits 0 whether the target was met or
not (the last lines say which); 1 if a run failed. Run it natively on an idle machine: on
this shared VM the CPU speed itself varies by up to a third from minute to minute, which
the median of N interleaved runs smooths and the worst run shows.
"""
import argparse
import json
import os
import pathlib
import re
import subprocess
import sys
import tempfile

import lcm
from telemetry.channels import cycle_t
from telemetry.pctl import percentile

from . import ROOT
from .benchstat import machine, pct

BIN = ROOT / "build" / "bin"

TARGET_X = 50.0
SUMMARY = re.compile(r"([0-9.]+) s plant time in ([0-9.]+) s wall time, ([0-9.]+)x real time")



def run_host(scenario, url):
    cmd = [str(BIN / "robot-host"), "--scenario", str(scenario), "--sil", "--lockstep", "--lcm", url]
    r = subprocess.run(cmd, capture_output=True, text=True)
    m = SUMMARY.search(r.stderr + r.stdout)
    if r.returncode != 0 or not m:
        sys.exit(f"bench-sil: {' '.join(cmd)} failed (exit {r.returncode}):\n{r.stderr[-2000:]}")
    return float(m.group(3))


def cycle_times(log):
    out = []
    for ev in lcm.EventLog(str(log), "r"):
        if ev.channel == "CUFF_CYCLE":
            c = cycle_t.decode(ev.data).cycle_us
            if c > 0.0:
                out.append(c)
    return out



def plant_alone(scenario):
    """bench-plant: wall us per step and real-time factor of the MuJoCo plant alone (physics,
    sensors at their own rates), same model and scenario."""
    r = subprocess.run([str(BIN / "bench-plant"), "--scenario", str(scenario)], capture_output=True, text=True)
    m = re.search(r"plant alone \(sensors at their rates\): ([0-9.]+) us/step wall, real-time factor ([0-9.]+)",
                  r.stdout + r.stderr)
    if r.returncode != 0 or not m:
        sys.exit(f"bench-sil: bench-plant --scenario {scenario} failed (exit {r.returncode}):\n{r.stderr[-2000:]}")
    return float(m.group(1)), float(m.group(2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=9, help="runs per scenario and sink (1..100, default 9)")
    ap.add_argument("--scenario", action="append", help="scenario name in sim/scenarios (repeatable)")
    ap.add_argument("--json", type=pathlib.Path, help="also write the figures as JSON here")
    a = ap.parse_args()
    if not 1 <= a.runs <= 100:
        ap.error(f"--runs wants 1..100, got {a.runs}")
    names = a.scenario or sorted(p.stem for p in (ROOT / "sim" / "scenarios").glob("*.ini"))
    for n in names:
        if not (ROOT / "sim" / "scenarios" / f"{n}.ini").is_file():
            ap.error(f"no scenario sim/scenarios/{n}.ini")
    for b in ("robot-host", "bench-plant"):
        if not (BIN / b).exists():
            sys.exit(f"bench-sil: build/bin/{b} is missing; run 'make' first")

    print("== SIL lockstep speed (robot-host --sil: 3 cuff firmwares, bus, controller, MuJoCo, telemetry) ==")
    print(f"machine:   {machine()}; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"runs:      {a.runs} per scenario and sink, round robin over scenarios and sinks")
    head = f"{'scenario':<18} {'telemetry':<10} {'RT factor median':>17} {'worst':>7}   {'cycle us median':>15} {'p99':>7}"
    print(head)
    rows, ok = [], True
    x_mem = {n: [] for n in names}
    x_file = {n: [] for n in names}
    cyc = {n: [] for n in names}
    with tempfile.TemporaryDirectory(prefix="bench-sil-") as tmp:
        # Round robin over runs, scenarios and sinks: a slow minute of the machine then
        # lands on every row alike instead of on one scenario.
        for i in range(a.runs):
            for n in names:
                sc = ROOT / "sim" / "scenarios" / f"{n}.ini"
                x_mem[n].append(run_host(sc, "memq://"))
                log = pathlib.Path(tmp) / f"{n}-{i}.lcmlog"
                x_file[n].append(run_host(sc, f"file://{log}?mode=w"))
                cyc[n] += cycle_times(log)
                log.unlink()
    for n in names:
        sc = ROOT / "sim" / "scenarios" / f"{n}.ini"
        cm, c99 = pct(cyc[n])
        for sink, xs in (("file log", x_file[n]), ("memq", x_mem[n])):
            med, worst = float(percentile(xs, 50)), float(min(xs))
            row = {"scenario": n, "telemetry": sink, "rt_factor_median": med, "rt_factor_worst": worst}
            if sink == "file log":
                row.update(cycle_us_median=cm, cycle_us_p99=c99)
            rows.append(row)
            ok = ok and med >= TARGET_X
            tail = f"   {cm:15.1f} {c99:7.1f}" if sink == "file log" else ""
            print(f"{n:<18} {sink:<10} {med:16.1f}x {worst:6.1f}x{tail}")
        us, x = plant_alone(sc)
        rows.append({"scenario": n, "telemetry": "none (plant alone)", "rt_factor": x, "step_us_mean": us})
        print(f"{n:<18} {'plant only':<10} {x:16.1f}x {'':>7}   {us:15.1f} {'':>7}  (bench-plant: MuJoCo + sensors, no controller)")
    print(f"target: every scenario's median run >= {TARGET_X:g}x real time: {'met' if ok else 'NOT met'}")
    if a.json:
        a.json.write_text(json.dumps({"machine": machine(), "runs": a.runs, "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
