"""Decoded telemetry as numpy arrays (time in seconds of plant time), and sample matching.

Every message carries utime, the plant time in microseconds; t_s below is utime / 1e6 minus the
log's start (the smallest utime of any telemetry message), so that t_s = 0 is the run's start.
"""
import numpy as np

# A link is "free" when every link is farther than this from any obstacle (issue 6, item 3).
FREE_DISTANCE_M = 0.3
# A proximity sample older than this says nothing about the present (lost cuffs, ended stream).
MAX_PROXIMITY_AGE_US = 100_000


def start_utime(log):
    """Smallest utime of any decoded message (the run's start in plant time)."""
    return min((int(field(msgs, "utime", np.int64).min()) for msgs in log.messages.values() if msgs), default=0)


def end_utime(log):
    return max((int(field(msgs, "utime", np.int64).max()) for msgs in log.messages.values() if msgs), default=0)


def field(msgs, name, dtype=float):
    """Array of one field over a list of messages (shape (n,) or (n, k) for array fields), or
    over a fastlog.Columns (its column)."""
    if hasattr(msgs, "field"):
        return np.array(msgs.field(name), dtype=dtype)
    return np.array([getattr(m, name) for m in msgs], dtype=dtype)


def t_s(msgs, t0_utime):
    return (field(msgs, "utime", np.int64) - t0_utime) / 1e6


def latest_at_or_before(sample_utime, source_utime):
    """For each sample time, the index of the newest source sample with utime <= it, or -1.

    Both arrays are plant times in microseconds; source_utime must be sorted (log order is
    publication order, and robot-host publishes in plant-time order).
    """
    return np.searchsorted(source_utime, sample_utime, side="right") - 1


def free_mask(state_msgs, prox_msgs, free_distance_m=FREE_DISTANCE_M, max_age_us=MAX_PROXIMITY_AGE_US):
    """Which robot_state_t samples were taken in free motion.

    A state sample at utime u is free when the newest proximity_t with utime <= u is at most
    max_age_us old and all seven of its link_distance_m exceed free_distance_m. Samples before
    the first proximity message, or with only stale proximity, are not free (unknown).
    """
    if not state_msgs or not prox_msgs:
        return np.zeros(len(state_msgs), dtype=bool)
    u_state = field(state_msgs, "utime", np.int64)
    u_prox = field(prox_msgs, "utime", np.int64)
    order = np.argsort(u_prox, kind="stable")
    u_prox = u_prox[order]
    link_free = (field(prox_msgs, "link_distance_m")[order] > free_distance_m).all(axis=1)
    idx = latest_at_or_before(u_state, u_prox)
    have = idx >= 0
    idx_c = np.clip(idx, 0, None)
    fresh = have & ((u_state - u_prox[idx_c]) <= max_age_us)
    return fresh & link_free[idx_c]
