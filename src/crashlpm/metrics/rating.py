"""ISO/TS 18571 objective rating of a model's pulse against a test's.

The rating is that of the ``objective-rating-metrics`` package (its
:class:`objective_rating_metrics.rating.ISO18571`, the ISO/TS 18571:2014
metric for non-ambiguous signals): a corridor score (weight 0.4), phase,
magnitude (EEARTH) and slope scores (0.2 each), each between 0 and 1, and
their weighted overall rating. ISO/TS 18571 prescribes 10 kHz samples; both
signals are put on a 10 kHz grid over the rated interval first.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..errors import InputError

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


def _cache_dtw_kernels() -> None:
    """Compile the DTW kernels of ``dtwalign`` (the magnitude score's alignment) with
    numba's disk cache.

    ``dtwalign`` jits them without ``cache=True``, so every new process spent about
    half a minute compiling them before its first rating: every ``crashlpm fit``. The
    same Python functions are jitted again with the cache on; the numbers do not
    change (the compiled code is the same).
    """
    import dtwalign
    import dtwalign.backtrack as backtrack
    import dtwalign.cost as cost
    from numba import njit

    # the module's globals: ``dtwalign.dtw`` is the package's dtw function, not the module
    dtw = dtwalign.dtw_low.__globals__
    if dtw.get("_crashlpm_cached"):
        return
    # the backtrack kernel calls _get_local_path through its module's globals
    backtrack._get_local_path = njit(cache=True)(backtrack._get_local_path.py_func)
    dtw["_backtrack_jit"] = backtrack._backtrack_jit = njit(cache=True)(
        backtrack._backtrack_jit.py_func)
    dtw["_calc_cumsum_matrix_jit"] = cost._calc_cumsum_matrix_jit = njit(cache=True)(
        cost._calc_cumsum_matrix_jit.py_func)
    dtw["_crashlpm_cached"] = True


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
    from objective_rating_metrics.rating import ISO18571

    _cache_dtw_kernels()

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
    r = np.column_stack([grid, np.interp(grid, tt, ref)])
    c = np.column_stack([grid, np.interp(grid, tt, cmp_)])
    rating = ISO18571(r, c, dt=ISO18571_DT)
    return ISO18571Rating(
        overall=float(rating.overall_rating(ndigits=-1)),
        corridor=float(rating.corridor_rating(ndigits=-1)),
        phase=float(rating.phase_rating(ndigits=-1)),
        magnitude=float(rating.magnitude_rating(ndigits=-1)),
        slope=float(rating.slope_rating(ndigits=-1)),
        window_s=(lo, float(grid[-1])))
