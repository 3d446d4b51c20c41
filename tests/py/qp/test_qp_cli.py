"""qp-solve's line protocol: one answer per line, malformed lines named, the tool goes on."""
import json
import subprocess

import numpy as np

from qp_gen import QP_SOLVE, run_qp_solve, to_line

GOOD = to_line([[1, 0], [0, 1]], [-1, -1], [[1, 1]], [1])


def test_answer_format():
    out, rc, _ = run_qp_solve([GOOD])
    assert rc == 0
    assert list(out[0]) == ["status", "x", "iterations"]
    assert out[0]["status"] == "optimal"
    assert np.allclose(out[0]["x"], [0.5, 0.5], atol=1e-15)
    assert out[0]["iterations"] == 1


def test_malformed_lines_named_and_skipped():
    bad = [
        ('{"H":[[1]],"f":[0]', "bad JSON"),
        ('{"H":[[1,0],[0,1]],"f":[0]}', "f has 1 entries, want 2"),
        ('{"H":[[1,0],[0,1]],"f":[0,0],"A":[[1,2,3]],"b":[0]}', "A row 0 has 3 entries, want 2"),
        ('{"H":[[1,2],[2,1]],"f":[0,0]}', "H is not positive definite"),
        ('{"H":[[1,1],[1,1]],"f":[0,0]}', "H is not positive definite"),
        ('{"H":[[1,0.5],[0,1]],"f":[0,0]}', "H is not symmetric"),
        ('{"H":[[1]],"f":[0],"A":[[1]]}', "A given without b"),
        ('', "empty line"),
        ('{"H":[[1]],"f":[0],"lb":[Infinity]}', "bad JSON"),
    ]
    lines = []
    for text, _ in bad:
        lines += [text, GOOD]
    out, rc, err = run_qp_solve(lines)
    assert rc == 1                              # some input was bad
    assert len(out) == len(lines)               # ... but every line got its answer
    for i, (_, why) in enumerate(bad):
        assert why in out[2 * i]["error"], (out[2 * i], why)
        assert out[2 * i + 1]["status"] == "optimal"
        assert f"line {2 * i + 1}:" in err


def test_infeasible_reported():
    line = to_line([[1.0]], [0.0], [[1.0], [-1.0]], [-1.0, -1.0])   # x <= -1 and x >= 1
    out, rc, _ = run_qp_solve([line])
    assert rc == 0 and out[0]["status"] == "infeasible"
    out, _, _ = run_qp_solve([to_line([[1.0]], [0.0], lb=[1.0], ub=[0.0])])
    assert out[0]["status"] == "infeasible"


def test_bad_usage():
    p = subprocess.run([str(QP_SOLVE), "--bogus"], capture_output=True, text=True)
    assert p.returncode == 2 and "unknown option" in p.stderr
    p = subprocess.run([str(QP_SOLVE), "/nonexistent/file"], capture_output=True, text=True)
    assert p.returncode == 2 and "cannot open" in p.stderr
    p = subprocess.run([str(QP_SOLVE), "--max-iter", "x"], capture_output=True, text=True)
    assert p.returncode == 2 and "--max-iter" in p.stderr


def test_numbers_round_trip():
    # enough digits that the printed x is the solver's double exactly (H = 1: x = -f)
    out, _, _ = run_qp_solve([to_line([[1.0]], [-1.0 / 3.0])])
    assert out[0]["x"][0] == 1.0 / 3.0
    assert json.dumps(out[0]["x"][0]) == repr(1.0 / 3.0)
