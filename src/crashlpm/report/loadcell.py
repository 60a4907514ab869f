"""A fit's force-crush curve against the test's load-cell barrier.

A front-structure fit of a floor accelerometer draws the force the car's
front pushes on the barrier as the model sees it. When the test was run into
a load-cell wall (:mod:`crashlpm.io.loadcell`), the wall measured that force:
:func:`compare_load_cells` puts the measured barrier force against the car's
crush (the fit's own conditioned pulse integrated twice) beside the fitted
dynamic force-crush curve and the accelerometer's ``-m a``, with how well
they agree, so that a user sees whether the fitted front is the car's:

- ``r2_model``: the coefficient of determination of the fitted force over
  the wall's, on a common crush grid of the loading phase (0 to the smaller
  of the two largest crushes); ``r2_accel`` the same of ``-m a``: a rigid
  car's ``-m a`` would be the wall force (R^2 near 1); a body whose front
  and floor move apart (the floor lags the crushing front, an engine that
  strikes) gives a low one, and a one-mass model fitted to that floor
  cannot do better than its accelerometer;
- ``iso18571``: ISO/TS 18571 of the model's barrier force against the
  wall's, over time, in the fit's rating window;
- the wall's work over the car's crush against the car's kinetic energy
  (somewhat above it on real walls: the cells, the sensor's position and
  the crush integrated from one floor accelerometer do not close the
  balance exactly).

:func:`load_cell_figure` draws it; :func:`load_cell_section` gives a report
section (HTML with the figure inline), None for a test without a load-cell
barrier. :func:`front_structure_section` is what a front-structure fit's
report adds: the crush work's split between the force table and the rate
law (:mod:`crashlpm.models.front_energy`) and, where the test has one, the
load-cell comparison.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..metricspec import MK
from .figures import svg_text as _svg

__all__ = ["LoadCellComparison", "LoadCellSection", "compare_load_cells", "load_cell_figure",
           "load_cell_section", "crush_work_html", "front_structure_section"]


@dataclass(frozen=True)
class LoadCellComparison:
    """The wall's force-crush curve against a fit's (SI).

    Attributes
    ----------
    crush_m : ndarray
        Common crush grid of the loading phase.
    wall_force_n, model_force_n, accel_force_n : ndarray
        On that grid: the wall's total force, the fitted model's barrier
        force, the test's ``-m a``.
    r2_model, r2_accel : float
        R^2 of the model's and of ``-m a`` against the wall (module docstring).
    iso18571 : float or None
        ISO/TS 18571 overall rating of the model's barrier force against the
        wall's over time.
    wall_peak_n, model_peak_n : float
    wall_work_j : float
        The wall's force integrated over the car's crush to its largest crush.
    kinetic_j : float
        The car's kinetic energy at impact.
    cells : int
        Number of force cells summed.
    notes : tuple of str
        Cells left out, and what a reader should know.
    """

    crush_m: np.ndarray
    wall_force_n: np.ndarray
    model_force_n: np.ndarray
    accel_force_n: np.ndarray
    r2_model: float
    r2_accel: float
    iso18571: float | None
    wall_peak_n: float
    model_peak_n: float
    wall_work_j: float
    kinetic_j: float
    cells: int
    notes: tuple[str, ...] = field(default=())

    def to_dict(self) -> dict[str, Any]:
        return {"r2_model": self.r2_model, "r2_accel": self.r2_accel,
                "iso18571": self.iso18571, "wall_peak_n": self.wall_peak_n,
                "model_peak_n": self.model_peak_n, "wall_work_j": self.wall_work_j,
                "kinetic_j": self.kinetic_j, "cells": self.cells, "notes": list(self.notes)}


def _r2(ref: np.ndarray, y: np.ndarray) -> float:
    ss = float(np.sum((ref - ref.mean()) ** 2))
    return 1.0 - float(np.sum((ref - y) ** 2)) / ss if ss > 0 else float("nan")


def _loading(x: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The samples up to the largest crush, crush made non-decreasing (for interp)."""
    im = int(np.argmax(x))
    return np.maximum.accumulate(x[:im + 1]), f[:im + 1]


def compare_load_cells(fit, test=None) -> LoadCellComparison | None:
    """The fit's force-crush curve against the load-cell wall of its test.

    Parameters
    ----------
    fit : Fit, str, PathLike or mapping
        A one-vehicle barrier fit with its test pulse (``crashlpm fit``'s file).
    test : CrashTest, optional
        The test (default: opened from the fit's provenance path).

    Returns
    -------
    LoadCellComparison or None
        None when the test has no load-cell barrier (or the fit keeps no
        test pulse, or its test cannot be found).
    """
    from ..calibrate import load_fit
    from ..errors import ChannelError, CrashLPMError
    from ..io import open_test
    from ..io.loadcell import barrier_force
    from ..metrics import iso18571

    fit = load_fit(fit)
    d = fit.to_dict()
    pulse = d.get("test_pulse") or {}
    path = (d.get("provenance") or {}).get("path")
    if not pulse or (test is None and not path):
        return None
    try:
        test = open_test(path) if test is None else test
        wall = barrier_force(test)
    except (ChannelError, CrashLPMError, OSError):
        return None
    t = np.asarray(pulse["t_s"], float)
    x = np.asarray(pulse["x_m"], float)
    a = np.asarray(pulse["a_mps2"], float)
    mass = float(d["mass_kg"])
    after = wall.time >= 0
    tw, fw = wall.time[after], wall.force_n[after]
    xw = np.interp(tw, t, x)
    run = fit.simulate(time=tw - tw[0])
    body = run.bodies[0]
    xm, fm = np.asarray(body.x, float), np.asarray(body.force, float)
    xw_l, fw_l = _loading(xw, fw)
    xm_l, fm_l = _loading(xm, fm)
    xa_l, fa_l = _loading(x, -mass * a)
    top = min(xw_l[-1], xm_l[-1], xa_l[-1])
    grid = np.linspace(0.0, top, 241)[1:]
    wall_g = np.interp(grid, xw_l, fw_l)
    model_g = np.interp(grid, xm_l, fm_l)
    accel_g = np.interp(grid, xa_l, fa_l)
    win = (d.get("iso18571") or {}).get("window_s") or [0.0, float(tw[-1] - tw[0])]
    try:
        iso = float(iso18571(tw - tw[0], fw, fm, window_s=(float(win[0]), float(win[1])))
                    .overall)
    except CrashLPMError:
        iso = None
    v0 = float(d["speed_kmh"]) / 3.6
    return LoadCellComparison(
        crush_m=grid, wall_force_n=wall_g, model_force_n=model_g, accel_force_n=accel_g,
        r2_model=_r2(wall_g, model_g), r2_accel=_r2(wall_g, accel_g), iso18571=iso,
        wall_peak_n=float(fw.max()), model_peak_n=float(fm.max()),
        wall_work_j=float(np.trapezoid(fw_l, xw_l)), kinetic_j=0.5 * mass * v0 * v0,
        cells=len(wall.cells), notes=tuple(wall.notes()))


def load_cell_figure(cmp: LoadCellComparison):
    """Barrier force (N) against crush (m): the wall's, the fitted model's and the
    test's ``-m a``."""
    from .figures import _legend, _plt
    from .style import PALETTE

    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.0))
    ax.plot(cmp.crush_m, cmp.wall_force_n, lw=1.8, color=PALETTE["test"],
            label=f"load-cell barrier ({cmp.cells} cells)", gid="wall-line")
    ax.plot(cmp.crush_m, cmp.accel_force_n, lw=1.0, alpha=0.7, color=PALETTE["model2"],
            label="test accelerometer (-m a)", gid="test-line")
    ax.plot(cmp.crush_m, cmp.model_force_n, lw=1.6, ls="--", color=PALETTE["model"],
            label=f"fitted model (R² {cmp.r2_model:.2f})", gid="model-line")
    ax.set_xlabel("crush (m)")
    ax.set_ylabel("barrier force (N)")
    ax.grid(alpha=0.3)
    _legend(ax)
    fig.tight_layout()
    return fig


@dataclass(frozen=True)
class LoadCellSection:
    """A report section: ``html`` (the figure inline) and the ``figure`` itself."""

    html: str
    figure: Any
    comparison: LoadCellComparison | None


def load_cell_section(fit, test=None) -> LoadCellSection | None:
    """The report's section of the fit against its test's load-cell barrier, or None
    for a test without one."""
    cmp = compare_load_cells(fit, test)
    if cmp is None:
        return None
    fig = load_cell_figure(cmp)
    iso = "–" if cmp.iso18571 is None else f"{cmp.iso18571:.3f}"
    rows = [("R² of the fitted force over crush against the wall's", f"{cmp.r2_model:.3f}"),
            ("R² of the accelerometer's -m a against the wall's", f"{cmp.r2_accel:.3f}"),
            ("ISO/TS 18571 of the fitted barrier force against the wall's", iso),
            ("peak force: wall / model (kN)",
             f"{cmp.wall_peak_n / 1e3:.0f} / {cmp.model_peak_n / 1e3:.0f}"),
            ("wall's work over the crush / kinetic energy (kJ)",
             f"{cmp.wall_work_j / 1e3:.0f} / {cmp.kinetic_j / 1e3:.0f}")]
    table = "".join(f"<tr><td class=l>{html.escape(k)}</td><td>{v}</td></tr>" for k, v in rows)
    notes = "".join(f"<p class=note>{html.escape(n)}</p>" for n in cmp.notes)
    body = (
        "<h2 id=load-cells>Force-crush against the load-cell barrier</h2>"
        "<p>The barrier force the test's load-cell wall measured (the sum of its force "
        "cells) against the car's crush from the calibration channel, beside the fitted "
        "model's barrier force and the accelerometer's -m a. Where the wall and -m a "
        "part, the car is not one rigid mass at that crush, and a one-mass model fitted "
        "to the accelerometer follows the accelerometer.</p>"
        f"{_svg(fig)}<table>{table}</table>{notes}")
    return LoadCellSection(html=body, figure=fig, comparison=cmp)


def crush_work_html(fit) -> str:
    """A small table of the crush work of a front-structure fit at its own test
    (:func:`crashlpm.models.front_energy.crush_work_of`); '' for other models."""
    from ..calibrate import load_fit
    from ..metricspec import METRICS
    from ..models.front_energy import CRUSH_WORK_KEYS, crush_work_of

    fit = load_fit(fit)
    w = crush_work_of(fit.get_model(), fit.parameters, mass_kg=fit.mass_kg,
                      speed_mps=fit.speed_kmh / 3.6)
    if w is None:
        return ""
    d = w.to_dict()
    rows = []
    for key in CRUSH_WORK_KEYS:
        spec = METRICS[key]
        value = d[key]
        text = (f"{value / 1e3:.1f} kJ" if spec.unit == "J"
                else f"{100 * value:.0f} %" if key == MK.rate_work_share else f"{value:.3f}")
        rows.append(f"<tr><td class=l>{html.escape(spec.name)}</td><td>{text}</td></tr>")
    return ("<h2 id=crush-work>Crush work of the front structure</h2>"
            "<p>The work of the barrier force from contact to the largest crush at the "
            "calibration test, split between the force table (its quasi-static curve) and "
            "the rate law along the run's own crush rate. From one test the split is "
            "decided by the rate law's bounds, not by the test (docs/models.md).</p>"
            f"<table>{''.join(rows)}</table>")


def front_structure_section(fit, test=None) -> LoadCellSection | None:
    """The report section of a front-structure fit: :func:`crush_work_html` and,
    where the fit's test has a load-cell barrier, :func:`load_cell_section` (its
    figure in ``figure``, None without one); None for other models."""
    work = crush_work_html(fit)
    if not work:
        return None
    cells = load_cell_section(fit, test)
    if cells is None:
        return LoadCellSection(html=work, figure=None, comparison=None)
    return LoadCellSection(html=work + cells.html, figure=cells.figure,
                           comparison=cells.comparison)
