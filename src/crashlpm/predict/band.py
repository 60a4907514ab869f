"""The band of a prediction: every row's metrics over the fit's ensemble, the model forms
the tests cannot tell apart, and the structure beyond the tested crush.

A row's band of each metric is the hull of three parts, each from what the
fit knows:

1. **the ensemble** (:mod:`crashlpm.calibrate.ensemble`): parameter sets
   that match the test(s) as well as the best one within the
   likelihood-ratio threshold, and the best sets of the other model forms
   (rate laws, unloading curves) that fit the test(s) as well, each member
   a :class:`~crashlpm.calibrate.Fit` of its own (``Fit.members()``) with
   its likelihood weight ``(cost_best / cost)^(N_eff / 2)``. A member whose
   weight is below :data:`MEMBER_WEIGHT_MIN` (``exp(-chi2_{1,0.95} / 2)``,
   the same rule as the threshold) is ruled out by the tests and left out.
   Every member runs the same grid as the best fit (one batched call per
   member); ``band_ensemble`` is the range over them and the best fit;
2. widened on each side by the **allowance** ``band_allowance``
   (:mod:`crashlpm.predict.allowance`: the fit's own miss of its tests,
   their measurement, and a growth with the distance from them);
3. **beyond the tested crush** (:mod:`crashlpm.predict.envelope`): where
   the row drives a front past the largest crush of the calibration tests,
   the crush, time and peak of the stiffest and softest continuations a
   real front has (``band_envelope``).

The band is then kept inside each metric's physical domain
(:func:`crashlpm.metricspec.clip_band`: magnitudes and times >= 0, a
frontal rebound <= 0); the keys whose bound was clipped are the row's
``band_clipped``. The central value (the row's ``metrics``) stays the best
fit's: the maximum-likelihood set, the one whose run reproduces the fit's
own ``metrics_model`` at the calibration point and that ``simulate`` and
the report run; it lies inside the band. Members whose run diverged at a
row are left out of its band, and the row says so. A row whose best set
gives no value of a metric (the crush still growing when the run ended)
takes the allowance from the members' values.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..families import FAMILIES
from ..metricspec import METRICS, MK, clip_band
from .allowance import allowance, calibration_points, form_coefficient, widen
from .result import METRIC_KEYS

__all__ = ["with_band", "band_members", "BAND_WARN_CM_M", "band_width", "BandRule",
           "MEMBER_WEIGHT_MIN", "member_weight", "clip_to_domain"]

#: a band of Cm wider than this (m) gets a warning
BAND_WARN_CM_M = 0.05
#: members whose likelihood weight is below this are ruled out by the tests:
#: ``exp(-chi2_{1,0.95} / 2)``, the likelihood-ratio threshold of the ensemble
MEMBER_WEIGHT_MIN = math.exp(-3.841458820694124 / 2.0)


@dataclass(frozen=True)
class BandRule:
    """Which parts make a band (the default: all of them, the model's coefficients).

    Attributes
    ----------
    forms : bool
        Take the members of other model forms (``model_options`` of their own).
    envelope : bool
        Add the continuations beyond the tested crush.
    coefficient : float or None
        The allowance's form coefficient (None: the model's,
        :func:`~crashlpm.predict.allowance.form_coefficient`).
    softening : float or None
        The softest continuation's force fraction (None:
        :data:`crashlpm.predict.envelope.SOFTENING`).
    cost_ratio : float or None
        Take the members whose cost is at most this many times the lowest
        instead of those of weight at least :data:`MEMBER_WEIGHT_MIN` (a
        study of how wide the cut must be; None: the weight).
    """

    forms: bool = True
    envelope: bool = True
    coefficient: float | None = None
    softening: float | None = None
    cost_ratio: float | None = None


def band_width(row, key: str = MK.max_crush_m) -> float:
    """``high - low`` of a row's band of ``key`` (NaN without one)."""
    if row.band is None or key not in row.band:
        return math.nan
    lo, hi = row.band[key]
    if lo is None or hi is None:
        return math.nan
    return float(hi) - float(lo)


def member_weight(member) -> float:
    """The likelihood weight of an ensemble member (a member's fit, or its dict in the
    fit file; 1 where it records none)."""
    w = member.data.get("member_weight") if hasattr(member, "data") else member.get("weight")
    return float(w) if isinstance(w, (int, float)) and math.isfinite(w) else 1.0


def band_members(fit, rule: BandRule | None = None) -> list:
    """The ensemble's members other than the best set (``Fit.members()``), without
    those the tests rule out (weight below :data:`MEMBER_WEIGHT_MIN`) and, unless
    ``rule.forms``, without those of another model form."""
    rule = rule or BandRule()
    own = fit.get_model().options()
    out = []
    costs = [c for c in [fit.data.get("cost")] + [m.get("cost") for m in fit.ensemble or []
                                                   if isinstance(m, Mapping)]
             if isinstance(c, (int, float)) and math.isfinite(c) and c > 0]
    for f in fit.members():
        if not rule.forms and f.get_model().options() != own:
            continue
        if rule.cost_ratio is not None:
            c = f.data.get("cost")
            if costs and isinstance(c, (int, float)) and c > rule.cost_ratio * min(costs):
                continue
        elif member_weight(f) < MEMBER_WEIGHT_MIN:
            continue
        out.append(f)
    return out


def clip_to_domain(band: Mapping[str, tuple]) -> tuple[dict, list[str]]:
    """``(band, clipped keys)``: each bound kept inside its metric's physical domain
    (:func:`crashlpm.metricspec.clip_band`)."""
    out, clipped = {}, []
    for key, (lo, hi) in band.items():
        lo2, hi2, was = clip_band(key, lo, hi)
        out[key] = (lo2, hi2)
        if was:
            clipped.append(key)
    return out, clipped


def _names(keys) -> str:
    return ", ".join(METRICS[k].symbol if k in METRICS else k for k in keys)


def _hull(band: dict, key: str, lo: float, hi: float) -> None:
    if key not in band or not (math.isfinite(lo) and math.isfinite(hi)):
        return
    a, b = band[key]
    if a is None or b is None:
        band[key] = (lo, hi)
    else:
        band[key] = (min(float(a), lo), max(float(b), hi))


def _envelope_band(row, model_name: str, softening: float | None = None
                   ) -> dict[str, tuple[float, float]]:
    """The continuations beyond the tested crush of one row as metric ranges."""
    terms = row.envelope_terms or {}
    if softening is not None:
        terms = {k: dataclasses.replace(e, crush_high_m=e.high(softening)[0],
                                        time_high_s=e.high(softening)[1])
                 for k, e in terms.items()}
    out: dict[str, tuple[float, float]] = {}
    cm = row.metrics.get(MK.max_crush_m, math.nan)
    fronts = [e for e in terms.values() if e.outside]
    if not fronts or not math.isfinite(cm):
        return out
    if not FAMILIES[model_name].meets_barrier:  # the mutual crush moves with each front's own
        lo = cm + sum(e.crush_low_m - e.crush_m for e in fronts)
        hi = cm + sum(e.crush_high_m - e.crush_m for e in fronts)
    else:
        main = terms.get("front")
        if main is None or not main.outside:
            return out
        lo, hi = cm + main.crush_low_m - main.crush_m, cm + main.crush_high_m - main.crush_m
    out[MK.max_crush_m] = (lo, hi)
    main = terms.get("front") or fronts[0]
    if math.isfinite(main.time_low_s) and math.isfinite(main.time_high_s):
        out[MK.time_of_max_crush_s] = (main.time_low_s, main.time_high_s)
    peak = row.metrics.get(MK.peak_accel_g, math.nan)
    if math.isfinite(main.peak_high_g) and math.isfinite(peak):
        out[MK.peak_accel_g] = (peak, max(peak, main.peak_high_g))
    return out


def with_band(pred, fit, grid, options: dict, *, runs: tuple,
              rule: BandRule | None = None):
    """``pred`` with a band in every row, from the ensemble of ``fit`` (see the module).

    Parameters
    ----------
    pred : Prediction
        The best fit's rows (``band=False``).
    fit : Fit
    grid : sequence of (mass_kg, speed_kmh)
        The rows' points, in order.
    options : dict
        The keywords of :func:`crashlpm.predict.predict` the rows ran with.
    rule : BandRule, optional
        Which parts make the band (default all).
    runs : tuple
        :func:`crashlpm.predict.sweep.run_members` of the same rows under
        ``rule``'s choice of members (one set of runs may build the bands of
        several rules).
    """
    rule = rule or BandRule()
    points = calibration_points(fit)
    kappa = (form_coefficient(fit.model, fit.model_options) if rule.coefficient is None
             else float(rule.coefficient))
    members, values, batches = runs
    if not members and not points and not rule.envelope:
        return pred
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
        env = _envelope_band(r, fit.model, rule.softening) if rule.envelope else {}
        for key, (lo, hi) in env.items():
            _hull(band, key, lo, hi)
        band, clipped = clip_to_domain(band)
        half = {k: (None if not math.isfinite(a) else a) for k, a in half.items()} or None
        lost = int((~np.isfinite(v[1:, 0])).sum())
        warn = list(r.warnings)
        if lost:
            warn.append(f"band: {lost} of {len(members)} ensemble members diverged here and "
                        "are left out of the band")
        if clipped:
            warn.append(f"band: the bound of {_names(clipped)} was clipped to the "
                        "metric's physical domain")
        rows.append(dataclasses.replace(
            r, band=band, band_ensemble=ens, band_allowance=half,
            band_envelope={k: tuple(x) for k, x in env.items()} or None,
            band_clipped=tuple(clipped), warnings=tuple(warn)))
    warnings = list(pred.warnings)
    clipped_rows = [r for r in rows if r.band_clipped]
    if clipped_rows:
        keys = [k for k in METRIC_KEYS if any(k in r.band_clipped for r in clipped_rows)]
        warnings.append(f"{_labels(clipped_rows)}: band clipped to the physical domain of "
                        f"{_names(keys)}")
    wide = [(r, band_width(r)) for r in rows]
    wide = [(r, w) for r, w in wide if math.isfinite(w) and w > BAND_WARN_CM_M]
    if wide:
        one_mass = len({r.mass_kg for r in rows}) == 1
        labels = ", ".join(f"{r.speed_kmh:g}" if one_mass else r.label for r, _ in wide)
        worst = max(w for _, w in wide)
        form = max(2.0 * ((r.band_allowance or {}).get(MK.max_crush_m) or 0.0) for r, _ in wide)
        outside = any(r.envelope == "outside" for r, _ in wide)
        tests = len(fit.data.get("tests") or [None])
        again = ("a second test at another speed would narrow it" if tests < 2 else
                 "a further test at another speed would narrow it")
        s = "s" if tests > 1 else ""
        part = f", {100 * form:.1f} cm of it the model-form allowance" if form else ""
        why = (f"the prediction lies far from the crush of the calibration test{s}, or the "
               f"test{s} cannot tell apart sets that predict it differently" if form else
               f"the calibration test{s} cannot tell apart sets that predict this differently")
        if outside:
            why += f"; beyond the crush of the test{s} the structure is unknown"
        warnings.append(
            f"{labels}{' km/h' if one_mass else ''}: the band of Cm is wider than "
            f"{100 * BAND_WARN_CM_M:g} cm (up to {100 * worst:.1f} cm{part}): {why}; {again}")
    return dataclasses.replace(pred, rows=tuple(rows), warnings=tuple(warnings),
                               ensemble_size=len(members), member_batches=tuple(batches))


def _labels(rows) -> str:
    one_mass = len({r.mass_kg for r in rows}) == 1
    if one_mass:
        return ", ".join(f"{r.speed_kmh:g}" for r in rows) + " km/h"
    return "; ".join(r.label for r in rows)
