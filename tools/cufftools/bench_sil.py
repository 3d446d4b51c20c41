"""SIL speed benchmark (issue 6): how fast robot-host runs a scenario in SIL lockstep, against
the target of 50x real time, with the MuJoCo plant alone on the same machine beside it.

  tools/bench-sil [--runs N] [--scenario NAME ...] [--json OUT]

For each scenario (default: every sim/scenarios/*.ini), N runs (default 9) of

    build/bin/robot-host --sil --lockstep --scenario sim/scenarios/NAME.ini (--log LOG | --lcm memq://)

with two telemetry sinks: --log LOG (the LCM log `make demo`, tools/campaign's samples, the
report and the tests read and write) and memq:// (every message encoded and handed to LCM's
in-memory queue, which nobody reads, so it only grows: a sink with no I/O, but not free). Printed per row:
the real-time factor (plant time / wall time of the cycle loop, as robot-host reports it),
median and worst of the N runs, and from the logged runs the wall time of one whole cycle
(cycle_t.cycle_us: stimulus, firmware, bus, controller, physics, telemetry), median and p99
over every cycle of every run. The reference row "plant only" is `bench-plant --replay`: the
MuJoCo plant of the same model and scenario with its sensors replaying the torques the logged
run commanded (the very motion robot-host's plant ran, checked step by step against the log),
no controller, no firmware, no telemetry (its mean wall time per step): the floor under any
SIL cycle.

The second table (issue 16) splits a logged run's step: robot-host's wall time per plant step,
and within it what its own summary measures per cycle (nodes and bus, controller, plant,
telemetry: host/app/stats.h), against bench-plant's plant alone and bare MuJoCo (mj_step of a
copy of the model replaying the same torques, no sensor model, no contact cull), each the
median of the N runs. Ratios, taken within one run of this tool since absolute speeds differ
about twofold between machines here: robot-host's step over the plant alone (target <= 1.25)
and the plant alone over bare mj_step (target <= 2). The plant alone replays the run's own
torques, so both time the same motion, contacts and collision passes (before 2026-12-18 it ran
bench-plant's PD stand-in, whose motion was close to robot-host's but not the same: in approach
the cull then skipped more collision passes, and the plant alone was 14 % cheaper). Beside it,
the same logged run with `--threads 2` (the plant on a thread of its own, overlapped with the
controller: the same log to the bit, sim/rig/plant_thread.h): its wall time per plant step and
that over the plant alone, and the CPU both runs' processes took per plant step (start-up
included: getrusage of the child), which the second thread raises.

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
import resource
import subprocess
import sys
import tempfile

import lcm
from telemetry.channels import cycle_t
from telemetry.pctl import percentile

from . import ROOT
from .benchstat import machine, pct
from .silcmd import sil_argv

BIN = ROOT / "build" / "bin"

TARGET_X = 50.0
SUMMARY = re.compile(r"([0-9.]+) s plant time in ([0-9.]+) s wall time, ([0-9.]+)x real time")
PHASES = ("nodes and bus", "controller", "plant", "telemetry")
PHASE = re.compile(r"(nodes and bus|controller|plant|telemetry) ([0-9.]+) us \(")
TARGET_HOST_OVER_PLANT = 1.25
TARGET_PLANT_OVER_BARE = 2.0



def child_cpu_s():
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def run_host(scenario, threads=None, **sink):
    """(real-time factor, wall us per plant step, {phase: us per cycle}, process CPU us per plant
    step) of one run; sink: log=PATH or lcm=URL (silcmd.sil_argv); threads: --threads."""
    cmd = sil_argv(BIN / "robot-host", scenario, quiet=False, threads=threads, **sink)
    cpu0 = child_cpu_s()
    r = subprocess.run(cmd, capture_output=True, text=True)
    cpu_s = child_cpu_s() - cpu0
    m = SUMMARY.search(r.stderr + r.stdout)
    work = next((ln for ln in r.stderr.splitlines() if "cycle work" in ln), "")
    phases = {k: float(v) for k, v in PHASE.findall(work)}
    if r.returncode != 0 or not m or set(phases) != set(PHASES):
        sys.exit(f"bench-sil: {' '.join(cmd)} failed (exit {r.returncode}) or printed no cycle split:\n"
                 f"{r.stderr[-2000:]}")
    plant_s, wall_s = float(m.group(1)), float(m.group(2))
    steps = plant_s * 1e3
    return float(m.group(3)), wall_s * 1e6 / steps, phases, cpu_s * 1e6 / steps


def cycle_times(log):
    out = []
    for ev in lcm.EventLog(str(log), "r"):
        if ev.channel == "CUFF_CYCLE":
            c = cycle_t.decode(ev.data).cycle_us
            if c > 0.0:
                out.append(c)
    return out



def plant_alone(scenario, log):
    """bench-plant --replay: wall us per step and real-time factor of the MuJoCo plant alone
    (physics, sensors at their own rates) replaying the torques of robot-host's run `log` of the
    same scenario (its very motion, checked by bench-plant step by step), and wall us per step of
    bare mj_step replaying the same."""
    r = subprocess.run([str(BIN / "bench-plant"), "--scenario", str(scenario), "--replay", str(log)],
                       capture_output=True, text=True)
    m = re.search(r"plant alone \(sensors at their rates\): ([0-9.]+) us/step wall, real-time factor ([0-9.]+)",
                  r.stdout + r.stderr)
    b = re.search(r"bare mj_step x [0-9]+ \(no sensors, no cull\): ([0-9.]+) us/step wall", r.stdout)
    if r.returncode != 0 or not m or not b:
        sys.exit(f"bench-sil: bench-plant --scenario {scenario} failed (exit {r.returncode}):\n{r.stderr[-2000:]}")
    return float(m.group(1)), float(m.group(2)), float(b.group(1))


def median(xs):
    return float(percentile(xs, 50))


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
    step = {n: [] for n in names}
    phase = {n: {k: [] for k in PHASES} for n in names}
    alone = {n: [] for n in names}
    cpu1 = {n: [] for n in names}
    step2 = {n: [] for n in names}
    cpu2 = {n: [] for n in names}
    with tempfile.TemporaryDirectory(prefix="bench-sil-") as tmp:
        # Round robin over runs, scenarios and sinks: a slow minute of the machine then
        # lands on every row alike instead of on one scenario.
        for i in range(a.runs):
            for n in names:
                sc = ROOT / "sim" / "scenarios" / f"{n}.ini"
                x_mem[n].append(run_host(sc, lcm="memq://")[0])
                log = pathlib.Path(tmp) / f"{n}-{i}.lcmlog"
                x, us, ph, cpu = run_host(sc, log=log)
                x_file[n].append(x)
                step[n].append(us)
                cpu1[n].append(cpu)
                for k in PHASES:
                    phase[n][k].append(ph[k])
                cyc[n] += cycle_times(log)
                alone[n].append(plant_alone(sc, log))
                log.unlink()
                _, us, _, cpu = run_host(sc, threads=2, log=log)
                step2[n].append(us)
                cpu2[n].append(cpu)
                log.unlink()
    # bench-plant's medians per scenario: plant alone us/step, its factor, bare mj_step us/step
    alone_m = {n: tuple(median(col) for col in zip(*alone[n])) for n in names}
    for n in names:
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
        us, x, _ = alone_m[n]
        rows.append({"scenario": n, "telemetry": "none (plant alone)", "rt_factor": x, "step_us_mean": us})
        print(f"{n:<18} {'plant only':<10} {x:16.1f}x {'':>7}   {us:15.1f} {'':>7}  (bench-plant --replay: MuJoCo + sensors, the run's torques)")
    print(f"target: every scenario's median run >= {TARGET_X:g}x real time: {'met' if ok else 'NOT met'}")

    print()
    print("== Where a SIL step goes (log file runs; us per plant step, medians of the runs) ==")
    print("   (robot-host: one thread; 2 threads: --threads 2, the plant on its own; CPU: the process's,")
    print("    start-up included, per plant step)")
    print(f"{'scenario':<18} {'robot-host':>10} {'nodes+bus':>9} {'ctrl':>6} {'plant':>6} {'telem':>6}   "
          f"{'plant alone':>11} {'bare mj_step':>12}   {'host/alone':>10} {'alone/bare':>10}   "
          f"{'2 threads':>9} {'2 thr/alone':>11}   {'CPU 1 thr':>9} {'CPU 2 thr':>9}")
    split, ok_h, ok_b = [], True, True
    for n in names:
        host_us, (alone_us, _, bare_us) = median(step[n]), alone_m[n]
        host2_us, c1, c2 = median(step2[n]), median(cpu1[n]), median(cpu2[n])
        ph = {k: median(phase[n][k]) for k in PHASES}
        r_h, r_b, r_2 = host_us / alone_us, alone_us / bare_us, host2_us / alone_us
        ok_h, ok_b = ok_h and r_h <= TARGET_HOST_OVER_PLANT, ok_b and r_b <= TARGET_PLANT_OVER_BARE
        split.append({"scenario": n, "host_step_us": host_us, "phase_us": ph, "plant_alone_us": alone_us,
                      "bare_mj_step_us": bare_us, "host_over_plant_alone": r_h, "plant_alone_over_bare": r_b,
                      "plant_share": ph["plant"] / sum(ph.values()),
                      "controller_share": ph["controller"] / sum(ph.values()),
                      "host_2_threads_step_us": host2_us, "host_2_threads_over_plant_alone": r_2,
                      "cpu_us_per_step_1_thread": c1, "cpu_us_per_step_2_threads": c2})
        print(f"{n:<18} {host_us:10.2f} {ph['nodes and bus']:9.2f} {ph['controller']:6.2f} {ph['plant']:6.2f} "
              f"{ph['telemetry']:6.2f}   {alone_us:11.2f} {bare_us:12.2f}   {r_h:9.2f}x {r_b:9.2f}x   "
              f"{host2_us:9.2f} {r_2:10.2f}x   {c1:9.2f} {c2:9.2f}")
    tot = {k: sum(median(phase[n][k]) for n in names) for k in PHASES}
    print("shares of robot-host's cycle work over all scenarios: " +
          ", ".join(f"{k} {100 * v / sum(tot.values()):.0f} %" for k, v in tot.items()))
    met = [s["host_2_threads_over_plant_alone"] <= TARGET_HOST_OVER_PLANT for s in split]
    print(f"target: robot-host step <= {TARGET_HOST_OVER_PLANT:g}x the plant alone: {'met' if ok_h else 'NOT met'} "
          f"with one thread; with --threads 2 {'met' if all(met) else 'NOT met'} "
          f"({sum(met)} of {len(names)} scenarios); "
          f"plant alone <= {TARGET_PLANT_OVER_BARE:g}x bare mj_step: {'met' if ok_b else 'NOT met'}")
    rows.append({"split": split})
    if a.json:
        a.json.write_text(json.dumps({"machine": machine(), "runs": a.runs, "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
