"""Issue 13 item 5 in SIL: the body-region scenarios against ISO/TS 15066, judged for the region
each scenario's obstacle is (tools/report), with power and force limiting (PFL) on and off.

Expected, as the issue states it:
  - variable impedance with PFL on passes every criterion in every case (hand and lower arm,
    transient and clamped, and the fast case);
  - constant_high fails clamp_hand: its sustained force exceeds the hand's 140 N;
  - on impact_hand_fast (commanded speed above v_max at pfl_margin 0.2), PFL on keeps the peak
    within pfl_margin x the transient limit (56 N) in every impedance mode, and PFL off does not.
"""
import pytest

from hostrun import report, run_sil

BODY = ("impact_hand", "clamp_hand", "impact_hand_fast", "impact_lower_arm", "clamp_lower_arm")
MARGIN_FAST = 0.2   # impact_hand_fast.ini's pfl_margin


def iso(tmp_path, scenario, mode, pfl):
    log = tmp_path / f"{scenario}-{mode}-{pfl}.lcmlog"
    r = run_sil(log, scenario, f"impedance.mode={mode}", f"controller.pfl={pfl}")
    assert r.returncode == 0, r.stderr
    return report(log)["iso_ts_15066"]


@pytest.mark.parametrize("scenario", BODY)
def test_variable_with_pfl_passes_every_criterion(tmp_path, scenario):
    j = iso(tmp_path, scenario, "variable", "on")
    region = "lower_arm" if "lower_arm" in scenario else "hand"
    assert j["body_region"] == region and j["body_region_source"] == "scenario"
    assert j["measured"]["contact_episodes"] >= 1           # it did touch: not a vacuous pass
    assert all(c["pass"] for c in j["criteria"].values()), j["criteria"]


def test_constant_high_fails_the_clamped_hand(tmp_path):
    j = iso(tmp_path, "clamp_hand", "constant_high", "on")
    qs = j["criteria"]["quasi_static_force"]
    assert qs["limit_n"] == 140.0 and qs["value_n"] > 140.0 and not qs["pass"]


@pytest.mark.parametrize("mode", ("variable", "constant_high", "constant_low"))
def test_pfl_decides_the_fast_hand(tmp_path, mode):
    on, off = (iso(tmp_path, "impact_hand_fast", mode, p) for p in ("on", "off"))
    limit = MARGIN_FAST * on["limits"]["transient_force_n"]
    assert on["measured"]["peak_force_n"] <= limit < off["measured"]["peak_force_n"], (
        on["measured"]["peak_force_n"], limit, off["measured"]["peak_force_n"])
