"""The naming scheme of docs/CONVENTIONS.md ("Names"), on every tracked C source and header."""
import pathlib
import re
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[3]
# Written by a generator with its own guard (tests/unit/e2e/gen_e2e_vectors.py).
GENERATED = {"tests/unit/e2e/e2e_vectors.h"}


def tracked(*patterns):
    out = subprocess.run(["git", "ls-files", *patterns], cwd=ROOT, capture_output=True, text=True, check=True)
    return [f for f in out.stdout.split() if f not in GENERATED]


def test_include_guards_follow_the_path():
    wrong = []
    for f in tracked("*.h"):
        m = re.search(r"^#ifndef (\w+)\s*\n#define \1\b", (ROOT / f).read_text(), re.M)
        want = re.sub(r"[^A-Za-z0-9]", "_", f[:-2]).upper() + "_H"
        if not m or m.group(1) != want:
            wrong.append((f, m.group(1) if m else None, want))
    assert not wrong, wrong


def test_typedefs_have_no_t_suffix():
    bad = []
    for f in tracked("*.h", "*.c"):
        for m in re.finditer(r"}\s*(\w+_t)\s*;|typedef\s+[\w\s\*]+?\b(\w+_t)\s*;", (ROOT / f).read_text()):
            bad.append((f, m.group(1) or m.group(2)))
    assert not bad, bad


def test_units_are_not_run_together():
    bad = [f for f in tracked("*.h", "*.c") if re.search(r"_radps\b|_mps\b", (ROOT / f).read_text())]
    assert not bad, bad
