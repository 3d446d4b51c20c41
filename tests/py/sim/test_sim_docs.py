"""docs/plant.md documents every scenario key the loader accepts, and every shipped scenario
uses only documented sections."""
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[3]


def test_every_key_documented():
    src = (ROOT / "sim/scenario/scen.c").read_text()
    doc = (ROOT / "docs/plant.md").read_text()
    keys = re.findall(r'\{"([a-z_0-9]+)", K_[A-Z0-9]+,', src)
    assert len(keys) > 30
    missing = [k for k in keys if f"`{k}`" not in doc]
    assert not missing, f"keys not in docs/plant.md: {missing}"
    sections = set(re.findall(r'!strcmp\(section, "([a-z]+)"\)', src))
    assert {"scenario", "impedance", "controller", "trajectory", "robot", "sensors"} <= sections
    for s in sections:
        assert f"`[{s}]`" in doc, s


def test_shipped_scenarios_use_documented_sections():
    doc = (ROOT / "docs/plant.md").read_text()
    for ini in sorted((ROOT / "sim/scenarios").glob("*.ini")):
        for sec in re.findall(r"^\[([a-z0-9]+)\]", ini.read_text(), re.M):
            name = "obstacle0" if sec.startswith("obstacle") else sec
            assert f"`[{name}]`" in doc, (ini.name, sec)
