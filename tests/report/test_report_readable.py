"""The report reads as one document: one unit system stated at the top, one palette
with test, model and prediction apart, labelled reference lines, one wording of the
ASI classes, and the prediction rows that are not predictions marked, not drawn."""

from __future__ import annotations

import re

import numpy as np
import pytest

from crashlpm.report.fit_report import build_fit_report
from crashlpm.report.style import EXCLUDED_LABEL, OKABE_ITO, PALETTE, UNITS_LINE

OKABE = {c.lower() for c in OKABE_ITO}


@pytest.fixture(scope="module")
def demo_report(demo_fit):
    rep = build_fit_report(demo_fit)
    yield rep
    rep.close()


@pytest.fixture(scope="module")
def fem_report(fem_fit):
    rep = build_fit_report(fem_fit, extrapolation="linear")
    yield rep
    rep.close()


def _lines(fig):
    return [ln for ax in fig.axes for ln in ax.lines]


def _legend_texts(fig):
    return [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().texts]


def test_units_are_stated_once_at_the_top_and_kept_throughout(demo_report, demo_fit):
    html = demo_report.html
    assert html.count(UNITS_LINE) == 1
    assert html.index("id=units") < html.index("<h2>")
    # one unit per quantity, the command line's: speeds and THIV in km/h, no m/s beside
    for other in ("(ms)", "kN", "impact speed (m/s)", "speed (m/s)", "THIV (m/s)"):
        assert other not in html, other
    assert not re.search(r"[0-9] m/s \([0-9.]+ km/h\)", html)   # no speed said twice
    # axis labels (the SVG keeps its text as text)
    for label in ("time from contact (s)", "velocity (m/s)", "displacement (m)", "force (N)",
                  "stiffness k(x) (N/m)", "damping c(v) (N*s/m)", "impact speed (km/h)"):
        assert label in html, label
    assert "<th>speed (km/h)</th>" in html
    import json

    fit = json.loads(demo_fit.read_text())
    tm = fit["metrics_model"]["time_of_max_crush_s"]
    assert f"<td>{tm:.4g}</td>" in html          # tm in s, as the fit file keeps it
    thiv = fit["metrics_model"]["thiv_kmh"]
    assert re.search(rf"THIV</th><td class=l>km/h</td><td>[0-9.]+</td>"
                     rf"<td>{thiv:.4g}</td>", html)   # as on the command line
    assert "calibrated at 56 km/h, 1500 kg" in html


def test_the_sweep_axis_is_in_kmh(demo_report):
    sweep = demo_report.figures["sweep"]
    for ax in sweep.axes:
        assert ax.get_xlabel() == "impact speed (km/h)"
        line = next(ln for ln in ax.lines if ln.get_gid() == "prediction-line")
        assert np.allclose(line.get_xdata(), [40, 48, 56, 64, 72])


def test_test_model_and_prediction_have_their_own_colours_from_one_palette(demo_report):
    kin = demo_report.figures["kinematics"]
    colours = {ln.get_gid(): ln.get_color().lower() for ln in _lines(kin)}
    assert colours["test-line"] == PALETTE["test"].lower()
    assert colours["model-line"] == PALETTE["model"].lower()
    assert len({PALETTE["test"], PALETTE["model"], PALETTE["prediction"]}) == 3
    sweep = demo_report.figures["sweep"]
    pred = [ln for ln in _lines(sweep) if ln.get_gid() == "prediction-line"]
    assert pred and all(ln.get_color().lower() == PALETTE["prediction"].lower() for ln in pred)
    for name, fig in demo_report.figures.items():
        assert {ln.get_color().lower() for ln in _lines(fig)} <= OKABE, name
        labelled = [ln for ln in _lines(fig) if not ln.get_label().startswith("_")]
        if len(labelled) > 1 or len(fig.axes[0].lines) > 1:
            assert any(ax.get_legend() for ax in fig.axes), name


def test_reference_lines_are_named_in_the_legend(demo_report):
    sweep = demo_report.figures["sweep"]
    cal = [ln for ln in _lines(sweep) if ln.get_gid() == "calibration-line"]
    assert len(cal) == 2 and all(np.allclose(ln.get_xdata(), 56) for ln in cal)
    texts = _legend_texts(sweep)
    assert texts.count("calibration speed 56 km/h") == 2
    assert texts.count("calibrated range") == 2
    ends = _legend_texts(demo_report.figures["characteristics"])
    assert sum(t.startswith("end of the calibrated line") for t in ends) == 2


def test_asi_class_reads_the_same_in_table_and_plot(fem_report):
    html = fem_report.html
    words = "none (ASI &gt; 1.9, above C)"
    assert f"<td class=l>{words}</td>" in html          # the table's cell
    assert f"class {words}" in html                     # the plot's text
    assert "<td class=l>B (ASI &lt;= 1.4)</td>" in html and "class B (ASI &lt;= 1.4)" in html
    assert "class above C" not in html.replace("ASI &gt; 1.9, above C", "")


def test_the_asi_class_names_sit_right_of_the_axes_where_no_marker_covers_them(fem_report):
    ax = fem_report.figures["sweep"].axes[1]
    names = [t for t in ax.texts if t.get_gid() == "asi-class"]
    assert {t.get_text() for t in names} >= {"class A (ASI <= 1.0)",
                                             "class none (ASI > 1.9, above C)"}
    for t in names:  # x in axes fractions: beyond the right edge of the plot
        assert t.get_position()[0] > 1.0 and t.get_ha() == "left"


def test_clamped_rows_are_marked_with_the_reason_and_left_out_of_the_curves(fem_report):
    rows = fem_report.prediction["rows"]
    bad = [r["speed_kmh"] for r in rows if r["flags"]["unphysical"]]
    assert bad == [64.0, 72.0]
    html = fem_report.html
    marked = re.findall(r"<tr class=unphysical>(.*?)</tr>", html)
    assert len(marked) == 2
    assert all("clamped at zero" in m and "excluded from the curves" in m for m in marked)
    assert marked[0].startswith("<td>64</td>") and marked[1].startswith("<td>72</td>")
    sweep = fem_report.figures["sweep"]
    for ax, key in zip(sweep.axes, ("max_crush_m", "asi")):
        line = next(ln for ln in ax.lines if ln.get_gid() == "prediction-line")
        assert np.allclose(line.get_xdata(), [40, 48, 56])
        marks = [c for c in ax.collections if c.get_gid() == "unphysical-marker"]
        assert len(marks) == 1
        want = [(r["speed_kmh"], r[key]) for r in rows if r["flags"]["unphysical"]]
        assert np.allclose(marks[0].get_offsets(), want)
        assert EXCLUDED_LABEL in [t.get_text() for t in ax.get_legend().texts]
    # the predicted pulses: named in the legend, not drawn
    pulses = _legend_texts(fem_report.figures["pulses"])
    assert f"64 km/h: {EXCLUDED_LABEL}" in pulses
    assert sum(ln.get_gid() == "prediction-line" for ln in _lines(fem_report.figures["pulses"])) == 3


def test_a_diverged_row_is_marked_at_the_top_edge(soft_fit):
    rep = build_fit_report(soft_fit, speeds_kmh=[30, 40, 90])
    try:
        assert "the run diverged: no metrics" in re.findall(
            r"<tr class=unphysical>(.*?)</tr>", rep.html)[0]
        ax = rep.figures["sweep"].axes[0]
        marks = [c for c in ax.collections if c.get_gid() == "unphysical-marker"]
        assert len(marks) == 1 and np.allclose(marks[0].get_offsets(), [[90.0, 0.95]])
    finally:
        rep.close()


def test_the_ensemble_band_of_the_calibration_run_is_shaded_and_edged(two_test_fit):
    rep = build_fit_report(two_test_fit, speeds_kmh=[56])
    rep.close()
    kin = rep.figures["kinematics"]
    bands = [c for ax in kin.axes for c in ax.collections if c.get_gid() == "ensemble-band"]
    assert len(bands) == 3                       # acceleration, velocity, displacement
    for b in bands:
        assert b.get_facecolor()[0][3] >= 0.3    # alpha: visible against white
        assert b.get_edgecolor()[0][3] >= 0.8 and b.get_linewidth()[0] > 0


def test_rows_beyond_the_tested_crush_are_marked_in_table_and_figure():
    from crashlpm.report import figures as F
    from crashlpm.report.tables import sweep_table

    rows = [{"speed_kmh": v, "mass_kg": 1500.0, "max_crush_m": cm, "asi": 1.0 + v / 100,
             "envelope": env, "extrapolated": ext, "flags": {}}
            for v, cm, env, ext in ((56, 0.63, "inside", []), (72, 0.80, "outside", ["crush"]))]
    html = sweep_table(rows)
    marked = re.findall(r"<tr class=outside>(.*?)</tr>", html)
    assert len(marked) == 1 and marked[0].startswith("<td>72</td>")
    assert "beyond the crush the calibration tests reached (crush extrapolated)" in marked[0]
    fig = F.sweep_figure([{"label": "prediction", "colour": PALETTE["prediction"],
                           "speed_mps": np.array([56, 72]) / 3.6, "cm": np.array([0.63, 0.8]),
                           "asi": np.array([1.56, 1.72]), "excluded": np.array([False, False]),
                           "outside": np.array([False, True])}])
    try:
        for ax, y in zip(fig.axes, (0.8, 1.72)):
            (m,) = [c for c in ax.collections if c.get_gid() == "outside-marker"]
            assert np.allclose(m.get_offsets(), [[72, y]])
            assert "beyond the tested crush" in [t.get_text() for t in ax.get_legend().texts]
    finally:
        F.close(fig)
