"""Where a front structure's crush work goes: its force table and its rate law.

Along a run of :class:`~crashlpm.models.front.FrontStructureModel` to its
largest crush ``xm`` the barrier force does the work

    W = int_0^xm Fs(x) dx  +  int Fs(x) ((v / C)^(1/p)) dx  +  int c v dx,

the table's quasi-static work (the force-crush curve an engineer reads),
the rate factor's and the viscous term's (both taken along the run's own
crush rate ``v(x)``). For a run from the calibration test ``W`` is about
the car's kinetic energy. A rate law that carries much of ``W`` leaves the
table below the structure's real quasi-static curve; since one test cannot
tell the two apart (docs/calibration.md), the split is a fact of the fit,
printed so that a user sees it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..metricspec import MK

__all__ = ["CrushWork", "crush_work", "crush_work_of", "crush_work_text", "CRUSH_WORK_KEYS"]

#: the keys :meth:`CrushWork.to_dict` adds to a model's metrics (declared in
#: crashlpm.metricspec)
CRUSH_WORK_KEYS = (MK.crush_work_j, MK.table_crush_work_j, MK.rate_crush_work_j,
                   MK.rate_work_share, MK.rate_factor_at_impact)


@dataclass(frozen=True)
class CrushWork:
    """The split of a run's crush work (J) to its largest crush.

    Attributes
    ----------
    crush_work_j : float
        Work of the loading force from contact to the largest crush.
    table_crush_work_j : float
        The force table's part, ``int_0^xm Fs(x) dx``.
    rate_crush_work_j : float
        The rate law's part (rate factor and viscous term).
    rate_work_share : float
        ``rate_crush_work_j / crush_work_j`` (0 to 1).
    rate_factor_at_impact : float
        The Cowper-Symonds factor ``1 + (v0 / C)^(1/p)`` at the impact speed
        (1 without a factor).
    max_crush_m : float
        The largest crush of the run.
    """

    crush_work_j: float
    table_crush_work_j: float
    rate_crush_work_j: float
    rate_work_share: float
    rate_factor_at_impact: float
    max_crush_m: float

    def to_dict(self) -> dict[str, float]:
        d = asdict(self)
        return {k: d[k] for k in CRUSH_WORK_KEYS}


def crush_work(model, params, x, v) -> CrushWork:
    """The crush work of a front-structure run (crush ``x``, m, and crush rate ``v``,
    m/s, sampled from contact; the run's loading phase is up to its largest crush).

    The table's part is exact (trapezoids on the table's own nodes and the
    largest crush); the rate law's parts are trapezoids over the samples.
    """
    x = np.asarray(x, dtype=float).ravel()
    v = np.asarray(v, dtype=float).ravel()
    im = int(np.argmax(x))
    xl, vl = x[:im + 1], np.maximum(v[:im + 1], 0.0)
    xm = float(xl[-1])
    n = int(model.segments)
    p = model.vector(params)
    xn = float(p[n + 1])
    nodes = np.linspace(0.0, xn, n + 1)
    grid = np.unique(np.concatenate([nodes[nodes < xm], [xm]])) if xm > 0 else np.zeros(1)
    fs_grid = model.spring_force(params, grid)
    table = float(np.trapezoid(fs_grid, grid)) if grid.size > 1 else 0.0
    fs = model.spring_force(params, xl)
    factor = model.rate_factor(params, vl) - 1.0
    viscous = 0.0
    col = model._viscous_column()
    if col is not None:
        viscous = float(p[col])
    rate = float(np.trapezoid(fs * factor + viscous * vl, xl)) if xl.size > 1 else 0.0
    total = table + rate
    v0 = float(v[0]) if v.size else 0.0
    return CrushWork(crush_work_j=total, table_crush_work_j=table, rate_crush_work_j=rate,
                     rate_work_share=rate / total if total > 0 else 0.0,
                     rate_factor_at_impact=float(model.rate_factor(params, v0)),
                     max_crush_m=xm)


def crush_work_of(model, params, *, mass_kg: float, speed_mps: float) -> CrushWork | None:
    """:func:`crush_work` of one run of ``model`` (a vehicle of ``mass_kg`` at
    ``speed_mps`` into the barrier); None for a model that is not a front
    structure (no force table)."""
    if getattr(model, "name", "") != "front-structure":
        return None
    run = model.simulate(params, mass_kg=float(mass_kg), speed_mps=float(speed_mps))
    return crush_work(model, params, run.x, run.v)


def crush_work_text(work: CrushWork | dict) -> str:
    """One line for a fit's summary: the crush work and its split."""
    w = work.to_dict() if isinstance(work, CrushWork) else dict(work)
    total = w[MK.crush_work_j]
    share = w[MK.rate_work_share]
    return (f"crush work to Cm {total / 1e3:.0f} kJ: force table "
            f"{w['table_crush_work_j'] / 1e3:.0f} kJ ({100 * (1 - share):.0f} %), rate law "
            f"{w['rate_crush_work_j'] / 1e3:.0f} kJ ({100 * share:.0f} %; factor "
            f"{w['rate_factor_at_impact']:.2f} at impact)")
