"""Compiled kernel of a head-on collision of two barrier fronts in series (numba).

Two cars, each of its own mass, meet front to front. Car ``i`` moves toward
the other with its own speed ``w_i`` (own frame, forward positive); the
mutual crush is ``alpha = s_a + s_b`` (the sum of the cars' own
displacements since contact). Its front has crushed ``u_i`` and the two
fronts meet at a massless interface, so while they touch ``u_a + u_b =
alpha`` and both carry the one force ``F``::

    m_a w_a' = -F,   m_b w_b' = -F,   F = F_a(u_a, u_a') = F_b(u_b, u_b')

Each front's force ``F_i`` is the barrier element of its own one-mass
model, in the parameter layout of :mod:`crashlpm.models.kernel_sdof`
(``P_*`` rows: the same coefficients, the same unloading rules and rate
law, read here for one set at a time): its force-crush curve, rate law on
its *own* crush rate, its own unloading curve and permanent set.

The interface. The node is solved implicitly (a massless node makes the
split stiff): over a step ``h`` each front's crush rate is the second-order
backward difference (BDF2) of its crush, ``u_i' = (3 u_i - 4 u_i^n + u_i^(n-1))
/ (2 h) = kr (u_i - u_i*)`` with ``kr = 3 / (2 h)``, and the new split solves
the force balance

    ``g(u) = F_a(u, kr (u - u_a*)) - F_b(alpha - u, kr (alpha - u - u_b*)) = 0``

Each front's force is non-decreasing in its own crush rate (a rate factor
``1 + (r/C)^(1/p)`` and a viscous ``c r`` act while it crushes, its
unloading curve is rate-free; a Kelvin damper ``c(r) r`` whose force does
not fall with the rate), and, on its unloading curve, increasing in its
crush; with the rate through ``kr`` that makes ``F_a`` non-decreasing in
``u`` and ``F_b`` non-increasing, so ``g`` is non-decreasing: the balance
has one root (one interval where both forces are rate-free and flat). A
force that jumps (a front whose curve starts at ``f0 > 0``: it does not
crush until the force reaches ``f0``) makes ``g`` jump through zero; the
root is then the jump, and ``F`` the other front's force there. The root
is bracketed and found by a safeguarded regula falsi (Illinois), to
1e-12 m. A rate-free front whose force-crush curve falls (a buckling
structure), or a Kelvin damping line whose force falls with the rate, can
make ``g`` fall too; the solve still returns a balanced state inside the
bracket (the first it meets), and :mod:`crashlpm.collide` warns of such a
damper.

At contact both fronts are at zero crush and the closing rate splits where
``F_a(0, r) = F_b(0, v_c - r)`` (by bisection; a front whose force at zero
crush exceeds the other's at the whole closing rate stays rigid): the
force at contact is that balance's, as a barrier test's is ``F(0, v0)``,
and the rates give the crushes one step before contact for BDF2.

Contact: each front's free crush ``uf_i`` is where it would be with no
force (its permanent set while unloading; a front with a damper recovers
over time). The fronts touch while ``alpha > uf_a + uf_b``; then the root
lies in ``[uf_a, alpha - uf_b]``. Otherwise ``F = 0`` and each front
stays at its free crush.

Motion: velocity Verlet for each car, ``s += w h + a h^2/2``, the node at
the new ``alpha``, then ``w += (a + a_new) h / 2``. Both cars take the one
force, so ``m_a w_a - m_b w_b`` (the momentum over the ground) is the same
at every step to round-off.

Not public: use :func:`crashlpm.collide.collide`.
"""

from __future__ import annotations

from numba import njit

from .kernel_sdof import (
    FASTMATH,
    P_HINGE,
    P_LIN,
    P_PINV,
    P_RINV,
    P_SHAPE,
    P_TAIL,
    P_UNLOAD,
)

__all__ = ["collision_kernel", "front_force", "OUT_ROWS", "N_OUT"]

#: rows of ``out``: each car's own displacement, velocity and acceleration, each
#: front's crush and crush rate, the interface force
OUT_ROWS = ("s_a", "w_a", "a_a", "s_b", "w_b", "a_b", "u_a", "u_b", "r_a", "r_b", "force")
N_OUT = len(OUT_ROWS)
#: entries of ``cfg``
C_DT, C_N, C_STORE = range(3)
#: rows of a front's ``kind``: unloading code (``plastic`` of kernel_sdof)
K_PLASTIC = 0
#: rows of ``track``: largest crush of each front and its rate-free force there
T_XM_A, T_FM_A, T_XM_B, T_FM_B = range(4)
#: the interface solve: bracket width (m) and iteration cap
_TOL_M = 1e-12
_MAX_IT = 200


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _force(par, j, plastic, nh, u, r, xm, fm):
    """Force of one front (set ``j``) at crush ``u`` and crush rate ``r`` with the
    history ``(xm, fm)``; and its rate-free loading force at ``u``.

    The one-mass kernel's element rule (kernel_sdof, ``plastic`` 0..4, the
    compression contact: no force below zero crush, never a pull).
    """
    if u < 0.0:
        return 0.0, 0.0
    lo, hi = par[P_LIN + 3, j], par[P_LIN + 4, j]
    uc = min(max(u, lo), hi)
    k = par[P_LIN, j] + par[P_LIN + 1, j] * uc + par[P_LIN + 2, j] * u * u
    vlo, vhi = par[P_LIN + 8, j], par[P_LIN + 9, j]
    rc = min(max(r, vlo), vhi)
    c = par[P_LIN + 5, j] + par[P_LIN + 6, j] * rc + par[P_LIN + 7, j] * r * r
    for q in range(nh):
        k += par[P_HINGE + q, j] * max(uc - par[P_HINGE + nh + q, j], 0.0)
        c += par[P_HINGE + 2 * nh + q, j] * max(rc - par[P_HINGE + 3 * nh + q, j], 0.0)
    if plastic == 0:
        return max(max(k, 0.0) * u + max(c, 0.0) * r, 0.0), 0.0
    fl = max(k, 0.0) * (u if plastic == 1 else 1.0)
    if u >= xm:
        if plastic >= 2:
            fs = fl * (1.0 + (max(r, 0.0) * par[P_RINV, j]) ** par[P_PINV, j])
            vd = max(r, 0.0)
        else:
            fs = fl
            vd = r
    else:
        ku = par[P_UNLOAD, j] * fm / max(xm, 1e-300) if plastic == 1 else par[P_UNLOAD, j]
        vd = r if plastic == 1 else 0.0
        q = par[P_SHAPE, j]
        if plastic <= 2 or q == 1.0:
            fs = max(fm + ku * (u - xm), 0.0)
        elif plastic == 3:
            s = max(1.0 + ku * (u - xm) / (q * max(fm, 1e-300)), 0.0)
            fs = fm * s ** q
        else:
            b = par[P_TAIL, j]
            dx = u - xm
            fs = max(fm + ku * dx, b * (ku * dx + q * fm) / (q - 1.0 + b), 0.0)
    return max(fs + max(c, 0.0) * vd, 0.0), fl


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _free(par, j, plastic, nh, un, kr, us, xm, fm):
    """Crush of a front carrying no force at the end of a step from ``un`` (its
    crush rate ``kr (u - us)``)."""
    f0, _ = _force(par, j, plastic, nh, un, kr * (un - us), xm, fm)
    if f0 <= 0.0:
        return un
    if plastic >= 2 and un <= xm:
        # rate-free unloading: no force at and below the permanent set
        xp = xm - par[P_SHAPE, j] * fm / par[P_UNLOAD, j] if plastic >= 3 else \
            xm - fm / par[P_UNLOAD, j]
        return min(max(xp, 0.0), un)
    lo, hi = 0.0, un
    for _ in range(_MAX_IT):
        if hi - lo <= _TOL_M:
            break
        mid = 0.5 * (lo + hi)
        f, _ = _force(par, j, plastic, nh, mid, kr * (mid - us), xm, fm)
        if f > 0.0:
            hi = mid
        else:
            lo = mid
    return lo


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _balance(pa, pb, j, ka, kb, alpha, ua, ub, kr, xa, fa, xb, fb, lo, hi):
    """Split ``u_a`` and force of the interface, the root of ``g`` in ``[lo, hi]``
    (``g(lo) <= 0 <= g(hi)``: at ``lo`` front a is free, at ``hi`` front b); each
    front's crush rate at ``u`` is ``kr (u - u_i*)`` with ``ua``, ``ub`` the ``u_i*``."""
    pla, nha = int(ka[K_PLASTIC, j]), (pa.shape[0] - P_HINGE) // 4
    plb, nhb = int(kb[K_PLASTIC, j]), (pb.shape[0] - P_HINGE) // 4
    ga = -_force(pb, j, plb, nhb, alpha - lo, kr * (alpha - lo - ub), xb, fb)[0]
    gb = _force(pa, j, pla, nha, hi, kr * (hi - ua), xa, fa)[0]
    a, b = lo, hi
    side = 0
    for it in range(_MAX_IT):
        if b - a <= _TOL_M:
            break
        if it % 4 == 3 or not (gb > ga):
            m = 0.5 * (a + b)          # bisection keeps the bracket shrinking
        else:
            m = b - gb * (b - a) / (gb - ga)
            if not (a < m < b):
                m = 0.5 * (a + b)
        fam = _force(pa, j, pla, nha, m, kr * (m - ua), xa, fa)[0]
        fbm = _force(pb, j, plb, nhb, alpha - m, kr * (alpha - m - ub), xb, fb)[0]
        gm = fam - fbm
        if gm == 0.0:
            return m, fam
        if gm < 0.0:
            a, ga = m, gm
            if side == -1:
                gb *= 0.5              # Illinois: the end kept twice gives way
            side = -1
        else:
            b, gb = m, gm
            if side == 1:
                ga *= 0.5
            side = 1
    # the force: inside both fronts' forces at the two ends of the bracket (a jump
    # of one front's force leaves the other's, which is continuous)
    # (at an end of the bracket a front is at its free crush: no force from that side,
    # whatever it jumps to there)
    f_aa = 0.0 if a == lo else _force(pa, j, pla, nha, a, kr * (a - ua), xa, fa)[0]
    f_ab = _force(pa, j, pla, nha, b, kr * (b - ua), xa, fa)[0]
    f_ba = _force(pb, j, plb, nhb, alpha - a, kr * (alpha - a - ub), xb, fb)[0]
    f_bb = 0.0 if b == hi else _force(pb, j, plb, nhb, alpha - b, kr * (alpha - b - ub),
                                      xb, fb)[0]
    low = max(f_aa, f_bb)
    high = min(f_ba, f_ab)
    return 0.5 * (a + b), 0.5 * (low + high) if high >= low else 0.5 * (f_aa + f_ba)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _contact(pa, pb, pla, nha, plb, nhb, j, vc):
    """Crush rate of front a and the force at contact (both fronts at zero crush):
    the root of ``F_a(0, r) - F_b(0, vc - r)`` over ``r`` in ``[0, vc]`` (a front whose
    force at zero crush is above the other's at the whole closing rate stays rigid)."""
    ga = _force(pa, j, pla, nha, 0.0, 0.0, 0.0, 0.0)[0] - \
        _force(pb, j, plb, nhb, 0.0, vc, 0.0, 0.0)[0]
    if ga >= 0.0:
        return 0.0, _force(pb, j, plb, nhb, 0.0, vc, 0.0, 0.0)[0]
    gb = _force(pa, j, pla, nha, 0.0, vc, 0.0, 0.0)[0] - \
        _force(pb, j, plb, nhb, 0.0, 0.0, 0.0, 0.0)[0]
    if gb <= 0.0:
        return vc, _force(pa, j, pla, nha, 0.0, vc, 0.0, 0.0)[0]
    lo, hi = 0.0, vc
    for _ in range(_MAX_IT):
        if hi - lo <= 1e-12 * vc:
            break
        m = 0.5 * (lo + hi)
        g = _force(pa, j, pla, nha, 0.0, m, 0.0, 0.0)[0] - \
            _force(pb, j, plb, nhb, 0.0, vc - m, 0.0, 0.0)[0]
        if g < 0.0:
            lo = m
        else:
            hi = m
    r = 0.5 * (lo + hi)
    return r, 0.5 * (_force(pa, j, pla, nha, 0.0, r, 0.0, 0.0)[0]
                     + _force(pb, j, plb, nhb, 0.0, vc - r, 0.0, 0.0)[0])


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def collision_kernel(pa, pb, ka, kb, minv, speed, cfg, out, track):
    """Run a population of collisions over ``n`` samples of step ``dt``.

    Parameters
    ----------
    pa, pb : (rows, n_sets) float64
        Each front's parameter rows in the layout of
        :func:`~crashlpm.models.kernel_sdof.pack_sdof` (its ``par``).
    ka, kb : (1, n_sets) float64
        Each front's unloading code (``plastic`` of the one-mass kernel),
        set by set (the hinge blocks of ``pa``/``pb`` are padded to one
        size with hinges that add nothing).
    minv, speed : (2, n_sets) float64
        ``1/m`` (1/kg) and speed toward the other car (m/s) of car a and b.
    cfg : (3,) float64
        ``dt`` (s), ``n`` samples, ``store`` (1: every sample to ``out``).
    out : (N_OUT, n or 1, n_sets) float64
        Rows :data:`OUT_ROWS`, written in place (the last sample when not
        storing).
    track : (4, n_sets) float64
        Rows ``T_*``, written in place.
    """
    h = cfg[C_DT]
    n = int(cfg[C_N])
    store = int(cfg[C_STORE])
    ns = pa.shape[1]
    hh = 0.5 * h * h
    for j in range(ns):
        pla, nha = int(ka[K_PLASTIC, j]), (pa.shape[0] - P_HINGE) // 4
        plb, nhb = int(kb[K_PLASTIC, j]), (pb.shape[0] - P_HINGE) // 4
        ma, mb = minv[0, j], minv[1, j]
        sa, sb = 0.0, 0.0
        wa, wb = speed[0, j], speed[1, j]
        ua, ub = 0.0, 0.0
        xa, fa, xb, fb = 0.0, 0.0, 0.0, 0.0
        # at contact: the rates' split and the force (a front whose curve starts
        # above zero force pushes from the first instant)
        ra, f = _contact(pa, pb, pla, nha, plb, nhb, j, wa + wb)
        rb = wa + wb - ra
        aa, ab = -f * ma, -f * mb
        # the crushes one step before contact, on the rates at contact (for BDF2)
        pua, pub = -h * ra, -h * rb
        kr = 1.5 / h
        for i in range(n):
            if i > 0:
                sa += wa * h + hh * aa
                sb += wb * h + hh * ab
                alpha = sa + sb
                # crush rates by BDF2, r = (3 u - 4 u_n + u_(n-1)) / (2 h) = kr (u - u*)
                usa = (4.0 * ua - pua) / 3.0
                usb = (4.0 * ub - pub) / 3.0
                ufa = _free(pa, j, pla, nha, ua, kr, usa, xa, fa)
                ufb = _free(pb, j, plb, nhb, ub, kr, usb, xb, fb)
                if alpha > ufa + ufb:
                    una, f = _balance(pa, pb, j, ka, kb, alpha, usa, usb, kr, xa, fa, xb, fb,
                                      ufa, alpha - ufb)
                    unb = alpha - una
                else:
                    una, unb, f = ufa, ufb, 0.0
                ra = kr * (una - usa)
                rb = kr * (unb - usb)
                pua, pub = ua, ub
                ua, ub = una, unb
                if ua >= xa:
                    xa = ua
                    fa = _force(pa, j, pla, nha, ua, 0.0, ua, 0.0)[1]
                if ub >= xb:
                    xb = ub
                    fb = _force(pb, j, plb, nhb, ub, 0.0, ub, 0.0)[1]
                an = -f * ma
                bn = -f * mb
                wa += 0.5 * h * (aa + an)
                wb += 0.5 * h * (ab + bn)
                aa, ab = an, bn
            row = i if store else 0
            if store or i == n - 1:
                out[0, row, j] = sa
                out[1, row, j] = wa
                out[2, row, j] = aa
                out[3, row, j] = sb
                out[4, row, j] = wb
                out[5, row, j] = ab
                out[6, row, j] = ua
                out[7, row, j] = ub
                out[8, row, j] = ra
                out[9, row, j] = rb
                out[10, row, j] = f
        track[T_XM_A, j] = xa
        track[T_FM_A, j] = fa
        track[T_XM_B, j] = xb
        track[T_FM_B, j] = fb


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def front_force(par, kind, j, u, r, xm, fm, force):
    """Force of front set ``j`` at every crush ``u[k]`` and rate ``r[k]`` with the
    history ``(xm, fm)``, into ``force`` (the kernel's own rule; for checks)."""
    pl, nh = int(kind[K_PLASTIC, j]), (par.shape[0] - P_HINGE) // 4
    for k in range(u.size):
        force[k] = _force(par, j, pl, nh, u[k], r[k], xm, fm)[0]
