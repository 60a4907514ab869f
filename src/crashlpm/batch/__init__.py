"""Batches at scale (spec section 8): manifests, Dask workers, the SQLite catalog.

``crashlpm batch MANIFEST`` reads a TOML manifest (:mod:`.manifest`), runs
every fit, prediction and parameter-study chunk as a task on Dask workers
(:mod:`.runner`, :mod:`.tasks`) and records each result in the catalog
(:mod:`.catalog`); a second run resumes. ``crashlpm catalog`` lists and
exports what the catalog holds and draws a study's response surface
(:mod:`.study`). See ``docs/batch.md``.
"""

from __future__ import annotations

from .._lazy import lazy_names

__all__ = ["run_batch", "BatchSummary", "BatchInterrupted", "Catalog", "read_manifest",
           "parse_manifest", "Manifest", "Task", "study_points", "plot_surface"]

_LAZY = {
    "run_batch": "runner", "BatchSummary": "runner", "BatchInterrupted": "runner",
    "Catalog": "catalog", "read_manifest": "manifest", "parse_manifest": "manifest",
    "Manifest": "manifest", "Task": "manifest", "study_points": "study",
    "plot_surface": "study",
}


__getattr__, __dir__ = lazy_names(__name__, _LAZY, globals())
