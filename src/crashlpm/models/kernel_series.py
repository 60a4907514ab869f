"""Compiled elements of the series models (numba): each front's lines, the node step.

The two-vehicle kernel (:mod:`crashlpm.models.kernel_twovehicle`) and the
body-engine kernel read the fronts' coefficients through these helpers: a
piecewise line in hinge form and its slope, a front's spring force and the
affine form of its damper force, the node's linearly implicit step
(:func:`_series`) and the split of the closing speed at contact
(:func:`_split`), and the packing of the coefficients into the kernels'
arrays. See :mod:`crashlpm.models.kernel_twovehicle` for the equations.
Same conventions as :mod:`crashlpm.models.kernel_sdof`. Not public.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .kernel_sdof import FASTMATH

__all__ = ["pack_elements", "pack_lean"]


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _lean2c(u, l0, l1, d0, d1, b0, b1, lo, hi):
    """Value and slope of a line with two hinges at ``u`` clamped to ``[lo, hi]`` (slope
    zero outside): the fused path's lines (no cubic term)."""
    uc = min(max(u, lo), hi)
    val = l0 + l1 * uc + d0 * max(uc - b0, 0.0) + d1 * max(uc - b1, 0.0)
    sl = l1 + (d0 if uc > b0 else 0.0) + (d1 if uc > b1 else 0.0)
    return val, sl if uc == u else 0.0


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _line(c, j, e, base, off, nh, u):
    """Raw secant coefficient of one line of element ``e`` of set ``j`` at ``u``
    and its slope ``dK/du`` (``off``: the line's first hinge column), any hinges."""
    o = e * (10 + 4 * nh)
    l1 = c[j, o + base + 1]
    l2 = c[j, o + base + 2]
    uc = min(max(u, c[j, o + base + 3]), c[j, o + base + 4])
    ins = 1.0 if uc == u else 0.0
    val = c[j, o + base] + l1 * uc + l2 * u * u
    sl = l1
    for q in range(nh):
        d = c[j, o + off + q]
        b = c[j, o + off + nh + q]
        val += d * max(uc - b, 0.0)
        sl += d if uc > b else 0.0
    return val, ins * sl + 2.0 * l2 * u


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _element(c, j, e, nh, u, r):
    """Spring force, its tangent, raw k, the damper's affine form at rate ``r`` and raw c
    of element ``e``.

    Columns of an element: ``LIN_ROWS`` (10), then per line its hinges'
    slope changes and positions: stiffness at 10.., damping at 10 + 2 nh.
    The damper force ``D(r) = c(r) r`` is taken as ``e + g r'`` near ``r``: its
    tangent ``g = c + c' r >= 0`` (non-negative for the series models' lines,
    see :mod:`crashlpm.models.damper`) and offset ``e = D(r) - g r``.
    """
    k, dk = _line(c, j, e, 0, 10, nh, u)
    cc, dc = _line(c, j, e, 5, 10 + 2 * nh, nh, r)
    kt = (k + dk * u) if k > 0.0 else 0.0
    cp = max(cc, 0.0)
    g = max(cp + dc * r, 0.0) if cc > 0.0 else 0.0
    return max(k, 0.0) * u, max(kt, 0.0), k, (cp - g) * r, g, cc


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _damper(c, j, e, nh, r):
    """Damper force ``max(c(r), 0) r`` of element ``e`` at rate ``r`` and its slope."""
    cc, dc = _line(c, j, e, 5, 10 + 2 * nh, nh, r)
    return (max(cc, 0.0) * r, max(cc + dc * r, 0.0)) if cc > 0.0 else (0.0, 0.0)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _split(c, j, nh, vc):
    """Bullet's share of the closing speed ``vc`` at contact, when both springs are
    unloaded: the root of ``Db(r) = Dt(vc - r)`` on ``[0, vc]`` (both damper forces
    non-decreasing, so the root is unique; half the speed when neither front has a
    damper). Newton's steps kept inside the bracket, bisection where a step leaves it."""
    lo = 0.0
    hi = vc
    fb, _ = _damper(c, j, 0, nh, vc)
    ft, _ = _damper(c, j, 1, nh, vc)
    if fb <= 0.0 and ft <= 0.0:
        return 0.5 * vc
    r = 0.5 * vc
    for _ in range(60):
        fb, gb = _damper(c, j, 0, nh, r)
        ft, gt = _damper(c, j, 1, nh, vc - r)
        g = fb - ft
        if g < 0.0:
            lo = r
        else:
            hi = r
        slope = gb + gt
        nr = r - g / slope if slope > 0.0 else 0.5 * (lo + hi)
        if not (lo < nr < hi):
            nr = 0.5 * (lo + hi)
        if abs(nr - r) <= 1e-14 * vc or hi - lo <= 1e-14 * vc:
            return nr
        r = nr
    return r


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _series(c, j, nh, xs, vs, h, ub, ut, rb, rt, gate, floor):
    """Node and force at stage state ``(alpha, alpha') = (xs, vs)`` after a step ``h``
    from node state ``(ub, ut)`` with last rates ``(rb, rt)``.

    Returns ``F, ub, ut, rb, rt, raw minimum of k and c in contact`` (inf apart).
    """
    sb, kb, kbr, eb, gb, cbr = _element(c, j, 0, nh, ub, rb)
    st, kt, ktr, et, gt, ctr = _element(c, j, 1, nh, ut, rt)
    # fronts recovering freely (no force): D(u') = -S(u), linearly implicit
    db = gb + h * kb
    dt_ = gt + h * kt
    ob = -h * (sb + eb) / db if db > 0.0 else -ub
    ot = -h * (st + et) / dt_ if dt_ > 0.0 else -ut
    touch = ((xs >= ub + ob + ut + ot) | (floor == -np.inf)) & (xs >= gate)
    # fronts together: the node's linearly implicit step
    d = xs - ub - ut
    den = gb + gt + h * (kb + kt)
    q = st - sb + et - eb
    du = (h * q + (h * kt + gt) * d) / den if den > 0.0 else 0.5 * d
    nb = ub + du
    sbn = sb + kb * du
    stn = st + kt * (d - du)
    cs = gb + gt
    rbn = (stn - sbn + et - eb + gt * vs) / cs if cs > 0.0 else du / h
    f = sbn + eb + gb * rbn if cs > 0.0 else (0.5 * (sbn + stn) if kb + kt > 0.0 else 0.0)
    f = max(f, floor)
    raw = min(min(kbr, ktr), min(cbr, ctr))
    return (f if touch else 0.0, nb if touch else ub + ob, (xs - nb) if touch else ut + ot,
            rbn if touch else ob / h, (vs - rbn) if touch else ot / h,
            raw if touch else np.inf)


def pack_elements(cb, ct) -> np.ndarray:
    """``(n_sets, 2 (10 + 4 H))`` records of both elements' coefficients, ``H`` the larger
    hinge count (at least 2); missing hinges are zero slope changes at +inf (they add
    nothing)."""
    ns = cb.n_sets
    hinges = max(2, cb.hk.shape[0], ct.hk.shape[0])
    r = 10 + 4 * hinges
    out = np.zeros((ns, 2 * r))
    for e, coef in enumerate((cb, ct)):
        o = e * r
        q = coef.hk.shape[0]
        out[:, o:o + 10] = coef.lin.T
        for g, rows in enumerate((coef.hk, coef.hb, coef.hc, coef.hw)):
            c = o + 10 + g * hinges
            out[:, c:c + q] = rows.T
            if g % 2:  # hinge positions of the missing hinges: +inf
                out[:, c + q:c + hinges] = np.inf
    return out


def _leanable(a) -> bool:
    """No lower stiffness clamp, no cubic term, at most two hinges, a damping line held
    below zero rate (or constant): the fused path's elements (both lines may be held
    above a crush or rate)."""
    lin = a.lin
    constant_c = a.hc.shape[0] == 0 and not lin[6].any()
    return (a.hk.shape[0] <= 2 and not lin[2].any() and not lin[7].any()
            and bool(np.isneginf(lin[3]).all())
            and bool(constant_c or (lin[8] == 0.0).all()))


#: rows of the fused path's ``lean`` per element: stiffness line 6, damping line 6, the
#: damping line's and the stiffness line's upper clamps (the damping line's lower clamp
#: is 0: below zero rate a series front's coefficient is held, crashlpm.models.damper)
_LEAN_ROWS = 14


def pack_lean(cb, ct) -> np.ndarray:
    """``(28, n_sets)`` rows of the fused path (see :func:`tv_kernel`)."""
    ns = cb.n_sets
    out = np.zeros((2 * _LEAN_ROWS, ns))
    for e, a in enumerate((cb, ct)):
        q = a.hk.shape[0]
        for ln, (r, hd, hb) in enumerate(((0, a.hk, a.hb), (5, a.hc, a.hw))):
            row = _LEAN_ROWS * e + 6 * ln
            out[row] = a.lin[r]
            out[row + 1] = a.lin[r + 1]
            out[row + 2:row + 2 + q] = hd
            out[row + 4:row + 4 + q] = hb
            out[row + 4 + q:row + 6] = np.inf
        out[_LEAN_ROWS * e + 12] = a.lin[9]
        out[_LEAN_ROWS * e + 13] = a.lin[4]
    return out
