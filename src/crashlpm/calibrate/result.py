"""The frozen result of a calibration and the fit file it writes.

The fit file (JSON) holds the spec's keys: ``model``, ``parameters``
(name -> SI value), ``objective``, ``cost``, ``optimizer``, ``seed``,
``nfev``, ``elapsed_s``, ``metrics_test``, ``metrics_model``, ``mass_kg``,
``speed_kmh`` and the input's provenance, plus what a report or a
prediction needs (model options, window, scheme, history, ...).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import __version__

__all__ = ["CalibrationResult", "FIT_FORMAT"]

#: version of the fit-file layout
FIT_FORMAT = 1


def _thin(history, n: int = 200) -> list[list[float]]:
    """At most ``n`` points of a convergence history, always with its ends."""
    h = list(history)
    if len(h) <= n:
        return [[int(a), float(b)] for a, b in h]
    idx = np.unique(np.linspace(0, len(h) - 1, n).round().astype(int))
    return [[int(h[i][0]), float(h[i][1])] for i in idx]


@dataclass(frozen=True, eq=False)
class CalibrationResult:
    """A calibrated model, how it was found and how well it fits.

    Attributes
    ----------
    model : str
        Registry name of the model.
    model_options : dict
        Options the model was built with (breakpoints, contact, unloading).
    parameters : dict
        Best parameters, ``{name: SI value}``.
    units : dict
        SI unit of each parameter.
    objective : dict
        Objective name and weights.
    window_s : tuple of float
        Calibration window, s from contact.
    cost : float
        Objective at the best parameters.
    optimizer : str
    settings : dict
        Settings of each optimizer stage.
    seed : int
    nfev : int
        Model evaluations.
    generations : int
        Generations or iterations of the optimizer(s).
    elapsed_s : float
        Wall time of the optimization, s.
    kernel_s : float
        Time inside the simulation kernel, s.
    overhead_s : float
        The rest: the optimizer library's own time, s.
    termination : str
    message : str
    success : bool
    history : tuple of (int, float)
        Best cost against evaluations.
    stages : tuple of dict
    mass_kg, speed_kmh : float
        Of the calibration test (first body).
    mass2_kg, speed2_kmh : float or None
        Of the second body, where the model has one.
    scheme : str
        Integration scheme used in calibration.
    extrapolation : str
        Rule beyond the piecewise lines' ends used in calibration.
    metrics_test, metrics_model : dict
        Pulse metrics of the test and of the calibrated model (spec keys).
    provenance : dict
        Input file, channels, filter, contact, software version.
    space : dict
        Free and fixed parameters, bounds and scales searched.
    extra : dict
        Further keys of the fit file: ``dt_s`` (the test's sample step, s),
        ``penalised_sets`` (sets the optimizer tried that cost ``inf``:
        diverged, non-finite or with an unstable step) and
        ``unstable_step_sets`` (of those, the ones whose step was beyond the
        stability limit, see :mod:`crashlpm.models.stability`).
    """

    model: str
    model_options: dict
    parameters: dict
    units: dict
    objective: dict
    window_s: tuple[float, float]
    cost: float
    optimizer: str
    settings: tuple
    seed: int
    nfev: int
    generations: int
    elapsed_s: float
    kernel_s: float
    overhead_s: float
    termination: str
    message: str
    success: bool
    history: tuple
    stages: tuple
    mass_kg: float
    speed_kmh: float
    mass2_kg: float | None
    speed2_kmh: float | None
    scheme: str
    extrapolation: str
    metrics_test: dict
    metrics_model: dict
    provenance: dict
    space: dict
    metrics_test2: dict | None = None
    metrics_model2: dict | None = None
    extra: dict = field(default_factory=dict)

    # scipy-like aliases
    @property
    def x(self) -> dict:
        return self.parameters

    @property
    def fun(self) -> float:
        return self.cost

    def to_dict(self) -> dict[str, Any]:
        """The fit file's content."""
        out = {
            "crashlpm_fit": FIT_FORMAT,
            "crashlpm_version": __version__,
            "model": self.model,
            "model_options": dict(self.model_options),
            "parameters": dict(self.parameters),
            "units": dict(self.units),
            "objective": dict(self.objective),
            "window_s": list(self.window_s),
            "cost": self.cost,
            "optimizer": self.optimizer,
            "optimizer_settings": list(self.settings),
            "seed": self.seed,
            "nfev": self.nfev,
            "generations": self.generations,
            "elapsed_s": self.elapsed_s,
            "kernel_s": self.kernel_s,
            "overhead_s": self.overhead_s,
            "termination": self.termination,
            "message": self.message,
            "success": self.success,
            "mass_kg": self.mass_kg,
            "speed_kmh": self.speed_kmh,
            "scheme": self.scheme,
            "extrapolation": self.extrapolation,
            "calibrated_range": {"speed_kmh": [self.speed_kmh, self.speed_kmh],
                                 "mass_kg": [self.mass_kg, self.mass_kg]},
            "metrics_test": dict(self.metrics_test),
            "metrics_model": dict(self.metrics_model),
            "history": _thin(self.history),
            "stages": list(self.stages),
            "space": dict(self.space),
            "provenance": dict(self.provenance),
        }
        if self.mass2_kg is not None:
            out["mass2_kg"] = self.mass2_kg
        if self.speed2_kmh is not None:
            out["speed2_kmh"] = self.speed2_kmh
        if self.metrics_test2 is not None:
            out["metrics_test2"] = dict(self.metrics_test2)
            out["metrics_model2"] = dict(self.metrics_model2 or {})
        out.update(self.extra)
        return out
