"""What a user of a collision prediction needs to be told.

* a front driven past the largest crush its barrier test(s) reached (the
  structure beyond is unknown: a firewall, an engine strike);
* a closing speed outside what the barrier tests cover in energy terms: the
  work each front takes at its largest crush against the kinetic energy its
  test(s) put into it (``m v^2 / 2`` over the fit's calibrated speed range,
  at the test mass);
* a mass outside its fit's calibrated mass range;
* fits of different objectives or sample steps (their fronts were not
  identified alike);
* a front whose damper force falls with its crush rate (a Kelvin damping
  line that falls faster than ``1/v``): the interface's force balance then
  may have several roots (see :mod:`crashlpm.models.kernel_collision`);
* fronts that had not parted when the run ended, and member pairs left out
  of the band.
"""

from __future__ import annotations

import math

import numpy as np

from ..metricspec import MK
from ..units import kmh_to_mps

__all__ = ["collision_warnings", "falling_damper"]


def falling_damper(fit, top_mps: float) -> float | None:
    """The lowest crush rate (m/s) in ``[-top_mps, top_mps]`` (loading and the
    rebound) at which the fit's damper force falls as the rate rises, or None (none
    falls, or the model has no damper line)."""
    model = fit.get_model()
    if not hasattr(model, "damper_force"):
        return None
    top = max(top_mps, 1e-6)
    v = np.linspace(-top, top, 1601)
    f = np.asarray(model.damper_force(fit.parameters, v), dtype=float)
    drop = np.flatnonzero(np.diff(f) < -1e-9 * max(float(np.abs(f).max()), 1.0))
    return None if drop.size == 0 else float(v[drop[0]])


def _name(i: int, fit) -> str:
    return f"car {'ab'[i]} ({fit.source})"


def _objective(fit) -> str | None:
    obj = fit.objective
    if isinstance(obj, dict):
        return obj.get("name")
    return None if obj is None else str(obj)


def collision_warnings(fits, vehicles, tested, mutual: dict, *, separated: bool, lost: int,
                       pairs: int, duration_s: float) -> list[str]:
    """Plain-language warnings of a collision (see the module)."""
    out: list[str] = []
    for i, (fit, car, test) in enumerate(zip(fits, vehicles, tested)):
        who = _name(i, fit)
        crush = car.metrics[MK.max_crush_m]
        if car.envelope == "outside":
            out.append(f"{who}: its front is driven to {crush:.3f} m, "
                       f"{100 * (crush - test.crush_m):.1f} cm past the largest crush its "
                       f"barrier test(s) reached ({test.crush_m:.3f} m): the structure beyond "
                       "is unknown (a firewall, an engine strike); its band has grown with "
                       "the distance")
        elif car.envelope is None:
            out.append(f"{who}: the fit records no test crush; whether its front stays "
                       "inside what its test(s) showed is unknown")
        peak = car.metrics.get("energy_peak_j", math.nan)
        lo_v, hi_v = fit.calibrated_range.get("speed_kmh", (fit.speed_kmh, fit.speed_kmh))
        m_lo = min(test.masses_kg) if test.masses_kg else fit.mass_kg
        m_hi = max(test.masses_kg) if test.masses_kg else fit.mass_kg
        e_lo = 0.5 * m_lo * kmh_to_mps(lo_v) ** 2
        e_hi = 0.5 * m_hi * kmh_to_mps(hi_v) ** 2
        if math.isfinite(peak) and not (e_lo <= peak <= e_hi):
            ebs = car.metrics.get("equivalent_barrier_speed_kmh", math.nan)
            side = "more" if peak > e_hi else "less"
            out.append(f"{who}: its front takes {peak / 1e3:.1f} kJ at its largest crush "
                       f"(equivalent barrier speed {ebs:.1f} km/h at {car.mass_kg:g} kg), "
                       f"{side} than its barrier test(s) put into it ({e_lo / 1e3:.1f} to "
                       f"{e_hi / 1e3:.1f} kJ, {lo_v:g} to {hi_v:g} km/h): the closing speed "
                       "of "
                       f"{mutual['closing_speed_kmh']:.1f} km/h lies outside what the tests "
                       "cover in energy terms")
        lo_m, hi_m = fit.calibrated_range.get("mass_kg", (fit.mass_kg, fit.mass_kg))
        if not (lo_m <= car.mass_kg <= hi_m):
            out.append(f"{who}: mass {car.mass_kg:g} kg is {car.mass_kg / fit.mass_kg:.2f} "
                       f"times its test mass {fit.mass_kg:g} kg (calibrated {lo_m:g} to "
                       f"{hi_m:g} kg): the front is assumed the same on a car of another mass")
        falls = falling_damper(fit, kmh_to_mps(mutual["closing_speed_kmh"]))
        if falls is not None:
            out.append(f"{who}: its damper force falls with its crush rate at "
                       f"{falls:.3g} m/s: the force balance between the fronts may then hold "
                       "at several crush rates and the split between them is not unique "
                       "(the solve takes one); a damper whose force rises with the rate "
                       "makes the collision well posed")
    oa, ob = (_objective(f) for f in fits)
    if oa != ob:
        out.append(f"the fits were calibrated with different objectives ({oa} and {ob}): "
                   "their fronts were not identified alike")
    da, db = (f.dt_s for f in fits)
    if da and db and not math.isclose(da, db, rel_tol=1e-6):
        out.append(f"the fits were calibrated at different sample rates ({1 / da:.0f} and "
                   f"{1 / db:.0f} Hz): the collision runs at the finer step")
    if not separated:
        out.append(f"the fronts had not parted when the run ended at {duration_s:g} s: "
                   "rebound velocities, delta-V and permanent crushes are those at the end "
                   "of the run")
    if lost:
        out.append(f"band: {lost} of {pairs} member pairs did not finish (no mutual crush) "
                   "and are left out of the band")
    return out
