"""ISO/TS 18571 objective rating of a model's pulse against a test's.

The ISO/TS 18571:2014 metric for non-ambiguous signals: a corridor score
(weight 0.4), phase, magnitude (EEARTH) and slope scores (0.2 each), each
between 0 and 1, and their weighted overall rating, computed by
:mod:`crashlpm.metrics.iso18571` (numpy; it agrees with the
``objective-rating-metrics`` package to rounding, which crashlpm's tests
check, at a small fraction of its time and without its imports). ISO/TS 18571
prescribes 10 kHz samples; both signals are put on a 10 kHz grid over the
rated interval first.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from .iso18571 import rate

__all__ = ["ISO18571Rating", "iso18571", "ISO18571_DT"]

#: sample step of ISO/TS 18571, s (10 kHz)
ISO18571_DT = 1.0e-4


@dataclass(frozen=True)
class ISO18571Rating:
    """ISO/TS 18571 scores, each in [0, 1] (1: the curves agree)."""

    overall: float
    corridor: float
    phase: float
    magnitude: float
    slope: float
    window_s: tuple[float, float]

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["window_s"] = list(self.window_s)
        return d


def iso18571(t, reference, comparison, *, window_s: tuple[float, float] | None = None
             ) -> ISO18571Rating:
    """Rate ``comparison`` (a model's pulse) against ``reference`` (the test's).

    Parameters
    ----------
    t : array_like
        Common sample times of both signals, s (any uniform or non-uniform grid).
    reference, comparison : array_like
        The test's and the model's signal (e.g. acceleration, m/s^2).
    window_s : (float, float), optional
        Interval rated, s (default: the whole record).

    Returns
    -------
    ISO18571Rating

    Raises
    ------
    InputError
        for mismatched lengths, non-finite samples or an interval of fewer
        than 10 samples at 10 kHz.
    """
    tt = np.asarray(t, dtype=float).ravel()
    ref = np.asarray(reference, dtype=float).ravel()
    cmp_ = np.asarray(comparison, dtype=float).ravel()
    if not (tt.size == ref.size == cmp_.size):
        raise InputError(f"ISO 18571: time, reference and comparison lengths differ "
                         f"({tt.size}, {ref.size}, {cmp_.size})")
    for name, a in (("time", tt), ("reference", ref), ("comparison", cmp_)):
        if not np.isfinite(a).all():
            raise InputError(f"ISO 18571: the {name} signal has non-finite samples")
    lo, hi = (float(tt[0]), float(tt[-1])) if window_s is None else map(float, window_s)
    lo, hi = max(lo, float(tt[0])), min(hi, float(tt[-1]))
    grid = lo + ISO18571_DT * np.arange(int(np.floor((hi - lo) / ISO18571_DT + 1e-9)) + 1)
    if grid.size < 10:
        raise InputError(f"ISO 18571: the interval {lo:g}..{hi:g} s holds fewer than 10 "
                         "samples at 10 kHz")
    s = rate(np.interp(grid, tt, ref), np.interp(grid, tt, cmp_), dt=ISO18571_DT)
    return ISO18571Rating(overall=float(s.overall), corridor=float(s.corridor),
                          phase=float(s.phase), magnitude=float(s.magnitude),
                          slope=float(s.slope), window_s=(lo, float(grid[-1])))
