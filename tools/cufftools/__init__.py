"""The project's command-line tools, one module each; `make deps` installs this package into
.venv (editable, pyproject.toml) with a console script per tool, which tools/<name> runs:

  hil_faults   tools/hil-faults: the HIL fault campaign (tests/can/test_faults.py judges it)
  fault_table  tools/fault-table: docs/fault-table.md from the fault suite's measurements
  busload      tools/busload: worst-case load of the cuff bus from its DBC
  experiments  tools/experiments: the paper's experiments (make demo)
  bench_qp     tools/bench-qp: the QP benchmark of make bench-host
  bench_sil    tools/bench-sil: robot-host's SIL speed (make bench-sil)
  bench_rt     tools/bench-rt: robot-host --realtime's pacing (make bench-rt)
  campaign     tools/campaign: validation campaigns on Dask (make campaign; docs/campaigns.md),
               with campaign_spec (the file format, draws, criteria), campaign_worker (one
               sample, run in a Dask worker) and campaign_summary (table, summary, figures)
  bench_campaign  tools/bench-campaign: campaign throughput, 1 and 2 workers (make bench-campaign)
  benchstat    what the benchmarks share (machine line, median and p99)
  silcmd       robot-host's SIL command line, for every tool (and test) that runs a scenario
  testcount    tools/testcount.py: the test counts of tools/run-tests

The fault injection tool is the package cufffault (tools/cuff-fault), telemetry reports and
figures the package telemetry (tools/report, tools/plot).
"""
import pathlib

# The checkout the tools work on (build/bin, sim/scenarios, proto/): the package is installed
# editable, so this file stays in the tree.
ROOT = pathlib.Path(__file__).resolve().parents[2]
