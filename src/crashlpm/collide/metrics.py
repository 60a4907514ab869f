"""Metrics of a collision: each car's own, and the pair's mutual ones.

Each car's metrics are taken in its own frame (forward: toward the other
car):

* the acceleration metrics (peak, 3 ms clip, OLC, ASI, THIV, PHD) of its
  pulse, as :func:`crashlpm.analysis.runs.pair_metrics` takes them for a
  car-to-car test (in the frame where the car meets the other at the
  closing speed: every acceleration metric is the same in any frame moving
  uniformly);
* ``max_crush_m`` and ``time_of_max_crush_s``: its *own* front's largest
  crush and when it was reached;
* ``rebound_velocity_mps`` (its velocity at separation, own frame: positive
  when it still moves on toward where the other car was) and
  ``delta_v_mps`` (that minus its speed at contact);
* ``permanent_crush_m``: its front's crush at separation;
* ``energy_absorbed_j``: the work its front took, ``int F du``, left in it
  at separation; ``energy_peak_j`` the most it held (at its largest
  crush), and ``equivalent_barrier_speed_kmh`` = ``sqrt(2 E_peak / m)``:
  the speed at which this car would put the same work into its front
  against a rigid barrier;
* ``crush_share``: its front's part of the mutual crush at ``tm``.

The mutual metrics: ``max_crush_m`` (largest ``s_a + s_b``: the sum of the
two fronts' crushes), ``time_of_max_crush_s``, ``closing_speed_kmh``,
``separation_time_s`` (the first instant after ``tm`` at which the fronts
carry no force), ``common_velocity_mps`` (both cars' velocity over the
ground at ``tm``, along car a's direction of travel: ``(m_a v_a - m_b
v_b) / (m_a + m_b)``), ``restitution`` (the parting speed over the closing
speed) and ``peak_force_n``.
"""

from __future__ import annotations

import math

import numpy as np

from ..metrics import pulse_metrics
from ..metrics.kinematics import mutual_crush
from ..metricspec import MK
from ..units import G, mps_to_kmh

__all__ = ["pair_result", "ACCEL_KEYS", "OWN_KEYS", "MUTUAL_KEYS"]

#: each car's acceleration metrics (pulse_metrics' keys)
ACCEL_KEYS = (MK.peak_accel_g, MK.clip3ms_g, MK.olc_g, MK.asi, MK.thiv_kmh, MK.phd_g)
#: each car's further keys
OWN_KEYS = (MK.max_crush_m, MK.time_of_max_crush_s, MK.rebound_velocity_mps, MK.delta_v_mps,
            *ACCEL_KEYS, MK.permanent_crush_m, MK.energy_absorbed_j, "energy_peak_j",
            "equivalent_barrier_speed_kmh", "crush_share")
#: the mutual keys
MUTUAL_KEYS = (MK.max_crush_m, MK.time_of_max_crush_s, "closing_speed_kmh", "separation_time_s",
               "common_velocity_mps", MK.restitution, "peak_force_n")


def _nan() -> float:
    return float("nan")


def pair_result(batch, j: int, *, accel: bool = True, energy=None
                ) -> tuple[list[dict], dict, bool]:
    """``(per-car metrics, mutual metrics, separated)`` of pair ``j`` of a
    :class:`~crashlpm.models.collision.CollisionBatch`; ``accel=False`` leaves out
    the acceleration metrics that need the whole pulse analysis (NaN) but the
    peak; ``energy`` is the batch's :meth:`energy_absorbed`, where computed."""
    t = batch.t
    m = batch.mass_kg[:, j]
    v0 = batch.speed_mps[:, j]
    w = batch.w[:, j]
    u = batch.u[:, j]
    f = batch.force[j]
    vc = float(v0.sum())
    finite = bool(np.isfinite(w).all() and np.isfinite(u).all() and np.isfinite(f).all())
    if not finite:
        nan = {k: _nan() for k in OWN_KEYS}
        return [dict(nan), dict(nan)], {k: _nan() for k in MUTUAL_KEYS} | {
            "closing_speed_kmh": mps_to_kmh(vc)}, False
    mc = mutual_crush(t, w[0] + w[1], batch.s[0, j] + batch.s[1, j])
    tm = mc.time_of_max_crush_s
    # separation: the first sample after tm at which the fronts carry no force
    if math.isfinite(tm):
        after = np.flatnonzero((t > tm) & (f <= 0.0))
    else:
        after = np.array([], dtype=int)
    separated = after.size > 0
    js = int(after[0]) if separated else t.size - 1
    energy = (batch.energy_absorbed() if energy is None else energy)[:, j]
    mutual = {
        MK.max_crush_m: mc.max_crush_m,
        MK.time_of_max_crush_s: tm,
        "closing_speed_kmh": mps_to_kmh(vc),
        "separation_time_s": float(t[js]) if separated else _nan(),
        "common_velocity_mps": (float(np.interp(tm, t, (m[0] * w[0] - m[1] * w[1]) / m.sum()))
                                if math.isfinite(tm) else _nan()),
        MK.restitution: float(-(w[0, js] + w[1, js]) / vc) if separated else _nan(),
        "peak_force_n": float(f.max()),
    }
    cars = []
    for i in range(2):
        d = {k: _nan() for k in OWN_KEYS}
        if accel:
            pm = pulse_metrics(t, batch.a[i, j], v0=vc).to_dict()
            d.update({k: pm[k] for k in ACCEL_KEYS})
        else:
            d[MK.peak_accel_g] = float(np.abs(batch.a[i, j]).max() / G)
        k_max = int(np.argmax(u[i]))
        peak = float(energy[i].max())
        d.update(
            max_crush_m=float(u[i, k_max]), time_of_max_crush_s=float(t[k_max]),
            rebound_velocity_mps=float(w[i, js]), delta_v_mps=float(w[i, js] - v0[i]),
            permanent_crush_m=float(u[i, js]) if separated else _nan(),
            energy_absorbed_j=float(energy[i, js]), energy_peak_j=peak,
            equivalent_barrier_speed_kmh=mps_to_kmh(math.sqrt(2.0 * max(peak, 0.0) / m[i])),
            crush_share=(float(np.interp(tm, t, u[i]) / mc.max_crush_m)
                         if math.isfinite(tm) and mc.max_crush_m > 0 else _nan()))
        cars.append(d)
    return cars, mutual, separated
