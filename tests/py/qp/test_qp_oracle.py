"""qp-solve against quadprog (to 1e-6 relative) and osqp on thousands of random problems:
generic, ill-conditioned, badly scaled, redundant, nearly parallel, degenerate, pinned by
equal bounds, and
infeasible (conflicting rows, rows against bounds), cold and warm started."""
import math

import numpy as np
import osqp
import pytest
import scipy.sparse as sp

from qp_gen import family, kkt_residual, quadprog_solve, run_qp_solve, to_line

FAMILIES = {"generic": 800, "illcond": 300, "redundant": 400, "parallel": 400,
            "degenerate": 400, "eqbounds": 300, "infeasible": 400, "scaled": 300}


def rel_err(x, ref):
    return np.linalg.norm(np.asarray(x) - ref) / max(1.0, np.linalg.norm(ref))


@pytest.mark.parametrize("kind", sorted(FAMILIES))
def test_against_quadprog(kind):
    rng = np.random.default_rng(sorted(FAMILIES).index(kind) + 100)
    probs = [family(rng, kind) for _ in range(FAMILIES[kind])]
    out, rc, err = run_qp_solve([to_line(*p) for p in probs])
    assert rc == 0, err
    assert len(out) == len(probs)
    n_opt = n_inf = n_qp_fail = 0
    for i, (p, r) in enumerate(zip(probs, out)):
        ref = quadprog_solve(*p)
        if ref is None and kind != "infeasible":
            # Feasible by construction (x0), yet quadprog gave up: its degeneracy handling
            # fails on some problems with many rows through one point. Then the oracle is
            # the KKT conditions themselves.
            assert r["status"] == "optimal", f"{kind} #{i}: {r}"
            prim, stat = kkt_residual(*p, r["x"])
            assert prim <= 1e-9 and stat <= 1e-8, f"{kind} #{i}: KKT residuals {prim:.3g} {stat:.3g}"
            n_qp_fail += 1
            n_opt += 1
            continue
        if ref is None:
            assert r["status"] == "infeasible", f"{kind} #{i}: quadprog says inconsistent, we say {r}"
            n_inf += 1
            continue
        assert r["status"] == "optimal", f"{kind} #{i}: {r['status']}, quadprog found {ref}"
        e = rel_err(r["x"], ref)
        assert e <= 1e-6, f"{kind} #{i}: relative difference {e:.3g} from quadprog"
        n_opt += 1
    assert n_qp_fail <= 0.02 * len(probs), f"quadprog failed on {n_qp_fail}"
    if kind == "infeasible":
        assert n_inf == len(probs)      # each one is infeasible by construction
    else:
        assert n_opt == len(probs)      # each one has a feasible point x0 by construction


def test_warm_sequences_against_quadprog():
    """Slowly drifting problems solved with --warm, as the controller does."""
    rng = np.random.default_rng(7)
    lines, refs = [], []
    for _ in range(20):
        H, f, A, b, lb, ub = family(rng, "generic")
        for t in range(50):
            ft = f + 0.5 * np.sin(0.1 * t + np.arange(len(f)))
            bt = b + 0.05 * np.cos(0.07 * t + np.arange(len(b)))
            lines.append(to_line(H, ft, A, bt, lb, ub))
            refs.append(quadprog_solve(H, ft, A, bt, lb, ub))
    warm, rc, err = run_qp_solve(lines, "--warm")
    cold, rc2, _ = run_qp_solve(lines)
    assert rc == 0 and rc2 == 0, err
    n_opt = 0
    for r, c, ref in zip(warm, cold, refs):
        assert r["status"] == c["status"] == ("infeasible" if ref is None else "optimal")
        if ref is not None:
            assert rel_err(r["x"], ref) <= 1e-6
            n_opt += 1
    assert n_opt > 0.8 * len(lines)
    it_w = sum(r["iterations"] for r in warm)
    it_c = sum(r["iterations"] for r in cold)
    assert it_w < 0.5 * it_c, (it_w, it_c)


def osqp_solve(H, f, A, b, lb, ub):
    n = len(f)
    C = sp.csc_matrix(np.vstack([A, np.eye(n)]))
    lo = np.concatenate([np.full(len(b), -np.inf), lb])
    hi = np.concatenate([b, ub])
    s = osqp.OSQP()
    s.setup(sp.csc_matrix(np.triu(H)), f, C, lo, hi, eps_abs=1e-10, eps_rel=1e-10,
            eps_prim_inf=1e-7, polishing=True, max_iter=200000, verbose=False)
    res = s.solve(raise_error=False)
    return res.info.status, res.x


@pytest.mark.parametrize("kind", ["generic", "redundant", "infeasible"])
def test_against_osqp(kind):
    rng = np.random.default_rng(11 + ["generic", "redundant", "infeasible"].index(kind))
    probs = [family(rng, kind) for _ in range(200)]
    out, _, _ = run_qp_solve([to_line(*p) for p in probs])
    agree = 0
    for p, r in zip(probs, out):
        status, x = osqp_solve(*p)
        if kind == "infeasible":
            assert r["status"] == "infeasible"
            agree += status == "primal infeasible"
        else:
            assert r["status"] == "optimal"
            if status == "solved":
                assert rel_err(r["x"], x) <= 1e-4
                agree += 1
    # osqp is a first-order method: it must agree on the great majority, not on every one
    assert agree >= 0.9 * len(probs), agree


def test_max_iter_reported():
    rng = np.random.default_rng(3)
    n = 12
    H = np.eye(n)
    f = -10.0 * np.ones(n)
    line = to_line(H, f, lb=-np.ones(n), ub=np.ones(n))
    out, rc, _ = run_qp_solve([line], "--max-iter", "5")
    assert rc == 0 and out[0]["status"] == "max_iter" and out[0]["iterations"] == 5
    out, _, _ = run_qp_solve([line])
    assert out[0]["status"] == "optimal" and out[0]["iterations"] == n
    assert np.allclose(out[0]["x"], np.ones(n))
    del rng


def test_kkt_check_rejects_wrong_answers():
    """The KKT fallback oracle must fail a non-optimal point, or it proves nothing."""
    rng = np.random.default_rng(5)
    for _ in range(50):
        p = family(rng, "generic")
        x = quadprog_solve(*p)
        prim, stat = kkt_residual(*p, x)
        assert prim <= 1e-9 and stat <= 1e-8
        # move along a feasible direction inside: still feasible, no longer stationary
        x_bad = 0.9 * x + 0.1 * np.clip(np.zeros(len(x)), p[4], p[5])
        prim, stat = kkt_residual(*p, x_bad)
        assert stat > 1e-6 or prim > 1e-9
