"""docs/architecture.svg, the picture of docs/ARCHITECTURE.md, is the rendering of the current
docs/architecture.dot, and every path the picture names exists.

The SVG carries the sha256 of the source it was rendered from (a comment `make docs-figures`
writes, docs/docs.mk): a changed source with a stale SVG fails without Graphviz. With Graphviz
(`make deps` installs it) the source is rendered again by the same make rule, into a temporary
directory, and must give the committed SVG byte for byte: the picture is what the source says,
not something edited by hand."""
import hashlib
import pathlib
import re
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
DOT = ROOT / "docs/architecture.dot"
SVG = ROOT / "docs/architecture.svg"
STALE = "docs/architecture.svg is not the rendering of docs/architecture.dot: run `make docs-figures` and commit the SVG"

LABEL = re.compile(r'label="((?:[^"\\]|\\.)*)"')
# A path in the repository: a top-level folder of it, then the rest (folders end in '/').
PATH = re.compile(r"(?<![\w./-])((?:common|docs|firmware|host|mk|proto|sim|tests|tools)/[\w./-]*)")
# A C file named by itself ("rh_run.c (host/app/)"): it must exist somewhere in the sources.
C_FILE = re.compile(r"(?<![\w./-])(\w+\.[ch])\b")


def label_text():
    """The text the picture shows: every label of the source, its escapes (\\n, \\l) as breaks."""
    return "\n".join(re.sub(r"\\[nlr]", "\n", lab) for lab in LABEL.findall(DOT.read_text()))


def test_svg_was_rendered_from_the_current_source():
    m = re.search(r"<!-- source docs/architecture\.dot sha256 ([0-9a-f]{64}) -->", SVG.read_text())
    assert m, "docs/architecture.svg carries no source hash: render it with `make docs-figures`"
    assert m.group(1) == hashlib.sha256(DOT.read_bytes()).hexdigest(), STALE


def test_svg_is_the_rendering_of_the_source(tmp_path):
    if shutil.which("dot") is None:
        pytest.fail("Graphviz's dot is missing: run `make deps` (tools/deps/debian-packages.txt)")
    r = subprocess.run(["make", "--no-print-directory", "-s", "docs-figures", f"DOCS_FIGURES_OUT={tmp_path}"],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (tmp_path / "architecture.svg").read_bytes() == SVG.read_bytes(), STALE


def test_every_path_the_picture_names_exists():
    text = label_text()
    paths = sorted(set(PATH.findall(text)))
    assert len(paths) > 30, paths   # the picture names the folders of every part
    missing = [p for p in paths if not (ROOT / p).exists()]
    assert not missing, f"docs/architecture.dot names paths that do not exist: {missing}"
    not_dirs = [p for p in paths if p.endswith("/") and not (ROOT / p).is_dir()]
    assert not not_dirs, f"named as folders but not folders: {not_dirs}"
    sources = {p.name for part in ("common", "firmware", "host", "proto", "sim") for p in (ROOT / part).rglob("*.[ch]")}
    files = sorted(set(C_FILE.findall(text)))
    assert files, "the picture names no source file"
    unknown = [f for f in files if f not in sources]
    assert not unknown, f"docs/architecture.dot names C files that do not exist: {unknown}"


def test_every_process_and_bus_is_drawn():
    text = label_text()
    for name in ("robot-host", "cuff-node x3", "cuff-fault", "hil-run", "lcm-logger", "lcm-spy",
                 "vcan0", "vcan1", "vcan2", "LCM", "host/world/world.h", "cuffbus.h",
                 "compose.c", "compose_config.c", "rh_run.c", "rig_world.c", "stim_socketcan.c", "sil_nodes.c"):
        assert name in text, f"docs/architecture.dot does not show {name}"
