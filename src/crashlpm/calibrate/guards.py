"""What optimizers see of penalised sets, and what they may return.

A set that diverged, went non-finite or ran with a step beyond the stability
limit costs ``inf`` (:mod:`crashlpm.calibrate.problem`). No optimizer library
is given an ``inf`` or a ``NaN``: :func:`_finite` turns them into the finite
:data:`PENALTY` and caps finite costs at half of it, so the penalty is larger
than any finite cost it could be compared with. :func:`_usable` makes sure
the answer of a run is a point with a finite cost: the optimizer's own, or the
best finite point it evaluated, or a :class:`~crashlpm.errors.CalibrationError`
that says how many sets were penalised and why.

:func:`bound_warnings` is what a fit says of a parameter that ended on a
bound of its search: the bound the search spanned (a log-scale floor, not a
declared 0), and for a bound that is deliberate (a reason in the model's
declaration, :class:`~crashlpm.models.params.ParameterSpec`) or the floor of
a damping, why it is there instead of advice to widen it.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import CalibrationError

__all__ = ["PENALTY", "bound_warnings", "at_bound"]

#: the cost an optimizer library sees for a penalised set
PENALTY = 1e30


#: why a damping's lower bound is above zero, for models that give no reason of their own
DAMPING_FLOOR_REASON = ("a damping's search starts above zero (a log scale cannot reach 0) "
                        "at a value a crash pulse cannot tell from none: the test shows no "
                        "viscous force")


def at_bound(value: float, lo: float, hi: float, *, log: bool) -> str | None:
    """``"lower"``/``"upper"`` when ``value`` is within 0.1 % of its search range (of
    its decades, on a log scale) of that bound, else None."""
    v, a, b = float(value), float(lo), float(hi)
    if log and a > 0 and v > 0:
        v, a, b = math.log(v), math.log(a), math.log(b)
    tol = 1e-3 * (b - a)
    if v - a <= tol:
        return "lower"
    if b - v <= tol:
        return "upper"
    return None


def bound_warnings(space, params) -> list[str]:
    """One line per searched parameter at a bound of its search (see the module).

    Parameters
    ----------
    space : crashlpm.calibrate.space.ParameterSpace
    params : mapping
        The fit's parameters, ``{name: value}`` (SI).
    """
    specs = {s.name: s for s in space.specs}
    scales = space.to_dict()["scales"]
    out = []
    for name, (lo, hi) in space.search_bounds().items():
        v = float(params[name])
        side = at_bound(v, lo, hi, log=scales.get(name) == "log")
        if side is None:
            continue
        spec = specs[name]
        bound = lo if side == "lower" else hi
        unit = "" if spec.unit in ("1", "") else f" {spec.unit}"
        head = f"parameter {name} = {v:.4g}{unit} is at its {side} bound ({bound:.4g}{unit})"
        reason = spec.lower_reason if side == "lower" else spec.upper_reason
        if not reason and side == "lower" and spec.kind == "damping":
            reason = DAMPING_FLOOR_REASON
        if reason:
            out.append(f"{head}; the default bound is deliberate: {reason}")
        else:
            out.append(f"{head}: the best value may lie beyond the search range; widen its "
                       "bounds")
    return out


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
