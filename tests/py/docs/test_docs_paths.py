"""The README and docs/ stay inside the repository, and the README's layout table is complete.

- No doc points outside the repository: no path of this or any machine (/work/..., /home/...),
  no relative path leaving the repository (../shared/...), no link to a file that is not in it.
  Links to public web pages (https://...) are fine, and so are example file names under /tmp in
  commands.
- The README's layout table has a row for every top-level folder of the repository and names,
  in that row, every folder below host/, sim/, firmware/ and tools/ and the folders of tests/.
- Every repository path docs/ARCHITECTURE.md names exists."""
import glob
import pathlib
import re
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[3]
DOCS = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
MACHINE_PATH = re.compile(r"(?<![\w.])/(?:work|home|root|Users|mnt|srv|opt)/")
UP_PATH = re.compile(r"(?<![\w/.])((?:\.\./)+[\w./-]*)")
LINK = re.compile(r"\]\(([^)\s]+)\)")
CODE = re.compile(r"`([^`]+)`")
REPO_PATH = re.compile(r"^(?:\.ci|common|docs|firmware|host|mk|proto|sim|tests|tools)/[\w./*{},-]*$")


def rel(p):
    return p.relative_to(ROOT)


def inside(path):
    try:
        path.resolve().relative_to(ROOT)
        return True
    except ValueError:
        return False


def test_no_doc_points_outside_the_repository():
    bad = []
    for doc in DOCS:
        for n, line in enumerate(doc.read_text().splitlines(), 1):
            for m in MACHINE_PATH.finditer(line):
                bad.append(f"{rel(doc)}:{n}: a path of a machine: {line[m.start():m.start() + 40]}")
            for m in UP_PATH.finditer(line):
                target = doc.parent / m.group(1).split("#")[0]
                if not inside(target) or not target.exists():
                    bad.append(f"{rel(doc)}:{n}: {m.group(1)} is not in the repository")
            for m in LINK.finditer(line):
                url = m.group(1)
                if re.match(r"^(https?|mailto):", url) or url.startswith("#"):
                    continue
                target = doc.parent / url.split("#")[0]
                if not inside(target) or not target.exists():
                    bad.append(f"{rel(doc)}:{n}: link to {url}, which is not a file of the repository")
    assert not bad, "\n".join(bad)


def tracked_folders():
    out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    folders = set()
    for f in out.decode().split("\0"):
        parts = f.split("/")[:-1]
        folders.update("/".join(parts[:i]) for i in range(1, len(parts) + 1))
    return folders


def layout_rows():
    text = (ROOT / "README.md").read_text()
    table = text[text.index("## Layout"):].split("\n\n")
    rows = {}
    for line in "\n".join(b for b in table if b.lstrip().startswith("|")).splitlines():
        m = re.match(r"^\| `([^`]+)/` \|(.*)\|$", line)
        if m:
            rows[m.group(1)] = CODE.findall(m.group(2))
    return rows


def test_readme_layout_names_every_folder():
    folders = tracked_folders()
    rows = layout_rows()
    top = sorted(f for f in folders if "/" not in f)
    assert not [f for f in top if f not in rows], f"README layout: no row for {[f for f in top if f not in rows]}"
    missing = []
    for f in sorted(folders):
        part, _, sub = f.partition("/")
        if not sub or part not in ("host", "sim", "firmware", "tools", "tests"):
            continue
        if part == "tests" and "/" in sub:
            continue   # tests/: its own folders; what is under them is named by the tests' folders
        if not any(tok == sub + "/" or tok.startswith(sub + "/") for tok in rows[part]):
            missing.append(f)
    assert not missing, f"README layout table does not name: {missing}"


def test_architecture_paths_exist():
    doc = ROOT / "docs/ARCHITECTURE.md"
    named = [t for t in CODE.findall(doc.read_text()) if REPO_PATH.match(t)]
    assert len(named) > 20
    missing = [t for t in named if not glob.glob(str(ROOT / re.sub(r"\{[^}]*\}", "*", t)))]
    assert not missing, f"docs/ARCHITECTURE.md names paths that do not exist: {missing}"
