"""``calibrate_pulses``: calibration of a model to conditioned signals.

Give it the test's kinematics (from contact, per body), a model and how to
search; it returns a :class:`~crashlpm.calibrate.result.Fit`. Most users
call :func:`crashlpm.calibrate` with a test instead, which reads and
conditions it and then calls this; this is for those who condition their
own signals.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import InputError
from ..signals.integrate import Kinematics
from .objectives import Objective
from .optimizers import run_optimizer  # noqa: F401  (multi.py calls it through here)
from .result import Fit, speed_in_mps
from .space import ParameterSpace

__all__ = ["calibrate_pulses", "is_usable", "DEFAULT_OPTIMIZER", "DEFAULT_OBJECTIVE",
           "DEFAULT_WINDOW", "pulse_record"]

from .defaults import DEFAULT_OBJECTIVE, DEFAULT_OPTIMIZER, DEFAULT_WINDOW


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


def calibrate_pulses(
    pulses: Kinematics | Sequence[Kinematics],
    model,
    *,
    mass_kg: float,
    speed_mps: float | None = None,
    speed_kmh: float | None = None,
    mass2_kg: float | None = None,
    speed2_mps: float | None = None,
    speed2_kmh: float | None = None,
    objective: str | Objective = DEFAULT_OBJECTIVE,
    weights: Mapping[str, float] | None = None,
    window: str | tuple[float, float] | None = None,
    optimizer: str = DEFAULT_OPTIMIZER,
    seed: int = 0,
    settings: Mapping[str, Any] | None = None,
    polish_settings: Mapping[str, Any] | None = None,
    bounds: Mapping[str, Sequence[float]] | None = None,
    fixed: Mapping[str, float] | None = None,
    free_line_ends: bool = False,
    scheme: str = "verlet",
    extrapolation: str = "linear",
    progress: Callable[[Any], None] | None = None,
    provenance: Mapping[str, Any] | None = None,
    static_crush_m: float | None = None,
    ensemble: bool | Mapping[str, Any] = True,
    warnings: Sequence[str] = (),
) -> Fit:
    """Calibrate ``model`` to a test's conditioned kinematics.

    Parameters
    ----------
    pulses : Kinematics or sequence of Kinematics
        The test's kinematics from contact (t[0] = 0), one per body the
        objective compares (the vehicle first; the occupant or the other
        vehicle second), on one uniform grid.
    model : crashlpm.models.Model
        The model (``crashlpm.models.get_model(name, **options)``).
    mass_kg : float
        Mass of the first body, kg.
    speed_mps, speed_kmh : float
        Its impact speed (one of them).
    mass2_kg, speed2_mps, speed2_kmh : float, optional
        Of the second body, for models with one.
    objective : {"sae-accel", "nsse", "mix"} or Objective
        See :mod:`crashlpm.calibrate.objectives`; ``weights`` for nsse/mix.
    window : str or (float, float), optional
        ``contact-tm`` (Munyazikwiye et al. 2018), ``contact-end``, ``contact-rebound`` or
        times in s from contact. Default :data:`DEFAULT_WINDOW`, or
        ``contact-end`` for a model with an unloading rule (within
        contact..tm its unloading parameter has no effect on the cost).
    optimizer : str
        ``ga``, ``de``, ``cmaes``, ``pso``, ``lsq``, ``slsqp``, ``ip`` or
        ``GLOBAL+LOCAL``; default :data:`DEFAULT_OPTIMIZER`.
    seed : int
        Reproducibility seed.
    settings, polish_settings : mapping, optional
        Optimizer settings (see ``crashlpm.calibrate.optimizers.DEFAULTS``).
    bounds : mapping, optional
        ``{name: (lower, upper)}``, SI, overriding the defaults derived from
        the test.
    fixed : mapping, optional
        ``{name: value}`` held constant.
    free_line_ends : bool
        Search the ends of the piecewise lines too, instead of fixing them at
        the test's Cm and v0 (Munyazikwiye et al. 2018).
    scheme, extrapolation : str
        Integration scheme and line-end rule of the model runs.
    progress : callable, optional
        Called with the problem's counters after every population.
    provenance : mapping, optional
        Where the test came from (kept in the result).
    static_crush_m : float, optional
        The test's measured static crush, m (EV5: the largest of the
        profile): the test's ``permanent_crush_m`` and, for a model with
        plastic unloading, a target of its permanent set.
    ensemble : bool or mapping
        Keep the parameter sets nearly as good as the best (default; a
        mapping gives :func:`crashlpm.calibrate.ensemble.build_ensemble`'s
        options, ``False`` none). Several tests:
        :func:`crashlpm.calibrate.multi.calibrate_tests`.
    warnings : sequence of str
        What the checks of the test's channels found
        (:mod:`crashlpm.calibrate.data_checks`): the fit's warnings begin with them.

    Returns
    -------
    Fit
        With the conditioned test pulse (``test_pulse``), so that a report
        needs nothing but the fit.
    """
    from .multi import TestPulses, calibrate_tests

    speed_mps = speed_in_mps(speed_kmh, speed_mps)
    if speed_mps is None:
        raise InputError("calibrate needs the impact speed: give speed_mps or speed_kmh")
    speed2_mps = speed_in_mps(speed2_kmh, speed2_mps, name="speed2")
    ks = [pulses] if isinstance(pulses, Kinematics) else list(pulses)
    test = TestPulses(pulses=tuple(ks), mass_kg=float(mass_kg), speed_mps=float(speed_mps),
                      mass2_kg=mass2_kg, speed2_mps=speed2_mps, static_crush_m=static_crush_m,
                      provenance=provenance, warnings=tuple(warnings))
    return calibrate_tests(
        [test], model, objective=objective, weights=weights, window=window,
        optimizer=optimizer, seed=seed, settings=settings, polish_settings=polish_settings,
        bounds=bounds, fixed=fixed, free_line_ends=free_line_ends, scheme=scheme,
        extrapolation=extrapolation, progress=progress, ensemble=ensemble)


def is_usable(fit) -> bool:
    """Whether a fit's result can be used: the one rule of ``crashlpm fit`` (exit 0
    or 1), a batch's fits (done or failed) and the API.

    A fit that converged is usable; so is one whose search stopped at its
    budget (``status`` 1) when its best set's run over the whole record has
    model metrics: its file says so (``"success": false``, ``"status": 1``)
    and its warnings say why. A fit with no finite cost or whose best run
    diverged (``status`` -1, no model metrics) is not.
    """
    get = fit.get if isinstance(fit, Mapping) else (lambda k: getattr(fit, k, None))
    if get("success"):
        return True
    return get("status") == 1 and bool(get("metrics_model"))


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
