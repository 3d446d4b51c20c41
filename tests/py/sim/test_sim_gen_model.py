"""The cuff geometry the build adds to the model comes from proto/cuffs.json (via
proto/cuffdesc.py) and nowhere else; errors are named."""
import math
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET

import cuffdesc

ROOT = pathlib.Path(__file__).resolve().parents[3]

GEN = ROOT / "sim/models/gen_model.py"
ROBOT = ROOT / "sim/models/iiwa7.xml"


def gen(tmp_path, robot=ROBOT, cuffs=ROOT / "proto/cuffs.json"):
    out = tmp_path / "model.xml"
    p = subprocess.run([sys.executable, str(GEN), str(robot), str(cuffs), str(out)],
                       capture_output=True, text=True)
    return p, out


def test_sites_and_cuffs_follow_description(tmp_path):
    p, out = gen(tmp_path)
    assert p.returncode == 0, p.stderr
    root = ET.parse(out).getroot()
    bodies = {b.get("name"): b for b in root.iter("body")}
    cuffs = cuffdesc.load()
    assert sum(len(c.modules) for c in cuffs) == 32
    for c in cuffs:
        body = bodies[f"link{c.link}"]
        geom = [g for g in body.findall("geom") if g.get("name") == f"cuff{c.cuff}"]
        assert len(geom) == 1 and geom[0].get("type") == "cylinder"
        assert float(geom[0].get("size").split()[0]) == c.radius_m
        sites = {s.get("name"): s for s in body.findall("site")}
        for m in c.modules:
            s = sites[f"cuff{c.cuff}_m{m.index}"]
            pos = [float(v) for v in s.get("pos").split()]
            z = [float(v) for v in s.get("zaxis").split()]
            assert all(math.isclose(a, b, abs_tol=1e-15) for a, b in zip(pos, m.pos_m))
            assert all(math.isclose(a, b, abs_tol=1e-15) for a, b in zip(z, m.dir))


def test_changed_description_changes_model(tmp_path):
    text = (ROOT / "proto/cuffs.json").read_text().replace('"radius_m": 0.06', '"radius_m": 0.07')
    alt = tmp_path / "cuffs.json"
    alt.write_text(text)
    p, out = gen(tmp_path, cuffs=alt)
    assert p.returncode == 0, p.stderr
    site = [s for s in ET.parse(out).getroot().iter("site") if s.get("name") == "cuff3_m0"][0]
    x, y, _ = (float(v) for v in site.get("pos").split())
    assert math.isclose(math.hypot(x, y), 0.07, rel_tol=1e-12)


def test_errors_are_named(tmp_path):
    robot = tmp_path / "robot.xml"
    robot.write_text(ROBOT.read_text().replace('name="link5"', 'name="linkV"'))
    p, _ = gen(tmp_path, robot=robot)
    assert p.returncode == 1 and "cuff 2: the model has no body 'link5'" in p.stderr
    bad = tmp_path / "cuffs.json"
    bad.write_text('{"cuffs": [{"cuff": 1}]}')
    p, _ = gen(tmp_path, cuffs=bad)
    assert p.returncode == 1 and "missing field 'link'" in p.stderr
