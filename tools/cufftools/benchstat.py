"""What the benchmark tools (tools/bench-qp, tools/bench-sil, tools/bench-rt) share: the
machine line they print and their median / p99 (nearest rank: telemetry.pctl, the definition
of the C benchmarks' common/pctl.h, so that bench-qp's peers and our solver's own figures
from build/bin/qp-bench are alike)."""
import os
import platform

from telemetry.pctl import percentile


def machine():
    """'host: CPU model, N cores, OS release', as every benchmark table names its machine."""
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.node()}: {cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def pct(v):
    """(median, p99) of v, nearest rank."""
    median, p99 = percentile(v, (50, 99))
    return float(median), float(p99)
