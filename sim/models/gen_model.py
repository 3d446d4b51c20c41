"""Add the cuffs of proto/cuffs.json to the robot model (never edit the output by hand).

Reads the robot-only MJCF (sim/models/iiwa7.xml) and the cuff description, and writes a model
with, in each cuff's link body: a cylinder geom (collision + visual) spanning the cuff's rings,
and one site per sensing module at its position, z axis along its viewing direction. Names:
geom  cuff<C>, site  cuff<C>_m<M>  (C as in the description, M the module index, 0-based).

usage: gen_model.py ROBOT_XML CUFFS_JSON OUT_XML
"""
import pathlib
import sys
import xml.etree.ElementTree as ET

import cuffdesc  # proto/cuffdesc.py, installed into the venv with the tools (pyproject.toml)

# The cuff shell reaches this far beyond its outermost rings along the link axis (m).
CUFF_RIM_M = 0.025


def _fmt(*vals):
    return " ".join("%.17g" % v for v in vals)


def add_cuffs(root, cuffs):
    bodies = {b.get("name"): b for b in root.iter("body")}
    for c in cuffs:
        body = bodies.get(f"link{c.link}")
        if body is None:
            raise cuffdesc.CuffDescError(f"cuff {c.cuff}: the model has no body 'link{c.link}'")
        zs = [m.pos_m[2] for m in c.modules]
        z0, z1 = min(zs) - CUFF_RIM_M, max(zs) + CUFF_RIM_M
        ET.SubElement(body, "geom", name=f"cuff{c.cuff}", type="cylinder",
                      pos=_fmt(0.0, 0.0, 0.5 * (z0 + z1)), size=_fmt(c.radius_m, 0.5 * (z1 - z0)),
                      rgba="0.2 0.2 0.25 1")
        for m in c.modules:
            ET.SubElement(body, "site", name=f"cuff{c.cuff}_m{m.index}", pos=_fmt(*m.pos_m),
                          zaxis=_fmt(*m.dir))


def main(argv):
    if len(argv) != 4:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    try:
        cuffs = cuffdesc.load(argv[2])
        tree = ET.parse(argv[1])
        add_cuffs(tree.getroot(), cuffs)
    except (cuffdesc.CuffDescError, ET.ParseError, OSError) as exc:
        print(f"gen_model: {exc}", file=sys.stderr)
        return 1
    out = pathlib.Path(argv[3])
    out.parent.mkdir(parents=True, exist_ok=True)
    tree.write(out, encoding="unicode")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
