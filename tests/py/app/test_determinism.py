"""The same scenario and seed give the same log, bit for bit apart from wall-clock fields, as
the code did when tests/golden/logdigest/ was recorded (main at 3b24839, before issue 12 moved
the boundary between controller and world): a reorganisation must not change behaviour.
Each scenario runs in full, SIL lockstep; logdigest.py says what is compared.

Re-recorded once since, for two channels that issue 12 item 4 changes on purpose: CUFF_QP
(its status split into mode / exact_status / slack_status) and CUFF_RUN (settings_json gains
controller.qp_max_iter). Before re-recording, every other channel of every scenario still
matched the 3b24839 digests, and CUFF_QP's unchanged fields (utime, n_constraints, n_active,
active_set, iterations, slack) were equal message for message, old status 0 being mode
exact / exact_status optimal throughout. Re-recorded for CUFF_MANIP and CUFF_RUN when issue 13
gave manip_t its effective_mass_kg, pfl_v_max_m_s and approach_speed_m_s fields and the
settings JSON its pfl keys, controller_body_region and obstacles (PFL off by default: the
behaviour of the scenarios before it is unchanged; the five body-region scenarios recorded
new); every other
channel of every scenario matched before. Re-recorded for issue 14: robot_state_t gained
tcp_ref_m, manip_t safecfg_objective and the settings JSON safecfg_objective / safecfg_gain /
safecfg_mass_gain, so CUFF_ROBOT_STATE, CUFF_MANIP and CUFF_RUN differ in every scenario (in
approach and free_motion, safe configuration off, nothing else did); the scenarios with safe
configuration on (approach_safecfg, impact, moving_obstacle and the five body-region ones)
changed behaviour on purpose (the term gated by distance and rate-limited, the joints J'' moves
softened with the contact link), so every channel of theirs was re-recorded; swing_safecfg is new.
Re-recorded for issue 15: impedance_t gained stability and k_work_j, the settings JSON
impedance_stability; only CUFF_IMPEDANCE and CUFF_RUN differed, in every scenario (the default
stability, tank, is the code as before: CUFF_ROBOT_STATE, the torques, matched everywhere); and
again when it gained schedule, closing_m_s and ttc_s (the same two channels, the default schedule,
distance, being the code as before); passing_obstacle and fast_obstacle are new. swing_effmass
(issue 14 item 4, the effective-mass objective's scenario) is new, recorded without re-recording
any other. CUFF_WORLD_STATS (world_stats_t, once at a run's end: the world's counts, torque
saturations among them) is new on 2026-12-18: its digest was added to every golden file, and
every other channel of every scenario matched the files as they were.

To re-record after an intended change of behaviour (and say so in the commit):
  build/bin/robot-host --sil --lockstep --quiet --scenario sim/scenarios/S.ini --log L
  .venv/bin/python tests/py/app/logdigest.py L tests/golden/logdigest/S.json"""
import json
import pathlib

import pytest
from hostrun import ROOT, run_sil
from logdigest import digest, first_difference

GOLDEN = ROOT / "tests" / "golden" / "logdigest"
SCENARIOS = sorted(p.stem for p in GOLDEN.glob("*.json"))


def test_every_scenario_has_a_golden_log():
    shipped = sorted(p.stem for p in (ROOT / "sim" / "scenarios").glob("*.ini"))
    assert SCENARIOS == shipped, "record a golden digest for each scenario (see the module doc)"


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_same_log_as_recorded(tmp_path, scenario, threads):
    """threads 2: the plant stepped on a thread of its own (sim/rig/plant_thread.h) gives the
    same log as on the control thread, which is the recorded one."""
    log = tmp_path / f"{scenario}.lcmlog"
    r = run_sil(log, scenario, threads=threads)
    assert r.returncode == 0, r.stderr
    golden = json.loads((GOLDEN / f"{scenario}.json").read_text())
    diff = first_difference(golden, digest(log))
    assert diff is None, f"{scenario}: {diff}"
