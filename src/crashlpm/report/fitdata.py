"""One fit, read and run for a report: the checked fit file, the calibration
test's pulses, the model's run at the test, the prediction sweep and the
characteristics to draw. A single-fit report and a comparison of several
fits both start here."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .style import excluded_reason

__all__ = ["FitData", "prepare_fit_data", "DEFAULT_SWEEP_KMH"]

DEFAULT_SWEEP_KMH = (40.0, 48.0, 56.0, 64.0, 72.0)


@dataclass(frozen=True, eq=False)
class FitData:
    """What the report draws of one fit (SI throughout)."""

    fit: dict
    checked: Any
    model: Any
    params: dict
    source: str
    rule: str
    test: list | None
    run: Any
    bodies: list
    crush: np.ndarray
    pred: Any
    sweep: dict
    characteristics: tuple | None
    notes: tuple[str, ...]

    def sweep_curve(self, *, label: str, colour: str, excluded_colour: str | None = None,
                    bands: bool = True) -> dict:
        """The argument of :func:`crashlpm.report.figures.sweep_figure` for this fit."""
        from .bands import _band_arrays

        rows = self.sweep["rows"]
        out = {
            "label": label, "colour": colour,
            "speed_mps": np.array([r["speed_kmh"] for r in rows], float) / 3.6,
            "cm": np.array([np.nan if r.get("max_crush_m") is None else r["max_crush_m"]
                            for r in rows], float),
            "asi": np.array([np.nan if r.get("asi") is None else r["asi"] for r in rows],
                            float),
            "excluded": np.array([bool(excluded_reason(r)) for r in rows], bool),
        }
        if excluded_colour is not None:
            out["excluded_colour"] = excluded_colour
        if bands:
            out["cm_band"] = _band_arrays(rows, "max_crush_m")
            out["asi_band"] = _band_arrays(rows, "asi")
        return out

    @property
    def calibrated_range_mps(self) -> tuple[float, float] | None:
        rng = (self.checked.calibrated_range or {}).get("speed_kmh")
        return None if not rng else (float(rng[0]) / 3.6, float(rng[1]) / 3.6)


def _check_report_keys(fit: Mapping[str, Any], source: str) -> None:
    """The optional keys a report reads (``load_fit`` checks the rest)."""
    from ..errors import FormatError

    for key in ("provenance", "metrics_test", "metrics_model", "objective", "space"):
        v = fit.get(key)
        if v is not None and not isinstance(v, Mapping):
            raise FormatError(f"\"{key}\" must be an object, got {type(v).__name__}",
                              path=source)
    fixed = (fit.get("space") or {}).get("fixed")
    if fixed is not None and not isinstance(fixed, (Mapping, list)):
        raise FormatError("\"space\".\"fixed\" must be an object or a list", path=source)
    hist = fit.get("history")
    if hist is not None:
        ok = isinstance(hist, list) and all(
            isinstance(h, list) and len(h) == 2 and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in h)
            for h in hist)
        if not ok:
            raise FormatError("\"history\" must be a list of [evaluations, best cost] pairs",
                              path=source)
    cost = fit.get("cost")
    if cost is not None and (isinstance(cost, bool) or not isinstance(cost, (int, float))):
        raise FormatError(f"\"cost\" must be a number, got {cost!r}", path=source)


def _pulse_series(rec: Mapping[str, Any], name: str):
    arr = [np.asarray(rec[k], dtype=float) for k in ("t_s", "a_mps2", "v_mps", "x_m")]
    if len({a.size for a in arr}) != 1 or arr[0].size < 2:
        return None
    return (name, *arr)


def _test_kinematics(fit: Mapping[str, Any]):
    """The calibration test's conditioned kinematics per body, or (None, note).

    From the fit file's ``test_pulse`` (and ``test_pulse2``); a fit file
    written before they were kept names its test in ``provenance``, which
    is read and conditioned again when it is still there.
    """
    prov = fit.get("provenance") or {}
    rec = fit.get("test_pulse")
    if isinstance(rec, Mapping):
        out = [_pulse_series(rec, str(prov.get("channel_name") or "vehicle"))]
        rec2 = fit.get("test_pulse2")
        if isinstance(rec2, Mapping):
            out.append(_pulse_series(rec2, str(prov.get("channel2_name") or "body 2")))
        if all(o is not None for o in out):
            return out, None
        return None, "the fit file's test_pulse is malformed: model curves only"
    path, ch = prov.get("path"), prov.get("channel")
    if not path or ch is None:
        return None, "the fit file holds no test pulse and names no test channel: model curves only"
    from ..analysis import analyze_channel
    from ..errors import CrashLPMError
    from ..io import open_test

    contact = (prov.get("contact") or {}).get("time_s", "file")
    try:
        test = open_test(path, mass_kg=fit.get("mass_kg"), speed_kmh=fit.get("speed_kmh"))
        out = []
        for key, speed in (("channel", fit.get("speed_kmh")), ("channel2", None)):
            if prov.get(key) is None:
                continue
            if key == "channel2":
                speed = fit.get("speed2_kmh") or fit.get("speed_kmh")
            res = analyze_channel(test, prov[key], filter=prov.get("filter", "cfc60"),
                                  contact=contact, speed_kmh=speed)
            k = res.pulse.kinematics
            out.append((res.channel.name, k.t, k.a, k.v, k.x))
        return out, None
    except (CrashLPMError, OSError) as exc:
        return None, f"the calibration test could not be read again ({exc}): model curves only"


def prepare_fit_data(fit, *, speeds_kmh: Sequence[float] | None = None,
                     speeds_mps: Sequence[float] | None = None,
                     extrapolation: str | None = None, source: str = "") -> FitData:
    """Check, run and predict one fit (the options of
    :func:`crashlpm.report.fit_report.build_fit_report`)."""
    from ..calibrate.rules import DEFAULT_EXTRAPOLATION, check_rule, line_values, piecewise_elements
    from ..errors import ParameterError
    from ..predict import load_fit, predict

    # the whole file is checked first, so every bad value is named with the file
    checked = load_fit(fit, source=source or None)
    source = source or ("" if checked.source == "<fit>" else checked.source)
    fit = checked.to_dict()
    _check_report_keys(fit, source or "<fit>")
    rule = check_rule(DEFAULT_EXTRAPOLATION if extrapolation is None else extrapolation)
    model = checked.get_model()
    params = checked.parameters
    v0 = checked.speed_mps
    notes: list[str] = []
    test, note = _test_kinematics(fit)
    if note:
        notes.append(note)
    t_end = float(test[0][1][-1]) if test else None
    try:
        run = checked.simulate(extrapolation=rule, duration_s=t_end)
    except ParameterError as exc:  # the step guard: name the file and the report's step
        raise ParameterError(f"{checked.source}: {exc}") from None
    bodies = [(b.name, run.t, b.a, b.v, b.x) for b in run.bodies]
    b0 = run.bodies[0]
    crush = np.asarray(b0.extra.get("crush_m", b0.x) if hasattr(b0, "extra") else b0.x)
    char = None
    if getattr(model, "element", None) is not None and any(
            p == "" for p, _ in piecewise_elements(model)):
        n = model.breakpoints
        x_end, v_end = params.get(f"x{n + 1}"), params.get(f"v{n + 1}")
        top = float(np.max(crush))
        xs = np.linspace(0.0, 1.3 * max(top, x_end or 0.0) if top > 0 else 1.0, 300)
        vs = np.linspace(0.0, 1.3 * v0, 300)
        char = ((xs, line_values(model, params, xs, line="stiffness", rule=rule), vs,
                 line_values(model, params, vs, line="damping", rule=rule)),
                dict(x_end=x_end, v_end=v_end, rule=rule))
    elif getattr(model, "element", None) is not None:
        elem = model.element
        coef = elem.coefficients(checked.x[None, :len(elem.specs)], extrapolation="linear")
        xs = np.linspace(0.0, 1.3 * float(np.max(crush)) if np.max(crush) > 0 else 1.0, 300)
        vs = np.linspace(0.0, 1.3 * v0, 300)
        char = ((xs, coef.stiffness(xs), vs, coef.damping(vs)), {})
    else:
        notes.append(f"stiffness and damping curves are drawn for the Kelvin models only "
                     f"({model.name} has several elements)")
    if speeds_mps is not None:
        speeds_kmh = [v * 3.6 for v in speeds_mps]
    speeds = list(DEFAULT_SWEEP_KMH if speeds_kmh is None else speeds_kmh)
    pred = predict(checked, speeds_kmh=speeds, extrapolation=rule)
    return FitData(fit=fit, checked=checked, model=model, params=params, source=source,
                   rule=rule, test=test, run=run, bodies=bodies, crush=crush, pred=pred,
                   sweep=pred.to_dict(), characteristics=char, notes=tuple(notes))
