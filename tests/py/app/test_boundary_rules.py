"""The boundary between the controller and the world, checked on the sources and on the
compiled objects (as tests/py/firmware/test_firmware_rules.py does for the firmware):

1. The control modules (host/kin, perception, qp, reactive, safecfg, impedance, pfl, ctrl, canrx,
   supervisor) include nothing of the simulator, of LCM or of the application, and their
   objects call no MuJoCo, LCM or telemetry function. (The programs beside a module, its
   *_main.c command line tool and *_json.c file I/O, are not the module.) A module folder
   includes no module above its own (USES), not even for a tool: the benchmarks, which
   compose several modules, are host/bench's, and no module folder holds one.
2. In host/, only the composition root sees sim/: robot-host's main, compose.c and the
   scenario configuration it loads (app_config), and the benchmark programs under host/bench
   (each its own composition: a scene to time the controller on).
3. The world contract (host/world/world.h) and the cuff bus contract (host/app/cuffbus.h)
   depend on nothing of sim/; a real robot's driver could implement them alone.
"""
import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
CONTROL = ["kin", "perception", "qp", "reactive", "safecfg", "impedance", "pfl", "ctrl", "canrx", "supervisor"]
COMPOSITION = {"host/app/robot_host_main.c", "host/app/compose.c", "host/app/compose.h",
               "host/app/compose_config.c", "host/app/compose_config.h"}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]', re.M)
# What a control module may include besides the C library: its own part of host/, the
# wire contracts the build generates from proto/ (cuff*.h) and proto/e2e.
CONTROL_OK = re.compile(r'^(host/(%s)/|cuff(_desc|_geom)?\.h$|proto/e2e/|[a-z0-9_/]+\.h$)' % "|".join(CONTROL))
FORBIDDEN = re.compile(r'^(sim/|lcm/|mujoco/|cuffsafe_|host/app/|host/world/|host/bench/|firmware/)')


TOOLS = re.compile(r"_(main|json)\.[ch]$")   # programs beside a module: its CLI, JSON I/O
# The modules each control module builds on (its folder's direct includes of host/, besides
# its own): every edge points down, so no module pulls in a higher one.
USES = {
    "kin": set(),
    "perception": {"kin"},
    "safecfg": {"kin", "perception"},
    "qp": set(),
    "reactive": {"qp"},
    "impedance": set(),
    "pfl": set(),
    "canrx": set(),
    "supervisor": {"canrx"},
    "ctrl": {"kin", "perception", "safecfg", "qp", "reactive", "impedance", "pfl"},
}


def sources(folder, tools=True):
    return sorted(p for p in (ROOT / folder).rglob("*") if p.suffix in (".c", ".h")
                  and (tools or not TOOLS.search(p.name)))


def includes(path):
    return INCLUDE.findall(path.read_text())


@pytest.mark.parametrize("module", CONTROL)
def test_control_modules_include_no_world_and_no_lcm(module):
    files = sources(f"host/{module}", tools=False)
    assert files, f"host/{module} has no sources"
    for f in files:
        for inc in includes(f):
            assert not FORBIDDEN.match(inc), f"{f.relative_to(ROOT)} includes {inc}"
            assert CONTROL_OK.match(inc), f"{f.relative_to(ROOT)} includes {inc}"


@pytest.mark.parametrize("module", CONTROL)
def test_control_modules_include_only_the_modules_below(module):
    assert set(USES) == set(CONTROL)
    for f in sources(f"host/{module}"):   # the tools beside the module too
        for inc in includes(f):
            m = re.match(r"host/([a-z_]+)/", inc)
            if m:
                assert m.group(1) in USES[module] | {module}, f"{f.relative_to(ROOT)} includes {inc}"


@pytest.mark.parametrize("module", CONTROL)
def test_no_benchmark_in_a_control_module(module):
    benches = [str(f.relative_to(ROOT)) for f in sources(f"host/{module}") if "bench" in f.name]
    assert not benches, f"benchmarks belong in host/bench: {benches}"


@pytest.mark.parametrize("module", CONTROL)
def test_control_objects_call_no_simulator_lcm_or_telemetry(module):
    objs = sorted(o for o in (ROOT / "build" / "obj" / "native" / "host" / module).glob("*.o")
                  if not TOOLS.search(o.name.replace(".o", ".c")))
    if not objs:
        pytest.fail(f"no objects of host/{module} in build/obj/native: run make")
    bad = re.compile(r"^(mj_|mju_|mjv_|lcm_|telem_|cuffsafe_|plant_|sens_|scen_|stim_)")
    for o in objs:
        out = subprocess.run(["nm", "-u", str(o)], capture_output=True, text=True, check=True).stdout
        used = [line.split()[-1] for line in out.splitlines() if line.strip()]
        wrong = sorted(s for s in used if bad.match(s))
        assert not wrong, f"{o.relative_to(ROOT)} calls {wrong}"


def test_only_the_composition_root_sees_sim():
    seen = set()
    for f in sources("host"):
        rel = str(f.relative_to(ROOT))
        if rel.startswith("host/bench/"):
            continue   # benchmark programs compose their own scene
        if any(inc.startswith("sim/") for inc in includes(f)):
            seen.add(rel)
    assert seen <= COMPOSITION, f"outside the composition root: {sorted(seen - COMPOSITION)}"
    assert "host/app/compose.c" in seen   # the rule checks something: compose does see sim/


def test_contracts_stand_alone():
    for rel in ("host/world/world.h", "host/app/cuffbus.h"):
        for inc in includes(ROOT / rel):
            assert not inc.startswith(("sim/", "mujoco/", "lcm/")), f"{rel} includes {inc}"
    assert includes(ROOT / "host/world/world.h") == ["stdint.h"]
