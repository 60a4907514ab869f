"""Compiled packing of piecewise-line coefficients (numba).

:meth:`crashlpm.models.elements.Element.coefficients` runs before every
kernel call of a calibration; for a population of 200 the numpy version
spent about as long building the hinge coefficients as a tenth of the
kernel itself. This one pass computes the same values with the same
floating-point operations (no fast-math), so results are bit-identical.
Same conventions as the kernels: float64, C-contiguous, int64, one
signature, cached. Not public.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def piecewise_coefficients(cols, n, hold, lin, hk, hb, hc, hw):
    """Fill ``lin`` (10, ns), ``hk, hb, hc, hw`` (n, ns) of piecewise elements.

    ``cols`` (ns, 4 n + 6) holds ``k1..k(n+2), x1..x(n+1), c1..c(n+2),
    v1..v(n+1)`` per set. Returns -1, or the position of the first breakpoint
    that does not increase strictly from 0, as ``(line * ns + set) * (n + 1) + q``
    with ``line`` 0 for the crushes and 1 for the speeds (checked in that
    order); the arrays are then incomplete.
    """
    ns = cols.shape[0]
    m = n + 1
    for line in range(2):
        off = n + 2 if line == 0 else 3 * n + 5
        for j in range(ns):
            prev = 0.0
            for q in range(m):
                u = cols[j, off + q]
                if not (u > prev):
                    return (line * ns + j) * m + q
                prev = u
    for j in range(ns):
        for line in range(2):
            y0 = 0 if line == 0 else 2 * n + 3
            u0 = n + 2 if line == 0 else 3 * n + 5
            r = 0 if line == 0 else 5
            s_prev = (cols[j, y0 + 1] - cols[j, y0]) / cols[j, u0]
            lin[r, j] = cols[j, y0]
            lin[r + 1, j] = s_prev
            lin[r + 2, j] = 0.0
            if hold:
                lin[r + 3, j] = 0.0
                lin[r + 4, j] = cols[j, u0 + n]
            else:
                lin[r + 3, j] = -np.inf
                lin[r + 4, j] = np.inf
            for q in range(n):
                s = (cols[j, y0 + q + 2] - cols[j, y0 + q + 1]) / (
                    cols[j, u0 + q + 1] - cols[j, u0 + q])
                if line == 0:
                    hk[q, j] = s - s_prev
                    hb[q, j] = cols[j, u0 + q]
                else:
                    hc[q, j] = s - s_prev
                    hw[q, j] = cols[j, u0 + q]
                s_prev = s
    return -1
