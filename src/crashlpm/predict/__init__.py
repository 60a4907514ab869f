"""Prediction: a model calibrated at one speed, run at other speeds and masses (spec section 6).

Front door :func:`predict` (a fit in, a :class:`Prediction` out: one row of
pulse metrics per speed and mass, with warnings wherever a row lies outside
the calibrated range or a guard acted), which ``import crashlpm`` makes
``crashlpm.predict``. The rule beyond the ends of the piecewise lines is a
named option (:data:`EXTRAPOLATIONS`):

``"linear"``        Munyazikwiye et al. 2018, Eq. 6: the end segments continue;
``"hold"``          the end values hold beyond both ends;
``"linear-floor"``  (default) linear, except that beyond the upper end a
                    line never falls below its end value: a falling end
                    segment is held, a rising one continues.

See :mod:`crashlpm.calibrate.rules` and ``docs/prediction.md``.

>>> from crashlpm.predict import predict
>>> fit = {"model": "kelvin-linear", "parameters": {"k": 1.0e6, "c": 0.0},
...        "mass_kg": 1500.0, "speed_kmh": 56.0}
>>> p = predict(fit, speeds_kmh=[28, 56])
>>> [round(r.metrics["max_crush_m"], 4) for r in p.rows]   # v0 sqrt(m/k)
[0.3012, 0.6025]

The package imports the models (numba) only when :func:`predict` or
:func:`load_fit` is called, so command modules may import it at start-up.
"""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from .._lazy import lazy_names

if TYPE_CHECKING:
    from .result import Prediction

__all__ = [
    "predict",
    "Prediction",
    "PredictionRow",
    "EXTRAPOLATIONS",
    "DEFAULT_EXTRAPOLATION",
    "LineEnd",
    "line_ends",
    "Fit",
    "load_fit",
    "read_fit",
    "load_parameters",
    "positive_number",
    "parse_list",
    "TABLE_COLUMNS",
    "csv_text",
]

_LAZY = {
    "Prediction": "sweep",
    "PredictionRow": "sweep",
    "parse_list": "table",
    "TABLE_COLUMNS": "table",
    "csv_text": "table",
}
#: names that live one layer down, in calibration
_CALIBRATE = {"EXTRAPOLATIONS": "rules", "DEFAULT_EXTRAPOLATION": "rules", "LineEnd": "rules",
              "line_ends": "rules", "Fit": "result", "read_fit": "fitfile",
              "load_parameters": "fitfile", "positive_number": "fitfile"}

_lazy_getattr, __dir__ = lazy_names(__name__, _LAZY, globals())


def __getattr__(name: str) -> Any:
    if name in _CALIBRATE:
        return getattr(importlib.import_module(f"crashlpm.calibrate.{_CALIBRATE[name]}"), name)
    if name == "FitInput":
        warnings.warn("crashlpm.predict.FitInput is crashlpm.Fit; the name FitInput is "
                      "removed in crashlpm 0.3", FutureWarning, stacklevel=2)
        from ..calibrate.result import Fit

        return Fit
    return _lazy_getattr(name)


def load_fit(fit, *, source: str | None = None):
    """A :class:`~crashlpm.calibrate.Fit` from a path, a mapping or a Fit
    (:func:`crashlpm.calibrate.result.load_fit`)."""
    from ..calibrate.result import load_fit as load

    return load(fit, source=source)


def predict(fit, *, speeds_kmh: float | Sequence[float] | None = None,
            speeds_mps: float | Sequence[float] | None = None,
            masses_kg: float | Sequence[float] | None = None,
            points: Sequence[tuple[float, float]] | None = None,
            extrapolation: str | None = None,
            speed2_kmh: float | None = None, speed2_mps: float | None = None,
            mass2_kg: float | None = None, duration_s: float | None = None,
            scheme: str | None = None, dt_s: float | None = None,
            crush_limit_m: float | None = None, band: bool = True) -> Prediction:
    """Run a calibrated model at other speeds and masses.

    Parameters
    ----------
    fit : Fit, str, PathLike or mapping
        A :class:`~crashlpm.calibrate.Fit`, or a fit file (``crashlpm fit``'s,
        or one written by hand with ``model``, ``parameters``, ``mass_kg`` and
        ``speed_kmh``) or its content.
    speeds_kmh, speeds_mps : float or sequence of float
        Impact speeds of the first body, km/h or m/s (> 0; one of them).
    masses_kg : float or sequence of float, optional
        Masses of the first body, kg (default: the fit's). With several
        speeds and masses every combination is run (mass-major).
    points : sequence of (mass_kg, speed_kmh) pairs, optional
        Instead of ``speeds_kmh`` and ``masses_kg``: the runs as given, in order.
    extrapolation : {"linear-floor", "linear", "hold"}, optional
        Rule beyond the piecewise lines' ends (default ``linear-floor``,
        :data:`~crashlpm.calibrate.rules.DEFAULT_EXTRAPOLATION`).
    speed2_kmh, speed2_mps, mass2_kg : float, optional
        Second body (occupant, target vehicle, compartment): default the
        fit's. The speed only for ``two-vehicle`` (default 0: parked).
    duration_s : float, optional
        Length of every run, s (default 0.2 s, or three times the fit's model
        tm scaled by ``sqrt(m / m_cal)`` when that is longer).
    scheme : {"verlet", "euler-seed", "rk4"}, optional
        Default: the calibration's.
    dt_s : float, optional
        Step, s (default: the fit's ``dt_s``, else 1e-4 s).
    crush_limit_m : float, optional
        Crush beyond which a run counts as diverged (default 3 m).
    band : bool
        Run the fit's ensemble too (when it has one) and give every row a
        ``band``, ``{metric key: (low, high)}`` over the ensemble.

    Returns
    -------
    Prediction
        A row per speed and mass (``speed_kmh``, ``mass_kg``, the metrics,
        ``band``, ``flags``, ``extrapolated``, ``envelope``), its ``warnings``;
        rows that diverged have NaN metrics and a warning (never an exception).

    Raises
    ------
    InputError, FormatError, ParameterError
        for a bad fit file or bad options (naming which).

    Examples
    --------
    >>> import crashlpm
    >>> fit = {"model": "kelvin-linear", "parameters": {"k": 1.0e6, "c": 0.0},
    ...        "mass_kg": 1500.0, "speed_kmh": 56.0}
    >>> round(crashlpm.predict(fit, speeds_kmh=56).rows[0].metrics["max_crush_m"], 4)
    0.6025
    """
    from .sweep import predict as run

    return run(fit, speeds_kmh=speeds_kmh, speeds_mps=speeds_mps, masses_kg=masses_kg,
               points=points, extrapolation=extrapolation, speed2_kmh=speed2_kmh,
               speed2_mps=speed2_mps, mass2_kg=mass2_kg, duration_s=duration_s,
               scheme=scheme, dt_s=dt_s, crush_limit_m=crush_limit_m, band=band)
