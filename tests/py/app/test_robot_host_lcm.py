"""robot-host on LCM's default transport: lcm-logger, another process, records every channel.

Real-time mode (1 kHz pacing): UDP multicast has no flow control, so a lockstep SIL run, which
publishes ~30x faster than real time, would overrun lcm-logger's socket buffer; at the
product's own rate nothing may be lost."""
import json
import pathlib
import re
import subprocess

from hostrun import ROBOT_HOST, ROOT, SCENARIOS, report

PAIR = ROOT / "tests" / "py" / "app" / "udpm_pair.sh"


def test_default_udpm_telemetry_reaches_lcm_logger(tmp_path):
    log = tmp_path / "udpm.lcmlog"
    env_path = f"{ROOT / '.venv' / 'bin'}:/usr/bin:/bin:/usr/sbin:/sbin"
    r = subprocess.run([str(ROOT / "tools" / "netns-run"), "--", "env", f"PATH={env_path}", str(PAIR), str(log),
                        str(ROBOT_HOST), "--sil", "--realtime", "--duration", "1", "--scenario", str(SCENARIOS / "approach.ini")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    rep = report(log)
    # Every message robot-host published reached a subscriber on LCM's default transport, and
    # what it did not publish it counted: a real-time run never waits for its telemetry, so on
    # a busy machine the writer thread's ring may overflow, and those drops are the summary's
    # "telemetry failures" (the receivers' 8 MiB buffer, capped by net.core.rmem_max, holds
    # ~0.5 s of traffic). Counted by udpm_count.py, whose LCM queue is unbounded: lcm-logger's
    # is LCM's default 30 messages, which a burst can overrun (udpm_pair.sh).
    m = re.search(r"telemetry failures (\d+)", r.stderr)
    assert m, r.stderr
    dropped = int(m.group(1))
    got = json.loads(pathlib.Path(f"{log}.counts.json").read_text())["channels"]
    expected = {"CUFF_ROBOT_STATE": 1000, "CUFF_PROXIMITY": 1000, "CUFF_IMPEDANCE": 1000, "CUFF_QP": 1000,
                "CUFF_MANIP": 1000, "CUFF_CYCLE": 1000, "CUFF_NODE_HEALTH": 300}
    missing = {ch: n - got.get(ch, 0) for ch, n in expected.items()}
    assert all(v >= 0 for v in missing.values()), got
    udp = [ln for ln in r.stderr.splitlines() if ln.startswith("Udp:")]
    assert sum(missing.values()) <= dropped, (missing, dropped, udp)
    # lcm-logger's log is a whole run the report reads
    assert all(rep["samples"][ch] > 0 for ch in expected), rep["samples"]
    assert rep["samples"]["CUFF_RUN"] >= 1
    assert rep["cycle_time_us"]["source"] == "cycle_us"    # real-time run: the period is measured
    assert rep["run"]["scenario"] == "approach" and rep["run"]["finished"]
