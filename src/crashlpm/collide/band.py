"""The band of a collision: both fits' members in pairs, and each car's allowance.

What a collision prediction does not know comes from both cars:

* **the pairs of members.** Each fit keeps members that fit its barrier
  test(s) as well as its best set (parameter sets, and model-form
  alternatives: another rate law or unloading curve, through
  ``Fit.members()``). Every member of car a meets every member of car b, in
  one batched run; the range of each metric over the pairs is the band's
  ensemble part (``band_ensemble``).
* **each car's model-form allowance**, as a prediction of the car's own fit
  has it (:mod:`crashlpm.predict.allowance`): its miss of its test(s), the
  tests' accuracy, and a growth with the distance from what its tests
  showed. In a collision that distance is the front's: its largest crush
  against the tests', and its *equivalent barrier speed* (the rigid-barrier
  speed at which the car would put the same work into its front,
  ``sqrt(2 E / m)``) against the tests' speeds. A front driven past its
  tested crush (outside its envelope) is farther from its tests and its
  band grows with the crush beyond them. A mutual crush is the sum of the
  fronts' crushes, so its allowance is the sum of theirs; times take the
  larger of the cars'; the peak force the larger relative allowance of the
  cars' peaks. The common velocity and the closing speed follow from
  momentum alone and have none.

* **beyond each car's tested crush** (:mod:`crashlpm.predict.envelope`, the
  prediction's own term): where the collision drives a car's front past
  the largest crush its barrier test(s) reached, the work the front does
  beyond it is taken up by the stiffest (a block at the front's elastic
  stiffness) and the softest (the tested force held) continuations a real
  front has; the car's crush band holds both, its time band their times,
  its peak band the stiffest one's peak, and the mutual crush band the
  sum of both cars' extensions.

Every band stays inside its metric's physical domain: the spec's metrics
through :func:`crashlpm.metricspec.clip_band`; a car's velocity after the
collision (its ``rebound_velocity_mps``, which is positive when the car goes
on forward) between ``-v_closing`` and its own speed at contact, and its
``delta_v_mps`` between ``-2 v_closing`` and 0.
"""

from __future__ import annotations

import math

import numpy as np

from ..metricspec import MK
from ..predict.allowance import allowance, calibration_points, form_coefficient
from ..units import kmh_to_mps

__all__ = ["ensemble_band", "car_allowance", "widen_band", "clip_paths", "envelope_of",
           "with_envelope"]

#: the mutual keys that follow from momentum alone (no allowance)
_EXACT = ("closing_speed_kmh", "common_velocity_mps")
_TIMES = (MK.time_of_max_crush_s, "separation_time_s")
#: physical domains of the collision's own keys (energies, speeds, forces and times
#: are >= 0 otherwise)
_OWN_DOMAINS = {"crush_share": (0.0, 1.0), "common_velocity_mps": (-math.inf, math.inf)}


def _paths(cars: list[dict], mutual: dict) -> dict[str, float]:
    out = {f"vehicles.{i}.{k}": v for i, car in enumerate(cars) for k, v in car.items()}
    out.update({f"metrics.{k}": v for k, v in mutual.items()})
    return out


def ensemble_band(results) -> tuple[dict, int]:
    """``({path: (low, high)}, lost)`` over pair results ``[(cars, mutual), ...]``
    (the first the central pair); a pair whose run gave no mutual crush is lost."""
    flat = [_paths(c, m) for c, m in results]
    keep = [f for f in flat if math.isfinite(f.get("metrics.max_crush_m", math.nan))]
    lost = len(flat) - len(keep)
    band = {}
    for path in flat[0]:
        col = np.array([f[path] for f in keep if path in f], dtype=float)
        col = col[np.isfinite(col)]
        band[path] = (float(col.min()), float(col.max())) if col.size else (None, None)
    return band, lost


def car_allowance(fit, metrics: dict, *, mass_kg: float) -> dict[str, float]:
    """Half-width of a car's model-form allowance of every metric (SI; NaN where
    none): the fit's own, at the car's equivalent barrier speed."""
    points = calibration_points(fit)
    if not points:
        return {}
    ebs = metrics.get("equivalent_barrier_speed_kmh", math.nan)
    if not (math.isfinite(ebs) and ebs > 0):
        return {}
    kappa = form_coefficient(fit.model, fit.model_options)
    values = {k: v for k, v in metrics.items() if isinstance(v, float) and math.isfinite(v)}
    return allowance(values, points, speed_kmh=ebs, mass_kg=mass_kg, coefficient=kappa)


def _mutual_allowance(half: list[dict], cars: list[dict], mutual: dict) -> dict[str, float]:
    out = {}
    crush = [h.get(MK.max_crush_m, math.nan) for h in half]
    if all(math.isfinite(c) for c in crush):
        out[MK.max_crush_m] = sum(crush)
    for key in _TIMES:
        t = [h.get(MK.time_of_max_crush_s, math.nan) for h in half]
        t = [x for x in t if math.isfinite(x)]
        if t:
            out[key] = max(t)
    rel = []
    for h, c in zip(half, cars):
        a, p = h.get(MK.peak_accel_g, math.nan), c.get(MK.peak_accel_g, math.nan)
        if math.isfinite(a) and math.isfinite(p) and p > 0:
            rel.append(a / p)
    if rel and math.isfinite(mutual.get("peak_force_n", math.nan)):
        out["peak_force_n"] = max(rel) * mutual["peak_force_n"]
    for key in _EXACT:
        out[key] = 0.0
    return out


def widen_band(ens: dict, fits, cars: list[dict], mutual: dict, masses) -> tuple[dict, dict]:
    """``(band, half-widths)``: ``ens`` widened by each car's allowance."""
    half = [car_allowance(f, c, mass_kg=m) for f, c, m in zip(fits, cars, masses)]
    widths = {f"vehicles.{i}.{k}": a for i, h in enumerate(half) for k, a in h.items()}
    widths.update({f"metrics.{k}": a for k, a in _mutual_allowance(half, cars, mutual).items()})
    band = {}
    for path, (lo, hi) in ens.items():
        a = widths.get(path, math.nan)
        if lo is None or hi is None or not math.isfinite(a):
            band[path] = (lo, hi)
        else:
            band[path] = (lo - a, hi + a)
    return band, widths


def clip_paths(band: dict, speeds_mps) -> tuple[dict, tuple[str, ...]]:
    """The band inside every metric's physical domain, and the paths clipped."""
    from ..metricspec import METRICS, clip_band

    vc = float(sum(speeds_mps))
    out, clipped = {}, []
    for path, (lo, hi) in band.items():
        if lo is None or hi is None:
            out[path] = (lo, hi)
            continue
        parts = path.split(".")
        key = parts[-1]
        if parts[0] == "vehicles" and key in (MK.rebound_velocity_mps, MK.delta_v_mps):
            v0 = float(speeds_mps[int(parts[1])])
            dom = (-vc, v0) if key == MK.rebound_velocity_mps else (-2.0 * vc, 0.0)
            nlo, nhi = max(lo, dom[0]), min(hi, dom[1])
            was = nlo != lo or nhi != hi
        elif key in METRICS:
            nlo, nhi, was = clip_band(key, lo, hi)
        else:   # the collision's own keys
            dom = _OWN_DOMAINS.get(key, (0.0, math.inf))
            nlo, nhi = min(max(lo, dom[0]), dom[1]), max(min(hi, dom[1]), dom[0])
            was = nlo != lo or nhi != hi
        out[path] = (nlo, nhi)
        if was:
            clipped.append(path)
    return out, tuple(clipped)


def envelope_of(fit, vehicle, tested_m: float):
    """The prediction's :class:`~crashlpm.predict.envelope.EnvelopeTerm` of one car's
    front in the collision (None inside its envelope or without a tested crush)."""
    from ..models.results import BodyResponse, SimulationResult
    from ..predict.envelope import FRONT, envelope_term

    if not (math.isfinite(tested_m) and tested_m > 0):
        return None
    # the car's front as a barrier run sees it: its own crush, its crush rate, the force
    t = vehicle.t
    rate = np.gradient(vehicle.crush, t)
    body = BodyResponse(name="vehicle", mass_kg=vehicle.mass_kg,
                        speed_mps=kmh_to_mps(vehicle.speed_kmh), x=vehicle.crush, v=rate,
                        a=vehicle.acceleration, force=vehicle.force)
    res = SimulationResult(model=fit.model, parameters=dict(fit.parameters),
                           options=dict(fit.model_options), t=t, bodies=(body,),
                           scheme="verlet", dt_s=float(t[1] - t[0]),
                           extrapolation="linear-floor", diverged=False, nonfinite=False,
                           unphysical=False, max_crush_m=float(np.max(vehicle.crush)))
    term = envelope_term(fit.get_model(), res, {FRONT: tested_m},
                         params=fit.parameters).get(FRONT)
    return term if term is not None and term.outside else None


def with_envelope(band: dict, terms) -> dict:
    """``band`` grown to hold each car's continuations beyond its tested crush."""
    out = dict(band)

    def grow(path, lo, hi):
        old = out.get(path)
        if old is None or old[0] is None or not (math.isfinite(lo) and math.isfinite(hi)):
            return
        out[path] = (min(old[0], lo), max(old[1], hi))

    more_lo = more_hi = 0.0
    for i, e in enumerate(terms):
        if e is None:
            continue
        grow(f"vehicles.{i}.max_crush_m", e.crush_low_m, e.crush_high_m)
        if math.isfinite(e.time_low_s) and math.isfinite(e.time_high_s):
            grow(f"vehicles.{i}.time_of_max_crush_s", e.time_low_s, e.time_high_s)
        if math.isfinite(e.peak_high_g):
            old = out.get(f"vehicles.{i}.peak_accel_g")
            if old is not None and old[0] is not None:
                out[f"vehicles.{i}.peak_accel_g"] = (old[0], max(old[1], e.peak_high_g))
        more_lo += max(e.crush_m - e.crush_low_m, 0.0)
        more_hi += max(e.crush_high_m - e.crush_m, 0.0)
    old = out.get("metrics.max_crush_m")
    if old is not None and old[0] is not None and (more_lo or more_hi):
        out["metrics.max_crush_m"] = (old[0] - more_lo, old[1] + more_hi)
    return out
