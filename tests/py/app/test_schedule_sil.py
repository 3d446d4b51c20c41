"""Issue 15 item 2 end to end in SIL: `impedance.schedule = distance | ttc` by --set.

  - passing_obstacle (a forearm walks past the tool at 0.5 m/s, 0.2 m away): the distance map
    softens the robot for a while, the time-to-contact schedule at most half as long, and the
    obstacle never touches;
  - fast_obstacle (thrust at the tool at 1.6 m/s): ttc is at least as soft at the first contact
    as the distance map, and the contact happens in both;
  - telemetry names the schedule; with ttc the closing speed of the link the obstacle comes at is
    logged, about the thrust's speed, and with the distance schedule it is NaN.
"""
import math

import lcm
import pytest
from cuffsafe import impedance_t

from hostrun import report, run_sil


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("schedule")
    out = {}
    for s in ("passing_obstacle", "fast_obstacle"):
        for g in ("distance", "ttc"):
            log = d / f"{s}-{g}.lcmlog"
            r = run_sil(log, s, f"impedance.schedule={g}")
            assert r.returncode == 0, r.stderr
            out[s, g] = (report(log), log)
    return out


def test_passing_obstacle_softens_less(runs):
    dist, ttc = runs["passing_obstacle", "distance"][0], runs["passing_obstacle", "ttc"][0]
    assert dist["schedule"] == "distance" and ttc["schedule"] == "ttc"
    assert 0.15 < dist["min_distance_m"] < 0.2 and dist["peak_contact_force_n"] == 0.0
    assert dist["stiffness_soft_time_s"] > 0.3
    assert ttc["stiffness_soft_time_s"] <= 0.5 * dist["stiffness_soft_time_s"]


def test_fast_obstacle_as_soft_at_contact(runs):
    dist, ttc = runs["fast_obstacle", "distance"][0], runs["fast_obstacle", "ttc"][0]
    assert dist["peak_contact_force_n"] > 0.0 and ttc["peak_contact_force_n"] > 0.0
    assert ttc["stiffness_at_contact_nm_per_rad"] <= dist["stiffness_at_contact_nm_per_rad"]


def closing_speeds(log, t0_s=0.0, t1_s=1e9):
    """Per impedance sample in [t0_s, t1_s): the largest finite closing speed over the links."""
    out = []
    for ev in lcm.EventLog(str(log), "r"):
        if ev.channel == "CUFF_IMPEDANCE":
            m = impedance_t.decode(ev.data)
            if t0_s <= m.utime / 1e6 < t1_s:
                out.append(max((v for v in m.closing_m_s if math.isfinite(v)), default=None))
    return out


def test_closing_speed_is_logged(runs):
    # the thrust runs from 1.0 s to 1.5 s at 1.6 m/s; the forearm comes into the ToF's 1 m range at
    # about 1.3 s and the window needs some 0.05 s to see it: 1.38 s to the contact
    thrust = sorted(v for v in closing_speeds(runs["fast_obstacle", "ttc"][1], 1.38, 1.5) if v is not None)
    assert len(thrust) > 100 and 1.4 < thrust[len(thrust) // 2] < 1.9
    assert all(v is None for v in closing_speeds(runs["fast_obstacle", "distance"][1]))
