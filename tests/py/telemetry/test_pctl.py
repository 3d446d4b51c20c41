"""telemetry.pctl, the tools' one percentile: nearest rank, the cases tests/unit/common/test_pctl.c
checks for common/pctl.h (so C and Python benchmarks print alike), and its use by benchstat."""
import math

import numpy as np
import pytest
from cufftools import benchstat
from telemetry.pctl import percentile


@pytest.mark.parametrize("n, p, rank", [(4, 50, 2), (5, 50, 3), (100, 99, 99), (101, 99, 100), (200, 99, 198),
                                        (20000, 99, 19800), (1, 99, 1), (3, 0, 1), (3, 100, 3), (7, 33.33, 3)])
def test_nearest_rank_cases(n, p, rank):
    x = np.arange(1, n + 1, dtype=float)[::-1]   # unsorted input
    assert percentile(x, p) == rank


def test_definition_by_brute_force():
    rng = np.random.default_rng(5)
    for n in range(1, 300):
        x = rng.normal(size=n)
        s = np.sort(x)
        for p in (1, 25, 50, 90, 99):
            want = next(v for i, v in enumerate(s) if (i + 1) * 100 >= p * n)   # at least p % at or below
            assert percentile(x, p) == want
            assert want == s[max(math.ceil(p * n / 100), 1) - 1]


def test_benchstat_pct_is_median_and_p99():
    x = [5.0, 1.0, 4.0, 2.0, 3.0, 6.0]
    assert benchstat.pct(x) == (3.0, 6.0)    # the lower middle sample; ceil(5.94) = 6th
