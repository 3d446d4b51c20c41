"""tools/experiments (make demo's engine): its command line, and a short SIL-only run end to end."""
import json
import subprocess

import pytest

from cufftools import experiments

ROOT = experiments.ROOT


def test_bad_hil_runs_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as e:
        experiments.main(["--out", "/nonexistent", "--hil-runs", "approach,nope"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "--hil-runs: nope: choose from approach, approach_safecfg, impact" in err


def test_sil_only_run_writes_every_report_and_the_time_it_took(tmp_path):
    """--hil skip with 0.3 s scenarios: every scenario x mode reported, the summary ends with
    where the time went, and no HIL part is claimed."""
    r = subprocess.run([str(ROOT / "tools" / "experiments"), "--out", str(tmp_path), "--hil", "skip",
                        "--duration", "0.3"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    rep = json.loads((tmp_path / "report.json").read_text())
    want = {f"{s}/{m}" for s in experiments.SWEEP for m in experiments.MODES}
    assert set(rep["sil"]) == want and rep["hil"] == {}
    assert all(v["duration_s"] == pytest.approx(0.3, abs=0.002) for v in rep["sil"].values())
    summary = (tmp_path / "summary.md").read_text()
    tail = summary.split("## Where the time went", 1)[1]
    assert "- SIL sweep and its reports:" in tail and "- total:" in tail and "HIL runs" not in tail
    assert "experiments: time: SIL sweep and its reports" in r.stdout
