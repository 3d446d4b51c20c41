"""The running system on SocketCAN: three cuff-node processes and robot-host, lockstep.

Runs natively where the kernel has vcan, else inside tools/canvm (make test does that).
On failure the LCM log, the candump of the cuff bus and the nodes' stderr are kept under
build/test-results/hil/<test>/.
"""

import numpy as np
import pytest

from conftest import failed, keep_logs, load_helper

hostrun = load_helper("py/app/hostrun.py")   # running robot-host, shared with tests/py/app

pytestmark = pytest.mark.vcan

KEEP = hostrun.ROOT / "build" / "test-results" / "hil"


@pytest.fixture
def workdir(request, tmp_path):
    """A scratch directory for logs; copied to build/test-results/hil/<test> if the test fails."""
    yield tmp_path
    if failed(request):
        keep_logs(tmp_path, KEEP, request)


@pytest.fixture(scope="module")
def hil_approach(tmp_path_factory):
    d = tmp_path_factory.mktemp("hil-approach")
    log = d / "approach.lcmlog"
    r = hostrun.run_hil(log, "approach", logdir=d)
    return r, log, d


@pytest.mark.timeout(1800)
def test_hil_approach_meets_the_papers_claims(hil_approach, request):
    r, log, d = hil_approach
    if r.returncode != 0:
        _keep(d, request)
    assert r.returncode == 0, r.stderr
    rep = hostrun.report(log)
    try:
        hostrun.assert_approach_claims(rep, hostrun.series(log))
        assert rep["faults"] == [], rep["faults"]
    except AssertionError:
        _keep(d, request)
        raise


@pytest.mark.timeout(1800)
def test_hil_and_sil_give_the_same_trajectory(hil_approach, workdir, request):
    """Same seed, same scenario: the SIL run (firmware in-process) and the HIL run (firmware in
    cuff-node processes, frames on vcan) agree to 1e-3 rad in every joint at every cycle of the
    first 4 s. (They are not bit-identical: in SIL the nodes are stepped every 1 ms, in HIL the
    nodes' clock advances with the plant's STIM_TIME frames, every 5 ms, so a filter may take a
    sample one SYNC later.)"""
    r, log, d = hil_approach
    assert r.returncode == 0, r.stderr
    sil_log = workdir / "sil.lcmlog"
    rs = hostrun.run_sil(sil_log, "approach", duration=4)
    assert rs.returncode == 0, rs.stderr
    h, s = hostrun.series(log), hostrun.series(sil_log)
    n = len(s["t_s"])
    assert n == 4000 and np.array_equal(h["t_s"][:n], s["t_s"])
    dq = np.abs(h["q"][:n] - s["q"])
    if dq.max() > 1e-3:
        _keep(d, request)
    assert dq.max() <= 1e-3, f"max |q_hil - q_sil| = {dq.max():.2e} rad at t = {s['t_s'][dq.max(axis=1).argmax()]:.3f} s"


def _keep(d, request):
    keep_logs(d, KEEP, request)
