"""Signal conditioning: bias, sign, resampling, contact time.

The usual chain for a crash pulse (:func:`condition`): remove the
pre-trigger bias (mean of t < 0), flip the sign if the sensor's x points
backwards, filter (CFC or FIR), find the contact time, integrate from
contact with v(0) = impact speed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..units import G
from .checks import as_series, uniform_step
from .filters import apply_filter, filter_name, parse_filter
from .integrate import Kinematics, integrate

__all__ = [
    "remove_bias",
    "resample",
    "detect_contact",
    "Contact",
    "ConditionedPulse",
    "condition",
]


def remove_bias(time, values, *, t_end: float = 0.0, min_samples: int = 10):
    """Subtract the mean of the pre-trigger samples (t < ``t_end``).

    Parameters
    ----------
    time, values : array_like
        The signal.
    t_end : float
        End of the pre-trigger window, s (default 0: the trigger).
    min_samples : int
        Fewest pre-trigger samples for a bias estimate; with fewer, the
        signal is returned unchanged and the bias reported as 0.

    Returns
    -------
    corrected : ndarray
    bias : float
        The subtracted mean (0.0 if there was no pre-trigger window).
    """
    t, y = as_series(time, values, name="signal")
    pre = t < t_end
    if int(pre.sum()) < min_samples:
        return y.copy(), 0.0
    bias = float(y[pre].mean())
    return y - bias, bias


def resample(time, values, *, dt: float, t_start: float | None = None,
             t_end: float | None = None, method: str = "linear"):
    """Put a signal onto a uniform grid.

    Parameters
    ----------
    time, values : array_like
        The signal (any sampling, strictly increasing time).
    dt : float
        Grid step, s.
    t_start, t_end : float, optional
        Grid span; default the signal's own span. Must lie inside the data:
        crashlpm does not extrapolate measurements.
    method : {"linear", "cubic"}
        Linear interpolation or a not-a-knot cubic spline. When the grid is
        coarser than the data, low-pass first (a CFC filter below the new
        Nyquist frequency) to avoid aliasing.

    Returns
    -------
    t_new, y_new : ndarray
    """
    t, y = as_series(time, values, name="signal")
    if not (np.isfinite(dt) and dt > 0):
        raise InputError(f"resample: step must be positive, got {dt!r}")
    a = t[0] if t_start is None else float(t_start)
    b = t[-1] if t_end is None else float(t_end)
    tol = 1e-9 * max(1.0, abs(t[-1]))
    if a < t[0] - tol or b > t[-1] + tol or b <= a:
        raise InputError(
            f"resample: grid {a:.6g}..{b:.6g} s is outside the signal's "
            f"{t[0]:.6g}..{t[-1]:.6g} s"
        )
    n = int(np.floor((b - a) / dt + 1e-9)) + 1
    grid = a + dt * np.arange(n)
    grid = np.clip(grid, t[0], t[-1])
    if method == "linear":
        out = np.interp(grid, t, y)
    elif method == "cubic":
        from scipy.interpolate import CubicSpline

        out = CubicSpline(t, y)(grid)
    else:
        raise InputError(f"resample: unknown method {method!r}; expected linear or cubic")
    return grid, out


@dataclass(frozen=True)
class Contact:
    """Contact (time zero of the impact).

    Attributes
    ----------
    time_s : float
        Contact time on the file's time axis, s.
    method : str
        ``"file"`` (t = 0 of the file, the trigger) or ``"detected"``.
    note : str
        How it was found.
    """

    time_s: float
    method: str
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"time_s": self.time_s, "method": self.method, "note": self.note}


def detect_contact(time, accel, *, threshold_g: float = 1.0, hold_s: float = 1e-3,
                   search_from: float | None = None) -> Contact:
    """Detect the contact time from an acceleration pulse.

    The pulse must stay beyond ``threshold_g`` (in magnitude) for
    ``hold_s``; contact is then the last time before that at which the
    magnitude was still below a quarter of the threshold, interpolated
    linearly. Use a filtered, bias-free signal.

    Parameters
    ----------
    time, accel : array_like
        Signal, s and m/s^2.
    threshold_g : float
        Detection level, g.
    hold_s : float
        How long the level must be held, s.
    search_from : float, optional
        Ignore samples before this time (default: the first sample).

    Raises
    ------
    InputError
        if the pulse never reaches the level.
    """
    t, a = as_series(time, accel, name="acceleration")
    mag = np.abs(a) / G
    start = 0 if search_from is None else int(np.searchsorted(t, search_from))
    above = mag >= threshold_g
    dt = float(np.median(np.diff(t)))
    hold = max(1, round(hold_s / dt))
    run = np.convolve(above[start:].astype(np.int64), np.ones(hold, dtype=np.int64), "valid")
    hits = np.flatnonzero(run == hold)
    if hits.size == 0:
        raise InputError(
            f"contact detection: |a| never stays above {threshold_g:g} g for "
            f"{hold_s * 1e3:g} ms (peak {mag.max():.3g} g)"
        )
    i = start + int(hits[0])
    low = threshold_g / 4.0
    j = i
    while j > start and mag[j] > low:
        j -= 1
    if j < i and mag[j + 1] != mag[j]:
        frac = (low - mag[j]) / (mag[j + 1] - mag[j])
        tc = float(t[j] + np.clip(frac, 0.0, 1.0) * (t[j + 1] - t[j]))
    else:
        tc = float(t[j])
    return Contact(
        time_s=tc,
        method="detected",
        note=f"|a| held above {threshold_g:g} g for {hold_s * 1e3:g} ms from "
        f"t = {t[i]:.5f} s; contact where it rose through {low:g} g",
    )


@dataclass(frozen=True, eq=False)
class ConditionedPulse:
    """A conditioned crash pulse, ready for metrics and calibration.

    Attributes
    ----------
    kinematics : Kinematics
        Time from contact, acceleration, velocity (v(0) = impact speed) and
        displacement, SI.
    contact : Contact
        Where t = 0 of ``kinematics`` lies on the file's time axis.
    bias_mps2 : float
        Removed pre-trigger mean, m/s^2.
    filter : str
        Filter applied (``"cfc60"``, ``"fir:30:500"``, ``"none"``).
    sign : float
        +1 or -1, the factor applied to the raw signal.
    speed_mps : float
        Impact speed used as v(0), m/s.
    dt_s : float
        Sample step, s.
    source : dict
        Provenance (test, channel) for reports.
    """

    kinematics: Kinematics
    contact: Contact
    bias_mps2: float
    filter: str
    sign: float
    speed_mps: float
    dt_s: float
    source: dict[str, Any] = field(default_factory=dict)

    @property
    def t(self) -> np.ndarray:
        return self.kinematics.t

    @property
    def a(self) -> np.ndarray:
        return self.kinematics.a

    def to_dict(self) -> dict[str, Any]:
        return {
            "contact": self.contact.to_dict(),
            "bias_mps2": self.bias_mps2,
            "filter": self.filter,
            "sign": self.sign,
            "speed_mps": self.speed_mps,
            "dt_s": self.dt_s,
            "source": self.source,
        }


def condition(time, accel, *, speed_mps: float, filter: str | dict | None = "cfc60",
              bias: bool = True, sign: float | str = "auto", contact: str | float = "file",
              source: dict[str, Any] | None = None) -> ConditionedPulse:
    """Condition an acceleration channel of a frontal pulse.

    Parameters
    ----------
    time, accel : array_like
        Raw signal, s and m/s^2 (vehicle x).
    speed_mps : float
        Impact speed, m/s (> 0).
    filter : str or dict or None
        Filter (see :func:`crashlpm.signals.filters.parse_filter`);
        default CFC 60, the class SAE J211 names for vehicle structure
        acceleration used in integration.
    bias : bool
        Remove the mean of t < 0 first.
    sign : {"auto", 1, -1}
        Factor applied so the pulse of a frontal impact is negative.
        ``"auto"`` flips a signal whose velocity change is positive.
    contact : "file", "detect" or float
        Contact time: the file's t = 0, detected from the signal, or given
        in s.
    source : dict, optional
        Provenance to carry along.
    """
    if not (np.isfinite(speed_mps) and speed_mps > 0):
        raise InputError(f"impact speed must be positive and finite, got {speed_mps!r} m/s")
    t, a = as_series(time, accel, name="acceleration", min_samples=8)
    dt = uniform_step(t, name="acceleration")
    spec = parse_filter(filter) if isinstance(filter, str) or filter is None else filter
    bias_value = 0.0
    if bias:
        a, bias_value = remove_bias(t, a)
    a = apply_filter(a, dt=dt, spec=spec)
    if sign == "auto":
        after = t >= 0.0
        dv = float(np.trapezoid(a[after], t[after])) if after.sum() > 1 else 0.0
        factor = -1.0 if dv > 0 else 1.0
    elif sign in (1, -1, 1.0, -1.0):
        factor = float(sign)
    else:
        raise InputError(f"sign must be 'auto', 1 or -1, got {sign!r}")
    a = factor * a
    if contact == "file":
        c = Contact(0.0, "file", "t = 0 of the file (the trigger)")
    elif contact == "detect":
        c = detect_contact(t, a)
    else:
        try:
            tc = float(contact)
        except (TypeError, ValueError):
            raise InputError(f"contact must be 'file', 'detect' or a time in s, got {contact!r}") from None
        c = Contact(tc, "given", f"given as {tc:g} s")
    if not (t[0] <= c.time_s < t[-1]):
        raise InputError(f"contact time {c.time_s:g} s is outside the signal {t[0]:g}..{t[-1]:g} s")
    kin = integrate(t, a, v0=speed_mps, t0=c.time_s)
    return ConditionedPulse(
        kinematics=kin,
        contact=c,
        bias_mps2=bias_value,
        filter=filter_name(spec),
        sign=factor,
        speed_mps=float(speed_mps),
        dt_s=dt,
        source=dict(source or {}),
    )
