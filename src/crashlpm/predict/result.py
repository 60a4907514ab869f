"""The frozen results of a prediction: one row per speed and mass, and the whole sweep."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from ..metricspec import METRIC_KEYS, MK, MODEL_METRIC_KEYS

__all__ = ["Prediction", "PredictionRow", "METRIC_KEYS"]

#: further metric keys of some models, passed through to the rows
_MODEL_KEYS = MODEL_METRIC_KEYS


@dataclass(frozen=True)
class PredictionRow:
    """One speed and mass of a prediction.

    Attributes
    ----------
    speed_kmh, mass_kg : float
        Impact speed (km/h) and mass (kg) of the first body.
    speed2_kmh, mass2_kg : float or None
        Of the second body, for the models that have one.
    metrics : dict
        The spec's metric keys of the first body's pulse (NaN when undefined,
        all NaN when the run diverged), plus ``restitution``.
    asi_class : str or None
        EN 1317-2 class by ASI (``"A"``, ``"B"``, ``"C"``, ``"none"``).
    model_crush_m : float
        Largest crush coordinate of the run (barrier crush; total crush of
        two vehicles), m.
    model_crush_time_s : float
        Its time after contact, s (NaN when the run diverged).
    flags : dict
        ``diverged``, ``nonfinite``, ``unphysical`` (the engine's guards),
        ``outside_range`` (speed or mass other than calibrated),
        ``extrapolated`` (a piecewise line ran beyond its end, or a front
        beyond the largest crush of the calibration tests) and
        ``implausible`` (a run that did not diverge but gave back more than a
        passive structure can: see
        :func:`crashlpm.predict.guards.plausibility_warnings`).
    extrapolated : tuple of str
        End parameters beyond which the run went (``x3``, ``v3``, ...), and
        ``crush`` where a front went beyond the largest crush of the
        calibration tests.
    warnings : tuple of str
        Plain-language warnings of this row (no row label).
    metrics2 : dict or None
        Metrics of the second body's pulse (occupant, target, compartment)
        where its initial speed is positive.
    calibration_point : bool
        Speed and mass equal to the calibration test's.
    band : dict or None
        ``{metric key: (low, high)}``: the range over the fit's ensemble
        widened by the model-form allowance (the central value, ``metrics``,
        is the best fit's and lies inside), where the fit has an ensemble.
    band_ensemble : dict or None
        ``{metric key: (low, high)}`` over the ensemble alone.
    band_allowance : dict or None
        ``{metric key: half-width}``: the model-form allowance added on each
        side (see :mod:`crashlpm.predict.allowance`), where the fit records
        its calibration tests.
    envelope : str
        ``"inside"`` or ``"outside"`` the largest crush the calibration
        tests reached, each front its own (``"outside"`` for a run that
        diverged: its crush ran past any test's);
        :mod:`crashlpm.predict.envelope`.
    envelope_terms : dict or None
        ``{front: EnvelopeTerm}``: each tested front's crush against its
        tested crush, and the continuations beyond it.
    band_envelope : dict or None
        ``{metric key: (low, high)}`` of the stiffest and softest
        continuations beyond the tested crush, where the row is outside.
    band_clipped : tuple of str
        Metric keys whose band was clipped to the metric's physical domain.
    """

    speed_kmh: float
    mass_kg: float
    speed2_kmh: float | None
    mass2_kg: float | None
    metrics: dict
    asi_class: str | None
    model_crush_m: float
    flags: dict
    model_crush_time_s: float = math.nan
    extrapolated: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    metrics2: dict | None = None
    calibration_point: bool = False
    band: dict | None = None
    band_ensemble: dict | None = None
    band_allowance: dict | None = None
    envelope: str = "inside"
    envelope_terms: dict | None = None
    band_envelope: dict | None = None
    band_clipped: tuple[str, ...] = ()

    @property
    def label(self) -> str:
        return f"{self.speed_kmh:g} km/h, {self.mass_kg:g} kg"

    def to_dict(self) -> dict[str, Any]:
        """``{"speed_kmh", "mass_kg", <metric keys>, "asi_class", "flags", ...}``."""
        out: dict[str, Any] = {"speed_kmh": self.speed_kmh, "mass_kg": self.mass_kg}
        if self.mass2_kg is not None:
            out["mass2_kg"] = self.mass2_kg
        if self.speed2_kmh is not None:
            out["speed2_kmh"] = self.speed2_kmh
        out.update({k: self.metrics.get(k, math.nan) for k in METRIC_KEYS})
        # model-specific keys where the model has them (barrier force, engine, shares)
        out.update({k: self.metrics[k] for k in _MODEL_KEYS if k in self.metrics})
        out[MK.restitution] = self.metrics.get(MK.restitution, math.nan)
        out[MK.asi_class] = self.asi_class
        out["model_crush_m"] = self.model_crush_m
        out["model_crush_time_s"] = self.model_crush_time_s
        out["calibration_point"] = self.calibration_point
        out["flags"] = dict(self.flags)
        out["extrapolated"] = list(self.extrapolated)
        out["envelope"] = self.envelope
        if self.envelope_terms:
            out["envelope_fronts"] = {
                k: {"tested_crush_m": e.tested_m, "crush_m": e.crush_m,
                    "beyond_m": e.beyond_m, "outside": e.outside}
                for k, e in self.envelope_terms.items()}
        out["warnings"] = list(self.warnings)
        if self.metrics2 is not None:
            out["metrics2"] = {k: self.metrics2.get(k, math.nan) for k in METRIC_KEYS}
        if self.band is not None:
            out["band"] = {k: list(v) for k, v in self.band.items()}
        if self.band_ensemble is not None:
            out["band_ensemble"] = {k: list(v) for k, v in self.band_ensemble.items()}
        if self.band_allowance is not None:
            out["band_allowance"] = dict(self.band_allowance)
        if self.band_envelope is not None:
            out["band_envelope"] = {k: list(v) for k, v in self.band_envelope.items()}
        if self.band is not None:
            out["band_clipped"] = list(self.band_clipped)
        return out


@dataclass(frozen=True, eq=False)
class Prediction:
    """A calibrated model's predictions over speeds and masses.

    Attributes
    ----------
    model : str
    model_options : dict
    parameters : dict
        The fit's parameters, SI (as calibrated; not the engine's form of a rule).
    calibrated_speed_kmh, calibrated_mass_kg : float
        Of the calibration test.
    calibrated_range : dict
        ``{"speed_kmh": (lo, hi), "mass_kg": (lo, hi)}``.
    extrapolation : str
        Rule beyond the piecewise lines' ends (see :mod:`crashlpm.predict.rules`).
    calibration_extrapolation : str
        Rule the calibration ran with.
    scheme : str
    dt_s, duration_s : float
        Step and length of every run, s.
    rows : tuple of PredictionRow
        Mass-major: every speed of the first mass, then the next mass.
    warnings : tuple of str
        Every row's warnings, each with its row's label.
    notes : tuple of str
        Facts about the fit that hold for every row (e.g. where a falling
        line would cross zero under ``linear``).
    line_ends : tuple of LineEnd
    source : str
        The fit file.
    batch : BatchResult or None
        The responses of the rows (for plots; not in :meth:`to_dict`).
    ensemble_size : int
        Parameter sets behind the rows' ``band`` (0: no band).
    member_batches : tuple
        The ensemble members' responses, one batch each (for plots).
    tested_crush_m : dict
        ``{front: m}``: each front's largest crush over the calibration
        tests, the edge of the tested envelope the rows' ``envelope``
        compares with (:func:`crashlpm.predict.envelope.tested_crush`).
    """

    model: str
    model_options: dict
    parameters: dict
    calibrated_speed_kmh: float
    calibrated_mass_kg: float
    calibrated_range: dict
    extrapolation: str
    calibration_extrapolation: str
    scheme: str
    dt_s: float
    duration_s: float
    rows: tuple[PredictionRow, ...]
    warnings: tuple[str, ...]
    notes: tuple[str, ...]
    line_ends: tuple
    source: str
    batch: Any = field(default=None, repr=False)
    ensemble_size: int = 0
    member_batches: tuple = field(default=(), repr=False)
    tested_crush_m: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.rows)

    @property
    def ok(self) -> bool:
        """Whether at least one row gave metrics (not every run diverged)."""
        return any(not r.flags["diverged"] for r in self.rows)

    def to_dict(self) -> dict[str, Any]:
        """The ``crashlpm predict --json`` object."""
        return {
            "model": self.model,
            "model_options": dict(self.model_options),
            "parameters": dict(self.parameters),
            "calibrated_speed_kmh": self.calibrated_speed_kmh,
            "calibrated_mass_kg": self.calibrated_mass_kg,
            "calibrated_range": {k: list(v) for k, v in self.calibrated_range.items()},
            "extrapolation": self.extrapolation,
            "calibration_extrapolation": self.calibration_extrapolation,
            "scheme": self.scheme,
            "dt_s": self.dt_s,
            "duration_s": self.duration_s,
            "line_ends": [e.to_dict() for e in self.line_ends],
            "rows": [r.to_dict() for r in self.rows],
            "warnings": list(self.warnings),
            "notes": list(self.notes),
            "source": self.source,
            "ensemble_size": self.ensemble_size,
            "tested_crush_m": dict(self.tested_crush_m),
        }
