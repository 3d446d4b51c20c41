"""An independent numpy/scipy model of host/impedance (imp.h) and the line format of imp-step.

The oracle follows the documented behaviour (docs/impedance.md), not the C code: the damping
comes from scipy's generalised symmetric eigensolver instead of Cholesky + Jacobi, the stiffness
map is written from its formula, and the tank is a plain ledger.
"""
import json
import math
import subprocess

import numpy as np
import scipy.linalg

from conftest import BIN

IMP_STEP = BIN / "imp-step"
NJ = 7

DEFAULTS = dict(mode="variable", k_high=1000.0, k_low=25.0, d_far=0.30, d_near=0.15,
                k_rise=1000.0, k_fall=200000.0, zeta=0.7, damping="modal",
                armature=[0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05], tank_on=True,
                t_max=0.2, t_min=0.002, t_init=0.2, refund=True)


def run_imp_step(lines):
    """Feeds lines to imp-step; returns (parsed output lines, exit code, stderr)."""
    assert IMP_STEP.exists(), f"{IMP_STEP} is missing: run 'make build/bin/imp-step'"
    p = subprocess.run([str(IMP_STEP)], input="\n".join(lines) + "\n", capture_output=True,
                       text=True, timeout=120)
    return [json.loads(s) for s in p.stdout.splitlines()], p.returncode, p.stderr


def step_json(q, qd, q_des, qd_des, g, M, dist, dt_us=1000, mode=None):
    d = {"q": list(map(float, q)), "qd": list(map(float, qd)), "q_des": list(map(float, q_des)),
         "qd_des": list(map(float, qd_des)), "g": list(map(float, g)),
         "M": np.asarray(M, dtype=float).tolist(),
         "dist": [None if math.isinf(x) else float(x) for x in dist], "dt_us": int(dt_us)}
    if mode is not None:
        d["mode"] = mode
    return d


def kmap(s, d):
    u = min(max((d - s["d_near"]) / (s["d_far"] - s["d_near"]), 0.0), 1.0)
    return s["k_low"] + (s["k_high"] - s["k_low"]) * (3 * u * u - 2 * u ** 3)


def damping(s, k, M):
    M = M + np.diag(s["armature"])     # links + reflected rotor inertia
    if s["damping"] == "diag":
        return np.diag(2 * s["zeta"] * np.sqrt(k * np.diag(M)))
    lam, phi = scipy.linalg.eigh(np.diag(k), M)   # phi^T M phi = I, phi^T K phi = diag(lam)
    lam = np.clip(lam, 0.0, None)
    return M @ phi @ np.diag(2 * s["zeta"] * np.sqrt(lam)) @ phi.T @ M


class Oracle:
    def __init__(self, **over):
        self.s = dict(DEFAULTS, **over)
        self.mode = self.s["mode"]
        k0 = self.s["k_low"] if self.mode == "constant_low" else self.s["k_high"]
        self.k = np.full(NJ, k0)
        self.T = self.s["t_init"]

    def step(self, st):
        s = self.s
        if "mode" in st:
            self.mode = st["mode"]
        q, qd = np.array(st["q"]), np.array(st["qd"])
        qe, qde = np.array(st["q_des"]) - q, np.array(st["qd_des"]) - qd
        M, g = np.array(st["M"]), np.array(st["g"])
        dt = st["dt_us"] * 1e-6
        dist = np.array([math.inf if x is None else x for x in st["dist"]])
        djoint = np.array([dist[i:].min() for i in range(NJ)])
        if self.mode == "variable":
            target = np.array([kmap(s, d) for d in djoint])
        else:
            target = np.full(NJ, s["k_low"] if self.mode == "constant_low" else s["k_high"])
        knew = self.k + np.clip(target - self.k, -s["k_fall"] * dt, s["k_rise"] * dt)
        refused = 0
        for i in range(NJ):                       # decreases: free, refunded up to t_max
            if knew[i] < self.k[i]:
                e = 0.5 * qe[i] ** 2 * (self.k[i] - knew[i])
                if s["tank_on"] and s["refund"]:
                    self.T = min(self.T + e, s["t_max"])
                self.k[i] = knew[i]
        for i in range(NJ):                       # increases: paid, or held
            if knew[i] > self.k[i]:
                c = 0.5 * qe[i] ** 2 * (knew[i] - self.k[i])
                if s["tank_on"] and self.T - c < s["t_min"]:
                    refused |= 1 << i
                    continue
                if s["tank_on"]:
                    self.T -= c
                self.k[i] = knew[i]
        D = damping(s, self.k, M)
        if s["tank_on"]:
            self.T = min(self.T + max(qde @ D @ qde, 0.0) * dt, s["t_max"])
        tau = g + self.k * qe + D @ qde
        return dict(tau=tau, k=self.k.copy(), k_target=target, d=D, tank=self.T, refused=refused)
