"""cufftools.silcmd.sil_argv: the one robot-host SIL command line of the tools and the tests."""
import pathlib

import pytest
from cufftools import pfl_table
from cufftools.silcmd import sil_argv


def test_argv_is_lockstep_quiet_with_sets_in_order_and_log_last():
    assert sil_argv(pathlib.Path("b/robot-host"), pathlib.Path("s/x.ini"), log=pathlib.Path("/t/x.lcmlog"),
                    sets=("a.b=1", "c.d=on"), duration=2) == [
        "b/robot-host", "--sil", "--lockstep", "--quiet", "--scenario", "s/x.ini", "--duration", "2.0",
        "--set", "a.b=1", "--set", "c.d=on", "--log", "/t/x.lcmlog"]


def test_lcm_url_instead_of_log_and_not_quiet():
    assert sil_argv("rh", "x.ini", lcm="memq://", quiet=False) == [
        "rh", "--sil", "--lockstep", "--scenario", "x.ini", "--lcm", "memq://"]


def test_threads_only_when_asked():
    assert sil_argv("rh", "x.ini", log="l", threads=2)[:6] == [
        "rh", "--sil", "--lockstep", "--quiet", "--threads", "2"]
    assert "--threads" not in sil_argv("rh", "x.ini", log="l")
    with pytest.raises(ValueError, match="threads= wants 1 or 2"):
        sil_argv("rh", "x.ini", log="l", threads=3)


@pytest.mark.parametrize("sink", [{}, {"log": "x.lcmlog", "lcm": "memq://"}])
def test_exactly_one_sink(sink):
    with pytest.raises(ValueError, match="exactly one of log= .* and lcm="):
        sil_argv("rh", "x.ini", **sink)


def test_the_tables_build_it():
    """make demo's tables run their scenarios through it: lockstep, --log (not the file provider)."""
    cmd = pfl_table.command(pathlib.Path("bin"), pathlib.Path("scen"), "impact_hand", "variable", "on", "l.lcmlog")
    assert cmd == sil_argv(pathlib.Path("bin/robot-host"), pathlib.Path("scen/impact_hand.ini"), log="l.lcmlog",
                           sets=("impedance.mode=variable", "controller.pfl=on"))
