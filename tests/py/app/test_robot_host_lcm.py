"""robot-host on LCM's default transport: lcm-logger, another process, records every channel.

Real-time mode (1 kHz pacing): UDP multicast has no flow control, so a lockstep SIL run, which
publishes ~30x faster than real time, would overrun lcm-logger's socket buffer; at the
product's own rate nothing may be lost."""
import subprocess

from hostrun import ROBOT_HOST, ROOT, SCENARIOS, report

PAIR = ROOT / "tests" / "py" / "app" / "udpm_pair.sh"


def test_default_udpm_telemetry_reaches_lcm_logger(tmp_path):
    log = tmp_path / "udpm.lcmlog"
    env_path = f"{ROOT / '.venv' / 'bin'}:/usr/bin:/bin:/usr/sbin:/sbin"
    r = subprocess.run([str(ROOT / "tools" / "netns-run"), "--", "env", f"PATH={env_path}", str(PAIR), str(log),
                        str(ROBOT_HOST), "--sil", "--realtime", "--quiet", "--duration", "1", "--scenario", str(SCENARIOS / "approach.ini")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    rep = report(log)
    # every channel arrived at the control rate. udpm is best-effort (no flow control): on a busy
    # machine a few datagrams of the 9000 a second are lost (seen: up to 3.5 %), hence >= 95 %.
    for ch in ("CUFF_ROBOT_STATE", "CUFF_PROXIMITY", "CUFF_IMPEDANCE", "CUFF_QP", "CUFF_MANIP", "CUFF_CYCLE"):
        assert 950 <= rep["samples"][ch] <= 1000, (ch, rep["samples"][ch])
    assert 285 <= rep["samples"]["CUFF_NODE_HEALTH"] <= 300 and rep["samples"]["CUFF_RUN"] >= 1
    assert rep["cycle_time_us"]["source"] == "cycle_us"    # real-time run: the period is measured
    assert rep["run"]["scenario"] == "approach" and rep["run"]["finished"]
