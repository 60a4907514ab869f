"""Batches at scale (spec section 8): manifests, Dask workers, the SQLite catalog.

``crashlpm batch MANIFEST`` reads a TOML manifest (:mod:`.manifest`), runs
every fit, prediction and parameter-study chunk as a task on Dask workers
(:mod:`.runner`, :mod:`.tasks`) and records each result in the catalog
(:mod:`.catalog`); a second run resumes. ``crashlpm catalog`` lists and
exports what the catalog holds and draws a study's response surface
(:mod:`.study`). See ``docs/batch.md``.
"""

from __future__ import annotations

from typing import Any

__all__ = ["run_batch", "BatchSummary", "BatchInterrupted", "Catalog", "read_manifest",
           "parse_manifest", "Manifest", "Task", "study_points", "plot_surface"]

_LAZY = {
    "run_batch": "runner", "BatchSummary": "runner", "BatchInterrupted": "runner",
    "Catalog": "catalog", "read_manifest": "manifest", "parse_manifest": "manifest",
    "Manifest": "manifest", "Task": "manifest", "study_points": "study",
    "plot_surface": "study",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
