"""The ensemble's bands in a report: around the sweep, the predicted pulses and the
calibration run (see :mod:`crashlpm.predict.band`)."""

from __future__ import annotations

import numpy as np

__all__ = ["_band_arrays", "_predicted_pulses", "_calibration_band"]


def _band_arrays(rows, key):
    """``(low, high)`` arrays of a metric's band over the sweep, or None without one."""
    if not rows or "band" not in rows[0]:
        return None
    lo = np.array([np.nan if r["band"][key][0] is None else r["band"][key][0] for r in rows])
    hi = np.array([np.nan if r["band"][key][1] is None else r["band"][key][1] for r in rows])
    return lo, hi


def _predicted_pulses(pred):
    """(speed_kmh, t, a, a_lo, a_hi, excluded reason) of each row's vehicle pulse, with
    the ensemble's envelope; the reason is ``""`` for a row drawn as a prediction."""
    from .style import excluded_reason

    out = []
    for j, row in enumerate(pred.rows):
        r = pred.batch.result(j)
        a = np.asarray(r.bodies[0].a, float)
        lo = hi = None
        if pred.member_batches:
            A = np.vstack([a] + [np.asarray(b.result(j).bodies[0].a, float)
                                 for b in pred.member_batches])
            lo, hi = np.nanmin(A, axis=0), np.nanmax(A, axis=0)
        out.append((row.speed_kmh, np.asarray(r.t, float), a, lo, hi,
                     excluded_reason(row.to_dict())))
    return out


def _calibration_band(fit, rule, run):
    """Envelope of the ensemble members' runs at the calibration test (first body).

    The members (:meth:`crashlpm.calibrate.Fit.members`) of one engine form (the
    same model and options under the rule) run as one batch; a member that
    diverged or went non-finite is left out.
    """
    from ..calibrate.rules import engine_setup
    from ..models import DEFAULT_CRUSH_LIMIT

    t = np.asarray(run.t, float)
    series = [(run.bodies[0].a, run.bodies[0].v, run.bodies[0].x)]
    groups: dict[str, tuple] = {}
    for member in fit.members():
        engine, ep, erule = engine_setup(member.get_model(), member.parameters, rule)
        key = repr((engine.name, engine.options(), erule))
        groups.setdefault(key, (engine, erule, []))[2].append(engine.vector(ep))
    settings = fit.simulation_settings()
    for engine, erule, rows in groups.values():
        batch = engine.simulate_batch(np.vstack(rows), time=t, extrapolation=erule,
                                      scheme=fit.scheme, crush_limit_m=DEFAULT_CRUSH_LIMIT,
                                      **settings)
        for j in range(len(rows)):
            r = batch.result(j)
            if not (r.diverged or r.nonfinite):
                series.append((r.bodies[0].a, r.bodies[0].v, r.bodies[0].x))
    arr = [np.vstack([np.asarray(s[q], float) for s in series]) for q in range(3)]
    return (t, *[(a.min(axis=0), a.max(axis=0)) for a in arr])
