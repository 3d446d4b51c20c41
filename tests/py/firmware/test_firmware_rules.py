"""What the firmware logic may depend on, checked on the compiled objects of both builds:
nothing but itself, the generated cuff_fw pack/unpack code, the E2E module, memset/memcpy and
assert. So: no heap, no clock, no I/O, no OS; and in the fixed build no floating-point
routine (it is also compiled with -mgeneral-regs-only, where a float is a compile error)."""
import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
MODULES = ["firmware/tof/fw_tof", "firmware/cap/fw_cap", "firmware/diag/fw_mdiag",
           "firmware/node/fw_cfg", "firmware/node/fw_nmt", "firmware/node/fw_node",
           "firmware/node/fw_app", "proto/e2e/e2e_p11"]
ALLOWED = re.compile(r"^(fw_\w+|e2e_\w+|cuff_fw_\w+_(pack|unpack|init)|memset|memcpy|__assert_fail)$")


def undefined(obj):
    out = subprocess.run(["nm", "-u", str(obj)], capture_output=True, text=True, check=True).stdout
    return {line.split()[-1] for line in out.splitlines() if line.strip()}


@pytest.mark.parametrize("variant", ["fw-fixed", "fw-float"])
def test_firmware_depends_on_nothing_else(variant):
    for mod in MODULES:
        obj = ROOT / "build" / "obj" / variant / f"{mod}.o"
        if not obj.exists():
            pytest.fail(f"{obj} missing: run make")
        bad = sorted(s for s in undefined(obj) if not ALLOWED.match(s))
        assert not bad, f"{mod} ({variant}) uses {bad}"


def test_fixed_build_has_no_float_instructions():
    for mod in MODULES:
        obj = ROOT / "build" / "obj" / "fw-fixed" / f"{mod}.o"
        dis = subprocess.run(["objdump", "-d", str(obj)], capture_output=True, text=True,
                             check=True).stdout
        assert not re.search(r"%xmm|%ymm|cvt\w*s[sd]", dis), f"{mod}: float instruction"
    # The float build really is different (the same check finds its float code).
    dis = subprocess.run(["objdump", "-d", str(ROOT / "build/obj/fw-float/firmware/tof/fw_tof.o")],
                         capture_output=True, text=True, check=True).stdout
    assert re.search(r"%xmm", dis)


def test_fixed_node_binary_links_no_soft_float():
    syms = subprocess.run(["nm", str(ROOT / "build" / "bin" / "cuff-node")], capture_output=True,
                          text=True, check=True).stdout
    assert not re.search(r"__\w+[sd]f[23]\b|phys_range", syms)


def test_fixed_firmware_sources_do_not_include_geometry():
    for src in (ROOT / "firmware").rglob("*.[ch]"):
        if "mcu" in src.parts:
            continue
        assert "cuff_geom.h" not in src.read_text(), src
