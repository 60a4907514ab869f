"""Metrics of two vehicles front to front, and of model runs (barrier force).

:func:`pair_metrics` measures a vehicle-to-vehicle impact (mutual crush,
each car's own pulse metrics, momentum and plausibility checks) for a test
or a model; :func:`run_metrics` and :func:`barrier_force` read the same
keys off a model run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..families import FAMILIES
from ..io.test import ChannelInfo, CrashTest
from ..metricspec import MK
from ..units import kmh_to_mps

__all__ = ["own_speed", "PairMetrics", "pair_metrics", "run_metrics", "barrier_force",
           "barrier_metrics", "register_rule_runner"]


# -- two vehicles front to front --------------------------------------------------------

#: mutual crush beyond which two car fronts cannot have taken it all (m): about twice
#: the crushable depth of one front; more means the cars slid past each other
PLAUSIBLE_MUTUAL_CRUSH_M = 1.6
#: M1 dv1 / (M2 dv2) outside this range: the records are not one collinear impact
MOMENTUM_RANGE = (0.8, 1.25)
#: metric keys that follow each car's own record (the others are the pair's)
_OWN_KEYS = (MK.peak_accel_g, MK.clip3ms_g, MK.olc_g, MK.asi, MK.thiv_kmh, MK.phd_g,
             MK.asi_class, MK.peak_accel_time_s, MK.olc_t1_s, MK.olc_t2_s, MK.asi_time_s,
             MK.thiv_time_s, MK.phd_time_s)


def own_speed(test: CrashTest, info: ChannelInfo, speed_kmh: float | None = None) -> float:
    """Speed over the ground toward the other car of the vehicle carrying ``info``, m/s:
    ``speed_kmh`` (from the user) or the file's, which may be 0 (a parked target)."""
    if speed_kmh is not None:
        if not (math.isfinite(speed_kmh) and speed_kmh >= 0):
            raise InputError(f"--speed2-kmh must be a speed >= 0 km/h, got {speed_kmh!r}")
        return kmh_to_mps(speed_kmh)
    veh = test.vehicle_of(info)
    if veh is not None and veh.speed_mps is not None and veh.speed_mps >= 0:
        return float(veh.speed_mps)
    who = f"vehicle {info.vehicle}" if info.vehicle is not None else "the test"
    raise InputError(
        f"{test.source}: {who} has no impact speed in the file; give it with --speed2-kmh"
    )


@dataclass(frozen=True, eq=False)
class PairMetrics:
    """Metrics of a two-vehicle impact, test or model.

    Attributes
    ----------
    bullet, target : dict
        Each car's metric keys. Its delta-V (velocity at separation minus
        its speed at contact), rebound velocity, peak, clip, OLC, ASI, THIV
        and PHD are in its own frame (speed over the ground, positive toward
        the other car); ``max_crush_m`` / ``time_of_max_crush_s`` are the
        pair's mutual crush and ``tm``; ``restitution`` is the pair's
        (separation over closing speed); a model adds ``crush_share_m``,
        the car's own part of the mutual crush at ``tm``.
    mutual : MutualCrush
    momentum_ratio : float or None
        ``M1 dv1 / (M2 dv2)`` with the masses given (1 for a model).
    warnings : tuple of str
        Where the records do not look like one collinear front-to-front impact.
    """

    bullet: dict
    target: dict
    mutual: Any
    momentum_ratio: float | None
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {"bullet": dict(self.bullet), "target": dict(self.target),
                "mutual": self.mutual.to_dict(), "momentum_ratio": self.momentum_ratio,
                "warnings": list(self.warnings)}


#: a model's fronts that still touch after tm: their contact has ended, for the rebound
#: and restitution, where its force first falls below this share of its peak
CONTACT_END_SHARE = 0.01


def _separation(t, tm: float, force) -> tuple[int, str | None]:
    """Sample of a model run at which the fronts part (the contact force first <= 0 at or
    after ``tm``) and None; or, where they never part within the run, the first sample
    after ``tm`` whose force is below :data:`CONTACT_END_SHARE` of its peak (the last
    sample if none) and a note saying so. The rebound then does not depend on how long
    the run goes on past the end of contact."""
    f = np.asarray(force, dtype=float)
    after = np.flatnonzero(t - t[0] >= tm)
    if after.size == 0:
        return t.size - 1, None
    apart = after[f[after] <= 0.0]
    if apart.size:
        return int(apart[0]), None
    peak = float(np.max(f))
    low = after[f[after] <= CONTACT_END_SHARE * peak]
    j = int(low[0]) if low.size else t.size - 1
    note = (f"separation not reached within the run: the fronts still carry "
            f"{f[-1]:.3g} N at {t[-1] - t[0]:.4g} s ({100 * f[-1] / peak:.2g} % of the "
            f"{peak:.4g} N peak); rebound and restitution are taken at "
            f"{t[j] - t[0]:.4g} s, where the contact force first fell below "
            f"{100 * CONTACT_END_SHARE:g} % of its peak")
    return j, note


def pair_metrics(t, a1, a2, *, v1: float, v2: float, masses=None,
                 shares=None, force=None) -> PairMetrics:
    """:class:`PairMetrics` of two cars' accelerations from contact (``t[0] = 0``).

    Parameters
    ----------
    t : array_like
        Uniform sample times from contact, s.
    a1, a2 : array_like
        Each car's x acceleration in its own frame, m/s^2 (both crash pulses
        negative).
    v1, v2 : float
        Each car's speed over the ground toward the other at contact, m/s
        (``v2 = 0``: a parked target); ``v1 + v2 > 0``.
    masses : (float, float), optional
        For the momentum check ``M1 dv1 / (M2 dv2)``.
    shares : (array, array), optional
        Each car's own crush (a model's), reported at ``tm``.
    force : array_like, optional
        A model's contact force (N, positive in compression): the cars part
        where it first returns to zero after ``tm`` (see :func:`_separation`),
        instead of at the record's most negative closing speed.
    """
    from ..metrics import pulse_metrics
    from ..metrics.kinematics import mutual_crush
    from ..signals.integrate import cumulative

    t = np.asarray(t, dtype=float)
    vc = float(v1) + float(v2)
    if not (math.isfinite(vc) and vc > 0):
        raise InputError(f"closing speed v1 + v2 must be positive, got {v1!r} + {v2!r} m/s")
    vel, disp, own = [], [], []
    for a, v0 in ((a1, v1), (a2, v2)):
        a = np.asarray(a, dtype=float)
        v = float(v0) + cumulative(t, a)
        vel.append(v)
        disp.append(cumulative(t, v))
        # every acceleration metric is the same in any frame moving uniformly: take
        # them in the frame where this car meets the other at the closing speed
        own.append(pulse_metrics(t, a, v0=vc).to_dict())
    mc = mutual_crush(t, vel[0] + vel[1], disp[0] + disp[1])
    js = int(np.searchsorted(t, t[0] + mc.separation_time_s - 1e-12))
    js = min(js, t.size - 1)
    if force is not None and math.isfinite(mc.time_of_max_crush_s):
        from dataclasses import replace

        js, note = _separation(t, mc.time_of_max_crush_s, force)
        vs = float(vel[0][js] + vel[1][js])
        mc = replace(mc, separation_time_s=float(t[js] - t[0]),
                     separation_speed_mps=min(0.0, vs),
                     notes=mc.notes + ((note,) if note else ()))
    out = []
    for b, (m, v, v0) in enumerate(zip(own, vel, (v1, v2))):
        d = {k: m[k] for k in _OWN_KEYS if k in m}
        d.update(max_crush_m=mc.max_crush_m, time_of_max_crush_s=mc.time_of_max_crush_s,
                 rebound_velocity_mps=float(v[js]), delta_v_mps=float(v[js] - v0),
                 restitution=-mc.separation_speed_mps / vc, impact_speed_mps=float(v0),
                 notes=[n for n in m.get("notes", ()) if "velocity stays positive" not in n]
                 + list(mc.notes))
        if shares is not None:
            u = np.asarray(shares[b], dtype=float)
            d[MK.crush_share_m] = (float(np.interp(mc.time_of_max_crush_s, t - t[0], u))
                                  if math.isfinite(mc.time_of_max_crush_s) else float("nan"))
        out.append(d)
    ratio = None
    warn: list[str] = []
    if masses is not None:
        p1 = float(masses[0]) * out[0][MK.delta_v_mps]
        p2 = float(masses[1]) * out[1][MK.delta_v_mps]
        ratio = p1 / p2 if p2 != 0 else float("inf")
        if not (MOMENTUM_RANGE[0] <= ratio <= MOMENTUM_RANGE[1]):
            warn.append(f"momentum: M1 dv1 / (M2 dv2) = {ratio:.3f} (M1 dv1 {p1:.4g}, "
                        f"M2 dv2 {p2:.4g} kg m/s): the two records are not one collinear "
                        "impact (oblique, rotation, or a channel that is not the car's)")
    if not math.isfinite(mc.max_crush_m):
        warn.append("the closing speed never reaches zero within the record: the cars did "
                    "not stop closing (they slid past each other?); the mutual crush is "
                    "undefined and the fit window runs to the end of the record")
    elif mc.max_crush_m > PLAUSIBLE_MUTUAL_CRUSH_M:
        warn.append(f"mutual crush {mc.max_crush_m:.3f} m at {mc.time_of_max_crush_s:.4f} s "
                    f"is more than two car fronts can take ({PLAUSIBLE_MUTUAL_CRUSH_M:g} m): "
                    "the cars slid past each other (little or no overlap of the rails); a "
                    "frontal series model describes such a test only roughly")
    return PairMetrics(bullet=out[0], target=out[1], mutual=mc, momentum_ratio=ratio,
                       warnings=tuple(warn))


#: runners of the extrapolation rules above the engine's own (``linear``, ``hold``):
#: ``rule -> f(model, params, *, extrapolation, **run) -> SimulationResult``, registered
#: by the layer that defines the rule (crashlpm.calibrate.rules)
_RULE_RUNNERS: dict[str, Any] = {}


def register_rule_runner(rule: str, runner) -> None:
    """Let :func:`run_metrics` continue runs made under ``rule`` (see :data:`_RULE_RUNNERS`)."""
    _RULE_RUNNERS[rule] = runner


#: how long a two-vehicle run is continued to find where the fronts part, s
SEPARATION_SEARCH_S = 2.0
#: keys that depend on where the fronts part
_PARTING_KEYS = (MK.rebound_velocity_mps, MK.delta_v_mps, MK.restitution)


def _parted(result, pm: PairMetrics) -> list[dict]:
    """Each car's metrics of a two-vehicle run, with rebound, delta-V and restitution
    where the fronts part: when they still touch at the run's end, the same run is
    continued (doubling its length, up to :data:`SEPARATION_SEARCH_S`) until they do,
    so that the fit, ``simulate`` and ``predict`` (runs of different lengths) give
    one value; where they never part, the note of :func:`_separation` says so."""
    out = [dict(pm.bullet), dict(pm.target)]
    if not any("separation not reached" in n for n in pm.mutual.notes):
        return out
    from ..models import get_model

    b, tg = result.bodies
    model = get_model(result.model, **(result.options or {}))
    t_end = float(result.t[-1] - result.t[0])
    while t_end < SEPARATION_SEARCH_S:
        t_end = min(2.0 * t_end, SEPARATION_SEARCH_S)
        n = round(t_end / result.dt_s) + 1
        how = {"mass_kg": b.mass_kg, "speed_mps": b.speed_mps, "mass2_kg": tg.mass_kg,
               "speed2_mps": tg.speed_mps, "time": np.arange(n) * result.dt_s,
               "scheme": result.scheme, "step_check": "flag"}
        rule = result.extrapolation
        if rule in _RULE_RUNNERS:
            run = _RULE_RUNNERS[rule](model, result.parameters, extrapolation=rule, **how)
        elif rule in ("linear", "hold"):
            run = model.simulate(result.parameters, extrapolation=rule, **how)
        else:
            break
        if run.nonfinite or run.diverged:
            break
        rb, rt = run.bodies
        longer = pair_metrics(run.t, rb.a, rt.a, v1=rb.speed_mps, v2=rt.speed_mps,
                              force=rb.force)
        if not any("separation not reached" in x for x in longer.mutual.notes):
            note = (f"the fronts part at {longer.mutual.separation_time_s:.4g} s, after "
                    f"the end of the run ({float(result.t[-1] - result.t[0]):.4g} s): "
                    "rebound and restitution from the same run continued to separation")
            for d, e in zip(out, (longer.bullet, longer.target)):
                d.update({k: e[k] for k in _PARTING_KEYS})
                d["notes"] = [x for x in d.get("notes", ())
                              if "separation not reached" not in x] + [note]
            return out
    return out


def run_metrics(result) -> list[dict]:
    """Metric keys of each body of a model run (a
    :class:`~crashlpm.models.results.SimulationResult`): the two-vehicle
    model's :func:`pair_metrics`, otherwise each body's pulse metrics (``{}``
    for a body that starts at rest), the first body's with the peak barrier
    force and its time, and for one mass on its barrier element the permanent
    crush (the crush when the element's force first returns to zero)."""
    from ..metrics import pulse_metrics

    bodies = result.bodies
    if not FAMILIES[result.model].meets_barrier:  # two fronts in series
        b, tg = bodies
        pm = pair_metrics(result.t, b.a, tg.a, v1=b.speed_mps, v2=tg.speed_mps,
                          shares=(b.extra.get("crush_m"), tg.extra.get("crush_m")),
                          force=b.force)
        return _parted(result, pm)
    # one mass on its barrier element: its force is the barrier's (permanent crush, peak)
    one = ({"x": bodies[0].x, "force_n": bodies[0].force}
           if len(bodies) == 1 and bodies[0].force is not None else {})
    out = [pulse_metrics(result.t, body.a, v0=body.speed_mps, **one).to_dict()
           if body.speed_mps > 0 else {} for body in bodies]
    if len(bodies) > 1 and out[0]:   # multi-body models against a barrier
        out[0].update(barrier_metrics(barrier_force(result)))
    if result.model == "body-engine":
        from ..models.bodyengine import BodyEngineModel

        out[0][MK.engine_strike_time_s] = BodyEngineModel.engine_strike_time(result)
        if out[0] and (result.options or {}).get("unloading") == "plastic":
            from ..metrics import permanent_crush

            # the body's crush when its front structure leaves the barrier
            out[0][MK.permanent_crush_m] = permanent_crush(result.t, bodies[0].x,
                                                          bodies[0].force)
    return out


def barrier_force(result) -> dict | None:
    """The ``barrier`` object of ``simulate --json`` for a model run that meets a
    rigid barrier: ``{"t_s", "force_n", "elements": {name: series}}``, the total
    force on the barrier (N, positive in compression) and each element's part;
    None for a model without a barrier (two vehicles)."""
    from ..models import model_from_dict

    if not FAMILIES[result.model].meets_barrier:
        return None
    model = model_from_dict({"model": result.model, "model_options": result.options,
                             "parameters": result.parameters})
    if hasattr(model, "barrier_parts"):
        parts = model.barrier_parts(result)
    else:   # one mass on one element: the element's force is the barrier's
        parts = {"front structure": result.bodies[0].force}
    total = np.sum([np.asarray(p, dtype=float) for p in parts.values()], axis=0)
    return {"t_s": result.t, "force_n": total, "elements": dict(parts)}


def barrier_metrics(barrier: dict) -> dict:
    """``peak_barrier_force_n`` and ``time_of_peak_barrier_force_s`` of a
    :func:`barrier_force` object."""
    f = np.asarray(barrier["force_n"], dtype=float)
    i = int(np.argmax(f))
    return {MK.peak_barrier_force_n: float(f[i]),
            MK.time_of_peak_barrier_force_s: float(barrier["t_s"][i] - barrier["t_s"][0])}
