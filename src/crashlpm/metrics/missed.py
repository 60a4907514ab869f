"""Which metrics a model misses: a calibrated model against its test, metric by metric.

A fit that matches the acceleration it was calibrated on may still miss a
quantity a crash engineer reads off the test (the time the engine block
reaches its largest crush, a rebound, a permanent set). :func:`missed_metrics`
names every metric whose model value lies further from the test's than a
tolerance, so a summary can say so instead of staying silent.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ..metricspec import METRIC_KEYS, METRICS, MK

__all__ = ["MetricMiss", "missed_metrics", "MISS_FLOORS", "DEFAULT_MISS_KEYS"]

#: metrics compared by default: the spec's pulse metrics and the permanent crush
DEFAULT_MISS_KEYS = (*METRIC_KEYS, MK.permanent_crush_m)

#: the smallest difference that counts, by unit: a relative tolerance of a value
#: near zero (a rebound of 0.1 m/s, a PHD of 0.5 g) would count noise as a miss
MISS_FLOORS = {"m": 0.01, "s": 0.002, "m/s": 0.2, "km/h": 1.0, "g": 1.0, "-": 0.05,
               "N": 1.0e3, "J": 1.0e3}


@dataclass(frozen=True)
class MetricMiss:
    """One metric the model misses.

    Attributes
    ----------
    key : str
        The metric's key (:mod:`crashlpm.metricspec`).
    test, model : float
        The two values, in the key's unit.
    error : float
        ``|model - test| / |test|`` (inf for a test value of 0).
    tolerance : float
        The relative tolerance it was held to.
    """

    key: str
    test: float
    model: float
    error: float
    tolerance: float

    @property
    def text(self) -> str:
        """``"time of max crush tm: model 0.038 s, test 0.072 s (47 % off, tolerance
        10 %)"``."""
        spec = METRICS.get(self.key)
        name = self.key if spec is None else spec.label
        unit = "" if spec is None or spec.unit in ("", "-") else f" {spec.unit}"
        off = "infinitely" if math.isinf(self.error) else f"{100 * self.error:.0f} %"
        return (f"{name}: model {self.model:.4g}{unit}, test {self.test:.4g}{unit} "
                f"({off} off, tolerance {100 * self.tolerance:.0f} %)")

    def to_dict(self) -> dict:
        return {"key": self.key, "test": self.test, "model": self.model, "error": self.error,
                "tolerance": self.tolerance, "text": self.text}


def _number(v) -> float | None:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def missed_metrics(metrics_test: Mapping, metrics_model: Mapping,
                   tolerance: float | Mapping[str, float], *,
                   keys: Sequence[str] | None = None) -> list[MetricMiss]:
    """The metrics whose model value misses the test's by more than ``tolerance``.

    Parameters
    ----------
    metrics_test, metrics_model : mapping
        Metric key -> value (a fit file's ``metrics_test`` and
        ``metrics_model``, or ``metrics_test2``/``metrics_model2`` of a
        second body); keys either lacks, or holds no finite number, are left
        out.
    tolerance : float or mapping
        Relative tolerance (0.1: 10 %), one for every metric or ``{key:
        tolerance}`` (a key it lacks is not compared).
    keys : sequence of str, optional
        Metrics to compare (default :data:`DEFAULT_MISS_KEYS`).

    Returns
    -------
    list of MetricMiss
        In ``keys`` order. A metric is missed when ``|model - test|`` exceeds
        both ``tolerance * |test|`` and the floor of its unit
        (:data:`MISS_FLOORS`).

    Examples
    --------
    >>> m = missed_metrics({"time_of_max_crush_s": 0.072, "max_crush_m": 0.62},
    ...                    {"time_of_max_crush_s": 0.038, "max_crush_m": 0.61}, 0.10)
    >>> [x.key for x in m], round(m[0].error, 2)
    (['time_of_max_crush_s'], 0.47)
    """
    out = []
    for key in DEFAULT_MISS_KEYS if keys is None else keys:
        if isinstance(tolerance, Mapping):
            if key not in tolerance:
                continue
            tol = float(tolerance[key])
        else:
            tol = float(tolerance)
        if not (math.isfinite(tol) and tol >= 0):
            raise ValueError(f"tolerance of {key!r} must be a finite number >= 0, got {tol!r}")
        a, b = _number(metrics_test.get(key)), _number(metrics_model.get(key))
        if a is None or b is None:
            continue
        spec = METRICS.get(key)
        floor = MISS_FLOORS.get(spec.unit if spec is not None else "", 0.0)
        diff = abs(b - a)
        if diff > tol * abs(a) and diff > floor:
            err = diff / abs(a) if a != 0 else math.inf
            out.append(MetricMiss(key=key, test=a, model=b, error=err, tolerance=tol))
    return out
