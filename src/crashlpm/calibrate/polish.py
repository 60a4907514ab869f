"""Local optimizers: alone from a screened multi-start, or polishing a global answer.

Each takes the common settings of :mod:`crashlpm.calibrate.settings` and
returns an :class:`~crashlpm.calibrate.adapters.Outcome` carrying scipy's own
``status``, ``success`` and ``message`` of the best start.

========= ======================================= =====================================
name      library                                 mapping
========= ======================================= =====================================
``lsq``   scipy ``least_squares(method="trf")``   max_iterations -> max_nfev (trf
                                                  evaluates the residuals once per
                                                  iteration); tol -> ftol, xtol, gtol
``slsqp`` scipy ``minimize(method="SLSQP")``      max_iterations -> maxiter; tol -> ftol
``ip``    scipy ``minimize(method="trust-constr")`` max_iterations -> maxiter;
                                                  tol -> xtol, gtol
========= ======================================= =====================================

Gradients are forward differences (backward at the upper bound) of step
``fd_step``, computed in one batch of ``dim + 1`` runs. Without a starting
point, a Latin hypercube of ``screen`` points is evaluated and the best
``starts`` of them are started from.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .adapters import Outcome, finish
from .guards import _finite

__all__ = ["LOCAL_ADAPTERS"]


def _fd_points(z: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Forward (or backward at the upper bound) difference points of ``z``."""
    steps = np.where(z + h <= 1.0, h, -h)
    Z = np.repeat(z[None], z.size + 1, axis=0)
    Z[1:] += np.diag(steps)
    return Z, steps


def compress(r: np.ndarray, J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The least-squares problem ``(r, J)`` at one point, in ``dim + 1`` rows.

    ``r`` is the residual vector (``m``, every sample of the window), ``J``
    its Jacobian by rows of parameters, ``(dim, m)``. Returns ``(f, Jf)``,
    ``f`` of length ``dim + 1`` and ``Jf`` ``(dim + 1, dim)``, with
    ``|f|^2 = |r|^2``, ``Jf^T Jf = J J^T`` and ``Jf^T f = J r``, so that the
    Gauss-Newton model ``|r + J^T p|^2`` is the same for every step ``p``:
    scipy's trust-region reflective method (its cost, gradient, Jacobian
    scaling and steps) cannot tell the two apart, but factors a ``(dim + 1)
    x dim`` matrix per iteration instead of one of thousands of rows. From
    the eigen-decomposition ``J J^T = V L V^T``: ``Jf = [L^(1/2) V^T; 0]``,
    ``f = [L^(-1/2) V^T J r; |r - projection on the span of J^T|]``;
    directions ``J`` cannot see (eigenvalues below 1e-14 of the largest)
    are rows of zeros.
    """
    dim = J.shape[0]
    lam, V = np.linalg.eigh(J @ J.T)
    g = V.T @ (J @ r)
    top = float(lam[-1]) if lam.size else 0.0
    keep = lam > max(top, 0.0) * 1e-14
    root = np.sqrt(np.where(keep, lam, 1.0))
    u = np.where(keep, g / root, 0.0)
    rest = max(float(r @ r) - float(u @ u), 0.0)
    f = np.append(u, math.sqrt(rest))
    Jf = np.zeros((dim + 1, dim))
    Jf[:dim] = np.where(keep, root, 0.0)[:, None] * V.T
    return f, Jf


def _starts(problem, seed: int, starts: int, screen: int, x0: np.ndarray | None):
    if x0 is not None:
        return [np.clip(np.asarray(x0, float), 0.0, 1.0)]
    from .sampling import latin_hypercube

    Z = latin_hypercube(problem.dim, int(screen), np.random.default_rng(seed))
    c = problem.cost(Z)
    order = np.argsort(c)
    return [Z[j] for j in order[: int(starts)]]


def run_lsq(problem, seed, starts, screen, max_iterations, tol, fd_step, x0=None
            ) -> Outcome:
    from scipy.optimize import least_squares

    from .problem import finite_residuals

    n0 = problem.counters.nfev
    loss = "soft_l1" if problem.objective.name == "sae-accel" else "linear"
    scale = 1.0
    if loss == "soft_l1":  # L1 for errors above 1 % of the test's peak acceleration
        scale = 0.01 * float(np.max(np.abs(problem.reference.a)))
    begin = _starts(problem, seed, starts, screen, x0)
    best: tuple[float, Any, str, int] = (math.inf, begin[0], "no start reached a finite cost",
                                         -1)
    nit = 0
    for z0 in begin:
        cache: dict[str, Any] = {}

        def fun(z, cache=cache):
            Z, steps = _fd_points(z, fd_step)
            R = finite_residuals(problem.residuals(Z))
            J = (R[1:] - R[0]) / steps[:, None]
            cache["z"] = z.copy()
            if loss != "linear":
                cache["J"] = J
                return R[0]
            f, Jf = compress(R[0], J)  # the same steps, a factorisation dim + 1 rows tall
            cache["J"] = Jf.T
            return f

        def jac(z, cache=cache, fun=fun):
            if "z" not in cache or not np.array_equal(cache["z"], z):
                fun(z)
            return cache["J"].T

        res = least_squares(fun, z0, jac=jac, bounds=(0.0, 1.0), method="trf", loss=loss,
                            f_scale=scale, max_nfev=int(max_iterations), x_scale="jac",
                            ftol=float(tol), xtol=float(tol), gtol=float(tol))
        nit += int(res.nfev)
        c = float(problem.cost(res.x[None])[0])
        if c < best[0]:
            best = (c, res.x, str(res.message), int(res.status))
    status = best[3]
    termination = ("converged" if status > 0 else
                   "max_iterations" if status == 0 else "failed")
    return finish(problem, "lsq", best[1], nit, status, status > 0,
                  f"least_squares trf ({loss}): {best[2]}", termination, n0)


#: scipy.optimize.minimize's status of a run stopped by its iteration limit
_LIMIT_STATUS = {"SLSQP": 9, "trust-constr": 0}


def _scalar_local(problem, method, name, seed, starts, screen, max_iterations, tol,
                  fd_step, x0=None) -> Outcome:
    from scipy.optimize import Bounds, minimize

    def fg(z):
        Z, steps = _fd_points(z, fd_step)
        c = _finite(problem.cost(Z))
        return float(c[0]), (c[1:] - c[0]) / steps

    n0 = problem.counters.nfev
    begin = _starts(problem, seed, starts, screen, x0)
    best: tuple[float, Any, str, bool, int] = (
        math.inf, begin[0], "no start reached a finite cost", False, -1)
    nit = 0
    opts: dict[str, Any] = {"maxiter": int(max_iterations)}
    if method == "SLSQP":
        opts["ftol"] = float(tol)
    else:
        opts.update(xtol=float(tol), gtol=float(tol))
    for z0 in begin:
        res = minimize(fg, z0, jac=True, method=method, bounds=Bounds(0.0, 1.0),
                       options=dict(opts))
        nit += int(getattr(res, "nit", 0))
        zr = np.clip(np.nan_to_num(np.asarray(res.x, float), nan=0.5), 0, 1)
        c = float(problem.cost(zr[None])[0])
        if c < best[0]:
            best = (c, zr, str(res.message), bool(res.success), int(res.status))
    ok, status = best[3], best[4]
    termination = ("converged" if ok else
                   "max_iterations" if status == _LIMIT_STATUS[method] else "failed")
    return finish(problem, name, best[1], nit, status, ok, f"{method}: {best[2]}",
                  termination, n0)


def run_slsqp(problem, seed, starts, screen, max_iterations, tol, fd_step, x0=None
              ) -> Outcome:
    return _scalar_local(problem, "SLSQP", "slsqp", seed, starts, screen, max_iterations,
                         tol, fd_step, x0)


def run_ip(problem, seed, starts, screen, max_iterations, tol, fd_step, x0=None) -> Outcome:
    return _scalar_local(problem, "trust-constr", "ip", seed, starts, screen,
                         max_iterations, tol, fd_step, x0)


LOCAL_ADAPTERS = {"lsq": run_lsq, "slsqp": run_slsqp, "ip": run_ip}
