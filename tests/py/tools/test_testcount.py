"""tools/testcount.py: make test's last line counts tests across the suites, from each tool's
own results, and a suite or program that crashes or leaves no result is a failed test, never
0 failed. The XML below is what the tools wrote: cmocka 1.1.5 (CMOCKA_MESSAGE_OUTPUT=xml) and
pytest 9 (--junitxml)."""
import json
import pathlib
import subprocess
import sys

import pytest

from cufftools import testcount

TOOL = pathlib.Path(__file__).resolve().parents[3] / "tools" / "testcount.py"

# cmocka: ok, bad (fails), sk (skip()), odd.
CMOCKA_XML = """<?xml version="1.0" encoding="UTF-8" ?>
<testsuites>
  <testsuite name="tests" time="0.000" tests="4" failures="1" errors="0" skipped="1" >
    <testcase name="ok" time="0.000" >
    </testcase>
    <testcase name="bad" time="0.000" >
      <failure><![CDATA[0x1 != 0x2
v.c:10: error: Failure!]]></failure>
    </testcase>
    <testcase name="sk" time="0.000" >
      <skipped/>
    </testcase>
    <testcase name="odd" time="0.000" >
    </testcase>
  </testsuite>
</testsuites>
"""
CMOCKA_ALL_PASS = """<?xml version="1.0" encoding="UTF-8" ?>
<testsuites>
  <testsuite name="tests" time="0.000" tests="3" failures="0" errors="0" skipped="0" >
    <testcase name="test_boot_to_preop" time="0.000" >
    </testcase>
    <testcase name="test_transition_table" time="0.000" >
    </testcase>
    <testcase name="test_fault_only_from_op" time="0.000" >
    </testcase>
  </testsuite>
</testsuites>
"""
# cmocka when the group setup fails: no test case at all, one error on the suite.
CMOCKA_GROUP_SETUP_FAILED = """<?xml version="1.0" encoding="UTF-8" ?>
<testsuites>
  <testsuite name="tests" time="0.000" tests="0" failures="0" errors="1" skipped="0" >
  </testsuite>
</testsuites>
"""
# cmocka does not escape the group name: a group called "a & b" writes no well-formed XML.
CMOCKA_BROKEN = CMOCKA_ALL_PASS.replace('name="tests"', 'name="a & b"')
# pytest: test_ok passes, test_bad fails, test_skip is skipped, test_teardown_err fails and
# errors in teardown (two test cases, as pytest counts it: "2 failed, 1 error"), test_xf xfails.
PYTEST_XML = (
    '<?xml version="1.0" encoding="utf-8"?><testsuites name="pytest tests"><testsuite '
    'name="pytest" errors="1" failures="2" skipped="2" tests="6" time="0.169">'
    '<testcase classname="test_x" name="test_ok" time="0.000" />'
    '<testcase classname="test_x" name="test_bad" time="0.001"><failure message="assert 1 == 2&#10;+  where 1 = f()">'
    "E   assert 1 == 2\n\ntest_x.py:3: AssertionError</failure></testcase>"
    '<testcase classname="test_x" name="test_skip" time="0.000"><skipped type="pytest.skip" '
    'message="no vcan here">/tmp/pj/test_x.py:4: no vcan here</skipped></testcase>'
    '<testcase classname="test_x" name="test_teardown_err" time="0.001"><failure '
    'message="assert 0">E   assert 0</failure></testcase>'
    '<testcase classname="test_x" name="test_teardown_err" time="0.000"><error message="failed '
    'on teardown with &quot;RuntimeError: teardown&quot;">E  RuntimeError: teardown</error>'
    "</testcase>"
    '<testcase classname="test_x" name="test_xf" time="0.000"><skipped type="pytest.xfail" '
    'message="known" /></testcase></testsuite></testsuites>')
PYTEST_ALL_PASS = (
    '<?xml version="1.0" encoding="utf-8"?><testsuites name="pytest tests"><testsuite '
    'name="pytest" errors="0" failures="0" skipped="0" tests="2" time="1.0">'
    '<testcase classname="tests.can.test_smoke_can" name="test_a" time="0.1" />'
    '<testcase classname="tests.can.test_smoke_can" name="test_b" time="0.1" />'
    "</testsuite></testsuites>")
MCU_LOG = """\
=== test_fdcan_cm0plus on mps2-an385
mcu-test: tests: 12 passed, 0 failed, 0 skipped
=== test_node_cm4f on mps2-an386
mcu-test: tests: 7 passed, 2 failed, 1 skipped
=== test_tof_cm4f on mps2-an386
FAULT: HardFault (exception 3)

  PASS  test_fdcan_cm0plus (mps2-an385): 12 passed, 0 failed, exit 0
  FAIL  test_node_cm4f (mps2-an386): 7 passed, 2 failed, 1 skipped, exit 2
  FAIL  test_tof_cm4f (mps2-an386): no summary (exit 124, timed out)
mcu: 19 passed, 3 failed, 1 skipped
"""
FUZZ_LOG = """\
  GEN build/fuzz/seeds
fuzz canrx: 93121 execs in 5 s (18624/s), cov 402, ft 1290, corpus 310 inputs, findings 0
fuzz e2e: 30455 execs in 5 s (6091/s), cov 96, ft 150, corpus 41 inputs, findings 1
fuzz e2e: FAILED, finding (exit 1, findings 1); log build/fuzz/e2e.log, inputs in build/fuzz/findings/e2e/:
fuzz fw_rx: FAILED, not run: build/fuzz/fuzz_fw_rx is missing (make fuzz-build)
"""


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def totals(c):
    return c.passed, c.failed, c.skipped


def add_program(results, name, kind, rc, xml=None):
    """What tools/run-tests leaves for one program of the c suite."""
    if xml is not None:
        write(results / "c" / f"{name}.tests.xml", xml)
    assert testcount.main(["--results", str(results), "c-program", name, kind, str(rc)]) == 0


def test_cmocka_xml_counts_its_cases(tmp_path):
    write(tmp_path / "t.xml", CMOCKA_XML)
    c = testcount.junit(tmp_path / "t.xml", "test_x: ")
    assert totals(c) == (2, 1, 1)
    assert c.failures == [("test_x: bad: 0x1 != 0x2", "0x1 != 0x2\nv.c:10: error: Failure!")]
    assert c.skips == ["test_x: sk"]


def test_a_failed_group_setup_is_a_failure_not_zero_tests(tmp_path):
    write(tmp_path / "t.xml", CMOCKA_GROUP_SETUP_FAILED)
    assert totals(testcount.junit(tmp_path / "t.xml")) == (0, 1, 0)


def test_pytest_junit_counts_test_cases_with_errors_as_failed(tmp_path):
    write(tmp_path / "py.xml", PYTEST_XML)
    c = testcount.junit(tmp_path / "py.xml", "py: ")
    assert totals(c) == (1, 3, 2)
    assert [w for w, _ in c.failures] == [
        "py: test_x::test_bad: assert 1 == 2",
        "py: test_x::test_teardown_err: assert 0",
        'py: test_x::test_teardown_err: failed on teardown with "RuntimeError: teardown"']
    assert c.skips == ["py: test_x::test_skip: no vcan here", "py: test_x::test_xf: known"]


@pytest.mark.parametrize("text", [None, "", CMOCKA_BROKEN, PYTEST_XML[:200]],
                         ids=["missing", "empty", "unescaped", "cut-short"])
def test_no_or_unreadable_result_file_is_one_failure(tmp_path, text):
    if text is not None:
        write(tmp_path / "can.xml", text)
    c = testcount.junit(tmp_path / "can.xml", "can: ")
    assert totals(c) == (0, 1, 0)
    assert c.failures[0][0].startswith(("can: no result file", "can: unreadable result file"))


def test_c_suite_counts_cases_and_every_broken_program(tmp_path):
    add_program(tmp_path, "test_nmt", "cmocka", 0, CMOCKA_ALL_PASS)          # 3 passed
    add_program(tmp_path, "test_x", "cmocka", 1, CMOCKA_XML)                 # 2 passed, 1 failed, 1 skipped
    add_program(tmp_path, "test_crash", "cmocka", 134)                       # aborted: no XML
    add_program(tmp_path, "test_hang", "cmocka", 124)                        # timed out: no XML
    add_program(tmp_path, "test_leak", "cmocka", 1, CMOCKA_ALL_PASS)         # 3 passed, then LSan
    add_program(tmp_path, "test_setup", "cmocka", 1, CMOCKA_GROUP_SETUP_FAILED)
    add_program(tmp_path, "test_fuzz_regress_a", "plain", 0)                 # 1 passed
    add_program(tmp_path, "test_fuzz_regress_b", "plain", 1)                 # 1 failed
    c = testcount.count_c(tmp_path)
    assert totals(c) == (9, 6, 1)
    named = [w for w, _ in c.failures]
    assert named[0] == "test_x: bad: 0x1 != 0x2"
    assert named[1].startswith("test_crash: no result file (exit 134: killed by signal 6")
    assert named[2].startswith("test_hang: no result file (exit 124: timed out")
    assert named[3].startswith("test_leak: exit 1 although its results show no failure")
    assert named[4].startswith("test_setup: tests: 1 error(s) outside any test case")
    assert named[5] == "test_fuzz_regress_b: exit 1"


def test_stale_results_of_another_program_are_not_taken(tmp_path):
    """test_fw_cap's results are its own, not test_fw_cap_fixed's."""
    write(tmp_path / "c" / "test_fw_cap_fixed.tests.xml", CMOCKA_ALL_PASS)
    add_program(tmp_path, "test_fw_cap", "cmocka", 139)
    assert totals(testcount.count_c(tmp_path)) == (0, 1, 0)


def test_mcu_counts_from_its_last_line(tmp_path):
    write(tmp_path / "mcu.log", MCU_LOG)
    c = testcount.count_mcu(tmp_path)
    assert totals(c) == (19, 3, 1)
    assert [w for w, _ in c.failures] == [
        "test_node_cm4f (mps2-an386): 7 passed, 2 failed, 1 skipped, exit 2",
        "test_tof_cm4f (mps2-an386): no summary (exit 124, timed out)"]


@pytest.mark.parametrize("text", [None, MCU_LOG.rsplit("mcu:", 1)[0]], ids=["no-log", "killed"])
def test_mcu_without_its_last_line_is_one_failure(tmp_path, text):
    if text is not None:
        write(tmp_path / "mcu.log", text)
    assert totals(testcount.count_mcu(tmp_path)) == (0, 1, 0)


def test_fuzz_counts_one_test_per_harness(tmp_path):
    write(tmp_path / "fuzz.log", FUZZ_LOG)
    c = testcount.count_fuzz(tmp_path)
    assert totals(c) == (1, 2, 0)
    assert [w for w, _ in c.failures] == [
        "fuzz e2e: finding (exit 1, findings 1); log build/fuzz/e2e.log, inputs in "
        "build/fuzz/findings/e2e/:",
        "fuzz fw_rx: not run: build/fuzz/fuzz_fw_rx is missing (make fuzz-build)"]


def test_fuzz_build_failure_is_one_failure(tmp_path):
    write(tmp_path / "fuzz.log", "make: *** [tests/fuzz/fuzz.mk:40: build/fuzz/fuzz_e2e] Error 1\n")
    assert totals(testcount.count_suite(tmp_path, "fuzz", 2)) == (0, 1, 0)


def test_exit_status_and_empty_suites_never_read_zero_failed(tmp_path):
    write(tmp_path / "can.xml", PYTEST_ALL_PASS)
    assert totals(testcount.count_suite(tmp_path, "can", 0)) == (2, 0, 0)
    c = testcount.count_suite(tmp_path, "can", 124)
    assert totals(c) == (2, 1, 0)
    assert c.failures == [("can: exit 124: timed out although its results show no failure", "")]
    write(tmp_path / "py.xml", PYTEST_XML.replace("<testcase", "<x").replace("</testcase", "</x")
          .replace('errors="1" failures="2"', 'errors="0" failures="0"'))
    assert totals(testcount.count_suite(tmp_path, "py", 5)) == (0, 1, 0)
    # Every test skipped: the CAN suite ran nothing, which is not a pass.
    write(tmp_path / "can.xml", PYTEST_ALL_PASS.replace(' time="0.1" />',
                                                        ' time="0.1"><skipped message="no vcan"/></testcase>'))
    c = testcount.count_suite(tmp_path, "can", 0)
    assert totals(c) == (0, 1, 2)
    assert c.failures == [("can: no test ran (2 skipped)", "")]


def test_summary_of_a_whole_run(tmp_path):
    """The lines run-tests ends with: one per suite, and the total; py crashed (no XML)."""
    add_program(tmp_path, "test_nmt", "cmocka", 0, CMOCKA_ALL_PASS)
    add_program(tmp_path, "test_fuzz_regress_a", "plain", 0)
    write(tmp_path / "mcu.log", MCU_LOG)
    write(tmp_path / "fuzz.log", FUZZ_LOG.split("fuzz e2e")[0])
    write(tmp_path / "can.xml", PYTEST_XML)
    r = subprocess.run([sys.executable, str(TOOL), "--results", str(tmp_path), "summary",
                        "c=0", "py=1", "mcu=1", "fuzz=0", "can=1"],
                       capture_output=True, text=True)
    assert r.returncode == 1, r.stderr
    assert r.stdout.splitlines() == [
        "  PASS  c: 4 passed, 0 failed",
        "  FAIL  py: 0 passed, 1 failed (exit 1)",
        f"          failed: py: no result file {tmp_path}/py.xml",
        "  FAIL  mcu: 19 passed, 3 failed, 1 skipped (exit 1)",
        "          failed: test_node_cm4f (mps2-an386): 7 passed, 2 failed, 1 skipped, exit 2",
        "          failed: test_tof_cm4f (mps2-an386): no summary (exit 124, timed out)",
        "  PASS  fuzz: 1 passed, 0 failed",
        "  FAIL  can: 1 passed, 3 failed, 2 skipped (exit 1)",
        "          failed: can: test_x::test_bad: assert 1 == 2",
        "          failed: can: test_x::test_teardown_err: assert 0",
        '          failed: can: test_x::test_teardown_err: failed on teardown with "RuntimeError: '
        'teardown"',
        "          skipped: can: test_x::test_skip: no vcan here",
        "          skipped: can: test_x::test_xf: known",
        "tests: 25 passed, 7 failed, 3 skipped",
    ]


def test_summary_all_passed_exits_0_and_omits_zero_skips(tmp_path):
    add_program(tmp_path, "test_nmt", "cmocka", 0, CMOCKA_ALL_PASS)
    write(tmp_path / "can.xml", PYTEST_ALL_PASS)
    lines, ok = testcount.summary(tmp_path, [("c", 0), ("can", 0)])
    assert ok
    assert lines == ["  PASS  c: 3 passed, 0 failed", "  PASS  can: 2 passed, 0 failed",
                     "tests: 5 passed, 0 failed"]


def test_c_program_prints_its_counts_and_failure_messages(tmp_path, capsys):
    add_program(tmp_path, "test_x", "cmocka", 1, CMOCKA_XML)
    assert capsys.readouterr().out.splitlines() == [
        "test_x: 2 passed, 1 failed, 1 skipped",
        "  FAILED  test_x: bad: 0x1 != 0x2",
        "    0x1 != 0x2",
        "    v.c:10: error: Failure!"]
    rec = [json.loads(x) for x in (tmp_path / "c" / "programs.jsonl").read_text().splitlines()]
    assert rec == [{"name": "test_x", "kind": "cmocka", "rc": 1}]


def test_bad_arguments_are_a_usage_error(tmp_path):
    r = subprocess.run([sys.executable, str(TOOL), "--results", str(tmp_path), "summary", "qq=0"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "want SUITE=RC" in r.stderr
