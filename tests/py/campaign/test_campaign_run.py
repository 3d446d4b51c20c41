"""tools/campaign run on this machine's LocalCluster: resuming an interrupted campaign redoes
nothing, a crashed or hung robot-host is a recorded run failure (not retried), failing
samples' logs are kept when asked, the table and summary hold what the runs measured."""
import json
import signal
import subprocess

import pytest

from camphelp import (ROOT, calls, kill_group, results, rows, run, run_args, small_campaign, summary, wait_for,
                      wrapper)
from cufftools.campaign_summary import read_table, wilson


def _as_from_a_terminal():
    """The child's SIGINT as a terminal gives it. A shell without job control starts `cmd &`
    with SIGINT ignored and that is inherited (CI may run the suite so): Ctrl-C never reached
    such a child, which then ran its campaign to the end."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_resume_after_an_interrupt_redoes_nothing(tmp_path, signum):
    camp = small_campaign(tmp_path, samples=30)
    wrap = wrapper(tmp_path, delay_s=0.1)
    cache, out = tmp_path / "cache", tmp_path / "out"
    p = subprocess.Popen(run_args(camp, out, "--cache", cache, "--workers", "2", robot_host=wrap),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                         preexec_fn=_as_from_a_terminal)
    wait_for(lambda: len(calls(tmp_path, "end")) >= 8, 240, "8 samples to finish")
    p.send_signal(signum)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 128 + signum, err
    assert f"interrupted ({signal.Signals(signum).name})" in err
    cached = sorted(cache.rglob("*.json"))
    assert 0 < len(cached) < 30, "the interrupt must land mid-campaign"
    first = calls(tmp_path, "start")

    r = run(camp, out, "--cache", cache, "--workers", "2", robot_host=wrap)
    assert r.returncode == 0, r.stderr
    second = calls(tmp_path, "start")[len(first):]
    done_before = {row["sample"] for row in rows(out) if row["cached"]}
    # exactly the samples without a cached result ran again, each once
    assert len(done_before) == len(cached)
    assert sorted(s for _, s in second) == sorted(set(range(30)) - done_before)
    assert summary(out)["completed"] == 30

    # a third time: nothing runs, the results are the same
    before = results(out)
    r = run(camp, out, "--cache", cache, robot_host=wrap)
    assert r.returncode == 0, r.stderr
    assert calls(tmp_path, "start")[len(first) + len(second):] == []
    assert all(row["cached"] for row in rows(out))
    assert results(out) == before
    assert "30 from the cache" in r.stdout


def test_ctrl_c_at_a_terminal_stops_the_campaign_without_worker_tracebacks(tmp_path):
    """A Ctrl-C at a terminal is a SIGINT to the whole foreground process group: the client,
    the LocalCluster's worker processes and their robot-host runs. The client alone handles it
    (its message, 130); the workers had each died of it with a KeyboardInterrupt traceback,
    and closing the cluster under their running samples had them log CancelledErrors and a
    heartbeat traceback. The samples the Ctrl-C stopped are not cached: the next run does them."""
    camp = small_campaign(tmp_path, samples=30)
    wrap = wrapper(tmp_path, delay_s=0.1)
    cache, out = tmp_path / "cache", tmp_path / "out"
    p = subprocess.Popen(run_args(camp, out, "--cache", cache, "--workers", "2", robot_host=wrap),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                         start_new_session=True, preexec_fn=_as_from_a_terminal)
    try:
        wait_for(lambda: len(calls(tmp_path, "end")) >= 8, 240, "8 samples to finish")
        kill_group(p, signal.SIGINT)
        _, err = p.communicate(timeout=120)
    finally:
        kill_group(p, signal.SIGKILL)
    assert p.returncode == 130, err
    assert "interrupted (SIGINT)" in err
    for noise in ("Traceback", "KeyboardInterrupt", "CancelledError", "CommClosedError"):
        assert noise not in err, err
    cached = len(sorted(cache.rglob("*.json")))
    assert 0 < cached < 30, "the interrupt must land mid-campaign"
    r = run(camp, out, "--cache", cache, "--workers", "2", robot_host=wrap)
    assert r.returncode == 0, r.stderr
    assert summary(out)["completed"] == 30
    assert sum(1 for row in rows(out) if not row["cached"]) == 30 - cached


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_interrupt_during_the_preflight_is_a_message_not_a_traceback(tmp_path, signum):
    """A Ctrl-C (the whole group) or a SIGTERM (the client) while the preflight's robot-host runs,
    before any sample: 128 + the signal and the one-line message, as later in the campaign (it
    was a KeyboardInterrupt traceback, exit -2, and SIGTERM killed the tool without a word)."""
    camp = small_campaign(tmp_path, samples=4)
    wrap = wrapper(tmp_path, preflight_delay_s=30)
    p = subprocess.Popen(run_args(camp, tmp_path / "out", "--cache", tmp_path / "cache", robot_host=wrap),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                         start_new_session=True, preexec_fn=_as_from_a_terminal)
    try:
        wait_for(lambda: (tmp_path / "calls").exists() and "campaign-preflight-" in (tmp_path / "calls").read_text(),
                 120, "the preflight's robot-host to start")
        if signum == signal.SIGINT:
            kill_group(p, signum)
        else:
            p.send_signal(signum)
        _, err = p.communicate(timeout=60)
    finally:
        kill_group(p, signal.SIGKILL)
    assert p.returncode == 128 + signum, err
    assert f"campaign: interrupted ({signal.Signals(signum).name})" in err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert calls(tmp_path) == [] and not (tmp_path / "cache").exists()   # no sample ran


def test_sample_stopped_by_a_signal_is_lost_not_a_result(tmp_path):
    """A signal from outside that stops a sample's robot-host (a Ctrl-C reaching the whole
    process group, a service manager stopping a worker's machine) leaves a log that ends early;
    robot-host then exits 130 or 143 and its last run record says finished: false. Such a sample is
    no result: not cached, counted lost (exit 1), and the next run of the campaign runs it."""
    extra = '\n[vary."scenario.seed"]\ndist = "choice"\nvalues = [11, 12]\n'
    camp = small_campaign(tmp_path, samples=10, extra=extra)
    wrap = wrapper(tmp_path, interrupt_on="scenario.seed=12")
    cache, out = tmp_path / "cache", tmp_path / "out"
    (tmp_path / "interrupt").touch()
    r = run(camp, out, "--cache", cache, "--workers", "2", robot_host=wrap)
    assert r.returncode == 1, r.stderr
    table = rows(out)
    stopped = {row["sample"] for row in table if row["draw:scenario.seed"] == 12}
    assert 0 < len(stopped) < 10
    assert {row["sample"] for row in table if row["status"] == "lost"} == stopped
    assert all(row["status"] == "ok" for row in table if row["sample"] not in stopped)
    assert "a signal from outside stopped its robot-host" in next(r["error"] for r in table if r["sample"] in stopped)
    ends = [line.split(" ")[2] for line in (tmp_path / "calls").read_text().splitlines()
            if line.startswith("end ") and "scenario.seed=12" in line and "campaign-preflight-" not in line]
    assert ends and set(ends) == {"143"}, ends   # robot-host's status for a run SIGTERM stopped
    assert len(sorted(cache.rglob("*.json"))) == 10 - len(stopped)
    assert summary(out)["lost"] == len(stopped)

    first = calls(tmp_path, "start")
    (tmp_path / "interrupt").unlink()   # the same robot-host (its cache key), not stopped this time
    r = run(camp, out, "--cache", cache, robot_host=wrap)
    assert r.returncode == 0, r.stderr
    assert sorted(s for _, s in calls(tmp_path, "start")[len(first):]) == sorted(stopped)
    assert summary(out)["completed"] == 10 and summary(out)["lost"] == 0


def test_crash_and_hang_are_run_failures_not_retried(tmp_path):
    """seed 13 crashes robot-host (SIGSEGV), seed 14 hangs it past timeout_s: both are recorded
    with their status, the other samples are measured, and neither is run a second time."""
    extra = '\n[vary."scenario.seed"]\ndist = "choice"\nvalues = [11, 12, 13, 14]\n'
    camp = small_campaign(tmp_path, samples=16, timeout_s=4, extra=extra)
    wrap = wrapper(tmp_path, crash_on="scenario.seed=13", hang_on="scenario.seed=14")
    out = tmp_path / "out"
    r = run(camp, out, "--cache", tmp_path / "cache", "--format", "csv", robot_host=wrap)
    assert r.returncode == 0, r.stderr
    table = read_table(out / "samples.csv")
    by_seed = {}
    for row in table:
        by_seed.setdefault(row["draw:scenario.seed"], set()).add((row["status"], row["exit_status"]))
    assert by_seed["13"] == {("run_failure", "-11")}
    assert by_seed["14"] == {("timeout", "")}
    assert by_seed["11"] == by_seed["12"] == {("ok", "0")}
    s = summary(out)
    n_bad = sum(row["draw:scenario.seed"] in ("13", "14") for row in table)
    assert 0 < n_bad < 16
    assert (s["run_failures"], s["timeouts"], s["completed"]) == (n_bad, n_bad - sum(
        row["draw:scenario.seed"] == "13" for row in table), 16)
    # criteria are judged over the samples that ran, the failures counted apart
    assert s["criteria"]["tank_floor"]["pass"] + s["criteria"]["tank_floor"]["fail"] == 16 - n_bad
    # every sample ran exactly once: the crashed and timed-out ones were not retried
    starts = calls(tmp_path, "start")
    assert sorted(smp for _, smp in starts) == list(range(16)), starts
    assert "run failures" in (out / "summary.md").read_text()
    assert "robot-host still running after 4 s" in (out / "summary.md").read_text()
    # again: the failures come from the cache, nothing runs
    n = len(starts)
    r = run(camp, out, "--cache", tmp_path / "cache", "--format", "csv", robot_host=wrap)
    assert r.returncode == 0 and calls(tmp_path, "start")[n:] == []


def test_a_log_that_stops_early_is_a_run_failure(tmp_path):
    """seed 12's log is cut to its first half of events after robot-host exits 0 (as a disk
    that filled would leave it, between two events): its metrics would be a shorter run's, so
    it is a run failure naming why, not a result; seed 11's samples are measured."""
    extra = '\n[vary."scenario.seed"]\ndist = "choice"\nvalues = [11, 12]\n'
    camp = small_campaign(tmp_path, samples=6, extra=extra)
    out = tmp_path / "out"
    r = run(camp, out, "--no-cache", robot_host=wrapper(tmp_path, cut_on="scenario.seed=12"))
    assert r.returncode == 0, r.stderr
    by_seed = {}
    for row in rows(out):
        by_seed.setdefault(row["draw:scenario.seed"], []).append(row)
    assert by_seed[11] and by_seed[12]
    assert all(x["status"] == "ok" for x in by_seed[11])
    for x in by_seed[12]:
        assert (x["status"], x["exit_status"]) == ("run_failure", 0)
        assert "log ends before the run's end" in x["error"]
    assert summary(out)["run_failures"] == len(by_seed[12])


def test_failing_logs_kept_passing_deleted_and_reports_match(tmp_path):
    camp = small_campaign(tmp_path, samples=12)
    out = tmp_path / "out"
    r = run(camp, out, "--no-cache", "--keep-failing-logs")
    assert r.returncode == 0, r.stderr
    table = rows(out)
    failing = {row["sample"] for row in table if row["pass"] is False}
    assert 0 < len(failing) < 12, "the test campaign must have passing and failing samples"
    kept = {int(p.stem.split("-")[1]) for p in (out / "failing-logs").glob("sample-*.lcmlog")}
    assert kept == failing
    assert all(row["kept_log"] for row in table if row["sample"] in failing)
    # the metric in the table is tools/report's of that log, and the command reproduces it
    one = min(failing)
    rep = json.loads(subprocess.run([str(ROOT / "tools" / "report"), str(out / "failing-logs" / f"sample-{one:06d}.lcmlog")],
                                    capture_output=True, text=True, check=True).stdout)
    assert table[one]["metric:e_sum_max_rad"] == rep["e_sum_max_rad"]
    assert table[one]["pass:accurate"] is (rep["e_sum_max_rad"] < 0.05)
    log = tmp_path / "again.lcmlog"
    cmd = table[one]["command"].replace("/tmp/sample.lcmlog", str(log))
    subprocess.run(["sh", "-c", cmd], cwd=ROOT, check=True)
    rep2 = json.loads(subprocess.run([str(ROOT / "tools" / "report"), str(log)], capture_output=True, text=True,
                                     check=True).stdout)
    assert rep2["e_sum_max_rad"] == rep["e_sum_max_rad"]


def test_table_summary_and_figures(tmp_path):
    """The first N samples are the same whatever --samples is; summary.json's counts and Wilson
    intervals are those of the table; the figures are written."""
    camp = small_campaign(tmp_path, samples=24)
    a, b = tmp_path / "a", tmp_path / "b"
    cache = tmp_path / "cache"
    assert run(camp, a, "--cache", cache, "--samples", "10").returncode == 0
    assert run(camp, b, "--cache", cache).returncode == 0
    ta, tb = results(a), results(b)
    assert len(ta) == 10 and len(tb) == 24 and tb[:10] == ta
    assert sum(row["cached"] for row in rows(b)) == 10
    s = summary(b)
    assert (s["samples"], s["completed"], s["run_failures"]) == (24, 24, 0)
    for name in ("accurate", "tank_floor"):
        k = sum(row[f"pass:{name}"] is True for row in tb)
        f = sum(row[f"pass:{name}"] is False for row in tb)
        c = s["criteria"][name]
        assert (c["pass"], c["fail"]) == (k, f)
        assert c["rate"] == pytest.approx(k / (k + f))
        assert c["ci95"] == pytest.approx(wilson(k, k + f))
    modes = {row["draw:impedance.mode"] for row in tb}
    assert modes == {"constant_high", "constant_low"}
    payload = [row["draw:robot.payload_mass_kg"] for row in tb]
    assert all(0.0 <= x <= 1.0 for x in payload) and len(set(payload)) > 20
    # the accuracy criterion splits by impedance mode as the physics says: stiff is accurate
    acc = {m: [row["pass:accurate"] for row in tb if row["draw:impedance.mode"] == m] for m in modes}
    assert all(acc["constant_high"]) and False in acc["constant_low"]
    for fig in ("histograms.png", "scatter.png"):
        assert (b / "figures" / fig).stat().st_size > 10_000
    md = (b / "summary.md").read_text()
    assert "## Worst samples" in md and "build/bin/robot-host --sil --lockstep" in md


def test_a_worker_with_another_build_refuses_the_sample(tmp_path):
    """The task carries the client's robot-host and scenario hashes; a worker whose files differ
    raises WorkerMismatch (the campaign stops with it, exit 1) instead of running them."""
    from cufftools.campaign_spec import load
    from cufftools.campaign import make_tasks
    from cufftools.campaign_worker import WorkerMismatch, run_sample
    _, tasks = make_tasks(load(small_campaign(tmp_path, samples=2)), 2, "build/bin/robot-host", None)
    assert run_sample(tasks[0])["status"] == "ok"
    for field, what in (("robot_host_sha256", "robot-host"), ("scenario_sha256", "scenario")):
        bad = dict(tasks[1], **{field: "0" * 64})
        with pytest.raises(WorkerMismatch, match=f"{what} .* is not the client's"):
            run_sample(bad)


def test_the_cache_key_covers_the_build_and_the_scenario(tmp_path, monkeypatch):
    """Another robot-host, another model beside it (the XML or the .mjb the plant loads in its
    place) or another scenario content: other keys."""
    from cufftools import campaign, campaign_worker
    from cufftools.campaign_spec import load
    camp = load(small_campaign(tmp_path, samples=2))

    def keys():
        return [t["key"] for t in campaign.make_tasks(camp, 2, "build/bin/robot-host", None)[1]]
    base = keys()
    assert len(set(base)) == 2 and keys() == base
    real = campaign_worker.sha256_file
    for changed in ("build/bin/robot-host", "build/gen/sim/iiwa7_cuffs.xml", "build/gen/sim/iiwa7_cuffs_body.mjb",
                    "sim/scenarios/approach.ini"):
        def fake(p, c=changed):
            return "x" * 64 if str(p).endswith(c) else real(p)
        with monkeypatch.context() as m:
            m.setattr(campaign_worker, "sha256_file", fake)
            m.setattr(campaign, "sha256_file", fake)
            assert set(keys()).isdisjoint(base), changed
    assert keys() == base


@pytest.mark.parametrize("args, message", [
    (["--scheduler", "localhost:8786"], "--scheduler wants a Dask address such as tcp://HOST:8786"),
    (["--scheduler", "tcp://127.0.0.1:1", "--workers", "2"], "not allowed with argument"),
    (["--samples", "0"], "wants an integer >= 1"),
    (["--format", "xlsx"], "invalid choice"),
])
def test_bad_command_lines_exit_2(tmp_path, args, message):
    r = run(small_campaign(tmp_path), tmp_path / "out", *args)
    assert r.returncode == 2 and message in r.stderr, r.stderr


def test_no_scheduler_at_the_address_is_a_clear_error(tmp_path):
    import socket
    with socket.socket() as s:   # a port of 127.0.0.1 where nothing listens
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    r = run(small_campaign(tmp_path), tmp_path / "out", "--scheduler", f"tcp://127.0.0.1:{port}", "--no-cache",
            "--connect-timeout", "2")
    assert r.returncode == 1, r.stderr
    assert f"campaign: cannot reach the Dask scheduler at tcp://127.0.0.1:{port}" in r.stderr
    assert "Traceback" not in r.stderr
