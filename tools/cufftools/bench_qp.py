"""QP benchmark of `make bench-host`: our solver against daqp, osqp and quadprog on the
controller's own QP instances, cold and warm started, median and p99 in microseconds.

  tools/bench-qp [--cycles N] [--rounds R] [--out DIR] [--json OUT]

1. build/bin/qp-bench record: N cycles of the closed-loop reactive controller (host/kin,
   host/perception, host/reactive) with obstacles near the arm; each cycle's QP (1)-(4) is
   written as a JSON line (build/bench/qp_instances.jsonl).
2. build/bin/qp-bench time: our solver on those instances, R rounds, each qp_solve() timed;
   run once before and once after the peers, the worse figure of the two is reported.
3. Here: the peers on the same instances, R rounds each, timed by their own solve timers
   (daqp info["solve_time"], osqp info.solve_time; both exclude setup) and quadprog by
   time.perf_counter_ns() around the call (it has no timer of its own, so its figure
   includes the Python call overhead). Cold = no warm start; warm = from the previous
   cycle's active set when the sizes match, as ours (daqp: sense ACTIVE on the rows and
   bounds active last time, plus LOWER on those active at their lower side; osqp: one
   workspace updated in place, warm-started from the previous primal/dual pair).
4. Every peer's answer is compared with ours (max |x_peer - x_ours|).
5. Verdicts, median and p99 each: like for like per peer. daqp's solve_time starts after
   its setup (factoring H, every row into its least-distance form, and the warm working
   set), so it is set against our active-set phase, qp_solve_setup() after qp_setup(), the
   same split; daqp with its setup against our whole qp_solve(); osqp and quadprog against
   our whole qp_solve(). Our whole solve against daqp's solve_time alone is printed too.

Prints a table (the section "QP solve"); later sections of bench-host are appended by their
own tools. Native runs only: timing figures from a VM or emulator mean nothing.
"""
import argparse
import json
import pathlib
import subprocess
import sys
import time

import numpy as np

from . import ROOT
from .benchstat import machine, pct

BIN = ROOT / "build" / "bin"
OUT = ROOT / "build" / "bench"


def load(path):
    probs = []
    for line in path.read_text().splitlines():
        d = json.loads(line)
        n = len(d["f"])
        A = np.array(d.get("A", []), dtype=float).reshape(-1, n)
        b = np.array(d.get("b", []), dtype=float)
        lb = np.array([-np.inf if v is None else v for v in d["lb"]])
        ub = np.array([np.inf if v is None else v for v in d["ub"]])
        probs.append((np.array(d["H"], dtype=float), np.array(d["f"], dtype=float), A, b, lb, ub))
    return probs



def bench_daqp(probs, rounds, warm):
    """Times by daqp's own timers: (solve_time, setup_time + solve_time), its answers and its
    mean iteration count. daqp's setup factors H, transforms the rows and activates the warm
    set: work a controller must redo each cycle as H changes."""
    import daqp
    times, totals, xs, iters = [], [], [], []
    for r in range(rounds):
        prev_sense = None       # the last solve's active set as daqp's sense flags
        for H, f, A, b, lb, ub in probs:
            n, m = len(f), len(b)
            # daqp: the first n entries of bupper/blower are simple bounds, then the rows
            bu = np.concatenate([ub, b])
            bl = np.concatenate([lb, np.full(m, -1e30)])
            # warm: the previous active set when the sizes match (ours needs the same), each
            # constraint on the side it was active on (daqp's ACTIVE = 1, LOWER = 2)
            if warm and prev_sense is not None and len(prev_sense) == n + m:
                sense = prev_sense
            else:
                sense = np.zeros(n + m, dtype=np.int32)
            x, _, flag, info = daqp.solve(H, f, A if m else np.zeros((0, n)), bu, bl, sense)
            if flag < 1:
                raise SystemExit(f"bench-qp: daqp failed (exit flag {flag})")
            times.append(info["solve_time"] * 1e6)
            totals.append((info["solve_time"] + info["setup_time"]) * 1e6)
            iters.append(info["iterations"])
            if warm:
                lam = np.asarray(info["lam"])
                prev_sense = np.zeros(n + m, dtype=np.int32)
                prev_sense[lam > 0] = 1
                prev_sense[lam < 0] = 3
            if r == 0:
                xs.append(np.array(x))
    return times, totals, xs, float(np.mean(iters))


def bench_osqp(probs, rounds, warm):
    import osqp
    import scipy.sparse as sp
    n = len(probs[0][1])
    mmax = max(len(p[3]) for p in probs)
    # one fixed sparsity pattern (dense 7 x 7 upper triangle, dense rows), so one workspace
    # can be updated in place from cycle to cycle
    iu = np.triu_indices(n)
    P_pat = sp.csc_matrix((np.ones(len(iu[0])), iu), shape=(n, n))
    ri, ci = np.meshgrid(np.arange(mmax + n), np.arange(n), indexing="ij")
    A_pat = sp.csc_matrix((np.ones(ri.size), (ri.ravel(), ci.ravel())), shape=(mmax + n, n))
    settings = dict(eps_abs=1e-6, eps_rel=1e-6, polishing=False, verbose=False,
                    warm_starting=warm, max_iter=20000)

    def data(H, f, A, b, lb, ub):
        Ad = np.zeros((mmax + n, n))
        Ad[:len(b)] = A
        Ad[mmax:] = np.eye(n)
        lo = np.concatenate([np.full(mmax, -np.inf), lb])
        hi = np.concatenate([b, np.full(mmax - len(b), np.inf), ub])
        # CSC data in the pattern's order (column-major)
        Px = H[iu][np.lexsort((iu[0], iu[1]))]
        Ax = Ad.T.ravel()
        return Px, Ax, lo, hi

    times, xs = [], []
    for r in range(rounds):
        s = None
        for H, f, A, b, lb, ub in probs:
            Px, Ax, lo, hi = data(H, f, A, b, lb, ub)
            if s is None or not warm:
                s = osqp.OSQP()
                P = P_pat.copy(); P.data = Px
                Am = A_pat.copy(); Am.data = Ax
                s.setup(P, f, Am, lo, hi, **settings)
            else:
                s.update(q=f, l=lo, u=hi, Px=Px, Ax=Ax)
            res = s.solve(raise_error=False)
            if res.info.status not in ("solved", "solved inaccurate"):
                raise SystemExit(f"bench-qp: osqp failed ({res.info.status})")
            times.append(res.info.solve_time * 1e6)
            if r == 0:
                xs.append(np.array(res.x))
    return times, xs


def bench_quadprog(probs, rounds):
    import quadprog
    times, xs = [], []
    for r in range(rounds):
        for H, f, A, b, lb, ub in probs:
            n = len(f)
            C = np.vstack([-A, -np.eye(n), np.eye(n)]).T.copy()
            d = np.concatenate([-b, -ub, lb])
            a = -f
            t0 = time.perf_counter_ns()
            x = quadprog.solve_qp(H, a, C, d, 0)[0]
            times.append((time.perf_counter_ns() - t0) * 1e-3)
            if r == 0:
                xs.append(np.array(x))
    return times, xs



def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cycles", type=int, default=3000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--out", type=pathlib.Path, default=OUT, help="where instances and answers go")
    ap.add_argument("--json", type=pathlib.Path, help="also write the figures as JSON here")
    a = ap.parse_args()
    if a.cycles < 10 or a.rounds < 1:
        ap.error("--cycles >= 10 and --rounds >= 1")
    bench = BIN / "qp-bench"
    if not bench.exists():
        sys.exit(f"bench-qp: {bench} is missing; run 'make build/bin/qp-bench'")
    a.out.mkdir(parents=True, exist_ok=True)
    inst, sol = a.out / "qp_instances.jsonl", a.out / "qp_ours.jsonl"
    subprocess.run([str(bench), "record", str(inst), "--cycles", str(a.cycles)], check=True)
    def time_ours():
        return json.loads(subprocess.run([str(bench), "time", str(inst), "--rounds", str(a.rounds),
                                          "--solutions", str(sol)], check=True,
                                         capture_output=True, text=True).stdout)

    # ours is timed before and after the peers and the worse of the two figures is kept, so
    # a quiet moment of the shared machine cannot flatter us
    ours_before = time_ours()
    x_ours = [np.array(json.loads(s)["x"]) for s in sol.read_text().splitlines()]
    probs = load(inst)

    peer_rows = []
    peers = {}
    daqp_iters = {}
    for mode in ("cold", "warm"):
        t, tot, xs, daqp_iters[mode] = bench_daqp(probs, a.rounds, mode == "warm")
        dx = max(float(np.max(np.abs(x - y))) for x, y in zip(xs, x_ours))
        for label, v, timer in (("daqp", t, "info solve_time"),
                                ("daqp incl. its setup", tot, "setup+solve_time")):
            med, p99 = pct(v)
            peer_rows.append((label, mode, med, p99, timer, dx))
            peers[(label, mode)] = (med, p99)
    for name, mode, fn, timer in (
            ("osqp", "cold", lambda: bench_osqp(probs, a.rounds, False), "info.solve_time"),
            ("osqp", "warm", lambda: bench_osqp(probs, a.rounds, True), "info.solve_time"),
            ("quadprog", "cold", lambda: bench_quadprog(probs, a.rounds), "around the call")):
        t, xs = fn()
        med, p99 = pct(t)
        dx = max(float(np.max(np.abs(x - y))) for x, y in zip(xs, x_ours))
        peer_rows.append((name, mode, med, p99, timer, dx))
        peers[(name, mode)] = (med, p99)

    ours_after = time_ours()
    ours = dict(ours_after)
    for key in ("cold", "warm", "warm_setup", "warm_active_set", "cold_setup", "cold_active_set"):
        ours[key] = dict(ours_after[key])
        for stat in ("median_us", "p99_us"):
            ours[key][stat] = max(ours_before[key][stat], ours_after[key][stat])

    OURS = "ours (Goldfarb-Idnani, C)"
    rows = []
    for mode in ("cold", "warm"):
        rows += [(OURS, mode, ours[mode]["median_us"], ours[mode]["p99_us"], "clock_gettime", 0.0),
                 ("  of which qp_setup()", mode, ours[f"{mode}_setup"]["median_us"],
                  ours[f"{mode}_setup"]["p99_us"], "clock_gettime", 0.0),
                 ("  of which active set", mode, ours[f"{mode}_active_set"]["median_us"],
                  ours[f"{mode}_active_set"]["p99_us"], "clock_gettime", 0.0)]
    rows += peer_rows

    # The exact active-set peers must agree with us to solver precision; osqp (first order,
    # eps 1e-6) to its tolerance. A disagreement means a wrong benchmark, not a slow one.
    bad = [(r[0], r[1], r[5]) for r in rows
           if r[5] > (1e-3 if r[0].startswith("osqp") else 1e-6)]
    if bad:
        sys.exit(f"bench-qp: answers disagree with ours: {bad}")
    print()
    print("== QP solve (controller's reactive-motion QP, n = 7) ==")
    print(f"machine:   {machine()}")
    print(f"instances: {ours['instances']} cycles x {a.rounds} rounds; obstacle rows mean "
          f"{ours['rows_mean']:.2f}, active constraints mean {ours['active_mean']:.2f}; "
          f"our steps per solve cold {ours['cold']['iter_mean']:.2f}, warm {ours['warm']['iter_mean']:.2f}; "
          f"warm solves whose remembered set was optimal as it stood "
          f"{100 * ours['warm']['kept']:.0f} %; daqp's iterations per solve cold "
          f"{daqp_iters['cold']:.2f}, warm {daqp_iters['warm']:.2f}")
    print(f"{'solver':<27} {'start':<5} {'median us':>10} {'p99 us':>10}  {'timer':<16} {'max |dx| vs ours':>16}")
    for name, mode, med, p99, timer, dx in rows:
        print(f"{name:<27} {mode:<5} {med:>10.3f} {p99:>10.3f}  {timer:<16} {dx:>16.2e}")
    wp99 = ours["warm"]["p99_us"]
    print(f"target: our warm p99 <= 10 us: {'met' if wp99 <= 10.0 else 'MISSED'} ({wp99:.3f} us)")

    def verdict(what, mine, peer_label, theirs):
        fast = mine[0] < theirs[0] and mine[1] < theirs[1]
        print(f"  {what} {mine[0]:.3f} / {mine[1]:.3f} us vs {peer_label} {theirs[0]:.3f} / "
              f"{theirs[1]:.3f} us: {'faster' if fast else 'NOT faster'}")
        return fast

    print("like for like, median / p99 (target: warm faster than each peer):")
    all_fast = True
    for mode in ("cold", "warm"):
        whole = (ours[mode]["median_us"], ours[mode]["p99_us"])
        phase = (ours[f"{mode}_active_set"]["median_us"], ours[f"{mode}_active_set"]["p99_us"])
        fast = [verdict(f"{mode}: our active-set phase", phase, f"daqp {mode} solve_time", peers[("daqp", mode)]),
                verdict(f"{mode}: our whole qp_solve", whole, f"daqp {mode} setup + solve_time",
                        peers[("daqp incl. its setup", mode)])]
        peer_modes = [("osqp", mode)] + ([("quadprog", "cold")] if mode == "cold" else [])
        fast += [verdict(f"{mode}: our whole qp_solve", whole, f"{name} {pm} {'solve_time' if name == 'osqp' else 'call'}",
                         peers[(name, pm)]) for name, pm in peer_modes]
        if mode == "warm":
            all_fast = all(fast)
    print(f"  => warm faster than each peer: {'yes' if all_fast else 'NO'}")
    print("not like for like (our setup counted, daqp's not):")
    for mode in ("cold", "warm"):
        verdict(f"{mode}: our whole qp_solve", (ours[mode]["median_us"], ours[mode]["p99_us"]),
                f"daqp {mode} solve_time alone", peers[("daqp", mode)])
    print("  (ours: clock_gettime around each call, timer cost ~20 ns, the two phases timed apart\n"
          "   in a separate pass; daqp and osqp: their own clock_gettime inside the C call)")
    if a.json:
        a.json.write_text(json.dumps({"machine": machine(), "ours": ours, "daqp_iter_mean": daqp_iters,
                                      "peers": {f"{k[0]}_{k[1]}": {"median_us": v[0], "p99_us": v[1]}
                                                for k, v in peers.items()}}, indent=1))


if __name__ == "__main__":
    sys.exit(main())
