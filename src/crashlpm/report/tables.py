"""HTML tables of a report, in the units of :data:`crashlpm.report.style.UNITS_LINE`:
the metrics of test and model, the prediction sweep (its unphysical rows
marked with the reason), the parameters; one fit or several side by side."""

from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..metricspec import METRICS as METRIC_SPECS
from ..metricspec import MK, SWEEP_KEYS
from .style import asi_class_label, excluded_reason, si_text

__all__ = ["num", "metrics_table", "sweep_table", "parameters_table", "METRICS", "plain",
           "average_text"]

#: the metrics table's quantities, in the order of the command line's ``metrics``, and
#: the permanent crush (the test's: the measured static crush)
_TABLE_KEYS = (MK.max_crush_m, MK.time_of_max_crush_s, MK.rebound_velocity_mps, MK.delta_v_mps,
               MK.restitution, MK.peak_accel_g, MK.clip3ms_g, MK.olc_g, MK.asi, MK.thiv_kmh, MK.phd_g,
               MK.permanent_crush_m)


def metric_label(key: str) -> str:
    """A metric's row label (HTML): its declared label (``max dynamic crush C<sub>m</sub>``,
    ``rebound velocity``)."""
    return METRIC_SPECS[key].html


#: (key, label, unit, scale from the key's unit to the report's): the declared ones, in
#: the declared units (the command line's: THIV in km/h)
METRICS = [(k, metric_label(k), METRIC_SPECS[k].unit, 1.0) for k in _TABLE_KEYS]

#: (key, heading, scale) of the sweep; speed and class are written by hand
_SWEEP = [("mass_kg", "mass (kg)", 1.0),
          *((k, METRIC_SPECS[k].html_heading, 1.0) for k in SWEEP_KEYS)]


def num(v, scale=1.0) -> str:
    """A table cell: 4 significant digits, a dash for a missing or undefined value."""
    if v is None:
        return "&ndash;"
    if scale is None or isinstance(v, str):
        return html.escape(str(v))
    try:
        f = float(v) * scale
    except (TypeError, ValueError):
        return html.escape(str(v))
    return "&ndash;" if not np.isfinite(f) else f"{f:.4g}"


def metrics_table(columns: Sequence[tuple[str, dict]]) -> str:
    """The metrics table: ``columns`` of (heading, metrics dict) beside each other."""
    head = "".join(f"<th>{html.escape(h)}</th>" for h, _m in columns)
    rows = "".join(
        f"<tr><th>{lab}</th><td class=l>{u}</td>"
        + "".join(f"<td>{num((m or {}).get(k), s)}</td>" for _h, m in columns) + "</tr>"
        for k, lab, u, s in METRICS)
    return f"<table><tr><th>metric</th><th class=l>unit</th>{head}</tr>{rows}</table>"


def _speed_cell(kmh) -> str:
    try:
        v = float(kmh)
    except (TypeError, ValueError):
        return "&ndash;"
    return f"{v:.4g}"


def sweep_table(rows: Sequence[dict], *, groups: Sequence[tuple[str, Sequence[dict]]] = ()
                ) -> str:
    """The sweep, one row per speed and mass (``predict --json``'s rows); with
    ``groups`` (fit label, rows) instead, several fits' rows with a ``fit`` column.
    A row the curves leave out is marked ``unphysical``, with the reason in its
    last cell."""
    fit_head = "<th>fit</th>" if groups else ""
    head = (f"<tr>{fit_head}<th>speed (km/h)</th>"
            + "".join(f"<th>{h}</th>" for _k, h, _s in _SWEEP[:4])
            + "<th>ASI class (EN 1317-2)</th>"
            + "".join(f"<th>{h}</th>" for _k, h, _s in _SWEEP[4:])
            + "<th class=l>notes</th></tr>")
    body = ("".join(sweep_rows(r, fit_label=lab) for lab, r in groups) if groups
            else sweep_rows(rows))
    return f"<table class=sweep>{head}{body}</table>"


def sweep_rows(rows: Sequence[dict], *, fit_label: str | None = None) -> str:
    """The ``<tr>`` of :func:`sweep_table` (a comparison puts several fits' in one)."""
    out = []
    for r in rows:
        why = excluded_reason(r)
        cls = " class=unphysical" if why else ""
        mark = (f"<b>{html.escape('unphysical, excluded from the curves')}</b>: "
                f"{html.escape(si_text(why))}") if why else ""
        if r.get("envelope") == "outside":
            cls = cls or " class=outside"
            ext = [str(x) for x in r.get("extrapolated") or ()]
            what = f" ({', '.join(ext)} extrapolated)" if ext else ""
            mark = ("beyond the crush the calibration tests reached" + what
                    + ("; " + mark if mark else ""))
        if r.get("calibration_point"):
            mark = "calibration test" + ("; " + mark if mark else "")
        cells = [f"<td class=l>{html.escape(fit_label)}</td>"] if fit_label is not None else []
        cells.append(f"<td>{_speed_cell(r.get('speed_kmh'))}</td>")
        cells += [f"<td>{num(r.get(k), s)}</td>" for k, _h, s in _SWEEP[:4]]
        cells.append(f"<td class=l>{html.escape(asi_class_label(r.get('asi_class')))}</td>")
        cells += [f"<td>{num(r.get(k), s)}</td>" for k, _h, s in _SWEEP[4:]]
        cells.append(f"<td class=l>{mark}</td>")
        out.append(f"<tr{cls}>{''.join(cells)}</tr>")
    return "".join(out)


def parameters_table(model, columns: Sequence[tuple[str, dict]], *,
                     fixed: Sequence[set] | None = None) -> str:
    """Parameters with unit and meaning, one value column per fit (``columns``: heading
    and parameters); ``model`` (one, or one per fit) declares units and meanings."""
    models = model if isinstance(model, (list, tuple)) else [model]
    units = {s.name: s.unit for m in reversed(models) for s in m.specs}
    desc = {s.name: s.description for m in reversed(models) for s in m.specs}
    names: list[str] = []
    for _h, params in columns:
        names += [n for n in params if n not in names]
    fixed = list(fixed or [set()] * len(columns))
    head = "".join(f"<th>{html.escape(h)}</th>" for h, _p in columns)
    rows = []
    for n in names:
        vals = "".join(f"<td>{num(p.get(n))}</td>" for _h, p in columns)
        fx = " (fixed from the test)" if any(n in f for f in fixed) else ""
        rows.append(f"<tr><th>{html.escape(n)}</th>{vals}<td class=l>"
                    f"{html.escape(units.get(n, ''))}</td><td class=l>"
                    f"{html.escape(desc.get(n, ''))}{fx}</td></tr>")
    return (f"<table><tr><th>name</th>{head}<th class=l>unit</th><th class=l>meaning</th></tr>"
            f"{''.join(rows)}</table>")


def plain(v: Any, *, _nested: bool = False) -> str:
    """A provenance value as a person reads it: an object as ``key value; ...`` (one
    inside another in parentheses, comma-separated), a list comma-separated,
    numbers to 4 significant digits."""
    if isinstance(v, dict):
        items = [f"{k} {plain(x, _nested=True)}" for k, x in v.items()
                 if x is not None and x != [] and x != {}]
        return f"({', '.join(items)})" if _nested else "; ".join(items)
    if isinstance(v, (list, tuple)):
        return ", ".join(plain(x, _nested=True) for x in v)
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def average_text(avg: dict) -> str:
    """The provenance of an averaged channel in words: which channels, and their
    spread, of the raw signals and after conditioning, where the file has both."""
    chans = "+".join(str(c) for c in avg.get("channels") or [])
    out = [f"mean of channels {chans}"]
    for key, what in (("spread", "raw signals"), ("spread_conditioned", "conditioned")):
        sp = avg.get(key) or {}
        parts = [f"{lab} {sp[k]:.3g} g" for k, lab in (
            ("rms_between_g", "rms difference between them"),
            ("max_abs_diff_g", "largest from the mean")) if isinstance(sp.get(k), (int, float))]
        if parts:
            out.append(f"{what}: " + ", ".join(parts))
    cm = avg.get(MK.max_crush_m)
    if cm:
        out.append("Cm of each " + ", ".join(f"{float(c):.4g}" for c in cm) + " m")
    return "; ".join(out)
