"""What a fit misses: the metrics the model reproduces worse than the fit's tolerance.

The tolerance is the fit's own quality scale (:func:`crashlpm.calibrate.fit`'s
``quality``: under 10 % of the test's peak is a good fit): a metric of a fit's
summary whose model value lies further from the test's than 10 % of the
test's value, and further than its unit's floor
(:data:`crashlpm.metrics.missed.MISS_FLOORS`), is *missed*; the comparison is
:func:`crashlpm.metrics.missed_metrics`. ``crashlpm fit`` names each missed
metric in its summary.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..metrics.missed import MISS_FLOORS
from ..metrics.missed import missed_metrics as _missed
from ..metricspec import FIT_SUMMARY_KEYS, MK, metric

__all__ = ["MISS_TOLERANCE", "SUMMARY_MISS_KEYS", "missed_metrics"]

#: relative tolerance of a metric: the "good" limit of the fit's quality scale
MISS_TOLERANCE = 0.10
#: the metrics a fit's summary holds against the test (and the permanent set)
SUMMARY_MISS_KEYS = (*FIT_SUMMARY_KEYS, MK.permanent_crush_m)


def missed_metrics(test: Mapping[str, Any], model: Mapping[str, Any] | None, *,
                   tolerance: float = MISS_TOLERANCE) -> list[dict[str, float]]:
    """``[{"key", "test", "model", "difference", "allowed"}]``: each metric of
    :data:`SUMMARY_MISS_KEYS` that both have and the model misses by more than
    ``tolerance`` of the test's value and more than its unit's floor."""
    out = []
    for m in _missed(test, model or {}, tolerance, keys=SUMMARY_MISS_KEYS):
        floor = MISS_FLOORS.get(metric(m.key).unit, 0.0)
        out.append({"key": m.key, "test": m.test, "model": m.model,
                    "difference": abs(m.model - m.test),
                    "allowed": max(tolerance * abs(m.test), floor)})
    return out
