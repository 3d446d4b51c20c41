"""imp-step's line protocol: one answer per line, malformed lines named, the tool goes on."""
import json
import math

import numpy as np

from imp_oracle import NJ, run_imp_step, step_json

Z = [0.0] * NJ
GOOD_STEP = step_json(Z, Z, Z, Z, Z, np.eye(NJ), [math.inf] * NJ)
GOOD = json.dumps({"steps": [GOOD_STEP]})


def test_answer_format():
    out, rc, _ = run_imp_step([GOOD])
    assert rc == 0
    r = out[0]
    assert set(r) == {"steps", "n_refused", "n_bad_dist", "n_bad_input", "n_damp_fallback"}
    s = r["steps"][0]
    assert s["status"] == "ok" and s["k"] == [1000.0] * NJ and s["tank"] == 0.2
    assert len(s["d"]) == NJ and all(len(row) == NJ for row in s["d"])


def bad_step(**over):
    st = dict(GOOD_STEP)
    st.update(over)
    return json.dumps({"steps": [st]})


def test_malformed_lines_named_and_skipped():
    bad = [
        ('{"steps": [', "malformed JSON"),
        ('[1, 2]', "want a JSON object"),
        (json.dumps({"steps": []}), "\"steps\": want an array of 1..1000000"),
        (json.dumps({"step": [GOOD_STEP]}), "unknown key 'step'"),
        (bad_step(q=[0.0] * 6), "steps[0].q: want an array of 7 numbers"),
        (bad_step(dist=["far"] + [None] * 6), "steps[0].dist: want numbers or null"),
        (bad_step(M=[[1.0] * 7] * 6), "steps[0].M: want 7 rows of 7 numbers"),
        (bad_step(M=[[1.0] * 7] * 6 + [[1.0] * 5]), "steps[0].M[6]: want an array of 7 numbers"),
        (bad_step(dt_us=0), "steps[0].dt_us: want an integer 1..1000000"),
        (bad_step(mode="soft"), "steps[0].mode: want \"variable\""),
        (bad_step(qq=Z), "steps[0]: unknown key 'qq'"),
        (json.dumps({"steps": [{"q": Z}]}), "steps[0]: missing \"M\""),
        (json.dumps({"settings": {"zeta": -1}, "steps": [GOOD_STEP]}), "zeta must be finite and >= 0"),
        (json.dumps({"settings": {"t_init": 1.0}, "steps": [GOOD_STEP]}), "tank.t_init_j must lie in"),
        (json.dumps({"settings": {"k_low": 2000}, "steps": [GOOD_STEP]}), "k_high_nm_rad must be"),
        (json.dumps({"settings": {"damping": "lots"}, "steps": [GOOD_STEP]}), "settings.damping"),
        (json.dumps({"settings": {"tank_on": 1}, "steps": [GOOD_STEP]}), "settings.tank_on: want true or false"),
        (json.dumps({"settings": {"kp": 1}, "steps": [GOOD_STEP]}), "settings: unknown key 'kp'"),
        (json.dumps({"settings": {"armature": [0.1] * 6}, "steps": [GOOD_STEP]}),
         "settings.armature: want an array of 7 numbers"),
        (json.dumps({"settings": {"armature": [-0.1] * 7}, "steps": [GOOD_STEP]}),
         "armature_kgm2 entries must be finite and >= 0"),
    ]
    lines = []
    for text, _ in bad:
        lines += [text, GOOD]
    out, rc, err = run_imp_step(lines)
    assert rc == 1
    assert len(out) == len(lines)
    for i, (_, why) in enumerate(bad):
        assert why in out[2 * i].get("error", ""), (out[2 * i], why)
        assert f"line {2 * i + 1}:" in out[2 * i]["error"]
        assert out[2 * i + 1]["steps"][0]["status"] == "ok"
        assert f"line {2 * i + 1}:" in err


def test_non_spd_mass_falls_back_and_is_counted():
    M = np.eye(NJ)
    M[0, 1] = M[1, 0] = 1.5          # positive diagonal, indefinite
    st = step_json(Z, [0.1] + Z[1:], Z, Z, Z, M, [math.inf] * NJ)
    out, rc, _ = run_imp_step([json.dumps({"settings": {"armature": Z}, "steps": [st, st]})])
    assert rc == 0
    assert out[0]["n_damp_fallback"] == 2
    assert out[0]["steps"][0]["d"][0][1] == 0.0          # the diagonal rule was used


def test_nonpositive_mass_diagonal_is_bad_input():
    M = np.eye(NJ)
    M[3, 3] = 0.0
    st = step_json(Z, Z, Z, Z, Z, M, [math.inf] * NJ)
    out, rc, _ = run_imp_step([json.dumps({"steps": [st]})])
    assert rc == 0
    assert out[0]["steps"][0]["status"] == "bad_input" and out[0]["n_bad_input"] == 1
