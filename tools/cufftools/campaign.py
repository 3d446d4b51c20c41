"""tools/campaign: validation campaigns, thousands of randomised SIL runs on this machine's
cores or a Dask cluster (issue 16; the file format and the outputs: docs/campaigns.md).

  tools/campaign run FILE [--samples N] [--out DIR] [--workers N | --scheduler URL]
                          [--keep-failing-logs] [--format parquet|csv] [--cache DIR | --no-cache]
  tools/campaign check FILE [--samples N]

run: draws the samples of campaigns/FILE.toml from its seed, checks every value robot-host must
accept (the preflight), then runs each sample as a Dask task,

    build/bin/robot-host --sil --lockstep --quiet --scenario BASE --set K=V ... --log LOG

reduced in the worker with tools/report's build_report (the log deleted, or kept under
DIR/failing-logs/ for a failing sample with --keep-failing-logs), and writes into DIR (default
build/campaigns/NAME/): samples.parquet (or .csv), summary.json, summary.md, figures/. Each
result is cached (build/campaigns/cache/, keyed by the drawn values, the scenario file's
content, robot-host's and the report code's hashes), so a repeated or interrupted campaign
redoes nothing it has done. Default: a dask.distributed LocalCluster, one worker process per
core (--workers), one thread each; --scheduler tcp://HOST:PORT uses a running cluster.

check: reads the file, runs the preflight and prints the first samples' command lines.

Exit status: 0 when every sample has a result (failed criteria and run failures are results,
in the summary), 1 when samples were lost (a worker killed too often, or a sample's robot-host
stopped by a signal from outside: a worker machine shut down; such a sample is not cached and
runs again next time), a worker's build is
not the client's or no scheduler answers at --scheduler, 2 on a bad command line or campaign
file (the error names the file, the key and what is allowed), 130 when interrupted by SIGINT
(Ctrl-C) and 143 by SIGTERM (what a batch system or `kill` sends); either way what finished
is cached. A SIGINT that was ignored when the tool started (a job started with `&` by a shell
without job control, or under nohup-like wrappers) stays ignored, as Unix tools do; SIGTERM
always stops it.
"""
import argparse
import hashlib
import json
import logging
import os
import pathlib
import re
import signal
import socket
import sys
import tempfile
import time

from . import ROOT
from .campaign_local import LOCAL_WORKER_PRELOAD
from .campaign_spec import (CampaignError, criterion_problem, draw, key_problem, load,
                            preflight_samples)
from .campaign_summary import row, summarise, write_table
from .campaign_worker import (ROBOT_HOST, SampleInterrupted, WorkerMismatch, build_sha256, command_line, run_sample,
                              sha256_file)

CACHE_VERSION = 1
PREFLIGHT_DURATION_S = 0.05


class Cache:
    """One JSON file per sample result, DIR/KEY[:2]/KEY.json, written atomically (rename)."""

    def __init__(self, d):
        self.dir = pathlib.Path(d) if d else None

    def _path(self, key):
        return self.dir / key[:2] / f"{key}.json"

    def get(self, key):
        if not self.dir:
            return None
        try:
            return json.loads(self._path(key).read_text())
        except (OSError, ValueError):
            return None

    def put(self, key, result):
        if not self.dir:
            return
        p = self._path(key)
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=".tmp-")
        with os.fdopen(fd, "w") as f:
            json.dump(result, f, allow_nan=False)
        os.replace(tmp, p)


def report_code_sha256():
    """sha256 over the telemetry package's sources (tools/report's code): a cached report made
    by other code is not reused."""
    h = hashlib.sha256()
    tel = ROOT / "tools" / "telemetry"
    for p in sorted(tel.glob("*.py")) + [ROOT / "proto" / "body_regions.json", ROOT / "proto" / "bodyregions.py"]:
        h.update(p.name.encode() + b"\0" + p.read_bytes())
    return h.hexdigest()


def cache_key(bin_sha, scen_sha, report_sha, duration_s, sets):
    blob = json.dumps({"v": CACHE_VERSION, "robot_host": bin_sha, "scenario": scen_sha, "report": report_sha,
                       "duration_s": duration_s, "sets": list(sets)}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()


def make_tasks(camp, n, robot_host, keep_dir):
    """One task per sample (the dictionary run_sample takes), with its cache key."""
    bin_sha = build_sha256(robot_host)
    report_sha = report_code_sha256()
    scen_sha = {s: sha256_file(ROOT / s) for s in camp.scenarios}
    samples, tasks = [], []
    for i in range(n):
        s = draw(camp, i)
        samples.append(s)
        tasks.append({"sample": i, "robot_host": robot_host, "robot_host_sha256": bin_sha,
                      "scenario": s.scenario, "scenario_sha256": scen_sha[s.scenario],
                      "duration_s": camp.duration_s, "sets": list(s.sets), "timeout_s": camp.timeout_s,
                      "criteria": camp.criteria, "keep_dir": str(keep_dir) if keep_dir else None,
                      "key": cache_key(bin_sha, scen_sha[s.scenario], report_sha, camp.duration_s, s.sets)})
    return samples, tasks


def preflight(camp, robot_host):
    """Run robot-host briefly (PREFLIGHT_DURATION_S plant seconds) with every value it must
    accept: sample 0 on each base scenario, and each drawn key at each choice value and both
    ends of its range; a value it refuses is a CampaignError naming the campaign's key. The
    reports of sample 0's runs then check that every metric and criterion names a report key."""
    import subprocess
    from telemetry.fastlog import read_log_fast as read_log
    from telemetry.report import build_report
    reports = []
    bin_path = ROOT / robot_host if not os.path.isabs(robot_host) else pathlib.Path(robot_host)
    if not bin_path.is_file():
        raise CampaignError(camp.path, None, f"{bin_path} is missing; run 'make' first")
    with tempfile.TemporaryDirectory(prefix="campaign-preflight-") as tmp:
        for i, (what, s) in enumerate(preflight_samples(camp)):
            log = pathlib.Path(tmp) / f"{i}.lcmlog"
            task = {"robot_host": robot_host, "scenario": s.scenario, "duration_s": PREFLIGHT_DURATION_S,
                    "sets": list(s.sets)}
            from .campaign_worker import command
            r = subprocess.run(command(task, log), capture_output=True, text=True, timeout=120, cwd=ROOT)
            msg = r.stderr.strip().splitlines()
            if r.returncode == 2:   # robot-host's status for a bad command line or scenario
                text = msg[-1].removeprefix("robot-host: ") if msg else ""
                key, tried = what.split(" ", 1)
                m = re.match(r"--set '([^=']+)=", text)
                if m:   # robot-host names the override: blame the table it came from
                    key = f"set.{m.group(1)}" if m.group(1) in {k for k, _ in camp.fixed} else f"vary.{m.group(1)}"
                    raise CampaignError(camp.path, key, f"robot-host refuses {text} (exit 2, {s.scenario})")
                raise CampaignError(camp.path, key, f"robot-host refuses {tried} (exit 2): {text}")
            if r.returncode != 0:   # not the value's fault: the campaign will record it as a run failure
                print(f"campaign: preflight: {what}: robot-host exit status {r.returncode}: {msg[-1] if msg else ''}",
                      file=sys.stderr)
            elif what.startswith("campaign.scenario"):
                reports.append(build_report(read_log(log)))
    if not reports:
        raise CampaignError(camp.path, "campaign.scenario", "robot-host failed the preflight run of every base "
                                                            "scenario (above); nothing to check the report keys on")
    for m in camp.metrics:
        p = key_problem(reports, m)
        if p:
            raise CampaignError(camp.path, "report.metrics", f"{m!r}: {p}")
    for c in camp.criteria:
        p = criterion_problem(c, reports)
        if p:
            raise CampaignError(camp.path, f"criteria.{c.name}", p)


class NoScheduler(RuntimeError):
    """--scheduler names an address where no Dask scheduler answers."""


def warm_up():
    """Run on each worker before its first sample (WarmUp): import what a sample needs (a
    worker without the project's tools fails here, before any sample), keep the heap between
    samples, and remove the sample folders that killed workers left in this machine's scratch
    folder. Returns whether the worker has the C log index (build/lib/liblcmlog_index.so) that
    makes reading a log fast."""
    import telemetry.fastlog  # noqa: F401
    import telemetry.report  # noqa: F401
    from . import campaign_worker
    campaign_worker.keep_heap()
    campaign_worker.sweep_scratch()   # what killed workers left on this machine
    return _has_log_index()


def _warm_up_plugin():
    """A Dask worker plugin that runs warm_up on every worker of the cluster while a campaign
    runs: those there at the start and those that join later, which a one-off client.run would
    miss: the worker a LocalCluster's nanny starts in place of a killed one (whose sample folder
    it then sweeps at once, not at the next campaign) or one added to a cluster mid-campaign."""
    from distributed import WorkerPlugin

    class WarmUp(WorkerPlugin):
        def setup(self, worker):
            if not warm_up():
                logging.getLogger("distributed.worker").warning(
                    "campaign: this worker lacks build/lib/liblcmlog_index.so and reads logs without it, "
                    "several times slower; run 'make' in its checkout")
    return WarmUp()


WARM_UP_PLUGIN = "cuffsafe-campaign-warm-up"


def _has_log_index():
    import telemetry.fastlog
    return telemetry.fastlog.index_library() is not None


# A LocalCluster's housekeeping, made rarer: Dask's statistical profiler (every 10 ms in each
# worker), the memory monitor (100 ms), the system monitor (500 ms) and the event loops' tick
# (20 ms) are for its dashboard, which a campaign does not open. Measured here, an idle
# LocalCluster of 2 workers took 0.088-0.094 of a core with the defaults and 0.021-0.023 with
# these (the four together: each alone saved little), CPU that two busy workers on a 2-core machine
# would otherwise give up. docs/campaigns.md gives the same as environment variables for the
# workers of a cluster started by hand.
QUIET_CLUSTER = {"distributed.worker.profile.enabled": False,
                 "distributed.worker.memory.monitor-interval": "1s",
                 "distributed.admin.system-monitor.interval": "5s",
                 "distributed.admin.tick.interval": "200ms"}


def _client(workers, scheduler, connect_timeout_s=30.0):
    from dask.distributed import Client, LocalCluster
    if scheduler:
        try:
            return Client(scheduler, timeout=f"{connect_timeout_s}s"), None, f"the Dask cluster at {scheduler}"
        except OSError as e:
            raise NoScheduler(f"cannot reach the Dask scheduler at {scheduler}: {e} (docs/campaigns.md: "
                              "start one with 'dask scheduler', and workers with 'dask worker')") from None
    import dask
    with dask.config.set(QUIET_CLUSTER):   # the nannies hand it on to the worker processes
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               preload=[LOCAL_WORKER_PRELOAD])   # Ctrl-C is the client's (campaign_local)
    try:
        client = Client(cluster)
    except BaseException:
        cluster.close()
        raise
    return client, cluster, f"a LocalCluster of {workers} worker process{'es' if workers != 1 else ''} on {socket.gethostname()}"


def _executing(dask_worker):
    return len(dask_worker.state.executing)


def _let_running_end(client, timeout_s=10.0):
    """Interrupted: wait (at most timeout_s) for the samples the workers are running to end. A
    Ctrl-C stopped their robot-host runs too, so that takes a moment; closing the cluster under
    them instead had each worker log a CancelledError per running task and, as the scheduler
    went first, a heartbeat traceback (dask/distributed#7105) over the campaign's message."""
    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end:
        try:
            if not any(client.run(_executing).values()):
                return
        except Exception:  # noqa: BLE001  (a worker gone or not answering: close all the same)
            return
        time.sleep(0.05)


def execute(tasks, cache, workers, scheduler, progress=True, desc="campaign", rerun_failures=False,
            connect_timeout_s=30.0):
    """Results of the tasks, from the cache or run on Dask: ({sample: result}, info). Samples
    with the same key (the same drawn values) run once. Raises WorkerMismatch."""
    results, by_key = {}, {}
    for t in tasks:
        hit = cache.get(t["key"])
        if hit is not None and not (rerun_failures and hit["status"] != "ok"):
            results[t["sample"]] = dict(hit, sample=t["sample"], cached=True, kept_log=None)
        else:
            by_key.setdefault(t["key"], []).append(t)
    info = {"from_cache": len(results), "ran": len(by_key), "where": "no cluster (everything cached)",
            "workers": 0, "run_wall_s": 0.0}
    if not by_key:
        return results, info
    from dask.distributed import as_completed
    from distributed.scheduler import KilledWorker
    from tqdm import tqdm
    t_start = time.monotonic()
    client = cluster = None
    try:
        client, cluster, where = _client(workers, scheduler, connect_timeout_s)
        info["where"] = where
        info["workers"] = len(client.scheduler_info()["workers"])
        # every worker imports the report code now, not in its first sample; a worker that
        # cannot (no project tools) fails the registration, before any sample
        client.register_plugin(_warm_up_plugin(), name=WARM_UP_PLUGIN)
        slow = sorted(w for w, fast in client.run(_has_log_index).items() if not fast)
        if slow:   # correct results, but each sample's log read by lcm's reader: several times slower
            print(f"campaign: warning: {len(slow)} worker(s) ({', '.join(slow)}) lack the build's "
                  "build/lib/liblcmlog_index.so and read logs without it, several times slower; "
                  "run 'make' in their checkout", file=sys.stderr)
        todo = [ts[0] for ts in by_key.values()]
        futures = client.map(run_sample, todo, pure=False)
        t_submit = time.monotonic()
        bar = tqdm(total=len(todo), desc=desc, unit="sample", disable=not progress, file=sys.stderr,
                   smoothing=0.1, postfix={"cached": info["from_cache"]})
        lost = 0
        try:
            for fut in as_completed(futures):
                try:
                    res = fut.result()
                except (KilledWorker, SampleInterrupted):
                    # its worker died too often, or a signal from outside stopped its robot-host
                    # (that worker's machine being stopped): no result, nothing cached; the next
                    # run of the campaign runs it
                    lost += 1
                    bar.update(1)
                    continue
                except WorkerMismatch:
                    client.cancel(futures)
                    raise
                cache.put(res["key"], dict(res, kept_log=None))
                for t in by_key[res["key"]]:
                    results[t["sample"]] = dict(res, sample=t["sample"], cached=False)
                bar.update(1)
        except (KeyboardInterrupt, Interrupted):
            client.cancel(futures)   # nothing more starts
            if cluster is not None:   # ours; another's workers may run others' tasks
                _let_running_end(client)
            raise
        finally:
            bar.close()
        info["lost"] = lost
        info["run_wall_s"] = time.monotonic() - t_submit
        info["startup_s"] = t_submit - t_start
    finally:
        if client is not None and cluster is None:   # someone else's cluster: leave its workers as they were
            try:
                client.unregister_worker_plugin(WARM_UP_PLUGIN)
            except Exception:  # noqa: BLE001  (not registered, or the scheduler is gone)
                pass
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    return results, info


class Interrupted(Exception):
    """SIGTERM arrived: stop the way Ctrl-C does (KeyboardInterrupt), with the signal's status."""

    def __init__(self, signum):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _on_sigterm(signum, _frame):
    raise Interrupted(signum)


def cmd_run(a):
    camp = load(a.file)
    n = a.samples or camp.samples
    out = (a.out or ROOT / "build" / "campaigns" / camp.name).resolve()
    t0 = time.monotonic()
    preflight(camp, a.robot_host)
    out.mkdir(parents=True, exist_ok=True)
    keep_dir = out / "failing-logs" if a.keep_failing_logs else None
    samples, tasks = make_tasks(camp, n, a.robot_host, keep_dir)
    cache = Cache(None if a.no_cache else (a.cache or ROOT / "build" / "campaigns" / "cache"))
    try:
        results, info = execute(tasks, cache, a.workers or os.cpu_count() or 1, a.scheduler, progress=not a.no_progress, desc=camp.name,
                                rerun_failures=a.rerun_failures, connect_timeout_s=a.connect_timeout)
    except (WorkerMismatch, NoScheduler) as e:
        print(f"campaign: {e}", file=sys.stderr)
        return 1
    rows = [row(camp, s, results.get(s.id), command_line(t)) for s, t in zip(samples, tasks)]
    table = out / f"samples.{a.format}"
    for old in out.glob("samples.*"):
        old.unlink()
    write_table(rows, table, a.format)
    info.update(table=table.name, wall_s=time.monotonic() - t0,
                robot_host=a.robot_host, robot_host_sha256=tasks[0]["robot_host_sha256"] if tasks else None)
    s = summarise(camp, rows, info, out)
    for name, c in s["criteria"].items():
        rate = "-" if c["rate"] is None else f"{100 * c['rate']:.1f} %"
        print(f"campaign: {name}: {c['pass']} pass, {c['fail']} fail, {c['not_judged']} not judged, rate "
              f"{rate} (95 % {100 * c['ci95'][0]:.1f}-{100 * c['ci95'][1]:.1f} %)")
    print(f"campaign: {camp.name}: {s['samples']} samples, {s['completed']} completed, {s['run_failures']} run "
          f"failures, {s['lost']} lost; {info['ran']} runs, {info['from_cache']} from the cache, "
          f"{info['wall_s']:.1f} s on {info['where']}")
    print(f"campaign: {out / 'summary.md'}, {out / 'summary.json'}, {table}, {out / 'figures'}/")
    return 1 if s["lost"] else 0


def cmd_check(a):
    camp = load(a.file)
    preflight(camp, a.robot_host)
    _, tasks = make_tasks(camp, min(a.samples or camp.samples, 5), a.robot_host, None)
    print(f"campaign: {a.file}: ok ({camp.samples} samples, seed {camp.seed}, {len(camp.vary)} drawn keys, "
          f"{len(camp.metrics)} metrics, {len(camp.criteria)} criteria); the first samples:")
    for t in tasks:
        print(f"  {t['sample']}: {command_line(t)}")
    return 0


def _positive(v):
    n = int(v)
    if n < 1:
        raise argparse.ArgumentTypeError(f"wants an integer >= 1, got {v}")
    return n


def main(argv=None):
    ap = argparse.ArgumentParser(prog="tools/campaign", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    sub = ap.add_subparsers(required=True, metavar="{run,check}")
    for name, func, helptext in (("run", cmd_run, "run a campaign"),
                                 ("check", cmd_check, "check a campaign file and print its first samples")):
        p = sub.add_parser(name, help=helptext)
        p.set_defaults(func=func)
        p.add_argument("file", metavar="FILE", help="campaign file (campaigns/*.toml; docs/campaigns.md)")
        p.add_argument("--samples", type=_positive, metavar="N", help="samples to run (default: the file's); "
                       "the first N of the same campaign")
        p.add_argument("--robot-host", default=ROBOT_HOST, metavar="PATH",
                       help=f"the robot-host to run, relative to the repository root (default {ROBOT_HOST})")
    r = sub.choices["run"]
    r.add_argument("--out", type=pathlib.Path, metavar="DIR", help="output folder (default build/campaigns/NAME)")
    g = r.add_mutually_exclusive_group()
    g.add_argument("--workers", type=_positive, metavar="N",
                   help=f"LocalCluster worker processes (default: one per core, {os.cpu_count() or 1} here)")
    g.add_argument("--scheduler", metavar="URL", help="a running Dask scheduler, e.g. tcp://HOST:8786")
    r.add_argument("--connect-timeout", type=float, default=30.0, metavar="S",
                   help="with --scheduler: seconds to wait for the scheduler to answer (default %(default)s)")
    r.add_argument("--keep-failing-logs", action="store_true",
                   help="keep the LCM log of every sample that fails a criterion or whose run fails "
                        "(DIR/failing-logs/, on the worker's machine)")
    r.add_argument("--format", choices=("parquet", "csv"), default="parquet", help="the per-sample table's format")
    c = r.add_mutually_exclusive_group()
    c.add_argument("--cache", type=pathlib.Path, metavar="DIR", help="result cache (default build/campaigns/cache)")
    c.add_argument("--no-cache", action="store_true", help="run every sample, cache nothing")
    r.add_argument("--rerun-failures", action="store_true", help="run again the samples whose cached run failed")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    if getattr(a, "scheduler", None) and not a.scheduler.startswith(("tcp://", "tls://", "inproc://", "ucx://")):
        ap.error(f"--scheduler wants a Dask address such as tcp://HOST:8786, got {a.scheduler!r}")
    # SIGINT (Ctrl-C) or SIGTERM wherever it lands, the preflight included: a message and
    # 128 + the signal, not a traceback
    signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        return a.func(a)
    except CampaignError as e:
        print(f"campaign: error: {e}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, Interrupted) as e:
        signum = e.signum if isinstance(e, Interrupted) else signal.SIGINT
        more = ("; the finished samples are cached: run the same command again to continue"
                if a.func is cmd_run else "")
        print(f"\ncampaign: interrupted ({signal.Signals(signum).name}){more}", file=sys.stderr)
        return 128 + signum
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


if __name__ == "__main__":
    sys.exit(main())
