"""What a fit misses: the metrics the model reproduces worse than the fit's tolerance.

The tolerance is the fit's own quality scale (:func:`crashlpm.calibrate.fit`'s
``quality``: under 10 % of the test's peak is a good fit): a pulse metric of
the model further from the test's than 10 % of the test's value, and further
than the metric's resolution on a measured record (:data:`FLOORS`), is
*missed*. ``crashlpm fit`` names each missed metric in its summary and the fit
file's ``warnings`` say the same.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ..metricspec import FIT_SUMMARY_KEYS, metric

__all__ = ["MISS_TOLERANCE", "FLOORS", "missed_metrics"]

#: relative tolerance of a metric: the "good" limit of the fit's quality scale
MISS_TOLERANCE = 0.10
#: what a difference must exceed besides the relative tolerance, by unit: a metric's
#: resolution on a 10 kHz record filtered at CFC 60 (5 mm, 2 ms, 0.2 m/s, 1 g, 0.05 ASI)
_UNIT_FLOORS = {"m": 0.005, "s": 0.002, "m/s": 0.2, "g": 1.0, "-": 0.05}
#: the metrics checked (those of a fit's summary and the permanent set) -> their floor
FLOORS = {k: _UNIT_FLOORS[metric(k).unit] for k in (*FIT_SUMMARY_KEYS, "permanent_crush_m")}


def missed_metrics(test: Mapping[str, Any], model: Mapping[str, Any] | None, *,
                   tolerance: float = MISS_TOLERANCE) -> list[dict[str, float]]:
    """``[{"key", "test", "model", "difference", "allowed"}]``: each metric of
    :data:`FLOORS` that both have and the model misses by more than ``tolerance``
    of the test's value and more than the metric's floor."""
    out = []
    for key, floor in FLOORS.items():
        a, b = test.get(key), (model or {}).get(key)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in (a, b)):
            continue
        allowed = max(tolerance * abs(a), floor)
        if abs(b - a) > allowed:
            out.append({"key": key, "test": float(a), "model": float(b),
                        "difference": float(b - a), "allowed": float(allowed)})
    return out
