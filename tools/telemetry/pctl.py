"""The project's one percentile in Python, the twin of common/pctl.h: nearest rank, i.e. the
p-th percentile of n samples is the smallest sample with at least p % of the samples at or
below it (1-based rank ceil(p n / 100)); always a measured value, and the median of an even
count is the lower middle sample. numpy's method="inverted_cdf" is that definition.

Every Python tool takes its percentiles from here: tools/report's statistics of a log, and the
benchmarks' median / p99 (cufftools.benchstat), so that they read like the C benchmarks'."""
import numpy as np


def percentile(values, p):
    """The p-th percentile of values (p in 0..100; a sequence of p gives an array), nearest rank."""
    return np.percentile(np.asarray(values, dtype=float), p, method="inverted_cdf")
