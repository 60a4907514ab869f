"""Compiled kernel of the one-degree-of-freedom models (numba).

One call advances a whole population ``(n_sets,)`` over ``n`` samples. The
population is the innermost loop of every pass, in structure-of-arrays
layout, so that each pass compiles to SIMD code. Piecewise lines are
evaluated branch-free as a line plus hinges, ``k1 + s1 x + sum_q d_q
max(x - x_q, 0)``, with slopes precomputed once per set.

Two paths share the kernel:

* the fused path (``fast=1``): elastic Kelvin element, at most two hinges
  per line, linear extrapolation, Euler or Verlet. One pass per step does
  prediction, force and update; a second pass adds the objective terms.
  This is Munyazikwiye et al.'s model as calibration runs it.
* the generic path: any number of hinges (one pass each), the ``hold``
  clamp, cubic terms, plastic unloading, a tabulated force-crush curve
  (``plastic == 2``: the front-structure model) and RK4.

The two-vehicle model's kernel (two elements in series) is
:mod:`crashlpm.models.kernel_twovehicle`.

Plastic unloading is elasto-plastic: below the largest crush reached
``(xm, Fm)`` the spring force is ``max(0, Fm + ku (x - xm))``, the line of
the structure's own unloading stiffness ``ku`` to the permanent set
``xm - Fm / ku``; it reloads along the same line back to ``(xm, Fm)`` and
then follows the loading curve. A tabulated force may unload along a
curve instead (``plastic`` 3 and 4), of stiffness ``ku`` at ``(xm, Fm)``
and a shape ``q >= 1`` that moves the permanent set to ``xp = xm - q Fm /
ku``: the power law ``F = Fm s^q``, ``s = (x - xp) / (xm - xp)`` (3), or
the line down to the force ``b Fm`` and from there a line to ``(xp, 0)``
(4, ``b`` the tail fraction of ``par``); ``q = 1`` is the line, computed
as the line. A tabulated force's rate law (the factor and the viscous
term) acts on the loading curve only; the secant form's damper acts
throughout.

Each pass writes at most five arrays: with more, LLVM cannot prove the
arrays distinct with few runtime checks and does not vectorise the loop.

The inputs are packed into a few named arrays (a parameter matrix ``par``
with rows ``P_*``, a settings vector ``cfg`` with entries ``S_*``, the
reference pulse and its weights) and three outputs: everything is float64
and C-contiguous, so the kernel has one signature, compiled once and cached
(``cache=True``); :func:`pack_sdof` builds ``par`` and ``cfg``.
Fast-math is limited to contraction, reassociation, reciprocals and signed
zeros; NaN and inf keep IEEE semantics so that a run that blows up is seen
(and flagged) rather than optimised away.

Not public: use :class:`crashlpm.models.base.Model`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: fast-math flags that keep NaN/inf semantics
FASTMATH = {"nsz", "contract", "arcp", "reassoc"}

#: scheme codes
EULER, VERLET, RK4 = 0, 1, 2

#: rows of ``track``: max crush, min raw k/c, force at max crush
T_XMAX, T_KCMIN, T_FMAX = 0, 1, 2

#: rows of the parameter matrix ``par`` (n_rows, n_sets): the body first
#: (``1/m``, initial speed, unloading stiffness, ``1/C``, ``1/p``, unloading shape
#: ``q`` and tail fraction ``b``) ...
P_MINV, P_V0, P_UNLOAD, P_RINV, P_PINV, P_SHAPE, P_TAIL = 0, 1, 2, 3, 4, 5, 6
#: ... then the element's ten line rows (``ElementCoefficients.lin``: ``k0 k1
#: k2 xlo xhi c0 c1 c2 vlo vhi``) ...
P_LIN = 7
#: ... then its hinges, four blocks of ``S_HINGES`` rows: ``hk``, ``hb``, ``hc``, ``hw``
P_HINGE = 17

#: entries of the settings vector ``cfg`` (float64; the integers are exact)
S_SCHEME, S_PLASTIC, S_FAST, S_NTERM, S_GATE, S_FLOOR, S_DT, S_N, S_STORE, S_HINGES = range(10)
N_SETTINGS = 10


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def sdof_kernel(par, cfg, ref, wts, out, terms, track):
    """Advance a population over ``n`` samples of step ``dt``.

    Parameters
    ----------
    par : (P_HINGE + 4 n_hinges, n_sets) float64
        Per set, rows ``P_*``: the body (``1/m``, 1/kg; initial speed,
        m/s; unloading stiffness: the ratio to the secant stiffness at the
        largest crush with ``plastic == 1``, the stiffness itself in N/m
        with ``plastic >= 2``; ``1/C``, s/m, and ``1/p`` of the rate factor
        ``1 + (v/C)^(1/p)``, read with ``plastic >= 2`` only; the unloading
        shape ``q`` and tail fraction ``b``, read with ``plastic`` 3 and 4),
        then the
        barrier element's coefficients
        (:class:`~crashlpm.models.elements.ElementCoefficients`: ``lin``,
        then ``hk``, ``hb``, ``hc``, ``hw``). The fused path needs exactly
        two hinges (pad with zero slope at +inf).
    cfg : (N_SETTINGS,) float64
        Entries ``S_*``:
        ``S_SCHEME`` 0 explicit Euler (Munyazikwiye et al. 2018, Eqs. 3-4),
        1 velocity Verlet, 2 RK4;
        ``S_PLASTIC`` unloading (0 elastic; 1 plastic, the secant-form
        spring ``k(x) x``; 2 plastic, the stiffness line read as a tabulated
        force ``F(x)`` times the rate factor while loading; 3 and 4 the same
        with the power-law and the two-line unloading curve);
        ``S_FAST`` 1: use the fused path;
        ``S_NTERM`` 1: only ``sum w|da|`` of the first body (Munyazikwiye
        et al. 2018, Eq. 7), 4: all terms;
        ``S_GATE``, ``S_FLOOR`` contact while ``x >= gate``, force kept
        ``>= floor`` (0, 0: compression only; -inf, -inf: Munyazikwiye et
        al.'s bilateral element);
        ``S_DT`` step, s; ``S_N`` samples (``n - 1`` steps);
        ``S_STORE`` 1: write the response to ``out``; ``S_HINGES`` hinge
        rows per block of ``par``.
    ref : (n_bodies, 3, n)
        Reference displacement, velocity, acceleration per body.
    wts : (n_bodies, n)
        Objective weights per sample (0 outside the window).
    out, terms, track : float64 arrays, written in place
        ``out`` (5, n, n_sets): x, v, a, F, 0, or with ``store == 0``
        (5, 1, n_sets): the last state; ``terms`` (n_bodies, 4, n_sets):
        sum w|da|, sum w dx^2, sum w dv^2, sum w da^2 (its first axis is the
        number of bodies); ``track`` rows ``T_*``.
    """
    scheme = int(cfg[S_SCHEME])
    plastic = int(cfg[S_PLASTIC])
    fast = int(cfg[S_FAST])
    nterm = int(cfg[S_NTERM])
    gate = cfg[S_GATE]
    floor = cfg[S_FLOOR]
    dt = cfg[S_DT]
    n = int(cfg[S_N])
    store = int(cfg[S_STORE])
    nh = int(cfg[S_HINGES])
    nbody = terms.shape[0]
    hk0 = P_HINGE
    hb0 = P_HINGE + nh
    hc0 = P_HINGE + 2 * nh
    hw0 = P_HINGE + 3 * nh
    ns = par.shape[1]
    x = np.zeros(ns)
    v = par[P_V0].copy()
    a = np.zeros(ns)
    m_inv = par[P_MINV]
    ratio = par[P_UNLOAD]
    # tabulated force (plastic == 2): 1/C (s/m) and 1/p of the rate factor
    rinv = par[P_RINV]
    pinv = par[P_PINV]
    shape = par[P_SHAPE]
    tail = par[P_TAIL]
    sc = np.empty((22, ns))
    XS, VS, F, XC, VC = sc[0], sc[1], sc[2], sc[3], sc[4]
    K0, C0 = sc[5], sc[6]
    V2, A2, V3, A3, V4 = sc[13], sc[14], sc[15], sc[16], sc[17]
    A4 = np.empty(ns)
    xmax = track[0]
    kcmin = track[1]
    fmax = track[2]
    k0 = par[P_LIN]
    k1 = par[P_LIN + 1]
    c0 = par[P_LIN + 5]
    c1 = par[P_LIN + 6]
    ta0 = terms[0, 0]
    wts0 = wts[0]
    aref0 = ref[0, 2]
    if fast:
        hka, hkb, hba, hbb = par[hk0], par[hk0 + 1], par[hb0], par[hb0 + 1]
        hca, hcb, hwa, hwb = par[hc0], par[hc0 + 1], par[hw0], par[hw0 + 1]
    else:
        hka, hkb, hba, hbb = k0, k0, k0, k0
        hca, hcb, hwa, hwb = k0, k0, k0, k0
    h = 0.5 * dt * dt
    hd = 0.5 * dt
    s6 = dt / 6.0
    nst = 4 if scheme == RK4 else 1
    # sample 0 is evaluated by the generic force code (one stage, state as is)
    for i in range(n):
        if fast and i > 0:
            w0 = wts0[i]
            ar0 = aref0[i]
            if scheme == VERLET:
                for j in range(ns):
                    xj = x[j]
                    vj = v[j]
                    aj = a[j]
                    xx = xj + vj * dt + h * aj
                    vv = vj + aj * dt
                    k = (k0[j] + k1[j] * xx + hka[j] * max(xx - hba[j], 0.0)
                         + hkb[j] * max(xx - hbb[j], 0.0))
                    c = (c0[j] + c1[j] * vv + hca[j] * max(vv - hwa[j], 0.0)
                         + hcb[j] * max(vv - hwb[j], 0.0))
                    inside = xx >= gate
                    kcmin[j] = min(kcmin[j], min(k, c) if inside else np.inf)
                    f = max(k, 0.0) * xx + max(c, 0.0) * vv
                    f = max(f, floor) if inside else 0.0
                    an = -f * m_inv[j]
                    v[j] = vj + hd * (aj + an)
                    x[j] = xx
                    a[j] = an
                    xmax[j] = max(xmax[j], xx)
                    ta0[j] += w0 * abs(ar0 - an)
            else:
                for j in range(ns):
                    xx = x[j] + v[j] * dt
                    vv = v[j] + a[j] * dt
                    k = (k0[j] + k1[j] * xx + hka[j] * max(xx - hba[j], 0.0)
                         + hkb[j] * max(xx - hbb[j], 0.0))
                    c = (c0[j] + c1[j] * vv + hca[j] * max(vv - hwa[j], 0.0)
                         + hcb[j] * max(vv - hwb[j], 0.0))
                    inside = xx >= gate
                    kcmin[j] = min(kcmin[j], min(k, c) if inside else np.inf)
                    f = max(k, 0.0) * xx + max(c, 0.0) * vv
                    f = max(f, floor) if inside else 0.0
                    an = -f * m_inv[j]
                    v[j] = vv
                    x[j] = xx
                    a[j] = an
                    xmax[j] = max(xmax[j], xx)
                    ta0[j] += w0 * abs(ar0 - an)
            if store:
                for j in range(ns):
                    F[j] = -a[j] / m_inv[j]
        else:
            for st in range(nst if i > 0 else 1):
                upd = i == 0 or scheme != RK4 or st == 3
                # -- stage state (XS, VS) ------------------------------------------
                if i == 0:
                    for j in range(ns):
                        XS[j] = x[j]
                        VS[j] = v[j]
                elif scheme == EULER:
                    for j in range(ns):
                        XS[j] = x[j] + v[j] * dt
                        VS[j] = v[j] + a[j] * dt
                elif scheme == VERLET:
                    for j in range(ns):
                        XS[j] = x[j] + v[j] * dt + h * a[j]
                        VS[j] = v[j] + a[j] * dt
                elif st == 0:
                    for j in range(ns):
                        XS[j] = x[j] + hd * v[j]
                        VS[j] = v[j] + hd * a[j]
                elif st == 1:
                    for j in range(ns):
                        XS[j] = x[j] + hd * V2[j]
                        VS[j] = v[j] + hd * A2[j]
                elif st == 2:
                    for j in range(ns):
                        XS[j] = x[j] + dt * V3[j]
                        VS[j] = v[j] + dt * A3[j]
                else:
                    for j in range(ns):
                        XS[j] = x[j] + s6 * (v[j] + 2.0 * V2[j] + 2.0 * V3[j] + V4[j])
                        VS[j] = v[j] + s6 * (a[j] + 2.0 * A2[j] + 2.0 * A3[j] + A4[j])
                # -- raw k and c of the element ---------------------------------------
                la, lb, lc = par[P_LIN], par[P_LIN + 1], par[P_LIN + 2]
                llo, lhi = par[P_LIN + 3], par[P_LIN + 4]
                ma, mb, mc = par[P_LIN + 5], par[P_LIN + 6], par[P_LIN + 7]
                mlo, mhi = par[P_LIN + 8], par[P_LIN + 9]
                for j in range(ns):
                    xc = min(max(XS[j], llo[j]), lhi[j])
                    XC[j] = xc
                    K0[j] = la[j] + lb[j] * xc + lc[j] * XS[j] * XS[j]
                for j in range(ns):
                    vc = min(max(VS[j], mlo[j]), mhi[j])
                    VC[j] = vc
                    C0[j] = ma[j] + mb[j] * vc + mc[j] * VS[j] * VS[j]
                for q in range(nh):
                    hkq, hbq, hcq, hwq = par[hk0 + q], par[hb0 + q], par[hc0 + q], par[hw0 + q]
                    for j in range(ns):
                        K0[j] += hkq[j] * max(XC[j] - hbq[j], 0.0)
                        C0[j] += hcq[j] * max(VC[j] - hwq[j], 0.0)
                # -- force -----------------------------------------------------------
                if plastic == 0:
                    for j in range(ns):
                        xx = XS[j]
                        k = K0[j]
                        c = C0[j]
                        inside = xx >= gate
                        kcmin[j] = min(kcmin[j], min(k, c) if inside else np.inf)
                        f = max(k, 0.0) * xx + max(c, 0.0) * VS[j]
                        F[j] = max(f, floor) if inside else 0.0
                else:
                    for j in range(ns):
                        xx = XS[j]
                        k = K0[j]
                        c = C0[j]
                        inside = xx >= gate
                        kcmin[j] = min(kcmin[j], min(k, c) if inside else np.inf)
                        fl = max(k, 0.0) * (xx if plastic == 1 else 1.0)
                        xm = xmax[j]
                        fm = fmax[j]
                        if upd and xx >= xm:
                            xm = xx
                            fm = fl
                        xmax[j] = xm
                        fmax[j] = fm
                        # below the largest crush: the line of slope ku through
                        # (xm, Fm), never the loading curve (elasto-plastic)
                        ku = ratio[j] * fm / max(xm, 1e-300) if plastic == 1 else ratio[j]
                        # the viscous term: everywhere for the secant form (1); for a
                        # tabulated force (>= 2), with the rate factor, on the loading
                        # curve only (the unloading curve is rate-free)
                        vd = VS[j] if plastic == 1 else (max(VS[j], 0.0) if xx >= xm else 0.0)
                        if xx >= xm:
                            vr = max(VS[j], 0.0) * rinv[j]
                            fs = fl * (1.0 + vr ** pinv[j]) if plastic >= 2 else fl
                        elif plastic <= 2 or shape[j] == 1.0:
                            fs = max(fm + ku * (xx - xm), 0.0)
                        elif plastic == 3:
                            # Fm s^q, s = (x - xp) / (xm - xp), xm - xp = q Fm / ku
                            q = shape[j]
                            s = max(1.0 + ku * (xx - xm) / (q * max(fm, 1e-300)), 0.0)
                            fs = fm * s ** q
                        else:
                            # the line down to b Fm, then the tail line to (xp, 0):
                            # stiffness b ku / (q - 1 + b), xm - xp = q Fm / ku
                            q = shape[j]
                            b = tail[j]
                            dx = xx - xm
                            fs = max(fm + ku * dx, b * (ku * dx + q * fm) / (q - 1.0 + b), 0.0)
                        f = fs + max(c, 0.0) * vd
                        F[j] = max(f, floor) if inside else 0.0
                # -- update ----------------------------------------------------------
                if i == 0 or scheme == EULER or (scheme == RK4 and st == 3):
                    for j in range(ns):
                        x[j] = XS[j]
                        v[j] = VS[j]
                        a[j] = -F[j] * m_inv[j]
                elif scheme == VERLET:
                    for j in range(ns):
                        an = -F[j] * m_inv[j]
                        v[j] = v[j] + hd * (a[j] + an)
                        x[j] = XS[j]
                        a[j] = an
                elif st == 0:
                    for j in range(ns):
                        V2[j] = VS[j]
                        A2[j] = -F[j] * m_inv[j]
                elif st == 1:
                    for j in range(ns):
                        V3[j] = VS[j]
                        A3[j] = -F[j] * m_inv[j]
                else:
                    for j in range(ns):
                        V4[j] = VS[j]
                        A4[j] = -F[j] * m_inv[j]
        # -- objective terms, running maximum, stored response ----------------------
        # (the fused path has added sum w|da| of body 0 and the maximum already)
        fused = fast and i > 0
        for b in range(nbody if (nterm == 4 or not fused) else 0):
            w = wts[b, i]
            if w == 0.0:
                continue
            xr = ref[b, 0, i]
            vr = ref[b, 1, i]
            ar = ref[b, 2, i]
            wa = 0.0 if (fused and b == 0) else w
            wq = w if nterm == 4 else 0.0
            ta, tx, tv, tq = terms[b, 0], terms[b, 1], terms[b, 2], terms[b, 3]
            for j in range(ns):
                da = ar - a[j]
                dx = xr - x[j]
                dv = vr - v[j]
                ta[j] += wa * abs(da)
                tx[j] += wq * dx * dx
                tv[j] += wq * dv * dv
                tq[j] += wq * da * da
        if not fused:
            for j in range(ns):
                xmax[j] = max(xmax[j], x[j])
        row = i if store else 0
        if store or i == n - 1:
            o0, o1, o2, o3, o4 = out[0, row], out[1, row], out[2, row], out[3, row], out[4, row]
            for j in range(ns):
                o0[j] = x[j]
                o1[j] = v[j]
                o2[j] = a[j]
            for j in range(ns):
                o3[j] = F[j]
                o4[j] = 0.0


def pack_sdof(lin, hk, hb, hc, hw, body, *, scheme: int, plastic: int, fast: int, nterm: int,
              gate: float, floor: float, dt: float, n: int, store: int,
              hinges: int | None = None):
    """``(par, cfg)`` of :func:`sdof_kernel` from an element's coefficients
    (``lin`` (10, n_sets), hinges (n_hinges, n_sets) each) and ``body`` (up to
    seven rows ``P_MINV..P_TAIL``; rows not given are zero). ``hinges`` pads
    the hinge blocks to that many rows (zero slope change at +inf adds
    nothing: the fused path takes exactly two)."""
    nh0 = hk.shape[0]
    nh = nh0 if hinges is None else max(int(hinges), nh0)
    ns = lin.shape[1]
    rows = [body]
    if body.shape[0] < P_LIN:
        rows.append(np.zeros((P_LIN - body.shape[0], ns)))
    rows.append(lin)
    pad = nh - nh0
    for k, h in enumerate((hk, hb, hc, hw)):
        rows.append(h)
        if pad:   # breakpoints of the padding rows at +inf, slope changes 0
            rows.append(np.full((pad, ns), np.inf) if k % 2 else np.zeros((pad, ns)))
    par = np.concatenate(rows)
    # in the order of the S_* entries
    cfg = np.array([scheme, plastic, fast, nterm, gate, floor, dt, n, store, nh],
                   dtype=np.float64)
    return par, cfg
