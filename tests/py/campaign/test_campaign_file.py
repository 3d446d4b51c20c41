"""Campaign files: what a bad one is told (file, key, what is allowed; exit 2), the draws
(deterministic, within their distributions, per-key streams), the criteria grammar (no code is
evaluated) and the Wilson interval."""
import math

import numpy as np
import pytest

from cufftools import campaign
from cufftools.campaign_spec import (CampaignError, MISSING, draw, evaluate, load, lookup, parse_criterion,
                                     set_text)
from cufftools.campaign_summary import wilson

GOOD = """
[campaign]
scenario = "sim/scenarios/approach.ini"
samples = 50
seed = 3
duration_s = 0.5

[set]
"controller.collision_avoidance" = "on"

[vary."robot.payload_mass_kg"]
dist = "normal"
mean = 0.25
sd = 0.1
min = 0.1
max = 0.4

[vary."obstacle0.pos_m"]
dist = "uniform"
low = [0.8, -0.1, 0.3]
high = [0.9, 0.1, 0.3]

[vary."impedance.mode"]
dist = "choice"
values = ["variable", "constant_high"]
weights = [3, 1]

[vary."scenario.seed"]
dist = "int"
low = 1
high = 6

[report]
metrics = ["peak_contact_force_n", "tank_energy_min_j", "iso_ts_15066.pass", "m_c_by_distance.0.3", "faults"]

[criteria]
no_contact = "peak_contact_force_n == 0"
"""


def write(tmp_path, text, name="c.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def error(tmp_path, text, capsys, preflight=False):
    """tools/campaign check's exit status and message for a file (preflight: robot-host runs)."""
    p = write(tmp_path, text)
    if not preflight:
        with pytest.raises(CampaignError) as e:
            load(p)
        assert str(p) in str(e.value)
        return e.value.key, e.value.what
    rc = campaign.main(["check", str(p)])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert err.startswith(f"campaign: error: {p}: ")
    return err


def replace(old, new):
    assert old in GOOD
    return GOOD.replace(old, new)


@pytest.mark.parametrize("text, key, allowed", [
    ("[campaign\n", None, "not valid TOML"),
    (replace('scenario = "sim/scenarios/approach.ini"', 'scenario = "sim/scenarios/nope.ini"'),
     "campaign.scenario", "shipped: sim/scenarios/approach.ini"),
    (replace('scenario = "sim/scenarios/approach.ini"', 'scenario = "../outside.ini"'),
     "campaign.scenario", "outside the repository"),
    (replace("samples = 50", "samples = 0"), "campaign.samples", "an integer 1..1000000"),
    (replace("samples = 50", "samples = 50\nsamlpes = 3"), "campaign.samlpes",
     "allowed in [campaign]: name, scenario, samples, seed, duration_s, timeout_s"),
    (replace("seed = 3\n", ""), "campaign.seed", "an integer 0..2^63-1"),
    (replace("duration_s = 0.5", "duration_s = -1"), "campaign.duration_s", "plant seconds in (0, 86400]"),
    (replace('dist = "normal"', 'dist = "gauss"'), "vary.robot.payload_mass_kg.dist",
     "allowed: uniform, normal, choice, int"),
    (replace("sd = 0.1\n", ""), "vary.robot.payload_mass_kg.sd", "needs mean, sd, min, max"),
    (replace("min = 0.1", "min = 0.1\nlow = 0"), "vary.robot.payload_mass_kg.low",
     "allowed: mean, sd, min, max, decimals"),
    (replace("min = 0.1\nmax = 0.4", "min = 2\nmax = 3"), "vary.robot.payload_mass_kg",
     "allowed: bounds holding at least 0.001"),
    (replace("high = [0.9, 0.1, 0.3]", "high = [0.9, 0.1]"), "vary.obstacle0.pos_m",
     "must all be numbers or all lists of one length"),
    (replace("high = [0.9, 0.1, 0.3]", "high = [0.7, 0.1, 0.3]"), "vary.obstacle0.pos_m",
     "low[0] (0.8) must not exceed high[0] (0.7)"),
    (replace("weights = [3, 1]", "weights = [3]"), "vary.impedance.mode.weights", "2 non-negative numbers"),
    (replace("high = 6", "high = 6.5"), "vary.scenario.seed.high", "an integer"),
    (replace('[vary."scenario.seed"]', '[vary."seed"]'), "vary.seed", "section.key as --set takes it"),
    (replace('"controller.collision_avoidance" = "on"', '"impedance.mode" = "variable"'), "set.impedance.mode",
     "both fixed ([set]) and drawn ([vary])"),
    (replace('metrics = ["peak', 'metrics = []\nx = ["peak'), "report.x",
     "allowed in [report]: metrics, scatter, histograms"),
    (replace('"faults"]', '"faults"]\nscatter = ["faults"]'), "report.scatter", "two metrics [X, Y]"),
    (replace('"faults"]', '"faults"]\nworst_by = "qp.solves"'), "report.worst_by", "is not one of report.metrics"),
    (replace('"faults"]', '"faults"]\ngroup_by = ["robot.payload_mass_kg"]'), "report.group_by",
     "group by choice or int keys"),
    (GOOD + "\n[extra]\n", "extra", "allowed at the top: [campaign], [set], [vary], [report], [criteria]"),
    (replace('"peak_contact_force_n == 0"', '"peak_contact_force_n = 0"'), "criteria.no_contact",
     "allowed: a boolean report key"),
    (replace('"peak_contact_force_n == 0"', '"__import__(\'os\').system(\'true\')"'), "criteria.no_contact",
     "cannot read"),
    (replace('"peak_contact_force_n == 0"', '"1 < 2"'), "criteria.no_contact", "one side must be a report key"),
    (replace('"peak_contact_force_n == 0"', '"iso_ts_15066.pass >= true"'), "criteria.no_contact",
     "use == or != for true, false, null and strings"),
    (replace('"peak_contact_force_n == 0"', '"a == b == c"'), "criteria.no_contact", "not an expression"),
])
def test_bad_file_names_the_key_and_what_is_allowed(tmp_path, capsys, text, key, allowed):
    k, what = error(tmp_path, text, capsys)
    assert k == key
    assert allowed in what


@pytest.mark.parametrize("text, message", [
    (replace('values = ["variable", "constant_high"]', 'values = ["variable", "stiff"]'),
     "vary.impedance.mode: robot-host refuses --set 'impedance.mode=stiff': 'stiff' is not one of the admitted "
     "names (variable, constant_high, constant_low) (exit 2, sim/scenarios/approach.ini)"),
    (replace('[vary."scenario.seed"]', '[vary."robot.payload_kg"]'),
     "vary.robot.payload_kg: robot-host refuses --set 'robot.payload_kg=2': unknown key 'payload_kg' in [robot]"),
    (replace('"controller.collision_avoidance" = "on"', '"controller.collision_avoidance" = "sometimes"'),
     "set.controller.collision_avoidance: robot-host refuses --set 'controller.collision_avoidance=sometimes': "
     "'sometimes' is not a boolean (true/false, on/off, 1/0)"),
    (replace('"controller.collision_avoidance" = "on"', '"controller.collision_avoidance" = "on"\n"robot.q0_deg" = [1, 2]'),
     "set.robot.q0_deg: robot-host refuses --set 'robot.q0_deg=1 2': expected 7 value(s), got 2"),
    (replace('"tank_energy_min_j",', '"tank_energy_minimum_j",'),
     "report.metrics: 'tank_energy_minimum_j': no key 'tank_energy_minimum_j' at the report's top level "
     "(tools/report keys, docs/telemetry.md; allowed there: contact_impulse_ns, cycle_time_us"),
    (replace('"tank_energy_min_j",', '"qp.mode.exactly",'),
     "report.metrics: 'qp.mode.exactly': no key 'exactly' in report key qp.mode (tools/report keys, "
     "docs/telemetry.md; allowed there: exact, slack, stop)"),
    (replace('"tank_energy_min_j",', '"qp.mode",'),
     "report.metrics: 'qp.mode': is an object; name one of its keys: exact, slack, stop"),
    (replace('"peak_contact_force_n == 0"', '"peak_contact_force_n"'),
     "criteria.no_contact: 'peak_contact_force_n' is float 0.0, not a boolean; compare it"),
    (replace('"peak_contact_force_n == 0"', '"tank_energy_min_j >= tank_floor"'),
     "criteria.no_contact: 'tank_floor': no key 'tank_floor' at the report's top level"),
])
def test_preflight_refusals_name_the_campaign_key(tmp_path, capsys, text, message):
    """What only robot-host and a report can tell: the preflight's runs catch it before any sample."""
    err = error(tmp_path, text, capsys, preflight=True)
    assert message in err, err


def test_good_file_checks_and_prints_its_first_commands(tmp_path, capsys):
    p = write(tmp_path, GOOD)
    assert campaign.main(["check", str(p)]) == 0
    out = capsys.readouterr().out
    assert f"campaign: {p}: ok (50 samples, seed 3, 4 drawn keys, 5 metrics, 1 criteria)" in out
    assert "  0: build/bin/robot-host --sil --lockstep --quiet --scenario sim/scenarios/approach.ini --duration 0.5 " \
           "--set controller.collision_avoidance=on --set robot.payload_mass_kg=" in out


def test_draws_are_deterministic_within_bounds_and_per_key(tmp_path):
    c = load(write(tmp_path, GOOD))
    a = [draw(c, i) for i in range(400)]
    assert a == [draw(c, i) for i in range(400)]
    mass = np.array([s.values["robot.payload_mass_kg"] for s in a])
    assert mass.min() >= 0.1 and mass.max() <= 0.4 and abs(mass.mean() - 0.25) < 0.02
    # a truncated normal's spread: sd 0.1 within +-1.5 sd keeps ~0.74 sd
    assert 0.06 < mass.std() < 0.09
    pos = np.array([s.values["obstacle0.pos_m"] for s in a])
    assert (pos[:, 0] >= 0.8).all() and (pos[:, 0] <= 0.9).all() and (pos[:, 2] == 0.3).all()
    assert len(set(pos[:, 1])) == 400
    modes = [s.values["impedance.mode"] for s in a]
    assert 0.68 < modes.count("variable") / 400 < 0.82   # weights 3 : 1
    seeds = {s.values["scenario.seed"] for s in a}
    assert seeds == {1, 2, 3, 4, 5, 6}
    assert a[7].sets[0] == "controller.collision_avoidance=on"
    assert f"obstacle0.pos_m={set_text(a[7].values['obstacle0.pos_m'])}" in a[7].sets
    # another seed, other values; removing a key changes no other key's values
    c2 = load(write(tmp_path, GOOD.replace("seed = 3", "seed = 4"), "c2.toml"))
    assert draw(c2, 7).values["robot.payload_mass_kg"] != a[7].values["robot.payload_mass_kg"]
    fewer = GOOD.replace('[vary."scenario.seed"]\ndist = "int"\nlow = 1\nhigh = 6\n', "")
    c3 = load(write(tmp_path, fewer, "c3.toml"))
    s3 = draw(c3, 7)
    assert "scenario.seed" not in s3.values
    assert all(s3.values[k] == a[7].values[k] for k in s3.values)


def test_several_base_scenarios_are_drawn(tmp_path):
    text = replace('scenario = "sim/scenarios/approach.ini"',
                   'scenario = ["sim/scenarios/approach.ini", "sim/scenarios/impact.ini"]')
    c = load(write(tmp_path, text))
    scen = [draw(c, i).scenario for i in range(100)]
    assert set(scen) == {"sim/scenarios/approach.ini", "sim/scenarios/impact.ini"}
    assert 30 < scen.count("sim/scenarios/impact.ini") < 70


REPORT = {"peak_contact_force_n": 0.0, "tank_energy_min_j": 0.1, "tank_energy_floor_j": 0.002,
          "iso_ts_15066": {"pass": False, "criteria": {"transient_force": {"pass": True}}},
          "pfl_at_first_contact": {"v_max_m_s": None}, "m_c_by_distance": {"0.3": 0.5, "0.1": None},
          "faults": [{"kind": "crc"}, {"kind": "dlc"}], "run": {"impedance_mode": "variable"}}


@pytest.mark.parametrize("text, verdict", [
    ("peak_contact_force_n == 0", True),
    ("peak_contact_force_n > 0", False),
    ("tank_energy_min_j >= tank_energy_floor_j", True),
    ("tank_energy_floor_j >= tank_energy_min_j", False),
    ("0.05 < tank_energy_min_j", True),
    ("iso_ts_15066.pass", False),
    ("iso_ts_15066.criteria.transient_force.pass", True),
    ("iso_ts_15066.pass == false", True),
    ("pfl_at_first_contact.v_max_m_s <= 1", None),        # null: not judged
    ("pfl_at_first_contact.v_max_m_s == null", True),
    ("m_c_by_distance.0.3 > 0.4", True),                  # a key with a dot in it
    ("m_c_by_distance.0.1 > 0.4", None),
    ("faults == 2", True),                                # a list: its length
    ("run.impedance_mode == 'variable'", True),
    ("run.impedance_mode != \"variable\"", False),
    ("run.impedance_mode < 3", None),                     # not a number
    ("no_such_key == 0", None),
])
def test_criteria_evaluate(text, verdict):
    assert evaluate(parse_criterion("f.toml", "c", text), REPORT) is verdict


def test_lookup_of_missing_and_null_levels():
    assert lookup(REPORT, "iso_ts_15066.nope") is MISSING
    assert lookup({"a": None}, "a.b.c") is None
    assert lookup(REPORT, "m_c_by_distance.0.3") == 0.5


def test_wilson_interval():
    # 0/10 and 10/10 in closed form (z^2 / (n + z^2)), 5/10, and 81/263 of Newcombe (1998), Table II
    assert wilson(0, 10) == pytest.approx([0.0, 0.2775], abs=1e-4)
    assert wilson(5, 10) == pytest.approx([0.2366, 0.7634], abs=1e-4)
    assert wilson(10, 10) == pytest.approx([0.7225, 1.0], abs=1e-4)
    lo, hi = wilson(81, 263)
    assert lo == pytest.approx(0.2553, abs=1e-4) and hi == pytest.approx(0.3662, abs=1e-4)
    assert wilson(0, 0) == [0.0, 1.0]
    assert all(math.isfinite(x) for x in wilson(1, 1))
