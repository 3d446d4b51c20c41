"""Random QP families for the oracle tests of build/bin/qp-solve, and the line format.

Every problem is min 1/2 x'Hx + f'x s.t. A x <= b, lb <= x <= ub, as numpy arrays; lb/ub
entries may be +-inf (written as JSON null).
"""
import json
import math
import subprocess

import numpy as np
import quadprog
from scipy.optimize import nnls

from conftest import BIN

QP_SOLVE = BIN / "qp-solve"


def to_line(H, f, A=None, b=None, lb=None, ub=None):
    d = {"H": np.asarray(H).tolist(), "f": np.asarray(f).tolist()}
    if A is not None:
        d["A"] = np.asarray(A).reshape(len(b), len(f)).tolist()
        d["b"] = np.asarray(b).tolist()
    for key, v in (("lb", lb), ("ub", ub)):
        if v is not None:
            d[key] = [None if math.isinf(x) else float(x) for x in v]
    return json.dumps(d)


def run_qp_solve(lines, *args):
    """Feeds lines to qp-solve; returns (parsed output lines, exit code, stderr)."""
    assert QP_SOLVE.exists(), f"{QP_SOLVE} is missing: run 'make build/bin/qp-solve'"
    p = subprocess.run([str(QP_SOLVE), *args], input="\n".join(lines) + "\n",
                       capture_output=True, text=True, timeout=120)
    return [json.loads(s) for s in p.stdout.splitlines()], p.returncode, p.stderr


def quadprog_solve(H, f, A, b, lb, ub):
    """x from quadprog, or None when it reports the constraints inconsistent."""
    n = len(f)
    rows, rhs = [-A], [-b]
    for j in range(n):
        if not math.isinf(ub[j]):
            e = np.zeros(n); e[j] = -1.0
            rows.append(e[None, :]); rhs.append([-ub[j]])
        if not math.isinf(lb[j]):
            e = np.zeros(n); e[j] = 1.0
            rows.append(e[None, :]); rhs.append([lb[j]])
    C = np.vstack(rows) if rows else np.zeros((0, n))
    bb = np.concatenate([np.ravel(r) for r in rhs]) if rhs else np.zeros(0)
    try:
        return quadprog.solve_qp(np.array(H, dtype=float), -np.asarray(f, dtype=float),
                                 C.T.copy(), bb, 0)[0]
    except ValueError as e:
        if "inconsistent" in str(e):
            return None
        raise


def kkt_residual(H, f, A, b, lb, ub, x, act_tol=1e-9):
    """Independent optimality check of x: max primal violation and the least stationarity
    residual |Hx + f + C'l| over multipliers l >= 0 of the constraints active at x (NNLS)."""
    H, f, A, b = (np.asarray(v, dtype=float) for v in (H, f, A, b))
    x = np.asarray(x, dtype=float)
    n = len(f)
    C = np.vstack([A.reshape(-1, n), np.eye(n), -np.eye(n)])
    d = np.concatenate([b, ub, -lb])
    viol = C @ x - d
    fin = np.isfinite(d)
    scale = np.maximum(1.0, np.abs(d[fin]))
    prim = float(np.max(np.append(viol[fin] / scale, 0.0)))
    active = fin & (np.abs(viol) <= act_tol * np.maximum(1.0, np.abs(np.where(fin, d, 0.0))))
    g = H @ x + f
    if active.any():
        _, res = nnls(C[active].T, -g)
    else:
        res = float(np.linalg.norm(g))
    return prim, res / max(1.0, float(np.linalg.norm(f)))


def random_pd(rng, n, cond=None):
    """Symmetric positive definite n x n; with cond, eigenvalues spread over cond."""
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    if cond is None:
        ev = rng.uniform(0.1, 10.0, n)
    else:
        ev = np.logspace(0, -math.log10(cond), n)
    H = (Q * ev) @ Q.T
    return 0.5 * (H + H.T)


def family(rng, kind):
    """One random problem of the named family; returns (H, f, A, b, lb, ub)."""
    n = int(rng.integers(1, 17))
    m = int(rng.integers(0, 65))
    H = random_pd(rng, n, cond=10.0 ** rng.uniform(0, 6) if kind == "illcond" else None)
    f = rng.standard_normal(n) * 3.0
    A = rng.standard_normal((m, n))
    x0 = rng.uniform(-0.5, 0.5, n)                      # a feasible point
    b = A @ x0 + rng.uniform(0.0, 1.0, m)
    lb = np.full(n, -np.inf)
    ub = np.full(n, np.inf)
    mask = rng.random(n) < 0.7
    lb[mask] = x0[mask] - rng.uniform(0.0, 1.0, mask.sum())
    mask = rng.random(n) < 0.7
    ub[mask] = x0[mask] + rng.uniform(0.0, 1.0, mask.sum())
    if kind == "redundant" and m >= 4:
        A[1] = A[0]; b[1] = b[0]                        # exact duplicate
        A[2] = 3.0 * A[0]; b[2] = 3.0 * b[0]            # scaled copy
        A[3] = A[0] + A[1] * 0.5; b[3] = b[0] * 1.5 + 0.1   # implied by rows 0, 1
    elif kind == "parallel" and m >= 3:
        eps = 10.0 ** rng.uniform(-9, -5)
        A[1] = A[0] + eps * rng.standard_normal(n)
        b[1] = b[0] + eps * rng.standard_normal()
        A[2] = -A[0] + eps * rng.standard_normal(n)     # nearly opposite: a thin slab
        b[2] = -(A[0] @ x0) + rng.uniform(1e-3, 1e-1)
    elif kind == "degenerate" and m >= 1:
        # many rows through one point on the far side from the unconstrained optimum
        xs = x0
        k = min(m, n + 3)
        A[:k] = rng.standard_normal((k, n))
        b[:k] = A[:k] @ xs
        f = H @ (xs + 2.0 * rng.standard_normal(n)) * -1.0
    elif kind == "scaled":
        # rows scaled over 8 decades, the objective over 4: violations must be compared
        # relative to the row norm, not absolutely
        sc = 10.0 ** rng.uniform(-4, 4, m)
        A = A * sc[:, None]
        b = b * sc
        s2 = 10.0 ** rng.uniform(-2, 2)
        H = H * s2
        f = f * s2
    elif kind == "eqbounds":
        j = rng.integers(0, n, size=max(1, n // 3))
        lb[j] = ub[j] = x0[j]
    elif kind == "infeasible":
        if m < 2 or rng.random() < 0.3:
            # a row against the bounds
            j = int(rng.integers(0, n))
            lb[j], ub[j] = -1.0, 1.0
            row = np.zeros(n); row[j] = 1.0
            A = np.vstack([A, row]) if m < 64 else np.vstack([A[:-1], row])
            b = np.append(b if m < 64 else b[:-1], -1.0 - rng.uniform(1e-3, 1.0))
        else:
            # two rows that cannot both hold: a'x <= c and -a'x <= -c - delta
            A[1] = -A[0]
            b[1] = -b[0] - rng.uniform(1e-3, 1.0)
    return H, f, A, b, lb, ub
