"""imp-step against the independent numpy/scipy oracle (imp_oracle.py): law (5), stiffness map,
joint/link distance rule, slew limits, tank gating and refunds, diag and modal damping."""
import json
import math

import numpy as np
import pytest

from imp_oracle import NJ, Oracle, run_imp_step, step_json


def random_mass(rng, coupling):
    B = rng.uniform(-1, 1, (NJ, NJ))
    G = B @ B.T
    C = G / np.sqrt(np.outer(np.diag(G), np.diag(G)))
    C = (1 - coupling) * np.eye(NJ) + coupling * C
    sd = np.sqrt(rng.uniform(0.01, 3.0, NJ))
    return sd[:, None] * C * sd[None, :]


def random_settings(rng):
    t_max = float(np.exp(rng.uniform(np.log(0.005), np.log(1.0))))
    t_min = t_max * float(rng.uniform(0.001, 0.3))
    return dict(zeta=float(rng.uniform(0.05, 1.2)),
                armature=[float(a) for a in rng.uniform(0.0, 0.2, 7) * (rng.random() < 0.7)],
                damping=str(rng.choice(["diag", "modal"])),
                k_rise=float(np.exp(rng.uniform(np.log(100), np.log(1e5)))),
                k_fall=float(np.exp(rng.uniform(np.log(1e3), np.log(1e6)))),
                t_max=t_max, t_min=t_min, t_init=float(rng.uniform(t_min, t_max)),
                refund=bool(rng.integers(2)), tank_on=bool(rng.integers(4) > 0),
                mode=str(rng.choice(["variable", "variable", "constant_high", "constant_low"])))


def random_run(rng, n_steps):
    M = random_mass(rng, rng.uniform(0, 0.9))
    q_des = rng.uniform(-1, 1, NJ)
    q = q_des + rng.uniform(-0.2, 0.2, NJ)
    dist = rng.uniform(0.0, 0.5, NJ)
    steps = []
    for n in range(n_steps):
        jump = rng.random(NJ) < 0.03
        dist = np.where(jump, rng.uniform(0.0, 0.5, NJ), dist + rng.uniform(-0.005, 0.005, NJ))
        d = [math.inf if (x > 0.45) else float(x) for x in dist]   # far links: no obstacle
        q = q + rng.uniform(-0.002, 0.002, NJ)
        st = step_json(q, rng.uniform(-1, 1, NJ), q_des, rng.uniform(-0.2, 0.2, NJ),
                       rng.uniform(-20, 20, NJ), M, d, dt_us=int(rng.choice([250, 1000, 2000])))
        if rng.random() < 0.01:
            st["mode"] = str(rng.choice(["variable", "constant_high", "constant_low"]))
        steps.append(st)
    return steps


def compare(oracle, steps, got):
    for n, (st, g) in enumerate(zip(steps, got)):
        want = oracle.step(st)
        assert g["status"] == "ok"
        assert g["refused"] == want["refused"], n
        np.testing.assert_allclose(g["k"], want["k"], rtol=1e-12, atol=1e-9, err_msg=f"step {n}")
        np.testing.assert_allclose(g["k_target"], want["k_target"], rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(g["d"], want["d"], rtol=1e-8, atol=1e-8 * np.abs(want["d"]).max())
        np.testing.assert_allclose(g["tau"], want["tau"], rtol=1e-8, atol=1e-8)
        assert g["tank"] == pytest.approx(want["tank"], rel=1e-9, abs=1e-13), n
        assert g["tank_x"] == pytest.approx(math.sqrt(2 * want["tank"]), rel=1e-9)


def test_single_steps_random():
    rng = np.random.default_rng(11)
    lines, cases = [], []
    for _ in range(300):
        s = random_settings(rng)
        steps = random_run(rng, 1)
        lines.append(json.dumps({"settings": s, "steps": steps}))
        cases.append((s, steps))
    out, rc, err = run_imp_step(lines)
    assert rc == 0, err
    for (s, steps), o in zip(cases, out):
        compare(Oracle(**s), steps, o["steps"])


def test_sequences_random():
    rng = np.random.default_rng(12)
    lines, cases = [], []
    for _ in range(24):
        s = random_settings(rng)
        steps = random_run(rng, 250)
        lines.append(json.dumps({"settings": s, "steps": steps}))
        cases.append((s, steps))
    out, rc, err = run_imp_step(lines)
    assert rc == 0, err
    n_refused = 0
    for (s, steps), o in zip(cases, out):
        compare(Oracle(**s), steps, o["steps"])
        n_refused += sum(o["n_refused"])
        assert sum(bin(st["refused"]).count("1") for st in o["steps"]) == sum(o["n_refused"])
    assert n_refused > 0    # the random runs do reach the tank's limit


def test_gravity_only_at_rest_and_payload_deflection():
    """At rest on target tau = g(q) exactly; the command never contains a payload term."""
    M = np.diag([2.8, 2.4, 1.0, 0.9, 0.2, 0.1, 0.02])
    g = [0.0, -40.5, 1.2, 18.0, -0.3, 2.2, 0.01]
    z = [0.0] * NJ
    st = step_json(z, z, z, z, g, M, [math.inf] * NJ)
    out, rc, _ = run_imp_step([json.dumps({"steps": [st]})])
    assert rc == 0
    assert out[0]["steps"][0]["tau"] == g
