"""ISO/TS 18571:2014 objective rating metric for non-ambiguous signals, in numpy.

Both curves are sampled on one uniform grid (the standard prescribes 10 kHz).
The four sub-scores, each in [0, 1], with the standard's parameters:

corridor ``Z`` (weight 0.4)
    inner and outer corridors about the reference of half widths
    ``a0 = 0.05`` and ``b0 = 0.5`` times the reference's largest magnitude; a
    sample inside the inner one scores 1, outside the outer one 0, in between
    ``((b0 - |d|) / (b0 - a0)) ** kz`` with ``kz = 2``; ``Z`` is the mean.
phase ``E_P`` (0.2)
    the comparison curve is shifted left and right by up to 20 % of the
    curve (the overlap never drops below 80 %) to the shift of largest
    Pearson correlation, the left shift and the smaller shift preferred on a
    tie; ``E_P = ((0.2 N - |n|) / (0.2 N)) ** kp``, ``kp = 1``.
magnitude ``E_M`` (0.2)
    EEARTH's magnitude error of the time-shifted curves after dynamic time
    warping (squared distance, steps right, down and diagonal of weight 1,
    a Sakoe-Chiba band of 10 % of the curve):
    ``e = ||c_w - r_w||_1 / ||r_w||_1``, ``E_M = ((0.5 - e) / 0.5) ** km``,
    ``km = 1``, 0 past ``e = 0.5``.
slope ``E_S`` (0.2)
    the time-shifted curves' derivatives (central differences), smoothed by
    a 9-point moving average (1, 3, 5 and 7 points at the ends);
    ``e = ||c' - r'||_1 / ||r'||_1``, ``E_S = (2 - e) / 2``, 0 past ``e = 2``.

Overall: ``0.4 Z + 0.2 E_P + 0.2 E_M + 0.2 E_S``.

This follows the conventions of the ``objective-rating-metrics`` package
(its ``ISO18571`` class), against which crashlpm's tests check it; the
dynamic time warping is the same recurrence, path and tie rule as its
``dtwalign`` alignment, computed over the band only and one anti-diagonal at a
time (each anti-diagonal depends only on the two before it), with no
compiled kernel and no import of plotting libraries.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["Scores", "rate", "corridor_score", "phase_shift", "phase_score",
           "magnitude_score", "slope_score", "dtw_path"]

#: the standard's parameters (ISO/TS 18571:2014, Table 1)
A0, B0, KZ = 0.05, 0.5, 2.0
EPS_P, KP = 0.2, 1
EPS_M, KM = 0.5, 1
E_S = 2.0
DTW_BAND = 0.1
WEIGHTS = (0.4, 0.2, 0.2, 0.2)


class Scores(NamedTuple):
    """The four sub-scores, their weighted overall rating, and the phase's time
    shift in samples (positive: the comparison lags the reference)."""

    overall: float
    corridor: float
    phase: float
    magnitude: float
    slope: float
    shift: int


def corridor_score(r: np.ndarray, c: np.ndarray) -> float:
    """Corridor score ``Z`` of ``c`` about ``r`` (same grid)."""
    norm = float(np.max(np.abs(r)))
    inner, outer = A0 * norm, B0 * norm
    d = np.abs(r - c)
    with np.errstate(divide="ignore", invalid="ignore"):
        ci = ((outer - d) / (outer - inner)) ** KZ
    ci = np.where(d < inner, 1.0, np.where(d > outer, 0.0, ci))
    return float(np.sum(ci) / d.size)


def _centred_sums(x: np.ndarray, m: np.ndarray, head: bool):
    """Sums of ``x`` and ``x**2`` over ``x[:n-m]`` (``head``) or ``x[m:]``."""
    n = x.size
    cs = np.concatenate(([0.0], np.cumsum(x)))
    cs2 = np.concatenate(([0.0], np.cumsum(x * x)))
    if head:
        return cs[n - m], cs2[n - m]
    return cs[n] - cs[m], cs2[n] - cs2[m]


def _pearson(sxy, sx, sy, sxx, syy, n):
    with np.errstate(divide="ignore", invalid="ignore"):
        cov = sxy - sx * sy / n
        vx = sxx - sx * sx / n
        vy = syy - sy * sy / n
        return cov / np.sqrt(vx * vy)


def phase_shift(r: np.ndarray, c: np.ndarray) -> tuple[int, int]:
    """``(shift, direction)`` of the largest correlation: ``c`` moved left
    (direction -1: ``r[:-n]`` against ``c[n:]``) or right (+1) by ``shift``
    samples, at most ``floor(0.2 N)``; 0 when no shift correlates better.

    Every shift's Pearson correlation at once: the cross sums from one
    correlation of the centred curves, the other sums from cumulative sums.
    A shift is taken only when strictly better than all before it in the
    order 0, left 1, right 1, left 2, ... (the standard's tie rule: the
    smallest shift, left first).
    """
    n = r.size
    top = int(np.floor(n * EPS_P))
    if top < 1:
        return 0, 0
    x = r - r.mean()
    y = c - c.mean()
    full = np.correlate(y, x, mode="full")          # index n-1+k: sum x[i] y[i+k]
    m = np.arange(1, top + 1)
    # left: r[:n-m] with c[m:]; right: r[m:] with c[:n-m]
    sxy_l, sxy_r = full[n - 1 + m], full[n - 1 - m]
    sx_l, sxx_l = _centred_sums(x, m, head=True)
    sy_l, syy_l = _centred_sums(y, m, head=False)
    sx_r, sxx_r = _centred_sums(x, m, head=False)
    sy_r, syy_r = _centred_sums(y, m, head=True)
    L = (n - m).astype(float)
    rho0 = _pearson(full[n - 1], x.sum(), y.sum(), float(x @ x), float(y @ y), float(n))
    left = _pearson(sxy_l, sx_l, sy_l, sxx_l, syy_l, L)
    right = _pearson(sxy_r, sx_r, sy_r, sxx_r, syy_r, L)
    if not np.isfinite(rho0):
        return 0, 0      # a flat curve: no correlation to improve on
    order = np.empty(2 * top + 1)
    order[0] = rho0
    order[1::2], order[2::2] = left, right
    order = np.where(np.isnan(order), -np.inf, order)
    k = int(np.argmax(order))   # first of the largest: strictly better than all before
    if k == 0:
        return 0, 0
    return (k + 1) // 2, (-1 if k % 2 else 1)


def phase_score(n_shift: int, n: int) -> float:
    """Phase score ``E_P`` of a shift of ``n_shift`` samples in a curve of ``n``."""
    limit = n * EPS_P
    if n_shift == 0:
        return 1.0
    if abs(n_shift) >= limit:
        return 0.0
    return float(((limit - abs(n_shift)) / limit) ** KP)


def _shifted(r: np.ndarray, c: np.ndarray, shift: int, direction: int):
    if shift == 0:
        return r, c
    if direction < 0:
        return r[:-shift], c[shift:]
    return r[shift:], c[:-shift]


def dtw_path(x: np.ndarray, y: np.ndarray, band: int) -> tuple[np.ndarray, np.ndarray]:
    """Dynamic time warping path of ``x`` and ``y`` (same length ``n``).

    Local cost ``(x_i - y_j)**2``; ``D[i, j] = cost + min(D[i-1, j],
    D[i, j-1], D[i-1, j-1])`` over the Sakoe-Chiba band ``|i - j| <= band``;
    the path is traced back from ``(n-1, n-1)`` to ``(0, 0)`` taking the
    smallest of the three predecessors, the first of them (up, left,
    diagonal) on a tie.

    Returns
    -------
    (ndarray, ndarray)
        Indices into ``x`` and ``y`` along the path, from (0, 0).
    """
    n = x.size
    w = int(band)
    # D in band coordinates: cell (i, j) at row i + 1, column j - i + w + 1. Row 0
    # and columns 0 and 2w + 2 stay inf, and so does the slot of (i, -1), so every
    # predecessor read is in bounds and a missing predecessor is inf. Along an
    # anti-diagonal i + j = k the cells are one strided slice of the flat array.
    width = 2 * w + 3
    D = np.full((n + 1, width), np.inf)
    flat = D.ravel()
    stride = width - 2
    flat[width + w + 1] = (x[0] - y[0]) ** 2
    for k in range(1, 2 * n - 1):
        lo = max(0, k - (n - 1), (k - w + 1) // 2)
        hi = min(n - 1, k, (k + w) // 2)
        p0 = width + k + w + 1 + lo * stride
        p1 = width + k + w + 1 + hi * stride + 1
        cost = (x[lo:hi + 1] - y[k - hi:k - lo + 1][::-1]) ** 2
        up = flat[p0 - width + 1:p1 - width + 1:stride]
        left = flat[p0 - 1:p1 - 1:stride]
        diag = flat[p0 - width:p1 - width:stride]
        flat[p0:p1:stride] = np.minimum(np.minimum(up, left), diag) + cost
    return _backtrack(D, n, w)


def _backtrack(D: np.ndarray, n: int, w: int) -> tuple[np.ndarray, np.ndarray]:
    rows = D.tolist()
    inf = float("inf")
    i = j = n - 1
    pi, pj = [i], [j]
    while i or j:
        # rows[i + 1] holds row i; (i-1, j), (i, j-1), (i-1, j-1)
        up = rows[i][j - i + w + 2]
        left = rows[i + 1][j - i + w]
        diag = rows[i][j - i + w + 1]
        if up == left == diag == inf:
            break
        if up <= left and up <= diag:
            i -= 1
        elif left <= diag:
            j -= 1
        else:
            i -= 1
            j -= 1
        pi.append(i)
        pj.append(j)
    return np.array(pi[::-1]), np.array(pj[::-1])


def magnitude_score(r_shift: np.ndarray, c_shift: np.ndarray) -> float:
    """Magnitude score ``E_M`` of the time-shifted curves (EEARTH with DTW)."""
    n = r_shift.size
    band = int(np.ceil(DTW_BAND * n)) - 1
    ic, ir = dtw_path(c_shift, r_shift, band)
    cw, rw = c_shift[ic], r_shift[ir]
    denom = np.sum(np.abs(rw))
    e = float(np.sum(np.abs(cw - rw)) / denom) if denom > 0 else np.inf
    if e == 0:
        return 1.0
    if e > EPS_M:
        return 0.0
    return float(((EPS_M - e) / EPS_M) ** KM)


def _smoothed_derivative(y: np.ndarray, dt: float) -> np.ndarray:
    d0 = np.gradient(y, dt)
    d = np.empty_like(d0)
    for idx, nr in enumerate((1, 3, 5, 7)):
        d[idx] = np.sum(d0[:nr]) / nr
        d[-idx - 1] = np.sum(d0[-nr:]) / nr
    d[4:-4] = np.convolve(d0, np.ones(9) / 9, mode="valid")
    return d


def slope_score(r_shift: np.ndarray, c_shift: np.ndarray, dt: float) -> float:
    """Slope score ``E_S`` of the time-shifted curves, sampled every ``dt`` s."""
    dr, dc = _smoothed_derivative(r_shift, dt), _smoothed_derivative(c_shift, dt)
    denom = np.sum(np.abs(dr))
    e = float(np.sum(np.abs(dc - dr)) / denom) if denom > 0 else np.inf
    if e <= 0:
        return 1.0
    if e >= E_S:
        return 0.0
    return float((E_S - e) / E_S)


def rate(reference: np.ndarray, comparison: np.ndarray, *, dt: float) -> Scores:
    """ISO/TS 18571 scores of ``comparison`` against ``reference``.

    Parameters
    ----------
    reference, comparison : ndarray
        The two curves on one uniform grid of step ``dt``, same length (at
        least 10 samples).
    dt : float
        Sample step, s (the standard's 10 kHz: 1e-4 s).

    Returns
    -------
    Scores
    """
    r = np.asarray(reference, dtype=float)
    c = np.asarray(comparison, dtype=float)
    z = corridor_score(r, c)
    shift, direction = phase_shift(r, c)
    p = phase_score(shift, r.size)
    rs, cs = _shifted(r, c, shift, direction)
    m = magnitude_score(rs, cs)
    s = slope_score(rs, cs, dt)
    wz, wp, wm, ws = WEIGHTS
    return Scores(overall=wz * z + wp * p + wm * m + ws * s, corridor=z, phase=p,
                  magnitude=m, slope=s, shift=int(-shift * direction))
