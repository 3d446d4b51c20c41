"""The generated Java types decode a log recorded by Python, and tools/lcm-spy puts them on the classpath.

DecodeLog.java finds each message's type by fingerprint with lcm-spy's own type database
(lcm.spy.LCMTypeDatabase scans the classpath), which is what lcm-spy does; the GUI itself cannot
run headless here, so tools/lcm-spy is checked with LCM_SPY pointing at a stand-in launcher,
and with the real one's --help.
"""
import os
import pathlib
import subprocess

import pytest

import telemetry_synth as synth

ROOT = pathlib.Path(__file__).resolve().parents[3]
HERE = pathlib.Path(__file__).resolve().parent
TYPES_JAR = ROOT / "build" / "gen" / "lcm" / "cuffsafe-types.jar"
LCM_JAR = next((ROOT / ".venv" / "lib").glob("python3*/site-packages/share/java/lcm.jar"))
SPY = ROOT / "tools" / "lcm-spy"


@pytest.fixture(scope="module")
def decoder(tmp_path_factory):
    assert TYPES_JAR.is_file(), f"{TYPES_JAR} missing: run 'make build/gen/lcm/cuffsafe-types.jar'"
    out = tmp_path_factory.mktemp("javac")
    subprocess.run(["javac", "-Xlint:all", "-Werror", "-d", str(out), "-cp", str(LCM_JAR), str(HERE / "DecodeLog.java")],
                   check=True, timeout=120)
    return out


def decode(decoder, log, with_types=True):
    cp = [str(LCM_JAR), str(decoder)] + ([str(TYPES_JAR)] if with_types else [])
    return subprocess.run(["java", "-cp", os.pathsep.join(cp), "DecodeLog", str(log)],
                          capture_output=True, text=True, timeout=120)


def parse(stdout):
    """Lines of decoded events (lcm's ClassDiscoverer may print notes about unrelated classes)."""
    rows = []
    for line in stdout.splitlines():
        if line.startswith("CUFF_"):
            channel, typ, *fields = line.split("\t")
            rows.append((channel, typ, dict(f.split("=", 1) for f in fields)))
    return rows


def test_java_types_decode_every_event_of_a_recorded_log(decoder, tmp_path):
    log = tmp_path / "run.lcm"
    truth = synth.write_run(log, duration_s=0.5, safecfg_on=True)
    r = decode(decoder, log)
    assert r.returncode == 0, r.stderr
    rows = parse(r.stdout)
    assert len(rows) == truth["events"]
    # each channel decoded as its own type, found by fingerprint
    assert {ch: typ for ch, typ, _ in rows} == {
        "CUFF_ROBOT_STATE": "robot_state_t", "CUFF_PROXIMITY": "proximity_t", "CUFF_IMPEDANCE": "impedance_t",
        "CUFF_QP": "qp_t", "CUFF_MANIP": "manip_t", "CUFF_NODE_HEALTH": "node_health_t", "CUFF_CYCLE": "cycle_t",
        "CUFF_EVENT": "event_t", "CUFF_RUN": "run_t"}
    states = [f for ch, _, f in rows if ch == "CUFF_ROBOT_STATE"]
    assert len(states) == truth["n"]
    assert int(states[0]["utime"]) == synth.T0_US
    assert float(states[123]["e_sum_rad"]) == truth["e_sum_rad"][123]  # doubles survive exactly
    assert float(states[123]["contact_force_n"]) == truth["force_n"][123]
    prox = [f for ch, _, f in rows if ch == "CUFF_PROXIMITY"][0]
    assert prox["n_points"] == "2" and prox["point_cuff"] == "[3, 2]" and prox["point_kind"] == "[0, 1]"
    assert prox["points_m"].startswith("[[0.5, 0.0, ")
    events = [f for ch, _, f in rows if ch == "CUFF_EVENT"]
    assert [(e["kind"], e["node"], e["detect_latency_ms"]) for e in events] == [
        ("heartbeat_timeout", "2", "12.5"), ("recovered", "2", "-1.0")]
    manip = [f for ch, _, f in rows if ch == "CUFF_MANIP"]
    assert all(m["safecfg_on"] == "true" for m in manip)
    run = [f for ch, _, f in rows if ch == "CUFF_RUN"]
    assert [x["finished"] for x in run] == ["false", "true"] and run[0]["impedance_mode"] == "variable"
    qp = [f for ch, _, f in rows if ch == "CUFF_QP"][0]
    assert qp["n_active"] == "2" and qp["active_set"] == "[3, 9]"


def test_without_the_types_jar_nothing_decodes(decoder, tmp_path):
    log = tmp_path / "run.lcm"
    synth.write_run(log, duration_s=0.05)
    r = decode(decoder, log, with_types=False)
    assert r.returncode == 1 and "no type with fingerprint" in r.stderr


def test_lcm_spy_wrapper_puts_types_jar_on_classpath_and_passes_arguments(tmp_path):
    fake = tmp_path / "fake-spy"
    fake.write_text('#!/bin/sh\necho "CLASSPATH=$CLASSPATH"\nfor a in "$@"; do echo "ARG=$a"; done\n')
    fake.chmod(0o755)
    env = dict(os.environ, LCM_SPY=str(fake), CLASSPATH="/some/other.jar")
    url = "udpm://239.255.76.67:7667?ttl=0"
    r = subprocess.run([str(SPY), "--lcm-url", url], capture_output=True, text=True, env=env, timeout=30)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == f"CLASSPATH={TYPES_JAR}:/some/other.jar"
    assert lines[1:] == ["ARG=--lcm-url", f"ARG={url}"]


def test_lcm_spy_wrapper_starts_the_real_lcm_spy(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "LCM_SPY")}
    r = subprocess.run([str(SPY), "--help"], capture_output=True, text=True, env=env, timeout=60)
    assert "lcm-spy is the Lightweight Communications and Marshalling" in r.stdout + r.stderr


def test_java_types_decode_a_log_robot_host_recorded(decoder, tmp_path):
    """The C publisher and the Java types agree: every event of a real robot-host run decodes."""
    log = tmp_path / "robot-host.lcmlog"
    r = subprocess.run([str(ROOT / "build" / "bin" / "robot-host"), "--sil", "--quiet", "--duration", "0.2",
                        "--scenario", str(ROOT / "sim" / "scenarios" / "approach.ini"), "--lcm", f"file://{log}?mode=w"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    d = decode(decoder, log)
    assert d.returncode == 0, d.stderr
    rows = parse(d.stdout)
    by = {}
    for ch, typ, f in rows:
        by.setdefault((ch, typ), []).append(f)
    assert len(by[("CUFF_ROBOT_STATE", "robot_state_t")]) == 200
    assert len(by[("CUFF_IMPEDANCE", "impedance_t")]) == 200
    assert len(by[("CUFF_RUN", "run_t")]) == 2 and len(by[("CUFF_NODE_HEALTH", "node_health_t")]) == 60
    assert {typ for _, typ, _ in rows} == {"robot_state_t", "proximity_t", "impedance_t", "qp_t", "manip_t",
                                           "node_health_t", "cycle_t", "event_t", "run_t", "world_stats_t"}
    (ws,) = by[("CUFF_WORLD_STATS", "world_stats_t")]
    assert ws["steps"] == "200" and ws["torque_saturations"] == "[0, 0, 0, 0, 0, 0, 0]"
