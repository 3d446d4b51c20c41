"""Issue 14 in SIL: Fig. 7 as the paper means it (swing_safecfg, whose start pose leaves the
elbow's self-motion room to raise m_c) and the effective-mass objective.

  - raising m_c (the paper's (12), default w2): m_c near the obstacle (closer than 0.1 m) at
    least 15 % higher than with safe configuration off, with e_rms in free motion at most 20 %
    worse and the flange no farther from the task (task error rms) than off;
  - the control case approach_safecfg: at its symmetric pose m_c is already at a maximum along
    the self-motion, so the term changes m_c by less than 3 %;
  - lowering m_u (effective_mass): on swing_safecfg, m_u near the obstacle lower than off (by a
    few per cent at the default gain: that pose was searched for m_c, see docs/kinematics.md),
    m_c still logged, free-motion accuracy kept;
  - on swing_effmass (a pose searched for room to lower m_u), at the default gains: m_u near the
    obstacle at least 10 % lower than off (issue 14 item 4), e_rms in free motion at most 20 %
    worse, no contact; raising m_c there leaves m_u within a few per cent, so the drop is the
    effective-mass objective's.
"""
import pytest

from hostrun import report, run_sil

OFF = ("controller.safecfg=off",)
RAISE_M_C = ("controller.safecfg=on", "controller.safecfg_objective=manipulability")
LOWER_M_U = ("controller.safecfg=on", "controller.safecfg_objective=effective_mass")


def three_settings(tmp_path_factory, scenario):
    """{off, m_c, m_u: the report} of scenario with safe configuration off, raising m_c and
    lowering m_u."""
    d = tmp_path_factory.mktemp(scenario)
    out = {}
    for name, sets in (("off", OFF), ("m_c", RAISE_M_C), ("m_u", LOWER_M_U)):
        log = d / f"{scenario}-{name}.lcmlog"
        r = run_sil(log, scenario, *sets)
        assert r.returncode == 0, r.stderr
        out[name] = report(log)
    return out


@pytest.fixture(scope="module")
def swing(tmp_path_factory):
    return three_settings(tmp_path_factory, "swing_safecfg")


def test_raising_m_c_near_the_obstacle(swing):
    off, on = swing["off"], swing["m_c"]
    assert off["m_c_near_mean"] is not None and on["m_c_near_mean"] >= 1.15 * off["m_c_near_mean"]
    assert off["peak_contact_force_n"] == 0.0 and on["peak_contact_force_n"] == 0.0  # pre-impact only


def test_raising_m_c_costs_no_accuracy(swing):
    off, on = swing["off"], swing["m_c"]
    assert on["free_samples"] > 5000 and off["free_samples"] > 5000    # a real free-motion phase
    assert on["e_sum_rms_free_rad"] <= 1.2 * off["e_sum_rms_free_rad"]
    assert on["task_error"]["rms_m"] <= off["task_error"]["rms_m"]


def test_m_c_read_at_the_distances_of_fig7(swing):
    for rep in swing.values():
        by = rep["m_c_by_distance"]
        assert set(by) == {"0.3", "0.2", "0.1"}
        assert by["0.2"] is not None and by["0.1"] is not None     # the forearm passes both
    # near the obstacle the term has acted: higher at 0.1 m than off
    assert swing["m_c"]["m_c_by_distance"]["0.1"] > swing["off"]["m_c_by_distance"]["0.1"]


def test_symmetric_pose_leaves_no_room(tmp_path):
    reps = {}
    for name, sets in (("off", OFF), ("on", RAISE_M_C)):
        log = tmp_path / f"approach-{name}.lcmlog"
        r = run_sil(log, "approach_safecfg", *sets)
        assert r.returncode == 0, r.stderr
        reps[name] = report(log)
    ratio = reps["on"]["m_c_near_mean"] / reps["off"]["m_c_near_mean"]
    assert 0.97 < ratio < 1.03


def test_lowering_m_u(swing):
    off, on = swing["off"], swing["m_u"]
    assert on["effective_mass_kg"]["near_mean"] < off["effective_mass_kg"]["near_mean"]
    assert on["m_c_near_mean"] is not None                  # m_c stays in the telemetry
    assert on["e_sum_rms_free_rad"] <= 1.2 * off["e_sum_rms_free_rad"]


@pytest.fixture(scope="module")
def swing_effmass(tmp_path_factory):
    return three_settings(tmp_path_factory, "swing_effmass")


def test_lowering_m_u_by_ten_percent_where_the_pose_leaves_room(swing_effmass):
    off, on = swing_effmass["off"], swing_effmass["m_u"]
    assert off["effective_mass_kg"]["near_mean"] is not None
    assert on["effective_mass_kg"]["near_mean"] <= 0.9 * off["effective_mass_kg"]["near_mean"]
    assert off["peak_contact_force_n"] == 0.0 and on["peak_contact_force_n"] == 0.0  # pre-impact only
    assert on["effective_mass_kg"]["at_first_contact"] is None


def test_lowering_m_u_costs_no_free_motion_accuracy(swing_effmass):
    off, on = swing_effmass["off"], swing_effmass["m_u"]
    assert on["free_samples"] > 5000 and off["free_samples"] > 5000    # a real free-motion phase
    assert on["e_sum_rms_free_rad"] <= 1.2 * off["e_sum_rms_free_rad"]


def test_the_drop_is_the_effective_mass_objectives(swing_effmass):
    # raising m_c at the same pose barely moves m_u: the drop is not the scenario's alone
    off, m_c = swing_effmass["off"], swing_effmass["m_c"]
    assert m_c["effective_mass_kg"]["near_mean"] > 0.95 * off["effective_mass_kg"]["near_mean"]
