"""``calibrate_pulses``: calibration of a model to conditioned signals.

Give it the test's kinematics (from contact, per body), a model and how to
search; it returns a :class:`~crashlpm.calibrate.result.Fit`. Most users
call :func:`crashlpm.calibrate` with a test instead, which reads and
conditions it and then calls this; this is for those who condition their
own signals.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from ..errors import InputError
from ..signals.integrate import Kinematics
from .multi import TestPulses, calibrate_tests
from .objectives import Objective
from .result import Fit, speed_in_mps

__all__ = ["calibrate_pulses", "is_usable", "DEFAULT_OPTIMIZER", "DEFAULT_OBJECTIVE",
           "DEFAULT_WINDOW", "pulse_record"]

from .defaults import DEFAULT_OBJECTIVE, DEFAULT_OPTIMIZER, DEFAULT_WINDOW
from .records import pulse_record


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
