"""Optimizers over a :class:`~crashlpm.calibrate.problem.Problem`: the front door.

Every optimizer comes from a well-kept library and evaluates whole
populations through the batched kernel (one call per generation):

========== ======================================== ==========================
name       what                                     library
========== ======================================== ==========================
``ga``     genetic algorithm (population 200 as in  pymoo ``GA`` (SBX, PM)
           Munyazikwiye et al. 2018)
``de``     differential evolution                   scipy ``differential_evolution``
``cmaes``  CMA-ES                                   ``cma``
``pso``    particle swarm                           pymoo ``PSO``
``lsq``    trust-region reflective least squares,   scipy ``least_squares``
           multi-start
``slsqp``  sequential quadratic programming (the    scipy ``minimize``
           papers' fmincon comparison)
``ip``     trust-region interior point with bounds  scipy ``minimize(trust-constr)``
========== ======================================== ==========================

``A+B`` runs ``A`` and polishes its best points with the local method ``B``
(``lsq``, ``slsqp`` or ``ip``), e.g. ``cmaes+lsq``: ``B`` starts from ``A``'s
best point and from the cheapest other points ``A`` evaluated that lie at
least :data:`APART` of the box from every start before them, ``B``'s
``starts`` in all; the best end point is the answer. In such a run ``A``
and ``B`` have the defaults of
:data:`~crashlpm.calibrate.settings.STAGE_DEFAULTS` where the settings do
not say otherwise: ``de`` a short search of 2 sets per free parameter
stopped by its convergence test (``tol`` 0.01) or 60 generations, ``lsq``
two starts to ``tol`` 1e-6. Every search keeps its best points and its polish's end points
in an :class:`~crashlpm.calibrate.problem.Archive` (``problem.counters.archive``),
from which the ensemble takes its members.

The settings (:mod:`crashlpm.calibrate.settings`) speak one vocabulary for
every optimizer; the adapters (:mod:`crashlpm.calibrate.adapters`,
:mod:`crashlpm.calibrate.polish`) map it onto each library and return one
:class:`Outcome`. All are reproducible from ``seed``.

Guards (no population member can crash an optimizer or become its answer):
costs of sets that went unphysical (diverged, non-finite, a step beyond the
stability limit) are ``inf``; every library sees instead the finite
:data:`PENALTY` (1e30), and finite costs are capped at half of it, so the
penalty is larger than any finite cost it could be compared with;
least-squares residuals get the same treatment
(:func:`~crashlpm.calibrate.problem.finite_residuals`). If the point an
optimizer returns is penalised, the best finite point it evaluated is taken
instead; if it never evaluated one, :class:`~crashlpm.errors.CalibrationError`
says so with the counts, instead of returning a NaN or diverged "best".
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from ..errors import InputError
from .adapters import GLOBAL_ADAPTERS, Outcome
from .adapters import seed32 as _seed32  # noqa: F401  (the name of earlier releases)
from .guards import PENALTY, _finite, _usable  # noqa: F401  (imported from here before)
from .polish import LOCAL_ADAPTERS
from .problem import Archive
from .settings import (
    DEFAULTS,
    GLOBAL,
    LOCAL,
    OPTIMIZERS,
    legacy_view,
    optimizer_settings,
    stage_settings,
)

__all__ = ["OPTIMIZERS", "GLOBAL", "LOCAL", "DEFAULTS", "Outcome", "run_optimizer",
           "optimizer_settings", "parse_optimizer", "PENALTY"]

_RUNNERS: dict[str, Callable[..., Outcome]] = {**GLOBAL_ADAPTERS, **LOCAL_ADAPTERS}
#: smallest distance (largest coordinate difference in the box) between two polish starts
APART = 0.1


class _Recorded:
    """A problem whose every population cost is also offered to an archive."""

    def __init__(self, problem, archive) -> None:
        self._problem = problem
        self._archive = archive

    def __getattr__(self, name):
        return getattr(self._problem, name)

    def cost(self, Z):
        c = self._problem.cost(Z)
        self._archive.add(Z, c)
        return c


def _one_blas_thread():
    """Limit BLAS to one thread while optimizing.

    The local methods factor small Jacobians (about 2000 x 12) many times;
    a multi-threaded BLAS spends more time starting threads than computing,
    and on a loaded machine one SVD went from 1 ms to 145 ms. The simulation
    kernel does not use BLAS, so nothing is lost.
    """
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")


def parse_optimizer(name: str) -> tuple[str, str | None]:
    """``(global_or_local, polish or None)`` of an optimizer name."""
    parts = str(name).strip().lower().split("+")
    if len(parts) > 2 or any(p not in OPTIMIZERS for p in parts):
        raise InputError(f"unknown optimizer {name!r}; expected {', '.join(OPTIMIZERS)} "
                         "or GLOBAL+LOCAL (e.g. cmaes+lsq)")
    if len(parts) == 2 and parts[1] not in LOCAL:
        raise InputError(f"optimizer {name!r}: the polish after '+' must be one of "
                         f"{', '.join(LOCAL)}")
    return parts[0], (parts[1] if len(parts) == 2 else None)


def _stage(problem, method: str, seed: int, conf: dict[str, Any], **extra) -> tuple:
    t0 = time.perf_counter()
    with _one_blas_thread():
        out = _RUNNERS[method](problem, seed, **conf, **extra)
    return out, {"method": method, "cost": out.cost, "nfev": out.nfev,
                 "iterations": out.nit, "seconds": time.perf_counter() - t0,
                 "termination": out.termination, "status": out.status,
                 "success": out.success,
                 "settings": legacy_view(method, conf, problem.dim)}


def run_optimizer(problem, name: str, *, seed: int = 0,
                  settings: dict[str, Any] | None = None,
                  polish_settings: dict[str, Any] | None = None) -> Outcome:
    """Minimise ``problem`` with optimizer ``name`` (``A`` or ``A+B``).

    Parameters
    ----------
    problem : Problem
    name : str
        See the module table.
    seed : int
        Seed of every random choice (reproducible runs).
    settings, polish_settings : dict, optional
        Overrides of :data:`DEFAULTS` for the first and the polishing stage,
        in the common vocabulary (:mod:`crashlpm.calibrate.settings`).

    Returns
    -------
    Outcome
        Of the whole run: an ``A+B`` run has the better point of its two
        stages, the status, success and message of its last stage, and both
        stages in ``stages``.
    """
    first, polish = parse_optimizer(name)
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    pconf = None
    if polish is None:
        conf = optimizer_settings(first, settings, dim=problem.dim)
    else:
        conf = optimizer_settings(first, stage_settings(first, "global", settings),
                                  dim=problem.dim)
        pconf = optimizer_settings(polish, stage_settings(polish, "polish", polish_settings),
                                   dim=problem.dim)
    n0 = problem.counters.nfev
    archive = Archive()
    problem.counters.archive = archive
    recorded = _Recorded(problem, archive)
    out, st = _stage(recorded, first, int(seed), conf)
    stages = [st]
    if pconf is not None:
        out = _polish(recorded, archive, out, polish, int(seed), pconf, stages)
    return dataclasses.replace(out, nfev=problem.counters.nfev - n0,
                               history=tuple(problem.counters.history), stages=tuple(stages))


def _polish(problem, archive, out: Outcome, method: str, seed: int, conf: dict[str, Any],
            stages: list) -> Outcome:
    """Polish ``out`` with ``method`` from its best point and the other starts."""
    starts = archive.apart(int(conf.get("starts", 1)), distance=APART, first=out.x)
    best, pst = None, None
    nit = 0
    for i, z0 in enumerate(starts):
        pout, st = _stage(problem, method, seed, conf, x0=z0)
        nit += pout.nit
        archive.optima.append((np.asarray(pout.x, float), float(pout.cost),
                               "polish" if i == 0 else f"polish start {i + 1}"))
        if best is None or pout.cost < best.cost:
            best = pout
        if pst is None:
            pst = dict(st)
        else:
            for k in ("nfev", "iterations", "seconds"):
                pst[k] += st[k]
            if pout.cost <= best.cost:
                pst.update({k: st[k] for k in ("termination", "status", "success")})
            pst["cost"] = min(pst["cost"], st["cost"])
    pst["starts"] = len(starts)
    stages.append(pst)
    x, cost = (best.x, best.cost) if best.cost <= out.cost else (out.x, out.cost)
    return dataclasses.replace(best, x=x, cost=cost, nit=out.nit + nit,
                               message=f"{out.message}; polish {best.message}")
