"""Integration of an acceleration pulse to velocity and displacement."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .checks import as_series

__all__ = ["Kinematics", "integrate", "cumulative"]


def cumulative(time, values, initial: float = 0.0) -> np.ndarray:
    """Cumulative trapezoid integral of ``values`` over ``time`` plus ``initial``.

    The result has the length of the input; its first sample is ``initial``.
    """
    # imported here: scipy.integrate (with scipy.special) takes 0.3-1 s to load, and
    # reading a test's files, which imports this module, integrates nothing
    from scipy.integrate import cumulative_trapezoid

    return cumulative_trapezoid(values, time, initial=0.0) + initial


@dataclass(frozen=True, eq=False)
class Kinematics:
    """Velocity and displacement from an acceleration pulse.

    Attributes
    ----------
    t : ndarray
        Time from contact, s (``t[0] == 0`` when integrated from contact).
    a : ndarray
        Acceleration, m/s^2 (negative while a frontal impact decelerates).
    v : ndarray
        Velocity, m/s, ``v[0]`` = impact speed.
    x : ndarray
        Displacement since contact, m; for a barrier test the dynamic crush.
    """

    t: np.ndarray
    a: np.ndarray
    v: np.ndarray
    x: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        return {
            "t_s": self.t.tolist(),
            "a_mps2": self.a.tolist(),
            "v_mps": self.v.tolist(),
            "x_m": self.x.tolist(),
        }


def integrate(time, accel, *, v0: float, t0: float | None = None) -> Kinematics:
    """Integrate acceleration twice with the trapezoid rule.

    Parameters
    ----------
    time : array_like
        Sample times, s.
    accel : array_like
        Acceleration, m/s^2, vehicle x (forward positive).
    v0 : float
        Velocity at ``t0`` (the impact speed), m/s.
    t0 : float, optional
        Start of integration (contact time), s. Samples before it are dropped;
        when it falls between samples the signal is interpolated at ``t0``.
        Default: the first sample.

    Returns
    -------
    Kinematics
        With ``t`` measured from ``t0``, ``v(0) = v0`` and ``x(0) = 0``.
    """
    t, a = as_series(time, accel, name="acceleration")
    if t0 is not None and t0 > t[0]:
        keep = t > t0
        a0 = float(np.interp(t0, t, a))
        t = np.concatenate(([t0], t[keep]))
        a = np.concatenate(([a0], a[keep]))
    start = t[0]
    v = cumulative(t, a, float(v0))
    x = cumulative(t, v, 0.0)
    return Kinematics(t=t - start, a=a, v=v, x=x)
