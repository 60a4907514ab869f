"""The calibrated model as a value: :class:`Fit`, and the fit file it round-trips.

The fit file (JSON) holds the spec's keys: ``model``, ``parameters``
(name -> SI value), ``objective``, ``cost``, ``optimizer``, ``seed``,
``nfev``, ``elapsed_s``, ``metrics_test``, ``metrics_model``, ``mass_kg``,
``speed_kmh`` and the input's provenance, plus what a report or a
prediction needs (model options, window, scheme, history, the conditioned
test pulse, ...). A :class:`Fit` is that content, checked: ``to_dict``
gives back exactly what ``from_dict`` was given (keys it does not know
too), and its methods are what one does with a calibrated model
(:meth:`Fit.predict`, :meth:`Fit.simulate`, :meth:`Fit.report`,
:meth:`Fit.save`).

>>> from crashlpm.calibrate import Fit
>>> fit = Fit.from_dict({"model": "kelvin-linear", "parameters": {"k": 1.0e6, "c": 0.0},
...                      "mass_kg": 1500.0, "speed_kmh": 54.0})
>>> round(fit.simulate(speed_kmh=54.0).max_crush_m, 4)   # v0 sqrt(m/k)
0.5809
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..metricspec import MK
from .fitfile import STATUS, run_settings, speed_in_mps, status_of

__all__ = ["Fit", "CalibrationResult", "FIT_FORMAT", "load_fit", "STATUS", "speed_in_mps",
           "run_settings", "status_of", "calibration_tests", "calibration_text"]

#: version of the fit-file layout
FIT_FORMAT = 1


def _plain(obj: Any) -> Any:
    """``obj`` as the JSON file holds it: numpy values converted, NaN/inf as null."""
    from ..io import dumps_json

    return json.loads(dumps_json(obj, indent=None))


@dataclass(frozen=True, eq=False, repr=False)
class Fit:
    """A calibrated model: the content of a fit file, checked, with what one does with it.

    Make one with :func:`crashlpm.calibrate` (from a test), :meth:`from_dict`
    or :func:`load_fit` (a fit file, or its content). The attributes read
    the file's keys; a key the file lacks reads as ``None`` (``{}`` for the
    metrics, ``[]`` for ``warnings``).

    Attributes
    ----------
    model : str
        Registry name of the model (:meth:`get_model` gives the model itself).
    parameters : dict
        ``{name: SI value}`` in the model's order; :attr:`x` is the same as
        an ndarray, :attr:`parameter_names` the names.
    mass_kg, speed_kmh, speed_mps : float
        Of the calibration test's first body.
    mass2_kg, speed2_kmh : float or None
        Of the second body, where the model has one.
    cost : float or None
        Objective at the best parameters (``fun`` is the same).
    status : int
        scipy's meaning (:data:`STATUS`): 0 converged, 1 stopped at a
        limit, -1 failed.
    success : bool
        Whether the optimizer's own status says it converged (``status``
        0) and the best run is physical; a hand-written fit is ``True``.
    nit, nfev : int or None
        Generations or iterations, and model evaluations.
    quality : dict or None
        The fit in words: ``nrmse_accel`` (RMS of ``a_model - a_test`` over
        the window divided by the test's peak ``|a|``), its ``scale`` and
        ``words`` (good / fair / poor).
    warnings : list of str
        What a user should know (parameters at a bound, ...).
    metrics_test, metrics_model : dict
        Pulse metrics of the test and of the model (spec keys).
    iso18571 : dict or None
        ISO/TS 18571 rating of the model against the test, where computed.
    ensemble : list or None
        Parameter sets nearly as good as the best, where kept.
    test_pulse : dict or None
        The conditioned test pulse from contact (``t_s``, ``a_mps2``,
        ``v_mps``, ``x_m``), decimated where that changes no sample by more
        than 0.5 % of the pulse's range: a report needs nothing else.
    source : str
        The fit file's path, or ``"<fit>"``.
    """

    data: Mapping[str, Any] = field(repr=False)
    source: str = "<fit>"
    _checked: dict = field(init=False, repr=False, default_factory=dict)

    def __post_init__(self) -> None:
        from .fitfile import check_fit

        if not isinstance(self.data, Mapping):
            raise InputError(f"{self.source}: a fit is an object (a mapping), "
                             f"got {type(self.data).__name__}")
        raw = dict(self.data)
        checked = check_fit(raw, self.source)  # before NaN becomes null: named as NaN
        object.__setattr__(self, "data", _plain(raw))
        object.__setattr__(self, "_checked", checked)

    # -- making one ---------------------------------------------------------------
    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str | None = None) -> Fit:
        """The fit of a fit file's content (checked; keys it does not know are kept).

        Raises
        ------
        InputError, FormatError, ParameterError
            naming ``source``: missing or malformed keys, unknown model or
            option, unknown, missing or invalid parameters.
        """
        return cls(data=data, source=source or "<fit>")

    def to_dict(self) -> dict[str, Any]:
        """The fit file's content: exactly what :meth:`from_dict` was given."""
        return copy.deepcopy(dict(self.data))

    def replace(self, **keys: Any) -> Fit:
        """A new fit with some of the file's keys set (``None`` removes a key)."""
        d = self.to_dict()
        for k, v in keys.items():
            if v is None:
                d.pop(k, None)
            else:
                d[k] = v
        return Fit(data=d, source=self.source)

    def save(self, path) -> Path:
        """Write the fit file to ``path`` (atomically); the path written."""
        from ..io import write_json_atomic

        return write_json_atomic(path, self.data)

    def __eq__(self, other: object) -> bool:
        """Two fits are equal when their fit files are (wherever they came from)."""
        if not isinstance(other, Fit):
            return NotImplemented
        return self.data == other.data

    __hash__ = None  # type: ignore[assignment]  (a fit holds mutable mappings)

    def __repr__(self) -> str:
        mt, mm = self.metrics_test, self.metrics_model
        tests = calibration_tests(self.data)
        parts = [f"model={self.model!r}", calibration_text(tests)]
        if self.cost is not None:
            obj = (self.data.get("objective") or {}).get("name")
            parts.append(f"cost={self.cost:.4g}" + (f" ({obj})" if obj else ""))
            parts.append(f"success={self.success}")
        # test/model of every calibration test (the first's from the top-level keys)
        each = [(mt, mm)] + [(t.get("metrics_test") or {}, t.get("metrics_model") or {})
                             for t in tests[1:]]
        for key, lab, unit in ((MK.max_crush_m, "Cm", "m"), (MK.peak_accel_g, "peak", "g")):
            cells = []
            for (a, b), t in zip(each, tests):
                b = b.get(key)
                if isinstance(b, (int, float)):
                    a = a.get(key)
                    at = f" ({float(t['speed_kmh']):.4g} km/h)" if len(tests) > 1 else ""
                    cells.append((f"{a:.3g}/" if isinstance(a, (int, float)) else "")
                                 + f"{b:.3g}{at}")
            if cells:
                parts.append(f"{lab} {', '.join(cells)} {unit}")
        if self.warnings:
            parts.append(f"{len(self.warnings)} warnings")
        return f"Fit({', '.join(parts)})"

    def members(self) -> tuple[Fit, ...]:
        """The ensemble's members other than the best set, each a fit of its own.

        A member is a parameter set of the fit's model, or of another form of
        it where the member names its own ``model_options`` (a model-form
        alternative: another rate law or unloading curve that fits the tests
        as well). Each member's fit has the member's ``parameters``, options
        and ``cost``, and no ensemble of its own; everything else (masses,
        speeds, the calibration record) is the fit's, but for what only the
        fit itself shows (its test pulse, search history and stages). A
        member's ``weight``, where the ensemble gives one, is kept under
        ``member_weight``.
        """
        out = []
        base = self.replace(ensemble=None, test_pulse=None, history=None, stages=None)
        for m in self.ensemble or ():
            if not isinstance(m, Mapping) or "parameters" not in m or m.get("origin") == "best":
                continue
            keys: dict[str, Any] = {"parameters": dict(m["parameters"])}
            if isinstance(m.get("model_options"), Mapping):
                keys["model_options"] = dict(m["model_options"])
            if m.get("cost") is not None:
                keys["cost"] = m["cost"]
            if m.get("weight") is not None:
                keys["member_weight"] = m["weight"]
            out.append(base.replace(**keys))
        return tuple(out)

    # -- the model ----------------------------------------------------------------
    def get_model(self):
        """The calibrated model (:class:`crashlpm.models.Model`) with the fit's options."""
        return self._checked["model"]

    @property
    def model(self) -> str:
        return self.data["model"]

    @property
    def model_options(self) -> dict:
        return self.get_model().options()

    @property
    def parameters(self) -> dict[str, float]:
        return dict(self._checked["parameters"])

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return tuple(self._checked["parameters"])

    @property
    def x(self) -> np.ndarray:
        """The parameters as a vector, in :attr:`parameter_names` order (SI)."""
        return np.array(list(self._checked["parameters"].values()), dtype=float)

    @property
    def units(self) -> dict[str, str]:
        return {s.name: s.unit for s in self.get_model().specs}

    # -- the calibration test -----------------------------------------------------
    mass_kg = property(lambda self: self._checked["mass_kg"])
    speed_kmh = property(lambda self: self._checked["speed_kmh"])
    mass2_kg = property(lambda self: self._checked["mass2_kg"])
    speed2_kmh = property(lambda self: self._checked["speed2_kmh"])
    scheme = property(lambda self: self._checked["scheme"],
                      doc="Integration scheme the calibration ran.")
    extrapolation = property(lambda self: self._checked["extrapolation"],
                             doc="Line-end rule the calibration ran with.")
    dt_s = property(lambda self: self._checked["dt_s"],
                    doc="The calibration's sample step, s (None for a hand-written fit).")

    @property
    def speed_mps(self) -> float:
        return self.speed_kmh / 3.6

    @property
    def calibrated_range(self) -> dict[str, tuple[float, float]]:
        """``{"speed_kmh": (lo, hi), "mass_kg": (lo, hi)}``."""
        return dict(self._checked["calibrated_range"])

    def _get(self, key: str, default: Any = None) -> Any:
        v = self.data.get(key)
        return default if v is None else copy.deepcopy(v)

    metrics_test = property(lambda self: self._get("metrics_test", {}))
    metrics_model = property(lambda self: self._get("metrics_model", {}))
    metrics_test2 = property(lambda self: self._get("metrics_test2"))
    metrics_model2 = property(lambda self: self._get("metrics_model2"))
    provenance = property(lambda self: self._get("provenance", {}))
    test_pulse = property(lambda self: self._get("test_pulse"))
    iso18571 = property(lambda self: self._get("iso18571"))
    ensemble = property(lambda self: self._get("ensemble"))
    warnings = property(lambda self: self._get("warnings", []))
    quality = property(lambda self: self._get("quality"))

    # -- the optimizer's record (scipy.optimize's names where there is one) -------
    cost = property(lambda self: self._get("cost"))
    fun = property(lambda self: self._get("cost"), doc="The cost (scipy's name).")
    objective = property(lambda self: self._get("objective", {}))
    optimizer = property(lambda self: self._get("optimizer"))
    seed = property(lambda self: self._get("seed"))
    nfev = property(lambda self: self._get("nfev"))
    nit = property(lambda self: self._get("generations"),
                   doc="Generations or iterations (scipy's name).")
    generations = property(lambda self: self._get("generations"))
    elapsed_s = property(lambda self: self._get("elapsed_s"))
    kernel_s = property(lambda self: self._get("kernel_s"))
    overhead_s = property(lambda self: self._get("overhead_s"))
    termination = property(lambda self: self._get("termination"))
    message = property(lambda self: self._get("message", ""))
    history = property(lambda self: [tuple(h) for h in self._get("history", [])])
    stages = property(lambda self: tuple(self._get("stages", [])))
    settings = property(lambda self: tuple(self._get("optimizer_settings", [])))
    space = property(lambda self: self._get("space", {}))

    @property
    def window_s(self) -> tuple[float, float] | None:
        w = self.data.get("window_s")
        return None if w is None else (float(w[0]), float(w[1]))

    @property
    def status(self) -> int:
        s = self.data.get("status")
        if isinstance(s, int) and not isinstance(s, bool):
            return s
        if self.cost is None:  # a hand-written fit: nothing was searched
            return 0
        return status_of(self.termination, self.cost)

    @property
    def success(self) -> bool:
        s = self.data.get("success")
        return True if s is None else bool(s)

    @property
    def extra(self) -> dict[str, Any]:
        """``dt_s``, ``penalised_sets`` and ``unstable_step_sets`` of the file."""
        return {k: self.data[k] for k in ("dt_s", "penalised_sets", "unstable_step_sets")
                if k in self.data}

    # -- running it ---------------------------------------------------------------
    def simulation_settings(self, *, mass_kg: float | None = None,
                            speed_kmh: float | None = None, speed_mps: float | None = None,
                            mass2_kg: float | None = None, speed2_kmh: float | None = None,
                            speed2_mps: float | None = None) -> dict[str, float]:
        """Masses and speeds of one run: ``mass_kg``, ``speed_mps`` and, for a model
        with a second body, ``mass2_kg`` and (two-vehicle) ``speed2_mps``.

        What is not given is the calibration test's; a two-vehicle fit
        without a second speed has a parked target (0).

        Raises
        ------
        InputError
            for a second body the model does not have, or a second mass the
            model needs and neither the fit nor the call gives.
        """
        model = self.get_model()
        v1 = speed_in_mps(speed_kmh, speed_mps)
        v2 = speed_in_mps(speed2_kmh, speed2_mps, name="speed2")
        if model.second_mass is not None:  # the fit's second body, unless given
            mass2_kg = self.mass2_kg if mass2_kg is None else mass2_kg
            if v2 is None and model.second_speed and self.speed2_kmh is not None:
                v2 = self.speed2_kmh / 3.6
        return run_settings(model, mass_kg=self.mass_kg if mass_kg is None else mass_kg,
                            speed_mps=self.speed_mps if v1 is None else v1,
                            mass2_kg=mass2_kg, speed2_mps=v2, source=self.source)

    @property
    def default_dt_s(self) -> float:
        """Step of a run: the calibration's, else 1e-4 s."""
        from ..models import DEFAULT_DT

        return self.dt_s or DEFAULT_DT

    def default_duration_s(self, mass_kg: float | None = None) -> float:
        """Length of a run: 0.2 s, or three times the model's tm at calibration
        scaled by ``sqrt(mass / calibration mass)`` when that is longer."""
        from ..models import DEFAULT_DURATION

        tm = self.metrics_model.get(MK.time_of_max_crush_s)
        if isinstance(tm, (int, float)) and math.isfinite(tm) and tm > 0:
            scale = math.sqrt((mass_kg or self.mass_kg) / self.mass_kg)
            return max(DEFAULT_DURATION, round(3.0 * tm * scale, 3))
        return DEFAULT_DURATION

    def simulate(self, *, speed_kmh: float | None = None, speed_mps: float | None = None,
                 mass_kg: float | None = None, mass2_kg: float | None = None,
                 speed2_kmh: float | None = None, speed2_mps: float | None = None,
                 extrapolation: str | None = None, scheme: str | None = None,
                 dt_s: float | None = None, duration_s: float | None = None, time=None,
                 crush_limit_m: float | None = None):
        """One run of the calibrated model (default: at the calibration test).

        Parameters
        ----------
        speed_kmh, speed_mps : float, optional
            Impact speed of the first body (one of them).
        mass_kg, mass2_kg, speed2_kmh, speed2_mps : float, optional
            See :meth:`simulation_settings`.
        extrapolation : {"linear-floor", "linear", "hold"}, optional
            Rule beyond the piecewise lines' ends (default
            :data:`crashlpm.calibrate.rules.DEFAULT_EXTRAPOLATION`,
            the same as :func:`crashlpm.predict` and the report).
        scheme : str, optional
            Default: the calibration's.
        dt_s, duration_s : float, optional
            Step and length, s (default :attr:`default_dt_s` and
            :meth:`default_duration_s`); or ``time``, sample times from 0.
        crush_limit_m : float, optional
            Crush beyond which the run counts as diverged (default 3 m).

        Returns
        -------
        crashlpm.models.SimulationResult
        """
        from ..models import DEFAULT_CRUSH_LIMIT
        from .rules import DEFAULT_EXTRAPOLATION, simulate_with_rule

        run = self.simulation_settings(mass_kg=mass_kg, speed_kmh=speed_kmh,
                                       speed_mps=speed_mps, mass2_kg=mass2_kg,
                                       speed2_kmh=speed2_kmh, speed2_mps=speed2_mps)
        timing: dict[str, Any] = {"time": time} if time is not None else {
            "dt": dt_s or self.default_dt_s,
            "duration": duration_s or self.default_duration_s(run["mass_kg"])}
        return simulate_with_rule(
            self.get_model(), self.parameters,
            extrapolation=DEFAULT_EXTRAPOLATION if extrapolation is None else extrapolation,
            scheme=scheme or self.scheme,
            crush_limit_m=DEFAULT_CRUSH_LIMIT if crush_limit_m is None else crush_limit_m,
            **run, **timing)

    def predict(self, **options: Any):
        """:func:`crashlpm.predict.predict` of this fit (the same keywords)."""
        from ..predict import predict

        return predict(self, **options)

    def report(self, out=None, **options: Any):
        """Write the HTML report of this fit to ``out`` and return its path; without
        ``out``, the :class:`~crashlpm.report.fit_report.FitReport` (HTML text and
        figures). ``options`` are those of
        :func:`~crashlpm.report.fit_report.build_fit_report`."""
        from ..report.fit_report import build_fit_report, write_report

        if out is None:
            return build_fit_report(self, **options)
        return write_report(self, out, **options)


#: the calibration's result is a :class:`Fit` (the former name)
CalibrationResult = Fit


def load_fit(fit, *, source: str | None = None) -> Fit:
    """A :class:`Fit` from a fit file's path, its content (a mapping) or a Fit.

    Raises
    ------
    InputError, FormatError, ParameterError
        naming the file: missing file, bad JSON, missing or malformed keys,
        unknown model or option, unknown, missing or invalid parameters.
    """
    from .fitfile import read_fit

    if isinstance(fit, Fit):
        return fit
    if isinstance(fit, Mapping):
        return Fit.from_dict(fit, source=source)
    if hasattr(fit, "to_dict") and not isinstance(fit, (str, Path)):
        return Fit.from_dict(fit.to_dict(), source=source)
    where = str(fit)
    return Fit.from_dict(read_fit(where), source=where)


def calibration_tests(data: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The calibration tests of a fit file's content, in order: its ``tests`` (a fit
    of several tests), else one test of its top-level ``mass_kg`` and ``speed_kmh``
    (a one-test or hand-written fit). Each a dict with at least ``speed_kmh`` and
    ``mass_kg``, and ``path``, ``channel``, ``metrics_test``, ``metrics_model``
    where the file has them."""
    out = []
    for t in data.get("tests") or ():
        if isinstance(t, Mapping) and all(
                isinstance(t.get(k), (int, float)) and not isinstance(t.get(k), bool)
                for k in ("speed_kmh", "mass_kg")):
            out.append(dict(t))
    if out:
        return out
    prov = data.get("provenance") if isinstance(data.get("provenance"), Mapping) else {}
    one = {"speed_kmh": float(data["speed_kmh"]), "mass_kg": float(data["mass_kg"]),
           "path": prov.get("path"), "channel": prov.get("channel")}
    for k in ("metrics_test", "metrics_model"):
        if isinstance(data.get(k), Mapping):
            one[k] = dict(data[k])
    return [one]


def _and(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def calibration_text(tests) -> str:
    """The calibration tests in words: ``"56 km/h, 1500 kg"``, ``"56 and 64 km/h,
    1500 kg"``, or ``"56 km/h at 1500 kg and 64 km/h at 1600 kg"`` when the masses
    differ (``tests``: :func:`calibration_tests`)."""
    speeds = [f"{float(t['speed_kmh']):.4g}" for t in tests]
    masses = list(dict.fromkeys(f"{float(t['mass_kg']):g}" for t in tests))
    if len(masses) == 1:
        return f"{_and(list(dict.fromkeys(speeds)))} km/h, {masses[0]} kg"
    return _and([f"{v} km/h at {float(t['mass_kg']):g} kg" for v, t in zip(speeds, tests)])
