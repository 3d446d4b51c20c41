"""cuff-node command line: usage and exit 2 on bad arguments, --help, and a clear runtime
error (exit 1) when SocketCAN or the interface is missing. Needs no CAN bus."""
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
NODE = ROOT / "build" / "bin" / "cuff-node"


def run(*args):
    if not NODE.exists():
        pytest.fail(f"{NODE} missing: run make")
    return subprocess.run([str(NODE), *args], capture_output=True, text=True, timeout=20)


@pytest.mark.parametrize("args,what", [
    ([], "missing --cuff"),
    (["--cuff", "0", "--bus", "vcan0", "--stim", "vcan1"], "--cuff wants 1..3"),
    (["--cuff", "4", "--bus", "vcan0", "--stim", "vcan1"], "--cuff wants 1..3"),
    (["--cuff", "1x", "--bus", "vcan0", "--stim", "vcan1"], "--cuff wants 1..3"),
    (["--cuff", "1", "--stim", "vcan1"], "missing --bus"),
    (["--cuff", "1", "--bus", "vcan0", "--stim"], "missing value after"),
    (["--cuff", "1", "--bus", "vcan0", "--stim", "vcan1", "--fast"], "unknown argument '--fast'"),
    (["--cuff", "1", "--bus", "vcan0", "--stim", "vcan1", "--clock", "sun"], "--clock wants"),
])
def test_bad_arguments_exit_2_with_usage(args, what):
    p = run(*args)
    assert p.returncode == 2
    assert what in p.stderr
    assert "usage: cuff-node" in p.stderr
    assert p.stdout == ""


def test_help():
    p = run("--help")
    assert p.returncode == 0
    assert "--cuff N" in p.stdout and "--fixed|--float" in p.stdout


def test_float_build_help_names_itself():
    p = run("--float", "--help")  # --help wins before the exec
    assert p.returncode == 0
    float_bin = ROOT / "build" / "bin" / "cuff-node-float"
    q = subprocess.run([str(float_bin), "--help"], capture_output=True, text=True)
    assert "This binary is the float build" in q.stdout


def test_missing_interface_is_runtime_error():
    p = run("--cuff", "1", "--bus", "nosuchcan0", "--stim", "vcan1")
    assert p.returncode == 1
    assert "nosuchcan0" in p.stderr or "SocketCAN" in p.stderr
