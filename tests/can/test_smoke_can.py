"""SocketCAN smoke tests on vcan0: can-utils and python-can see each other's frames exactly.

Run natively where the kernel has vcan (tools/vcan-up), else inside tools/canvm.
"""
import json
import pathlib
import subprocess
import sys
import threading
import time

import can
import pytest

pytestmark = pytest.mark.vcan

CHANNEL = "vcan0"


@pytest.fixture
def bus():
    with can.Bus(interface="socketcan", channel=CHANNEL, receive_own_messages=False) as b:
        yield b


def test_cansend_frame_reaches_python_can(bus):
    subprocess.run(["cansend", CHANNEL, "123#DEADBEEF0102"], check=True, timeout=10)
    msg = bus.recv(timeout=5.0)
    assert msg is not None, "python-can received nothing from cansend"
    assert msg.arbitration_id == 0x123 and not msg.is_extended_id
    assert msg.dlc == 6 and bytes(msg.data) == bytes.fromhex("DEADBEEF0102")


def test_cansend_extended_id_reaches_python_can(bus):
    subprocess.run(["cansend", CHANNEL, "1ABCDE01#00FF"], check=True, timeout=10)
    msg = bus.recv(timeout=5.0)
    assert msg is not None and msg.is_extended_id
    assert msg.arbitration_id == 0x1ABCDE01 and bytes(msg.data) == b"\x00\xff"


def test_python_can_frame_reaches_candump(bus):
    # candump is bound once it prints a marker frame we keep sending (a fixed 0.5 s sleep for
    # its start is not enough in the emulated VM on a loaded machine); then exactly our two
    # frames must follow the markers.
    dump = subprocess.Popen(["stdbuf", "-oL", "candump", "-L", CHANNEL], stdout=subprocess.PIPE, text=True)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(line.split()[-1] for line in dump.stdout), daemon=True)
    reader.start()
    marker = can.Message(arbitration_id=0x555, data=b"\x55", is_extended_id=False)
    end = time.monotonic() + 60
    while "555#55" not in lines and time.monotonic() < end:
        bus.send(marker)
        time.sleep(0.05)
    assert "555#55" in lines, "candump printed nothing within 60 s"
    bus.send(can.Message(arbitration_id=0x7FF, data=bytes(range(8)), is_extended_id=False))
    bus.send(can.Message(arbitration_id=0x010, data=b"", is_extended_id=False))
    end = time.monotonic() + 30
    while lines[-1:] != ["010#"] and time.monotonic() < end:
        time.sleep(0.05)
    dump.terminate()
    dump.wait(timeout=10)
    reader.join(timeout=10)
    after = lines[max(i for i, x in enumerate(lines) if x == "555#55") + 1:]
    assert after == ["7FF#0001020304050607", "010#"]


def test_both_buses_are_up():
    out = subprocess.run(["ip", "-br", "link", "show", "type", "vcan"], capture_output=True, text=True, check=True).stdout
    names = {line.split()[0] for line in out.splitlines()}
    assert {"vcan0", "vcan1"} <= names


def test_lcm_between_processes_on_this_host():
    """In the CAN VM the loopback carries multicast, so LCM's default transport works directly."""
    pair = pathlib.Path(__file__).resolve().parent.parent / "py" / "smoke" / "lcm_pair.py"
    prefix = [] if _in_vm() else [str(pair.parents[3] / "tools" / "netns-run"), "--"]
    r = subprocess.run(prefix + [sys.executable, str(pair), "pair"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    got = [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]
    assert [g["detail"] for g in got] == ["message 0", "message 1", "message 2"]


def _in_vm():
    try:
        return "virtme" in pathlib.Path("/proc/cmdline").read_text()
    except OSError:
        return False
