"""The report of a collision: both cars' pulses, crushes and forces, their fronts, the band.

One self-contained HTML page (:func:`write_collision_report`): the cars and
the mutual metrics with their band, each car's envelope and the warnings;
a figure of both cars' accelerations, crushes (each front's own and the
mutual crush) and the force between the fronts over time; and a figure of
each front's force-crush curve as its fit has it, with the path the
collision drove it along and the largest crush its barrier test(s)
reached.
"""

from __future__ import annotations

import html
import math
from pathlib import Path

import numpy as np

from ..metricspec import METRICS
from ..units import G, kmh_to_mps
from .figures import _legend, _plt, close
from .figures import svg_text as _svg
from .fit_report import page
from .style import FIT_COLOURS, PALETTE

__all__ = ["collision_sections", "build_collision_report", "write_collision_report"]

_CARS = ("car a", "car b")


def _num(v, digits: int = 4) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{digits}g}" if isinstance(v, float) else html.escape(str(v))


def _label(key: str) -> str:
    spec = METRICS.get(key)
    return html.escape(spec.heading if spec is not None else key)


def _time_figure(col):
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    t = col.t * 1e3
    for i, car in enumerate(col.vehicles):
        c = FIT_COLOURS[i]
        axes[0].plot(t, car.acceleration / G, color=c, lw=1.2, label=_CARS[i])
        axes[1].plot(t, car.crush, color=c, lw=1.2, label=f"{_CARS[i]}: own front")
    axes[1].plot(t, col.mutual_crush, color=PALETTE["test"], lw=1.0, ls="--",
                 label="mutual crush")
    axes[2].plot(t, col.vehicles[0].force / 1e3, color=PALETTE["test"], lw=1.2)
    for ax, lab in zip(axes, ("acceleration, own frame (g)", "crush (m)",
                              "force between the fronts (kN)")):
        ax.set_xlabel("time from contact (ms)")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    _legend(axes[0])
    _legend(axes[1])
    fig.tight_layout()
    return fig


def _front_curve(fit, x):
    """The fit's quasi-static loading force at crushes ``x`` (N), or None."""
    model = fit.get_model()
    if not hasattr(model, "spring_force"):
        return None
    return np.asarray(model.spring_force(fit.parameters, x), dtype=float)


def _front_figure(col, fits):
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for i, (ax, car, fit) in enumerate(zip(axes, col.vehicles, fits)):
        c = FIT_COLOURS[i]
        top = max(float(np.nanmax(car.crush)), car.tested_crush_m
                  if math.isfinite(car.tested_crush_m) else 0.0) * 1.15
        x = np.linspace(0.0, max(top, 1e-3), 200)
        curve = _front_curve(fit, x)
        if curve is not None:
            ax.plot(x, curve / 1e3, color=PALETTE["model"], lw=1.0, ls=":",
                    label="fitted loading curve (rate-free)")
        ax.plot(car.crush, car.force / 1e3, color=c, lw=1.3, label="driven in the collision")
        if math.isfinite(car.tested_crush_m):
            ax.axvline(car.tested_crush_m, color=PALETTE["line_end"], lw=1.0, ls="--",
                       label=f"largest tested crush {car.tested_crush_m:.3f} m")
        ax.set_title(f"{_CARS[i]}: {fit.model} ({Path(str(car.fit)).name})", fontsize=9)
        ax.set_xlabel("own front's crush (m)")
        ax.set_ylabel("force (kN)")
        ax.grid(alpha=0.3)
        _legend(ax)
    fig.tight_layout()
    return fig


def _table(col) -> str:
    keys = [k for k in col.vehicles[0].metrics]
    rows = []
    for k in keys:
        cells = []
        for i, car in enumerate(col.vehicles):
            b = col.band.get(f"vehicles.{i}.{k}")
            band = f" [{_num(b[0])}, {_num(b[1])}]" if b else ""
            cells.append(f"<td>{_num(car.metrics.get(k))}{band}</td>")
        rows.append(f"<tr><th>{_label(k)}</th>{''.join(cells)}</tr>")
    mutual = []
    for k, v in col.metrics.items():
        b = col.band.get(f"metrics.{k}")
        band = f" [{_num(b[0])}, {_num(b[1])}]" if b else ""
        mutual.append(f"<tr><th>{_label(k)}</th><td>{_num(v)}{band}</td></tr>")
    head = "".join(
        f"<th>{_CARS[i]}: {html.escape(c.model)}, {c.mass_kg:g} kg at "
        f"{kmh_to_mps(c.speed_kmh):.4g} m/s ({c.speed_kmh:g} km/h); envelope "
        f"{html.escape(str(c.envelope or 'unknown'))}</th>" for i, c in enumerate(col.vehicles))
    return (f"<table><tr><th>metric (SI) [band]</th>{head}</tr>{''.join(rows)}</table>"
            f"<h3>Mutual</h3><table>{''.join(mutual)}</table>")


def collision_sections(col) -> str:
    """The collision's sections of a report page (HTML)."""
    fits = col.fits
    figs = [_time_figure(col), _front_figure(col, fits)]
    try:
        svgs = [_svg(f) for f in figs]
    finally:
        for f in figs:
            close(f)
    warn = "".join(f"<li>{html.escape(w)}</li>" for w in col.warnings) or "<li>none</li>"
    ma, mb = col.members
    return (f"<h2 id=collision>Collision</h2>"
            f"<p>Two barrier fits head-on, fronts in series through a massless interface; "
            f"each car's metrics in its own frame (toward the other car positive), its "
            f"max crush its own front's. Band: {ma} x {mb} member pairs "
            f"({col.pairs_lost} lost) widened by each car's model-form allowance, kept "
            f"inside each metric's physical domain"
            f"{' (clipped: ' + html.escape(', '.join(col.band_clipped)) + ')' if col.band_clipped else ''}."
            f"</p>{_table(col)}<h3>Warnings</h3><ul>{warn}</ul>"
            f"<h3>Pulses, crushes and force</h3>{svgs[0]}"
            f"<h3>The fronts: force against crush</h3>{svgs[1]}")


def build_collision_report(col) -> str:
    """The whole HTML page of a :class:`~crashlpm.collide.Collision`."""
    a, b = col.vehicles
    title = (f"collision: {Path(str(a.fit)).name} at {a.speed_kmh:g} km/h, "
             f"{Path(str(b.fit)).name} at {b.speed_kmh:g} km/h")
    return page(title, collision_sections(col))


def write_collision_report(col, out) -> Path:
    """Write the collision's report to ``out`` (atomically); the path written."""
    from ..io import write_text_atomic

    return write_text_atomic(out, build_collision_report(col))
