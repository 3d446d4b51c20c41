#!/usr/bin/env python3
"""tools/testcount.py: the test counts of tools/run-tests (usage: tools/testcount.py --help).
The code is tools/cufftools/testcount.py, which `make deps` installs into the project venv;
run-tests runs this file with the venv's Python first on PATH."""
import sys

try:
    from cufftools.testcount import cli
except ImportError as exc:
    print(f"testcount.py: {exc}: run it with the project venv's Python (.venv/bin/python), "
          f"after 'make deps'", file=sys.stderr)
    sys.exit(2)   # this tool broke: tools/run-tests must not read it as "tests failed"

sys.exit(cli())
