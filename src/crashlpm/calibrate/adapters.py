"""Adapters of the global optimizers: the common settings onto each library.

Each adapter takes the problem, the seed and the settings of
:mod:`crashlpm.calibrate.settings` (common vocabulary), calls its library,
and returns one :class:`Outcome`. ``status``, ``success`` and ``message``
are the library's own; ``termination`` is read from the library's own
structured status (scipy's ``success`` and ``nit``, the pymoo criterion
that fired, cma's stop conditions), never guessed from its message text.

======= ================================ =========================================
name    library                          mapping
======= ================================ =========================================
``ga``  pymoo ``GA`` (SBX, PM)           pop_size, max_generations -> n_max_gen,
                                         tol -> ftol (0: no convergence test)
``pso`` pymoo ``PSO``                    as ``ga``
``de``  scipy ``differential_evolution`` pop_size -> popsize = pop_size / dim
                                         when it divides, otherwise an initial
                                         Latin hypercube of pop_size sets;
                                         init = pulse: a population around the
                                         test's own force-crush curve
                                         (:mod:`crashlpm.calibrate.start`);
                                         max_generations -> maxiter; tol -> tol
``cmaes`` ``cma``                        pop_size -> popsize, max_generations ->
                                         maxiter, tol -> tolfun
======= ================================ =========================================
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .guards import _finite, _usable

__all__ = ["Outcome", "GLOBAL_ADAPTERS", "finish", "seed32"]

#: terminations that mean the library stopped at its budget, not at convergence
BUDGET = ("max_generations", "max_iterations", "max_evaluations")


@dataclass(frozen=True)
class Outcome:
    """What an optimizer returned, in box coordinates.

    Attributes
    ----------
    x : ndarray
        Best point of the box ``[0, 1]^dim``.
    cost : float
        Its cost (the problem's objective).
    nfev : int
        Model evaluations (parameter sets simulated).
    nit : int
        Generations or iterations.
    status : int or str
        The library's own status: scipy's integer ``status`` where it has
        one, cma's stop conditions, the pymoo criterion that fired,
        ``success``/``maxiter`` for scipy's differential evolution.
    success : bool
        Whether the library reports success (it converged, not ran out of
        budget) and the cost is finite.
    message : str
        The library's own termination message.
    termination : str
        Why it stopped, in one word for every library: ``converged``,
        ``stagnation``, ``max_generations``, ``max_iterations``,
        ``max_evaluations``, ``callback``.
    history : tuple of (int, float)
        Best cost after each population evaluation, against nfev.
    stages : tuple of dict
        Per stage of a ``global+local`` run: method, cost, nfev, iterations,
        seconds, termination, status, success, settings.
    """

    x: np.ndarray
    cost: float
    nfev: int
    nit: int
    status: int | str
    success: bool
    message: str
    termination: str
    history: tuple[tuple[int, float], ...] = ()
    stages: tuple[dict, ...] = field(default_factory=tuple)

    @property
    def z(self) -> np.ndarray:
        """``x`` (the name of earlier releases)."""
        return self.x


def seed32(seed: int) -> int:
    """A seed for libraries that want 1 .. 2**31 - 2."""
    return int(seed) % (2**31 - 2) + 1


def finish(problem, method, x, nit, status, success, message, termination, n0) -> Outcome:
    """The :class:`Outcome` of a run that began at ``n0`` evaluations.

    Its point is the library's answer, or the best finite point evaluated
    when that answer was penalised (:func:`~crashlpm.calibrate.guards._usable`).
    """
    x, cost = _usable(problem, x, method)
    return Outcome(x=np.asarray(x, dtype=float), cost=cost,
                   nfev=problem.counters.nfev - n0, nit=int(nit), status=status,
                   success=bool(success) and math.isfinite(cost), message=str(message),
                   termination=termination)


# -- pymoo ------------------------------------------------------------------------------

def _pymoo(problem, algorithm, seed: int, max_generations: int, tol: float, period: int
           ) -> Outcome:
    from pymoo.core.problem import Problem as PymooProblem
    from pymoo.optimize import minimize
    from pymoo.termination.default import DefaultSingleObjectiveTermination
    from pymoo.termination.max_gen import MaximumGenerationTermination

    class _P(PymooProblem):
        def __init__(self):
            super().__init__(n_var=problem.dim, n_obj=1, xl=0.0, xu=1.0)

        def _evaluate(self, X, out, *args, **kwargs):
            out["F"] = _finite(problem.cost(X))

    n0 = problem.counters.nfev
    if tol > 0:
        term = DefaultSingleObjectiveTermination(ftol=tol, period=period,
                                                 n_max_gen=max_generations,
                                                 n_max_evals=10**12)
    else:
        term = MaximumGenerationTermination(max_generations)
    res = minimize(_P(), algorithm, termination=term, seed=seed32(seed), verbose=False,
                   save_history=False)
    nit = int(res.algorithm.n_gen) - 1 if res.algorithm.n_gen else 0
    # which of pymoo's criteria fired (each keeps its progress, >= 1 when met); pymoo
    # runs on a copy of the termination, kept by the algorithm
    done = res.algorithm.termination
    if isinstance(done, MaximumGenerationTermination):
        fired = {"max_gen": done.has_terminated()}
    else:
        fired = {"ftol": done.f.has_terminated(), "xtol": done.x.has_terminated(),
                 "max_gen": done.max_gen.has_terminated()}
    status = ",".join(k for k, v in fired.items() if v) or "stopped"
    if fired.get("ftol") or fired.get("xtol"):
        termination = "converged"
    elif fired.get("max_gen"):
        termination = "max_generations"
    else:
        termination = "stagnation"
    name = type(algorithm).__name__
    return finish(problem, name.lower(), res.X, nit, status, termination == "converged",
                    f"pymoo {name}: {nit} generations, stopped by {status}", termination, n0)


def run_ga(problem, seed, pop_size, max_generations, tol, period) -> Outcome:
    from pymoo.algorithms.soo.nonconvex.ga import GA

    return _pymoo(problem, GA(pop_size=int(pop_size), eliminate_duplicates=False), seed,
                  int(max_generations), float(tol), int(period))


def run_pso(problem, seed, pop_size, max_generations, tol, period) -> Outcome:
    from pymoo.algorithms.soo.nonconvex.pso import PSO

    return _pymoo(problem, PSO(pop_size=int(pop_size)), seed, int(max_generations),
                  float(tol), int(period))


# -- scipy differential evolution -------------------------------------------------------

def run_de(problem, seed, pop_size, max_generations, tol, mutation, recombination,
           init="latinhypercube") -> Outcome:
    from scipy.optimize import differential_evolution

    from .start import pulse_population

    def f(x):  # scipy passes (dim, S) when vectorized
        return _finite(problem.cost(np.asarray(x).T))

    n0 = problem.counters.nfev
    dim, n = problem.dim, int(pop_size)
    popsize = max(1, n // dim)
    start = pulse_population(problem, max(5, n), seed) if init == "pulse" else None
    if start is not None:  # the test's own force-crush curve (crashlpm.calibrate.start)
        popsize, init = 1, start
    elif max(5, popsize * dim) == n:  # scipy's own count and Latin hypercube
        init = "latinhypercube"
    else:
        from .sampling import latin_hypercube

        popsize = 1
        init = latin_hypercube(dim, n, np.random.default_rng(seed))
    res = differential_evolution(
        f, [(0.0, 1.0)] * dim, popsize=popsize, maxiter=int(max_generations),
        tol=float(tol), mutation=tuple(mutation) if isinstance(mutation, (list, tuple))
        else float(mutation), recombination=float(recombination), seed=int(seed),
        vectorized=True, updating="deferred", polish=False, init=init)
    nit = int(res.nit)
    if res.success:
        status, termination = "success", "converged"
    elif nit >= int(max_generations):
        status, termination = "maxiter", "max_generations"
    else:  # scipy stops early only for its evaluation budget or a callback; we set neither
        status, termination = "stopped", "max_evaluations"
    return finish(problem, "de", res.x, nit, status, bool(res.success), res.message,
                    termination, n0)


# -- cma --------------------------------------------------------------------------------

#: cma's stop conditions, by what they mean
_CMA_CONVERGED = {"tolfun", "tolx", "tolfunhist", "tolfunrel", "ftarget", "tolflatfitness"}
_CMA_BUDGET = {"maxiter": "max_generations", "maxfevals": "max_evaluations"}


def run_cmaes(problem, seed, pop_size, max_generations, tol, sigma0, restarts) -> Outcome:
    import cma

    rng = np.random.default_rng(seed)
    n0 = problem.counters.nfev
    best_z, best_f, nit, stop = None, math.inf, 0, {}
    for r in range(int(restarts) + 1):
        x0 = rng.uniform(0.2, 0.8, problem.dim) if r else np.full(problem.dim, 0.5)
        pop = int(pop_size) * (2**r)
        es = cma.CMAEvolutionStrategy(
            x0, float(sigma0),
            {"bounds": [0.0, 1.0], "seed": seed32(seed + r), "popsize": pop,
             "maxiter": int(max_generations), "tolfun": float(tol), "tolx": 1e-9,
             "verbose": -9, "verb_log": 0, "verb_disp": 0})
        while not es.stop():
            X = np.asarray(es.ask())
            es.tell(list(X), _finite(problem.cost(X)).tolist())
            nit += 1
        if es.result.fbest < best_f:
            best_f, best_z = es.result.fbest, np.asarray(es.result.xbest)
        stop = dict(es.stop())  # the last run's stop conditions
    keys = set(stop)
    if keys & _CMA_CONVERGED:
        termination = "converged"
    elif keys & set(_CMA_BUDGET):
        termination = next(v for k, v in _CMA_BUDGET.items() if k in keys)
    else:
        termination = "stagnation"
    message = "cma: " + ", ".join(f"{k}={v}" for k, v in stop.items())
    return finish(problem, "cmaes", best_z, nit, ",".join(stop) or "stopped",
                    termination == "converged", message, termination, n0)


GLOBAL_ADAPTERS = {"ga": run_ga, "de": run_de, "cmaes": run_cmaes, "pso": run_pso}
