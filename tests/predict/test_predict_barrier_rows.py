"""Prediction rows of a one-mass model carry its barrier force and permanent crush.

Linear spring k on mass m at speed v0 (no damping): the peak barrier force
is k Cm = v0 sqrt(m k), reached at (pi/2) sqrt(m/k); elastic, the structure
gives all its crush back; unloading along a line of r k from the largest
crush leaves the set Cm (1 - 1/r).
"""

from __future__ import annotations

import math

import pytest

import crashlpm

M, K = 1500.0, 1.0e6


def _rows(options: dict, extra: dict, speeds):
    fit = crashlpm.load_fit({"model": "kelvin-linear", "model_options": options,
                             "parameters": {"k": K, "c": 0.0, **extra},
                             "mass_kg": M, "speed_kmh": 56.0})
    return fit.predict(speeds_kmh=speeds, duration_s=0.3).to_dict()["rows"]


def test_peak_barrier_force_and_its_time_follow_the_closed_form():
    for r in _rows({}, {}, [40.0, 56.0, 72.0]):
        v0 = r["speed_kmh"] / 3.6
        assert r["peak_barrier_force_n"] == pytest.approx(v0 * math.sqrt(M * K), rel=1e-3)
        assert r["time_of_peak_barrier_force_s"] == pytest.approx(
            0.5 * math.pi * math.sqrt(M / K), abs=2e-4)


def test_permanent_crush_is_none_elastic_and_the_set_of_the_unloading_line_plastic():
    for r in _rows({}, {}, [56.0]):
        assert r["permanent_crush_m"] == pytest.approx(0.0, abs=2e-3)
    ratio = 4.0
    for r in _rows({"unloading": "plastic"}, {"ku_ratio": ratio}, [40.0, 56.0]):
        assert r["permanent_crush_m"] == pytest.approx(r["max_crush_m"] * (1 - 1 / ratio),
                                                       abs=2e-3)
