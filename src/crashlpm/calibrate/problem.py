"""A calibration problem: model, test, space and objective in one value.

The optimizers only ever see :meth:`Problem.cost` (a population of box
points ``(n, dim)`` to costs ``(n,)``, one kernel call) and, for least
squares, :meth:`Problem.residuals`. The problem counts evaluations and the
time spent inside the simulation kernel, so that an optimizer library's own
overhead can be reported apart.

Guards: a point with a non-finite coordinate (an optimizer gone astray)
costs ``inf`` without a simulation; a set that diverged, went non-finite or
ran with a step beyond the stability limit (``unstable``) costs ``inf``
(``NaN`` never leaves :meth:`Problem.cost`); least-squares rows of such sets
are :data:`RESIDUAL_PENALTY` and finite residuals are clipped below a tenth
of it, so a penalised row always costs more than any finite one. The
counters say how many sets were penalised and why.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .objectives import Objective
from .space import ParameterSpace

__all__ = ["Problem", "Counters", "Archive", "RESIDUAL_PENALTY", "finite_residuals"]

#: residual of every sample of a set that went unphysical (least squares)
RESIDUAL_PENALTY = 1.0e6


def finite_residuals(R: np.ndarray, bad: np.ndarray | None = None) -> np.ndarray:
    """Residual rows with non-finite (or ``bad``) rows set to :data:`RESIDUAL_PENALTY`
    and finite values clipped to ``+-RESIDUAL_PENALTY / 10``."""
    R = np.asarray(R, dtype=float)
    if bad is None or not np.any(bad):
        top = np.max(np.abs(R)) if R.size else 0.0
        if top <= 0.1 * RESIDUAL_PENALTY:  # finite and inside the clip (NaN fails too)
            return R
    R = np.array(R, dtype=float, copy=True)
    rows = ~np.isfinite(R).all(axis=1)
    if bad is not None:
        rows |= np.asarray(bad, dtype=bool)
    np.clip(R, -0.1 * RESIDUAL_PENALTY, 0.1 * RESIDUAL_PENALTY, out=R)
    R[rows] = RESIDUAL_PENALTY
    return R


def permanent_crush_rows(x: np.ndarray, force: np.ndarray) -> np.ndarray:
    """Crush (m) of each row when the force first returns to zero after the row's
    maximum crush (the last crush when it never does). Between samples the
    crossing is where the line through the last two loaded samples meets
    zero (kept between the last loaded sample and the first unloaded one),
    so that it moves smoothly with the parameters: least squares
    differentiates it."""
    n = x.shape[1]
    rows = np.arange(x.shape[0])
    im = np.argmax(x, axis=1)
    tol = 1e-6 * np.maximum(np.abs(force).max(axis=1), 1e-300)
    after = (np.arange(n)[None, :] >= im[:, None]) & (force <= tol[:, None])
    hit = after.any(axis=1)
    j = np.where(hit, np.argmax(after, axis=1), n - 1)
    xj = x[rows, j]
    i, h = np.maximum(j - 1, 0), np.maximum(j - 2, 0)
    xi, xh, fi, fh = x[rows, i], x[rows, h], force[rows, i], force[rows, h]
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = xi - fi * (xi - xh) / (fi - fh)
    lo, hi = np.minimum(xi, xj), np.maximum(xi, xj)
    ok = hit & (h >= im) & (j >= 2) & np.isfinite(xc)
    return np.where(ok, np.clip(np.where(ok, xc, xj), lo, hi), xj)


@dataclass
class Counters:
    """Mutable evaluation counters of a problem."""

    nfev: int = 0
    calls: int = 0
    kernel_s: float = 0.0
    best: float = float("inf")
    best_z: np.ndarray | None = None
    history: list[tuple[int, float]] = field(default_factory=list)
    #: sets that cost inf (diverged, non-finite, unstable step or a non-finite point)
    penalised: int = 0
    #: of which the response went NaN/inf (or the optimizer proposed a non-finite point)
    nonfinite: int = 0
    #: of which (the rest) the step was beyond the stability limit
    unstable: int = 0
    #: the best points of the last search (:class:`Archive`; set by ``run_optimizer``)
    archive: Any = None

    def count(self, terms, bad_points=None) -> None:
        """Add the penalised sets of one population (``terms``: per-set flags
        ``diverged``, ``nonfinite`` and ``unstable``); ``bad_points`` marks
        points that were not simulated (non-finite coordinates)."""
        nf = np.asarray(terms.nonfinite, bool)
        if bad_points is not None:
            nf = nf | bad_points
        pen = np.asarray(terms.diverged, bool) | nf
        self.penalised += int(pen.sum())
        self.nonfinite += int(nf.sum())
        unstable = getattr(terms, "unstable", None)
        if unstable is not None:
            self.unstable += int((np.asarray(unstable, bool) & ~nf).sum())

    @property
    def diverged(self) -> int:
        """Penalised sets that neither went non-finite nor had an unstable step."""
        return self.penalised - self.nonfinite - self.unstable


class Archive:
    """The best points a search evaluated, and the local optima its polish reached.

    ``add`` keeps the points whose cost is within ``factor`` of the best
    seen so far (at most ``size``, the cheapest); ``optima`` are the end
    points of the polishing starts, ``(z, cost, origin)``. The ensemble
    (:mod:`crashlpm.calibrate.ensemble`) takes its members from both
    instead of running the search again.
    """

    def __init__(self, *, factor: float = 2.0, size: int = 4000) -> None:
        self.factor = float(factor)
        self.size = int(size)
        self.best = float("inf")
        self._z: list[np.ndarray] = []
        self._c: list[np.ndarray] = []
        self.optima: list[tuple[np.ndarray, float, str]] = []

    def add(self, Z, costs) -> None:
        """Offer a population of box points and their costs."""
        Z = np.atleast_2d(np.asarray(Z, dtype=float))
        c = np.asarray(costs, dtype=float).ravel()
        ok = np.isfinite(c) & np.isfinite(Z).all(axis=1)
        if not ok.any():
            return
        self.best = min(self.best, float(c[ok].min()))
        keep = ok & (c <= self.factor * self.best)
        if keep.any():
            self._z.append(Z[keep].copy())
            self._c.append(c[keep].copy())
        if sum(len(x) for x in self._c) > 2 * self.size:
            self._prune()

    def _prune(self) -> None:
        if not self._c:
            return
        Z, c = np.vstack(self._z), np.concatenate(self._c)
        keep = c <= self.factor * self.best
        Z, c = Z[keep], c[keep]
        order = np.argsort(c, kind="stable")[: self.size]
        self._z, self._c = [Z[order]], [c[order]]

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """``(Z, costs)`` kept, cheapest first."""
        self._prune()
        if not self._c:
            return np.empty((0, 0)), np.empty(0)
        return self._z[0], self._c[0]

    def apart(self, k: int, *, distance: float, first=None) -> list[np.ndarray]:
        """Up to ``k`` points, cheapest first, each at least ``distance`` (largest
        coordinate difference in the box) from the ones before (``first`` leads)."""
        Z, _costs = self.points()
        out = [] if first is None else [np.asarray(first, dtype=float)]
        for z in Z:
            if len(out) >= k:
                break
            if all(np.max(np.abs(z - y)) >= distance for y in out):
                out.append(z)
        return out


class Problem:
    """Calibrate ``model`` to ``reference`` over ``space`` for ``objective``.

    Parameters
    ----------
    model : crashlpm.models.Model
    reference : crashlpm.models.Reference
        Test kinematics, with the window as weights.
    space : ParameterSpace
    objective : Objective
    sim : dict
        Keyword arguments of the model's runs: ``mass_kg``, ``speed_mps``
        and, where the model has them, ``mass2_kg``, ``speed2_mps``, plus
        ``scheme`` and ``extrapolation``.
    static_crush_m : float, optional
        The test's measured static crush, m: a target of the model's
        permanent set when the model unloads plastically (see
        :mod:`crashlpm.calibrate.objectives`).
    barrier : (array_like, array_like), optional
        The test's measured barrier force ``(t_s, force_n)``, time from
        contact (a load-cell wall, :func:`crashlpm.io.loadcell.barrier_force`):
        a target of a one-mass model's force with the objective weight
        ``barrier`` (see :mod:`crashlpm.calibrate.objectives`).
    """

    def __init__(self, model, reference, space: ParameterSpace, objective: Objective,
                 sim: dict[str, Any], *, static_crush_m: float | None = None,
                 barrier=None) -> None:
        self.model = model
        self.reference = reference
        self.space = space
        self.objective = objective
        self.sim = dict(sim)
        self.norms = objective.norms(reference)
        self.static_crush_m = None if static_crush_m is None else float(static_crush_m)
        #: whether the permanent-set term is in the cost
        self.uses_static_crush = bool(
            self.static_crush_m is not None and getattr(model, "unloading", None) == "plastic"
            and objective.resolved_weights()["xp"] > 0)
        self.barrier_n = self._barrier_on_grid(barrier)
        self.counters = Counters()
        self._rw = objective.residual_weights(self.norms)
        self._mask = reference.weights > 0
        self._rows: tuple | None = None
        #: called with the counters after every population (terminal progress)
        self.progress = None

    @property
    def dim(self) -> int:
        return self.space.dim

    def _barrier_on_grid(self, barrier) -> np.ndarray | None:
        """The measured barrier force on the reference's grid (0 outside its span),
        or None when the objective does not use it."""
        if barrier is None or not self.objective.resolved_weights()["barrier"] > 0:
            return None
        if len(getattr(self.model, "body_names", ())) != 1:
            from ..errors import InputError

            raise InputError(f"model {self.model.name!r}: a barrier-force target needs a "
                             "one-mass barrier model (front-structure, kelvin-*)")
        t, f = (np.asarray(q, dtype=float) for q in barrier)
        return np.interp(self.reference.t, t, f, left=0.0, right=0.0)

    def _barrier_term_rows(self, res) -> np.ndarray:
        return self.objective.barrier_rows(res.force[:, 0], self.barrier_n, self._mask[0],
                                           self.norms)

    def barrier_cost(self, P) -> np.ndarray:
        """The barrier-force term of each parameter set (0 without a measured
        barrier force or its weight): one full run per set."""
        P = np.atleast_2d(P)
        if self.barrier_n is None:
            return np.zeros(P.shape[0])
        res = self.model.simulate_batch(P, time=self.reference.t, step_check="flag",
                                        **self.sim)
        R = self._barrier_term_rows(res)
        return np.where(np.isfinite(R).all(axis=1), (R * R).sum(axis=1), np.inf)

    def _record(self, Z: np.ndarray, costs: np.ndarray, seconds: float) -> None:
        c = self.counters
        c.nfev += Z.shape[0]
        c.calls += 1
        c.kernel_s += seconds
        j = int(np.argmin(costs)) if costs.size else 0
        if costs.size and costs[j] < c.best:
            c.best = float(costs[j])
            c.best_z = Z[j].copy()
        c.history.append((c.nfev, c.best))
        if self.progress is not None:
            self.progress(c)

    def cost(self, Z) -> np.ndarray:
        """Costs of box points ``Z`` (n, dim); inf for runs that went unphysical and for
        points with a non-finite coordinate (never NaN)."""
        Z = np.atleast_2d(np.asarray(Z, dtype=float))
        ok = np.isfinite(Z).all(axis=1)
        costs = np.full(Z.shape[0], np.inf)
        t0 = time.perf_counter()
        every = bool(ok.all())
        if every or ok.any():
            P = self.space.decode(Z if every else Z[ok])
            terms = self.model.objective(P, self.reference, **self.sim)
            c = np.asarray(self.objective.cost(terms, self.norms,
                                               static_crush_m=self.static_crush_m),
                           dtype=float) + self.roughness_cost(P)
            if self.barrier_n is not None:
                c = c + self.barrier_cost(P)
            c = np.where(np.isnan(c), np.inf, c)
            if every:
                costs = c
            else:
                costs[ok] = c
            self.counters.count(terms)
        if not every:
            bad = int((~ok).sum())
            self.counters.penalised += bad
            self.counters.nonfinite += bad
        self._record(Z, costs, time.perf_counter() - t0)
        return costs

    def parameter_cost(self, P) -> np.ndarray:
        """Costs of parameter sets (not box points), not counted."""
        P = np.atleast_2d(P)
        terms = self.model.objective(P, self.reference, **self.sim)
        return (self.objective.cost(terms, self.norms, static_crush_m=self.static_crush_m)
                + self.roughness_cost(P) + self.barrier_cost(P))

    def _roughness_rows(self, P) -> np.ndarray | None:
        """The model's roughness residual rows of parameter sets ``P``, scaled as the
        objective scales its other terms (None for a model without the term)."""
        rows = getattr(self.model, "roughness_rows", None)
        R = None if rows is None else rows(P)
        if R is None:
            return None
        return np.sqrt(self.objective.term_scale(self.norms)) * R

    def roughness_cost(self, P) -> np.ndarray:
        """The roughness term of each parameter set (0 for a model without one;
        :meth:`crashlpm.models.front.FrontStructureModel.roughness_rows`)."""
        P = np.atleast_2d(P)
        R = self._roughness_rows(P)
        return np.zeros(P.shape[0]) if R is None else (R * R).sum(axis=1)

    def _residual_rows(self) -> tuple[int, slice | None, dict]:
        """The bodies, the window's samples as one slice (None when the bodies' windows
        differ or have gaps) and per quantity the test's values and the residual
        factors there (computed once)."""
        if self._rows is None:
            ref, mask = self.reference, self._mask
            cols = np.flatnonzero(mask[0])
            span = None
            if cols.size and (mask == mask[:1]).all() and cols[-1] - cols[0] + 1 == cols.size:
                span = slice(int(cols[0]), int(cols[-1]) + 1)
            sw = np.sqrt(ref.weights)
            rows = {}
            for key, scale in self._rw.items():
                w = sw * scale[:, None]
                q = getattr(ref, key)
                rows[key] = (q, w) if span is None else (q[:, span], w[:, span])
            self._rows = (ref.n_bodies, span, rows)
        return self._rows

    def residuals(self, Z) -> np.ndarray:
        """Least-squares residuals ``(n, n_res)`` of box points, from full runs.

        Rows of sets that went non-finite, diverged or ran with an unstable step
        (and of points with a non-finite coordinate) are
        :data:`RESIDUAL_PENALTY`; see :func:`finite_residuals`.
        """
        Z = np.atleast_2d(np.asarray(Z, dtype=float))
        ok = np.isfinite(Z).all(axis=1)
        P = self.space.decode(np.where(ok[:, None], Z, 0.5))
        t0 = time.perf_counter()
        res = self.model.simulate_batch(P, time=self.reference.t, step_check="flag",
                                        **self.sim)
        parts = []
        nb, span, rows = self._residual_rows()
        for key, (ref_q, w) in rows.items():
            model_q = getattr(res, key)[:, :nb]
            if span is not None:  # one window for every body: a slice, not a gather
                r = (model_q[:, :, span] - ref_q[None]) * w[None]
                parts.append(r.reshape(r.shape[0], -1))
            else:
                parts.append(((model_q - ref_q[None]) * w[None])[:, self._mask])
        if self.uses_static_crush:
            xp = permanent_crush_rows(res.x[:, 0], res.force[:, 0])
            w = self.objective.permanent_set_cost(np.ones(1) + self.static_crush_m,
                                                  self.static_crush_m, self.norms)[0]
            parts.append((np.sqrt(w) * (xp - self.static_crush_m))[:, None])
        rough = self._roughness_rows(P)
        if rough is not None:
            parts.append(rough)
        if self.barrier_n is not None:
            parts.append(self._barrier_term_rows(res))
        R = finite_residuals(np.concatenate(parts, axis=1), res.diverged | ~ok)
        self.counters.count(res, ~ok)
        seconds = time.perf_counter() - t0
        self.counters.nfev += Z.shape[0]
        self.counters.calls += 1
        self.counters.kernel_s += seconds
        return R
