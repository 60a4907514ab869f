"""Shared fixtures: where the real NHTSA data live (if they do); one BLAS thread."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

# The fits factor small Jacobians (about 2000 x 15) many times, in the optimizer's
# polish and in the ensemble's profile refits; a multi-threaded BLAS spends more time
# starting and syncing threads than computing (on the 2-core CI machine, loaded, one
# such SVD took 57 ms with 2 threads and 4 ms with one). One thread for this process
# and, through the environment, for every command and Dask worker the tests start.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
try:
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1, user_api="blas")  # numpy may be loaded already
except ImportError:  # pragma: no cover - a dependency of crashlpm
    pass

REPO = Path(__file__).resolve().parents[1]
DATA = (REPO / ".." / "shared" / "data").resolve()
NHTSA = DATA / "nhtsa"


def need_data(name: str) -> Path:
    """Path of a real test folder, or skip the test with the reason."""
    path = NHTSA / name
    if not path.is_dir():
        pytest.skip(f"real crash data not present: {path} (needs ../shared/data beside the repo)")
    return path


@pytest.fixture
def v10146() -> Path:
    return need_data("v10146")


@pytest.fixture
def v07292() -> Path:
    return need_data("v07292")


@pytest.fixture
def quick_demo_fit(monkeypatch):
    """The demo's calibrations made cheap, the pipeline unchanged: three DE generations
    and no extra ensemble seed (the profile members stay, so the bands are there)."""
    import crashlpm.calibrate.session as session

    real = session.calibrate

    def quick(*a, **k):
        return real(*a, **dict(k, settings={"max_generations": 3}, ensemble={"seeds": 0}))

    monkeypatch.setattr(session, "calibrate", quick)
