"""``predict``: run a calibrated model over a grid of speeds and masses.

One batched call of the engine runs the whole grid (every row is a set of
the population, with its own mass and speed); each row's vehicle pulse
then goes through :func:`crashlpm.metrics.pulse_metrics`, and the row is
checked against the calibration (:mod:`crashlpm.predict.guards`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..calibrate.result import calibration_tests, load_fit
from ..calibrate.rules import DEFAULT_EXTRAPOLATION, check_rule, engine_setup, line_ends
from ..errors import FormatError, InputError
from ..metricspec import MK
from ..units import kmh_to_mps, mps_to_kmh
from .envelope import envelope_findings, envelope_term, tested_crush
from .guards import (
    Finding,
    clamp_warnings,
    crush_coordinate,
    element_motion,
    element_rates,
    group_warnings,
    line_warnings,
    plausibility_warnings,
    range_warnings,
)
from .result import _MODEL_KEYS, METRIC_KEYS, Prediction, PredictionRow

__all__ = ["predict", "run_members", "Prediction", "PredictionRow", "METRIC_KEYS"]


def _values(v, name: str) -> list[float]:
    seq = [v] if isinstance(v, (int, float, np.number)) else v
    try:
        vals = list(seq)
    except TypeError:
        raise InputError(f"{name} must be a number or a list of numbers, got {v!r}") from None
    if not vals:
        raise InputError(f"{name} is empty: give at least one value")
    out = []
    for x in vals:
        if isinstance(x, bool) or not isinstance(x, (int, float, np.number)):
            raise InputError(f"{name}: expected numbers, got {x!r}")
        if not (math.isfinite(float(x)) and float(x) > 0):
            raise InputError(f"{name}: every value must be positive and finite, got {x!r}")
        out.append(float(x))
    return out


def _points(points) -> list[tuple[float, float]]:
    try:
        pairs = [tuple(p) for p in points]
    except TypeError:
        raise InputError(f"points must be (mass_kg, speed_kmh) pairs, got {points!r}") from None
    if not pairs or any(len(p) != 2 for p in pairs):
        raise InputError("points must be a non-empty list of (mass_kg, speed_kmh) pairs")
    masses = _values([p[0] for p in pairs], "points: mass_kg")
    speeds = _values([p[1] for p in pairs], "points: speed_kmh")
    return list(zip(masses, speeds))


def _scalar(v, name: str, *, positive: bool) -> float | None:
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float, np.number)) or not math.isfinite(v) \
            or (positive and v <= 0):
        what = "a positive" if positive else "a finite"
        raise InputError(f"{name} must be {what} number, got {v!r}")
    return float(v)


def _row_metrics(res) -> tuple[dict, dict | None]:
    from ..analysis import run_metrics

    ms = run_metrics(res)
    return ms[0], (ms[1] or None) if len(ms) > 1 else None


@dataclass(frozen=True)
class _Run:
    """What every row's checks need to know about the run."""

    model: Any
    engine: Any
    engine_params: dict
    engine_rule: str
    ends: tuple
    rule: str
    limit: float
    duration: float


def _same(kind: str, text: str) -> Finding:
    return Finding(kind, text, text)


def _run_checks(run: _Run, res, closing_mps: float = math.nan):
    """``(metrics, metrics2, findings, extrapolated ends, time of max crush)`` of one row."""
    warn: list[Finding] = []
    rule = run.rule
    clamped = _same("guard:clamped", f"guard: stiffness or damping fell below zero and was "
                    f"clamped at zero (unphysical, rule {rule})")
    if res.diverged or res.nonfinite:
        metrics = {k: math.nan for k in (*METRIC_KEYS, MK.restitution)}
        if getattr(res, "unstable", False):
            warn.append(Finding("guard:unstable", f"guard: {res.notes[0]}; metrics are null "
                                "(use a smaller time step)", "guard: the step was beyond the "
                                "stability limit; metrics are null (use a smaller time step)"))
        elif res.nonfinite:
            warn.append(_same("guard:nonfinite",
                              "guard: the run became NaN or infinite; metrics are null"))
        else:
            warn.append(_same("guard:diverged", f"guard: the run diverged (crush beyond "
                              f"{run.limit:g} m or energy gained): the structure did not stop "
                              "the mass; metrics are null"))
        if res.unphysical:
            warn.append(clamped)
        return metrics, None, warn, [], math.nan
    motion = element_motion(run.model, res)
    lw, extrap = line_warnings(run.ends, motion, rule)
    warn += lw
    if res.unphysical:
        cw = clamp_warnings(run.engine, run.engine_params, run.engine_rule,
                            element_motion(run.engine, res), run.ends, rule)
        warn += cw or [clamped]
    metrics, metrics2 = _row_metrics(res)
    warn += plausibility_warnings(metrics, closing_mps, element_rates(run.model, res, motion))
    crush = crush_coordinate(run.model, res)
    i_max = int(np.argmax(crush))
    if i_max == crush.size - 1:
        warn.append(_same("growing", f"the crush was still growing when the run ended at "
                          f"{run.duration:g} s: give a longer duration_s"))
    return metrics, metrics2, warn, extrap, float(res.t[i_max])


def predict(fit, *, speeds_kmh=None, speeds_mps=None, masses_kg=None, points=None,
            extrapolation: str | None = None,
            speed2_kmh: float | None = None, speed2_mps: float | None = None,
            mass2_kg: float | None = None,
            duration_s: float | None = None, scheme: str | None = None,
            dt_s: float | None = None, crush_limit_m: float | None = None,
            band: bool = True, tested_crush_m=None) -> Prediction:
    """Run a calibrated model at other speeds and masses: the work behind
    :func:`crashlpm.predict.predict`, whose docstring states the parameters,
    what it returns and raises (it forwards every one of them here).

    Parameters
    ----------
    tested_crush_m : mapping, optional
        ``{front: m}``, the largest crush of the calibration tests that the
        rows' ``envelope`` compares with (default: the fit's own,
        :func:`crashlpm.predict.envelope.tested_crush`); the band's member runs
        pass the fit's, so that every member is held to the same envelope.
    """
    from ..models import DEFAULT_CRUSH_LIMIT, SCHEMES
    from ..models.checks import time_grid

    fi = load_fit(fit)
    rule = check_rule(DEFAULT_EXTRAPOLATION if extrapolation is None else extrapolation)
    if speeds_mps is not None:
        if speeds_kmh is not None:
            raise InputError("give speeds_kmh or speeds_mps, not both")
        speeds_kmh = [mps_to_kmh(v) for v in _values(speeds_mps, "speeds_mps")]
    if points is not None:
        if speeds_kmh is not None or masses_kg is not None:
            raise InputError("give either points or speeds_kmh/masses_kg, not both")
        grid = _points(points)
        masses = [m for m, _ in grid]
    else:
        if speeds_kmh is None:
            raise InputError("speeds_kmh is missing: give at least one speed")
        speeds = _values(speeds_kmh, "speeds_kmh")
        masses = _values([fi.mass_kg] if masses_kg is None else masses_kg, "masses_kg")
        grid = [(m, v) for m in masses for v in speeds]
    model = fi.get_model()
    second = fi.simulation_settings(
        mass2_kg=_scalar(mass2_kg, "mass2_kg", positive=True),
        speed2_kmh=_scalar(speed2_kmh, "speed2_kmh", positive=False),
        speed2_mps=_scalar(speed2_mps, "speed2_mps", positive=False))
    m2 = second.get("mass2_kg")
    v2 = None if "speed2_mps" not in second else mps_to_kmh(second["speed2_mps"])
    scheme = fi.scheme if scheme is None else scheme
    if scheme not in SCHEMES:
        raise InputError(f"unknown scheme {scheme!r} (expected {', '.join(SCHEMES)})")
    dt = _scalar(dt_s, "dt_s", positive=True) or fi.default_dt_s
    duration = _scalar(duration_s, "duration_s", positive=True)
    if duration is None:
        duration = fi.default_duration_s(max(masses))
        try:  # a length taken from the fit file: a run it rules out is the file's fault
            time_grid(dt=dt, duration=duration)
        except InputError as exc:
            raise FormatError(f"\"metrics_model\".\"time_of_max_crush_s\" = "
                              f"{fi.metrics_model.get('time_of_max_crush_s')!r} s sets the run "
                              f"length: {exc}", path=fi.source) from None
    limit = DEFAULT_CRUSH_LIMIT if crush_limit_m is None else crush_limit_m
    tested = dict(tested_crush(fi) if tested_crush_m is None else tested_crush_m)

    ends = line_ends(model, fi.parameters)
    engine, ep, erule = engine_setup(model, fi.parameters, rule)
    n = len(grid)
    P = np.tile(engine.vector(ep), (n, 1))
    kw: dict[str, Any] = {k: second[k] for k in ("mass2_kg", "speed2_mps") if k in second}
    batch = engine.simulate_batch(
        P, mass_kg=np.array([g[0] for g in grid]),
        speed_mps=kmh_to_mps(np.array([g[1] for g in grid])), dt=dt, duration=duration,
        scheme=scheme, extrapolation=erule, crush_limit_m=limit, **kw)

    run = _Run(model=model, engine=engine, engine_params=ep, engine_rule=erule, ends=ends,
               rule=rule, limit=limit, duration=duration)
    rows, found = [], []
    cal_v, cal_m = fi.speed_kmh, fi.mass_kg
    # every calibration test's speed and mass is a calibration point
    cal = [(float(t["speed_kmh"]), float(t["mass_kg"])) for t in calibration_tests(fi.data)]
    one_mass = len({m for m, _ in grid}) == 1
    for j, (m, v) in enumerate(grid):
        res = batch.result(j)
        warn = range_warnings(v, m, fi.calibrated_range, mass2_kg=m2, speed2_kmh=v2,
                              cal_mass2_kg=fi.mass2_kg, cal_speed2_kmh=fi.speed2_kmh)
        outside = bool(warn)
        # the speed at which the bodies meet: a target's own speed adds to the bullet's
        v_other = (v2 or 0.0) if getattr(model, "second_speed", False) else 0.0
        closing = kmh_to_mps(v + v_other)
        metrics, metrics2, more, extrap, t_max = _run_checks(run, res, closing)
        terms = {} if (res.diverged or res.nonfinite) else envelope_term(
            model, res, tested, params=fi.parameters)
        beyond = envelope_findings(terms)
        more = more + [Finding(f"envelope:{front}", text,
                               ("crush" if front == "front" else f"{front} crush")
                               + " up to {top} cm beyond the largest crush of the calibration "
                               "tests: outside the tested envelope, the structure there is "
                               "unknown", 100 * d) for front, text, d in beyond]
        outside_env = bool(beyond) or bool(res.diverged or res.nonfinite)
        if beyond:
            extrap = [*extrap, "crush"]
        warn = warn + more
        flags = {"diverged": bool(res.diverged), "nonfinite": bool(res.nonfinite),
                 "unphysical": bool(res.unphysical), "outside_range": outside,
                 "extrapolated": bool(extrap),
                 "implausible": any(f.kind.startswith("plausibility:") for f in more)}
        row = PredictionRow(
            speed_kmh=v, mass_kg=m, speed2_kmh=v2, mass2_kg=m2,
            metrics={k: metrics.get(k, math.nan) for k in (*METRIC_KEYS, MK.restitution)}
            | {k: v for k, v in metrics.items() if k in _MODEL_KEYS},
            asi_class=metrics.get(MK.asi_class), model_crush_m=float(batch.max_crush_m[j]),
            model_crush_time_s=t_max, flags=flags, extrapolated=tuple(extrap),
            warnings=tuple(f.text for f in warn), metrics2=metrics2,
            envelope="outside" if outside_env else "inside", envelope_terms=terms or None,
            calibration_point=any(abs(v - cv) <= 1e-3 * cv and abs(m - cm) <= 1e-3 * cm
                                  for cv, cm in cal))
        rows.append(row)
        found.append((f"{v:g}" if one_mass else f"{v:g} km/h at {m:g} kg", warn))
    warnings = group_warnings(found, unit="km/h" if one_mass else "")

    notes = []
    for e in ends:
        if e.falling:
            unit = e.unit
            z = e.zero_at
            extra = f" ({mps_to_kmh(z):.4g} km/h)" if e.line == "damping" and e.prefix == "" else ""
            notes.append(f"the {e.label()} falls beyond {e.end_name} = {e.end:.4g} {unit}; "
                         f"continued linearly it reaches zero at {z:.4g} {unit}{extra}")
    out = Prediction(
        model=model.name, model_options=model.options(), parameters=dict(fi.parameters),
        calibrated_speed_kmh=cal_v, calibrated_mass_kg=cal_m,
        calibrated_range=dict(fi.calibrated_range), extrapolation=rule,
        calibration_extrapolation=fi.extrapolation, scheme=scheme, dt_s=float(dt),
        duration_s=float(duration), rows=tuple(rows), warnings=tuple(warnings),
        notes=tuple(notes), line_ends=ends, source=fi.source, batch=batch,
        tested_crush_m=tested)
    if band and fi.ensemble:
        from .band import with_band

        opts = dict(extrapolation=rule, speed2_kmh=speed2_kmh, speed2_mps=speed2_mps,
                    mass2_kg=mass2_kg, duration_s=duration, scheme=scheme, dt_s=dt,
                    crush_limit_m=crush_limit_m, tested_crush_m=tested)
        out = with_band(out, fi, grid, opts, runs=run_members(out, fi, grid, opts))
    return out


def run_members(pred, fit, grid, options: dict, *, rule=None) -> tuple:
    """``(members, values, batches)``: the ensemble's members of :func:`~crashlpm.predict.band.with_band`
    (under ``rule``'s choice of members, a :class:`~crashlpm.predict.band.BandRule`;
    default all) run on the rows' grid, ``values[i, row, metric]`` (the best fit
    first)."""
    from .band import band_members

    members = band_members(fit, rule)
    grid_points = [(m, v) for m, v in grid]
    values = np.full((len(members) + 1, len(grid_points), len(METRIC_KEYS)), np.nan)
    for j, r in enumerate(pred.rows):
        values[0, j] = [r.metrics.get(k, math.nan) for k in METRIC_KEYS]
    batches = []
    for i, member in enumerate(members, start=1):
        p = predict(member, points=grid_points, band=False, **options)
        batches.append(p.batch)
        for j, r in enumerate(p.rows):
            values[i, j] = [r.metrics.get(k, math.nan) for k in METRIC_KEYS]
    return members, values, tuple(batches)
