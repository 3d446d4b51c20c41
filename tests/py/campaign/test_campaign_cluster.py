"""tools/campaign on a real Dask cluster: a `dask scheduler` and two `dask worker` processes on
127.0.0.1, started and stopped here; one worker is killed (SIGKILL) while it runs a sample.
Every sample must still be there, run to the end on the other worker, and the results must be
those of the same campaign run on a LocalCluster."""
import json
import signal
import subprocess
import sys

import pytest

from camphelp import (ROOT, calls, kill_group, results, run, run_args, small_campaign, summary, wait_for,
                      wrapper)

import pathlib

DASK = str(pathlib.Path(sys.executable).parent / "dask")   # the venv's dask command


@pytest.fixture
def cluster(tmp_path):
    """A scheduler on 127.0.0.1 (a free port) and two single-threaded workers without nannies,
    so that killing one's process is the loss of that worker (no nanny restarts it)."""
    sched_file = tmp_path / "scheduler.json"
    procs = []

    def start(args, log):
        procs.append(subprocess.Popen(args, stdout=open(tmp_path / log, "w"), stderr=subprocess.STDOUT, cwd=ROOT,
                                      start_new_session=True))
        return procs[-1]

    start([DASK, "scheduler", "--host", "127.0.0.1", "--port", "0",
           "--no-dashboard", "--scheduler-file", str(sched_file)], "scheduler.log")
    wait_for(lambda: sched_file.exists() and sched_file.stat().st_size > 0, 60, "the scheduler's file")
    address = json.loads(sched_file.read_text())["address"]
    workers = [start([DASK, "worker", address, "--nthreads", "1", "--nworkers",
                      "1", "--no-nanny", "--no-dashboard", "--host", "127.0.0.1", "--name", f"w{i}",
                      "--local-directory", str(tmp_path / f"w{i}")], f"worker{i}.log") for i in (0, 1)]

    def connected():
        from dask.distributed import Client
        with Client(address, timeout="10s") as c:
            return len(c.scheduler_info()["workers"]) == 2
    wait_for(connected, 60, "two workers to connect")
    yield address, workers
    for p in procs:
        kill_group(p, signal.SIGTERM)
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            kill_group(p, signal.SIGKILL)
            p.wait()


def test_worker_killed_mid_campaign_loses_no_sample(tmp_path, cluster):
    address, workers = cluster
    camp = small_campaign(tmp_path, samples=24)
    wrap = wrapper(tmp_path, delay_s=0.2)   # slow each run a little, so the kill lands in one
    out = tmp_path / "cluster"
    p = subprocess.Popen(run_args(camp, out, "--scheduler", address, "--cache", tmp_path / "cache", robot_host=wrap),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    pids = {w.pid: w for w in workers}

    def victim_busy():
        # a sample started on one of our workers and not yet ended, after a few have finished
        started, ended = calls(tmp_path, "start"), calls(tmp_path, "end")
        return len(ended) >= 6 and any(s for s in set(started) - set(ended) if s[0] in pids)
    wait_for(victim_busy, 240, "a sample in flight on a worker")
    in_flight = sorted(set(calls(tmp_path, "start")) - set(calls(tmp_path, "end")))
    ppid, killed_sample = next(s for s in in_flight if s[0] in pids)
    n_at_kill = len(calls(tmp_path, "start"))
    kill_group(pids[ppid], signal.SIGKILL)
    stdout, stderr = p.communicate(timeout=300)
    assert p.returncode == 0, stderr
    assert pids[ppid].wait(timeout=10) == -signal.SIGKILL

    s = summary(out)
    assert (s["samples"], s["completed"], s["run_failures"], s["lost"]) == (24, 24, 0, 0)
    r = results(out)
    assert [x["sample"] for x in r] == list(range(24))
    assert all(x["status"] == "ok" and x["exit_status"] == 0 for x in r)
    # the sample that was running on the killed worker was run again, by the other worker
    starts = calls(tmp_path, "start")
    reruns = [pp for pp, smp in starts if smp == killed_sample]
    assert len(reruns) == 2 and reruns[0] == ppid and reruns[1] != ppid, starts
    survivor = next(w.pid for w in workers if w.pid != ppid)
    assert {pp for pp, _ in starts[:n_at_kill]} == {ppid, survivor}   # both worked before the kill
    assert {pp for pp, _ in starts[n_at_kill:]} == {survivor}         # only the survivor after it

    # the same campaign on this machine's LocalCluster, real robot-host, no cache
    local = tmp_path / "local"
    r2 = run(camp, local, "--no-cache", "--workers", "2")
    assert r2.returncode == 0, r2.stderr
    assert results(local) == r
    assert summary(local)["criteria"] == s["criteria"]
