"""One campaign sample, run where Dask puts it (a worker process of this machine or another):
robot-host in SIL lockstep writing an LCM log, the log reduced to tools/report's dictionary
in the worker, the log deleted (or kept when the sample failed and the campaign asked).

What a worker needs: this checkout's build (build/bin/robot-host and the models it loads,
build/gen/sim/), the same scenario files and the project venv (`make deps`: the tools, Dask at
the client's version). Paths travel relative to the repository root and are resolved against
the worker's own checkout (cufftools.ROOT), so machines may hold it in different folders; the
client sends the hashes of robot-host and the scenario file it keyed the sample's cache entry
with, and a worker whose files differ refuses the sample (WorkerMismatch) instead of running
another build under that key.

A robot-host that exits non-zero, is killed by a signal or outlives the sample's timeout is a
result (status run_failure / timeout, the exit status and its stderr's tail), never an
exception: Dask re-runs a task only when its worker is lost, so such a sample is not retried.
"""
import ctypes
import functools
import hashlib
import json
import os
import pathlib
import re
import resource
import shlex
import shutil
import signal
import socket
import subprocess
import tempfile
import time

from . import ROOT
from .silcmd import sil_argv

ROBOT_HOST = "build/bin/robot-host"
STDERR_TAIL = 2000


# glibc's mallopt parameters (malloc.h) and what keep_heap sets them to
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
MMAP_THRESHOLD_BYTES = 32 << 20    # glibc's largest on 64-bit (4 MiB x sizeof(long))
TRIM_THRESHOLD_BYTES = 256 << 20


def keep_heap():
    """Let this worker process keep freed memory for the next sample instead of handing it back
    to the kernel: True when glibc took both settings.

    Reducing a log allocates a dozen arrays of 0.1-12 MB (the file's bytes, the gathered
    payloads, the columns). By default glibc gives each such block its own mmap, and Dask's
    nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, so every sample maps fresh pages and
    faults on each of them: measured on this machine, build_report(read_log_fast(log)) of an
    8-plant-second log took 40 ms median in a worker against 23 ms with these settings. Run
    on every worker (tools/campaign's warm_up), so it holds on a remote cluster too."""
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):   # not glibc: nothing to tune
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES)) & bool(
        mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES))


class WorkerMismatch(RuntimeError):
    """This worker's robot-host or scenario file is not the client's."""


class SampleInterrupted(RuntimeError):
    """A signal from outside (SIGINT, SIGTERM: a Ctrl-C, a batch system or service manager
    stopping this worker's machine) stopped the sample's robot-host: not a result of the
    sample, so not recorded; the client counts it lost, and the next run of the campaign runs it."""


# robot-host's exit status when SIGINT or SIGTERM stopped it (128 + N), or the signal itself
# when it was killed by one before its handler was in place
INTERRUPTED_EXITS = {128 + signal.SIGINT, 128 + signal.SIGTERM, -signal.SIGINT, -signal.SIGTERM}


@functools.lru_cache(maxsize=64)
def _sha256_cached(path, mtime_ns, size):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def sha256_file(path):
    """sha256 of a file's content (cached per path, modification time and size)."""
    st = os.stat(path)
    return _sha256_cached(str(path), st.st_mtime_ns, st.st_size)


def build_sha256(robot_host, root=None):
    """sha256 over what a run depends on besides its scenario: the robot-host binary and the
    MuJoCo models it may load (build/gen/sim/: each X.xml and the X.mjb compiled from it, which
    the plant loads instead when it is at least as new, docs/plant.md). The models are generated
    beside the binary, not linked into it, so a changed model does not change the binary; and an
    .mjb holds the model as the MuJoCo that compiled it laid it out, so it also tells two
    workers' MuJoCo builds apart where their XML is the same."""
    root = root or ROOT
    h = hashlib.sha256(sha256_file(resolve(robot_host, root)).encode())
    models = root / "build" / "gen" / "sim"
    for m in sorted([*models.glob("*.xml"), *models.glob("*.mjb")]):
        h.update(f"\0{m.name}\0{sha256_file(m)}".encode())
    return h.hexdigest()


def resolve(rel, root=None):
    p = pathlib.Path(rel)
    return p if p.is_absolute() else (root or ROOT) / p


def _argv(task, robot_host, scenario, log):
    return sil_argv(robot_host, scenario, log=log, duration=task.get("duration_s"), sets=task["sets"])


def command(task, log, root=None):
    """robot-host's argv for a task (paths as given: relative ones against root)."""
    return _argv(task, str(resolve(task["robot_host"], root)), str(resolve(task["scenario"], root)), log)


def command_line(task, log="/tmp/sample.lcmlog"):
    """The command that reproduces a sample, from the repository root, as one shell line."""
    return shlex.join(_argv(task, task["robot_host"], task["scenario"], log))


# A sample's log lives only until the worker has reduced it, so it goes to memory (tmpfs)
# where the machine has room there: on this machine a run writing to /dev/shm took 3 % less
# CPU than on the ext4 /tmp (no block allocation or journal), and deleting the 12 MB log 1.1 ms
# against 2.4 ms. Room means SHM_MIN_FREE_BYTES free, so a container's 64 MB /dev/shm (Docker's
# default), which a few workers' logs would fill, is not used.
SHM_DIR = "/dev/shm"
SHM_MIN_FREE_BYTES = 1 << 30


def scratch_dir(environ=None):
    """The folder for a sample's temporary log: $TMPDIR when set (the user's choice), else
    /dev/shm when it is a writable directory with SHM_MIN_FREE_BYTES free, else None
    (tempfile's default)."""
    environ = os.environ if environ is None else environ
    if environ.get("TMPDIR"):
        return environ["TMPDIR"]
    try:
        st = os.statvfs(SHM_DIR)
    except OSError:
        return None
    room = st.f_bavail * st.f_frsize >= SHM_MIN_FREE_BYTES
    return SHM_DIR if room and os.path.isdir(SHM_DIR) and os.access(SHM_DIR, os.W_OK | os.X_OK) else None


# A sample's folder is named for the worker process that made it, SCRATCH_PREFIX-PID-SAMPLE-XXXX,
# so that a worker killed mid-sample (the OOM killer, a preempted node) leaves a folder whose
# owner is known to be gone: its robot-host runs on and writes its 12 MB log there, in memory
# on tmpfs, where nothing else would ever delete it.
SCRATCH_PREFIX = "campaign"
_STALE = re.compile(rf"{SCRATCH_PREFIX}-(\d+)-\d+-")


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:   # someone else's process: alive
        return True
    return True


def sweep_scratch(folder=None):
    """Remove the sample folders that workers no longer alive left in the scratch folder (this
    machine's: /dev/shm or $TMPDIR or tempfile's default, as scratch_dir says); returns how many.
    Only this user's, and only those whose worker's process is gone; a folder whose robot-host
    still runs is removed all the same (its open log is freed when it exits). Run by every
    worker before its first sample of a campaign (tools/campaign's warm_up)."""
    folder = pathlib.Path(folder or scratch_dir() or tempfile.gettempdir())
    removed = 0
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return 0
    for e in entries:
        m = _STALE.match(e.name)
        try:
            mine = e.is_dir(follow_symlinks=False) and e.stat(follow_symlinks=False).st_uid == os.getuid()
        except OSError:
            continue
        if m and mine and not _alive(int(m.group(1))):
            shutil.rmtree(e.path, ignore_errors=True)
            removed += not os.path.exists(e.path)
    return removed


def _failing(task, report):
    from .campaign_spec import evaluate
    return any(evaluate(c, report) is False for c in task.get("criteria", ()))


def run_sample(task):
    """Run one sample; returns a dict: sample, key, status (ok | run_failure | timeout),
    exit_status (None on a timeout; negative: killed by that signal), run_s (robot-host's wall
    time), run_cpu_s (its CPU time, user + system), reduce_s and reduce_cpu_s (reading the log
    and the report: wall and this process's CPU time), wall_s (the whole task), report (the
    tools/report dictionary, its log path removed; None unless ok), error (stderr's tail),
    kept_log (path where the log was kept, or None), worker (host and pid)."""
    t_task = time.monotonic()
    bin_path = resolve(task["robot_host"])
    scen_path = resolve(task["scenario"])
    checks = (("robot-host (with the models in build/gen/sim/)", bin_path, task["robot_host_sha256"],
               lambda: build_sha256(task["robot_host"])),
              ("scenario", scen_path, task["scenario_sha256"], lambda: sha256_file(scen_path)))
    for what, p, want, digest in checks:
        try:
            have = digest()
        except OSError as e:
            raise WorkerMismatch(f"worker {socket.gethostname()}: {what} {p}: {e.strerror}; a worker needs the "
                                 "client's build and scenario files (docs/campaigns.md)") from None
        if have != want:
            raise WorkerMismatch(f"worker {socket.gethostname()}: {what} {p} is not the client's (sha256 "
                                 f"{have[:12]} here, {want[:12]} there): build the same commit on every worker")
    tmp = pathlib.Path(tempfile.mkdtemp(prefix=f"{SCRATCH_PREFIX}-{os.getpid()}-{task['sample']}-", dir=scratch_dir()))
    log = tmp / "sample.lcmlog"
    out = {"sample": task["sample"], "key": task["key"], "status": "ok", "exit_status": None,
           "run_s": None, "run_cpu_s": None, "reduce_s": None, "reduce_cpu_s": None, "wall_s": None, "report": None, "error": None, "kept_log": None,
           "worker": f"{socket.gethostname()}:{os.getpid()}"}
    try:
        t0 = time.monotonic()
        ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        try:
            r = subprocess.run(command(task, log), capture_output=True, text=True, timeout=task["timeout_s"],
                               cwd=ROOT, stdin=subprocess.DEVNULL)
            out["exit_status"] = r.returncode
            if r.returncode in INTERRUPTED_EXITS:
                raise SampleInterrupted(f"sample {task['sample']}: robot-host stopped by a signal from outside "
                                        f"(exit {r.returncode}) on worker {socket.gethostname()}")
            if r.returncode != 0:
                out["status"] = "run_failure"
                out["error"] = (r.stderr or "")[-STDERR_TAIL:].strip() or f"exit status {r.returncode}"
        except subprocess.TimeoutExpired as e:   # subprocess.run has killed it
            out["status"] = "timeout"
            err = e.stderr.decode(errors="replace") if isinstance(e.stderr, bytes) else (e.stderr or "")
            out["error"] = (f"robot-host still running after {task['timeout_s']:g} s wall time; killed. "
                            + err[-STDERR_TAIL:].strip()).strip()
        out["run_s"] = time.monotonic() - t0
        ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        out["run_cpu_s"] = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
        if out["status"] == "ok":
            t1, c1 = time.monotonic(), time.process_time()
            from telemetry.fastlog import read_log_fast
            from telemetry.logread import LogError
            from telemetry.report import build_report
            try:
                rep = build_report(read_log_fast(log, mapped=True))   # our own file: mapped
                rep.pop("log", None)   # a temporary path: not part of the result
                if rep["run"]["finished"] is not True:
                    # robot-host writes the run's last record at its end: a log without it is
                    # part of the run (a disk that filled, a robot-host that does not report
                    # it), whose metrics would be a shorter run's
                    out["status"] = "run_failure"
                    out["error"] = ("robot-host exited 0 but its log ends before the run's end (no final "
                                    "CUFF_RUN record): the log is incomplete")
                else:
                    out["report"] = json.loads(json.dumps(rep, allow_nan=False))
            except LogError as e:
                out["status"] = "run_failure"
                out["error"] = f"robot-host exited 0 but its log is bad: {e}"
            out["reduce_s"] = time.monotonic() - t1
            out["reduce_cpu_s"] = time.process_time() - c1
        keep = task.get("keep_dir") and (out["status"] != "ok" or _failing(task, out["report"]))
        if keep and log.exists():
            d = pathlib.Path(task["keep_dir"])
            d.mkdir(parents=True, exist_ok=True)
            dest = d / f"sample-{task['sample']:06d}.lcmlog"
            shutil.move(str(log), dest)
            out["kept_log"] = str(dest)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    out["wall_s"] = time.monotonic() - t_task
    return out
