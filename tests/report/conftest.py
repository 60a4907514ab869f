"""Fit files the report tests draw: the golden fit of the embedded demo, and
hand-written ones whose predictions hold rows that are not predictions."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

GOLDEN_FIT = Path(__file__).resolve().parents[1] / "golden" / "demo_fit.json"

#: Munyazikwiye et al. 2018, Table 1, "LPM calibrated to FEM": under the linear rule its
#: damping line falls below zero above 60.5 km/h, so 64 and 72 km/h are clamped
FEM_TABLE1 = {"k1": 25718.0, "k2": 31444.0, "k3": 45476.0, "k4": 467830.0, "x1": 0.2448,
              "x2": 0.2923, "x3": 0.7180, "c1": 80827.0, "c2": 7775.0, "c3": 38812.0,
              "c4": 5703.0, "v1": 4.7855, "v2": 8.2880, "v3": 56.0 / 3.6}


@pytest.fixture(scope="session")
def demo_fit(tmp_path_factory):
    """The golden fit file (tests/golden/demo_fit.json: ``kelvin-piecewise`` fitted to the
    embedded demo's channel 1, kept equal to a fresh fit by tests/golden), copied."""
    path = tmp_path_factory.mktemp("fit") / "fit.json"
    shutil.copyfile(GOLDEN_FIT, path)
    return path


@pytest.fixture(scope="session")
def fem_fit(tmp_path_factory):
    path = tmp_path_factory.mktemp("fem") / "fem.json"
    path.write_text(json.dumps({
        "model": "kelvin-piecewise", "model_options": {"contact": "bilateral"},
        "parameters": FEM_TABLE1, "mass_kg": 1739.0, "speed_kmh": 56.0,
        "scheme": "euler-seed"}))
    return path


@pytest.fixture(scope="session")
def soft_fit(tmp_path_factory):
    """A soft spring: at 90 km/h the structure does not stop the car (diverged)."""
    path = tmp_path_factory.mktemp("soft") / "soft.json"
    path.write_text(json.dumps({"model": "kelvin-linear", "parameters": {"k": 5e4, "c": 2e3},
                                "mass_kg": 1500, "speed_kmh": 40}))
    return path


#: a two-test fit written by hand (the embedded demo at 56 and 64 km/h, kelvin-linear):
#: what ``crashlpm fit embedded:demo embedded:demo64`` records of its tests, without the
#: search; each test's Cm, test and model, tells the columns apart
TWO_TESTS = {
    "model": "kelvin-linear", "parameters": {"k": 1.3e6, "c": 1.0e4}, "mass_kg": 1500.0,
    "speed_kmh": 56.0,
    "calibrated_range": {"speed_kmh": [54.32, 65.92], "mass_kg": [1455.0, 1545.0]},
    "provenance": {"path": "embedded:demo", "channel": 1, "filter": "cfc60"},
    "metrics_test": {"max_crush_m": 0.6298}, "metrics_model": {"max_crush_m": 0.6312},
    "tests": [{"path": "embedded:demo", "channel": 1, "mass_kg": 1500.0, "speed_kmh": 56.0,
               "metrics_test": {"max_crush_m": 0.6298},
               "metrics_model": {"max_crush_m": 0.6312}},
              {"path": "embedded:demo64", "channel": 1, "mass_kg": 1500.0, "speed_kmh": 64.0,
               "metrics_test": {"max_crush_m": 0.7014},
               "metrics_model": {"max_crush_m": 0.7213}}],
    "ensemble": [{"origin": "best", "parameters": {"k": 1.3e6, "c": 1.0e4}},
                 {"parameters": {"k": 1.25e6, "c": 1.1e4}},
                 {"parameters": {"k": 1.36e6, "c": 0.9e4}}]}


@pytest.fixture(scope="session")
def two_test_fit(tmp_path_factory):
    path = tmp_path_factory.mktemp("two") / "two.json"
    path.write_text(json.dumps(TWO_TESTS))
    return path
