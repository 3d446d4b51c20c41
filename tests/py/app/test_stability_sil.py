"""Issue 15 item 1 end to end in SIL: `impedance.stability = kronander` by --set, against the
energy tank on the paper's approach.

  - with kronander no increase is refused and the tank is not used (its level stays at T_init),
    yet the stiffness still comes back to 95 % of K_max after the obstacle leaves, and the run
    softens as far as with the tank (the guard acts on increases only);
  - the stiffness increases inject energy that nothing pays for (stiffness_injected_j > 0), the
    tank run pays its increases from the tank (some refused);
  - telemetry and report name the guard.
"""
import pytest

from hostrun import report, run_sil


@pytest.fixture(scope="module")
def approach(tmp_path_factory):
    d = tmp_path_factory.mktemp("stability")
    out = {}
    for g in ("tank", "kronander"):
        log = d / f"approach-{g}.lcmlog"
        r = run_sil(log, "approach", f"impedance.stability={g}")
        assert r.returncode == 0, r.stderr
        out[g] = report(log)
    return out


def test_the_guard_is_named(approach):
    assert approach["tank"]["stability"] == "tank"
    assert approach["kronander"]["stability"] == "kronander"


def test_kronander_needs_no_tank(approach):
    k, t = approach["kronander"], approach["tank"]
    assert k["refused_increases"] == 0 and t["refused_increases"] > 0
    assert k["tank_energy_min_j"] == pytest.approx(0.2)          # T_init, untouched
    assert t["tank_energy_min_j"] < 0.05                          # the tank paid for its increases
    assert k["stiffness_injected_j"] > 0.0 and t["stiffness_injected_j"] > 0.0


def test_kronander_softens_and_recovers(approach):
    k, t = approach["kronander"], approach["tank"]
    assert k["stiffness_min_nm_per_rad"] == t["stiffness_min_nm_per_rad"] == 25.0
    assert k["stiffness_recovery_s"]["n"] == 1 and k["stiffness_recovery_s"]["unrecovered"] == 0
    assert 0.0 < k["stiffness_recovery_s"]["first_s"] < 2.0
    assert k["peak_contact_force_n"] == 0.0


def test_bad_stability_is_refused(tmp_path):
    r = run_sil(tmp_path / "x.lcmlog", "approach", "impedance.stability=lyapunov")
    assert r.returncode == 2
    assert "'lyapunov' is not one of the admitted names (tank, kronander)" in r.stderr
