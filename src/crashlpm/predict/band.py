"""The band of a prediction: every row's metrics over the fit's ensemble, widened
by the model-form allowance.

The fit keeps an ensemble (:mod:`crashlpm.calibrate.ensemble`): parameter
sets that match the test(s) as well as the best one within the
likelihood-ratio threshold. Each member runs the same grid as the best fit
(one batched call per member); a row's ``band_ensemble`` is, for every
metric key, ``[low, high]`` over the members and the best fit. That range
says how well the tests fix the parameters of this model form; the row's
``band`` widens it on each side by the model-form allowance
``band_allowance`` (:mod:`crashlpm.predict.allowance`: the fit's own miss of
its tests, their measurement, and a growth with the distance from the crush
they showed), so that it also holds the error of the form. The central value
(the row's ``metrics``) stays the best fit's: the maximum-likelihood set,
the one whose run reproduces the fit's own ``metrics_model`` at the
calibration point and that ``simulate`` and the report run; it lies inside
the band. Members whose run diverged at a row are left out of its band, and
the row says so. A row whose best set gives no value of a metric (the crush
still growing when the run ended) takes the allowance from the members'
values.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .allowance import allowance, calibration_points, form_coefficient, widen
from .result import METRIC_KEYS

__all__ = ["with_band", "BAND_WARN_CM_M", "band_width"]

#: a band of Cm wider than this (m) gets a warning
BAND_WARN_CM_M = 0.05


def band_width(row, key: str = "max_crush_m") -> float:
    """``high - low`` of a row's band of ``key`` (NaN without one)."""
    if row.band is None or key not in row.band:
        return math.nan
    lo, hi = row.band[key]
    if lo is None or hi is None:
        return math.nan
    return float(hi) - float(lo)


def with_band(pred, fit, grid, options: dict):
    """``pred`` with a band in every row, from the ensemble of ``fit``."""
    from . import sweep

    members = fit.members()
    points = calibration_points(fit)
    kappa = form_coefficient(fit.model, fit.model_options)
    if not members and not points:
        return pred
    grid_points = [(m, v) for m, v in grid]
    values = np.full((len(members) + 1, len(grid_points), len(METRIC_KEYS)), np.nan)
    for j, r in enumerate(pred.rows):
        values[0, j] = [r.metrics.get(k, math.nan) for k in METRIC_KEYS]
    batches = []
    for i, member in enumerate(members, start=1):
        p = sweep.predict(member, points=grid_points, band=False, **options)
        batches.append(p.batch)
        for j, r in enumerate(p.rows):
            values[i, j] = [r.metrics.get(k, math.nan) for k in METRIC_KEYS]
    rows = []
    for j, r in enumerate(pred.rows):
        v = values[:, j]
        ens, ref = {}, {}
        for q, key in enumerate(METRIC_KEYS):
            col = v[:, q]
            col = col[np.isfinite(col)]
            ens[key] = (float(col.min()), float(col.max())) if col.size else (None, None)
            # the allowance scales with the best set's value, else the members' largest
            ref[key] = (float(v[0, q]) if math.isfinite(v[0, q]) else
                        float(col[np.argmax(np.abs(col))]) if col.size else math.nan)
        half = (allowance(ref, points, speed_kmh=r.speed_kmh, mass_kg=r.mass_kg,
                          coefficient=kappa) if points else {})
        band = widen(ens, half)
        half = {k: (None if not math.isfinite(a) else a) for k, a in half.items()} or None
        lost = int((~np.isfinite(v[1:, 0])).sum())
        warn = list(r.warnings)
        if lost:
            warn.append(f"band: {lost} of {len(members)} ensemble members diverged here and "
                        "are left out of the band")
        rows.append(dataclasses.replace(r, band=band, band_ensemble=ens, band_allowance=half,
                                        warnings=tuple(warn)))
    wide = [(r, band_width(r)) for r in rows]
    wide = [(r, w) for r, w in wide if math.isfinite(w) and w > BAND_WARN_CM_M]
    warnings = list(pred.warnings)
    if wide:
        one_mass = len({r.mass_kg for r in rows}) == 1
        labels = ", ".join(f"{r.speed_kmh:g}" if one_mass else r.label for r, _ in wide)
        worst = max(w for _, w in wide)
        form = max(2.0 * ((r.band_allowance or {}).get("max_crush_m") or 0.0) for r, _ in wide)
        tests = len(fit.data.get("tests") or [None])
        again = ("a second test at another speed would narrow it" if tests < 2 else
                 "a further test at another speed would narrow it")
        s = "s" if tests > 1 else ""
        part = f", {100 * form:.1f} cm of it the model-form allowance" if form else ""
        why = (f"the prediction lies far from the crush of the calibration test{s}, or the "
               f"test{s} cannot tell apart sets that predict it differently" if form else
               f"the calibration test{s} cannot tell apart sets that predict this differently")
        warnings.append(
            f"{labels}{' km/h' if one_mass else ''}: the band of Cm is wider than "
            f"{100 * BAND_WARN_CM_M:g} cm (up to {100 * worst:.1f} cm{part}): {why}; {again}")
    return dataclasses.replace(pred, rows=tuple(rows), warnings=tuple(warnings),
                               ensemble_size=len(members), member_batches=tuple(batches))
