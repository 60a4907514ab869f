"""One HTML report of several fits side by side: each fit in its own colour
(:data:`crashlpm.report.style.FIT_COLOURS`), its test-and-model curves, force
and crush, predictions and predicted pulses overlaid, and the fits' summary,
metrics, parameters and sweep in tables with a column (or rows) per fit.

Every file is read, checked and run before anything is drawn, so a bad file
stops the report with its name and nothing is written.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..units import kmh_to_mps
from . import figures as F
from .fit_report import FitReport, _svg, page, provenance, provenance_text, summary
from .fitdata import FitData, prepare_fit_data
from .style import FIT_COLOURS, PALETTE, si_text
from .tables import metrics_table, num, parameters_table, sweep_table

__all__ = ["build_compare_report", "fit_labels"]


def fit_labels(sources: Sequence[str]) -> list[str]:
    """Short names of the fits: their file names, made unique by their position."""
    names = [Path(str(s)).stem or f"fit {i + 1}" for i, s in enumerate(sources)]
    return [n if names.count(n) == 1 else f"{n} ({i + 1})" for i, n in enumerate(names)]


def _same_test(fits: Sequence[FitData]) -> bool:
    """Whether every fit was calibrated to the same test channel (drawn once, black)."""
    from ..calibrate.result import calibration_tests

    keys = {tuple((str(t.get("path")), str(t.get("channel"))) for t in calibration_tests(d.fit))
            for d in fits}
    return (len(keys) == 1 and all(t.test for d in fits for t in d.tests)
            and not any("None" in pair for pair in next(iter(keys))))


def build_compare_report(fits: Sequence[Any], *, speeds_kmh: Sequence[float] | None = None,
                         extrapolation: str | None = None) -> FitReport:
    """Render one report of several fits (fit files, their content or ``Fit`` values;
    ``speeds_kmh`` and ``extrapolation`` as in
    :func:`crashlpm.report.fit_report.build_fit_report`, the same for every fit)."""
    sources = [str(f) if isinstance(f, (str, Path)) else "" for f in fits]
    data = [prepare_fit_data(f, speeds_kmh=speeds_kmh, extrapolation=extrapolation,
                             source=s) for f, s in zip(fits, sources)]
    labels = fit_labels([d.source or f"fit {i + 1}" for i, d in enumerate(data)])
    colours = [FIT_COLOURS[i % len(FIT_COLOURS)] for i in range(len(data))]
    shared = _same_test(data)
    series, models_xf, tests_xf = [], [], []
    for i, (d, lab, col) in enumerate(zip(data, labels, colours)):
        many = len(d.tests) > 1
        for tr in d.tests:
            at = f" at {tr.label}" if many else ""
            if tr.test and (not shared or i == 0):
                name, t, a, v, x = tr.test[0]
                tcol = PALETTE["test"] if shared else col   # each test named in the legend
                series.append(((f"{tr.label}: {name}" if many else f"test: {name}")
                               if shared else f"{lab}: {tr.label}", t, a, v, x, tcol, "test"))
                tests_xf.append(((tr.label if many else "test") if shared
                                 else f"{lab}: {tr.label}", tr.test[0][4],
                                 -tr.mass_kg * tr.test[0][2], tcol))
            name, t, a, v, x = tr.bodies[0]
            series.append((f"{lab}: model{at}", t, a, v, x, col, "model"))
            models_xf.append((f"{lab}: model{at}", tr.crush, tr.force, col))
    figs: dict[str, Any] = {"kinematics": F.curves_figure(series)}
    d0 = data[0]
    figs["force_crush"] = F.force_crush_figure(None, None, models=models_xf,
                                               tests=tests_xf if shared else None)
    speeds = {round(tr.speed_kmh, 6) for d in data for tr in d.tests}
    if len(speeds) == 1:
        cal = d0.checked.speed_mps
    elif shared:  # the tests the fits share, once each
        cal = [(kmh_to_mps(tr.speed_kmh), tr.label, PALETTE["calibration"]) for tr in d0.tests]
    else:  # every fit's tests, in the fit's colour
        cal = [(kmh_to_mps(tr.speed_kmh), lab if len(d.tests) == 1 else f"{lab}: {tr.label}", col)
               for d, lab, col in zip(data, labels, colours) for tr in d.tests]
    figs["sweep"] = F.sweep_figure(
        [d.sweep_curve(label=lab, colour=col, excluded_colour=col)
         for d, lab, col in zip(data, labels, colours)],
        calibrated_mps=cal,
        calibrated_range_mps=d0.calibrated_range_mps if len(data) == 1 else None)
    from .bands import _predicted_pulses

    figs["pulses"] = F.pulses_compare_figure(
        [(lab, col, _predicted_pulses(d.pred)) for d, lab, col in zip(data, labels, colours)])
    notes = tuple(f"{lab}: {n}" for d, lab in zip(data, labels) for n in d.notes)
    body = _body(data, labels, colours, figs, shared, notes)
    title = "comparison of " + ", ".join(labels)
    return FitReport(html=page(title, body), figures=figs, notes=notes,
                     prediction={lab: d.sweep for d, lab in zip(data, labels)})


def _body(data, labels, colours, figs, shared, notes) -> str:
    e = html.escape
    svg = {k: _svg(f) for k, f in figs.items()}
    fits = "".join(
        f"<tr><td class=l><span style=\"color:{col}\">&#9632;</span> {e(lab)}</td>"
        f"<td class=l>{summary(d)}</td><td class=l>{e(d.source)}</td>"
        f"<td>{num((d.fit.get('iso18571') or {}).get('overall'))}</td></tr>"
        for d, lab, col in zip(data, labels, colours))
    cols = []
    if shared:
        cols = [(t.label, t.metrics_test) for t in data[0].tests]
    for d, lab in zip(data, labels):
        many = len(d.tests) > 1
        for t in d.tests:
            if not shared and t.metrics_test:  # a hand-written fit has no test
                cols.append((f"{lab}: {t.label}", t.metrics_test))
            cols.append((f"{lab}: model" + (f" at {t.label}" if many else ""),
                         t.metrics_model))
    params = parameters_table([d.model for d in data],
                              [(lab, d.params) for d, lab in zip(data, labels)],
                              fixed=[set((d.fit.get("space") or {}).get("fixed", {}))
                                     for d in data])
    sweep = sweep_table([], groups=[(lab, d.sweep["rows"]) for d, lab in zip(data, labels)])
    warn = "".join(f"<li>{e(lab)}: {e(si_text(w))}</li>" for d, lab in zip(data, labels)
                   for w in d.sweep.get("warnings", []))
    provs = [provenance(d) for d in data]
    keys = list(dict.fromkeys(k for p in provs for k in p))
    head = "".join(f"<th>{e(lab)}</th>" for lab in labels)
    pv = "".join(f"<tr><th>{e(str(k))}</th>"
                 + "".join(f"<td class=l>{e(provenance_text(k, p.get(k, '')))}</td>"
                           for p in provs)
                 + "</tr>" for k in keys)
    note = "".join(f"<p class=note>{e(si_text(n))}</p>" for n in notes)
    return f"""<h2>Fits compared</h2>
<table id=fits><tr><th>fit</th><th class=l>summary</th><th class=l>file</th><th>ISO 18571 overall</th></tr>
{fits}</table>
{note}
<h2>Test and model</h2>{svg['kinematics']}
<h2>Metrics</h2>{metrics_table(cols)}
<h2>Force and crush</h2>{svg['force_crush']}
<h2>Prediction at other speeds</h2>{svg['sweep']}
<p>Predicted pulses, one panel per speed:</p>{svg['pulses']}
{sweep}
{'<ul class=note>' + warn + '</ul>' if warn else ''}
<h2>Parameters</h2>{params}
<h2>Provenance</h2><table class=prov><tr><th></th>{head}</tr>{pv}</table>"""
