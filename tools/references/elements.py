"""Crushable elements of the reference models: loading curve, unloading, rate law.

An element is a front structure (or an engine block against the barrier)
written independently of crashlpm's models. Its static force follows a
piecewise-linear loading curve of its crush ``e = x - gap``; it remembers
the largest crush reached (``p``, a state of the ODE) and unloads along a
straight line of slope ``unload_n_per_m`` from ``(p, F(p))``, which leaves
the permanent set ``p - F(p) / k_u``. It reloads along that line. The
barrier never pulls: the force is never negative.

Rate laws:

``"none"``            the static force alone;
``"viscous"``         ``+ c v`` while the structure carries load (in
                      loading and unloading);
``"cowper-symonds"``  in loading only, the static force times
                      ``1 + (v / (L D))^(1/q)``, the Cowper-Symonds
                      strain-rate factor with strain rate ``v / L``;
``"johnson-cook"``    in loading only, the static force times
                      ``1 + C ln(max(1, v / (L e0)))``, the Johnson-Cook
                      logarithmic rate term with strain rate ``v / L``
                      and reference rate ``e0`` (a law of another form
                      than any of crashlpm's).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np

RATE_LAWS = ("none", "viscous", "cowper-symonds", "johnson-cook")


@dataclass(frozen=True)
class Crushable:
    """One crushable element (SI units).

    Attributes
    ----------
    crush_m, force_n : tuple of float
        Loading curve, starting at (0, 0); crush increasing.
    beyond_n_per_m : float
        Slope of the loading curve past its last point.
    unload_n_per_m : float
        Unloading (and reloading) stiffness.
    gap_m : float
        Travel of the element's mass before it meets the barrier.
    rate : str
        One of :data:`RATE_LAWS`.
    damping_n_s_per_m : float
        ``c`` of the viscous law.
    cs_rate_per_s, cs_exponent, cs_length_m : float
        ``D``, ``q`` and ``L`` of the Cowper-Symonds law (``L`` of the
        Johnson-Cook law too).
    jc_c, jc_rate_per_s : float
        ``C`` and ``e0`` of the Johnson-Cook law.
    """

    crush_m: tuple[float, ...]
    force_n: tuple[float, ...]
    beyond_n_per_m: float = 0.0
    unload_n_per_m: float = 2.0e7
    gap_m: float = 0.0
    rate: str = "none"
    damping_n_s_per_m: float = 0.0
    cs_rate_per_s: float = 40.0
    cs_exponent: float = 5.0
    cs_length_m: float = 0.5
    jc_c: float = 0.0
    jc_rate_per_s: float = 1.0

    def __post_init__(self) -> None:
        x = np.asarray(self.crush_m, dtype=float)
        if x.size != len(self.force_n) or x.size < 2 or x[0] != 0.0 or self.force_n[0] != 0.0:
            raise ValueError("loading curve must start at (0, 0) with matching lengths")
        if np.any(np.diff(x) <= 0):
            raise ValueError("loading curve crush must increase")
        if self.rate not in RATE_LAWS:
            raise ValueError(f"rate must be one of {RATE_LAWS}, got {self.rate!r}")
        if self.unload_n_per_m <= 0:
            raise ValueError("unload_n_per_m must be positive")

    def static(self, e: float) -> float:
        """Loading-curve force at crush ``e`` (0 for ``e <= 0``)."""
        if e <= 0.0:
            return 0.0
        xs, fs = self.crush_m, self.force_n
        if e >= xs[-1]:
            return fs[-1] + self.beyond_n_per_m * (e - xs[-1])
        i = bisect.bisect_right(xs, e)
        return fs[i - 1] + (fs[i] - fs[i - 1]) * (e - xs[i - 1]) / (xs[i] - xs[i - 1])

    def area(self, e: float) -> float:
        """Work of the loading curve from 0 to crush ``e``, J (exact: trapezoids)."""
        if e <= 0.0:
            return 0.0
        xs = np.asarray(self.crush_m, dtype=float)
        fs = np.asarray(self.force_n, dtype=float)
        inside = xs < e
        px = np.append(xs[inside], min(e, xs[-1]))
        pf = np.append(fs[inside], self.static(min(e, xs[-1])))
        w = float(np.sum(0.5 * (pf[1:] + pf[:-1]) * np.diff(px)))
        if e > xs[-1]:
            d = e - xs[-1]
            w += fs[-1] * d + 0.5 * self.beyond_n_per_m * d * d
        return w

    def permanent_set(self, p: float) -> float:
        """Crush of the mass coordinate left after unloading from largest crush ``p``."""
        ep = p - self.gap_m
        if ep <= 0.0:
            return 0.0
        return max(self.gap_m, p - self.static(ep) / self.unload_n_per_m)

    @staticmethod
    def tracks(x: float, v: float, p: float) -> bool:
        """Whether the largest travel ``p`` grows with ``x`` (``dp/dt = v``)."""
        return x >= p and v >= 0.0

    def loading(self, x: float, v: float, p: float) -> bool:
        return x >= p and v >= 0.0 and x > self.gap_m

    def forces(self, x: float, v: float, p: float) -> tuple[float, float]:
        """``(total, static)`` force of the element on its mass, N (>= 0).

        ``x`` is the mass's travel since contact, ``v`` its speed and ``p``
        the largest travel so far.
        """
        e, ep = x - self.gap_m, p - self.gap_m
        if e <= 0.0:
            return 0.0, 0.0
        if self.loading(x, v, p):
            fs = self.static(e)
            if self.rate == "cowper-symonds" and v > 0.0:
                rate = v / (self.cs_length_m * self.cs_rate_per_s)
                return fs * (1.0 + rate ** (1.0 / self.cs_exponent)), fs
            if self.rate == "johnson-cook" and v > 0.0:
                rate = v / (self.cs_length_m * self.jc_rate_per_s)
                return fs * (1.0 + self.jc_c * np.log(max(1.0, rate))), fs
        else:
            fs = max(0.0, self.static(ep) - self.unload_n_per_m * (p - x))
        if self.rate == "viscous" and fs > 0.0:
            return max(0.0, fs + self.damping_n_s_per_m * v), fs
        return fs, fs

    def static_work(self, x: float, p: float) -> float:
        """Work done on the element by its static force so far, J (closed form).

        The loading curve's area to ``p`` less the elastic energy given back
        along the unloading line from ``(p, F(p))`` to the present force.
        """
        ep = p - self.gap_m
        if ep <= 0.0:
            return 0.0
        fm = self.static(ep)
        fs = max(0.0, fm - self.unload_n_per_m * (p - x)) if x < p else fm
        return self.area(ep) - (fm * fm - fs * fs) / (2.0 * self.unload_n_per_m)
