"""robot-host's SIL command line, built in one place for every tool that runs a scenario in SIL
(tools/campaign's samples, make demo's sweeps and tables, tools/bench-sil, the system tests):

    ROBOT_HOST --sil --lockstep [--quiet] [--threads N] --scenario FILE [--duration S] [--set K=V ...] --log LOG

Lockstep, so the log is the same however fast the machine runs it. The telemetry goes to an
LCM log through `--log` (LCM's own log writer straight to the file, docs/telemetry.md), which
gives the log `--lcm file://LOG?mode=w` gives with half the telemetry writer's CPU; a caller
that wants another LCM provider (bench-sil's memq://) passes lcm= instead. threads=2 steps the
plant on a thread of its own (the same log, in less wall time, with a second CPU busy: bench-sil
and the test that it changes nothing); the default, robot-host's, is one thread: a campaign runs
one sample per CPU.
"""


def sil_argv(robot_host, scenario, *, log=None, lcm=None, sets=(), duration=None, quiet=True, threads=None):
    """argv (a list of str) of one SIL lockstep run of scenario (a path) writing its telemetry
    to the LCM log `log`, or to the LCM URL `lcm` (exactly one of the two); sets: `K=V`
    overrides in order; duration: plant seconds (None: the scenario's); threads: 1 or 2
    (None: robot-host's default, 1)."""
    if (log is None) == (lcm is None):
        raise ValueError("sil_argv: give exactly one of log= (an LCM log path) and lcm= (an LCM URL)")
    if threads not in (None, 1, 2):
        raise ValueError(f"sil_argv: threads= wants 1 or 2 (or None), got {threads!r}")
    cmd = [str(robot_host), "--sil", "--lockstep"] + (["--quiet"] if quiet else [])
    cmd += (["--threads", str(threads)] if threads else []) + ["--scenario", str(scenario)]
    if duration:
        cmd += ["--duration", repr(float(duration))]
    for s in sets:
        cmd += ["--set", str(s)]
    return cmd + (["--log", str(log)] if log is not None else ["--lcm", str(lcm)])
