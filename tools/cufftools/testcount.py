"""Count tests, not suites, for tools/run-tests, from each tool's own result output.

usage: tools/testcount.py [--results DIR] c-program NAME KIND RC
       tools/testcount.py [--results DIR] summary SUITE=RC...

  c-program  record one program of the c suite (KIND cmocka or plain, RC its exit status)
             and print its counts, with the message of every failed case
  summary    print one line per suite ("  PASS  c: 412 passed, 0 failed"), what failed or
             was skipped below it, and last "tests: N passed, N failed[, N skipped]";
             exit 0 if every suite passed, 1 if not, 2 if this tool itself broke

Where the results come from (DIR, default build/test-results; tools/run-tests removes each
suite's files before the suite runs, so nothing from an earlier run is counted):
  c     c/programs.jsonl (one record per program, written by c-program) and c/NAME.GROUP.xml,
        cmocka's XML (CMOCKA_MESSAGE_OUTPUT=xml, CMOCKA_XML_FILE=c/NAME.%g.xml); a plain
        program (the fuzz regression runners) is one test, decided by its exit status
  py    py.xml, pytest --junitxml
  mcu   mcu.log, tools/mcu-test's output: its last line "mcu: N passed, N failed[, N skipped]"
        and its "  FAIL  ..." lines
  fuzz  fuzz.log, make fuzz-smoke's output: one test per harness named in a line
        "fuzz HARNESS: ...", failed if tests/fuzz/run-fuzz printed "fuzz HARNESS: FAILED ..."
  can   can.xml, pytest --junitxml (written inside tools/canvm onto the shared directory)

In a JUnit file a test case with a <failure> or <error> counts as failed (pytest reports a
setup or teardown error as a test case of its own), one with <skipped> as skipped (xfail
included); errors a suite reports outside any test case (cmocka: a failed group setup)
count as failed too. Whatever leaves no result, an unreadable one, or none of the expected
lines (a crash, a hang killed by a time limit) counts as one failed test named after what
failed; so does a suite that exits non-zero while its results show no failure, and one that
ran no test at all.
"""
import argparse
import dataclasses
import json
import pathlib
import re
import sys
import traceback
import xml.etree.ElementTree as ET

SUITES = ("c", "py", "mcu", "fuzz", "can")
LIST_MAX = 10  # lines of failed or skipped tests listed per suite in the summary
MCU_LAST = re.compile(r"mcu: (\d+) passed, (\d+) failed(?:, (\d+) skipped)?")
FUZZ_LINE = re.compile(r"fuzz ([\w.-]+): (.*)")


@dataclasses.dataclass
class Count:
    passed: int = 0
    failed: int = 0
    skipped: int = 0
    failures: list = dataclasses.field(default_factory=list)  # (what, detail) per failed test
    skips: list = dataclasses.field(default_factory=list)     # what, per skipped test

    def fail(self, what, detail="", n=1):
        self.failed += n
        self.failures.append((what, detail))

    def __iadd__(self, other):
        for f in dataclasses.fields(self):
            setattr(self, f.name, getattr(self, f.name) + getattr(other, f.name))
        return self

    def text(self):
        s = f"{self.passed} passed, {self.failed} failed"
        return s + (f", {self.skipped} skipped" if self.skipped else "")


def exit_text(rc):
    """How a process ended, from its exit status as bash and timeout(1) report it."""
    if rc in (124, 137):
        return f"exit {rc}: timed out"
    if rc > 128:
        return f"exit {rc}: killed by signal {rc - 128}"
    return f"exit {rc}"


def _first_line(text):
    return next(iter((text or "").strip().splitlines()), "")


def _int(attr):
    return int(attr) if attr and attr.isdigit() else 0


def junit(path, prefix=""):
    """Count the test cases of a JUnit XML file (pytest --junitxml, cmocka's XML output)."""
    c = Count()
    try:
        root = ET.parse(path).getroot()
    except FileNotFoundError:
        c.fail(f"{prefix}no result file {path}")
        return c
    except (ET.ParseError, OSError) as e:
        c.fail(f"{prefix}unreadable result file {path}: {e}")
        return c
    suites = [root] if root.tag == "testsuite" else root.findall("testsuite")
    for suite in suites:
        bad = 0
        for case in suite.findall("testcase"):
            name = "::".join(x for x in (case.get("classname"), case.get("name")) if x)
            problem = next((e for e in case if e.tag in ("failure", "error")), None)
            skip = case.find("skipped")
            if problem is not None:
                bad += 1
                why = _first_line(problem.get("message") or problem.text) or problem.tag
                c.fail(f"{prefix}{name}: {why}", (problem.text or "").strip())
            elif skip is not None:
                c.skipped += 1
                why = _first_line(skip.get("message") or skip.text)
                c.skips.append(f"{prefix}{name}" + (f": {why}" if why else ""))
            else:
                c.passed += 1
        loose = _int(suite.get("failures")) + _int(suite.get("errors")) - bad
        if loose > 0:
            c.fail(f"{prefix}{suite.get('name')}: {loose} error(s) outside any test case "
                   "(e.g. a failed group setup)", n=loose)
    return c


def c_program(cdir, name, kind, rc):
    """One program of the c suite: its cmocka XML files, or (plain) its exit status."""
    c = Count()
    if kind == "plain":
        if rc == 0:
            c.passed = 1
        else:
            c.fail(f"{name}: {exit_text(rc)}")
        return c
    files = sorted(cdir.glob(f"{name}.*.xml"))
    if not files:
        c.fail(f"{name}: no result file ({exit_text(rc)}; crashed or killed before cmocka "
               "wrote its XML)")
    for f in files:
        c += junit(f, f"{name}: ")
    if rc != 0 and c.failed == 0:
        c.fail(f"{name}: {exit_text(rc)} although its results show no failure (e.g. a leak "
               "found at exit)")
    return c


def count_c(results):
    c = Count()
    manifest = results / "c" / "programs.jsonl"
    try:
        records = [json.loads(x) for x in manifest.read_text().splitlines() if x.strip()]
    except OSError:
        records = []
    if not records:
        c.fail(f"c: no test program ran (nothing in {manifest})")
    for r in records:
        c += c_program(results / "c", r["name"], r["kind"], r["rc"])
    return c


def count_log(results, suite, parse):
    """A suite counted from its captured output, RESULTS/SUITE.log, by parse(lines, log)."""
    log = results / f"{suite}.log"
    try:
        lines = log.read_text(errors="replace").splitlines()
    except OSError:
        c = Count()
        c.fail(f"{suite}: no output file {log}")
        return c
    return parse(lines, log)


def _mcu(lines, log):
    c = Count()
    last = next((x.strip() for x in reversed(lines) if x.strip()), "")
    m = MCU_LAST.fullmatch(last)
    if not m:
        c.fail(f"mcu: tools/mcu-test printed no last line 'mcu: N passed, N failed' "
               f"(crashed or killed; {log})")
        return c
    c.passed, c.failed, c.skipped = (int(x or 0) for x in m.groups())
    c.failures = [(x[len("  FAIL  "):], "") for x in lines if x.startswith("  FAIL  ")]
    return c


def _fuzz(lines, log):
    c = Count()
    verdict = {}  # harness -> its FAILED line, or None
    for x in lines:
        m = FUZZ_LINE.fullmatch(x.strip())
        if m:
            h, rest = m.groups()
            verdict.setdefault(h, None)
            if rest.startswith("FAILED"):
                verdict[h] = rest
    if not verdict:
        c.fail(f"fuzz: no harness ran (no 'fuzz HARNESS: ...' line in {log})")
    for h, failed in verdict.items():
        if failed:
            c.fail(f"fuzz {h}: {failed.removeprefix('FAILED').lstrip(', ')}")
        else:
            c.passed += 1
    return c


def count_mcu(results):
    return count_log(results, "mcu", _mcu)


def count_fuzz(results):
    return count_log(results, "fuzz", _fuzz)


COUNTERS = {
    "c": count_c,
    "py": lambda results: junit(results / "py.xml", "py: "),
    "mcu": count_mcu,
    "fuzz": count_fuzz,
    "can": lambda results: junit(results / "can.xml", "can: "),
}


def count_suite(results, suite, rc):
    """A suite's counts, with the two rules that keep a broken suite from reading 0 failed."""
    c = COUNTERS[suite](results)
    if c.passed + c.failed == 0:
        c.fail(f"{suite}: no test ran" + (f" ({c.skipped} skipped)" if c.skipped else ""))
    if rc != 0 and c.failed == 0:
        c.fail(f"{suite}: {exit_text(rc)} although its results show no failure")
    return c


def _listed(label, items, more_in):
    out = [f"          {label}: {x}" for x in items[:LIST_MAX]]
    if len(items) > LIST_MAX:
        out.append(f"          ... and {len(items) - LIST_MAX} more ({more_in})")
    return out


def summary(results, codes):
    """(lines, ok) for the suites run, codes [(suite, rc)] in their order."""
    total, lines, ok = Count(), [], True
    for suite, rc in codes:
        c = count_suite(results, suite, rc)
        good = rc == 0 and c.failed == 0
        ok &= good
        lines.append(f"  {'PASS' if good else 'FAIL'}  {suite}: {c.text()}"
                     + ("" if good else f" ({exit_text(rc)})"))
        named = [w for w, _ in c.failures] or ([f"see {suite}'s output above"] if c.failed else [])
        lines += _listed("failed", named, f"{suite}'s output above")
        lines += _listed("skipped", c.skips, f"{suite}'s output above")
        total += c
    lines.append(f"tests: {total.text()}")
    return lines, ok


def _c_program(a):
    cdir = a.results / "c"
    cdir.mkdir(parents=True, exist_ok=True)
    with open(cdir / "programs.jsonl", "a") as f:
        f.write(json.dumps({"name": a.name, "kind": a.kind, "rc": a.rc}) + "\n")
    c = c_program(cdir, a.name, a.kind, a.rc)
    print(f"{a.name}: {c.text()}")
    for what, detail in c.failures:
        print(f"  FAILED  {what}")
        print("".join(f"    {x}\n" for x in detail.splitlines()), end="")
    return 0


def _summary(a):
    lines, ok = summary(a.results, a.codes)
    print("\n".join(lines))
    return 0 if ok else 1


def _suite_rc(x):
    suite, _, rc = x.partition("=")
    if suite not in SUITES or not rc.lstrip("-").isdigit():
        raise argparse.ArgumentTypeError(f"want SUITE=RC with SUITE one of {', '.join(SUITES)}, got '{x}'")
    return suite, int(rc)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=pathlib.Path, default=pathlib.Path("build/test-results"))
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("c-program")
    p.add_argument("name")
    p.add_argument("kind", choices=("cmocka", "plain"))
    p.add_argument("rc", type=int)
    p.set_defaults(func=_c_program)
    s = sub.add_parser("summary")
    s.add_argument("codes", nargs="+", type=_suite_rc, metavar="SUITE=RC")
    s.set_defaults(func=_summary)
    a = ap.parse_args(argv)
    return a.func(a)


def cli(argv=None):
    """main() for the command line (tools/testcount.py): a bug here exits 2, which must not read
    as "tests failed" (tools/run-tests says so)."""
    try:
        return main(argv)
    except Exception:
        traceback.print_exc()
        return 2


if __name__ == "__main__":
    sys.exit(cli())
