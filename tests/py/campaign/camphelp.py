"""Helpers of the campaign tests: a small campaign file, a robot-host wrapper that logs each
invocation (and can crash or hang on cue), tools/campaign as a process, the per-sample table."""
import json
import os
import pathlib
import re
import stat
import subprocess
import sys
import time

from cufftools.campaign_summary import read_table

ROOT = pathlib.Path(__file__).resolve().parents[3]
CAMPAIGN = ROOT / "tools" / "campaign"
ROBOT_HOST = ROOT / "build" / "bin" / "robot-host"

# a few dozen short samples: approach, 1.5 plant seconds (the tool starts moving at 1 s)
SMALL = """
[campaign]
scenario = "sim/scenarios/approach.ini"
samples = {samples}
seed = 5
duration_s = 1.5
timeout_s = {timeout_s}

[vary."robot.payload_mass_kg"]
dist = "uniform"
low = 0.0
high = 1.0
decimals = 3

[vary."impedance.mode"]
dist = "choice"
values = ["constant_high", "constant_low"]
{extra}
[report]
metrics = ["e_sum_max_rad", "tank_energy_min_j", "stiffness_min_nm_per_rad", "min_distance_m", "task_error.max_m"]
scatter = ["e_sum_max_rad", "task_error.max_m"]

[criteria]
accurate = "e_sum_max_rad < 0.05"
tank_floor = "tank_energy_min_j >= tank_energy_floor_j"
"""

# Columns that must be equal between two runs of one campaign (the lockstep runs are
# deterministic); wall times, the cache flag, the command (robot-host's path) may differ.
RESULT_COLUMNS = re.compile(r"^(sample|scenario|draw:.*|metric:.*|pass:.*|pass|status|exit_status|plant_s)$")


def small_campaign(d, samples=24, timeout_s=60, extra=""):
    p = pathlib.Path(d) / "small.toml"
    p.write_text(SMALL.format(samples=samples, timeout_s=timeout_s, extra=extra))
    return p


def wrapper(d, crash_on=None, hang_on=None, delay_s=0.0, gate=None, cut_on=None, interrupt_on=None,
            preflight_delay_s=0.0):
    """A robot-host stand-in: logs 'start PPID ARGS' and 'end PPID STATUS ARGS' lines to
    d/calls (PPID: the process that ran it, a Dask worker), then runs the real robot-host,
    except that a full run (not the preflight's) whose arguments contain crash_on kills itself
    with SIGSEGV, one containing hang_on sleeps for ten minutes, with gate every full run
    waits (at most two minutes) until the file gate exists, one containing cut_on has its
    log (the last argument) cut to its first half of events after the run, exiting 0 (a log
    that stops early, cleanly between two events, as on a disk that filled), and while the
    file d/interrupt exists one containing interrupt_on runs for 60 plant seconds and has its
    robot-host sent SIGTERM 0.2 s in (as a service manager stopping the worker's machine
    would; SIGINT, as from a Ctrl-C, is ignored by a job a script starts in the background),
    exiting with robot-host's status; with preflight_delay_s each preflight run first sleeps
    that long."""
    d = pathlib.Path(d)
    calls = d / "calls"
    body = ["#!/bin/sh", f'echo "start $PPID $*" >> "{calls}"',
            'case "$*" in *campaign-preflight-*) full=0 ;; *) full=1 ;; esac']
    if crash_on:
        body.append(f'if [ $full = 1 ]; then case "$*" in *"{crash_on}"*) kill -SEGV $$ ;; esac; fi')
    if hang_on:
        body.append(f'if [ $full = 1 ]; then case "$*" in *"{hang_on}"*) sleep 600 ;; esac; fi')
    if delay_s:
        body.append(f"[ $full = 1 ] && sleep {delay_s}")
    if preflight_delay_s:
        body.append(f"[ $full = 0 ] && sleep {preflight_delay_s}")
    if gate:
        body.append(f'n=0; while [ $full = 1 ] && [ ! -e "{gate}" ] && [ $n -lt 1200 ]; do sleep 0.1; n=$((n+1)); done')
    if interrupt_on:
        body.append(f'if [ -e "{d / "interrupt"}" ]; then case "$full $*" in "1 "*"{interrupt_on}"*) '
                    f'"{ROBOT_HOST}" "$@" --duration 60 & pid=$!; sleep 0.2; kill -TERM $pid; wait $pid; rc=$?; '
                    f'echo "end $PPID $rc $*" >> "{calls}"; exit $rc ;; esac; fi')
    body += [f'"{ROBOT_HOST}" "$@"', "rc=$?"]
    if cut_on:
        cut = ("import lcm, sys; p = sys.argv[1]; ev = list(lcm.EventLog(p, 'r')); "
               "out = lcm.EventLog(p + '.cut', 'w', overwrite=True); "
               "[out.write_event(e.timestamp, e.channel, e.data) for e in ev[:len(ev) // 2]]; out.close()")
        body.append(f'if [ $full = 1 ]; then case "$*" in *"{cut_on}"*) for a; do log=$a; done; '
                    f'"{sys.executable}" -c "{cut}" "$log" && mv "$log.cut" "$log" ;; esac; fi')
    body += [f'echo "end $PPID $rc $*" >> "{calls}"', "exit $rc"]
    p = d / "robot-host-wrapper"
    p.write_text("\n".join(body) + "\n")
    p.chmod(p.stat().st_mode | stat.S_IXUSR)
    return p


def calls(d, kind="start"):
    """The full runs (not the preflight's) the wrapper logged: [(ppid, sample id)]."""
    f = pathlib.Path(d) / "calls"
    if not f.exists():
        return []
    out = []
    for line in f.read_text().splitlines():
        parts = line.split(" ")
        if parts[0] != kind or "campaign-preflight-" in line:
            continue
        m = re.search(r"campaign-(\d+)-(\d+)-", line)   # the sample's folder: campaign-PID-SAMPLE-
        assert int(m.group(1)) == int(parts[1]), line   # named for the worker that ran it
        out.append((int(parts[1]), int(m.group(2))))
    return out


def run_args(camp, out, *extra, robot_host=None):
    args = [sys.executable, str(CAMPAIGN), "run", str(camp), "--out", str(out), "--no-progress"]
    if robot_host:
        args += ["--robot-host", str(robot_host)]
    return args + [str(x) for x in extra]


def run(camp, out, *extra, robot_host=None, timeout=300):
    return subprocess.run(run_args(camp, out, *extra, robot_host=robot_host), capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


def rows(out):
    return sorted(read_table(pathlib.Path(out) / "samples.parquet"), key=lambda r: r["sample"])


def results(out):
    return [{k: v for k, v in r.items() if RESULT_COLUMNS.match(k)} for r in rows(out)]


def summary(out):
    return json.loads((pathlib.Path(out) / "summary.json").read_text())


def wait_for(pred, timeout_s, what):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        if pred():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")


def kill_group(p, sig):
    try:
        os.killpg(p.pid, sig)
    except ProcessLookupError:
        pass
