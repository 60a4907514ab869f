"""The tested envelope: how far the calibration tests crushed each front, and what lies beyond.

A calibrated model knows its structure only as far as the tests crushed
it. A prediction that drives a front past the largest crush any
calibration test reached continues a force-crush curve that no test
showed: a firewall, an engine block or a softening fold may lie there.
This module says where that edge is and how wide the unknown is beyond it.

:func:`tested_crush`
    ``{front: largest crush of the calibration tests, m}``: each front's
    largest crush over the fit's calibration tests, as the calibrated
    model reproduces them (and, for the front of a car against a barrier,
    at least the test's own measured Cm). Fronts: ``"front"`` for a car
    into a barrier (every one-body model, the occupant's vehicle, the
    double spring-mass-damper's chassis); ``"front"`` and ``"engine"``
    (the engine block's crush against the barrier, its travel past the gap
    ``eg``) for ``body-engine``; ``"bullet"`` and ``"target"`` for
    ``two-vehicle``.
:func:`front_crush`
    The same fronts' largest crush in one run.
:func:`envelope_term`
    The band beyond the envelope, from the energy still to be absorbed
    there (see below).

The envelope term. Let ``X`` be the tested crush of the front and ``E`` the
work the model's front does beyond it in this run (its force integrated
over the crush from ``X`` to the run's largest crush, on the loading path:
the kinetic energy the tested part of the structure did not absorb). The
structure beyond ``X`` is unknown, but a real front's continuation lies
between two limits:

- **stiffest**: a block strikes (a firewall, the engine against the
  barrier): the force rises from the tested level ``F`` at the front's own
  elastic stiffness ``k`` (the unloading stiffness ``ku`` of a model that
  has one: a crushed structure is never stiffer in loading than its
  elastic spring-back; a rigid block, ``k`` infinite, for a model without
  one), ``E = F d + k d^2 / 2``: the crush ends ``d_lo`` past ``X``;
- **softest**: the structure goes on at the tested level, or folds at a
  fraction :data:`SOFTENING` of it, ``E = SOFTENING F d``: ``d_hi = E /
  (SOFTENING F)``.

``F`` is the mean loading force of the run over the last
:data:`EDGE_SPAN` of the tested crush (a table's nodes may zig-zag). The
band of Cm then holds ``[X + d_lo, X + d_hi]``, and that of tm the times to
travel those distances from the speed ``v`` the run has at ``X`` (at least
``d_lo / v``: the speed only falls; at most ``2 d_hi / v``: a constant
force stops the mass in that time). The peak acceleration of the stiffest
continuation, ``(F + k d_lo) / m``, bounds the peak from above.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..metricspec import MK

__all__ = ["FRONT", "SOFTENING", "EDGE_SPAN", "EnvelopeTerm", "front_crush", "tested_crush",
           "envelope_term", "envelope_findings"]

#: the front of a car against the barrier
FRONT = "front"
#: the softest continuation beyond the tested crush: the force holds this fraction of the
#: tested level (1: a plateau of the last tested force). Chosen on the validation family's
#: "choose" subset (docs/validation.md, "Beyond the tested crush"): with the allowance's
#: coefficient the plateau holds every choose reference, one test or two; a softening to
#: 0.5 widened the one-test bands' median from 10.2 to 11.6 cm and covered nothing more
SOFTENING = 1.0
#: the tested force level is the mean over this last fraction of the tested crush
EDGE_SPAN = 0.2
#: a crush within this of the tested one (relative) counts as inside
_TOL = 1e-3


def _fronts_of(model) -> tuple[str, ...]:
    return tuple(model.front_names)


def _series(model, res, params: Mapping[str, float] | None) -> dict[str, np.ndarray]:
    """``{front: crush series, m}`` of one run (the model's own declaration)."""
    return model.front_crushes(res, params)


def front_crush(model, res, params: Mapping[str, float] | None = None) -> dict[str, float]:
    """``{front: largest crush in the run, m}`` (NaN where the run has none).

    Parameters
    ----------
    model : crashlpm.models.Model
    res : SimulationResult
    params : mapping, optional
        The run's parameters (the engine's gap ``eg`` of ``body-engine``).
    """
    out = {}
    for name, u in _series(model, res, params).items():
        u = u[np.isfinite(u)]
        out[name] = float(u.max()) if u.size else math.nan
    return out


def _points(fit) -> list[tuple[float, float, dict]]:
    """``(mass_kg, speed_kmh, metrics_test)`` of each calibration test."""
    tests = fit.data.get("tests")
    out = []
    if isinstance(tests, list) and tests:
        for t in tests:
            if isinstance(t, Mapping):
                out.append((float(t.get("mass_kg", fit.mass_kg)),
                            float(t.get("speed_kmh", fit.speed_kmh)),
                            dict(t.get("metrics_test") or {})))
    if not out:
        out.append((float(fit.mass_kg), float(fit.speed_kmh), dict(fit.metrics_test or {})))
    return out


def tested_crush(fit) -> dict[str, float]:
    """``{front: largest crush of the calibration tests, m}`` of a fit.

    Each calibration test is run again with the fit's own parameters (at
    its mass and speed, the second body as calibrated) and each front's
    largest crush taken; the front of a car against a barrier also takes
    the test's measured Cm where it is larger. A fit file without
    calibration tests counts its own mass and speed as the test.

    Parameters
    ----------
    fit : Fit, path or mapping

    Returns
    -------
    dict
        Front name -> m (NaN where no run gave a value).
    """
    from ..calibrate.result import load_fit

    fi = load_fit(fit)
    model = fi.get_model()
    fronts = _fronts_of(model)
    out = {f: math.nan for f in fronts}
    for mass, speed, m_test in _points(fi):
        try:
            res = fi.simulate(mass_kg=mass, speed_kmh=speed)
        except Exception:  # a test the model cannot run again adds nothing
            res = None
        if res is not None and not (res.diverged or res.nonfinite):
            for name, x in front_crush(model, res, fi.parameters).items():
                if math.isfinite(x) and not (x <= out.get(name, -math.inf)):
                    out[name] = x
        cm = m_test.get(MK.max_crush_m)
        if model.name != "two-vehicle" and isinstance(cm, (int, float)) and math.isfinite(cm) \
                and not (cm <= out.get(FRONT, -math.inf)):
            out[FRONT] = float(cm)
    return out


@dataclass(frozen=True)
class EnvelopeTerm:
    """What lies beyond the tested crush of one front in one run.

    Attributes
    ----------
    front : str
    tested_m, crush_m : float
        The tested crush and the run's largest crush of the front, m.
    beyond_m : float
        ``crush_m - tested_m`` (<= 0 inside the envelope).
    energy_j : float
        Work of the front beyond the tested crush, J.
    force_n : float
        Tested force level (mean over the envelope's edge), N.
    stiffness_n_per_m : float
        Of the stiffest continuation (inf: a rigid block).
    crush_low_m, crush_high_m : float
        Cm of the stiffest and of the softest continuation, m.
    time_low_s, time_high_s : float
        Their tm, s (NaN where the run gives no time).
    peak_high_g : float
        Peak deceleration of the stiffest continuation, g (NaN unknown).
    """

    front: str
    tested_m: float
    crush_m: float
    beyond_m: float
    energy_j: float
    force_n: float
    stiffness_n_per_m: float
    crush_low_m: float
    crush_high_m: float
    time_low_s: float = math.nan
    time_high_s: float = math.nan
    peak_high_g: float = math.nan
    edge_time_s: float = math.nan
    edge_speed_mps: float = math.nan

    @property
    def outside(self) -> bool:
        return self.beyond_m > _TOL * self.tested_m

    def high(self, softening: float) -> tuple[float, float]:
        """``(Cm, tm)`` of the softest continuation at another ``softening``."""
        if not self.outside or not (self.force_n > 0):
            return self.crush_high_m, self.time_high_s
        d_hi = self.energy_j / (softening * self.force_n)
        cm = max(self.crush_m, self.tested_m + d_hi)
        tm = math.nan
        if self.edge_speed_mps > 0 and math.isfinite(self.time_high_s):
            tm = max(self.time_low_s, self.edge_time_s + 2.0 * d_hi / self.edge_speed_mps)
        return cm, tm

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def _stiffness(params: Mapping[str, float]) -> float:
    ku = params.get("ku")
    return float(ku) if isinstance(ku, (int, float)) and math.isfinite(ku) and ku > 0 \
        else math.inf


def _continuations(energy: float, force: float, k: float, softening: float
                   ) -> tuple[float, float]:
    """``(d_lo, d_hi)`` beyond the tested crush (see the module)."""
    if not (energy > 0 and force > 0):
        return 0.0, 0.0
    d_hi = energy / (softening * force)
    if math.isinf(k):
        return 0.0, d_hi
    d_lo = (-force + math.sqrt(force * force + 2.0 * k * energy)) / k
    return d_lo, d_hi


def envelope_term(model, res, tested: Mapping[str, float], *,
                  params: Mapping[str, float] | None = None,
                  softening: float = SOFTENING) -> dict[str, EnvelopeTerm]:
    """Each front's :class:`EnvelopeTerm` in one run, for the fronts the fit tested.

    Parameters
    ----------
    model : crashlpm.models.Model
    res : SimulationResult
        The run (not diverged).
    tested : mapping
        :func:`tested_crush` of the fit.
    params : mapping, optional
        The run's parameters (the stiffest continuation's ``ku``; the
        engine's gap).
    softening : float
        Fraction of the tested force of the softest continuation (0, 1].
    """
    if not (0.0 < softening <= 1.0):
        raise ValueError(f"softening must be in (0, 1], got {softening!r}")
    params = dict(params or {})
    out = {}
    series = _series(model, res, params)
    t = np.asarray(res.t, float)
    for name, u in series.items():
        x_t = tested.get(name)
        if x_t is None or not (math.isfinite(x_t) and x_t > 0) or not np.isfinite(u).all():
            continue
        i_max = int(np.argmax(u))
        top = float(u[i_max])
        if name == FRONT or model.name != "two-vehicle":
            body = res.bodies[0] if name == FRONT else res.bodies[1]
            force = np.abs(np.asarray(body.force, float))
            mass = float(body.mass_kg)
        else:  # a car's front in series: the contact force on its body
            body = res.bodies[0 if name == "bullet" else 1]
            force = np.abs(np.asarray(body.a, float)) * float(body.mass_kg)
            mass = float(body.mass_kg)
        load = slice(0, i_max + 1)
        uu, ff, tt = u[load], force[load], t[load]
        edge = (uu >= (1.0 - EDGE_SPAN) * x_t) & (uu <= x_t)
        f_t = float(ff[edge].mean()) if edge.any() else float(np.interp(x_t, uu, ff))
        beyond = top - x_t
        if beyond <= _TOL * x_t:
            out[name] = EnvelopeTerm(name, float(x_t), top, beyond, 0.0, f_t, math.nan,
                                     top, top)
            continue
        past = uu >= x_t
        j = int(np.argmax(past))
        x_seg = np.concatenate(([x_t], uu[past]))
        f_seg = np.concatenate(([float(np.interp(x_t, uu[:j + 1], ff[:j + 1]))
                                 if j > 0 else float(ff[j])], ff[past]))
        energy = float(np.trapezoid(f_seg, x_seg))
        k = _stiffness(params) if name == FRONT else math.inf
        d_lo, d_hi = _continuations(energy, f_t, k, softening)
        lo, hi = min(top, x_t + d_lo), max(top, x_t + d_hi)
        v_body = res.bodies[0].v if name in (FRONT, "bullet") else res.bodies[-1].v
        vel = abs(float(np.interp(tt[j], t, np.asarray(v_body, float))))
        t_lo = t_hi = math.nan
        if vel > 0:
            t_lo = min(float(t[i_max]), float(tt[j]) + d_lo / vel)
            t_hi = max(float(t[i_max]), float(tt[j]) + 2.0 * d_hi / vel)
        peak = (f_t + k * d_lo) / (mass * 9.80665) if math.isfinite(k) and mass > 0 \
            else math.nan
        out[name] = EnvelopeTerm(name, float(x_t), top, beyond, energy, f_t, k, lo, hi,
                                 t_lo, t_hi, peak, float(tt[j]), vel)
    return out


def envelope_findings(terms: Mapping[str, EnvelopeTerm]) -> list[tuple[str, str, float]]:
    """``(front, warning, beyond m)`` of each front past its tested crush."""
    out = []
    for name, e in terms.items():
        if not e.outside:
            continue
        what = "crush" if name == FRONT else f"{name} crush"
        out.append((name, f"{what} {e.crush_m:.4g} m is {100 * e.beyond_m:.1f} cm beyond the "
                    f"largest crush of the calibration tests ({e.tested_m:.4g} m): outside the "
                    "tested envelope, the structure there is unknown", e.beyond_m))
    return out
