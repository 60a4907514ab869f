"""``collide``: two barrier fits head-on, fronts in series.

The physics is :mod:`crashlpm.models.collision` (each car's calibrated
front, its rate law on its own crush rate, its own unloading curve and
permanent set, an exact massless interface, each car's own motion from its
own mass). This module takes the fits, runs the central pair and the band's
member pairs in one batch, and assembles the :class:`Collision`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..calibrate.result import Fit, load_fit
from ..errors import InputError
from ..metricspec import MK
from ..models.collision import Front, run_collision
from ..models.results import BodyResponse, SimulationResult
from ..units import kmh_to_mps
from .band import clip_paths, ensemble_band, envelope_of, widen_band, with_envelope
from .checks import collision_warnings
from .fronts import front_of_fit, tested_front
from .metrics import pair_result
from .result import Collision, CollisionVehicle

__all__ = ["collide", "MAX_DURATION_S"]

#: the longest run: a collision whose fronts have not parted by then says so
MAX_DURATION_S = 1.0


def _fit(fit, name: str) -> Fit:
    if isinstance(fit, Fit):
        return fit
    try:
        return load_fit(fit)
    except TypeError as exc:
        raise InputError(f"{name}: expected a Fit, a fit file or its content, got "
                         f"{type(fit).__name__}") from exc


def _speed(v, name: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
        raise InputError(f"{name} must be a finite speed >= 0 km/h toward the other car, "
                         f"got {v!r}")
    return float(v)


def _mass(m, fit: Fit, name: str) -> float:
    if m is None:
        return float(fit.mass_kg)
    if isinstance(m, bool) or not isinstance(m, (int, float)) or not (math.isfinite(m)
                                                                       and m > 0):
        raise InputError(f"{name} must be a finite mass > 0 kg, got {m!r}")
    return float(m)


def _members(fit: Fit) -> list[Fit]:
    """The fit and the members a prediction's band takes (``Fit.members()`` less those
    the tests rule out: the rule of :mod:`crashlpm.predict.band`)."""
    from ..predict.band import band_members

    return [fit, *band_members(fit)] if fit.ensemble else [fit]


def collide(fit_a, fit_b, *, speed_kmh: float, speed2_kmh: float, mass_kg: float | None = None,
            mass2_kg: float | None = None, band: bool = True, dt_s: float | None = None,
            duration_s: float | None = None) -> Collision:
    """A head-on collision of two cars, each from its own barrier fit.

    Parameters
    ----------
    fit_a, fit_b : Fit, path or mapping
        Fits of one-mass barrier models (``front-structure``, the Kelvin
        models), each calibrated on its car's own barrier test(s).
    speed_kmh, speed2_kmh : float
        Each car's speed over the ground toward the other at contact, km/h
        (0: parked); their sum, the closing speed, > 0.
    mass_kg, mass2_kg : float, optional
        Each car's mass, kg (default: its fit's test mass; a heavier sister
        vehicle on the same platform, say).
    band : bool
        Run the pairs of both fits' members for the band (default True).
    dt_s, duration_s : float, optional
        Step (default: the finer of the two fits' sample steps) and length
        of the run (default: the longer of the fits' run lengths, doubled up
        to 1 s until the fronts part).

    Returns
    -------
    Collision

    Raises
    ------
    InputError
        naming the fit for a model without one barrier front, and for bad
        speeds, masses or steps.

    Examples
    --------
    >>> c = crashlpm.collide("a.json", "b.json", speed_kmh=50, speed2_kmh=50)  # doctest: +SKIP
    >>> c.vehicles[0].metrics["delta_v_mps"], c.metrics["max_crush_m"]          # doctest: +SKIP
    """
    fa, fb = _fit(fit_a, "fit_a"), _fit(fit_b, "fit_b")
    va = _speed(speed_kmh, "speed_kmh")
    vb = _speed(speed2_kmh, "speed2_kmh")
    if va + vb <= 0:
        raise InputError("the closing speed speed_kmh + speed2_kmh must be > 0 km/h, got "
                         f"{va:g} + {vb:g}")
    ma, mb = _mass(mass_kg, fa, "mass_kg"), _mass(mass2_kg, fb, "mass2_kg")
    front_of_fit(fa), front_of_fit(fb)   # the best sets first: a bad fit is named alone
    fits_a = _members(fa) if band else [fa]
    fits_b = _members(fb) if band else [fb]
    fronts_a = Front.concat([front_of_fit(f) for f in fits_a])
    fronts_b = Front.concat([front_of_fit(f) for f in fits_b])
    ia, ib = np.meshgrid(np.arange(len(fits_a)), np.arange(len(fits_b)), indexing="ij")
    pa, pb = fronts_a.take(ia.ravel()), fronts_b.take(ib.ravel())   # pair 0: best x best
    dt = float(dt_s) if dt_s is not None else min(fa.default_dt_s, fb.default_dt_s)
    duration = (float(duration_s) if duration_s is not None else
                max(fa.default_duration_s(ma), fb.default_duration_s(mb)))
    speeds = (kmh_to_mps(va), kmh_to_mps(vb))
    while True:
        batch = run_collision(pa, pb, mass_kg=[ma, mb], speed_mps=list(speeds), dt=dt,
                              duration=duration)
        cars, mutual, separated = pair_result(batch, 0)
        if separated or duration_s is not None or duration >= MAX_DURATION_S:
            break
        duration = min(2.0 * duration, MAX_DURATION_S)
    energy = batch.energy_absorbed()
    results = [(cars, mutual)] + [pair_result(batch, j, accel=False, energy=energy)[:2]
                                  for j in range(1, batch.n_sets)]
    ens, lost = ensemble_band(results) if band else ({}, 0)
    tested = (tested_front(fa), tested_front(fb))
    vehicles = []
    for i, (fit, m, v) in enumerate(((fa, ma, va), (fb, mb, vb))):
        crush = cars[i][MK.max_crush_m]
        tc = tested[i].crush_m
        outside = math.isfinite(tc) and math.isfinite(crush) and crush > tc * (1 + 1e-9)
        vehicles.append(CollisionVehicle(
            fit=fit.source, model=fit.model, mass_kg=m, speed_kmh=v, metrics=cars[i],
            envelope=None if not math.isfinite(tc) else "outside" if outside else "inside",
            extrapolated=("crush",) if outside else (), tested_crush_m=tc, t=batch.t,
            crush=batch.u[i, 0], velocity=batch.w[i, 0], acceleration=batch.a[i, 0],
            force=batch.force[0]))
    widths: dict[str, float] = {}
    if band:
        wide, widths = widen_band(ens, (fa, fb), cars, mutual, (ma, mb))
        terms = [envelope_of(f, car, t.crush_m) if math.isfinite(car.metrics[MK.max_crush_m])
                 else None for f, car, t in zip((fa, fb), vehicles, tested)]
        band_out, clipped = clip_paths(with_envelope(wide, terms), speeds)
    else:
        band_out, clipped = {}, ()
    warnings = collision_warnings((fa, fb), vehicles, tested, mutual, separated=separated,
                                  lost=lost, pairs=batch.n_sets, duration_s=duration)
    return Collision(vehicles=tuple(vehicles), metrics=mutual, band=band_out, band_ensemble=ens,
                     band_clipped=clipped, members=(len(fits_a), len(fits_b)),
                     pairs_lost=lost, separated=separated, warnings=tuple(warnings),
                     run=_simulation(batch, (fa, fb), mutual, dt), allowance=widths,
                     fits=(fa, fb))


def _simulation(batch, fits, mutual: dict, dt: float) -> SimulationResult:
    """The central pair as a two-body :class:`SimulationResult` (for export)."""
    bodies = tuple(
        BodyResponse(name=name, mass_kg=float(batch.mass_kg[i, 0]),
                     speed_mps=float(batch.speed_mps[i, 0]), x=batch.s[i, 0],
                     v=batch.w[i, 0], a=batch.a[i, 0], force=batch.force[0],
                     extra={"crush_m": batch.u[i, 0], "crush_rate_mps": batch.r[i, 0]})
        for i, name in enumerate(("bullet", "target")))
    params: dict[str, Any] = {"a": dict(fits[0].parameters), "b": dict(fits[1].parameters)}
    finite = bool(np.isfinite(batch.force[0]).all())
    return SimulationResult(model="collision", parameters=params,
                            options={"a": fits[0].model, "b": fits[1].model}, t=batch.t,
                            bodies=bodies, scheme="verlet", dt_s=dt, extrapolation="linear-floor",
                            diverged=not finite, nonfinite=not finite, unphysical=False,
                            max_crush_m=float(mutual[MK.max_crush_m]))
