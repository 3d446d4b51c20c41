"""Reading and summarising the host controller's LCM telemetry logs (docs/telemetry.md).

Shared by tools/report and tools/plot:
  logread   read an LCM log with lcm.EventLog, check its framing, decode every known channel
  series    the decoded messages as numpy arrays, and the matching of samples by utime
  iso15066  ISO/TS 15066 Annex A body-region limits and the judgement of one contact
  pctl      the one percentile of every tool (nearest rank, as common/pctl.h), also the benchmarks'
  report    the summary JSON of one log (tools/report)
  plot      the paper's Fig. 7, Fig. 8 and the free-motion accuracy comparison (tools/plot)
"""
