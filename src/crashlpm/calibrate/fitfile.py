"""Reading and checking fit files (and plain parameter files).

A fit file is the JSON that ``crashlpm fit`` writes (:meth:`Fit.to_dict
<crashlpm.calibrate.result.Fit.to_dict>`). A file written by hand with
only ``model``, ``parameters`` (name -> SI value), ``mass_kg`` and
``speed_kmh`` is valid too; everything else has a default:

=====================  ===============================================
key                    default when absent
=====================  ===============================================
``model_options``      inferred from the parameter names
                       (``"options"`` is accepted as well)
``mass2_kg``           none (models with a second body then need it given)
``speed2_kmh``         none (two-vehicle: a parked target)
``calibrated_range``   the calibration speed and mass, each
                       +- :data:`RANGE_TOLERANCE`
``scheme``             ``"verlet"``
``extrapolation``      ``"linear"`` (the rule calibration ran with)
``dt_s``               none (the caller's default step)
``metrics_model``      none
=====================  ===============================================

Light (json and the error classes only): command modules import it at
start-up; :func:`check_fit` imports the models when it is called.
"""

from __future__ import annotations

import json
import math
import numbers
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import FormatError, InputError
from ..spelling import spell

__all__ = ["load_parameters", "positive_number", "finite_number", "read_fit", "check_fit",
           "calibrated_range", "RANGE_TOLERANCE", "STATUS", "status_of", "speed_in_mps",
           "run_settings"]

#: relative half-width of the calibrated range around the calibration test's speed and
#: mass: a measured impact speed is known to about +-1 km/h (56 km/h nominal is run at
#: 55-57 km/h), so a prediction that close to the test is a prediction at the test
RANGE_TOLERANCE = 0.03


def load_parameters(path: str) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(parameters, fit)`` of a parameter file; ``fit`` is ``{}`` for a plain mapping.

    Parameters
    ----------
    path : str
        A JSON object ``{name: value}`` (SI) or a fit file (an object with
        ``"parameters"``).

    Raises
    ------
    InputError
        when the file does not exist.
    FormatError
        naming the file for unreadable JSON or a wrong layout.
    """
    p = Path(path)
    try:
        # utf-8-sig: a byte-order mark (as some Windows editors write) is dropped
        text = p.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError(f"{path}: no such parameter file") from None
    except IsADirectoryError:
        raise FormatError("is a folder, not a JSON file", path=path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FormatError(f"cannot read the parameter file ({exc})", path=path) from None
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise FormatError(f"not valid JSON: {exc.msg}", path=path, line=exc.lineno) from None
    except (ValueError, RecursionError) as exc:  # integers past 4300 digits, deep nesting
        what = "nested too deeply" if isinstance(exc, RecursionError) else str(exc)
        raise FormatError(f"not usable JSON: {what}", path=path) from None
    if not isinstance(obj, dict):
        raise FormatError("expected a JSON object {name: value} or a fit file", path=path)
    if "parameters" in obj:
        params = obj["parameters"]
        if not isinstance(params, dict):
            raise FormatError("\"parameters\" must be an object {name: value}", path=path)
        return dict(params), obj
    return obj, {}


def positive_number(fit: Mapping[str, Any], key: str, path: str | None, *,
                    mass: bool = False) -> float | None:
    """``fit[key]`` as a positive float, ``None`` when absent or null.

    With ``mass``, the value must also be a mass the engine can simulate
    (at least :data:`crashlpm.models.checks.MIN_MASS_KG`).

    Raises
    ------
    FormatError
        naming ``path`` and ``key`` when the value is not a positive finite number.
    """
    if key not in fit or fit[key] is None:
        return None
    v = fit[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not _finite(v) or v <= 0:
        raise FormatError(f"\"{key}\" must be a positive number, got {_show(v)}", path=path)
    if mass:
        from ..models.checks import MIN_MASS_KG

        if v < MIN_MASS_KG:
            raise FormatError(f"\"{key}\" = {v!r} kg is too small to simulate (at least "
                              f"{MIN_MASS_KG:g} kg)", path=path)
    return float(v)


def finite_number(fit: Mapping[str, Any], key: str, path: str | None) -> float | None:
    if key not in fit or fit[key] is None:
        return None
    v = fit[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not _finite(v):
        raise FormatError(f"\"{key}\" must be a finite number, got {_show(v)}", path=path)
    return float(v)


def _finite(v: int | float) -> bool:
    """Finite as a float (a JSON integer may be beyond float range)."""
    try:
        return math.isfinite(float(v))
    except OverflowError:
        return False


def _show(v: Any) -> str:
    if isinstance(v, int) and abs(v) >= 10**30:
        return f"an integer of {len(str(abs(v)))} digits"
    text = repr(v)
    return text if len(text) <= 80 else text[:77] + "..."


def _range(obj: Any, key: str, default, path: str | None) -> tuple[float, float]:
    """``[low, high]`` of ``obj[key]``; ``default`` when absent. A point (``low ==
    high``, what fit files before the tolerance held) widens by :data:`RANGE_TOLERANCE`."""
    if obj is None:
        return (float(default[0]), float(default[1]))
    r = obj.get(key) if isinstance(obj, Mapping) else None
    if r is None:
        return (float(default[0]), float(default[1]))
    ok = (isinstance(r, (list, tuple)) and len(r) == 2
          and all(isinstance(v, (int, float)) and not isinstance(v, bool) and _finite(v)
                  and v > 0 for v in r) and r[0] <= r[1])
    if not ok:
        raise FormatError(f"\"calibrated_range\".\"{key}\" must be [low, high] with "
                          f"0 < low <= high, got {r!r}", path=path)
    if r[0] == r[1]:
        return (float(r[0]) * (1 - RANGE_TOLERANCE), float(r[1]) * (1 + RANGE_TOLERANCE))
    return (float(r[0]), float(r[1]))



def calibrated_range(speed_kmh: float, mass_kg: float, *,
                     tolerance: float = RANGE_TOLERANCE) -> dict[str, list[float]]:
    """``{"speed_kmh": [lo, hi], "mass_kg": [lo, hi]}``: the test's speed and mass
    +- ``tolerance`` (relative)."""
    return {"speed_kmh": [speed_kmh * (1 - tolerance), speed_kmh * (1 + tolerance)],
            "mass_kg": [mass_kg * (1 - tolerance), mass_kg * (1 + tolerance)]}


def _check_run_options(scheme: str, extrapolation: str, dt_s: float | None, where: str) -> None:
    """The file's scheme, line-end rule and step as a run will take them, or a
    FormatError naming the file and the key (a run would refuse them without it)."""
    from ..models.checks import DEFAULT_DURATION, scheme_code, time_grid
    from .rules import check_rule

    checks = [("scheme", lambda: scheme_code(scheme)),
              ("extrapolation", lambda: check_rule(extrapolation))]
    if dt_s is not None:
        checks.append(("dt_s", lambda: time_grid(dt=dt_s, duration=DEFAULT_DURATION)))
    for key, check in checks:
        try:
            check()
        except InputError as exc:
            raise FormatError(f"\"{key}\": {exc}", path=where) from None


def read_fit(path) -> dict[str, Any]:
    """The JSON object of the fit file at ``path`` (it must have ``"parameters"``)."""
    _params, fit = load_parameters(str(path))
    if not fit:
        raise FormatError("not a fit file: expected an object with \"model\", "
                          "\"parameters\", \"mass_kg\" and \"speed_kmh\"", path=str(path))
    return fit


def check_fit(obj: Mapping[str, Any], where: str) -> dict[str, Any]:
    """Check a fit file's content; its model and the values with defaults filled in.

    Returns
    -------
    dict
        ``model`` (a :class:`crashlpm.models.Model`), ``parameters``
        (ordered as the model declares them), ``mass_kg``, ``speed_kmh``,
        ``mass2_kg``, ``speed2_kmh``, ``calibrated_range``, ``scheme``,
        ``extrapolation``, ``dt_s``, ``metrics_model``.

    Raises
    ------
    InputError, FormatError, ParameterError
        naming ``where``: missing or malformed keys, unknown model or
        option, unknown, missing or invalid parameters.
    """
    from ..models import model_from_dict

    if not isinstance(obj.get("model"), str):
        raise FormatError("needs a string \"model\" (a fit file has model, parameters, "
                          "mass_kg and speed_kmh)", path=where)
    params = obj.get("parameters")
    if not isinstance(params, Mapping):
        raise FormatError("\"parameters\" must be an object {name: value}", path=where)
    model = model_from_dict(obj, source=where)
    vec = model.vector(params, source=where)
    for key in ("mass_kg", "speed_kmh"):
        if obj.get(key) is None:
            raise FormatError(f"missing \"{key}\" (a fit file has model, parameters, mass_kg "
                              "and speed_kmh)", path=where)
    m1 = positive_number(obj, "mass_kg", where, mass=True)
    v1 = positive_number(obj, "speed_kmh", where)
    m2 = positive_number(obj, "mass2_kg", where, mass=True)
    v2 = finite_number(obj, "speed2_kmh", where)
    dt = positive_number(obj, "dt_s", where)
    cr = obj.get("calibrated_range")
    if cr is not None and not isinstance(cr, Mapping):
        raise FormatError("\"calibrated_range\" must be an object", path=where)
    auto = calibrated_range(v1, m1)
    crange = {"speed_kmh": _range(cr, "speed_kmh", auto["speed_kmh"], where),
              "mass_kg": _range(cr, "mass_kg", auto["mass_kg"], where)}
    scheme = obj.get("scheme")
    scheme = "verlet" if scheme is None else scheme
    extrap = obj.get("extrapolation")
    extrap = "linear" if extrap is None else extrap
    for key, val in (("scheme", scheme), ("extrapolation", extrap)):
        if not isinstance(val, str) or not val:
            raise FormatError(f"\"{key}\" must be a string, got {val!r}", path=where)
    _check_run_options(scheme, extrap, dt, where)
    mm = obj.get("metrics_model") or {}
    if not isinstance(mm, Mapping):
        raise FormatError("\"metrics_model\" must be an object", path=where)
    return {"model": model, "parameters": model.as_dict(vec), "mass_kg": m1, "speed_kmh": v1,
            "mass2_kg": m2, "speed2_kmh": v2, "calibrated_range": crange, "scheme": scheme,
            "extrapolation": extrap, "dt_s": dt, "metrics_model": dict(mm)}


#: ``status`` of a fit, with scipy.optimize's meaning: 0 the optimizer's own
#: convergence test passed; 1 it stopped at its limit of generations,
#: iterations or evaluations; -1 it failed (no finite cost). pymoo's GA and PSO
#: end at "stagnation" when their own tolerance on the best cost's change is met,
#: which is their convergence test (status 0)
STATUS = {0: "converged", 1: "stopped at its iteration or evaluation limit", -1: "failed"}
_TERMINATION_STATUS = {"converged": 0, "stagnation": 0, "max_generations": 1,
                       "max_iterations": 1, "max_evaluations": 1}


def status_of(termination: str | None, cost: float | None) -> int:
    """The scipy-style ``status`` of a termination reason (see :data:`STATUS`)."""
    if cost is None or not math.isfinite(cost):
        return -1
    return _TERMINATION_STATUS.get(str(termination), -1)


def speed_in_mps(speed_kmh=None, speed_mps=None, *, name: str = "speed") -> float | None:
    """One speed from ``{name}_kmh`` or ``{name}_mps`` (at most one of them), m/s."""
    if speed_kmh is not None and speed_mps is not None:
        raise InputError(f"give {spell(name + '_kmh')} or {spell(name + '_mps')}, not both")
    for v, unit in ((speed_kmh, "kmh"), (speed_mps, "mps")):
        if v is None:
            continue
        if isinstance(v, bool) or not isinstance(v, numbers.Real) \
                or not math.isfinite(float(v)):
            raise InputError(f"{spell(f'{name}_{unit}')} must be a finite number, got {v!r}")
        return float(v) / 3.6 if unit == "kmh" else float(v)
    return None


def run_settings(model, *, mass_kg: float, speed_mps: float, mass2_kg: float | None = None,
                 speed2_mps: float | None = None, source: str | None = None) -> dict[str, float]:
    """The masses and speeds of one run of ``model``: ``mass_kg``, ``speed_mps`` and,
    for a model with a second body, ``mass2_kg`` and (two-vehicle) ``speed2_mps``
    (default 0: a parked target). The one place that says which apply.

    Raises
    ------
    InputError
        for a second body the model does not have, or a second mass it
        needs and does not get.
    """
    out = {"mass_kg": float(mass_kg), "speed_mps": float(speed_mps)}
    if model.second_mass is None:
        if mass2_kg is not None or speed2_mps is not None:
            given = spell("mass2_kg") if mass2_kg is not None else spell("speed2_kmh")
            raise InputError(f"model {model.name!r} has one mass: {given} does not apply")
        return out
    if mass2_kg is None:
        where = f"{source}: " if source else ""
        raise InputError(f"{where}model {model.name!r} needs the second mass "
                         f"({model.second_mass}): give {spell('mass2_kg')}")
    out["mass2_kg"] = float(mass2_kg)
    if not model.second_speed:
        if speed2_mps is not None:
            raise InputError(f"model {model.name!r}: {spell('speed2_kmh')} does not apply "
                             "(no second speed: both bodies start at the impact speed)")
        return out
    out["speed2_mps"] = 0.0 if speed2_mps is None else float(speed2_mps)
    return out
