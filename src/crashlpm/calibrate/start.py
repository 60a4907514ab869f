"""Starting points of a search read from the test's own force-crush curve.

For a vehicle into a rigid barrier, ``m x'' = -F``: the test's pulse gives
the force ``F = -m a`` at every crush ``x`` of the loading phase (contact
to the maximum crush). A front structure with a tabulated crush force
``Fs(x)`` and a rate factor ``r(v)`` loads along ``F = Fs(x) r(v)``, so
for any rate law the force nodes follow almost directly:

    ``f_i = F(x_i) / r(v(x_i))``, ``x_i = i x_n / n``,

with ``r = 1 + (v / C)^(1/p)`` (Cowper-Symonds), or ``f_i = F(x_i) - c
v(x_i)`` (viscous), or ``f_i = F(x_i)`` (rate-free). The unloading
stiffness follows from the rebound: the force falls from ``F(tm)`` to zero
while the crush recovers from ``Cm`` to the permanent set, ``ku ~ F(tm) /
(Cm - x_p)``; with a measured static crush ``xs`` and an unloading curve
whose shape ``ku_shape`` moves the set (``xp = Cm - q F / ku``), ``q ~
(Cm - xs) ku / Fs(Cm)``.

:func:`pulse_population` draws the parameters the pulse leaves open (the
rate law's) from a Latin hypercube of their box, computes the nodes and
``ku`` of each draw from the test(s), and spreads part of the population
around them, so that a search starts near the answer instead of anywhere in
a box of 16 dimensions. Nodes beyond a test's largest crush come from the
tests that reach them (several tests: the mean of the tests that do), or
hold the last node reached.

The model needs force nodes at fixed fractions of its crush range (kind
``force``, the front structure); for any other model there is no such
start (``None``) and the search starts from a Latin hypercube.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["pulse_population", "force_crush_curve"]

#: share of the population drawn around the pulse's nodes (the rest: Latin hypercube)
PULSE_SHARE = 0.75
#: log-normal spread of the nodes and ku around the pulse's values (members after the first)
SPREAD = 0.15


def force_crush_curve(reference, mass_kg: float, nodes_m: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float | None]:
    """The test's loading force and crush rate at the crushes ``nodes_m``.

    Returns ``(force_n, speed_mps, reached, ku_n_per_m)``: ``F = -m a`` and
    ``v`` interpolated on the loading phase (contact to the largest crush),
    whether each node is reached by the test, and the unloading stiffness
    read from the rebound (None when the force never falls back to zero
    inside the record).
    """
    x = np.asarray(reference.x[0], float)
    v = np.asarray(reference.v[0], float)
    f = -float(mass_kg) * np.asarray(reference.a[0], float)
    im = int(np.argmax(x))
    xs = np.maximum.accumulate(x[: im + 1])
    keep = np.concatenate(([True], np.diff(xs) > 0))
    xs, fl, vl = xs[keep], f[: im + 1][keep], v[: im + 1][keep]
    reached = np.asarray(nodes_m) <= xs[-1] * (1 + 1e-9)
    if xs.size < 2:
        return np.full(len(nodes_m), np.nan), np.zeros(len(nodes_m)), reached, None
    force = np.interp(nodes_m, xs, np.maximum(fl, 0.0))
    speed = np.interp(nodes_m, xs, np.maximum(vl, 0.0))
    ku = None
    fm = max(float(f[im]), float(np.max(fl[-max(1, fl.size // 20):])))
    after = np.flatnonzero(f[im:] <= 0.02 * fm)
    if fm > 0 and after.size:
        xp = float(x[im + int(after[0])])
        if x[im] - xp > 1e-4:
            ku = fm / (float(x[im]) - xp)
    return force, speed, reached, ku


def _front_layout(model, space):
    """Columns of the force nodes, the crush range and the rate law, or None."""
    specs = model.specs
    cols = [i for i, s in enumerate(specs) if s.kind == "force"]
    n = len(cols) - 1
    if n < 1 or [specs[i].name for i in cols] != [f"f{i}" for i in range(n + 1)]:
        return None
    name = f"x{n}"
    if name not in space.names or name not in space.fixed:
        return None  # the crush range is searched: no fixed node crushes
    return cols, float(space.fixed[name]), getattr(model, "rate", None)


def pulse_population(problem, size: int, seed: int) -> np.ndarray | None:
    """A starting population ``(size, dim)`` of box points, or None (no pulse start).

    Parameters
    ----------
    problem : Problem or MultiProblem
        One test or several (``problems``), over one parameter space.
    size : int
        Members; the first :data:`PULSE_SHARE` of them around the pulse's
        nodes (the very first exactly on them, with the middle of the rate
        law's box), the rest a Latin hypercube of the whole box.
    seed : int
        Of the draws.
    """
    from .sampling import latin_hypercube

    space = getattr(problem, "space", None)
    tests = list(getattr(problem, "problems", [problem]))
    model = getattr(tests[0], "model", None)
    size = int(size)
    if space is None or model is None or size < 2:
        return None  # not a calibration problem (a test's own cost function)
    layout = _front_layout(model, space)
    if layout is None:
        return None
    cols, xn, rate = layout
    n = len(cols) - 1
    nodes = xn * np.arange(n + 1) / n
    curves = [force_crush_curve(p.reference, p.sim["mass_kg"], nodes) for p in tests]
    rng = np.random.default_rng(seed)
    n_pulse = max(1, round(PULSE_SHARE * size))
    dim = space.dim
    Z = latin_hypercube(dim, size, rng)
    # the parameters the pulse leaves open: from the hypercube (first member: mid-box)
    Z[0] = 0.5
    P = space.decode(Z[:n_pulse])
    names = space.names
    ku_col = names.index("ku") if "ku" in names and "ku" not in space.fixed else None
    kus = [c[3] for c in curves if c[3] is not None and math.isfinite(c[3])]
    q_col = names.index("ku_shape") if "ku_shape" in names and "ku_shape" not in space.fixed \
        else None
    sets = [p.static_crush_m for p in tests if getattr(p, "static_crush_m", None) is not None]
    for j in range(n_pulse):
        est = np.zeros(n + 1)
        cnt = np.zeros(n + 1)
        for force, speed, reached, _ku in curves:
            fs = force
            if rate in ("viscous", "cowper-symonds+viscous"):
                fs = fs - P[j, names.index("c")] * speed
            if rate in ("cowper-symonds", "cowper-symonds+viscous"):
                c, q = P[j, names.index("rate_c")], P[j, names.index("rate_p")]
                fs = fs / (1.0 + (speed / c) ** (1.0 / q))
            ok = reached & np.isfinite(fs)
            est[ok] += fs[ok]
            cnt[ok] += 1
        if not cnt.any():
            return None
        fs = np.where(cnt > 0, est / np.maximum(cnt, 1), np.nan)
        last = int(np.flatnonzero(cnt > 0)[-1])
        fs[last + 1:] = fs[last]
        fs = np.where(np.isfinite(fs), fs, np.nanmax(fs))
        if j:
            fs = fs * np.exp(SPREAD * rng.standard_normal(n + 1))
        P[j, cols] = fs
        if ku_col is not None and kus:
            ku = float(np.exp(np.mean(np.log(kus))))
            P[j, ku_col] = ku * (math.exp(SPREAD * rng.standard_normal()) if j else 1.0)
        if q_col is not None and ku_col is not None and sets and fs[n] > 0:
            # the shape that puts the set at the static crush
            q = (xn - float(np.mean(sets))) * P[j, ku_col] / fs[n]
            q *= math.exp(SPREAD * rng.standard_normal()) if j else 1.0
            P[j, q_col] = min(max(q, space.lower[q_col]), space.upper[q_col])
    Z[:n_pulse] = space.encode(P)
    return Z
