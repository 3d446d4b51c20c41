"""Generated raw sensor input for firmware tests: noise, drift, spikes, dropouts, approach
and retreat, as a VL53L1X-class ToF and an FDC1004-class capacitive channel would report
them (ToF at 50 Hz, capacitance at 200 S/s). Deterministic for a given seed."""
from __future__ import annotations

import math
import random

TOF_HZ = 50
CAP_SPS = 200
CAP_BASE = 5_000_000      # counts (1 count = 1 aF): ~5 pF of electrode parasitics
NO_TARGET_STATUS = 2      # VL53L1X "signal fail": nothing in view


def distance_m(t: float, module: int) -> float | None:
    """Obstacle distance from the module at time t, None when nothing is within 1.3 m.
    Each module sees repeated approach / hold / retreat cycles with its own phase, the
    closest points reaching into the ToF blind zone (< 40 mm)."""
    period = 12.0
    ph = (t + 1.7 * module) % period
    if ph < 2.0:
        return None
    if ph < 6.0:                           # approach 1.2 m -> 0.02 m
        return 1.2 - (ph - 2.0) / 4.0 * 1.18
    if ph < 7.0:                           # hold close
        return 0.02 + 0.01 * math.sin(6.0 * ph)
    if ph < 11.0:                          # retreat
        return 0.02 + (ph - 7.0) / 4.0 * 1.18
    return None


def readings(duration_s: float, modules: int, seed: int = 1):
    """Time-ordered list of (t_s, kind, module, a, b): kind 'T' with (status, raw_mm) or
    'C' with (raw_counts, None)."""
    rng = random.Random(seed)
    out = []
    drift_phase = [rng.uniform(0, 2 * math.pi) for _ in range(modules)]
    for m in range(modules):
        for k in range(int(duration_s * TOF_HZ)):
            t = k / TOF_HZ + m * 0.0007
            d = distance_m(t, m)
            if rng.random() < 0.01:
                out.append((t, "T", m, NO_TARGET_STATUS, 0))          # dropout
            elif rng.random() < 0.01:
                out.append((t, "T", m, 0, rng.randrange(30, 1400)))  # spike
            elif rng.random() < 0.003:
                out.append((t, "T", m, 7, rng.randrange(0, 2000)))   # flagged error
            elif d is None or d > 1.3:
                out.append((t, "T", m, NO_TARGET_STATUS, 0))
            else:
                mm = max(0, round(d * 1000 + rng.gauss(0, 3)))
                out.append((t, "T", m, 0, mm))
        for k in range(int(duration_s * CAP_SPS)):
            t = k / CAP_SPS + m * 0.0003
            d = distance_m(t, m)
            drift = 40_000 * math.sin(2 * math.pi * t / 90.0 + drift_phase[m]) + 150.0 * t
            near = 0.0 if d is None else 4_000.0 / max(d, 0.005)       # ~1/d field, counts
            raw = CAP_BASE + drift + near + rng.gauss(0, 300)
            if rng.random() < 0.002:
                raw += rng.choice([-1, 1]) * 80_000                     # spike
            out.append((t, "C", m, int(min(max(raw, 1), 0xFFFFFE)), None))
    out.sort(key=lambda r: r[0])
    return out
