"""ISO/TS 18571 rating (objective-rating-metrics): scores and the compiled DTW kernels."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from crashlpm.errors import InputError
from crashlpm.metrics.rating import iso18571

T = np.linspace(0.0, 0.1, 1001)


def test_identical_curves_rate_one():
    a = np.sin(40.0 * T) * np.exp(-10.0 * T)
    r = iso18571(T, a, a)
    assert r.overall == pytest.approx(1.0)
    assert min(r.corridor, r.phase, r.magnitude, r.slope) == pytest.approx(1.0)
    assert r.window_s == (0.0, 0.1)


def test_a_curve_further_off_rates_lower():
    a = np.sin(40.0 * T)
    near, far = iso18571(T, a, 1.05 * a), iso18571(T, a, 1.6 * a)
    assert 0.0 <= far.overall < near.overall < 1.0
    assert far.magnitude < near.magnitude


def test_mismatched_lengths_are_bad_input():
    with pytest.raises(InputError, match="lengths differ"):
        iso18571(T, T, T[:-1])


PROBE = """
import json, numpy as np
import dtwalign
from crashlpm.metrics.rating import iso18571
t = np.linspace(0.0, 0.1, 1001)
r = iso18571(t, np.sin(40 * t), np.sin(41 * t))
k = dtwalign.dtw_low.__globals__["_calc_cumsum_matrix_jit"]
print(json.dumps({"overall": r.overall, "hits": sum(k.stats.cache_hits.values()),
                  "misses": sum(k.stats.cache_misses.values())}))
"""


def test_the_dtw_kernel_is_compiled_once_and_loaded_from_the_cache_after():
    """dtwalign jits its DTW kernel without numba's disk cache; crashlpm jits the same
    function with it, so that a second process loads it instead of compiling again
    (about half a minute per process otherwise), with the same rating."""
    runs = [json.loads(subprocess.run([sys.executable, "-c", PROBE], capture_output=True,
                                      text=True, check=True, timeout=600).stdout)
            for _ in range(2)]
    assert runs[1]["hits"] >= 1 and runs[1]["misses"] == 0
    assert runs[0]["overall"] == runs[1]["overall"]
