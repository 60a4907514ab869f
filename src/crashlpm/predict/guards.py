"""Checks of one predicted row: calibrated range, extrapolated lines, guards.

Every check returns :class:`Finding` values: a plain-language warning of
the row (no row label; the caller adds it) and the same for a group of rows
of one kind, so that a prediction says each kind of warning once with the
rows it concerns. What is checked:

* the row's speed and mass (and second body's) against the fit's
  ``calibrated_range``;
* each piecewise line against its end: the element's crush beyond the
  stiffness line's end (``x3``: the calibrated Cm) or its rate beyond the
  damping line's end (``v3``: the calibrated v0) means the line was
  extrapolated, and the rule in force is named;
* the engine's guards: stiffness or damping below zero and clamped
  (``unphysical``, with the line and where), divergence, NaN/inf;
* a run that had not reached its maximum crush when it ended;
* physical plausibility of a run that did not diverge
  (:func:`plausibility_warnings`): a rebound faster than the closing speed,
  a restitution above 1, or an element compressed or extended far faster
  than the closing speed (a passive structure cannot do any of these; a
  run that does has gone numerically wrong without diverging).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..calibrate.rules import LineEnd, piecewise_elements
from ..families import FAMILIES
from ..metricspec import MK
from ..units import mps_to_kmh

__all__ = ["Finding", "element_motion", "range_warnings", "line_warnings", "clamp_warnings",
           "crush_coordinate", "group_warnings", "plausibility_warnings", "element_rates",
           "ELEMENT_SPEED_FACTOR"]

#: an element's rate beyond this many times the closing speed is implausible
ELEMENT_SPEED_FACTOR = 3.0


class Finding(NamedTuple):
    """One warning of one row.

    ``kind`` says which warnings group together; ``text`` is the row's
    warning; ``group`` the warning of every row of the kind, where
    ``{top}`` stands for the largest ``value`` among them.
    """

    kind: str
    text: str
    group: str
    value: float | None = None


def group_warnings(rows: list[tuple[str, list[Finding]]], *, unit: str = "") -> list[str]:
    """One line per kind of finding: the rows' labels (with ``unit``: ``"64, 72
    km/h"``; without, ``"64 km/h at 1500 kg; 72 km/h at 1500 kg"``) and the group's
    warning."""
    kinds: dict[str, list[tuple[str, Finding]]] = {}
    for label, found in rows:
        for f in found:
            kinds.setdefault(f.kind, []).append((label, f))
    out = []
    for items in kinds.values():
        labels = list(dict.fromkeys(lab for lab, _ in items))
        first = items[0][1]
        vals = [f.value for _, f in items if f.value is not None]
        top = _fmt(max(vals)) if vals else ""
        who = ", ".join(labels) + f" {unit}" if unit else "; ".join(labels)
        out.append(f"{who}: {first.group.format(top=top)}")
    return out

_TOL = 1e-9


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def _fronts_in_series(model) -> bool:
    """Whether the model's bodies meet each other, fronts in series, not a barrier."""
    return not FAMILIES[model.name].meets_barrier


def crush_coordinate(model, res) -> np.ndarray:
    """The model's crush series: barrier crush, or the total crush of two vehicles, m."""
    if _fronts_in_series(model):
        return res.bodies[0].extra["total_crush_m"]
    return res.bodies[0].x


def element_motion(model, res) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``{prefix: (coordinate, rate)}`` of each piecewise element during a run.

    The coordinate is what the stiffness line is evaluated at (m), the
    rate what the damping line is evaluated at (m/s), only over the
    samples where the element acts.
    """
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    dt = res.dt_s
    for prefix, _el in piecewise_elements(model):
        if _fronts_in_series(model):
            b = 0 if prefix == "b" else 1
            u = res.bodies[b].extra["crush_m"]
            w = np.gradient(u, dt) if u.size > 1 else np.zeros_like(u)
        elif prefix == "r":  # occupant restraint: stretch beyond the slack
            s = res.bodies[1].x - res.bodies[0].x
            ds = res.bodies[1].v - res.bodies[0].v
            shift = model.slack_m if model.slack_rule == "offset" else 0.0
            on = s >= model.slack_m
            u, w = (s - shift)[on], ds[on]
        else:  # the vehicle's front structure against the barrier
            u, w = res.bodies[0].x, res.bodies[0].v
        if getattr(model, "contact", "compression") == "compression" and prefix != "r":
            on = u >= 0.0
            u, w = u[on], w[on]
        out[prefix] = (u, w)
    return out


def element_rates(model, res, motion=None) -> dict[str, float]:
    """``{prefix: largest |rate|, m/s}`` of each element during a run: each car's own
    crush rate for two vehicles (whatever their elements), else the piecewise
    elements' rates of :func:`element_motion`."""
    if _fronts_in_series(model):
        out = {}
        for prefix, body in zip(("b", "t"), res.bodies):
            u = np.asarray(body.extra["crush_m"], float)
            if u.size > 1:
                out[prefix] = float(np.max(np.abs(np.gradient(u, res.dt_s))))
        return out
    motion = element_motion(model, res) if motion is None else motion
    return {p: float(np.max(np.abs(w))) for p, (_u, w) in motion.items() if w.size}


def range_warnings(speed_kmh: float, mass_kg: float, crange: dict, *,
                   mass2_kg: float | None = None, speed2_kmh: float | None = None,
                   cal_mass2_kg: float | None = None,
                   cal_speed2_kmh: float | None = None) -> list[Finding]:
    """A speed or mass outside the calibrated range (the test's +- a tolerance)."""
    out = []
    for what, val, unit, key in (("speed", speed_kmh, "km/h", "speed_kmh"),
                                 ("mass", mass_kg, "kg", "mass_kg")):
        lo, hi = crange[key]
        if val < lo * (1 - _TOL) or val > hi * (1 + _TOL):
            rng = f"{_fmt(lo)} {unit}" if lo == hi else f"{_fmt(lo)}-{_fmt(hi)} {unit}"
            out.append(Finding(f"range:{key}",
                               f"{what} {_fmt(val)} {unit} is outside the calibrated range "
                               f"({rng})", f"{what} outside the calibrated range ({rng})"))
    for what, val, cal, unit in (("second mass", mass2_kg, cal_mass2_kg, "kg"),
                                 ("second body's speed", speed2_kmh, cal_speed2_kmh, "km/h")):
        if val is not None and cal is not None and abs(val - cal) > 0.03 * max(1.0, abs(cal)):
            text = f"{what} {_fmt(val)} {unit} differs from the calibrated {_fmt(cal)} {unit}"
            out.append(Finding(f"range:{what}", text, text))
    return out


def _how(end: LineEnd, rule: str) -> str:
    if rule == "hold" or (rule == "linear-floor" and end.falling):
        why = ": its end segment falls" if rule == "linear-floor" else ""
        return f"held at {end.value_name} = {_fmt(end.value)} {end.value_unit} ({rule}{why})"
    return f"end segment continued ({rule})"


def line_warnings(ends, motion, rule: str) -> tuple[list[Finding], list[str]]:
    """``(warnings, names)``: each line run beyond its end, and the end parameters."""
    out, names = [], []
    for e in ends:
        u, w = motion.get(e.prefix, (np.zeros(0), np.zeros(0)))
        arr = u if e.line == "stiffness" else w
        if arr.size == 0:
            continue
        top = float(np.max(arr))
        if not (top > e.end * (1 + _TOL)):
            continue
        names.append(e.end_name)
        qty, unit = ("crush", "m") if e.line == "stiffness" else ("speed", "m/s")
        cal = (" (the calibrated Cm)" if e.line == "stiffness" else " (the calibrated v0)") \
            if e.prefix == "" else ""
        tail = f"{cal}: the {e.label()} is extrapolated, {_how(e, rule)}"
        out.append(Finding(
            f"line:{e.end_name}",
            f"{qty} {_fmt(top)} {unit} beyond {e.end_name} = {_fmt(e.end)} {unit}{tail}",
            f"{qty} up to {{top}} {unit} beyond {e.end_name} = {_fmt(e.end)} {unit}{tail}",
            top))
    return out, names


def clamp_warnings(engine, engine_params, engine_rule: str, motion, ends,
                   rule: str) -> list[Finding]:
    """Which line fell below zero and was clamped (the run is flagged ``unphysical``)."""
    out = []
    by_prefix = dict(piecewise_elements(engine))
    for prefix, (u, w) in motion.items():
        el = by_prefix.get(prefix)
        if el is None:
            continue
        cols = np.array([[engine_params[n] for n in el.names]])
        coef = el.coefficients(cols, extrapolation=engine_rule)
        for line, arr, raw in (("stiffness", u, coef.raw_stiffness),
                               ("damping", w, coef.raw_damping)):
            if arr.size == 0:
                continue
            vals = raw(arr)
            i = int(np.argmin(vals))
            if vals[i] < 0.0:
                e = next((x for x in ends if x.prefix == prefix and x.line == line), None)
                unit = "m" if line == "stiffness" else "m/s"
                vunit = "N/m" if line == "stiffness" else "N*s/m"
                label = e.label() if e else f"{line} line"
                where = ""
                if e is not None and math.isfinite(e.zero_at) and float(arr[i]) > e.end:
                    where = f"; it reaches zero at {_fmt(e.zero_at)} {unit}"
                    if line == "damping" and prefix == "":
                        where += f" ({_fmt(mps_to_kmh(e.zero_at))} km/h)"
                out.append(Finding(
                    f"clamp:{prefix}{line}",
                    f"guard: the {label} would be {_fmt(float(vals[i]))} {vunit} at "
                    f"{_fmt(float(arr[i]))} {unit} and was clamped at zero "
                    f"(unphysical, rule {rule}){where}",
                    f"guard: the {label} fell below zero and was clamped at zero "
                    f"(unphysical, rule {rule}){where}"))
    return out


def plausibility_warnings(metrics: dict, closing_speed_mps: float,
                          element_rates_mps: dict | None = None) -> list[Finding]:
    """Whether a run that did not diverge is physically plausible.

    A passive structure gives back at most the energy it took: the
    rebound is never faster than the closing speed and the coefficient
    of restitution never above 1; and no element deforms much faster than
    the bodies approach each other. A run that breaks one of these has
    gone numerically wrong (a stiff element, a step too coarse) without
    tripping the divergence guard.

    Parameters
    ----------
    metrics : dict
        The row's metrics (``rebound_velocity_mps``, ``restitution``).
    closing_speed_mps : float
        Speed at which the bodies meet, m/s (the impact speed against a
        barrier; the sum of both speeds toward each other for two vehicles).
    element_rates_mps : dict, optional
        ``{element prefix: largest |rate|, m/s}`` during the run.

    Returns
    -------
    list of Finding
        Kind ``plausibility:...``; empty when the run is plausible.
    """
    out: list[Finding] = []
    vc = abs(float(closing_speed_mps))
    if not (vc > 0 and math.isfinite(vc)):
        return out
    rebound = metrics.get(MK.rebound_velocity_mps)
    if rebound is not None and math.isfinite(rebound) and abs(rebound) > vc * (1 + 1e-6):
        out.append(Finding(
            "plausibility:rebound",
            f"implausible: rebound {_fmt(abs(rebound))} m/s is faster than the closing speed "
            f"{_fmt(vc)} m/s",
            "implausible: rebound faster than the closing speed (up to {top} m/s)",
            abs(float(rebound))))
    e = metrics.get(MK.restitution)
    if e is not None and math.isfinite(e) and e > 1.0 + 1e-6:
        out.append(Finding("plausibility:restitution",
                           f"implausible: coefficient of restitution {_fmt(e)} > 1",
                           "implausible: coefficient of restitution above 1 (up to {top})",
                           float(e)))
    for prefix, rate in (element_rates_mps or {}).items():
        if math.isfinite(rate) and rate > ELEMENT_SPEED_FACTOR * vc:
            name = f"element {prefix!r}" if prefix else "the element"
            out.append(Finding(
                f"plausibility:rate:{prefix}",
                f"implausible: {name} deforms at {_fmt(rate)} m/s, more than "
                f"{ELEMENT_SPEED_FACTOR:g} x the closing speed {_fmt(vc)} m/s",
                f"implausible: {name} deforms at up to {{top}} m/s, more than "
                f"{ELEMENT_SPEED_FACTOR:g} x the closing speed", float(rate)))
    return out
