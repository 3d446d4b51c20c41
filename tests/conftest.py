"""Shared pytest set-up: paths of the project and its programs, and helpers for fixtures.

What the tests import comes from the project venv: the tools' packages (cufffault, cufftools,
telemetry, cuffdesc) are installed there editable by `make deps` (pyproject.toml), and the
generated LCM types (cuffsafe) are found through the .pth file it writes; child processes run
with the venv's Python find the same. A test's helper modules beside it (hostrun, qp_gen, ...)
import by name: pytest's default (prepend) import mode puts each test file's directory, and this
file's, on the import path. A helper in another directory: load_helper.
"""
import importlib.util
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
BUILD = ROOT / "build"
BIN = BUILD / "bin"


def load_helper(path):
    """The test helper module tests/PATH, for a test in another directory than the helper's
    (tests/can/test_hil_system.py uses tests/py/app/hostrun.py). Registered under its own name
    unless that is taken, so a later `import hostrun` of the tests beside it gets the same module."""
    path = ROOT / "tests" / path
    mod = sys.modules.get(path.stem)
    if mod is not None and pathlib.Path(getattr(mod, "__file__", "")).resolve() == path.resolve():
        return mod
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return sys.modules.setdefault(path.stem, mod)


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
