"""Head Injury Criterion, HIC15 and HIC36.

``HIC = max over t1 < t2, t2 - t1 <= W of
(t2 - t1) * [ (1 / (t2 - t1)) * integral_t1^t2 a(t) dt ]^2.5``

with ``a`` the resultant head acceleration in g and times in s (SAE J885;
FMVSS No. 208, 49 CFR 571.208 S6.2: HIC15 with W = 15 ms since the 2000
advanced air bag rule, HIC36 with W = 36 ms before it).

The integral is the trapezoid rule on the samples (the acceleration read as
piecewise linear); ``t1`` and ``t2`` run over the sample times. The search is
vectorised over window start times for each lag: with ``m`` samples per
window it costs O(n m) operations (about 5e5 for a 0.3 s record at 10 kHz
and HIC15) and no Python loop over samples. The accelerations are given in
m/s^2 and converted with ``gravity`` = :data:`crashlpm.units.G`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..signals.integrate import cumulative
from ..units import G
from ._common import check_gravity, check_positive, series

__all__ = ["HIC", "hic", "hic15", "hic36", "resultant"]


@dataclass(frozen=True)
class HIC:
    """A HIC value and its interval.

    Attributes
    ----------
    value : float
        HIC (by convention dimensionless; g^2.5 s).
    t1_s, t2_s : float
        Start and end of the critical interval, s (time base of the input).
    window_s : float
        Largest interval allowed, s.
    """

    value: float
    t1_s: float
    t2_s: float
    window_s: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def resultant(time, ax, ay=None, az=None) -> tuple[np.ndarray, np.ndarray]:
    """``(t, sqrt(ax^2 + ay^2 + az^2))`` of validated components (m/s^2)."""
    t, x = series(time, ax, "x acceleration")
    total = x * x
    for name, arr in (("y acceleration", ay), ("z acceleration", az)):
        if arr is not None:
            y = series(time, arr, name)[1]
            total = total + y * y
    return t, np.sqrt(total)


#: relative difference under which two windows' HIC are the same value (rounding)
TIE_RTOL = 1e-9


def hic(time, accel, *, window_s: float = 0.015, gravity: float = G) -> HIC:
    """HIC of a resultant head acceleration, maximum interval ``window_s``.

    Parameters
    ----------
    time : array_like
        Sample times, s.
    accel : array_like
        Resultant head acceleration, m/s^2 (>= 0).
    window_s : float
        Largest interval t2 - t1, s (0.015 for HIC15, 0.036 for HIC36).
    gravity : float
        g used to convert to g, m/s^2.

    Returns
    -------
    HIC

    Raises
    ------
    InputError
        for bad arrays or a negative acceleration (give the resultant).

    Examples
    --------
    A constant 50 g over 20 ms: the best interval is the longest allowed,
    HIC15 = 0.015 * 50^2.5:

    >>> import numpy as np
    >>> t = np.linspace(0.0, 0.02, 201)
    >>> round(hic(t, np.full_like(t, 50 * 9.80665)).value, 6)
    265.165043
    """
    g = check_gravity(gravity)
    width = check_positive("window_s", window_s)
    t, a = series(time, accel, "resultant acceleration")
    if (a < 0).any():
        i = int(np.argmax(a < 0))
        raise InputError(
            f"resultant acceleration: negative value {a[i]:.6g} at sample {i}; "
            "HIC needs the resultant magnitude")
    F = cumulative(t, a / g, 0.0)
    limit = width * (1.0 + 1e-9)

    def values(k: int) -> np.ndarray:
        d = t[k:] - t[:-k]
        mean = np.maximum(F[k:] - F[:-k], 0.0) / d
        return np.where(d <= limit, d * mean ** 2.5, -1.0)

    best_k = []  # the largest HIC of each window length k (samples)
    for k in range(1, t.size):
        d = t[k:] - t[:-k]
        if d[0] > limit and d.min() > limit:
            break
        best_k.append(float(values(k).max()))
    top = max(best_k, default=-1.0)
    # windows whose HIC equals the largest to rounding (a time shift of the record
    # moves the last digits): the earliest, then the shortest, so that the window
    # found does not depend on where the record's clock starts
    near = top - TIE_RTOL * abs(top)
    chosen = (math.inf, 0, 0, top)  # (t1, k, first sample, HIC)
    for k, v in enumerate(best_k, start=1):
        if v >= near:
            val = values(k)
            j = int(np.argmax(val >= near))
            chosen = min(chosen, (float(t[j]), k, j, float(val[j])))
    _t1, k, i1, best = chosen
    k = max(k, 1)
    return HIC(value=best, t1_s=float(t[i1]), t2_s=float(t[i1 + k]), window_s=width)


def hic15(time, accel, *, gravity: float = G) -> HIC:
    """HIC with a 15 ms maximum interval (FMVSS No. 208)."""
    return hic(time, accel, window_s=0.015, gravity=gravity)


def hic36(time, accel, *, gravity: float = G) -> HIC:
    """HIC with a 36 ms maximum interval (FMVSS No. 208 before 2000)."""
    return hic(time, accel, window_s=0.036, gravity=gravity)
