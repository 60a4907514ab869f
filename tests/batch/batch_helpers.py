"""Manifests for the batch tests: fits of the embedded test that take well under a second.

The batch tests are about the runner (catalog, resume, workers, signals), not about the
optimum: their fits run three DE generations (:data:`QUICK`)."""

from __future__ import annotations

import sqlite3
from pathlib import Path

#: the DE settings of every FAST fit (the same in a direct ``fit_test`` call)
QUICK = {"max_generations": 3}
FAST = ('path = "embedded:demo"\nchannel = 1\nmodel = "kelvin-linear"\noptimizer = "de"\n'
        'settings = { max_generations = 3 }\n')


def write_manifest(folder: Path, body: str, *, defaults: str = FAST, name="m.toml") -> Path:
    """A manifest in ``folder`` with ``[defaults]`` ``defaults`` and entries ``body``."""
    path = folder / name
    path.write_text(f"[defaults]\n{defaults}\n{body}", encoding="utf-8")
    return path


def fits(n: int, *, first_seed: int = 0, extra: str = "") -> str:
    """``n`` [[fit]] entries fit-000, fit-001, ... with seeds first_seed, ..."""
    return "".join(f'[[fit]]\nname = "fit-{i:03d}"\nseed = {first_seed + i}\n{extra}\n'
                   for i in range(n))


def rows(catalog: Path, table: str = "fits") -> list[dict]:
    """Every row of a catalog table, read directly with sqlite3."""
    db = sqlite3.connect(catalog)
    db.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in db.execute(f"SELECT * FROM {table} ORDER BY name")]
    finally:
        db.close()
