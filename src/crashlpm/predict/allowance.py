"""The model-form allowance of a band: the error of the model's form, not of its parameters.

The ensemble (:mod:`crashlpm.calibrate.ensemble`) spans the parameter sets
the test(s) cannot tell from the best one: how well the tests fix the
parameters *of this model form*. It says nothing of the form itself: a
stiffening or softening the tests never reached, a rate law the model does
not have. A band that holds the truth needs an allowance for that error,
from what the fit can know (in the sense of a validation-derived
model-form uncertainty, ASME V&V 20):

- **the fit's own miss** of each test: ``|model - test|`` of every metric at
  the calibration point (``metrics_model`` against ``metrics_test``). A form
  that cannot follow the test at its own speed misses it elsewhere too, so
  the miss is carried unchanged to every row;
- **the test's own accuracy**: the truth is not the measured value either. A
  measured Cm is the double integral of an acceleration, and an error of the
  sensor's sensitivity of :data:`TEST_ACCURACY` (1 %) is that much of Cm (and
  of the ASI and the peaks); so ``TEST_ACCURACY |test|``. The largest of
  ``miss + TEST_ACCURACY |test|`` over the tests is carried;
- **a growth with the distance from what the tests showed**: how far the
  row lies from the nearest test, relative to it, both in the row's Cm
  against the model's Cm at the test and in ``v sqrt(m)`` (the crush of a
  linear spring, which grows so with speed and mass):

      ``d = min_i max(|Cm - Cm_i| / Cm_i, |v sqrt(m) / (v_i sqrt(m_i)) - 1|)``,

  times the model's coefficient (:data:`FORM_COEFFICIENTS`) and the row's
  own value of the metric. Zero at a test, growing the farther a
  prediction drives the structure beyond (or short of) the crush a test
  showed. The second term keeps a model whose Cm hardly changes with speed
  (a wrong form) from counting itself near its test.

The half-width of a row's metric ``q`` is

    ``a_q = max_i (miss_q,i + TEST_ACCURACY |test_q,i|) + kappa d |q|``

and its band is the ensemble's range widened by ``a_q`` on each side: it
holds the central value, and it widens monotonically with the miss, the
distance and the coefficient. The error of a form is the form's own: each
model's coefficient ``kappa`` is the smallest for which its one-test bands
(56 km/h) held the truth at 40 to 72 km/h on every reference of the
"choose" subset of crashlpm's validation family, checked on its hold-out
(``docs/validation.md``, "Bands that hold the truth"); a model not
validated there takes the largest of them (:data:`FORM_COEFFICIENT`).

A fit without a calibration record (a fit file written by hand: no
``metrics_test``) has no allowance: its band is the range over the members
it lists.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..metricspec import MK

__all__ = ["FORM_COEFFICIENT", "FORM_COEFFICIENTS", "TEST_ACCURACY", "CalibrationPoint",
           "form_coefficient", "calibration_points", "crush_distance", "allowance", "widen"]

#: growth of each model's form allowance per unit of relative distance from the nearest
#: test (chosen on the validation family's "choose" subset; docs/validation.md)
FORM_COEFFICIENTS = {"front-structure": 0.3, "kelvin-piecewise": 1.05,
                     "kelvin-piecewise:unloading=plastic": 0.75}
#: the coefficient of a model not validated on the family: the largest of them
FORM_COEFFICIENT = max(FORM_COEFFICIENTS.values())
#: relative accuracy of a test's measured metrics (the sensor's sensitivity)
TEST_ACCURACY = 0.01


@dataclass(frozen=True)
class CalibrationPoint:
    """One calibration test as the fit records it: the model's Cm and its miss of the test.

    Attributes
    ----------
    speed_kmh, mass_kg : float
    crush_m : float
        The model's Cm at the test (``metrics_model``), m.
    miss : dict
        ``|model - test|`` of every metric both give (SI).
    measured : dict
        ``|test|`` of those metrics (SI).
    """

    speed_kmh: float
    mass_kg: float
    crush_m: float
    miss: dict
    measured: dict

    def known(self, key: str) -> float:
        """``miss + TEST_ACCURACY |test|`` of ``key`` (NaN where the test has none)."""
        if key not in self.miss:
            return math.nan
        return self.miss[key] + TEST_ACCURACY * self.measured[key]


def _finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _point(speed_kmh, mass_kg, m_test: Mapping, m_model: Mapping) -> CalibrationPoint | None:
    cm = m_model.get(MK.max_crush_m)
    if not (_finite(cm) and cm > 0):
        return None
    keys = [k for k, v in m_test.items() if _finite(v) and _finite(m_model.get(k))]
    return CalibrationPoint(speed_kmh=float(speed_kmh), mass_kg=float(mass_kg),
                            crush_m=float(cm),
                            miss={k: abs(float(m_model[k]) - float(m_test[k])) for k in keys},
                            measured={k: abs(float(m_test[k])) for k in keys})


def calibration_points(fit) -> tuple[CalibrationPoint, ...]:
    """The tests a fit was calibrated on (none for a fit file without ``metrics_test``)."""
    data = fit.data
    tests = data.get("tests")
    out = []
    if isinstance(tests, Sequence) and tests:
        for t in tests:
            if isinstance(t, Mapping) and t.get("metrics_test") and t.get("metrics_model"):
                out.append(_point(t.get("speed_kmh", fit.speed_kmh),
                                  t.get("mass_kg", fit.mass_kg), t["metrics_test"],
                                  t["metrics_model"]))
    elif fit.metrics_test and fit.metrics_model:
        out.append(_point(fit.speed_kmh, fit.mass_kg, fit.metrics_test, fit.metrics_model))
    return tuple(p for p in out if p is not None)


def form_coefficient(model: str, options: Mapping[str, Any] | None = None) -> float:
    """The coefficient of a model by name and options (:data:`FORM_COEFFICIENTS`: the
    most specific entry whose options the model has, ``NAME:KEY=VALUE``, then ``NAME``;
    :data:`FORM_COEFFICIENT` for a model not validated)."""
    opts = {str(k): str(v).lower() for k, v in (options or {}).items()}
    best, best_n = None, -1
    for key, kappa in FORM_COEFFICIENTS.items():
        name, _, rest = key.partition(":")
        want = dict(item.split("=", 1) for item in rest.split(",") if item)
        if name == str(model) and all(opts.get(k) == v for k, v in want.items()) \
                and len(want) > best_n:
            best, best_n = kappa, len(want)
    return FORM_COEFFICIENT if best is None else best


def crush_distance(crush_m: float, points: Sequence[CalibrationPoint], *,
                   speed_kmh: float, mass_kg: float) -> float:
    """``min_i max(|Cm - Cm_i| / Cm_i, |v sqrt(m) / (v_i sqrt(m_i)) - 1|)`` over the tests
    (NaN without a Cm or a test)."""
    if not (_finite(crush_m) and points):
        return math.nan
    reach = float(speed_kmh) * math.sqrt(float(mass_kg))
    return min(max(abs(crush_m - p.crush_m) / p.crush_m,
                   abs(reach / (p.speed_kmh * math.sqrt(p.mass_kg)) - 1.0)) for p in points)


def allowance(metrics: Mapping[str, float], points: Sequence[CalibrationPoint], *,
              speed_kmh: float, mass_kg: float,
              coefficient: float = FORM_COEFFICIENT) -> dict[str, float]:
    """Half-width of the model-form allowance of every metric of one row (SI).

    ``max_i (miss_q,i + TEST_ACCURACY |test_q,i|) + coefficient d |q|`` (see
    the module); a metric the row has no finite value of, or a row without
    Cm, gets none (NaN).
    """
    if not (_finite(coefficient) and coefficient >= 0):
        raise ValueError(f"coefficient must be a finite number >= 0, got {coefficient!r}")
    d = crush_distance(metrics.get(MK.max_crush_m, math.nan), points, speed_kmh=speed_kmh,
                       mass_kg=mass_kg)
    out = {}
    for key, value in metrics.items():
        known = [p.known(key) for p in points if key in p.miss]
        if not (_finite(value) and math.isfinite(d)):
            out[key] = math.nan
            continue
        out[key] = (max(known) if known else 0.0) + coefficient * d * abs(float(value))
    return out


def widen(band: Mapping[str, tuple], half_width: Mapping[str, float]) -> dict[str, tuple]:
    """``band`` widened by ``half_width`` on both sides, key by key (as is where NaN)."""
    out = {}
    for key, (lo, hi) in band.items():
        a = half_width.get(key, math.nan)
        if lo is None or hi is None or not math.isfinite(a):
            out[key] = (lo, hi)
        else:
            out[key] = (float(lo) - a, float(hi) + a)
    return out
