"""Optimizer settings: one vocabulary for every optimizer.

Every optimizer is configured with the same words, whatever its library
calls them; each adapter (:mod:`crashlpm.calibrate.adapters`,
:mod:`crashlpm.calibrate.polish`) maps them onto its library:

=================== ============================================================
setting             meaning
=================== ============================================================
``pop_size``        population: the number of parameter sets per generation
                    (global methods)
``max_generations`` most generations (global methods)
``max_iterations``  most iterations of each start (local methods)
``tol``             convergence tolerance, in the library's own sense
                    (see docs/calibration.md); ``0`` turns a pymoo
                    convergence test off
``init``            ``de``'s starting population: ``latinhypercube`` of the
                    box, or ``pulse``, around the test's own force-crush
                    curve (:mod:`crashlpm.calibrate.start`; models with
                    tabulated force nodes, otherwise a Latin hypercube)
=================== ============================================================

The seed is not a setting: it is ``run_optimizer(seed=...)`` (``--seed``),
and each adapter hands it to its library.

The libraries' own spellings (``n_gen``, ``maxiter``, ``popsize``,
``ftol``, ``tolfun``, ``max_nfev``) are still accepted for one release, with
a :class:`DeprecationWarning`; ``popsize`` of ``de`` was scipy's multiplier
of the number of free parameters and is converted to the count it meant.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["DEFAULTS", "DEPRECATED", "GLOBAL", "LOCAL", "OPTIMIZERS", "PerParameter",
           "STAGE_DEFAULTS", "optimizer_settings", "stage_settings", "legacy_view"]

GLOBAL = ("ga", "de", "cmaes", "pso")
LOCAL = ("lsq", "slsqp", "ip")
OPTIMIZERS = GLOBAL + LOCAL


@dataclass(frozen=True)
class PerParameter:
    """A population given per free parameter: ``factor * dim`` sets, at least ``least``."""

    factor: int
    least: int = 5

    def count(self, dim: int) -> int:
        return max(self.least, int(self.factor) * max(1, int(dim)))

    def __str__(self) -> str:
        return f"{self.factor} x the free parameters"


#: default settings per optimizer, in the common vocabulary
DEFAULTS: dict[str, dict[str, Any]] = {
    "ga": {"pop_size": 200, "max_generations": 300, "tol": 0.0, "period": 30},
    "de": {"pop_size": PerParameter(10), "max_generations": 300, "tol": 1e-8,
           "mutation": (0.5, 1.0), "recombination": 0.9, "init": "pulse"},
    "cmaes": {"pop_size": 24, "max_generations": 400, "tol": 1e-10, "sigma0": 0.3,
              "restarts": 0},
    "pso": {"pop_size": 60, "max_generations": 300, "tol": 0.0, "period": 30},
    "lsq": {"starts": 4, "screen": 256, "max_iterations": 200, "tol": 1e-8, "fd_step": 1e-4},
    "slsqp": {"starts": 4, "screen": 256, "max_iterations": 200, "tol": 1e-6,
              "fd_step": 1e-4},
    "ip": {"starts": 2, "screen": 256, "max_iterations": 200, "tol": 1e-8, "fd_step": 1e-4},
}

#: defaults that differ in a ``global+local`` run (``de+lsq``), where the user's settings
#: do not say otherwise: the global stage only has to find the basin (a short search
#: stopped by its convergence test), the local stage polishes its best points
STAGE_DEFAULTS: dict[str, dict[str, dict[str, Any]]] = {
    "global": {"de": {"pop_size": PerParameter(2), "max_generations": 60, "tol": 0.01}},
    "polish": {"lsq": {"starts": 2, "tol": 1e-6}, "slsqp": {"starts": 2},
               "ip": {"starts": 2}},
}

#: the libraries' own spellings, accepted for one release: optimizer -> {old: new}
DEPRECATED: dict[str, dict[str, str]] = {
    "ga": {"n_gen": "max_generations", "ftol": "tol"},
    "pso": {"n_gen": "max_generations", "ftol": "tol"},
    "de": {"maxiter": "max_generations", "popsize": "pop_size"},
    "cmaes": {"maxiter": "max_generations", "popsize": "pop_size", "tolfun": "tol"},
    "lsq": {"max_nfev": "max_iterations"},
    "slsqp": {"maxiter": "max_iterations"},
    "ip": {"maxiter": "max_iterations"},
}

#: settings that count something: at least this (per optimizer where it differs)
_COUNTS = {"pop_size": 2, "max_generations": 1, "max_iterations": 1, "period": 1,
           "restarts": 0, "starts": 1, "screen": 1, ("de", "pop_size"): 5}
#: real-valued settings: (lowest, highest, whether each end itself is allowed)
_REALS = {"tol": (0.0, math.inf, True, True), "sigma0": (0.0, 1.0, False, True),
          "fd_step": (0.0, 0.5, False, True), "recombination": (0.0, 1.0, True, True),
          "mutation": (0.0, 2.0, True, False)}
#: settings that name a choice: the names allowed
_CHOICES = {"init": ("latinhypercube", "pulse")}


def _unknown(name: str) -> InputError:
    return InputError(f"unknown optimizer {name!r}; expected {', '.join(OPTIMIZERS)} "
                      "or GLOBAL+LOCAL (e.g. cmaes+lsq)")


def optimizer_settings(name: str, overrides: dict[str, Any] | None = None, *,
                       dim: int | None = None) -> dict[str, Any]:
    """Default settings of ``name`` updated by ``overrides``, in the common vocabulary.

    Parameters
    ----------
    name : str
        One optimizer (``de``, not ``de+lsq``).
    overrides : dict, optional
        Settings to change; unknown keys and bad values are an
        :class:`~crashlpm.errors.InputError`. A deprecated spelling warns
        (:class:`DeprecationWarning`) and is translated.
    dim : int, optional
        The number of free parameters. Given, a population per parameter
        (the ``de`` default, or ``de``'s deprecated ``popsize``) becomes its
        count.
    """
    if name not in DEFAULTS:
        raise _unknown(name)
    out = dict(DEFAULTS[name])
    old = DEPRECATED.get(name, {})
    given: dict[str, str] = {}
    for k, v in (overrides or {}).items():
        key = k
        if k in old:
            key = old[k]
            warnings.warn(f"optimizer {name}: setting {k!r} is deprecated, use {key!r}"
                          + (" (a count of parameter sets, not a multiplier)"
                             if (name, k) == ("de", "popsize") else ""),
                          DeprecationWarning, stacklevel=3)
            if (name, k) == ("de", "popsize"):
                _check_setting(name, k, v, least=1)
                v = PerParameter(int(v))
        elif k == "seed":
            raise InputError(f"optimizer {name}: the seed is not a setting: give it with "
                             "--seed (calibrate(seed=...), a manifest's seed key)")
        elif k not in out:
            raise InputError(f"optimizer {name}: unknown setting {k!r} "
                             f"(settings: {', '.join(out)})")
        if key in given:
            # both spellings (a fit file's optimizer_settings has both): fine if they agree
            a, b = out[key], v
            if dim is not None:
                a, b = (x.count(dim) if isinstance(x, PerParameter) else x for x in (a, b))
            if _same(a, b):
                continue
            raise InputError(f"optimizer {name}: {given[key]!r} and {k!r} both set {key!r} "
                             f"to different values ({out[key]!r}, {v!r})")
        given[key] = k
        out[key] = v
    for k, v in out.items():
        if not isinstance(v, PerParameter):
            _check_setting(name, k, v)
    if "starts" in out and out["starts"] > out["screen"]:
        raise InputError(f"optimizer {name}: starts ({out['starts']}) must not exceed "
                         f"screen ({out['screen']})")
    if dim is not None and isinstance(out.get("pop_size"), PerParameter):
        out["pop_size"] = out["pop_size"].count(dim)
    return out


def stage_settings(name: str, role: str, overrides: dict[str, Any] | None = None
                   ) -> dict[str, Any]:
    """``overrides`` with the :data:`STAGE_DEFAULTS` of ``name`` in ``role``
    (``global`` or ``polish``) added where the user set neither spelling."""
    given = dict(overrides or {})
    new_of = DEPRECATED.get(name, {})
    said = {new_of.get(k, k) for k in given}
    extra = {k: v for k, v in STAGE_DEFAULTS.get(role, {}).get(name, {}).items()
             if k not in said}
    return {**extra, **given}


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def legacy_view(name: str, settings: dict[str, Any], dim: int) -> dict[str, Any]:
    """``settings`` with the deprecated spellings added beside the new ones.

    The fit file's ``optimizer_settings`` keeps its old keys for one release
    (JSON keys are added, never renamed).
    """
    out = dict(settings)
    for old, new in DEPRECATED.get(name, {}).items():
        if new not in settings or old in out:
            continue
        v = settings[new]
        if (name, old) == ("de", "popsize"):
            if isinstance(v, PerParameter):
                v = v.factor
            elif int(v) % max(1, dim) == 0:
                v = int(v) // max(1, dim)
            else:
                continue
        out[old] = v
    return out


def _check_setting(name: str, key: str, value: Any, *, least: int | None = None) -> None:
    """Refuse a setting value the library would reject obscurely or ignore."""
    where = f"optimizer {name}: setting {key}"
    if key in _CHOICES:
        if value not in _CHOICES[key]:
            raise InputError(f"{where} must be one of {', '.join(_CHOICES[key])}, "
                             f"got {value!r}")
        return
    counts = key in _COUNTS or least is not None
    if counts:
        if least is None:
            least = _COUNTS.get((name, key), _COUNTS[key])
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < least:
            raise InputError(f"{where} must be an integer >= {least}, got {value!r}")
        return
    lo, hi, lo_in, hi_in = _REALS.get(key, (-math.inf, math.inf, True, True))
    vals = value if key == "mutation" and isinstance(value, (list, tuple)) else (value,)
    for v in vals:
        ok = (isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
              and math.isfinite(v) and (v >= lo if lo_in else v > lo)
              and (v <= hi if hi_in else v < hi))
        if not ok:
            raise InputError(f"{where} must be a number in {'[' if lo_in else '('}{lo:g}, "
                             f"{hi:g}{']' if hi_in else ')'}, got {value!r}")
    if key == "mutation" and (len(vals) not in (1, 2) or (len(vals) == 2 and vals[0] >= vals[1])):
        raise InputError(f"{where} must be a number or a pair (low, high), low < high, "
                         f"got {value!r}")
