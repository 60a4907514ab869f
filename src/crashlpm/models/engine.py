"""The population run loop every model shares: check, prepare, run, flag, assemble.

A model (:class:`~crashlpm.models.base.Model`) describes its family through
a few hooks (``_prepare``, ``_kernel``, ``_responses``, ``_step_rates``,
``_energy_ratio``, ``_permanent_set``); the functions here do the rest of a
run the same way for every family, from one
:class:`~crashlpm.models.runspec.RunSpec`:

:func:`run_batch`
    full responses of a population, a
    :class:`~crashlpm.models.results.BatchResult`;
:func:`objective_terms`
    objective sums of a population against packed reference arrays, an
    :class:`~crashlpm.models.results.ObjectiveTerms` (calibration's path);
:func:`step_limit`
    the largest stable step of each set before running.

Not public: use the model's methods.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._compile_notice import install as _install_compile_notice
from ..errors import InputError, ParameterError
from ..metricspec import MK
from .checks import DEFAULT_DT, _check_limit, _check_step_mode, _per_set, scheme_code, time_grid
from .results import BatchResult, ObjectiveTerms
from .runspec import RunSpec
from .stability import StepLimit, stable_step

# the stability kernels have loaded numba: a kernel compiled on this machine for the first
# time says so on a terminal (crashlpm._compile_notice)
_install_compile_notice()

__all__ = ["Prepared", "prepare", "run_flags", "limit_of", "run_batch", "step_limit",
           "objective_terms"]


@dataclass(frozen=True, eq=False)
class Prepared:
    """Kernel inputs of a population (model specific ``args``)."""

    n_sets: int
    masses: np.ndarray   # (n_sets, n_bodies), kg
    speeds: np.ndarray   # (n_sets, n_bodies), m/s
    args: dict


def prepare(model: Any, P: np.ndarray, spec: RunSpec, cache: dict | None = None) -> Prepared:
    """Per-set masses and speeds of ``spec`` checked for ``model``, then the model's
    kernel inputs; ``cache`` keeps the checked masses per population size."""
    ns = P.shape[0]
    if ns == 0:
        raise ParameterError("empty parameter population")
    ext = spec.extrapolation
    if cache is not None and ns in cache:
        return model._prepare(P, *cache[ns], ext)
    mass2_kg, speed2_mps = spec.mass2_kg, spec.speed2_mps
    m1 = _per_set(spec.mass_kg, ns, "mass_kg", mass=True)
    v1 = _per_set(spec.speed_mps, ns, "speed_mps", positive=model.second_speed is False)
    if model.second_mass is None:
        if mass2_kg is not None or speed2_mps is not None:
            raise InputError(f"model {model.name!r} has one mass: mass2/speed2 do not apply")
        m2 = v2 = None
    else:
        if mass2_kg is None:
            raise InputError(f"model {model.name!r} needs mass2_kg ({model.second_mass})")
        m2 = _per_set(mass2_kg, ns, "mass2_kg", mass=True)
        if speed2_mps is not None and not model.second_speed:
            raise InputError(f"model {model.name!r}: speed2 does not apply "
                             "(both bodies start at the impact speed)")
        v2 = None if speed2_mps is None else _per_set(speed2_mps, ns, "speed2_mps",
                                                     positive=False)
    if cache is not None:
        cache[ns] = (m1, v1, m2, v2)
    return model._prepare(P, m1, v1, m2, v2, ext)


def run_flags(last, terms, track, crush_limit_m: float, energy_ratio) -> dict:
    """``diverged``, ``nonfinite``, ``unphysical`` and ``max_crush_m`` of each set from a
    kernel's last state, objective sums and ``track`` rows (max crush, min raw k/c)."""
    _check_limit(crush_limit_m)
    nonfinite = ~np.isfinite(last).all(axis=0) | ~np.isfinite(terms).all(axis=(0, 1))
    nonfinite |= ~np.isfinite(track[0])
    xmax = track[0].copy()
    # a passive model cannot end with more kinetic energy than it started with
    with np.errstate(invalid="ignore", over="ignore"):
        gained = ~(energy_ratio <= 1.1)
    diverged = nonfinite | (xmax > crush_limit_m) | gained
    unphysical = track[1] < 0
    return {"diverged": diverged, "nonfinite": nonfinite, "unphysical": unphysical,
            MK.max_crush_m: xmax}


def limit_of(model: Any, prep: Prepared, dt: float, scheme: str, run, crush_limit_m: float,
             P=None) -> StepLimit:
    """:class:`StepLimit` of a prepared population: ``run = None`` for the
    expected range, or ``(last state, track)`` of a kernel call."""
    w2, rate, parts = model._step_rates(prep, run, crush_limit_m)
    omega = np.sqrt(w2)
    return StepLimit(dt_s=float(dt), scheme=scheme, limit_s=stable_step(omega, rate, scheme),
                     omega_rad_s=omega, rate_1_s=rate,
                     basis="expected" if run is None else "run", parts_fn=parts,
                     parameters=P)


def run_batch(model: Any, P: np.ndarray, spec: RunSpec, *, step_check: str) -> BatchResult:
    """Full responses of the population ``P`` (checked by the model) run as ``spec``."""
    scheme = spec.scheme
    code = scheme_code(scheme)
    _check_step_mode(step_check)
    crush_limit_m = spec.crush_limit_m
    _check_limit(crush_limit_m)
    dtv, n = time_grid(time=spec.time, dt=spec.dt, duration=spec.duration)
    P = model.matrix(P)
    prep = prepare(model, P, spec)
    nb = len(model.body_names)
    ref = np.zeros((nb, 3, n))
    wts = np.zeros((nb, n))
    out, terms, track = model._kernel(prep, ref, wts, code, dtv, n, True, 4)
    t = np.arange(n) * dtv
    x, v, a, f, extra = model._responses(prep, out, t)
    last = out[:, -1]
    flags = run_flags(last, terms, track, crush_limit_m, model._energy_ratio(prep, last))
    after = limit_of(model, prep, dtv, scheme, (last, track), crush_limit_m, P)
    if step_check == "error" and after.unstable.any():
        j = int(np.argmax(after.unstable))
        raise ParameterError(after.message(j, single=P.shape[0] == 1))
    flags["diverged"] = flags["diverged"] | after.unstable
    return BatchResult(
        model=model.name, options=model.options(), parameter_names=model.parameter_names,
        parameters=P, body_names=model.body_names, masses_kg=prep.masses,
        speeds_mps=prep.speeds, t=t, x=x, v=v, a=a, force=f, extra=extra,
        scheme=scheme, dt_s=dtv, extrapolation=spec.extrapolation, **flags,
        unstable=after.unstable, step_limit_s=after.limit_s)


def step_limit(model: Any, params, spec: RunSpec) -> StepLimit:
    """Largest stable step of each set over the expected range, for ``spec``'s step
    (its ``time`` grid, else ``dt``, default 1e-4 s; ``duration`` plays no part)."""
    scheme_code(spec.scheme)
    _check_limit(spec.crush_limit_m)
    if spec.time is not None:
        dtv, _ = time_grid(time=spec.time)
    else:
        dtv = DEFAULT_DT if spec.dt is None else spec.dt
        if not (isinstance(dtv, (int, float)) and math.isfinite(dtv) and dtv > 0):
            raise InputError(f"dt must be a positive number of seconds, got {dtv!r}")
    P = model.matrix(params)
    prep = prepare(model, P, spec)
    return limit_of(model, prep, float(dtv), spec.scheme, None, spec.crush_limit_m, P)


def objective_terms(model: Any, P: np.ndarray, spec: RunSpec, ref: np.ndarray,
                    wts: np.ndarray, weight_sum: np.ndarray, *, code: int, dt: float, n: int,
                    nterm: int, cache: dict | None = None) -> ObjectiveTerms:
    """Objective sums of the population ``P`` against the packed reference ``ref``
    ``(n_bodies, 3, n)`` with weights ``wts`` ``(n_bodies, n)``, one kernel call
    without stored responses; flagged and non-finite sums are ``inf``."""
    crush_limit_m = spec.crush_limit_m
    P = model.matrix(P)
    prep = prepare(model, P, spec, cache=cache)
    out, terms, track = model._kernel(prep, ref, wts, code, dt, n, False, nterm)
    last = out[:, 0]
    flags = run_flags(last, terms, track, crush_limit_m, model._energy_ratio(prep, last))
    unstable = limit_of(model, prep, dt, spec.scheme, (last, track), crush_limit_m, P).unstable
    flags["diverged"] = flags["diverged"] | unstable
    t4 = np.transpose(terms, (2, 0, 1)).copy()  # (n_sets, n_bodies, 4)
    t4[flags["nonfinite"]] = np.inf
    t4[~np.isfinite(t4)] = np.inf
    return ObjectiveTerms(
        sae_a=t4[:, :, 0], sse_x=t4[:, :, 1], sse_v=t4[:, :, 2], sse_a=t4[:, :, 3],
        weight_sum=weight_sum, scheme=spec.scheme, unstable=unstable,
        permanent_set_m=model._permanent_set(prep, track), **flags)
