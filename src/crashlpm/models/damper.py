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
``c' >= -c(a) / (2 b - a)``) and the following segments keep their own
slopes from the raised value (the line is lifted, never lowered). Beyond the last breakpoint,
where the line has no end, a falling coefficient is held from the rate at
which the force would start to fall, ``(a + c(a) / |c'|) / 2``. Below zero
rate the coefficient is held at its value at zero (a linear damper in
rebound). The damper force is then non-decreasing for every rate, the
coefficient stays positive, and a line that already gives a rising force
(every linear and cubic element, most fits) is unchanged.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .elements import ElementCoefficients

__all__ = ["monotone_damping", "monotone_stiffness", "well_posed", "damper_force"]


def monotone_damping(coef: ElementCoefficients, v_end=None) -> ElementCoefficients:
    """Coefficients of ``coef`` with the damping line limited so that the damper
    force ``c(v) v`` is non-decreasing in ``v`` (see the module docstring).

    With ``v_end`` (m/s, per set: the end of the damping line) the last segment
    ends there and a line that still falls is held beyond it, as
    :func:`monotone_stiffness` does; without, a falling last segment is held
    from the rate at which its force would start to fall. Linear and cubic
    elements (non-negative coefficients) are returned as they are; so is a
    piecewise line whose force already rises everywhere, up to its hold below
    zero rate.
    """
    lin, hc, hw = coef.lin, coef.hc, coef.hw
    if hc.shape[0] == 0 and not np.any(lin[6] != 0):
        return coef
    lin = lin.copy()
    end = None if v_end is None else np.broadcast_to(np.asarray(v_end, float), lin[5].shape)
    slope0, new_hc, vstar = _limited(lin[5], lin[6], hc, hw, end)
    lin[6] = slope0
    lin[8] = np.maximum(lin[8], 0.0)
    if end is not None:
        last = slope0 + new_hc.sum(axis=0)
        vstar = np.where(last < 0.0, end, np.inf)
    lin[9] = np.minimum(lin[9], vstar)
    return ElementCoefficients(lin, coef.hk, coef.hb, new_hc, hw)


def monotone_stiffness(coef: ElementCoefficients, x_end) -> ElementCoefficients:
    """Coefficients of ``coef`` with the stiffness line limited so that the spring
    force ``k(x) x`` is non-decreasing up to the line's end ``x_end`` (m, per set):
    the same rule as :func:`monotone_damping`, the last segment ending at
    ``x_end``. A front in series whose crush force fell as it crushed further
    would make the node's balance lose its one root as well; and a fitted line
    cannot say more about a front beyond its own tested crush than that it
    keeps the force it reached (a falling segment the test did not reach, fitted
    to nothing, let the front give way in predictions at higher speeds). Beyond
    ``x_end`` a line that still falls is held at its value there (the force
    keeps rising, as the ``linear-floor`` rule holds a falling end); a rising
    one follows the extrapolation rule.
    """
    lin, hk, hb = coef.lin, coef.hk, coef.hb
    if hk.shape[0] == 0 and not np.any(lin[1] < 0):
        return coef
    lin = lin.copy()
    end = np.broadcast_to(np.asarray(x_end, dtype=float), lin[0].shape)
    slope0, new_hk, _ = _limited(lin[0], lin[1], hk, hb, end)
    lin[1] = slope0
    last = slope0 + new_hk.sum(axis=0)
    # beyond the end a falling coefficient is held (the force then keeps rising)
    lin[4] = np.where(last < 0.0, np.minimum(lin[4], end), lin[4])
    return ElementCoefficients(lin, new_hk, hb, coef.hc, coef.hw)


def _limited(c0, s1, hd, hb, end):
    """First slope, hinge slope changes and (without ``end``) the hold point of a line
    ``c0 + s1 u + sum hd max(u - hb, 0)`` limited so that ``c(u) u`` never falls:
    each segment ``[a, b]`` (the last one ending at ``end`` where given) keeps its
    slope from the (raised) value at ``a`` unless that is below ``-c(a) / (2 b - a)``
    (compiled: it runs before every kernel call of a calibration)."""
    ns = c0.shape[0]
    s0 = np.empty(ns)
    new_hd = np.empty_like(hd)
    hold = np.empty(ns)
    has_end = end is not None
    e = np.ascontiguousarray(end if has_end else np.zeros(ns), dtype=np.float64)
    _limit_rows(np.ascontiguousarray(c0, dtype=np.float64),
                np.ascontiguousarray(s1, dtype=np.float64),
                np.ascontiguousarray(hd, dtype=np.float64),
                np.ascontiguousarray(hb, dtype=np.float64), e, int(has_end), s0, new_hd, hold)
    return s0, new_hd, hold


@njit(cache=True, error_model="numpy")
def _limit_rows(c0, s1, hd, hb, end, has_end, s0, new_hd, hold):
    ns = c0.shape[0]
    nh = hd.shape[0]
    for j in range(ns):
        raw = s1[j]
        a = 0.0
        ca = c0[j]
        prev = 0.0
        nseg = nh + 1 if has_end else nh
        for q in range(nseg):
            b = hb[q, j] if q < nh else end[j]
            s = max(raw, -ca / (2.0 * b - a))
            if q == 0:
                s0[j] = s
            else:
                new_hd[q - 1, j] = s - prev
            prev = s
            ca += s * (b - a)
            a = b
            if q < nh:
                raw += hd[q, j]
        if has_end:
            hold[j] = np.inf
        else:
            # the unbounded last segment: its raw slope from the raised start, held
            # from where its force would start to fall
            if nh == 0:
                s0[j] = raw
            else:
                new_hd[nh - 1, j] = raw - prev
            hold[j] = 0.5 * (a + ca / -raw) if raw < 0.0 else np.inf


def well_posed(element, cols, extrapolation: str = "linear") -> ElementCoefficients:
    """Coefficients of ``element`` (a :class:`~crashlpm.models.elements.Element`) for
    its parameter columns ``cols`` with the spring force non-decreasing up to the end
    of its stiffness line and the damper force non-decreasing in rate, each line's
    named end (``x(n+1)``, ``v(n+1)``) the end of its last segment."""
    coef = element.coefficients(cols, extrapolation=extrapolation)
    ends = {s.end_of: i for i, s in enumerate(element.specs) if s.end_of}
    if "max_crush" in ends:
        coef = monotone_stiffness(coef, cols[:, ends["max_crush"]])
    v_end = cols[:, ends["impact_speed"]] if "impact_speed" in ends else None
    return monotone_damping(coef, v_end)


def damper_force(coef: ElementCoefficients, v, j: int = 0) -> np.ndarray:
    """Damper force ``c(v) v`` of set ``j`` at rates ``v`` (m/s), N."""
    v = np.asarray(v, dtype=float)
    return coef.damping(v, j) * v
