"""What optimizers see of penalised sets, and what they may return.

A set that diverged, went non-finite or ran with a step beyond the stability
limit costs ``inf`` (:mod:`crashlpm.calibrate.problem`). No optimizer library
is given an ``inf`` or a ``NaN``: :func:`_finite` turns them into the finite
:data:`PENALTY` and caps finite costs at half of it, so the penalty is larger
than any finite cost it could be compared with. :func:`_usable` makes sure
the answer of a run is a point with a finite cost: the optimizer's own, or the
best finite point it evaluated, or a :class:`~crashlpm.errors.CalibrationError`
that says how many sets were penalised and why.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import CalibrationError

__all__ = ["PENALTY"]

#: the cost an optimizer library sees for a penalised set
PENALTY = 1e30


def _finite(costs: np.ndarray) -> np.ndarray:
    """Costs an optimizer library can compare: NaN/inf -> :data:`PENALTY`, finite
    costs capped at ``PENALTY / 2`` (so the penalty is above any of them)."""
    c = np.asarray(costs, dtype=float)
    return np.where(np.isfinite(c), np.minimum(c, 0.5 * PENALTY), PENALTY)


def _usable(problem, z, method: str) -> tuple[np.ndarray, float]:
    """``(z, cost)`` of an optimizer's answer, or of the best finite point it
    evaluated when the answer is missing, non-finite or penalised.

    Raises
    ------
    CalibrationError
        when no point evaluated so far had a finite cost.
    """
    z = None if z is None else np.asarray(z, dtype=float).ravel()
    cost = math.inf
    if z is not None and z.size == problem.dim and np.isfinite(z).all():
        cost = float(problem.cost(z[None])[0])
    if math.isfinite(cost):
        return z, cost
    c = problem.counters
    if c.best_z is not None and math.isfinite(c.best):
        zb = np.asarray(c.best_z, dtype=float)
        return zb, float(problem.cost(zb[None])[0])
    raise CalibrationError(
        f"optimizer {method}: no parameter set gave a usable run: all {c.nfev} sets tried "
        f"were penalised ({c.nonfinite} went NaN or infinite, {c.unstable} ran with the time "
        f"step beyond the stability limit, {c.diverged} diverged: crush beyond the limit or "
        "energy gained); check the bounds, the mass and speed, and the test's sample step")
