"""Add the cuffs of proto/cuffs.json to the robot model (never edit the output by hand).

Reads the robot-only MJCF (sim/models/iiwa7.xml) and the cuff description, and writes a model
with, in each cuff's link body: a cylinder geom (collision + visual) spanning the cuff's rings,
and one site per sensing module at its position, z axis along its viewing direction. Names:
geom  cuff<C>, site  cuff<C>_m<M>  (C as in the description, M the module index, 0-based).

With --body-regions, the model also gets one body-region surrogate per obstacle slot (an
ISO/TS 15066 two-body contact, docs/plant.md "Body-region obstacles"), appended after every
other body so that the ids of everything else are those of the plain model:
  body obs<K>_body   mocap anchor (the body region's support; parked like an unused slot)
  body obs<K>_mh     the body region's effective mass m_H, slide joint obs<K>_recoil along the
                     recoil direction (a weak return spring), child of the anchor
  body obs<K>_skin   the contact face, slide joint obs<K>_spring (stiffness = the region's
                     spring constant k: the force in it is what a load cell reads), geom
                     obs<K>_skin (the robot touches this), child of obs<K>_mh
Masses, stiffness, axes, shape and collision are set by the plant at reset
(sim/plant/plant_body.c); the values here are placeholders and the slot is inert (no contact).
The plant loads this variant only for a scenario with a body-region obstacle, so scenarios
without one run on the plain model, bit for bit as before.

With --striker OUT_XML alone: the plain-mass test rig (tests/unit/sim/test_body_region.c): a
free mass on a slide joint along +x (joint "striker", body "striker", sphere geom) and body-region
slot 0 facing it, no robot.

usage: gen_model.py [--body-regions] ROBOT_XML CUFFS_JSON OUT_XML
       gen_model.py --striker OUT_XML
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


N_OBSTACLE_SLOTS = 8  # as the obs0..obs7 mocap bodies of iiwa7.xml, SCEN_OBST_MAX


def add_body_region_slot(worldbody, k):
    """The surrogate bodies of obstacle slot k (see the module doc), parked and inert."""
    anchor = ET.SubElement(worldbody, "body", name=f"obs{k}_body", mocap="true", pos="0 0 -10")
    mh = ET.SubElement(anchor, "body", name=f"obs{k}_mh")
    free = dict(type="slide", axis="1 0 0", limited="false", damping="0", frictionloss="0",
                armature="0", stiffness="0")  # not the robot's joint defaults
    ET.SubElement(mh, "joint", name=f"obs{k}_recoil", **free)
    ET.SubElement(mh, "inertial", pos="0 0 0", mass="1", diaginertia="1e-3 1e-3 1e-3")
    skin = ET.SubElement(mh, "body", name=f"obs{k}_skin")
    ET.SubElement(skin, "joint", name=f"obs{k}_spring", **free)
    ET.SubElement(skin, "inertial", pos="0 0 0", mass="0.1", diaginertia="1e-4 1e-4 1e-4")
    ET.SubElement(skin, "geom", name=f"obs{k}_skin", type="sphere", size="0.05", contype="0",
                  conaffinity="0", group="5", rgba="0.9 0.6 0.5 0.6")


def add_body_regions(root):
    worldbody = root.find("worldbody")
    for k in range(N_OBSTACLE_SLOTS):
        add_body_region_slot(worldbody, k)


STRIKER_XML = """<mujoco model="body_region_striker">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81"/>
  <worldbody>
    <body name="striker" pos="0 0 1">
      <joint name="striker" type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
      <geom name="striker" type="sphere" size="0.02" contype="1" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
"""


def write_striker(out_xml):
    root = ET.fromstring(STRIKER_XML)
    add_body_region_slot(root.find("worldbody"), 0)
    out = pathlib.Path(out_xml)
    out.parent.mkdir(parents=True, exist_ok=True)
    ET.ElementTree(root).write(out, encoding="unicode")
    return 0


def main(argv):
    if len(argv) == 3 and argv[1] == "--striker":
        return write_striker(argv[2])
    body_regions = len(argv) == 5 and argv[1] == "--body-regions"
    if body_regions:
        argv = argv[:1] + argv[2:]
    if len(argv) != 4:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    try:
        cuffs = cuffdesc.load(argv[2])
        tree = ET.parse(argv[1])
        add_cuffs(tree.getroot(), cuffs)
        if body_regions:
            add_body_regions(tree.getroot())
    except (cuffdesc.CuffDescError, ET.ParseError, OSError) as exc:
        print(f"gen_model: {exc}", file=sys.stderr)
        return 1
    out = pathlib.Path(argv[3])
    out.parent.mkdir(parents=True, exist_ok=True)
    tree.write(out, encoding="unicode")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
