"""Compiled tangents of the step guard (numba): see :mod:`crashlpm.models.stability`.

Same conventions as the simulation kernels: float64, C-contiguous, one
signature per function, cached. Not public.
"""

from __future__ import annotations

from numba import njit

#: rows of :func:`element_tangents`' output
R_KT, R_XK, R_KMAX, R_CT, R_VC, R_CMAX = 0, 1, 2, 3, 4, 5


# inlined into its caller: called with the constants 0 and 3, it was compiled (and cached)
# twice, once for each literal
@njit(cache=True, error_model="numpy", inline="always")
def _line(row, hd, hb, lo, hi, out, r0):
    """Largest tangent of ``F(u) = max(K(u), 0) u`` over ``[lo, hi]`` per set.

    ``K(u) = u0 + s clip(u) + cub u^2 + sum_q d_q max(clip(u) - b_q, 0)`` with
    ``row = (u0, s, cub, clip_lo, clip_hi)``. The tangent is linear (plus the
    convex cubic term) between kinks, so its maximum over the range lies at
    an end of the range, a hinge or a clamp end, taken from either side.
    Writes the tangent (>= 0), where it is largest, and the largest K.
    """
    ns = row.shape[1]
    nq = hd.shape[0]
    for j in range(ns):
        u0 = row[0, j]
        s = row[1, j]
        cub = row[2, j]
        clo = row[3, j]
        chi = row[4, j]
        a = lo[j]
        b = hi[j]
        best = 0.0
        where = a if a > 0.0 else (b if b < 0.0 else 0.0)
        kmax = 0.0
        for c in range(nq + 4):
            if c == 0:
                u = a
            elif c == 1:
                u = b
            elif c == 2:
                u = clo
            elif c == 3:
                u = chi
            else:
                u = hb[c - 4, j]
            if not (u >= a and u <= b):
                continue
            uc = min(max(u, clo), chi)
            k = u0 + s * uc + cub * u * u
            sl = s
            sr = s
            for q in range(nq):
                bq = hb[q, j]
                dq = hd[q, j]
                k += dq * max(uc - bq, 0.0)
                if u > bq:
                    sl += dq
                if u >= bq:
                    sr += dq
            if not (k > 0.0):
                continue
            kmax = max(kmax, k)
            gl = (sl if (u > clo and u <= chi) else 0.0) + 2.0 * cub * u
            gr = (sr if (u >= clo and u < chi) else 0.0) + 2.0 * cub * u
            t = max(k + u * gl, k + u * gr)
            if t > best:
                best = t
                where = u
        out[r0, j] = best
        out[r0 + 1, j] = where
        out[r0 + 2, j] = kmax


@njit(cache=True, error_model="numpy")
def element_tangents(lin, hk, hb, hc, hw, xlo, xhi, vlo, vhi, out):
    """Tangents of one element for a population (``out`` (6, n_sets), rows ``R_*``):
    largest ``d(k(x) x)/dx`` over ``[xlo, xhi]``, its crush, the largest ``k(x)``;
    largest ``d(c(v) v)/dv`` over ``[vlo, vhi]``, its speed, the largest ``c(v)``."""
    _line(lin[0:5], hk, hb, xlo, xhi, out, 0)
    _line(lin[5:10], hc, hw, vlo, vhi, out, 3)


@njit(cache=True, error_model="numpy")
def sdof_rates(lin, hk, hb, hc, hw, body, x_last, v_last, xmax, plastic, bilateral, out):
    """The one-mass models' rates after a run, in one pass (calibration's hot path).

    ``body`` rows ``1/m``, ``v0``, unloading ratio (the one-mass kernel's);
    ``out`` (8, n_sets): rows ``R_*`` of :func:`element_tangents` over crush
    ``[min(x_last, 0) if bilateral else 0, xmax]`` and speed ``[min(v_last, 0),
    v0]`` (the stiffness tangent raised to ``ratio k_max`` with plastic
    unloading), then ``omega^2`` and ``gamma``.
    """
    ns = lin.shape[1]
    xl = out[6]
    vl = out[7]
    for j in range(ns):
        xl[j] = min(x_last[j], 0.0) if bilateral else 0.0
        vl[j] = min(v_last[j], 0.0)
    _line(lin[0:5], hk, hb, xl, xmax, out, 0)
    _line(lin[5:10], hc, hw, vl, body[1], out, 3)
    for j in range(ns):
        kt = out[0, j]
        if plastic:
            kt = max(kt, body[2, j] * out[2, j])
            out[0, j] = kt
        out[6, j] = kt * body[0, j]
        out[7, j] = out[3, j] * body[0, j]
