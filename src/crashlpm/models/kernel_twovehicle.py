"""Compiled kernel of the two-vehicle model: two Kelvin elements in series (numba).

The bullet's front (deformation ``ub``) and the target's (``ut``) meet at a
massless interface node. The relative motion of the cars is one mass, the
effective mass ``Me = M1 M2 / (M1 + M2)`` with closing displacement
``alpha`` (``Me alpha'' = -F``); while the fronts touch, ``ub + ut = alpha``
and both elements carry the one force ``F``::

    F = Sb(ub) + Db(ub') = St(ut) + Dt(ut'),   S(u) = k(u) u,   D(r) = c(r) r

(secant forms). Both damper forces are non-decreasing in their own rate
(:mod:`crashlpm.models.damper`), so for a given state the balance
``Sb(ub) + Db(r) = St(alpha - ub) + Dt(alpha' - r)`` is monotone in the
node's rate ``r = ub'`` and has exactly one root: the node is an ODE
``ub' = r(alpha, alpha', ub)``. It is stiff when the dampers are light
(time constant ``(gb + gt) / (kb + kt)``, ``g`` the dampers' tangents,
zero for pure springs), so each step solves it linearly implicitly, in
closed form, with the springs linearised at the node's last state and each
damper force at its last rate, ``D(r') = e + g r'`` (tangent ``g = c + c' r
>= 0``, offset ``e = D(r) - g r``)::

    dub = [h (St - Sb + et - eb) + (h kt' + gt) D] / (gb + gt + h (kb' + kt'))

(``kb'``, ``kt'`` the springs' tangents, ``D`` the change of ``alpha - ub -
ut`` over the step ``h``): one Newton step of the node's backward-Euler
equation per time step, whose denominator is positive because every
tangent is (a falling damper force made it change sign, and the step hopped
between the balance's roots). For linear elements this is the
backward-Euler step of the node (exact on the equal-time-constant solution
``ub = alpha kt / (kb + kt)``); with ``gb + gt = 0`` it is one Newton step
of the spring balance ``Sb(ub) = St(alpha - ub)`` (exact for linear
springs). The force then follows from the node's rate at the new state,
``ub' = (St - Sb + et - eb + gt alpha') / (gb + gt)``, ``F = Sb + eb + gb ub'``
(``F = Sb`` for a pure spring). At contact, with both springs unloaded,
the rate split is the balance's root by bisection.

Compression-only contact: the fronts separate when the freely recovering
fronts (each ``D(u') = -S(u)``, no force) no longer overlap, and touch again
when they do; while apart ``F = 0`` and each front recovers on its own.
Bilateral contact keeps the node closed and lets ``F`` pull.

Layout: the generic path reads each set's coefficients (both elements) as
one contiguous record, ``coef (n_sets, 2 R)``. The fused Euler/Verlet path
(elements without lower stiffness clamp or cubic term, at most two
hinges: calibration's case) reads one row per coefficient, ``lean (28, n_sets)``, and runs each
step as three passes over the population: the bullet's element, the
target's element, then the node and the state. LLVM vectorises a loop only
when it can tell its arrays apart with at most 128 run-time overlap checks
(about one per written array times every other array); one pass over
everything (28 coefficient rows, 8 states) needs over 200 and stays scalar,
while each of the three passes needs under 100 and runs four sets per
instruction. The node pass takes one division for its four denominators
(the two free-recovery steps, the node step and its rate: the reciprocal
of their product). Inputs are packed in named arrays (see
:func:`run_two_vehicle`); one signature, float64, C-contiguous,
cached. Same schemes as :mod:`crashlpm.models.kernel_sdof`. Not public.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .kernel_sdof import EULER, FASTMATH, RK4, VERLET
from .kernel_series import (
    _LEAN_ROWS,
    _damper,
    _lean2c,
    _leanable,
    _series,
    _split,
    pack_elements,
    pack_lean,
)

#: rows of ``body``: 1/Me, closing speed, gamma and own speed of the bullet, of the target
B_MINV, B_VC, B_GB, B_VB, B_GT, B_VT = range(6)
#: entries of ``fopt`` and ``iopt``
F_GATE, F_FLOOR, F_DT = range(3)
I_SCHEME, I_N, I_STORE, I_NTERM, I_HINGES, I_FUSED = range(6)
#: rows of ``out``: alpha, alpha', alpha'', F, ub, ut
O_X, O_V, O_A, O_F, O_UB, O_UT = range(6)
#: rows of ``track``: max alpha, min raw k/c in contact, max ub, max ut, max rates
#: of the bullet's and the target's dampers
T_XMAX, T_KCMIN, T_UBMAX, T_UTMAX, T_RBMAX, T_RTMAX = range(6)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def tv_kernel(coef, lean, body, ref, wts, fopt, iopt, out, terms, track):
    """Advance a population of two-vehicle impacts.

    Parameters
    ----------
    coef : (n_sets, 2 (10 + 4 H))
        Per set, the bullet's then the target's element: ``LIN_ROWS`` of
        :class:`~crashlpm.models.elements.ElementCoefficients`, then the
        ``H`` hinges of ``hk``, ``hb``, ``hc``, ``hw``.
    lean : (28, n_sets)
        The fused path's rows (elements without lower stiffness clamp or
        cubic term, two hinges, the damping line held below zero rate or
        constant): per element (bullet, target) its k line's then its c
        line's value at zero, first slope, two slope changes and two hinges,
        then the c line's and the k line's upper clamps.
        Ignored unless ``iopt[I_FUSED]``.
    body : (6, n_sets)
        Rows ``B_*``.
    ref, wts : (2, 3, n), (2, n)
        Each car's reference x, v, a in its own frame; objective weights.
    fopt : (3,)
        ``gate``, ``floor`` (contact rule), ``dt``.
    iopt : (6,)
        ``scheme``, ``n`` samples, ``store``, ``nterm`` (1: sum w|da| only),
        ``H``, ``fused`` (1: ``lean`` holds the elements, Euler or Verlet).
    out : (6, n or 1, n_sets)
        Rows ``O_*`` (written in place; the last state when ``store`` is 0).
    terms : (2, 4, n_sets), track : (6, n_sets)
        Objective sums per car and rows ``T_*``, in place.
    """
    ns = coef.shape[0]
    gate, floor, dt = fopt[F_GATE], fopt[F_FLOOR], fopt[F_DT]
    scheme, n, store, nterm, nh = iopt[0], iopt[1], iopt[2], iopt[3], iopt[4]
    fused = iopt[I_FUSED] != 0 and scheme != RK4
    minv = body[B_MINV]
    v00 = body[B_VC]
    # one allocation per state: the fused loop's stores then go to distinct objects
    # that LLVM tells apart with a few run-time checks, and it vectorises the loop
    x = np.zeros(ns)
    v = v00.copy()
    a = np.zeros(ns)
    ub = np.zeros(ns)
    ut = np.zeros(ns)
    rb = 0.5 * v00
    rt = 0.5 * v00
    kc = np.full(ns, np.inf)
    sc = np.empty((6, ns))
    V2, A2, V3, A3, V4, A4 = sc[0], sc[1], sc[2], sc[3], sc[4], sc[5]
    # sample 0: the dampers' split of the closing speed, the one root of the node's
    # balance with both springs unloaded; the contact force is then either damper's
    for j in range(ns):
        r0 = _split(coef, j, nh, v00[j])
        rb[j] = r0
        rt[j] = v00[j] - r0
        f, nb, nt, r1, r2, raw = _series(coef, j, nh, 0.0, v00[j], dt, 0.0, 0.0,
                                         rb[j], rt[j], gate, floor)
        d0, _ = _damper(coef, j, 0, nh, r0)
        f0 = max(d0, floor) if f != 0.0 or raw < np.inf else 0.0
        a[j] = -f0 * minv[j]
        kc[j] = min(kc[j], raw)
    h = 0.5 * dt * dt
    hd = 0.5 * dt
    s6 = dt / 6.0
    rdt = 1.0 / dt
    nst = 4 if scheme == RK4 else 1
    ver = 1.0 if scheme == VERLET else 0.0
    ninf = floor == -np.inf
    L0, L1, L2, L3, L4, L5 = lean[0], lean[1], lean[2], lean[3], lean[4], lean[5]
    L6, L7, L8, L9, L10, L11 = lean[6], lean[7], lean[8], lean[9], lean[10], lean[11]
    L12, L13, L14, L15, L16, L17 = lean[12], lean[13], lean[14], lean[15], lean[16], lean[17]
    L18, L19, L20, L21, L22, L23 = lean[18], lean[19], lean[20], lean[21], lean[22], lean[23]
    L24, L25, L26, L27 = lean[24], lean[25], lean[26], lean[27]
    # the fused passes' element quantities, one allocation each (distinct objects)
    PB = np.empty(ns)
    KB = np.empty(ns)
    GB = np.empty(ns)
    PT = np.empty(ns)
    KT = np.empty(ns)
    GT = np.empty(ns)
    RW = np.empty(ns)
    xmax, ubmax, utmax = track[T_XMAX], track[T_UBMAX], track[T_UTMAX]
    rbmax, rtmax = track[T_RBMAX], track[T_RTMAX]
    for i in range(n):
        if i > 0 and fused:
            # fused Euler/Verlet step in three passes over the population, each
            # few enough arrays for LLVM to vectorise it (see the module docstring)
            for j in range(ns):
                uj = ub[j]
                rj = rb[j]
                k_, dk = _lean2c(uj, L0[j], L1[j], L2[j], L3[j], L4[j], L5[j], -np.inf,
                                 L13[j])
                c_, dc = _lean2c(rj, L6[j], L7[j], L8[j], L9[j], L10[j], L11[j], 0.0,
                                 L12[j])
                cp = max(c_, 0.0)
                g = max(cp + dc * rj, 0.0) if c_ > 0.0 else 0.0
                # spring force plus the damper's offset: all the node pass needs of them
                PB[j] = max(k_, 0.0) * uj + (cp - g) * rj
                KB[j] = max((k_ + dk * uj) if k_ > 0.0 else 0.0, 0.0)
                GB[j] = g
                RW[j] = min(k_, c_)
                ubmax[j] = max(ubmax[j], uj)
                rbmax[j] = max(rbmax[j], rj)
            for j in range(ns):
                uj = ut[j]
                rj = rt[j]
                k_, dk = _lean2c(uj, L14[j], L15[j], L16[j], L17[j], L18[j], L19[j], -np.inf,
                                 L27[j])
                c_, dc = _lean2c(rj, L20[j], L21[j], L22[j], L23[j], L24[j], L25[j], 0.0,
                                 L26[j])
                cp = max(c_, 0.0)
                g = max(cp + dc * rj, 0.0) if c_ > 0.0 else 0.0
                PT[j] = max(k_, 0.0) * uj + (cp - g) * rj
                KT[j] = max((k_ + dk * uj) if k_ > 0.0 else 0.0, 0.0)
                GT[j] = g
                RW[j] = min(RW[j], min(k_, c_))
                utmax[j] = max(utmax[j], uj)
                rtmax[j] = max(rtmax[j], rj)
            for j in range(ns):
                xj = x[j]
                vj = v[j]
                aj = a[j]
                xs = xj + vj * dt + ver * h * aj
                vs = vj + aj * dt
                uj = ub[j]
                tj = ut[j]
                pbe = PB[j]
                kb = KB[j]
                pte = PT[j]
                kt = KT[j]
                gb = GB[j]
                gt = GT[j]
                db = gb + dt * kb
                dd = gt + dt * kt
                den = db + dd
                cs = gb + gt
                pb = db if db > 0.0 else 1.0
                pd = dd if dd > 0.0 else 1.0
                pn = den if den > 0.0 else 1.0
                pc = cs if cs > 0.0 else 1.0
                # one division for the four denominators
                pbd = pb * pd
                pnc = pn * pc
                r4 = 1.0 / (pbd * pnc)
                ob = -dt * pbe * pd * pnc * r4 if db > 0.0 else -uj
                ot = -dt * pte * pb * pnc * r4 if dd > 0.0 else -tj
                touch = ((xs >= uj + ob + tj + ot) | ninf) & (xs >= gate)
                d = xs - uj - tj
                q = pte - pbe
                du = (dt * q + (dt * kt + gt) * d) * pbd * pc * r4 if den > 0.0 else 0.5 * d
                nb = uj + du
                fb = pbe + kb * du
                ft = pte + kt * (d - du)
                rbn = (ft - fb + gt * vs) * pbd * pn * r4 if cs > 0.0 else du * rdt
                f = fb + gb * rbn if cs > 0.0 else (0.5 * (fb + ft) if kb + kt > 0.0 else 0.0)
                f = max(f, floor) if touch else 0.0
                raw = RW[j] if touch else np.inf
                an = -f * minv[j]
                ub[j] = nb if touch else uj + ob
                ut[j] = (xs - nb) if touch else tj + ot
                rb[j] = rbn if touch else ob * rdt
                rt[j] = (vs - rbn) if touch else ot * rdt
                kc[j] = min(kc[j], raw)
                xmax[j] = max(xmax[j], xs)
                v[j] = vj + hd * (aj + an) if ver > 0.0 else vs
                x[j] = xs
                a[j] = an
        elif i > 0:
            for stg in range(nst):
                upd = scheme != RK4 or stg == 3
                hs = hd if (scheme == RK4 and stg < 2) else dt
                for j in range(ns):
                    xj = x[j]
                    vj = v[j]
                    aj = a[j]
                    if scheme == EULER:
                        xs = xj + vj * dt
                        vs = vj + aj * dt
                    elif scheme == VERLET:
                        xs = xj + vj * dt + h * aj
                        vs = vj + aj * dt
                    elif stg == 0:
                        xs = xj + hd * vj
                        vs = vj + hd * aj
                    elif stg == 1:
                        xs = xj + hd * V2[j]
                        vs = vj + hd * A2[j]
                    elif stg == 2:
                        xs = xj + dt * V3[j]
                        vs = vj + dt * A3[j]
                    else:
                        xs = xj + s6 * (vj + 2.0 * V2[j] + 2.0 * V3[j] + V4[j])
                        vs = vj + s6 * (aj + 2.0 * A2[j] + 2.0 * A3[j] + A4[j])
                    f, nb, nt, r1, r2, raw = _series(coef, j, nh, xs, vs, hs, ub[j], ut[j],
                                                     rb[j], rt[j], gate, floor)
                    an = -f * minv[j]
                    if upd:
                        ub[j] = nb
                        ut[j] = nt
                        rb[j] = r1
                        rt[j] = r2
                        kc[j] = min(kc[j], raw)
                        v[j] = vj + hd * (aj + an) if scheme == VERLET else vs
                        x[j] = xs
                        a[j] = an
                    elif stg == 0:
                        V2[j] = vs
                        A2[j] = an
                    elif stg == 1:
                        V3[j] = vs
                        A3[j] = an
                    else:
                        V4[j] = vs
                        A4[j] = an
        # -- objective terms, running maxima, stored response ---------------------------
        t = i * dt
        w0 = wts[0, i]
        w1 = wts[1, i]
        if nterm != 4 and w0 != 0.0 and w1 != 0.0:
            # both cars' sums w |da| in one pass (calibration's objective)
            ar0 = ref[0, 2, i]
            ar1 = ref[1, 2, i]
            ta0 = terms[0, 0]
            ta1 = terms[1, 0]
            gb_ = body[B_GB]
            gt_ = body[B_GT]
            for j in range(ns):
                aj = a[j]
                ta0[j] += w0 * abs(ar0 - gb_[j] * aj)
                ta1[j] += w1 * abs(ar1 - gt_[j] * aj)
        for b in range(2):
            w = wts[b, i]
            if w == 0.0 or (nterm != 4 and w0 != 0.0 and w1 != 0.0):
                continue
            xr = ref[b, 0, i]
            vr = ref[b, 1, i]
            ar = ref[b, 2, i]
            g = body[B_GB] if b == 0 else body[B_GT]
            vb = body[B_VB] if b == 0 else body[B_VT]
            ta = terms[b, 0]
            if nterm == 4:
                tx, tv, tq = terms[b, 1], terms[b, 2], terms[b, 3]
                for j in range(ns):
                    da = ar - g[j] * a[j]
                    dx = xr - (vb[j] * t + g[j] * (x[j] - v00[j] * t))
                    dv = vr - (vb[j] + g[j] * (v[j] - v00[j]))
                    ta[j] += w * abs(da)
                    tx[j] += w * dx * dx
                    tv[j] += w * dv * dv
                    tq[j] += w * da * da
            else:
                for j in range(ns):
                    ta[j] += w * abs(ar - g[j] * a[j])
        # (the fused passes keep the maxima: of x at the new state, of the node at
        # the state they start from; the last state's node is added after the loop)
        if not (fused and i > 0):
            for j in range(ns):
                xmax[j] = max(xmax[j], x[j])
                ubmax[j] = max(ubmax[j], ub[j])
                utmax[j] = max(utmax[j], ut[j])
                rbmax[j] = max(rbmax[j], rb[j])
                rtmax[j] = max(rtmax[j], rt[j])
        if store or i == n - 1:
            row = i if store else 0
            for j in range(ns):
                out[O_X, row, j] = x[j]
                out[O_V, row, j] = v[j]
                out[O_A, row, j] = a[j]
                out[O_F, row, j] = -a[j] / minv[j]
                out[O_UB, row, j] = ub[j]
                out[O_UT, row, j] = ut[j]
    for j in range(ns):
        track[T_KCMIN, j] = kc[j]
        if fused and n > 1:
            ubmax[j] = max(ubmax[j], ub[j])
            utmax[j] = max(utmax[j], ut[j])
            rbmax[j] = max(rbmax[j], rb[j])
            rtmax[j] = max(rtmax[j], rt[j])


def run_two_vehicle(cb, ct, body, ref, wts, *, scheme: int, gate: float, floor: float,
                    dt: float, n: int, store: bool, nterm: int = 4):
    """Call :func:`tv_kernel` with fresh outputs; ``cb``, ``ct`` are
    :class:`~crashlpm.models.elements.ElementCoefficients`."""
    coef = pack_elements(cb, ct)
    ns = coef.shape[0]
    fused = int(scheme != RK4 and _leanable(cb) and _leanable(ct))
    lean = pack_lean(cb, ct) if fused else np.zeros((2 * _LEAN_ROWS, ns))
    out = np.zeros((6, n if store else 1, ns))
    terms = np.zeros((2, 4, ns))
    track = np.zeros((6, ns))
    c = np.ascontiguousarray
    tv_kernel(coef, lean, c(body, dtype=np.float64), c(ref, dtype=np.float64),
              c(wts, dtype=np.float64), np.array([gate, floor, dt], dtype=np.float64),
              np.array([scheme, n, int(bool(store)), nterm, (coef.shape[1] // 2 - 10) // 4,
                        fused], dtype=np.int64), out, terms, track)
    return out, terms, track
