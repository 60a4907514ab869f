"""The self-contained HTML report of a fit.

One file that opens offline: figures are inline SVG (matplotlib), styles
inline, no script. Contents: test vs model acceleration, velocity and
displacement; force-crush curve; the force on the barrier against time and
crush (the model's and the one the test's accelerometers imply); stiffness
and damping characteristics;
the speed sweep (Cm and ASI against speed with the ASI class bands) and its
table; parameter table with units; metrics of test and model side by side;
optimizer history; provenance.
"""

from __future__ import annotations

import html
import io
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..metricspec import MK
from . import figures as F
from .characteristics import characteristics_figure, front_characteristics_figure
from .figures import svg_text as _svg
from .fitdata import DEFAULT_SWEEP_KMH, FitData, prepare_fit_data
from .loadcell import front_structure_section
from .style import PALETTE, UNITS_LINE, si_text
from .tables import average_text, metrics_table, num, parameters_table, plain, sweep_table
from .two_body import two_body_sections

__all__ = ["FitReport", "build_fit_report", "write_report", "DEFAULT_SWEEP_KMH", "page"]


@dataclass(frozen=True, eq=False)
class FitReport:
    """A rendered report: the HTML text and its figures.

    Attributes
    ----------
    html : str
    figures : dict
        name -> matplotlib Figure (still open, for saving as PNG/SVG).
    notes : tuple of str
        What could not be shown and why (e.g. a fit file that holds no test pulse).
    prediction : dict
        The sweep the report shows: ``crashlpm predict --json``'s object.
    """

    html: str
    figures: dict = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    prediction: dict = field(default_factory=dict, repr=False)

    def save_figures(self, folder, *, fmt: str = "png") -> list[Path]:
        """Write every figure to ``folder`` as ``NAME.png`` or ``NAME.svg`` (atomically)."""
        from ..io import write_bytes_atomic

        out = []
        for name, fig in self.figures.items():
            buf = io.BytesIO()
            fig.savefig(buf, format=fmt, dpi=130, bbox_inches="tight")
            out.append(write_bytes_atomic(Path(folder) / f"{name}.{fmt}", buf.getvalue()))
        return out

    def close(self) -> None:
        import matplotlib.pyplot as plt

        for fig in self.figures.values():
            plt.close(fig)


def build_fit_report(fit, *, speeds_kmh: Sequence[float] | None = None,
                     speeds_mps: Sequence[float] | None = None,
                     extrapolation: str | None = None, source: str = "") -> FitReport:
    """Render the report of a fit.

    Parameters
    ----------
    fit : Fit, str, PathLike or mapping
        A :class:`~crashlpm.calibrate.Fit`, a fit file (``crashlpm fit``,
        or hand-written with ``model``, ``parameters``, ``mass_kg`` and
        ``speed_kmh``) or its content.
    speeds_kmh, speeds_mps : sequence of float, optional
        Speeds of the sweep (default :data:`DEFAULT_SWEEP_KMH`).
    extrapolation : str, optional
        Rule beyond the piecewise lines' ends, of the sweep and of the
        drawn characteristics alike (default: the prediction default, as
        ``crashlpm predict`` and ``simulate``).
    source : str
        The fit file's path, for the provenance table.
    """
    from .bands import _calibration_band, _predicted_pulses

    d = prepare_fit_data(fit, speeds_kmh=speeds_kmh, speeds_mps=speeds_mps,
                         extrapolation=extrapolation, source=source)
    # the ensemble's envelope around the (first) calibration run
    band = _calibration_band(d.checked, d.rule, d.run) if d.pred.member_batches else None
    many = len(d.tests) > 1
    figs: dict[str, Any] = {"kinematics": F.kinematics_figure(
        d.test, d.bodies, band=band, tests=[
            (t.label, t.test, t.bodies, t.colour, t.model_colour) for t in d.tests]
        if many else None)}
    if many:  # every test's -m a and the model's force at its speed and mass
        figs["force_crush"] = F.force_crush_figure(
            None, None, tests=[(t.label, t.test[0][4], -t.mass_kg * t.test[0][2], t.colour)
                               for t in d.tests if t.test],
            models=[(f"model at {t.label}", t.crush, t.force, t.model_colour)
                    for t in d.tests])
    else:
        b0 = d.run.bodies[0]
        mass = d.checked.mass_kg
        test_xf = (d.test[0][4], -mass * d.test[0][2]) if d.test else None
        figs["force_crush"] = F.force_crush_figure(test_xf, (d.crush, b0.force))
    barrier = _barrier(d)
    if barrier is not None:
        figs["barrier"] = F.barrier_figure(*barrier[:4], test=barrier[4])
    if isinstance(d.characteristics, dict):
        figs["characteristics"] = front_characteristics_figure(d.characteristics)
    elif d.characteristics is not None:
        figs["characteristics"] = characteristics_figure(*d.characteristics[0],
                                                         **d.characteristics[1])
    front = front_structure_section(d.checked)  # crush work, and a load-cell wall's force
    if front is not None and front.figure is not None:
        figs["load_cells"] = front.figure
    figs["sweep"] = F.sweep_figure(
        [d.sweep_curve(label="prediction", colour=PALETTE["prediction"])],
        calibrated_mps=d.calibration_speeds_mps, calibrated_range_mps=d.calibrated_range_mps)
    figs["pulses"] = F.pulses_figure(_predicted_pulses(d.pred))
    hist = d.fit.get("history") or []
    if hist:
        figs["history"] = F.history_figure(hist)
    page = _page(d, figs, front=front.html if front is not None else "")
    return FitReport(html=page, figures=figs, notes=d.notes, prediction=d.sweep)


def write_report(fit, out, *, figures=None, fmt: str = "png", **options: Any) -> Path:
    """Write the HTML report of ``fit`` to ``out`` (atomically); the path written.

    ``figures`` (a folder) also gets every figure as PNG or SVG (``fmt``);
    ``options`` are those of :func:`build_fit_report`.
    """
    from ..io import write_text_atomic

    rep = build_fit_report(fit, **options)
    try:
        path = write_text_atomic(out, rep.html)
        if figures is not None:
            rep.save_figures(figures, fmt=fmt)
    finally:
        rep.close()
    return path


_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1250px; color: #222; }
table { border-collapse: collapse; margin: 0.8em 0; }
th, td { border: 1px solid #ccc; padding: 3px 9px; text-align: right; }
td.l, th.l { text-align: left; } tr th:first-child { text-align: left; }
table.sweep td { white-space: nowrap; } table.sweep td:last-child { white-space: normal; }
td.l, th.l, table.sweep td:last-child { text-align: left; }
tr.unphysical td { background: #f5e3ee; color: #6b2350; }
tr.outside td { background: #fdf6d8; }
svg { max-width: 100%; height: auto; }
.note { color: #8a4b00; } .prov { color: #555; font-size: 90%; }
.units { background: #eef4fa; padding: 0.4em 0.7em; border-left: 4px solid #0072B2; }
"""


_BAND_TEXT = ("Shaded: the band, the range over the fit's ensemble (parameter sets that match "
              "the test as well as the best one within the likelihood-ratio threshold) widened "
              "by the model-form allowance. ")


def page(title: str, body: str) -> str:
    """A whole report page: the units line first, then ``body``."""
    stamp = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>crashlpm fit report: {html.escape(title)}</title>
<style>{_STYLE}</style></head><body>
<h1>{html.escape(title)}</h1>
<p class=units id=units>{UNITS_LINE}</p>
{body}
<p class=prov>Report written {stamp} by crashlpm {__version__}. ASI per EN 1317-1:2010
(x only), its classes per EN 1317-2; OLC per Euro NCAP. Prediction rows whose run diverged,
had a line clamped at zero or failed the plausibility check (a rebound faster than the
closing speed, a restitution above 1, an element far faster than the closing speed) are
marked in the table and drawn as hollow crosses, outside the curves; rows whose crush goes
beyond the largest crush a calibration test reached are marked in the table and drawn as
hollow circles on the curves.</p>
</body></html>
"""


def provenance(d: FitData) -> dict:
    """The provenance rows of a fit: its file's, the software, the search and the rules."""
    fit, sweep = d.fit, d.sweep
    prov = dict(fit.get("provenance") or {})
    prov.setdefault("fit file", d.source)
    prov.setdefault("software", f"crashlpm {fit.get('crashlpm_version', __version__)}")
    for key in ("optimizer", "seed", "objective", "window_s", "scheme", "nfev", "generations",
                "elapsed_s", "kernel_s", "termination"):
        if key in fit:
            prov[key] = fit[key]
    prov["extrapolation (calibration)"] = fit.get("extrapolation") or "linear"
    prov["extrapolation (prediction, curves)"] = sweep.get("extrapolation", "")
    return prov


def summary(d: FitData) -> str:
    """``Model ... calibrated at 56 and 64 km/h, 1500 kg, cost ...``: every
    calibration test."""
    from ..calibrate.result import calibration_tests, calibration_text

    fit, e = d.fit, html.escape
    tests = calibration_tests(fit)
    opts = plain(fit.get("model_options") or {})
    return (f"Model <b>{e(d.model.name)}</b>{f' ({e(opts)})' if opts else ''} "
            f"calibrated at {e(calibration_text(tests))}"
            f"{f' ({len(tests)} tests)' if len(tests) > 1 else ''}"
            f"{_cost(fit.get('cost'), fit)}.")


def metrics_columns(d: FitData) -> list[tuple[str, dict]]:
    """The metrics table's columns: test and model of every calibration test."""
    if len(d.tests) < 2:
        return [("test", d.fit.get("metrics_test") or {}),
                ("model", d.fit.get("metrics_model") or {})]
    out = []
    for t in d.tests:
        out += [(t.label, t.metrics_test), (f"model at {t.label}", t.metrics_model)]
    return out


def rating_table(d: FitData) -> str:
    """The ISO/TS 18571 rating of the model against each calibration test ('' when the
    fit file has none)."""
    from ..calibrate.result import calibration_tests

    tests = calibration_tests(d.fit)
    ratings = [(t.label, r.get("iso18571")) for t, r in zip(d.tests, tests)]
    if len(ratings) < 2:
        ratings = [("test", d.fit.get("iso18571"))]
    ratings = [(lab, r) for lab, r in ratings if isinstance(r, dict)]
    if not ratings:
        return ""
    keys = (("overall", "overall"), ("corridor", "corridor"), ("phase", "phase"),
            ("magnitude", "magnitude"), ("slope", "slope"))
    head = "".join(f"<th>{html.escape(lab)}</th>" for lab, _r in ratings)
    rows = "".join(f"<tr><th>{lab}</th>" + "".join(f"<td>{num(r.get(k))}</td>"
                                                   for _l, r in ratings) + "</tr>"
                   for k, lab in keys)
    return ("<h3>ISO/TS 18571 rating of the model's acceleration against the test</h3>"
            "<p>0 to 1 (1: identical); above 0.94 excellent, 0.8 good, 0.58 fair.</p>"
            f"<table id=iso18571><tr><th>score</th>{head}</tr>{rows}</table>")


def phd_note(d: FitData) -> str:
    """Why a model's PHD is near zero where the test's is not: PHD is the largest
    10 ms average of the vehicle's deceleration after the head's contact (the THIV
    time); a one-mass model's pulse ends when its front leaves the barrier, so
    after that time it has nothing left to average. '' when the model's PHD is
    not far below the test's."""
    mt, mm = d.fit.get("metrics_test") or {}, d.fit.get("metrics_model") or {}
    pt, pm, tt = mt.get(MK.phd_g), mm.get(MK.phd_g), mm.get(MK.thiv_time_s)
    if not all(isinstance(v, (int, float)) for v in (pt, pm)) or not pt > 0 \
            or pm > 0.25 * pt:
        return ""
    f = np.asarray(d.run.bodies[0].force, float)
    t = np.asarray(d.run.t, float)
    k = int(np.argmax(np.abs(f)))
    after = np.flatnonzero(np.abs(f[k:]) <= 1e-6 * max(float(np.abs(f).max()), 1e-300))
    sep = f" (its force is zero from {t[k + after[0]]:.3g} s)" if after.size else ""
    when = f" at {tt:.3g} s" if isinstance(tt, (int, float)) else ""
    return (f"<p class=note id=phd-note>PHD: the test's {pt:.3g} g against the model's "
            f"{pm:.2g} g. PHD is the largest 10 ms average of the vehicle's deceleration "
            f"after the head's contact{when} (the THIV time). The model's front has left "
            f"the barrier by then{sep}: a lumped model has no deceleration after its "
            f"pulse, while the test's is the measured tail (ringing of the structure, "
            f"secondary contacts). Read the model's PHD as undefined, not as zero.</p>")


def provenance_text(key: str, value) -> str:
    """A provenance cell in words (an averaged channel's spread, labelled)."""
    if key == "average" and isinstance(value, dict):
        return average_text(value)
    return plain(value)


def _barrier(d: FitData):
    """``(t, force, parts, crush, test)`` of the barrier figure, or None (no barrier).

    The test's force is the sum over the measured bodies of mass times
    deceleration (with the model's body masses), on the first body's times;
    None when the test does not measure every body of the model.
    """
    from ..analysis import barrier_force

    b = barrier_force(d.run)
    if b is None:
        return None
    test = None
    if d.test and len(d.test) == len(d.run.bodies):
        t0, x0 = d.test[0][1], d.test[0][4]
        f = np.zeros_like(np.asarray(t0, dtype=float))
        for (_name, t, a, _v, _x), body in zip(d.test, d.run.bodies):
            f -= body.mass_kg * np.interp(t0, t, a)
        test = (t0, f, x0)
    return b["t_s"], b["force_n"], b["elements"], d.crush, test


def _page(d: FitData, figs, *, front: str = "") -> str:
    e = html.escape
    fit, sweep = d.fit, d.sweep
    fixed = set((fit.get("space") or {}).get("fixed", {}))
    warn = "".join(f"<li>{e(si_text(w))}</li>" for w in sweep.get("warnings", []))
    pv = "".join(f"<tr><th>{e(str(k))}</th><td class=l>{e(provenance_text(k, v))}</td></tr>"
                 for k, v in provenance(d).items())
    note = "".join(f"<p class=note>{e(si_text(n))}</p>" for n in d.notes)
    title = (fit.get("provenance") or {}).get("title") or fit.get("model")
    svg = {k: _svg(f) for k, f in figs.items()}
    what = ("Characteristics of the front structure" if isinstance(d.characteristics, dict)
            else "Stiffness and damping characteristics")
    char = (f"<h2>{what}</h2>{svg['characteristics']}" if "characteristics" in svg else "")
    hist = (f"<h2>Optimizer history</h2>{svg['history']}" if "history" in svg else "")
    barrier = (f"<h2>Barrier force</h2>{svg['barrier']}" if "barrier" in svg else "")
    body = f"""<p>{summary(d)}</p>
{note}
<h2>Test and model</h2>{svg['kinematics']}
<h2>Metrics</h2>
{metrics_table(metrics_columns(d))}
{phd_note(d)}
{rating_table(d)}
{two_body_sections(fit)}
<h2>Force and crush</h2>{svg['force_crush']}
{front}
{barrier}
{char}
<h2>Prediction at other speeds ({e(sweep.get('extrapolation', ''))} extrapolation)</h2>
{svg['sweep']}
<p>{_BAND_TEXT if d.pred.member_batches else ""}Predicted pulses:</p>
{svg['pulses']}
{sweep_table(sweep["rows"])}
{'<ul class=note>' + warn + '</ul>' if warn else ''}
<h2>Parameters</h2>
{parameters_table(d.model, [("value", d.params)], fixed=[fixed])}
{hist}
<h2>Provenance</h2><table class=prov>{pv}</table>"""
    return page(str(title), body)


def _cost(cost, fit) -> str:
    if cost is None:
        return ""
    obj = (fit.get("objective") or {}).get("name", "")
    return f", {html.escape(obj)} cost {float(cost):.4g} with {html.escape(str(fit.get('optimizer', '')))}"
