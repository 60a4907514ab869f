"""Compiled kernel of the body-engine model (numba).

Body (``xb``, mass ``mb``) and engine block (``xe``, ``me``), both from the
impact speed; the front structure acts between body and barrier, the
engine strikes the barrier through its own element once it has travelled
the gap ``g``, and the engine mounts tie engine to body::

    mb xb'' = -Ff + Fm,      me xe'' = -Fe - Fm
    Ff = max(Sf(xb) + c(vb) vb, 0)                while xb >= 0
    Fe = max(Se(xe - g) + ce ve, 0)               while xe >= g
    Fm = km (xe - xb) + cm (ve - vb)              (both ways)

Springs (``plastic`` 0, elastic): ``Sf(x) = k(x) x``, ``Se(d) = ke d``.
Plastic (``plastic`` 1): each barrier spring is elasto-plastic, as the
one-vehicle kernel's (:mod:`crashlpm.models.kernel_sdof`): below the
largest deformation reached ``(um, Sm)`` it follows the line of its
unloading stiffness ``ku`` through ``(um, Sm)``, ``max(0, Sm + ku (u -
um))``, to the permanent set ``um - Sm / ku``; it reloads along the same
line back to ``(um, Sm)`` and then follows its loading curve. ``ku`` is
the parameter of the front (N/m) and ``eku_ratio`` times ``ke`` for the
engine element. The largest deformation is updated only on accepted
states (not on RK4's intermediate stages).

The barrier carries ``Ff + Fe``. ``contact="bilateral"`` lets the front
structure and the engine element pull. Inputs are named arrays (see
:func:`run_body_engine`); one signature, float64, C-contiguous, cached.
Not public.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .kernel_sdof import EULER, FASTMATH, RK4, VERLET
from .kernel_series import _line, pack_elements

#: columns of ``links``: engine element stiffness, damping, gap; mount stiffness, damping;
#: unloading stiffness of the front (N/m) and of the engine element (N/m)
L_KE, L_CE, L_GAP, L_KM, L_CM, L_KU, L_EKU = range(7)
#: rows of ``body``: 1/mb, 1/me, impact speed
B_IB, B_IE, B_V0 = range(3)
#: entries of ``fopt`` / ``iopt``
F_GATE, F_FLOOR, F_DT = range(3)
I_SCHEME, I_N, I_STORE, I_NTERM, I_HINGES, I_PLASTIC = range(6)
#: rows of ``out``: xb, vb, ab, Ff, xe, ve, ae, Fe, Fm
O_XB, O_VB, O_AB, O_FF, O_XE, O_VE, O_AE, O_FE, O_FM = range(9)
#: rows of ``track``: max xb, min raw k/c in contact, engine strike time, max xe - xb,
#: the front's spring force at max xb, the engine element's largest deformation and
#: its spring force there, the permanent set (see :func:`be_kernel`)
T_XMAX, T_KCMIN, T_STRIKE, T_RELMAX, T_FMAX, T_EDMAX, T_EFMAX, T_SET = range(8)
#: front force below which the front has left the barrier, relative to its peak (the
#: tolerance of crashlpm.metrics.barrier and of the least-squares polish)
UNLOADED = 1.0e-6


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _spring(fl, u, um, sm, ku, plastic):
    """Spring force at deformation ``u`` whose loading curve gives ``fl`` there:
    the loading curve, or (plastic, below the largest deformation ``um``) the
    unloading line of stiffness ``ku`` through ``(um, sm)``, never below zero."""
    if plastic == 0 or u >= um:
        return fl
    return max(sm + ku * (u - um), 0.0)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _forces(coef, links, nh, j, xb, vb, xe, ve, gate, floor, plastic, xm, fm, dm, fem):
    """``Ff, Fe, Fm``, raw minimum of the front's k and c in contact, and the two
    loading-curve spring forces (front at ``xb``, engine element at ``xe - gap``)."""
    k, _ = _line(coef, j, 0, 0, 10, nh, xb)
    c, _ = _line(coef, j, 0, 5, 10 + 2 * nh, nh, vb)
    inside = xb >= gate
    fl = max(k, 0.0) * xb
    fs = _spring(fl, xb, xm, fm, links[j, L_KU], plastic)
    ff = max(fs + max(c, 0.0) * vb, floor) if inside else 0.0
    d = xe - links[j, L_GAP]
    hit = d >= gate
    fle = links[j, L_KE] * d
    fse = _spring(fle, d, dm, fem, links[j, L_EKU], plastic)
    fe = max(fse + links[j, L_CE] * ve, floor) if hit else 0.0
    fm_ = links[j, L_KM] * (xe - xb) + links[j, L_CM] * (ve - vb)
    return ff, fe, fm_, min(k, c) if inside else np.inf, fl, fle


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def be_kernel(coef, links, body, ref, wts, fopt, iopt, out, terms, track):
    """Advance a population of body-engine impacts.

    Parameters
    ----------
    coef : (n_sets, 10 + 4 H)
        The front structure's record (as in
        :func:`~crashlpm.models.kernel_twovehicle.pack_elements`).
    links : (n_sets, 7)
        Columns ``L_*``.
    body : (3, n_sets)
        Rows ``B_*``.
    ref, wts : (2, 3, n), (2, n)
        Body's and engine's reference x, v, a; objective weights.
    fopt : (3,)
        ``gate``, ``floor``, ``dt``.
    iopt : (6,)
        ``scheme``, ``n``, ``store``, ``nterm``, ``H``, ``plastic``.
    out : (9, n or 1, n_sets); terms : (2, 4, n_sets); track : (8, n_sets)
        Written in place (rows ``O_*``, ``T_*``).

    ``T_SET`` is the permanent set, one definition for the search, the polish
    and the report: the body's crush when the front force first returns to
    zero after the largest crush (the crush when the front leaves the
    barrier; between samples where the line through the last two loaded
    samples meets zero), the last crush when it never does within the run.
    The spring's own set ``xm - Sm / ku`` is smaller by the damper's share:
    at separation the spring still carries the damper's pull ``c |v|``.
    """
    ns = coef.shape[0]
    gate, floor, dt = fopt[F_GATE], fopt[F_FLOOR], fopt[F_DT]
    scheme, n, store, nterm, nh = iopt[0], iopt[1], iopt[2], iopt[3], iopt[4]
    plastic = iopt[I_PLASTIC]
    ib, ie = body[B_IB], body[B_IE]
    st = np.zeros((9, ns))
    xb, vb, ab, xe, ve, ae, FF, FE, FM = (st[0], st[1], st[2], st[3], st[4], st[5], st[6],
                                         st[7], st[8])
    # largest deformations reached and the loading-curve spring forces there
    hist = np.zeros((4, ns))
    XM, SM, DM, EM = hist[0], hist[1], hist[2], hist[3]
    kb = np.zeros((4, 4, ns))   # RK4 stage slopes: (stage, [vb, ab, ve, ae])
    # the permanent set's search: running max crush and peak force, samples since the
    # max, found flag, the last two accepted (crush, front force) and the set
    ps = np.zeros((8, ns))
    XR, FPK, SINCE, FOUND, SX1, SF1, SX2, SF2 = (ps[0], ps[1], ps[2], ps[3], ps[4], ps[5],
                                                 ps[6], ps[7])
    XR[:] = -np.inf
    for j in range(ns):
        vb[j] = body[B_V0, j]
        ve[j] = body[B_V0, j]
        ff, fe, fm, raw, fl, fle = _forces(coef, links, nh, j, 0.0, vb[j], 0.0, ve[j], gate,
                                           floor, plastic, 0.0, 0.0, 0.0, 0.0)
        ab[j] = (fm - ff) * ib[j]
        ae[j] = -(fe + fm) * ie[j]
        FF[j], FE[j], FM[j] = ff, fe, fm
        track[T_KCMIN, j] = raw
        track[T_STRIKE, j] = np.inf
    h = 0.5 * dt * dt
    hd = 0.5 * dt
    nst = 4 if scheme == RK4 else 1
    for i in range(n):
        if i > 0:
            for stg in range(nst):
                for j in range(ns):
                    if scheme == EULER:
                        X1, V1 = xb[j] + vb[j] * dt, vb[j] + ab[j] * dt
                        X2, V2 = xe[j] + ve[j] * dt, ve[j] + ae[j] * dt
                    elif scheme == VERLET:
                        X1, V1 = xb[j] + vb[j] * dt + h * ab[j], vb[j] + ab[j] * dt
                        X2, V2 = xe[j] + ve[j] * dt + h * ae[j], ve[j] + ae[j] * dt
                    elif stg == 0:
                        X1, V1 = xb[j], vb[j]
                        X2, V2 = xe[j], ve[j]
                    else:
                        c = hd if stg < 3 else dt
                        X1 = xb[j] + c * kb[stg - 1, 0, j]
                        V1 = vb[j] + c * kb[stg - 1, 1, j]
                        X2 = xe[j] + c * kb[stg - 1, 2, j]
                        V2 = ve[j] + c * kb[stg - 1, 3, j]
                    ff, fe, fm, raw, fl, fle = _forces(coef, links, nh, j, X1, V1, X2, V2,
                                                       gate, floor, plastic, XM[j], SM[j],
                                                       DM[j], EM[j])
                    a1 = (fm - ff) * ib[j]
                    a2 = -(fe + fm) * ie[j]
                    if scheme == RK4:
                        kb[stg, 0, j] = V1
                        kb[stg, 1, j] = a1
                        kb[stg, 2, j] = V2
                        kb[stg, 3, j] = a2
                        if stg == 3:
                            s = dt / 6.0
                            nx1 = xb[j] + s * (kb[0, 0, j] + 2 * kb[1, 0, j] + 2 * kb[2, 0, j]
                                               + kb[3, 0, j])
                            nv1 = vb[j] + s * (kb[0, 1, j] + 2 * kb[1, 1, j] + 2 * kb[2, 1, j]
                                               + kb[3, 1, j])
                            nx2 = xe[j] + s * (kb[0, 2, j] + 2 * kb[1, 2, j] + 2 * kb[2, 2, j]
                                               + kb[3, 2, j])
                            nv2 = ve[j] + s * (kb[0, 3, j] + 2 * kb[1, 3, j] + 2 * kb[2, 3, j]
                                               + kb[3, 3, j])
                            ff, fe, fm, raw, fl, fle = _forces(
                                coef, links, nh, j, nx1, nv1, nx2, nv2, gate, floor, plastic,
                                XM[j], SM[j], DM[j], EM[j])
                            xb[j], vb[j], xe[j], ve[j] = nx1, nv1, nx2, nv2
                            ab[j] = (fm - ff) * ib[j]
                            ae[j] = -(fe + fm) * ie[j]
                    else:
                        if scheme == VERLET:
                            vb[j] = vb[j] + hd * (ab[j] + a1)
                            ve[j] = ve[j] + hd * (ae[j] + a2)
                        else:
                            vb[j] = V1
                            ve[j] = V2
                        xb[j], xe[j], ab[j], ae[j] = X1, X2, a1, a2
                    if scheme != RK4 or stg == 3:
                        FF[j], FE[j], FM[j] = ff, fe, fm
                        track[T_KCMIN, j] = min(track[T_KCMIN, j], raw)
                        # an accepted state: a new largest deformation moves the
                        # unloading line's corner
                        if xb[j] >= XM[j]:
                            XM[j], SM[j] = xb[j], fl
                        d = xe[j] - links[j, L_GAP]
                        if d >= DM[j]:
                            DM[j], EM[j] = d, fle
        t = i * dt
        for b in range(2):
            w = wts[b, i]
            if w == 0.0:
                continue
            xs = xb if b == 0 else xe
            vs = vb if b == 0 else ve
            as_ = ab if b == 0 else ae
            for j in range(ns):
                da = ref[b, 2, i] - as_[j]
                terms[b, 0, j] += w * abs(da)
                if nterm == 4:
                    dx = ref[b, 0, i] - xs[j]
                    dv = ref[b, 1, i] - vs[j]
                    terms[b, 1, j] += w * dx * dx
                    terms[b, 2, j] += w * dv * dv
                    terms[b, 3, j] += w * da * da
        for j in range(ns):
            x = xb[j]
            f = FF[j]
            FPK[j] = max(FPK[j], abs(f))
            if x > XR[j]:
                XR[j] = x
                SINCE[j] = 0.0
                FOUND[j] = 0.0
            else:
                SINCE[j] += 1.0
            if FOUND[j] == 0.0 and f <= UNLOADED * max(FPK[j], 1e-300):
                val = x
                if SINCE[j] >= 2.0:
                    dfp = SF1[j] - SF2[j]
                    xc = SX1[j] - SF1[j] * (SX1[j] - SX2[j]) / dfp if dfp != 0.0 else np.nan
                    if np.isfinite(xc):
                        val = min(max(xc, min(SX1[j], x)), max(SX1[j], x))
                track[T_SET, j] = val
                FOUND[j] = 1.0
            SX2[j], SF2[j] = SX1[j], SF1[j]
            SX1[j], SF1[j] = x, f
            track[T_XMAX, j] = max(track[T_XMAX, j], xb[j])
            track[T_RELMAX, j] = max(track[T_RELMAX, j], abs(xe[j] - xb[j]))
            if FE[j] != 0.0 and track[T_STRIKE, j] == np.inf:
                track[T_STRIKE, j] = t
        if store or i == n - 1:
            r = i if store else 0
            for j in range(ns):
                out[O_XB, r, j] = xb[j]
                out[O_VB, r, j] = vb[j]
                out[O_AB, r, j] = ab[j]
                out[O_FF, r, j] = FF[j]
                out[O_XE, r, j] = xe[j]
                out[O_VE, r, j] = ve[j]
                out[O_AE, r, j] = ae[j]
                out[O_FE, r, j] = FE[j]
                out[O_FM, r, j] = FM[j]
    for j in range(ns):
        track[T_FMAX, j] = SM[j]
        track[T_EDMAX, j] = DM[j]
        track[T_EFMAX, j] = EM[j]
        if FOUND[j] == 0.0:
            track[T_SET, j] = xb[j]


def run_body_engine(front, links, body, ref, wts, *, scheme: int, gate: float, floor: float,
                    dt: float, n: int, store: bool, nterm: int = 4, plastic: bool = False):
    """Call :func:`be_kernel` with fresh outputs; ``front`` is the front structure's
    :class:`~crashlpm.models.elements.ElementCoefficients`, ``links`` ``(n_sets, 7)``
    (columns ``L_*``; the unloading columns are read only when ``plastic``)."""
    coef = pack_elements(front, front)
    r = coef.shape[1] // 2
    coef = np.ascontiguousarray(coef[:, :r])
    ns = coef.shape[0]
    out = np.zeros((9, n if store else 1, ns))
    terms = np.zeros((2, 4, ns))
    track = np.zeros((8, ns))
    c = np.ascontiguousarray
    be_kernel(coef, c(links, dtype=np.float64), c(body, dtype=np.float64),
              c(ref, dtype=np.float64), c(wts, dtype=np.float64),
              np.array([gate, floor, dt], dtype=np.float64),
              np.array([scheme, n, int(bool(store)), nterm, (r - 10) // 4, int(bool(plastic))],
                       dtype=np.int64),
              out, terms, track)
    return out, terms, track
