"""Two LCM processes on the default udpm transport: one publishes, the other receives.

usage: lcm_pair.py pair            start a subscriber process, then publish; print what arrived
       lcm_pair.py sub N           receive N events on channel SMOKE_EVENT, print them as JSON lines
Run inside a private network namespace (tools/netns-run) or the CAN VM.
"""
import json
import subprocess
import sys
import time

import lcm
from cuffsafe import event_t

CHANNEL = "SMOKE_EVENT"


def sub(n):
    lc = lcm.LCM()  # default URL: udpm://239.255.76.67:7667?ttl=0
    got = []

    def handler(_channel, data):
        m = event_t.decode(data)
        got.append({"utime": m.utime, "kind": m.kind, "node": m.node,
                    "detect_latency_ms": m.detect_latency_ms, "detail": m.detail})

    lc.subscribe(CHANNEL, handler)
    print("ready", flush=True)
    deadline = time.monotonic() + 10.0
    while len(got) < n and time.monotonic() < deadline:
        lc.handle_timeout(200)
    for g in got:
        print(json.dumps(g), flush=True)
    return 0 if len(got) == n else 1


def pair():
    child = subprocess.Popen([sys.executable, __file__, "sub", "3"], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "ready"
    lc = lcm.LCM()
    for i in range(3):
        m = event_t()
        m.utime, m.kind, m.node, m.detect_latency_ms, m.detail = 1000 * i, "smoke", i + 1, 0.5 * i, f"message {i}"
        lc.publish(CHANNEL, m.encode())
        time.sleep(0.05)
    out, _ = child.communicate(timeout=15)
    sys.stdout.write(out)
    return child.returncode


if __name__ == "__main__":
    if sys.argv[1:2] == ["pair"]:
        sys.exit(pair())
    if sys.argv[1:2] == ["sub"]:
        sys.exit(sub(int(sys.argv[2])))
    print(__doc__, file=sys.stderr)
    sys.exit(2)
