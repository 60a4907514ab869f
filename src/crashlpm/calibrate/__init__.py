"""Calibration: objectives, parameter spaces, optimizers and ``calibrate``.

Modelled on scipy.optimize (one front door, one result object) and pymoo
(problem, algorithm and termination apart; costs of whole populations).
The front door is :func:`calibrate` (a test in, a :class:`Fit` out), which
``import crashlpm`` makes ``crashlpm.calibrate``; the request it builds is
declared in :mod:`crashlpm.calibrate.request`.

The names below are imported from their modules when first used, so that
``crashlpm --help`` (which shows the defaults) does not load scipy, the
models and the optimizer libraries.
"""

from __future__ import annotations

import importlib
import warnings

from .._lazy import lazy_names
from .defaults import DEFAULT_MODEL, DEFAULT_OBJECTIVE, DEFAULT_OPTIMIZER, DEFAULT_WINDOW

__all__ = [
    "calibrate",
    "calibrate_pulses",
    "is_usable",
    "Fit",
    "load_fit",
    "TestReading",
    "CalibrationOptions",
    "DEFAULT_OBJECTIVE",
    "DEFAULT_OPTIMIZER",
    "DEFAULT_WINDOW",
    "DEFAULT_MODEL",
    "DEFAULTS",
    "LOCAL",
    "OBJECTIVES",
    "OPTIMIZERS",
    "WINDOWS",
    "Objective",
    "Outcome",
    "ParameterSpace",
    "Problem",
    "default_bounds",
    "parse_optimizer",
    "resolve_window",
    "run_optimizer",
]

_LAZY = {
    "calibrate": "front",
    "calibrate_pulses": "fit",
    "is_usable": "fit",
    "Fit": "result",
    "load_fit": "result",
    "TestReading": "request",
    "CalibrationOptions": "request",
    "DEFAULTS": "optimizers",
    "LOCAL": "optimizers",
    "OPTIMIZERS": "optimizers",
    "Outcome": "optimizers",
    "parse_optimizer": "optimizers",
    "run_optimizer": "optimizers",
    "OBJECTIVES": "objectives",
    "WINDOWS": "objectives",
    "Objective": "objectives",
    "resolve_window": "objectives",
    "Problem": "problem",
    "ParameterSpace": "space",
    "default_bounds": "space",
}

#: former names: (module, name, what to use instead); removed in crashlpm 0.3
_FORMER = {
    "fit_test": ("session", "fit_test", "crashlpm.calibrate"),
    "CalibrationResult": ("result", "Fit", "crashlpm.Fit"),
}

_lazy_getattr, __dir__ = lazy_names(__name__, _LAZY, globals())


def __getattr__(name: str):
    if name in _FORMER:
        module, attr, instead = _FORMER[name]
        warnings.warn(f"crashlpm.calibrate.{name} is {instead}; the name {name} is removed "
                      "in crashlpm 0.3", FutureWarning, stacklevel=2)
        return getattr(importlib.import_module(f"{__name__}.{module}"), attr)
    return _lazy_getattr(name)
