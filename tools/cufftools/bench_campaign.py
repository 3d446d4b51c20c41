"""Campaign throughput (issue 16 item 6): a campaign's samples on a LocalCluster of 1 and of 2
workers, in one run, against the single-run SIL factor.

  tools/bench-campaign [--campaign FILE] [--samples N] [--workers 1,2] [--rounds R] [--sil-runs N]
                       [--json OUT]

For each worker count, in R rounds (default 3) that alternate the counts (1, 2, 1, 2, ...: the
shared machine's speed drifts, and alternating gives every count the same minutes), the first
N samples (default 40) of the campaign (default
campaigns/pfl_hand.toml) run without the cache, as tools/campaign runs them (one Dask task per
sample: robot-host --sil --lockstep --quiet writing its log, build_report in the worker, the log
deleted). Printed per worker count: samples per second and plant seconds per wall second over
the time from the first submission to the last result (the cluster's start-up apart), the
task's wall time per sample and robot-host's alone (median, p99, nearest rank) and the
per-sample overhead (task minus robot-host: the worker's start of the process, reading the log,
the report, the result's trip), as a share of robot-host's time. Then the speed-up of the most
workers over one, against the target of 1.8x for 2, and the single-run SIL factor: robot-host's
own "x real time" (as tools/bench-sil reads it) of the first --sil-runs samples (default 9) run
one at a time with a file log, median and worst; the campaign's plant-s per wall-s over that
factor says how many single runs' worth the campaign achieves. Those single runs also give
robot-host's own start and end (the process's wall time minus the loop's, as its summary line
states: loading and compiling the model, bringing the nodes up, flushing the log), which the
task-minus-robot-host overhead does not count; the last lines add it to the overhead as well.

The bound on the speed-up, in the same rounds: the first --bare-runs samples (default 12) as bare
robot-host runs, no Dask, no report, each writing its log where a worker would (campaign_worker's
scratch_dir), first one at a time, then two at once (R rounds, alternating with the rest). A
run alone also keeps part of the other core busy (its telemetry writer thread, the kernel's
share of its log), which two runs at once cannot each have, and no scheduler gets two workers
past that: printed as runs per second, the two-at-once speed-up, and the campaign's speed-up as
a share of it.

A tool, not a test: it prints what it measured and exits 0 whether the targets were met or not;
1 if a sample or a run failed.
"""
import argparse
import concurrent.futures
import json
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import time

from . import ROOT
from .benchstat import machine, pct
from .campaign import Cache, execute, make_tasks, preflight
from .campaign_spec import CampaignError, load
from .campaign_worker import ROBOT_HOST, command, scratch_dir

SUMMARY = re.compile(r"([0-9.]+) s plant time in ([0-9.]+) s wall time, ([0-9.]+)x real time")
SPEEDUP_TARGET_2 = 1.8
OVERHEAD_TARGET = 0.10


def sil_factor(tasks, runs):
    """[(real-time factor, process wall s, loop wall s)] of robot-host on the first `runs`
    samples, one at a time, logging to a file as in the campaign (without --quiet, which hides
    the summary line)."""
    out = []
    with tempfile.TemporaryDirectory(prefix="bench-campaign-") as tmp:
        for t in tasks[:runs]:
            log = pathlib.Path(tmp) / "run.lcmlog"
            cmd = [c for c in command(t, log) if c != "--quiet"]
            t0 = time.monotonic()
            r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
            wall = time.monotonic() - t0
            m = SUMMARY.search(r.stderr + r.stdout)
            if r.returncode != 0 or not m:
                sys.exit(f"bench-campaign: {' '.join(cmd)} failed (exit {r.returncode}):\n{r.stderr[-2000:]}")
            out.append((float(m.group(3)), wall, float(m.group(2))))
            log.unlink()
    return out


def bare_runs(tasks, at_once):
    """Wall seconds for robot-host alone to run the tasks, `at_once` at a time (threads that
    each wait on one process: the processes run in parallel), each logging to its own file in
    the workers' scratch folder; exits on a failed run."""
    def one(t):
        with tempfile.TemporaryDirectory(prefix="bench-campaign-", dir=scratch_dir()) as tmp:
            cmd = command(t, pathlib.Path(tmp) / "run.lcmlog")
            r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
            if r.returncode != 0:
                sys.exit(f"bench-campaign: {' '.join(cmd)} failed (exit {r.returncode}):\n{r.stderr[-2000:]}")
    t0 = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(max_workers=at_once) as pool:
        list(pool.map(one, tasks))
    return time.monotonic() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="tools/bench-campaign", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--campaign", default="campaigns/pfl_hand.toml", help="campaign file (default %(default)s)")
    ap.add_argument("--samples", type=int, default=40, help="samples per worker count (1..10000, default 40)")
    ap.add_argument("--workers", default="1,2", help="worker counts, comma-separated (default %(default)s)")
    ap.add_argument("--sil-runs", type=int, default=9, help="single runs for the SIL factor (1..100, default 9)")
    ap.add_argument("--rounds", type=int, default=3,
                    help="rounds over the worker counts, alternating (1..20, default 3)")
    ap.add_argument("--bare-runs", type=int, default=12,
                    help="samples run as bare robot-host, one and two at a time, per round (0..1000, default 12; "
                         "0: none)")
    ap.add_argument("--json", type=pathlib.Path, help="also write the figures as JSON here")
    a = ap.parse_args(argv)
    if not 1 <= a.samples <= 10000:
        ap.error(f"--samples wants 1..10000, got {a.samples}")
    if not 1 <= a.sil_runs <= 100:
        ap.error(f"--sil-runs wants 1..100, got {a.sil_runs}")
    if not 0 <= a.bare_runs <= 1000:
        ap.error(f"--bare-runs wants 0..1000, got {a.bare_runs}")
    if not 1 <= a.rounds <= 20:
        ap.error(f"--rounds wants 1..20, got {a.rounds}")
    try:
        counts = [int(x) for x in a.workers.split(",")]
        assert counts and all(1 <= c <= 256 for c in counts)
    except (ValueError, AssertionError):
        ap.error(f"--workers wants worker counts 1..256, comma-separated, got {a.workers!r}")
    try:
        camp = load(a.campaign)
        preflight(camp, ROBOT_HOST)
    except CampaignError as e:
        print(f"bench-campaign: error: {e}", file=sys.stderr)
        return 2
    _, tasks = make_tasks(camp, a.samples, ROBOT_HOST, None)

    print("== campaign throughput (tools/campaign's tasks on a dask.distributed LocalCluster, no cache) ==")
    print(f"machine:   {machine()}; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"campaign:  {a.campaign}: its first {a.samples} samples ({', '.join(camp.scenarios)}), {a.rounds} "
          f"round{'s' if a.rounds != 1 else ''} over the worker counts {a.workers}, alternating")
    head = (f"{'workers':>7} {'samples/s':>10} {'plant-s/wall-s':>15} {'task s median':>14} {'p99':>6} "
            f"{'robot-host s median':>20} {'p99':>6} {'overhead median':>16} {'p99':>7} {'cores used':>11} "
            f"{'start-up s':>11}")
    print(head)
    rows, ok = [], True
    # Rounds alternate the worker counts (1, 2, 1, 2, ...): the shared machine's speed drifts
    # by up to a third from minute to minute, and alternating puts each count in the same minutes.
    runs = {n: {"res": [], "wall": 0.0, "startup": []} for n in counts}
    bare_tasks, bare_wall = tasks[:a.bare_runs], {1: 0.0, 2: 0.0}
    for _ in range(a.rounds):
        if bare_tasks:
            for k in bare_wall:
                bare_wall[k] += bare_runs(bare_tasks, k)
        for n in counts:
            results, info = execute(tasks, Cache(None), n, None, progress=False)
            res = [results[t["sample"]] for t in tasks if t["sample"] in results]
            bad = [r for r in res if r["status"] != "ok"] + [None] * (len(tasks) - len(res))
            if bad:
                print(f"bench-campaign: {len(bad)} of {len(tasks)} samples failed with {n} workers", file=sys.stderr)
                ok = False
            runs[n]["res"] += [r for r in res if r["status"] == "ok"]
            runs[n]["wall"] += info["run_wall_s"]
            runs[n]["startup"].append(info["startup_s"])
    for n in counts:
        res, wall = runs[n]["res"], runs[n]["wall"]
        startup = pct(runs[n]["startup"])[0]
        if not res:
            continue
        plant = sum(r["report"]["duration_s"] for r in res)
        task_m, task_99 = pct([r["wall_s"] for r in res])
        run_m, run_99 = pct([r["run_s"] for r in res])
        over = [(r["wall_s"] - r["run_s"]) / r["run_s"] for r in res]
        over_m, over_99 = pct(over)
        # CPU the samples got: robot-host's (user + system) and the report's, over the wall time:
        # how many cores the workers had between them
        cores = sum(r["run_cpu_s"] + r["reduce_cpu_s"] for r in res) / wall
        row = {"workers": n, "samples": len(res), "wall_s": wall, "samples_per_s": len(res) / wall,
               "plant_s_per_wall_s": plant / wall, "task_s_median": task_m, "task_s_p99": task_99,
               "robot_host_s_median": run_m, "robot_host_s_p99": run_99, "overhead_median": over_m,
               "overhead_p99": over_99, "startup_s": startup,
               "reduce_s_median": pct([r["reduce_s"] for r in res])[0], "cores_used": cores}
        rows.append(row)
        print(f"{n:>7} {row['samples_per_s']:>10.2f} {row['plant_s_per_wall_s']:>14.1f}x {task_m:>14.3f} "
              f"{task_99:>6.3f} {run_m:>20.3f} {run_99:>6.3f} {100 * over_m:>15.0f}% {100 * over_99:>6.0f}% "
              f"{cores:>11.2f} {startup:>11.1f}")
    singles = sil_factor(tasks, a.sil_runs)
    xs = [x for x, _, _ in singles]
    x_med, x_worst = pct(xs)[0], min(xs)
    # robot-host's start and end (process minus loop), in seconds and as a share of its loop
    ends_s = [w - loop for _, w, loop in singles]
    ends_m = pct([e / loop for e, (_, _, loop) in zip(ends_s, singles)])[0]
    print(f"single run: robot-host's SIL factor over {len(xs)} of these samples, one at a time: median "
          f"{x_med:.1f}x, worst {x_worst:.1f}x real time; its start and end (process minus loop): median "
          f"{pct(ends_s)[0]:.3f} s, {100 * ends_m:.0f} % of the loop")
    speed = None
    if len(rows) >= 2 and rows[0]["workers"] == 1:
        top = rows[-1]
        speed = top["samples_per_s"] / rows[0]["samples_per_s"]
        target = f" (target for 2: >= {SPEEDUP_TARGET_2}x: {'met' if speed >= SPEEDUP_TARGET_2 else 'NOT met'})" \
            if top["workers"] == 2 else ""
        print(f"speed-up: {top['workers']} workers {speed:.3f}x one worker{target}; CPU cores the samples got: "
              f"{rows[0]['cores_used']:.2f} with 1 worker, {top['cores_used']:.2f} with {top['workers']} (a core "
              f"busy with other work elsewhere on the machine is one the workers do not get); per core got: "
              f"{rows[0]['samples_per_s'] / rows[0]['cores_used']:.2f} and "
              f"{top['samples_per_s'] / top['cores_used']:.2f} samples/s "
              f"({(top['samples_per_s'] / top['cores_used']) / (rows[0]['samples_per_s'] / rows[0]['cores_used']):.2f}x)")
    bare = None
    if bare_tasks:
        n_bare = len(bare_tasks) * a.rounds
        bare = {"runs": n_bare, "one_at_a_time_per_s": n_bare / bare_wall[1], "two_at_once_per_s": n_bare / bare_wall[2]}
        bare["speedup"] = bare["two_at_once_per_s"] / bare["one_at_a_time_per_s"]
        share = f"; the campaign's 2-worker speed-up is {100 * speed / bare['speedup']:.0f} % of it" \
            if speed is not None and rows[-1]["workers"] == 2 else ""
        print(f"bound: robot-host alone (no Dask, no report), {n_bare} runs: one at a time "
              f"{bare['one_at_a_time_per_s']:.2f} runs/s, two at once {bare['two_at_once_per_s']:.2f} runs/s: "
              f"{bare['speedup']:.2f}x{share}")
    for row in rows:
        print(f"{row['workers']} worker(s): {row['plant_s_per_wall_s']:.1f} plant-s per wall-s = "
              f"{row['plant_s_per_wall_s'] / x_med:.2f} single runs' worth; per-sample overhead median "
              f"{100 * row['overhead_median']:.0f} % of the run (target <= {100 * OVERHEAD_TARGET:.0f} %: "
              f"{'met' if row['overhead_median'] <= OVERHEAD_TARGET else 'NOT met'}; reading the log and the "
              f"report: median {row['reduce_s_median']:.3f} s); with robot-host's own start and end: about "
              f"{100 * ((1 + row['overhead_median']) * (1 + ends_m) - 1):.0f} % of its loop")
    if a.json:
        a.json.write_text(json.dumps({"machine": machine(), "campaign": a.campaign, "rows": rows,
                                      "sil_factor": {"median": x_med, "worst": x_worst, "runs": xs},
                                      "robot_host_start_end_over_loop_median": ends_m,
                                      "speedup": speed, "bare_robot_host": bare}, indent=1) + "\n")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
