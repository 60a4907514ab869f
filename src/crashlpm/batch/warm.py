"""The Dask worker plugin that warms a worker once, as it joins (imports dask.distributed).

Kept apart from :mod:`crashlpm.batch.executors` so that a batch run in this
process never imports dask.distributed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin

__all__ = ["WarmUp"]


class WarmUp(WorkerPlugin):
    """``warm_up(models)`` on each worker as it joins
    (:func:`crashlpm.batch.executors.warm_up`, which the executor hands over)."""

    name = "crashlpm-warm-up"

    def __init__(self, models: Sequence[dict[str, Any]],
                 warm_up: Callable[[Sequence[dict[str, Any]]], Any]) -> None:
        self.models = [dict(m) for m in models]
        self.warm_up = warm_up

    def setup(self, worker=None) -> None:
        self.warm_up(self.models)
