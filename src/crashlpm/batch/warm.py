"""The Dask worker plugin that warms a worker once, as it joins (imports dask.distributed).

Kept apart from :mod:`crashlpm.batch.executors` so that a batch run in this
process never imports dask.distributed.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin

from .executors import warm_up

__all__ = ["WarmUp"]


class WarmUp(WorkerPlugin):
    """:func:`~crashlpm.batch.executors.warm_up` of ``models`` on each worker."""

    name = "crashlpm-warm-up"

    def __init__(self, models: Sequence[dict[str, Any]]) -> None:
        self.models = [dict(m) for m in models]

    def setup(self, worker=None) -> None:
        warm_up(self.models)
