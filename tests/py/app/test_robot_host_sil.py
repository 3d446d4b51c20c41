"""robot-host in SIL lockstep: the paper's claims measured, determinism, and bad input."""
import os
import re
import signal
import subprocess
import time

import lcm
import numpy as np
import pytest
from cuffsafe import cycle_t, event_t, robot_state_t, run_t, world_stats_t

from cufftools.silcmd import sil_argv
from hostrun import ROBOT_HOST, ROOT, SCENARIOS, assert_approach_claims, report, run_sil, series


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("sil")
    out = {}
    for scen in ("approach", "free_motion", "impact"):
        for mode in ("variable", "constant_high", "constant_low"):
            log = d / f"{scen}-{mode}.lcmlog"
            r = run_sil(log, scen, f"impedance.mode={mode}")
            assert r.returncode == 0, r.stderr
            out[scen, mode] = log
    return out


def test_approach_soft_before_obstacle_and_stepwise_recovery(runs):
    log = runs["approach", "variable"]
    assert_approach_claims(report(log), series(log))


def test_free_motion_accuracy_variable_as_stiff_as_high(runs):
    e = {m: report(runs["free_motion", m])["e_sum_rms_free_rad"] for m in ("variable", "constant_high", "constant_low")}
    assert e["variable"] <= 1.10 * e["constant_high"], e
    assert 2.0 * e["variable"] <= e["constant_low"], e


def test_impact_variable_peak_force_at_most_0_7_of_constant_high(runs):
    f_var = report(runs["impact", "variable"])["peak_contact_force_n"]
    f_high = report(runs["impact", "constant_high"])["peak_contact_force_n"]
    assert f_high > 0.0, "impact scenario must make contact"
    assert f_var <= 0.7 * f_high, (f_var, f_high)


def test_tank_never_below_epsilon(runs):
    for key, log in runs.items():
        rep = report(log)
        assert rep["tank_energy_min_j"] >= rep["tank_energy_floor_j"] - 1e-12, key


def test_same_seed_same_run_bit_for_bit(tmp_path):
    a, b = tmp_path / "a.lcmlog", tmp_path / "b.lcmlog"
    for log in (a, b):
        assert run_sil(log, "moving_obstacle", duration=3).returncode == 0
    sa, sb = series(a), series(b)
    assert len(sa["t_s"]) == 3000
    assert np.array_equal(sa["q"], sb["q"]) and np.array_equal(sa["k"], sb["k"])


def test_different_seed_differs(tmp_path):
    a, b = tmp_path / "a.lcmlog", tmp_path / "b.lcmlog"
    assert run_sil(a, "approach", "scenario.seed=1", duration=3).returncode == 0
    assert run_sil(b, "approach", "scenario.seed=2", duration=3).returncode == 0
    assert not np.array_equal(series(a)["q"], series(b)["q"])


@pytest.mark.parametrize("args,needle", [
    ([], "--scenario FILE is required"),
    (["--scenario", "x.ini", "--bogus"], "unknown or incomplete option '--bogus'"),
    (["--scenario", "x.ini", "--sil", "--bus", "vcan0"], "takes no --bus/--stim"),
    (["--scenario", "x.ini", "--bus", "vcan0"], "needs both --bus IF and --stim IF"),
    (["--scenario", "x.ini", "--lockstep", "--realtime"], "exclude each other"),
    (["--scenario", "x.ini", "--duration", "-3"], "--duration wants seconds"),
    (["--scenario", "x.ini", "stray"], "unexpected argument 'stray'"),
    (["--scenario", "x.ini", "--realtime", "--spin-us", "1000"], "--spin-us wants 0..999"),
    (["--scenario", "x.ini", "--realtime", "--spin-us", "20x"], "--spin-us wants 0..999"),
    (["--scenario", "x.ini", "--spin-us", "100"], "--spin-us needs --realtime"),
    (["--scenario", "x.ini", "--realtime", "--rt-cpu", "4096"], "--rt-cpu wants -1 (no pinning) or a CPU"),
    (["--scenario", "x.ini", "--rt-cpu", "-1"], "--rt-cpu needs --realtime"),
    (["--scenario", "x.ini", "--threads", "3"], "--threads wants 1 (the plant on the control thread) or 2"),
    (["--scenario", "x.ini", "--threads", "2x"], "--threads wants 1"),
    (["--scenario", "x.ini", "--realtime", "--threads", "2"], "--threads 2 needs --sil --lockstep"),
    (["--scenario", "x.ini", "--bus", "vcan0", "--stim", "vcan1", "--threads", "2"], "--threads 2 needs --sil"),
    (["--scenario", "x.ini", "--lcm", "memq://", "--log", "x.lcmlog"], "--lcm and --log exclude each other"),
    (["--scenario", "x.ini", "--log", ""], "--log wants a file path"),
])
def test_bad_command_line_exits_2_with_reason(args, needle):
    r = subprocess.run([str(ROBOT_HOST)] + args, capture_output=True, text=True, timeout=30)
    assert r.returncode == 2
    assert needle in r.stderr


def _long_run_under_way(log, threads):
    """robot-host running approach for 120 plant seconds (which take seconds) with --threads
    threads, returned once its cycles reach the log: the run is under way."""
    p = subprocess.Popen([str(ROBOT_HOST), "--sil", "--lockstep", "--quiet", "--threads", str(threads), "--scenario",
                          str(SCENARIOS / "approach.ini"), "--duration", "120", "--log", str(log)],
                         stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while not (log.exists() and log.stat().st_size > 200_000) and p.poll() is None and time.monotonic() - t0 < 60:
        time.sleep(0.01)
    return p


@pytest.mark.parametrize("signum,threads", [(signal.SIGINT, 1), (signal.SIGTERM, 1), (signal.SIGINT, 2)],
                         ids=["SIGINT", "SIGTERM", "SIGINT-2-threads"])
def test_a_signal_stops_the_run_unfinished(tmp_path, signum, threads):
    """A run a signal stops ends its log where it stopped, its last run record says finished:
    false (so a campaign worker or a report does not take it for the whole run), and robot-host
    exits 128 + the signal."""
    log = tmp_path / "stopped.lcmlog"
    p = _long_run_under_way(log, threads)
    p.send_signal(signum)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 128 + signum, err
    assert f"stopped by {signal.Signals(signum).name} at t = " in err and "finished: false" in err
    runs = [run_t.decode(ev.data) for ev in lcm.EventLog(str(log), "r") if ev.channel == "CUFF_RUN"]
    events = [event_t.decode(ev.data).kind for ev in lcm.EventLog(str(log), "r") if ev.channel == "CUFF_EVENT"]
    assert [r.finished for r in runs] == [False, False]
    assert 0 < runs[-1].utime < 120_000_000
    assert events[-1] == "run_stopped"
    assert report(log)["run"]["finished"] is False
    # the world's counts are the stopped run's: a step per cycle it ran, stamped where it stopped
    ws = [world_stats_t.decode(ev.data) for ev in lcm.EventLog(str(log), "r") if ev.channel == "CUFF_WORLD_STATS"]
    assert len(ws) == 1 and ws[0].utime == runs[-1].utime and ws[0].steps == runs[-1].utime // 1000


def test_realtime_spin_pacing_named_and_no_cycle_before_its_slot(tmp_path):
    """--spin-us: the summary names the pacing, and no cycle starts before its slot (the spin ends
    at the slot's start; how close to it is the benchmark's business: tools/bench-rt)."""
    log = tmp_path / "rt.lcmlog"
    r = subprocess.run([str(ROBOT_HOST), "--sil", "--realtime", "--spin-us", "200", "--duration", "0.3", "--scenario",
                        str(SCENARIOS / "approach.ini"), "--lcm", f"file://{log}?mode=w"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "clock_nanosleep to 200 us before each slot, then spin" in r.stderr
    jitter = [cycle_t.decode(ev.data).jitter_us for ev in lcm.EventLog(str(log), "r") if ev.channel == "CUFF_CYCLE"]
    assert len(jitter) == 300 and min(jitter) >= 0.0


def test_summary_splits_the_cycle_work_into_its_four_phases(tmp_path):
    """The summary's "cycle work" line (what tools/bench-sil reads): four phases, each measured
    (> 0), together nearly all of the run's wall time (the rest: the loop's bookkeeping, the
    start and the final telemetry flush), the plant the largest on the contact-rich impact."""
    r = subprocess.run([str(ROBOT_HOST), "--sil", "--lockstep", "--duration", "2", "--scenario",
                        str(SCENARIOS / "impact.ini"), "--lcm", f"file://{tmp_path / 'w.lcmlog'}?mode=w"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    wall_s = float(re.search(r"s plant time in ([0-9.]+) s wall time", r.stderr).group(1))
    work = next(ln for ln in r.stderr.splitlines() if "cycle work" in ln)
    total = float(re.search(r"cycle work +([0-9.]+) us per cycle", work).group(1))
    phases = {k: float(v) for k, v in re.findall(r"(nodes and bus|controller|plant|telemetry) ([0-9.]+) us", work)}
    assert set(phases) == {"nodes and bus", "controller", "plant", "telemetry"}, work
    assert all(v > 0 for v in phases.values()), work
    assert abs(sum(phases.values()) - total) < 0.05, work
    # the summary prints the wall time to the millisecond (%.3f): the phases' sum (within the
    # loop, which the wall time covers) may exceed the printed figure by up to half of that
    assert 0.6 * wall_s <= total * 2000 * 1e-6 <= wall_s + 0.5e-3, (work, wall_s)
    assert max(phases, key=phases.get) == "plant", work


def test_log_option_writes_the_file_urls_log(tmp_path):
    """--log PATH (LCM's log writer, no provider) writes the log --lcm file://PATH?mode=w writes:
    the same events in the same order, the same bytes in every message but the cycle-timing
    one's wall-clock figures (CUFF_CYCLE, CUFF_QP's solve times, the events' mono_us)."""
    a, b = tmp_path / "url.lcmlog", tmp_path / "direct.lcmlog"
    base = [str(ROBOT_HOST), "--sil", "--lockstep", "--quiet", "--duration", "1", "--scenario",
            str(SCENARIOS / "impact.ini")]
    assert subprocess.run(base + ["--lcm", f"file://{a}?mode=w"], capture_output=True, timeout=60).returncode == 0
    r = subprocess.run(base + ["--log", str(b)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    ea = [(e.eventnum, e.channel, e.data) for e in lcm.EventLog(str(a), "r")]
    eb = [(e.eventnum, e.channel, e.data) for e in lcm.EventLog(str(b), "r")]
    assert len(ea) == len(eb) > 1000
    assert [e[:2] for e in ea] == [e[:2] for e in eb]
    timed = {"CUFF_CYCLE", "CUFF_QP", "CUFF_EVENT", "CUFF_RUN"}
    same = [x[2] == y[2] for x, y in zip(ea, eb) if x[1] not in timed]
    assert len(same) > 1000 and all(same)


def test_log_into_a_missing_folder_is_named(tmp_path):
    p = tmp_path / "no-such-dir" / "x.lcmlog"
    r = subprocess.run([str(ROBOT_HOST), "--sil", "--duration", "0.1", "--scenario", str(SCENARIOS / "approach.ini"),
                        "--log", str(p)], capture_output=True, text=True, timeout=30)
    assert r.returncode == 1 and str(p) in r.stderr and "No such file or directory" in r.stderr


def test_lockstep_run_whose_log_cannot_be_written_fails():
    """A full disk (/dev/full: every write ENOSPC) under a lockstep run's --log: the loop runs to
    the end, but the log is incomplete, so the run exits 1 naming the file and the errno, even
    with --quiet: a campaign must not reduce such a log as if it were the run. (LCM's file
    provider, --lcm file://, does not report a failed write: docs/telemetry.md.)"""
    r = subprocess.run([str(ROBOT_HOST), "--sil", "--lockstep", "--quiet", "--duration", "0.3", "--scenario",
                        str(SCENARIOS / "approach.ini"), "--log", "/dev/full"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 1, r.stderr
    assert "the run's telemetry is incomplete" in r.stderr, r.stderr
    assert "to /dev/full (No space left on device)" in r.stderr, r.stderr


def test_a_run_the_simulator_warned_in_fails(tmp_path):
    """A model with room for 8 constraint rows (7 are the joints' friction loss): from impact's
    first contact MuJoCo drops constraints, warning every step. The run is not a result: exit 1
    naming the first warning and its time, an event in the log saying so, the first warning on
    stderr once (not every step), and no MUJOCO_LOG.TXT left in the working directory (MuJoCo's
    default warning handler appends there)."""
    model = tmp_path / "small.xml"
    model.write_text((ROOT / "build/gen/sim/iiwa7_cuffs.xml").read_text().replace('njmax="500"', 'njmax="8"'))
    log = tmp_path / "w.lcmlog"
    r = subprocess.run([str(ROBOT_HOST), "--sil", "--lockstep", "--quiet", "--scenario", str(SCENARIOS / "impact.ini"),
                        "--model", str(model), "--log", str(log)], capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    m = re.search(r"the simulation is not valid: (\d+) simulator warnings, the first at t = ([0-9.]+) s: "
                  r"Pre-allocated constraint buffer is full", r.stderr)
    assert m and int(m.group(1)) > 100 and 1.0 < float(m.group(2)) < 8.0, r.stderr
    assert r.stderr.count("MuJoCo warning:") == 1, r.stderr
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    events = [event_t.decode(e.data) for e in lcm.EventLog(str(log), "r") if e.channel == "CUFF_EVENT"]
    warned = [e for e in events if e.kind == "physics_warning"]
    assert len(warned) == 1 and "constraint buffer is full" in warned[0].detail
    assert "constraint buffer is full" in report(log)["run"]["physics_warning"]   # tools/report says so
    assert report(log)["world"]["physics_warnings"] == int(m.group(1))          # and counts them
    # the shipped model: no warning, exit 0
    r = subprocess.run([str(ROBOT_HOST), "--sil", "--lockstep", "--quiet", "--scenario", str(SCENARIOS / "impact.ini"),
                        "--log", str(log)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "warning" not in r.stderr, r.stderr
    assert report(log)["run"]["physics_warning"] is None
    assert not [e for e in lcm.EventLog(str(log), "r") if e.channel == "CUFF_EVENT"
                and event_t.decode(e.data).kind == "physics_warning"]


def _threads(pid):
    """{thread name: [scheduling policy, ...]} of process pid's threads."""
    out = {}
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            name = open(f"/proc/{pid}/task/{tid}/comm").read().strip()
            out.setdefault(name, []).append(os.sched_getscheduler(int(tid)))
        except (FileNotFoundError, ProcessLookupError):   # a thread that ended meanwhile
            pass
    return out


@pytest.mark.parametrize("threads", [1, 2])
def test_threads_named_and_the_writer_in_the_background_with_two(tmp_path, threads):
    """robot-host's threads carry their names (top -H, perf). With --threads 2 the control and
    plant threads keep both CPUs busy and the telemetry writer runs SCHED_IDLE, in the gaps;
    with one thread, where a CPU is left to it, at normal priority."""
    p = _long_run_under_way(tmp_path / "t.lcmlog", threads)
    try:
        seen = _threads(p.pid)
    finally:
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert seen["telem-writer"] == [os.SCHED_IDLE if threads == 2 else os.SCHED_OTHER], seen
    assert seen.get("plant-thread") == ([os.SCHED_OTHER] if threads == 2 else None), seen
    assert seen["robot-host"] == [os.SCHED_OTHER], seen   # the control thread
    assert "warning" not in err, err


# the iiwa 7 R800's joint torque limits (../shared/robot/iiwa7.md), A1..A7, Nm
TAU_MAX_NM = np.array([176.0, 176.0, 110.0, 110.0, 110.0, 40.0, 40.0])


def test_torque_saturations_reach_the_log_and_the_report(tmp_path):
    """A command past a joint's torque limit is clipped by the world, which counts it; the log's
    tau_cmd_nm is the command before the clip. clamp_hand made stiff (1e5 Nm/rad, constant, PFL
    off) presses its clamped hand until the wrist joints saturate: the run's world_stats_t, the
    report's world keys and robot-host's summary give the same counts per joint, each the
    number of cycles whose logged command exceeds that joint's limit."""
    log = tmp_path / "stiff.lcmlog"
    sets = ("controller.k_max_nm_rad=100000", "impedance.mode=constant_high", "controller.pfl=off")
    r = subprocess.run(sil_argv(ROBOT_HOST, SCENARIOS / "clamp_hand.ini", log=log, sets=sets, quiet=False),
                       capture_output=True, text=True, timeout=120)   # not quiet: the summary too
    assert r.returncode == 0, r.stderr
    tau = np.array([robot_state_t.decode(ev.data).tau_cmd_nm for ev in lcm.EventLog(str(log), "r")
                    if ev.channel == "CUFF_ROBOT_STATE"])
    over = [int(n) for n in (np.abs(tau) > TAU_MAX_NM).sum(axis=0)]
    w = report(log)["world"]
    assert w["torque_saturations_per_joint"] == over
    assert w["torque_saturations"] == sum(over) > 1000
    assert over[5] > 0 and over[6] > 0   # the 40 Nm wrist joints
    assert w["steps"] == len(tau) == 8000 and w["bad_commands"] == 0 and w["physics_warnings"] == 0
    m = re.search(r"plant: (\d+) steps, (\d+) torque saturations", r.stderr)
    assert m and int(m.group(1)) == 8000 and int(m.group(2)) == sum(over), r.stderr
    # the scenario as shipped stays inside every limit
    r = run_sil(log, "clamp_hand")
    assert r.returncode == 0, r.stderr
    assert report(log)["world"]["torque_saturations_per_joint"] == [0] * 7


def test_realtime_run_counts_telemetry_it_could_not_write():
    """--realtime drops what it cannot write by design (the cycle must not wait): counted in the
    summary, exit 0."""
    r = subprocess.run([str(ROBOT_HOST), "--sil", "--realtime", "--duration", "0.2", "--scenario",
                        str(SCENARIOS / "approach.ini"), "--log", "/dev/full"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    n = int(re.search(r"telemetry failures (\d+)", r.stderr).group(1))
    assert n > 0 and "incomplete" not in r.stderr


def test_missing_scenario_file_named():
    r = subprocess.run([str(ROBOT_HOST), "--scenario", "/nonexistent/s.ini"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "/nonexistent/s.ini" in r.stderr


def test_bad_scenario_line_named(tmp_path):
    p = tmp_path / "bad.ini"
    p.write_text((SCENARIOS / "approach.ini").read_text().replace("duration_s = 10", "duration_s = ten"))
    r = subprocess.run([str(ROBOT_HOST), "--scenario", str(p)], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2
    assert f"{p}:7:" in r.stderr and "ten" in r.stderr   # file, line and reason


def test_bad_set_key_named():
    r = subprocess.run([str(ROBOT_HOST), "--scenario", str(SCENARIOS / "approach.ini"), "--set", "impedance.mode=wobbly"],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "wobbly" in r.stderr


def test_hil_without_socketcan_or_interface_is_a_clear_error():
    r = subprocess.run([str(ROBOT_HOST), "--scenario", str(SCENARIOS / "approach.ini"), "--bus", "nosuchcan0",
                        "--stim", "nosuchcan1"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 1
    assert "nosuchcan0" in r.stderr or "SocketCAN" in r.stderr
