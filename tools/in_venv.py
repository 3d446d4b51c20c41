"""Run the calling tools/ script in the project venv (.venv), which has the pinned packages
(lcm, python-can, cantools, ...), whatever python3 started it. Import it first:

    import in_venv  # noqa: F401  (re-execs under .venv/bin/python when needed)
"""
import os
import pathlib
import sys

_VENV = pathlib.Path(__file__).resolve().parent.parent / ".venv"
_PY = _VENV / "bin" / "python"
if pathlib.Path(sys.prefix).resolve() != _VENV.resolve() and _PY.exists() and not os.environ.get("IN_VENV_DONE"):
    os.environ["IN_VENV_DONE"] = "1"
    os.execv(str(_PY), [str(_PY), os.path.abspath(sys.argv[0])] + sys.argv[1:])
