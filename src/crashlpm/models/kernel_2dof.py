"""Compiled kernel of the two-mass chain models (numba).

Body 1 (vehicle or chassis, mass ``m1``) meets the barrier through element
1; body 2 (occupant or passenger compartment, ``m2``) is tied to body 1 by
element 2 acting on the relative displacement ``s = x2 - x1``::

    m1 x1'' = -F1 + F2        F1 = k1(x1) x1 + c1(v1) v1      (x1 >= gate1)
    m2 x2'' = -F2             F2 = k2(d) d + c2(s') s'        (s >= slack)
                              d = s - shift

A restraint that engages after its slack with the offset rule (``shift =
slack``) and a belt that only pulls has its damper force limited to its spring force,
``|c2(s') s'| <= k2(d) d``: the force is continuous at engagement (zero when
the slack is taken up) and grows in with the stretch, like contact damping
proportional to the deformation (Hunt and Crossley 1975), instead of
stepping to ``c2 s'`` within one sample. Once the belt is loaded (``k2 d >=
|c2 s'|``) it is the Kelvin element.

``slack``/``shift`` (per set, ``body`` rows 6 and 7) give the restraint
slack of Munyazikwiye, Karimi and Robbersmyr 2017 Eq 5 (``shift = slack``:
the belt stretches by ``s - slack`` once the slack is taken up; ``shift =
0``: the paper's printed form ``k2 s``); ``slack = -inf`` makes a permanent
link (double spring-mass-damper, Mnyazikwiye, Karimi and Robbersmyr 2013). ``floor1``/``floor2``
keep the forces from pulling (0) or not (-inf).

Unloading of element 1 (``plastic``), the rule of the one-mass kernel
(:mod:`crashlpm.models.kernel_sdof`) so that a vehicle element alone
gives the same permanent set in either kernel: 0 elastic (the spring
unloads along its loading curve); 1 elasto-plastic, secant-form spring
``k(x) x``, unloading stiffness ``ku = r Fm / xm`` with ``r`` in ``body``
row 3; 2 elasto-plastic, the stiffness line read as a tabulated crush
force ``Fs(x)`` times the Cowper-Symonds factor ``1 + (v/C)^(1/p)`` while
loading, ``ku`` (N/m) in row 3, ``1/C`` and ``1/p`` in rows 4, 5. Below
the largest crush ``(xm, Fm)`` the spring force is ``max(0, Fm + ku (x -
xm))``; ``track`` row 3 holds ``Fm``. The running maximum moves only at
accepted states (not at RK4's inner stages).

Same conventions as :mod:`crashlpm.models.kernel_sdof`: the inputs packed
into a parameter matrix (rows ``B_*``, then the two elements) and a settings
vector (entries ``C_*``), one signature, float64, C-contiguous, cached. Not
public.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .kernel_sdof import EULER, FASTMATH, VERLET

#: rows of ``track``: max x1, min raw k/c, max s, element 1 force at max x1
T_XMAX, T_KCMIN, T_SMAX, T_FMAX = 0, 1, 2, 3

#: body rows at the top of the parameter matrix ``par`` (then the two elements)
B_MINV1, B_MINV2, B_V0, B_UNLOAD, B_RINV, B_PINV, B_SLACK, B_SHIFT = range(8)
B_ROWS = 8

#: entries of the settings vector ``cfg`` (float64; the integers are exact)
(C_SCHEME, C_NTERM, C_GATE1, C_FLOOR1, C_FLOOR2, C_PLASTIC, C_DT, C_N, C_STORE, C_HINGES1,
 C_HINGES2) = range(11)
N_SETTINGS = 11


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _lines2(X, V, lin, hk, hb, hc, hw, K, C, XC, VC):
    ns = X.shape[0]
    for j in range(ns):
        xx = X[j]
        vv = V[j]
        xc = min(max(xx, lin[3, j]), lin[4, j])
        vc = min(max(vv, lin[8, j]), lin[9, j])
        XC[j] = xc
        VC[j] = vc
        K[j] = lin[0, j] + lin[1, j] * xc + lin[2, j] * xx * xx
        C[j] = lin[5, j] + lin[6, j] * vc + lin[7, j] * vv * vv
    for q in range(hk.shape[0]):
        for j in range(ns):
            K[j] += hk[q, j] * max(XC[j] - hb[q, j], 0.0)
            C[j] += hc[q, j] * max(VC[j] - hw[q, j], 0.0)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _accel(X1, V1, X2, V2, A1, A2, F1, F2, lin, hk, hb, hc, hw, lin2, hk2, hb2, hc2,
           hw2, body, track, sc, gate1, floor1, floor2, plastic, upd):
    ns = X1.shape[0]
    K, C, XC, VC, S, SD = sc[0], sc[1], sc[2], sc[3], sc[4], sc[5]
    _lines2(X1, V1, lin, hk, hb, hc, hw, K, C, XC, VC)
    for j in range(ns):
        xx = X1[j]
        k = K[j]
        c = C[j]
        inside = xx >= gate1
        track[1, j] = min(track[1, j], min(k, c) if inside else np.inf)
        if plastic == 0:
            fs = max(k, 0.0) * xx
        else:
            fl = max(k, 0.0) * (xx if plastic == 1 else 1.0)
            xm = track[0, j]
            fm = track[3, j]
            if upd and xx >= xm:
                xm = xx
                fm = fl
                track[0, j] = xm
                track[3, j] = fm
            if xx >= xm:
                vr = max(V1[j], 0.0) * body[4, j]
                fs = fl * (1.0 + vr ** body[5, j]) if plastic == 2 else fl
                if plastic == 2:   # a tabulated force: the rate law on the loading curve
                    c = max(c, 0.0) * (V1[j] > 0.0)
            else:
                ku = body[3, j] * fm / max(xm, 1e-300) if plastic == 1 else body[3, j]
                fs = max(fm + ku * (xx - xm), 0.0)
                c = 0.0 if plastic == 2 else c
        f = fs + max(c, 0.0) * V1[j]
        F1[j] = max(f, floor1) if inside else 0.0
        s = X2[j] - xx
        S[j] = s - body[7, j]
        SD[j] = V2[j] - V1[j]
    _lines2(S, SD, lin2, hk2, hb2, hc2, hw2, K, C, XC, VC)
    for j in range(ns):
        d = S[j]
        k = K[j]
        c = C[j]
        engaged = d + body[7, j] >= body[6, j]
        track[1, j] = min(track[1, j], min(k, c) if engaged else np.inf)
        fs = max(k, 0.0) * d
        fd = max(c, 0.0) * SD[j]
        # a restraint that engages after its slack (shift == slack): the damper's force
        # grows in with the stretch, limited to the spring's, so the force starts from 0
        lim = (body[7, j] == body[6, j]) & (body[6, j] > -np.inf) & (floor2 > -np.inf)
        fd = min(max(fd, -fs), fs) if lim else fd
        f = fs + fd
        f2 = max(f, floor2) if engaged else 0.0
        F2[j] = f2
        A1[j] = (f2 - F1[j]) * body[0, j]
        A2[j] = -f2 * body[1, j]


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _record2(i, n, nterm, x1, v1, a1, f1, x2, v2, a2, f2, ref, wts, terms, track, store,
             out):
    ns = x1.shape[0]
    for b in range(ref.shape[0]):
        w = wts[b, i]
        if w != 0.0:
            xr = ref[b, 0, i]
            vr = ref[b, 1, i]
            ar = ref[b, 2, i]
            wq = w if nterm == 4 else 0.0
            xs = x1 if b == 0 else x2
            vs = v1 if b == 0 else v2
            as_ = a1 if b == 0 else a2
            for j in range(ns):
                da = ar - as_[j]
                dx = xr - xs[j]
                dv = vr - vs[j]
                terms[b, 0, j] += w * abs(da)
                terms[b, 1, j] += wq * dx * dx
                terms[b, 2, j] += wq * dv * dv
                terms[b, 3, j] += wq * da * da
    for j in range(ns):
        track[0, j] = max(track[0, j], x1[j])
        track[2, j] = max(track[2, j], x2[j] - x1[j])
    if store or i == n - 1:
        r = i if store else 0
        for j in range(ns):
            out[0, r, j] = x1[j]
            out[1, r, j] = v1[j]
            out[2, r, j] = a1[j]
            out[3, r, j] = f1[j]
        for j in range(ns):
            out[4, r, j] = x2[j]
            out[5, r, j] = v2[j]
            out[6, r, j] = a2[j]
            out[7, r, j] = f2[j]


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def chain_kernel(par, cfg, ref, wts, out, terms, track):
    """Advance a population of two-mass chains over ``n`` samples.

    ``par`` (n_rows, n_sets), rows ``B_*`` then the two elements: the
    ``body`` rows ``1/m1``, ``1/m2`` (1/kg), initial speed of both (m/s),
    element 1's unloading stiffness (ratio or N/m), ``1/C`` (s/m) and
    ``1/p`` (see the module docstring; unused with ``plastic == 0``),
    ``slack`` and ``shift`` (m) of element 2; then element 1's ten line
    rows and four blocks of ``C_HINGES1`` hinge rows (``hk``, ``hb``,
    ``hc``, ``hw``), then element 2's the same way with ``C_HINGES2``
    (:func:`pack_chain` builds it). ``cfg`` (N_SETTINGS,) float64 holds the
    settings ``C_*``. ``ref`` (2, 3, n) and ``wts`` (2, n) as in the one-mass
    kernel; ``out`` (8, n or 1, n_sets): x1, v1, a1, F1, x2, v2, a2, F2;
    ``terms`` (2, 4, n_sets); ``track`` (4, n_sets), rows ``T_*``. Schemes as
    in the one-mass kernel; ``nterm`` 1 keeps only the sums of absolute
    acceleration errors.
    """
    scheme = int(cfg[C_SCHEME])
    nterm = int(cfg[C_NTERM])
    gate1 = cfg[C_GATE1]
    floor1 = cfg[C_FLOOR1]
    floor2 = cfg[C_FLOOR2]
    plastic = int(cfg[C_PLASTIC])
    dt = cfg[C_DT]
    n = int(cfg[C_N])
    store = int(cfg[C_STORE])
    nh1 = int(cfg[C_HINGES1])
    nh2 = int(cfg[C_HINGES2])
    body = par[:B_ROWS]
    o = B_ROWS
    lin = par[o:o + 10]
    o += 10
    hk, hb = par[o:o + nh1], par[o + nh1:o + 2 * nh1]
    hc, hw = par[o + 2 * nh1:o + 3 * nh1], par[o + 3 * nh1:o + 4 * nh1]
    o += 4 * nh1
    lin2 = par[o:o + 10]
    o += 10
    hk2, hb2 = par[o:o + nh2], par[o + nh2:o + 2 * nh2]
    hc2, hw2 = par[o + 2 * nh2:o + 3 * nh2], par[o + 3 * nh2:o + 4 * nh2]
    ns = lin.shape[1]
    st = np.empty((8, ns))
    x1, v1, a1, f1, x2, v2, a2, f2 = st[0], st[1], st[2], st[3], st[4], st[5], st[6], st[7]
    for j in range(ns):
        x1[j] = 0.0
        x2[j] = 0.0
        v1[j] = body[2, j]
        v2[j] = body[2, j]
    # typed int64, not literal constants: each helper then compiles once
    accept, stage_only, first = np.int64(1), np.int64(0), np.int64(0)
    sc = np.empty((6, ns))
    w = np.empty((12, ns))
    X1, V1, X2, V2 = w[0], w[1], w[2], w[3]
    B1, B2 = w[4], w[5]
    _accel(x1, v1, x2, v2, a1, a2, f1, f2, lin, hk, hb, hc, hw, lin2, hk2, hb2, hc2,
           hw2, body, track, sc, gate1, floor1, floor2, plastic, accept)
    _record2(first, n, nterm, x1, v1, a1, f1, x2, v2, a2, f2, ref, wts, terms, track, store, out)
    h = 0.5 * dt * dt
    hd = 0.5 * dt
    s6 = dt / 6.0
    for i in range(1, n):
        if scheme == EULER:
            for j in range(ns):
                x1[j], v1[j] = x1[j] + v1[j] * dt, v1[j] + a1[j] * dt
                x2[j], v2[j] = x2[j] + v2[j] * dt, v2[j] + a2[j] * dt
            _accel(x1, v1, x2, v2, a1, a2, f1, f2, lin, hk, hb, hc, hw, lin2, hk2, hb2,
                   hc2, hw2, body, track, sc, gate1, floor1, floor2, plastic, accept)
        elif scheme == VERLET:
            for j in range(ns):
                X1[j] = x1[j] + v1[j] * dt + h * a1[j]
                V1[j] = v1[j] + a1[j] * dt
                X2[j] = x2[j] + v2[j] * dt + h * a2[j]
                V2[j] = v2[j] + a2[j] * dt
                B1[j] = a1[j]
                B2[j] = a2[j]
            _accel(X1, V1, X2, V2, a1, a2, f1, f2, lin, hk, hb, hc, hw, lin2, hk2, hb2,
                   hc2, hw2, body, track, sc, gate1, floor1, floor2, plastic, accept)
            for j in range(ns):
                v1[j] = v1[j] + hd * (B1[j] + a1[j])
                v2[j] = v2[j] + hd * (B2[j] + a2[j])
                x1[j] = X1[j]
                x2[j] = X2[j]
        else:
            # k1 = (v, a) at the accepted state; w rows 4..11 hold the sums
            S1x, S1v, S2x, S2v = w[4], w[5], w[6], w[7]
            for j in range(ns):
                S1x[j] = v1[j]
                S1v[j] = a1[j]
                S2x[j] = v2[j]
                S2v[j] = a2[j]
            for stage in range(3):
                cst = hd if stage < 2 else dt
                wgt = 2.0 if stage < 2 else 1.0
                if stage == 0:
                    for j in range(ns):
                        X1[j] = x1[j] + cst * v1[j]
                        V1[j] = v1[j] + cst * a1[j]
                        X2[j] = x2[j] + cst * v2[j]
                        V2[j] = v2[j] + cst * a2[j]
                else:
                    for j in range(ns):
                        X1[j] = x1[j] + cst * V1[j]
                        X2[j] = x2[j] + cst * V2[j]
                        V1[j] = v1[j] + cst * w[8, j]
                        V2[j] = v2[j] + cst * w[9, j]
                _accel(X1, V1, X2, V2, w[8], w[9], w[10], w[11], lin, hk, hb, hc, hw,
                       lin2, hk2, hb2, hc2, hw2, body, track, sc, gate1, floor1, floor2,
                       plastic, stage_only)
                for j in range(ns):
                    S1x[j] += wgt * V1[j]
                    S1v[j] += wgt * w[8, j]
                    S2x[j] += wgt * V2[j]
                    S2v[j] += wgt * w[9, j]
            for j in range(ns):
                x1[j] = x1[j] + s6 * S1x[j]
                v1[j] = v1[j] + s6 * S1v[j]
                x2[j] = x2[j] + s6 * S2x[j]
                v2[j] = v2[j] + s6 * S2v[j]
            _accel(x1, v1, x2, v2, a1, a2, f1, f2, lin, hk, hb, hc, hw, lin2, hk2, hb2,
                   hc2, hw2, body, track, sc, gate1, floor1, floor2, plastic, accept)
        _record2(i, n, nterm, x1, v1, a1, f1, x2, v2, a2, f2, ref, wts, terms, track, store, out)


def _block(e) -> np.ndarray:
    """An element's rows in ``par``: its ten line rows, then ``hk, hb, hc, hw``."""
    return np.vstack([e.lin, e.hk, e.hb, e.hc, e.hw])


def pack_chain(e1, e2, body, *, scheme: int, nterm: int, gate1: float, floor1: float,
               floor2: float, plastic: int, dt: float, n: int, store: int):
    """``(par, cfg)`` of :func:`chain_kernel` from the two elements'
    coefficients (:class:`~crashlpm.models.elements.ElementCoefficients`) and
    the ``body`` rows ``B_*``."""
    if body.shape[0] != B_ROWS:
        raise ValueError(f"chain kernel: {B_ROWS} body rows expected, got {body.shape[0]}")
    par = np.ascontiguousarray(np.vstack([body, _block(e1), _block(e2)]), dtype=np.float64)
    cfg = np.zeros(N_SETTINGS)
    cfg[C_SCHEME], cfg[C_NTERM], cfg[C_PLASTIC] = scheme, nterm, plastic
    cfg[C_GATE1], cfg[C_FLOOR1], cfg[C_FLOOR2], cfg[C_DT] = gate1, floor1, floor2, dt
    cfg[C_N], cfg[C_STORE] = n, store
    cfg[C_HINGES1], cfg[C_HINGES2] = e1.hk.shape[0], e2.hk.shape[0]
    return par, cfg
