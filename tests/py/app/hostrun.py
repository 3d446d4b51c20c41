"""Run robot-host (SIL or via tools/hil-run) and read what it logged, for the system tests."""
import json
import pathlib
import subprocess

import lcm
import numpy as np
from cuffsafe import impedance_t, robot_state_t
from cufftools.silcmd import sil_argv

ROOT = pathlib.Path(__file__).resolve().parents[3]
ROBOT_HOST = ROOT / "build" / "bin" / "robot-host"
HIL_RUN = ROOT / "tools" / "hil-run"
REPORT = ROOT / "tools" / "report"
SCENARIOS = ROOT / "sim" / "scenarios"


def run_sil(log, scenario, *sets, duration=None, threads=None, timeout=300):
    """One SIL lockstep run writing an LCM log; returns the CompletedProcess."""
    cmd = sil_argv(ROBOT_HOST, SCENARIOS / f"{scenario}.ini", log=log, duration=duration, sets=sets,
                   threads=threads)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def run_hil(log, scenario, *sets, duration=None, logdir=None, timeout=1500):
    """Three cuff-node processes + robot-host on vcan0/vcan1, lockstep."""
    cmd = [str(HIL_RUN)] + (["--logdir", str(logdir)] if logdir else []) + [
        "--", "--scenario", str(SCENARIOS / f"{scenario}.ini"), "--quiet", "--log", str(log)]
    if duration:
        cmd += ["--duration", str(duration)]
    for s in sets:
        cmd += ["--set", s]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT)


def report(log):
    r = subprocess.run([str(REPORT), str(log)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def series(log):
    """utime-sorted arrays: t_s, q (N x 7), q_des, e_sum, k (N x 7), tank."""
    st, im = {}, {}
    for ev in lcm.EventLog(str(log), "r"):
        if ev.channel == "CUFF_ROBOT_STATE":
            m = robot_state_t.decode(ev.data)
            st[m.utime] = (list(m.q_rad), list(m.q_des_rad), m.e_sum_rad)
        elif ev.channel == "CUFF_IMPEDANCE":
            m = impedance_t.decode(ev.data)
            im[m.utime] = (list(m.k_nm_rad), m.tank_energy_j, m.tank_floor_j)
    ts = sorted(set(st) & set(im))
    return {
        "t_s": np.array(ts) * 1e-6,
        "q": np.array([st[t][0] for t in ts]),
        "q_des": np.array([st[t][1] for t in ts]),
        "e_sum": np.array([st[t][2] for t in ts]),
        "k": np.array([im[t][0] for t in ts]),
        "tank": np.array([im[t][1] for t in ts]),
        "tank_floor": im[ts[0]][2] if ts else None,
    }


def assert_approach_claims(rep, s):
    """The paper's approach behaviour (issue 6 item 5): soft before the obstacle, stepwise
    recovery as the tank allows, tank never below epsilon."""
    assert rep["stiffness_max_nm_per_rad"] == 1000.0
    assert rep["stiffness_min_nm_per_rad"] <= 30.0, rep["stiffness_min_nm_per_rad"]
    assert rep["peak_contact_force_n"] == 0.0, "approach must not touch the obstacle"
    assert rep["tank_energy_min_j"] >= rep["tank_energy_floor_j"] - 1e-12
    assert rep["refused_increases"] > 0, "recovery must be paced by the tank"
    k7 = s["k"][:, 6]
    i_min = int(np.argmin(k7))
    assert k7[i_min] <= 30.0
    # soft before the closest approach: the minimum stiffness is reached while still moving in
    assert s["t_s"][i_min] < 4.5
    # recovery to the stiff setting by the end, in steps (the stiffness holds, then rises)
    assert k7[-1] >= 990.0
    rise = np.diff(k7[i_min:])
    assert (rise > 0).any() and (np.abs(rise) < 1e-9).sum() > 10
