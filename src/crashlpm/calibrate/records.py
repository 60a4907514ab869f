"""The fit file's records of a calibration: metrics of test and model, the test's
pulse, the fit's quality and warnings, and the checks of the pulses calibrated on.

:mod:`crashlpm.calibrate.multi` writes a fit file with them;
:func:`crashlpm.calibrate.fit.calibrate_pulses` is the front door of one test.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import InputError
from ..signals.integrate import Kinematics
from .space import ParameterSpace

__all__ = ["pulse_record", "PULSE_TOLERANCE"]

def _metrics(k: Kinematics, v0: float, **barrier) -> dict[str, Any]:
    """Pulse metrics; ``barrier``: ``x``/``force_n`` of a one-mass model run or a
    test's ``static_crush_m`` (see :func:`crashlpm.metrics.pulse_metrics`)."""
    from ..metrics import pulse_metrics

    return pulse_metrics(k.t, k.a, v0=v0, **barrier).to_dict()


def _occupant_metrics(ks: Sequence[Kinematics], full, t, slack_m: float) -> dict[str, Any]:
    """Occupant metrics (:func:`crashlpm.metrics.occupant_restraint_metrics`) of the
    test's and the model's two bodies, the test's at the model's slack."""
    from ..metrics import occupant_restraint_metrics

    b1, b2 = full.bodies[0], full.bodies[1]
    test = occupant_restraint_metrics(ks[0].t, ks[0].x, ks[1].x, ks[0].v, ks[1].v, ks[1].a,
                                      slack_m=slack_m)
    model = occupant_restraint_metrics(t, b1.x, b2.x, b1.v, b2.v, b2.a, slack_m=slack_m)
    return {"test": test.to_dict(), "model": model.to_dict()}


def _iso18571(k: Kinematics, a_model, tm) -> dict[str, Any] | None:
    """ISO/TS 18571 rating of the model's acceleration against the test's, from
    contact to the test's separation (its extreme velocity after tm)."""
    from ..metrics import iso18571

    t = np.asarray(k.t, dtype=float)
    i = int(np.searchsorted(t, tm)) if tm is not None and math.isfinite(tm) else 0
    end = float(t[i + int(np.argmin(k.v[i:]))]) if i < t.size else float(t[-1])
    try:
        return iso18571(t, k.a, a_model, window_s=(0.0, max(end, 0.01))).to_dict()
    except InputError:
        return None


def _check_pulses(ks: Sequence[Kinematics]) -> None:
    """Refuse a test pulse with a NaN or inf sample before anything runs: the
    objective (a sum over the window) would be NaN for every parameter set."""
    for b, k in enumerate(ks):
        t = np.asarray(k.t, dtype=float)
        for name, arr in (("time", k.t), ("acceleration", k.a), ("velocity", k.v),
                          ("displacement", k.x)):
            arr = np.asarray(arr, dtype=float)
            bad = ~np.isfinite(arr)
            if bad.any():
                i = int(np.argmax(bad))
                more = int(bad.sum()) - 1
                at = f" (t = {t[i]:.6g} s)" if i < t.size and np.isfinite(t[i]) else ""
                raise InputError(
                    f"test pulse of body {b + 1}: {name} is {float(arr[i])!r} at sample {i}{at}"
                    f"{f' and {more} more samples' if more else ''}; the objective would "
                    "be NaN for every parameter set: clean or re-condition the channel")


def _pair_test(model, ks, mass_kg, mass2_kg, speed_mps, speed2_mps):
    """The two-vehicle test's :class:`~crashlpm.analysis.PairMetrics` (mutual crush,
    momentum and plausibility checks), or None for other models."""
    if not model.second_speed or len(ks) < 2:  # two vehicles, each with its own speed
        return None
    from ..analysis import pair_metrics

    return pair_metrics(ks[0].t, ks[0].a, ks[1].a, v1=speed_mps,
                        v2=0.0 if speed2_mps is None else speed2_mps,
                        masses=None if mass2_kg is None else (mass_kg, mass2_kg))



def _thin(history, n: int = 200) -> list[list[float]]:
    """At most ``n`` points of a convergence history, always with its ends."""
    h = list(history)
    if len(h) <= n:
        return [[int(a), float(b)] for a, b in h]
    idx = np.unique(np.linspace(0, len(h) - 1, n).round().astype(int))
    return [[int(h[i][0]), float(h[i][1])] for i in idx]


#: a decimated test pulse differs from the full one by at most this fraction of each
#: series' range anywhere (linear interpolation between the kept samples): below a pixel
PULSE_TOLERANCE = 0.005
_FACTORS = (50, 40, 25, 20, 10, 8, 5, 4, 2)


def pulse_record(k: Kinematics, *, tolerance: float = PULSE_TOLERANCE) -> dict[str, Any]:
    """The conditioned pulse as a fit file keeps it: ``t_s``, ``a_mps2``, ``v_mps``,
    ``x_m`` (SI, from contact), every ``decimation``-th sample (and the last).

    The largest factor is kept whose linear interpolation reproduces every
    sample of each series within ``tolerance`` of its range, so a plot of
    the record cannot be told from one of the full signal.
    """
    series = {"a_mps2": np.asarray(k.a, float), "v_mps": np.asarray(k.v, float),
              "x_m": np.asarray(k.x, float)}
    t = np.asarray(k.t, float)
    n = t.size
    keep, q_used = np.arange(n), 1
    for q in _FACTORS:
        if n < 4 * q:
            continue
        idx = np.unique(np.append(np.arange(0, n, q), n - 1))
        ok = True
        for y in series.values():
            span = float(np.ptp(y)) or 1.0
            if np.max(np.abs(np.interp(t, t[idx], y[idx]) - y)) > tolerance * span:
                ok = False
                break
        if ok:
            keep, q_used = idx, q
            break
    out: dict[str, Any] = {"decimation": q_used, "t_s": t[keep].tolist()}
    out.update({name: y[keep].tolist() for name, y in series.items()})
    return out


def _quality(k: Kinematics, full, win) -> dict[str, Any] | None:
    """The fit in words: normalised RMS acceleration error over the window."""
    t = np.asarray(k.t, float)
    on = (t >= win[0] - 1e-12) & (t <= win[1] + 1e-12)
    a_test = np.asarray(k.a, float)[on]
    a_model = np.asarray(full.bodies[0].a, float)[on]
    peak = float(np.max(np.abs(a_test))) if a_test.size else 0.0
    if not (peak > 0) or not np.all(np.isfinite(a_model)):
        return None
    e = float(np.sqrt(np.mean((a_model - a_test) ** 2)) / peak)
    words = "good" if e < 0.10 else "fair" if e < 0.20 else "poor"
    return {"nrmse_accel": e, "words": words,
            "scale": "RMS of a_model - a_test over the calibration window divided by the "
                     "test's peak |a|: under 10 % good, 10 to 20 % fair, over 20 % poor"}


def _warnings(space: ParameterSpace, params: Mapping[str, float], status: int,
              termination: str) -> list[str]:
    """What a user should know about the search: parameters at a bound, a stopped search."""
    from .guards import bound_warnings

    out = bound_warnings(space, params)
    if status == 1:
        out.append(f"the optimizer stopped at its limit ({termination}) before its "
                   "convergence test passed: more generations or iterations may lower the cost")
    elif status == -1:
        out.append("the optimizer found no parameter set with a finite cost")
    return out
