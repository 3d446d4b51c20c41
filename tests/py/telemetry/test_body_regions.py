"""proto/body_regions.json is the one table of ISO/TS 15066 body regions: the report's
BODY_REGIONS and the C header the plant and controller include are both made from it."""
import json
import re
import subprocess
import sys

import bodyregions
import pytest
from conftest import ROOT
from telemetry import iso15066


def test_report_reads_the_shared_table():
    t = bodyregions.load()
    assert list(iso15066.BODY_REGIONS) == [r.name for r in t.regions]
    for r in t.regions:
        assert iso15066.BODY_REGIONS[r.name] == (r.description, r.quasi_static_force_n,
                                                 r.effective_mass_kg, r.spring_constant_n_per_mm)
    assert iso15066.TRANSIENT_FACTOR == t.transient_factor == 2.0
    assert iso15066.SOURCE == t.source
    # the four regions the report had before the table moved, unchanged
    assert iso15066.BODY_REGIONS["hand"] == ("hands and fingers", 140.0, 0.6, 75.0)
    assert iso15066.BODY_REGIONS["lower_arm"] == ("lower arms and wrist joints", 160.0, 2.0, 40.0)
    assert iso15066.BODY_REGIONS["upper_arm"] == ("upper arms and elbow joints", 150.0, 3.0, 30.0)
    assert iso15066.BODY_REGIONS["chest"] == ("chest", 140.0, 40.0, 25.0)
    assert iso15066.DEFAULT_REGION in iso15066.BODY_REGIONS


def test_c_header_matches_the_table(tmp_path):
    out = tmp_path / "body_regions.h"
    subprocess.run([sys.executable, str(ROOT / "proto/gen_body_regions.py"),
                    str(ROOT / "proto/body_regions.json"), str(out)], check=True)
    text = out.read_text()
    rows = re.findall(r'\{"(\w+)", "([^"]*)", ([\d.e+]+), ([\d.e+]+), ([\d.e+]+), ([\d.e+]+)\}', text)
    t = bodyregions.load()
    assert [row[0] for row in rows] == [r.name for r in t.regions]
    for row, r in zip(rows, t.regions):
        assert float(row[2]) == r.quasi_static_force_n
        assert float(row[3]) == 2.0 * r.quasi_static_force_n
        assert float(row[4]) == r.effective_mass_kg
        assert float(row[5]) == r.spring_constant_n_per_mm * 1e3  # N/m in C
    assert f"#define BODY_REGION_COUNT {len(t.regions)}u" in text
    assert '"none", "hand", ' in text


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["regions"][0].pop("effective_mass_kg"), "effective_mass_kg"),
    (lambda d: d["regions"][1].update(name="hand"), "name"),
    (lambda d: d["regions"][0].update(spring_constant_n_per_mm=-1), "spring_constant_n_per_mm"),
])
def test_malformed_table_is_refused(tmp_path, edit, message):
    doc = json.loads((ROOT / "proto/body_regions.json").read_text())
    edit(doc)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(bodyregions.BodyRegionError, match=message):
        bodyregions.load(bad)
