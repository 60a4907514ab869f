"""Damper force laws that keep elements in series well posed.

Munyazikwiye et al.'s piecewise damping is a secant coefficient: the damper
force is ``D(v) = c(v) v`` with ``c(v)`` piecewise linear in the rate. A
falling coefficient line can make the force fall as the rate rises (NHTSA
test 7292's free fit: 86.9 kN at 2.05 m/s, 26.8 kN at 3.76 m/s). For one
mass against a barrier that is only an odd law; for two elements in series
through a massless node it makes the node ill posed: the node's force
balance ``Sb(ub) + Db(ub') = St(ut) + Dt(alpha' - ub')`` has several roots in
the rate ``ub'``, a step may land on any of them and the answer depends on
the step size. With both damper forces non-decreasing in their own rate the
balance is monotone in ``ub'`` and has one root.

The rule (:func:`monotone_damping`), applied to the series models'
elements (the two-vehicle model's fronts, the body-engine model's front
structure): the coefficient line stays the line through the parameters'
points wherever the force it gives rises with the rate; where a segment
``[a, b]`` of the line falls so steeply that the force would fall, its slope
is limited to the one at which the force is level at ``b``
(``c + c' v >= 0`` is linear in ``v`` on the segment, so its end decides:
``c'(b) >= -c(a) / (2 b - a)``) and the following segment starts from the
raised value, aiming at the next point again. Beyond the last breakpoint,
where the line has no end, a falling coefficient is held from the rate at
which the force would start to fall, ``(a + c(a) / |c'|) / 2``. Below zero
rate the coefficient is held at its value at zero (a linear damper in
rebound). The damper force is then non-decreasing for every rate, the
coefficient stays positive, and a line that already gives a rising force
(every linear and cubic element, most fits) is unchanged.
"""

from __future__ import annotations

import numpy as np

from .elements import ElementCoefficients

__all__ = ["monotone_damping", "damper_force"]


def monotone_damping(coef: ElementCoefficients) -> ElementCoefficients:
    """Coefficients of ``coef`` with the damping line limited so that the damper
    force ``c(v) v`` is non-decreasing in ``v`` (see the module docstring).

    Linear and cubic elements (non-negative coefficients) are returned as
    they are; so is a piecewise line whose force already rises everywhere,
    up to its hold below zero rate.
    """
    lin, hc, hw = coef.lin, coef.hc, coef.hw
    nh = hc.shape[0]
    if nh == 0 and not np.any(lin[6] < 0):
        return coef
    lin = lin.copy()
    lo, hi = lin[8], lin[9]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        raw_slope = lin[6].copy()
        a = np.zeros(lin.shape[1])
        ca = lin[5].copy()
        slopes = []
        for q in range(nh):
            b = hw[q]
            # the raw line's value at b (its points), reached from the raised start
            target = _raw(lin, hc, hw, b)
            s = (target - ca) / (b - a)
            s = np.maximum(s, -ca / (2.0 * b - a))
            slopes.append(s)
            ca = ca + s * (b - a)
            a = b
            raw_slope = raw_slope + hc[q]
        last = raw_slope
        vstar = np.where(last < 0.0, 0.5 * (a + ca / np.where(last < 0, -last, 1.0)), np.inf)
        slopes.append(last)
    new_hc = np.empty_like(hc)
    lin[6] = slopes[0]
    for q in range(nh):
        new_hc[q] = slopes[q + 1] - slopes[q]
    # (the last segment keeps its raw slope from the raised start: the hinge form is
    # continuous by construction)
    lin[8] = np.maximum(lo, 0.0)
    lin[9] = np.minimum(hi, vstar)
    return ElementCoefficients(lin, coef.hk, coef.hb, new_hc, hw)


def _raw(lin, hc, hw, v):
    """The unlimited coefficient line at ``v`` (no clamp)."""
    val = lin[5] + lin[6] * v
    for q in range(hc.shape[0]):
        val = val + hc[q] * np.maximum(v - hw[q], 0.0)
    return val


def damper_force(coef: ElementCoefficients, v, j: int = 0) -> np.ndarray:
    """Damper force ``c(v) v`` of set ``j`` at rates ``v`` (m/s), N."""
    v = np.asarray(v, dtype=float)
    return coef.damping(v, j) * v
