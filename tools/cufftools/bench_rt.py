"""Real-time pacing benchmark (issue 11, item 7): how punctually robot-host --realtime starts its
1 kHz cycles on this (stock, non-PREEMPT_RT) kernel, with clock_nanosleep alone and with the
sleep ended a spin margin early and the rest spun on the clock (robot-host --spin-us).

  tools/bench-rt [--runs N] [--duration S] [--spin-us LIST] [--rt-priority P] [--rt-cpu C]
                 [--only normal|fifo|pinned] [--scenario NAME] [--json OUT]

Each configuration is one robot-host invocation,

    build/bin/robot-host --scenario sim/scenarios/NAME.ini --sil --realtime --duration S
                         --spin-us US [--rt-priority P] --rt-cpu C|-1 --lcm file://LOG?mode=w

for every margin US of LIST (default: 0, i.e. sleep only, and robot-host's default margin) under
normal scheduling and, with --rt-priority P (default 50; 0 = skip), under SCHED_FIFO with memory
locked; each unpinned (--rt-cpu -1) and with the control loop pinned to CPU C and telemetry's
writer thread kept off it (default C: the highest CPU, robot-host's choice under --rt-priority;
no pinned rows on a single CPU; --only keeps one kind of row, e.g. for a sweep of margins). The
configurations run N times (default 5) round robin, the
order rotated every round,
so a busy minute of the machine lands on every row alike. Printed per configuration: the
wake-up jitter (cycle_t.jitter_us of the run's LCM log: cycle start minus scheduled start),
median, p99 (nearest rank) and max over every cycle of every run, the range of the runs' own
p99, overruns and missed slots (robot-host's summary, summed over the runs), involuntary context
switches and the CPU the process took (its user + system time over its wall time: the spin's
cost shows here).

A tool, not a test: it prints what it measured and exits 0 whether the target (p99 <= 100 us
with spinning) was met or not; 1 if a run failed. Run it natively: in the CAN VM's software
emulation timing means nothing (DESIGN.md). If SCHED_FIFO is refused (no root or
CAP_SYS_NICE), it says so and measures without.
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
import time

from telemetry import logread, series

from . import ROOT
from .benchstat import machine, pct

BIN = ROOT / "build" / "bin"

TARGET_P99_US = 100.0
COUNTERS = re.compile(r"overruns\s+(\d+) \(work past the next slot\), missed slots (\d+)")
FIFO_REFUSED = re.compile(r"robot-host: --rt-priority \d+: .*")


def default_spin_us():
    """robot-host's margin with --rt-priority (RT_PACE_SPIN_US_DEFAULT in host/app/rt_pace.h)."""
    m = re.search(r"#define RT_PACE_SPIN_US_DEFAULT (\d+)u", (ROOT / "host/app/rt_pace.h").read_text())
    if not m:
        sys.exit("bench-rt: RT_PACE_SPIN_US_DEFAULT not found in host/app/rt_pace.h")
    return int(m.group(1))


def run_host(scenario, duration, spin_us, prio, cpu, log):
    """One run: (jitter_us list, overruns, missed slots, involuntary switches, CPU fraction), or
    the reason SCHED_FIFO was refused (a str). cpu: the control loop's CPU, -1 unpinned."""
    cmd = [str(BIN / "robot-host"), "--scenario", str(scenario), "--sil", "--realtime", "--duration", str(duration),
           "--spin-us", str(spin_us), "--rt-cpu", str(cpu), "--lcm", f"file://{log}?mode=w"]
    if prio:
        cmd += ["--rt-priority", str(prio)]
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    refused = FIFO_REFUSED.search(r.stderr)
    if prio and r.returncode == 1 and refused:
        return refused.group(0)
    m = COUNTERS.search(r.stderr)
    if r.returncode != 0 or not m:
        sys.exit(f"bench-rt: {' '.join(cmd)} failed (exit {r.returncode}):\n{r.stderr[-2000:]}")
    cycles = logread.read_log(log, channels=["CUFF_CYCLE"]).of("CUFF_CYCLE")
    cpu = (ru1.ru_utime - ru0.ru_utime + ru1.ru_stime - ru0.ru_stime) / wall
    return (list(series.field(cycles, "jitter_us")), int(m.group(1)), int(m.group(2)),
            ru1.ru_nivcsw - ru0.ru_nivcsw, cpu)


def spin_list(text):
    try:
        v = [int(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"wants margins in us, comma-separated, got '{text}'")
    if not v or any(not 0 <= x <= 999 for x in v) or len(set(v)) != len(v):
        raise argparse.ArgumentTypeError(f"wants distinct margins in 0..999 us, got '{text}'")
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=5, help="runs per configuration (1..100, default 5)")
    ap.add_argument("--duration", type=float, default=5.0, help="seconds per run (0.1..600, default 5)")
    ap.add_argument("--spin-us", type=spin_list, help="spin margins to compare, e.g. 0,50,150 "
                    "(default: 0 and robot-host's default margin)")
    ap.add_argument("--rt-priority", type=int, default=50, help="SCHED_FIFO priority of the FIFO rows "
                    "(1..99, default 50; 0 = normal scheduling only)")
    ap.add_argument("--rt-cpu", type=int, help="CPU of the pinned rows (default: the highest this process "
                    "may run on)")
    ap.add_argument("--only", choices=("normal", "fifo", "pinned"), help="only the rows under normal scheduling, "
                    "under SCHED_FIFO, or under SCHED_FIFO pinned")
    ap.add_argument("--scenario", default="approach", help="scenario name in sim/scenarios (default approach)")
    ap.add_argument("--json", type=pathlib.Path, help="also write the figures as JSON here")
    a = ap.parse_args()
    if not 1 <= a.runs <= 100:
        ap.error(f"--runs wants 1..100, got {a.runs}")
    if not 0.1 <= a.duration <= 600:
        ap.error(f"--duration wants 0.1..600 s, got {a.duration:g}")
    if not 0 <= a.rt_priority <= 99:
        ap.error(f"--rt-priority wants 0..99, got {a.rt_priority}")
    scenario = ROOT / "sim" / "scenarios" / f"{a.scenario}.ini"
    if not scenario.is_file():
        ap.error(f"no scenario sim/scenarios/{a.scenario}.ini")
    if not (BIN / "robot-host").exists():
        sys.exit("bench-rt: build/bin/robot-host is missing; run 'make' first")
    spins = a.spin_us or sorted({0, default_spin_us()})
    allowed = sorted(os.sched_getaffinity(0))
    if a.rt_cpu is not None and (a.rt_cpu not in allowed or len(allowed) < 2):
        ap.error(f"--rt-cpu wants one of CPUs {allowed} (and at least two of them), got {a.rt_cpu}")
    pins = [-1] + ([allowed[-1] if a.rt_cpu is None else a.rt_cpu] if len(allowed) >= 2 else [])
    prios = [0, a.rt_priority] if a.rt_priority else [0]
    if a.only:
        if a.only != "normal" and not a.rt_priority:
            ap.error(f"--only {a.only} needs --rt-priority P > 0")
        prios = [0] if a.only == "normal" else [a.rt_priority]
        pins = pins[1:] if a.only == "pinned" else pins
    configs = [(prio, cpu, s) for prio in prios for cpu in pins for s in spins]
    if not configs:
        ap.error("no configuration to run (pinned rows need two CPUs)")

    start = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
    print("== real-time pacing (robot-host --sil --realtime: wake-up jitter of the 1 kHz cycle) ==")
    print(f"machine:   {machine()}; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"started:   {start}; {a.runs} runs of {a.duration:g} s per configuration, round robin "
          f"(scenario {a.scenario})")
    res = {c: {"jitter": [], "p99s": [], "overruns": 0, "missed": 0, "nivcsw": 0, "cpu": []} for c in configs}
    fifo_refused = None
    with tempfile.TemporaryDirectory(prefix="bench-rt-") as tmp:
        log = pathlib.Path(tmp) / "run.lcmlog"
        for i in range(a.runs):
            k = i % len(configs)
            for c in configs[k:] + configs[:k]:
                if c not in res:
                    continue
                out = run_host(scenario, a.duration, c[2], c[0], c[1], log)
                if isinstance(out, str):   # SCHED_FIFO refused: measure without
                    fifo_refused = out
                    for d in [d for d in res if d[0]]:
                        del res[d]
                    continue
                jit, ovr, missed, nivcsw, cpu = out
                r = res[c]
                r["jitter"] += jit
                r["p99s"].append(pct(jit)[1])
                r["overruns"] += ovr
                r["missed"] += missed
                r["nivcsw"] += nivcsw
                r["cpu"].append(cpu)
                log.unlink()
    end = time.strftime("%H:%M:%S UTC", time.gmtime())
    print(f"finished:  {end}; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if fifo_refused:
        print(f"SCHED_FIFO refused ({fifo_refused}): measured under normal scheduling only")
    print(f"{'scheduling':<12} {'pinned':<7} {'spin us':>7}   {'jitter us: median':>17} {'p99':>8} {'max':>9}   "
          f"{'runs p99 min..max':>19}   {'overruns':>8} {'missed':>7} {'preempted':>9} {'CPU':>5}")
    rows, met, missed = [], [], []
    for (prio, cpu, spin), r in res.items():
        med, p99 = pct(r["jitter"])
        mx = max(r["jitter"])
        load = sum(r["cpu"]) / len(r["cpu"])
        sched = f"FIFO {prio}" if prio else "normal"
        pin = f"CPU {cpu}" if cpu >= 0 else "no"
        print(f"{sched:<12} {pin:<7} {spin:>7}   {med:17.2f} {p99:8.2f} {mx:9.0f}   {min(r['p99s']):8.1f} .. "
              f"{max(r['p99s']):8.1f}   {r['overruns']:8d} {r['missed']:7d} {r['nivcsw']:9d} {100 * load:4.0f}%")
        rows.append({"scheduling": sched, "control_cpu": cpu if cpu >= 0 else None, "spin_us": spin,
                     "jitter_us_median": med, "jitter_us_p99": p99, "jitter_us_max": mx, "run_p99_us": r["p99s"],
                     "overruns": r["overruns"], "missed_slots": r["missed"], "involuntary_switches": r["nivcsw"],
                     "cpu_fraction": load, "cycles": len(r["jitter"])})
        if spin:
            (met if p99 <= TARGET_P99_US else missed).append(f"{sched}/{'pinned' if cpu >= 0 else 'unpinned'}/{spin} us")
    if met or missed:
        print(f"target: wake-up jitter p99 <= {TARGET_P99_US:g} us with spinning (all cycles of a row): "
              f"met by {', '.join(met) or 'none'}; NOT met by {', '.join(missed) or 'none'}")
    if a.json:
        a.json.write_text(json.dumps({"machine": machine(), "started": start, "finished": end, "runs": a.runs,
                                      "duration_s": a.duration, "fifo_refused": fifo_refused, "rows": rows},
                                     indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
