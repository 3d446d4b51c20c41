"""Where a worker writes a sample's temporary log: $TMPDIR when set, else /dev/shm when it has
room, else tempfile's default; the folder is gone when the sample ends, and one a killed worker
left is removed by the next campaign's warm-up on that machine."""
import os
import pathlib
import subprocess

from camphelp import small_campaign, wrapper
from cufftools import campaign, campaign_worker
from cufftools.campaign import make_tasks
from cufftools.campaign_spec import load


class _Vfs:
    def __init__(self, free_bytes):
        self.f_frsize, self.f_bavail = 4096, free_bytes // 4096


def _shm(monkeypatch, d, free_bytes):
    monkeypatch.setattr(campaign_worker, "SHM_DIR", str(d))
    real = os.statvfs
    monkeypatch.setattr(campaign_worker.os, "statvfs",
                        lambda p: _Vfs(free_bytes) if str(p) == str(d) else real(p))


def test_tmpdir_when_set_wins(tmp_path, monkeypatch):
    _shm(monkeypatch, tmp_path, 64 << 30)
    assert campaign_worker.scratch_dir({"TMPDIR": "/somewhere"}) == "/somewhere"


def test_shared_memory_when_it_has_room(tmp_path, monkeypatch):
    _shm(monkeypatch, tmp_path, campaign_worker.SHM_MIN_FREE_BYTES)
    assert campaign_worker.scratch_dir({}) == str(tmp_path)


def test_a_small_or_missing_shared_memory_is_not_used(tmp_path, monkeypatch):
    _shm(monkeypatch, tmp_path, 64 << 20)   # a container's default /dev/shm
    assert campaign_worker.scratch_dir({}) is None
    _shm(monkeypatch, tmp_path / "absent", 64 << 30)
    assert campaign_worker.scratch_dir({}) is None
    ro = tmp_path / "ro"
    ro.mkdir(mode=0o500)
    _shm(monkeypatch, ro, 64 << 30)
    if os.geteuid() != 0:   # root writes anywhere: access() says so
        assert campaign_worker.scratch_dir({}) is None


def test_a_sample_logs_in_the_scratch_dir_and_leaves_nothing_there(tmp_path, monkeypatch):
    shm = tmp_path / "shm"
    shm.mkdir()
    _shm(monkeypatch, shm, 64 << 30)
    monkeypatch.delenv("TMPDIR", raising=False)
    wrap = wrapper(tmp_path)
    _, tasks = make_tasks(load(small_campaign(tmp_path, samples=1)), 1, str(wrap), None)
    res = campaign_worker.run_sample(tasks[0])
    assert res["status"] == "ok", res["error"]
    assert res["report"]["duration_s"] == 1.5   # the log was written, read and reduced
    start = [line for line in (tmp_path / "calls").read_text().splitlines() if line.startswith("start")]
    log = start[-1].split("--log ")[1]
    assert log.startswith(f"{shm}/campaign-{os.getpid()}-0-"), log   # named for its worker
    assert list(pathlib.Path(shm).iterdir()) == []


def _dead_pid():
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


def test_folders_of_dead_workers_are_swept_and_no_others(tmp_path):
    dead = tmp_path / f"campaign-{_dead_pid()}-7-abcd1234"
    dead.mkdir()
    (dead / "sample.lcmlog").write_bytes(b"x" * 4096)   # what the orphaned robot-host wrote
    live = tmp_path / f"campaign-{os.getpid()}-3-efgh5678"   # this process: a live worker
    live.mkdir()
    other = tmp_path / "campaign-notapid-1-x"
    other.mkdir()
    plain = tmp_path / f"campaign-{_dead_pid()}-2-file"   # a file, not a sample folder
    plain.write_text("keep")
    assert campaign_worker.sweep_scratch(tmp_path) == 1
    assert not dead.exists()
    assert live.is_dir() and other.is_dir() and plain.is_file()
    assert campaign_worker.sweep_scratch(tmp_path) == 0


def test_warm_up_sweeps_this_machines_scratch_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("TMPDIR", str(tmp_path))   # scratch_dir(): $TMPDIR wins
    dead = tmp_path / f"campaign-{_dead_pid()}-0-zzzz"
    dead.mkdir()
    campaign.warm_up()
    assert not dead.exists()
