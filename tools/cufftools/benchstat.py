"""What the benchmark tools (tools/bench-qp, tools/bench-sil) share: the machine line they
print and their median / p99 (nearest rank)."""
import os
import platform

import numpy as np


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
    v = np.sort(np.asarray(v, dtype=float))
    return float(v[len(v) // 2]), float(v[int(np.ceil(0.99 * len(v))) - 1])
