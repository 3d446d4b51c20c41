"""make firmware-size: both product images build, fit the node budget, fixed has no float."""
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
SIZE = ROOT / "firmware" / "mcu" / "mcu_size.py"

pytestmark = pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None,
                                reason="needs arm-none-eabi-gcc (gcc-arm-none-eabi)")


@pytest.fixture(scope="module")
def size_output():
    r = subprocess.run(["make", "--no-print-directory", "firmware-size"], cwd=ROOT,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def figures(out, elf):
    m = re.search(rf"{re.escape(elf)}: flash (\d+) B .*, RAM (\d+) B", out)
    assert m, out
    return int(m.group(1)), int(m.group(2))


@pytest.mark.parametrize("elf", ["build/mcu/cuff_fixed_cm0plus.elf", "build/mcu/cuff_float_cm4f.elf"])
def test_images_fit_the_budget(size_output, elf):
    flash, ram = figures(size_output, elf)
    assert 4096 < flash <= 32 * 1024      # real code, not an empty image
    assert 1536 < ram <= 8 * 1024         # stack reserve plus the node's state
    assert "OVER BUDGET" not in size_output


def test_fixed_image_links_no_float(size_output):
    assert "build/mcu/cuff_fixed_cm0plus.elf: no floating-point routine linked" in size_output
    nm = subprocess.run(["arm-none-eabi-nm", str(ROOT / "build/mcu/cuff_fixed_cm0plus.elf")],
                        capture_output=True, text=True, check=True).stdout
    assert not re.search(r"__aeabi_[fd]", nm)
    # And it is the node: the firmware's entry points are in it.
    for sym in ("fw_app_step", "fw_node_process", "fdcan_isr", "Reset_Handler"):
        assert re.search(rf"\b{sym}\b", nm), sym


def test_cores_are_the_chosen_ones(size_output):
    for elf, arch, fp in (("cuff_fixed_cm0plus.elf", "v6S-M", None),
                          ("cuff_float_cm4f.elf", "v7E-M", "VFPv4-D16")):
        attrs = subprocess.run(["arm-none-eabi-readelf", "-A", str(ROOT / "build/mcu" / elf)],
                               capture_output=True, text=True, check=True).stdout
        assert f"Tag_CPU_arch: {arch}" in attrs, attrs
        if fp:
            assert "Tag_ABI_VFP_args: VFP registers" in attrs  # hard-float calling convention
        else:
            assert "Tag_FP_arch" not in attrs


def test_size_check_catches_float_and_overflow(size_output):
    # The cm0plus self-test image multiplies floats in software: the check must see it.
    subprocess.run(["make", "--no-print-directory", "mcu-selftest"], cwd=ROOT, check=True,
                   capture_output=True, timeout=600)
    r = subprocess.run([sys.executable, str(SIZE), str(ROOT / "build/mcu/selftest/shim_cm0plus.elf:nofloat")],
                       capture_output=True, text=True)
    assert r.returncode == 1
    assert "FLOAT ROUTINES LINKED" in r.stdout and "__aeabi_fmul" in r.stdout
    r = subprocess.run([sys.executable, str(SIZE), "--flash-kib", "4",
                        str(ROOT / "build/mcu/cuff_fixed_cm0plus.elf")], capture_output=True, text=True)
    assert r.returncode == 1 and "OVER BUDGET" in r.stdout
    r = subprocess.run([sys.executable, str(SIZE), "/nonexistent.elf"], capture_output=True, text=True)
    assert r.returncode == 2 and "/nonexistent.elf" in r.stderr


@pytest.mark.parametrize("elf", ["cuff_fixed_cm0plus.elf", "cuff_float_cm4f.elf"])
def test_vector_table_boots_the_part(size_output, tmp_path, elf):
    """Word 0 = initial SP at the top of the 8 KiB RAM budget, word 1 = Reset_Handler (Thumb)."""
    path = ROOT / "build" / "mcu" / elf
    binfile = tmp_path / "image.bin"
    subprocess.run(["arm-none-eabi-objcopy", "-O", "binary", "-j", ".isr_vector", str(path),
                    str(binfile)], check=True)
    words = [int.from_bytes(binfile.read_bytes()[i:i + 4], "little") for i in range(0, 8, 4)]
    assert words[0] == 0x20000000 + 8 * 1024
    nm = subprocess.run(["arm-none-eabi-nm", str(path)], capture_output=True, text=True,
                        check=True).stdout
    reset = next(int(line.split()[0], 16) for line in nm.splitlines()
                 if line.split()[-1] == "Reset_Handler")
    assert words[1] == reset | 1                  # Thumb bit set, as M-profile requires
    assert 0x08000000 <= reset < 0x08000000 + 32 * 1024
