"""tools/campaign on a real Dask cluster: a `dask scheduler` and two `dask worker` processes on
127.0.0.1, started and stopped here; one worker is killed (SIGKILL) while it runs a sample.
Every sample must still be there, run to the end on the other worker, and the results must be
those of the same campaign run on a LocalCluster."""
import json
import os
import signal
import subprocess
import sys

import pytest
from cufftools.campaign import WARM_UP_PLUGIN

from camphelp import (ROOT, calls, kill_group, results, run, run_args, small_campaign, summary, wait_for,
                      wrapper)

import pathlib

DASK = str(pathlib.Path(sys.executable).parent / "dask")   # the venv's dask command


class Cluster:
    """A scheduler on 127.0.0.1 (a free port) and single-threaded workers without nannies, so
    that killing one's process is the loss of that worker (no nanny restarts it)."""

    def __init__(self, tmp_path):
        self.tmp, self.procs = tmp_path, []
        sched_file = tmp_path / "scheduler.json"
        self._start([DASK, "scheduler", "--host", "127.0.0.1", "--port", "0",
                     "--no-dashboard", "--scheduler-file", str(sched_file)], "scheduler.log")
        wait_for(lambda: sched_file.exists() and sched_file.stat().st_size > 0, 60, "the scheduler's file")
        self.address = json.loads(sched_file.read_text())["address"]
        self.workers = []

    def _start(self, args, log, env=None):
        self.procs.append(subprocess.Popen(args, stdout=open(self.tmp / log, "w"), stderr=subprocess.STDOUT,
                                           cwd=ROOT, start_new_session=True, env=env))
        return self.procs[-1]

    def add_worker(self, env=None):
        """Start one more worker and wait until the scheduler has it."""
        i = len(self.workers)
        self.workers.append(self._start([DASK, "worker", self.address, "--nthreads", "1", "--nworkers", "1",
                                         "--no-nanny", "--no-dashboard", "--host", "127.0.0.1", "--name", f"w{i}",
                                         "--local-directory", str(self.tmp / f"w{i}")], f"worker{i}.log", env))
        wait_for(lambda: self.scheduler_run(_n_workers) == i + 1, 60, f"worker w{i} to connect")
        return self.workers[-1]

    def scheduler_run(self, fn):
        from dask.distributed import Client
        with Client(self.address, timeout="10s") as c:
            return c.run_on_scheduler(fn)

    def stop(self):
        for p in self.procs:
            kill_group(p, signal.SIGTERM)
        for p in self.procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                kill_group(p, signal.SIGKILL)
                p.wait()


# run on the scheduler, which cannot import this module: lambdas travel by value
_n_workers = lambda dask_scheduler: len(dask_scheduler.workers)  # noqa: E731
_worker_plugins = lambda dask_scheduler: sorted(dask_scheduler.worker_plugins)  # noqa: E731


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two workers: (address, [worker processes])."""
    c = Cluster(tmp_path)
    try:
        c.add_worker()
        c.add_worker()
        yield c.address, c.workers
    finally:
        c.stop()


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


def test_a_worker_that_joins_mid_campaign_is_warmed_up_too(tmp_path):
    """A worker that joins while a campaign runs (here started late; on a LocalCluster, the one a
    nanny starts in place of a killed worker) runs the campaign's warm-up before its first
    sample, as those there at the start did: it sweeps the folder a dead worker left in its
    scratch folder then, not at the next campaign. After the campaign the cluster is left as it
    was: no plugin of ours stays registered."""
    c = Cluster(tmp_path)
    try:
        c.add_worker()
        camp = small_campaign(tmp_path, samples=6)
        gate = tmp_path / "gate"
        wrap = wrapper(tmp_path, gate=gate)   # samples wait until the late worker is in
        p = subprocess.Popen(run_args(camp, tmp_path / "out", "--scheduler", c.address, "--no-cache",
                                      robot_host=wrap),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
        try:
            wait_for(lambda: calls(tmp_path, "start"), 120, "the campaign's first sample")
            late_tmp = tmp_path / "late-tmp"
            late_tmp.mkdir()
            dead = late_tmp / f"campaign-{_dead_pid()}-5-abcd"   # what a killed worker left
            dead.mkdir()
            (dead / "sample.lcmlog").write_bytes(b"x" * 4096)
            c.add_worker(env=dict(os.environ, TMPDIR=str(late_tmp)))
            wait_for(lambda: not dead.exists(), 60, "the late worker to sweep its scratch folder")
            assert p.poll() is None   # swept while the campaign ran, not after it
            assert WARM_UP_PLUGIN in c.scheduler_run(_worker_plugins)
        finally:
            gate.touch()
        stdout, stderr = p.communicate(timeout=300)
        assert p.returncode == 0, stderr
        assert summary(tmp_path / "out")["completed"] == 6
        assert WARM_UP_PLUGIN not in c.scheduler_run(_worker_plugins)
    finally:
        c.stop()


def _dead_pid():
    q = subprocess.Popen(["true"])
    q.wait()
    return q.pid
