"""The same scenario and seed give the same log, bit for bit apart from wall-clock fields, as
the code did when tests/golden/logdigest/ was recorded (main at 3b24839, before issue 12 moved
the boundary between controller and world): a reorganisation must not change behaviour.
Each scenario runs in full, SIL lockstep; logdigest.py says what is compared.

To re-record after an intended change of behaviour (and say so in the commit):
  build/bin/robot-host --sil --scenario sim/scenarios/S.ini --quiet --lcm file://L?mode=w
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


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_same_log_as_recorded(tmp_path, scenario):
    log = tmp_path / f"{scenario}.lcmlog"
    r = run_sil(log, scenario)
    assert r.returncode == 0, r.stderr
    golden = json.loads((GOLDEN / f"{scenario}.json").read_text())
    diff = first_difference(golden, digest(log))
    assert diff is None, f"{scenario}: {diff}"
