"""Throughput of the compiled engine against a plain Python loop.

:func:`run_benchmark` times any model family (``model=``). The default,
``kelvin-piecewise`` (two interior
breakpoints, Munyazikwiye et al.'s model) the way calibration uses it: a population
of parameter sets evaluated by :meth:`Model.evaluator` against a 10 kHz,
0.15 s reference pulse, the seed-000 objective (sum of absolute
acceleration errors over contact..tm) summed inside the kernel. The same
model is then run as a plain Python loop
(:func:`~crashlpm.models.reference.kelvin_piecewise_python`) on a few
sets, in the same process, and both objective values are compared so
that the two really compute the same thing.

Any other family is timed the same way (a population around its typical
parameters, objective in the kernel against its own response) and, in
the same run with calls alternating so that both see the same load,
against ``kelvin-piecewise``: ``relative_to_single`` is its steps/s over
the one-vehicle kernel's. No plain loop exists for those families
(``python_steps_per_second`` is then None).

A model step is one set advanced by one time step; rates are best-of-N
wall-clock figures (the least disturbed run), with the process pinned to
one CPU while it runs (where the platform allows) so that both figures
are single-core figures of the same core.
"""

from __future__ import annotations

import os
import platform
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from .objective import Reference
from .reference import kelvin_piecewise_python
from .registry import get_model
from .runspec import RunSpec

__all__ = ["BenchResult", "run_benchmark", "bench_population"]

#: base parameter set of the benchmark pulse (plausible for a 1739 kg car at 56 km/h)
BASE = {"k1": 2.0e5, "k2": 6.0e5, "k3": 9.0e5, "k4": 2.0e6, "x1": 0.15, "x2": 0.4,
        "x3": 0.75, "c1": 6.0e4, "c2": 4.0e4, "c3": 1.5e4, "c4": 5.0e3, "v1": 4.0,
        "v2": 9.0, "v3": 15.56}


@dataclass(frozen=True)
class BenchResult:
    """Figures of one benchmark run (see :func:`run_benchmark`)."""

    model: str
    options: dict
    scheme: str
    population: int
    samples: int
    dt_s: float
    steps_per_second: float
    steps_per_second_median: float
    python_steps_per_second: float | None
    ratio: float | None
    python_sets: int
    objective_rel_diff: float | None
    first_call_s: float
    repeats: int
    pinned_cpu: int | None
    numba_version: str
    cpu: str
    single_vehicle_steps_per_second: float | None = None
    relative_to_single: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def bench_population(n_sets: int, *, seed: int = 0) -> np.ndarray:
    """``n_sets`` parameter sets around :data:`BASE` (breakpoint order kept)."""
    rng = np.random.default_rng(seed)
    model = get_model("kelvin-piecewise")
    base = model.vector(BASE)
    P = base * rng.uniform(0.6, 1.4, (n_sets, base.size))
    P[:, 4:7] = np.sort(P[:, 4:7], axis=1)
    P[:, 11:14] = np.sort(P[:, 11:14], axis=1)
    P[:, 6] = BASE["x3"]
    P[:, 13] = BASE["v3"]
    return P


def _pin():
    """Pin this process to the CPU it runs on; return (cpu, previous mask) or None."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    try:
        before = os.sched_getaffinity(0)
        cpu = min(before)
        os.sched_setaffinity(0, {cpu})
        return cpu, before
    except OSError:
        return None


def run_benchmark(*, model: str = "kelvin-piecewise", options=None, population: int = 200,
                  duration_s: float = 0.15, rate_hz: float = 1.0e4, scheme: str = "verlet",
                  min_time_s: float = 1.0, python_sets: int = 3, seed: int = 0,
                  pin: bool = True) -> BenchResult:
    """Time the engine and the plain loop on the same model and pulse.

    Parameters
    ----------
    model : str
        Family to time (default ``kelvin-piecewise``, against its plain loop;
        any other against ``kelvin-piecewise``'s kernel in the same run).
    options : mapping, optional
        The family's options (its defaults otherwise).
    population : int
        Parameter sets per kernel call (200, Munyazikwiye et al.'s GA population).
    duration_s, rate_hz : float
        The reference pulse: 0.15 s at 10 kHz (1501 samples).
    scheme : str
        Integration scheme of both (``verlet`` or ``euler-seed``).
    min_time_s : float
        Keep calling the kernel at least this long; the best call counts.
    python_sets : int
        Sets run through the plain loop (each three times, the best counts).
    pin : bool
        Pin the process to one CPU for the measurement (restored after).
    """
    if population < 1 or python_sets < 1 or min_time_s <= 0:
        raise InputError("population, python_sets and min_time_s must be positive")
    if scheme not in ("verlet", "euler-seed"):
        raise InputError(f"the benchmark runs verlet or euler-seed, not {scheme!r}")
    import numba

    pinned = _pin() if pin else None
    try:
        if model != "kelvin-piecewise" or options:
            return _measure_family(get_model(model, **dict(options or {})), population,
                                   duration_s, rate_hz, scheme, min_time_s, seed,
                                   None if pinned is None else pinned[0], numba.__version__)
        return _measure(population, duration_s, rate_hz, scheme, min_time_s, python_sets, seed,
                        None if pinned is None else pinned[0], numba.__version__)
    finally:
        if pinned is not None:
            os.sched_setaffinity(0, pinned[1])


def _measure(population, duration_s, rate_hz, scheme, min_time_s, python_sets, seed, cpu_id,
             numba_version) -> BenchResult:
    model = get_model("kelvin-piecewise")
    mass, v0 = 1739.0, 15.56
    dt = 1.0 / rate_hz
    n = round(duration_s / dt) + 1
    t = np.arange(n) * dt
    spec = RunSpec(mass_kg=mass, speed_mps=v0, time=t, scheme=scheme)
    truth = model.simulate(BASE, spec.with_(scheme="rk4"))
    tm = float(t[int(np.argmax(truth.x))])
    ref = Reference.from_arrays(t, a=truth.a, v=truth.v, x=truth.x, window=(0.0, tm))
    P = bench_population(population, seed=seed)
    ev = model.evaluator(ref, spec, terms="sae_a")
    t0 = time.perf_counter()
    kernel_terms = ev(P)
    first = time.perf_counter() - t0
    times = []
    start = time.perf_counter()
    while time.perf_counter() - start < min_time_s or len(times) < 5:
        t1 = time.perf_counter()
        ev(P)
        times.append(time.perf_counter() - t1)
    steps = population * (n - 1)
    best = steps / min(times)
    median = steps / float(np.median(times))

    names = model.parameter_names
    py_times = []
    diffs = []
    a_ref = ref.a[0].tolist()
    w = ref.weights[0].tolist()
    for j in range(min(python_sets, population)):
        params = dict(zip(names, P[j].tolist()))
        for _ in range(3):
            t1 = time.perf_counter()
            out = kelvin_piecewise_python(params, mass_kg=mass, speed_mps=v0, dt=dt, n=n,
                                          scheme=scheme, a_ref=a_ref, weights=w, store=False)
            py_times.append(time.perf_counter() - t1)
        k = float(kernel_terms.sae_a[j, 0])
        diffs.append(abs(out["sae_a"] - k) / max(abs(k), 1e-300))
    py_rate = (n - 1) / min(py_times)
    return BenchResult(
        model=model.name, options=model.options(), scheme=scheme, population=population,
        samples=n, dt_s=dt,
        steps_per_second=best, steps_per_second_median=median,
        python_steps_per_second=py_rate, ratio=best / py_rate, python_sets=len(diffs),
        objective_rel_diff=float(max(diffs)), first_call_s=first, repeats=len(times),
        pinned_cpu=cpu_id, numba_version=numba_version,
        cpu=platform.processor() or platform.machine() or os.name)


#: second body of each two-body family in the benchmark, kg
_SECOND_MASS = {"occupant": 75.0, "two-vehicle": 1700.0, "double-smd": 500.0}


def family_population(model, n_sets: int, *, seed: int = 0) -> np.ndarray:
    """``n_sets`` parameter sets of ``model`` within +-10 % of its typical set, each
    element's breakpoints kept in order."""
    rng = np.random.default_rng(seed)
    base = model.vector(model.typical())
    P = base * rng.uniform(0.9, 1.1, (n_sets, base.size))
    groups: dict[tuple[str, str], list[int]] = {}
    for i, spec in enumerate(model.specs):
        if spec.kind in ("breakpoint_crush", "breakpoint_speed"):
            groups.setdefault((spec.name.rstrip("0123456789")[:-1], spec.kind), []).append(i)
    for cols in groups.values():
        P[:, cols] = np.sort(P[:, cols], axis=1)
    return P


def _family_setup(model, population, duration_s, rate_hz, scheme, seed):
    """The evaluator of ``model`` against its own typical response, and its population."""
    mass = 1739.0
    dt = 1.0 / rate_hz
    n = round(duration_s / dt) + 1
    t = np.arange(n) * dt
    spec = RunSpec(mass_kg=mass, speed_mps=15.56, time=t, scheme=scheme,
                   mass2_kg=None if model.second_mass is None
                   else _SECOND_MASS.get(model.name, 0.2 * mass),
                   speed2_mps=0.0 if model.second_speed else None)
    truth = spec.with_(scheme="rk4").simulate(model, model.typical(), step_check="flag")
    nb = len(truth.bodies)
    stack = [np.vstack([getattr(b, q) for b in truth.bodies]) for q in ("a", "v", "x")]
    ref = Reference.from_arrays(t, a=stack[0], v=stack[1], x=stack[2],
                                window=(0.0, float(t[int(np.argmax(truth.bodies[0].x))])))
    assert ref.n_bodies == nb
    ev = spec.evaluator(model, ref, terms="sae_a")
    return ev, family_population(model, population, seed=seed), n


def _measure_family(model, population, duration_s, rate_hz, scheme, min_time_s, seed, cpu_id,
                    numba_version) -> BenchResult:
    ev, P, n = _family_setup(model, population, duration_s, rate_hz, scheme, seed)
    one = get_model("kelvin-piecewise")
    ev1, P1, _ = _family_setup(one, population, duration_s, rate_hz, scheme, seed)
    t0 = time.perf_counter()
    ev(P)
    first = time.perf_counter() - t0
    ev1(P1)
    times, times1 = [], []
    start = time.perf_counter()
    while time.perf_counter() - start < min_time_s or len(times) < 5:
        t1 = time.perf_counter()
        ev(P)
        times.append(time.perf_counter() - t1)
        t1 = time.perf_counter()
        ev1(P1)
        times1.append(time.perf_counter() - t1)
    steps = population * (n - 1)
    best, best1 = steps / min(times), steps / min(times1)
    return BenchResult(
        model=model.name, options=model.options(), scheme=scheme, population=population,
        samples=n, dt_s=1.0 / rate_hz, steps_per_second=best,
        steps_per_second_median=steps / float(np.median(times)),
        python_steps_per_second=None, ratio=None, python_sets=0, objective_rel_diff=None,
        first_call_s=first, repeats=len(times), pinned_cpu=cpu_id,
        numba_version=numba_version, cpu=platform.processor() or platform.machine() or os.name,
        single_vehicle_steps_per_second=best1, relative_to_single=best / best1)
