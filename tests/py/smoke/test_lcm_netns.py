"""LCM smoke test: a message published by one process is received by another, inside a private
network namespace made by tools/netns-run (LCM's default udpm transport, ttl=0)."""
import json
import pathlib
import subprocess
import sys

from conftest import ROOT

PAIR = pathlib.Path(__file__).with_name("lcm_pair.py")


def _run_pair(prefix):
    r = subprocess.run(prefix + [sys.executable, str(PAIR), "pair"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]


def test_lcm_message_crosses_processes_in_netns():
    got = _run_pair([str(ROOT / "tools" / "netns-run"), "--"])
    assert [g["node"] for g in got] == [1, 2, 3]
    assert got[2] == {"utime": 2000, "kind": "smoke", "node": 3, "detect_latency_ms": 1.0, "detail": "message 2"}


def test_netns_is_private():
    r = subprocess.run([str(ROOT / "tools" / "netns-run"), "--", "ip", "-o", "link"],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    names = [line.split(":")[1].strip() for line in r.stdout.splitlines()]
    assert names == ["lo"], f"namespace must hold only loopback, has {names}"


def test_netns_run_usage_error():
    r = subprocess.run([str(ROOT / "tools" / "netns-run")], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "usage" in r.stderr
