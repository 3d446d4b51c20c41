"""tools/mcu-test and the on-target runner: known outcomes must be reported as they are.

The self-test image (tests/unit/mcu/shim_selftest.c) has two passing and three failing tests;
its crash variant faults inside a test. If the runner or tools/mcu-test ever passed a failing
test, or took a crashed image for a pass, these fail.
"""
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
MACHINE = {"cm0plus": "mps2-an385", "cm4f": "mps2-an386"}

pytestmark = pytest.mark.skipif(
    shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None,
    reason="needs arm-none-eabi-gcc and qemu-system-arm (tools/deps/debian-packages.txt)")


@pytest.fixture(scope="module")
def selftest_images():
    r = subprocess.run(["make", "--no-print-directory", "mcu-selftest"], cwd=ROOT,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return ROOT / "build" / "mcu" / "selftest"


def run_mcu_test(*args):
    return subprocess.run([str(ROOT / "tools" / "mcu-test"), *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("core", ["cm0plus", "cm4f"])
def test_failures_are_counted(selftest_images, core):
    r = run_mcu_test("--no-build", selftest_images / f"shim_{core}.elf", MACHINE[core])
    assert r.returncode != 0
    lines = r.stdout.splitlines()
    assert lines[-1] == "mcu: 2 passed, 3 failed"
    # The failure messages carry the values, as cmocka's do.
    assert "v (-2) != 2 (2)" in r.stdout
    assert "differ at byte 2: 0x03 != 0x09" in r.stdout
    assert "[  FAILED  ] test_fail_float" in r.stdout
    assert "[       OK ] test_pass_after_failures" in r.stdout


@pytest.mark.parametrize("core", ["cm0plus", "cm4f"])
def test_crash_is_a_failure(selftest_images, core):
    r = run_mcu_test("--no-build", selftest_images / f"crash_{core}.elf", MACHINE[core])
    assert r.returncode != 0
    assert "FAULT: HardFault (exception 3)" in r.stdout
    assert r.stdout.splitlines()[-1] == "mcu: 0 passed, 1 failed"


def test_missing_image_is_a_failure(tmp_path):
    r = run_mcu_test("--no-build", tmp_path / "nothing.elf", "mps2-an385")
    assert r.returncode != 0
    assert r.stdout.splitlines()[-1] == "mcu: 0 passed, 1 failed"


def test_bad_arguments_exit_2():
    r = run_mcu_test("--timeout", "soon")
    assert r.returncode == 2
    assert "--timeout needs seconds" in r.stderr
    r = run_mcu_test("--no-build", "only-an-elf.elf")
    assert r.returncode == 2
    assert "ELF MACHINE pairs" in r.stderr
