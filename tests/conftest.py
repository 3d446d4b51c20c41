"""Shared pytest set-up: paths of the project, its generated Python code and its programs."""
import os
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
BUILD = ROOT / "build"
BIN = BUILD / "bin"
GEN_PY = BUILD / "gen" / "lcm" / "python"

for p in (GEN_PY, ROOT / "proto", ROOT / "tools"):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))

# Child processes (tools, subscribers) find the same modules.
os.environ["PYTHONPATH"] = os.pathsep.join(
    [str(GEN_PY), str(ROOT / "proto"), str(ROOT / "tools")] + [os.environ.get("PYTHONPATH", "")]
).rstrip(os.pathsep)


import pytest  # noqa: E402


@pytest.hookimpl(tryfirst=True, hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Expose each phase's result to fixtures (item.rep_setup, rep_call, rep_teardown), so a
    fixture can keep a failed test's logs."""
    outcome = yield
    rep = outcome.get_result()
    setattr(item, "rep_" + rep.when, rep)


def keep_logs(src, keep_root, request):
    """Copy a test's log directory to keep_root/<test name> (build/test-results/...), so a failed
    test's logs outlive pytest's temporary directories."""
    import shutil
    dest = pathlib.Path(keep_root) / request.node.name
    shutil.rmtree(dest, ignore_errors=True)
    shutil.copytree(src, dest)
    print(f"kept the logs of the failed test in {dest}")


def failed(request):
    """The test's call phase failed (for fixtures' teardown; see pytest_runtest_makereport)."""
    rep = getattr(request.node, "rep_call", None)
    return rep is not None and rep.failed
