"""Shared fixtures: where the real NHTSA data live (if they do); a quick demo calibration."""

from __future__ import annotations

from pathlib import Path

import pytest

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
    from crashlpm.calibrate import front

    real = front.calibrate

    def quick(*a, **k):
        return real(*a, **dict(k, settings={"max_generations": 3}, ensemble={"seeds": 0}))

    monkeypatch.setattr(front, "calibrate", quick)
