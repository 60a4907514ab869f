"""One fit, read and run for a report: the checked fit file, the calibration
test's pulses, the model's run at the test, the prediction sweep and the
characteristics to draw. A single-fit report and a comparison of several
fits both start here."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..metricspec import MK
from ..units import kmh_to_mps
from .style import excluded_reason

__all__ = ["FitData", "CalibrationRun", "prepare_fit_data", "DEFAULT_SWEEP_KMH", "TEST_COLOURS"]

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
    tests: tuple = ()

    def sweep_curve(self, *, label: str, colour: str, excluded_colour: str | None = None,
                    bands: bool = True) -> dict:
        """The argument of :func:`crashlpm.report.figures.sweep_figure` for this fit."""
        from .bands import _band_arrays

        rows = self.sweep["rows"]
        out = {
            "label": label, "colour": colour,
            "speed_mps": np.array([r["speed_kmh"] for r in rows], float) / 3.6,
            "cm": np.array([np.nan if r.get(MK.max_crush_m) is None else r[MK.max_crush_m]
                            for r in rows], float),
            MK.asi: np.array([np.nan if r.get(MK.asi) is None else r[MK.asi] for r in rows],
                            float),
            "excluded": np.array([bool(excluded_reason(r)) for r in rows], bool),
            # beyond the largest crush any calibration test reached
            "outside": np.array([r.get("envelope") == "outside" for r in rows], bool),
        }
        if excluded_colour is not None:
            out["excluded_colour"] = excluded_colour
        if bands:
            out["cm_band"] = _band_arrays(rows, MK.max_crush_m)
            out["asi_band"] = _band_arrays(rows, MK.asi)
        return out

    @property
    def calibration_speeds_mps(self):
        """The calibration speed, m/s, or with several tests ``[(speed_mps, label,
        colour)]`` (one marked line each, :func:`crashlpm.report.figures.sweep_figure`)."""
        if len(self.tests) < 2:
            return self.checked.speed_mps
        return [(kmh_to_mps(t.speed_kmh), t.label, t.colour) for t in self.tests]

    @property
    def calibrated_range_mps(self) -> tuple[float, float] | None:
        rng = (self.checked.calibrated_range or {}).get("speed_kmh")
        return None if not rng else (float(rng[0]) / 3.6, float(rng[1]) / 3.6)


#: (test colour, its model's colour) of each calibration test, the first the palette's
TEST_COLOURS = (("#000000", "#D55E00"), ("#0072B2", "#56B4E9"), ("#009E73", "#E69F00"),
                ("#CC79A7", "#F0E442"))


@dataclass(frozen=True, eq=False)
class CalibrationRun:
    """One calibration test of a fit, as the report draws it (SI).

    ``test``: the measured pulse per body, ``[(name, t, a, v, x)]``, or None when
    the fit file holds it not and its file cannot be read; ``bodies``: the
    model's run at the test's speed and mass, the same form; ``crush`` and
    ``force``: the model's crush and element force of the first body.
    """

    index: int
    label: str
    speed_kmh: float
    mass_kg: float
    test: list | None
    bodies: list
    crush: np.ndarray
    force: np.ndarray
    metrics_test: dict
    metrics_model: dict
    colour: str
    model_colour: str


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
    try:
        arr = [np.asarray(rec[k], dtype=float) for k in ("t_s", "a_mps2", "v_mps", "x_m")]
    except (KeyError, TypeError, ValueError):
        return None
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
    elif callable(getattr(model, "unloading_force", None)) and callable(
            getattr(model, "rate_factor", None)):
        char = front_characteristics(model, params, float(np.max(crush)), v0, rule,
                                     static_crush_m=_static_crush(fit))
    else:
        notes.append(f"stiffness and damping curves are drawn for one-element models "
                     f"({model.name} has several elements: see its force-crush and barrier "
                     f"force curves)")
    tests = _calibration_tests(checked, fit, test, run, bodies, crush, rule, notes)
    if speeds_mps is not None:
        speeds_kmh = [v * 3.6 for v in speeds_mps]
    speeds = list(DEFAULT_SWEEP_KMH if speeds_kmh is None else speeds_kmh)
    pred = predict(checked, speeds_kmh=speeds, extrapolation=rule)
    return FitData(fit=fit, checked=checked, model=model, params=params, source=source,
                   rule=rule, test=test, run=run, bodies=bodies, crush=crush, pred=pred,
                   sweep=pred.to_dict(), characteristics=char, notes=tuple(notes),
                   tests=tuple(tests))


def _static_crush(fit: Mapping[str, Any]) -> float | None:
    v = (fit.get("metrics_test") or {}).get(MK.permanent_crush_m)
    return float(v) if isinstance(v, (int, float)) and np.isfinite(v) and v > 0 else None


#: crush rates at which a front structure's loading curve is drawn, fractions of v0
RATE_FRACTIONS = (0.25, 0.5, 1.0)


def front_characteristics(model, params, max_crush_m: float, v0_mps: float, rule: str, *,
                          static_crush_m: float | None = None) -> dict:
    """What :func:`crashlpm.report.characteristics.front_characteristics_figure` draws of a
    front structure: its quasi-static crush force, the force at a few crush rates
    (the rate law: Cowper-Symonds factor and viscous term), the unloading curve from
    the calibration run's largest crush to its permanent set, and the rate factor
    against crush rate."""
    top = max(max_crush_m, float(params.get(f"x{model.segments}", 0.0)))
    xs = np.linspace(0.0, 1.15 * top if top > 0 else 1.0, 300)
    fs = model.spring_force(params, xs, extrapolation="hold" if rule == "hold" else "linear")
    c = float(params.get("c", 0.0) or 0.0)
    rates = []
    for q in RATE_FRACTIONS:
        v = q * v0_mps
        rates.append((v, fs * float(model.rate_factor(params, v)) + c * v))
    xm = float(max_crush_m)
    xp = max(0.0, float(model.permanent_set(params, xm)))
    xu = np.linspace(xp, xm, 200)
    vs = np.linspace(0.0, 1.3 * v0_mps, 300)
    return {"x": xs, "force": fs, "rates": rates, "unload": (xu, model.unloading_force(
        params, xu, xm)), MK.max_crush_m: xm, "permanent_m": xp,
        "static_crush_m": static_crush_m, "v": vs,
        "factor": np.asarray(model.rate_factor(params, vs), float),
        "viscous": c * vs if c > 0 else None,
        "rate_law": getattr(model, "rate", None)}


def _read_pulse(fit: Mapping[str, Any], rec: Mapping[str, Any]):
    """The conditioned pulse of a further calibration test: the fit file's record of
    it (``test_pulse`` of its entry in ``tests``) or, in a fit file written before
    those were kept, read again from its file with the first test's filter and
    contact rule: ``[(name, t, a, v, x)]``, or ``(None, why)``."""
    if isinstance(rec.get("test_pulse"), Mapping):
        name = f"channel {rec.get('channel')}"
        series = _pulse_series(rec["test_pulse"], name)
        if series is not None:
            return [series], None
    from ..analysis import analyze_channel
    from ..errors import CrashLPMError
    from ..io import open_test

    prov = fit.get("provenance") or {}
    path, ch = rec.get("path"), rec.get("channel")
    if not path or ch is None:
        return None, "names no test file"
    contact = (prov.get("contact") or {}).get("method", "file")
    contact = contact if contact in ("file", "detect") else "file"
    try:
        test = open_test(path, mass_kg=rec.get("mass_kg"), speed_kmh=rec.get("speed_kmh"))
        res = analyze_channel(test, ch, filter=prov.get("filter", "cfc60"), contact=contact,
                              speed_kmh=rec.get("speed_kmh"))
    except (CrashLPMError, OSError) as exc:
        return None, f"could not be read again ({exc})"
    k = res.pulse.kinematics
    return [(res.channel.name, k.t, k.a, k.v, k.x)], None


def _calibration_tests(checked, fit, test, run, bodies, crush, rule, notes) -> list[CalibrationRun]:
    """Every calibration test with the model's run at its speed and mass: the first
    from the fit file's pulse and the run already made, the others read again."""
    from ..calibrate.result import calibration_tests

    recs = calibration_tests(fit)
    many = len(recs) > 1
    out = []
    for i, rec in enumerate(recs):
        v, m = float(rec["speed_kmh"]), float(rec["mass_kg"])
        label = f"test {i + 1} ({v:.4g} km/h)" if many else "test"
        tc, mc = TEST_COLOURS[i % len(TEST_COLOURS)]
        if i == 0:
            pulse, b_list, x, f = test, bodies, crush, run.bodies[0].force
            mt = fit.get("metrics_test") or {}
            mm = fit.get("metrics_model") or {}
        else:
            pulse, why = _read_pulse(fit, rec)
            if pulse is None:
                notes.append(f"{label}: its file {why}: the model's curves only")
            t_end = float(pulse[0][1][-1]) if pulse else None
            r = checked.simulate(speed_kmh=v, mass_kg=m, extrapolation=rule, duration_s=t_end)
            b_list = [(b.name, r.t, b.a, b.v, b.x) for b in r.bodies]
            b0 = r.bodies[0]
            x = np.asarray(b0.extra.get("crush_m", b0.x))
            f = b0.force
            mt, mm = rec.get("metrics_test") or {}, rec.get("metrics_model") or {}
        out.append(CalibrationRun(index=i, label=label, speed_kmh=v, mass_kg=m, test=pulse,
                            bodies=b_list, crush=np.asarray(x), force=np.asarray(f),
                            metrics_test=dict(mt), metrics_model=dict(mm), colour=tc,
                            model_colour=mc))
    return out
