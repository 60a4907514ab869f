"""The fronts of fits: what a fit's barrier test says of a car's front.

A fit of a one-mass barrier model (``front-structure``, the Kelvin models)
has one element between the car and the barrier: its front. In a
collision that element meets the other car's front (see
:mod:`crashlpm.models.collision`), run under the rule a prediction of the
fit runs under (:data:`~crashlpm.calibrate.rules.DEFAULT_EXTRAPOLATION`).

body-engine fits are refused: its front structure and its engine block's
element both act on the rigid barrier, and in a collision the engine's
element would have to meet the other car's front through the crushed
front's own structure, a path no barrier test of the car measured. Fit
the car's body accelerometer with a one-mass model for a collision.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from ..calibrate.rules import DEFAULT_EXTRAPOLATION, engine_setup
from ..errors import InputError
from ..metricspec import MK
from ..models.collision import FRONT_MODELS, Front, front_of
from ..units import kmh_to_mps

__all__ = ["front_of_fit", "TestedFront", "tested_front"]


def front_of_fit(fit, *, extrapolation: str = DEFAULT_EXTRAPOLATION) -> Front:
    """The front (kernel rows) of one fit, under the prediction rule.

    Raises
    ------
    InputError
        naming the fit's file, for a model without one barrier front.
    """
    if fit.model not in FRONT_MODELS:
        why = (" (its engine block strikes the barrier through an element of its own that "
               "no barrier test measured against a moving front; fit the body's "
               "accelerometer with front-structure for a collision)"
               if fit.model == "body-engine" else "")
        raise InputError(f"{fit.source}: model {fit.model!r} is not a one-mass barrier model: "
                         f"collide takes fits of {', '.join(FRONT_MODELS)}{why}")
    model = fit.get_model()
    engine, params, rule = engine_setup(model, fit.parameters, extrapolation)
    return front_of(engine, engine.vector(params)[None, :], extrapolation=rule)


@dataclass(frozen=True)
class TestedFront:
    """What a fit's barrier test(s) showed of its front.

    Attributes
    ----------
    crush_m : float
        Largest crush any calibration test reached, as a prediction of the fit
        takes it (:func:`crashlpm.predict.envelope.tested_crush`: the model
        run again at each test, and the test's measured Cm where larger), m;
        NaN when the fit records no test.
    energy_j : tuple of float
        Each test's kinetic energy ``m v^2 / 2`` (all of it into the front
        at its largest crush, against a rigid barrier), J.
    speeds_kmh, masses_kg : tuple of float
    """

    crush_m: float
    energy_j: tuple[float, ...]
    speeds_kmh: tuple[float, ...]
    masses_kg: tuple[float, ...]


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def tested_front(fit) -> TestedFront:
    """:class:`TestedFront` of a fit, from its ``tests`` (several) or its own keys."""
    from ..predict.envelope import FRONT, tested_crush

    tests = fit.data.get("tests")
    rows = []
    if isinstance(tests, Sequence) and tests:
        for t in tests:
            if isinstance(t, dict):
                rows.append((t.get("speed_kmh", fit.speed_kmh), t.get("mass_kg", fit.mass_kg),
                             t.get("metrics_test") or {}, t.get("metrics_model") or {}))
    else:
        rows.append((fit.speed_kmh, fit.mass_kg, fit.metrics_test, fit.metrics_model))
    crush = []
    for _, _, mt, mm in rows:
        c = mt.get(MK.max_crush_m)
        c = c if _finite(c) else mm.get(MK.max_crush_m)
        if _finite(c):
            crush.append(float(c))
    speeds = tuple(float(r[0]) for r in rows)
    masses = tuple(float(r[1]) for r in rows)
    if crush:   # the prediction's own envelope (a hand-written fit: none)
        crush.append(tested_crush(fit).get(FRONT, math.nan))
        crush = [c for c in crush if math.isfinite(c)]
    return TestedFront(crush_m=max(crush) if crush else math.nan,
                       energy_j=tuple(0.5 * m * kmh_to_mps(v) ** 2 for v, m in zip(speeds, masses)),
                       speeds_kmh=speeds, masses_kg=masses)
