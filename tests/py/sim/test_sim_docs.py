"""docs/plant.md documents every scenario key the loaders accept (the world's, sim/scenario/scen.c,
and the controller's, host/config/host_config.c) and which module owns each section, and every
shipped scenario uses only documented sections."""
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[3]


def test_every_key_documented():
    doc = (ROOT / "docs/plant.md").read_text()
    owners = {"sim/scenario/scen.c": {"scenario", "robot", "sensors"},
              "host/config/host_config.c": {"impedance", "controller", "trajectory"}}
    n_keys = 0
    for path, expected in owners.items():
        src = (ROOT / path).read_text()
        keys = re.findall(r'\{"([a-z_0-9]+)", IK_[A-Z0-9]+,', src)
        n_keys += len(keys)
        missing = [k for k in keys if f"`{k}`" not in doc]
        assert not missing, f"keys of {path} not in docs/plant.md: {missing}"
        sections = set(re.findall(r'!strcmp\(section, "([a-z]+)"\)', src))
        assert sections == expected, path
        for s in sections:
            assert f"`[{s}]`" in doc, s
        # the owner table names the module beside its sections
        owner = "`" + path.rsplit(".", 1)[0] + ".{h,c}`"
        rows = [l for l in doc.splitlines() if l.startswith("| ") and owner in l]
        assert any(all(f"`[{s}]`" in r for s in sections) for r in rows), (path, rows)
    assert n_keys > 30


def test_shipped_scenarios_use_documented_sections():
    doc = (ROOT / "docs/plant.md").read_text()
    for ini in sorted((ROOT / "sim/scenarios").glob("*.ini")):
        for sec in re.findall(r"^\[([a-z0-9]+)\]", ini.read_text(), re.M):
            name = "obstacle0" if sec.startswith("obstacle") else sec
            assert f"`[{name}]`" in doc, (ini.name, sec)
