"""missed_metrics names what a model misses of its test, beyond a tolerance and a floor."""

from __future__ import annotations

import math

import pytest

from crashlpm.metrics import missed_metrics


def _run(k):
    """Metrics of an undamped spring at 56 km/h, 1500 kg: Cm = v0 sqrt(m/k), tm = pi/2
    sqrt(m/k)."""
    from crashlpm import Fit
    from crashlpm.analysis import run_metrics

    fit = Fit.from_dict({"model": "kelvin-linear", "parameters": {"k": k, "c": 0.0},
                         "mass_kg": 1500.0, "speed_kmh": 56.0})
    return run_metrics(fit.simulate(dt_s=1e-5))[0]


def test_a_stiffer_model_misses_crush_and_timing_by_the_closed_form_factor():
    test, model = _run(1.0e6), _run(4.0e6)        # sqrt(m/k) halves
    tm = math.pi / 2 * math.sqrt(1500 / 1.0e6)
    assert test["time_of_max_crush_s"] == pytest.approx(tm, rel=1e-3)
    miss = {m.key: m for m in missed_metrics(test, model, 0.10)}
    assert miss["time_of_max_crush_s"].error == pytest.approx(0.5, abs=2e-3)
    assert miss["max_crush_m"].error == pytest.approx(0.5, abs=2e-3)
    assert "peak_accel_g" in miss                  # k x_max doubles: 100 % off
    assert "time of max crush tm: model" in miss["time_of_max_crush_s"].text
    assert "(50 % off, tolerance 10 %)" in miss["time_of_max_crush_s"].text
    assert missed_metrics(test, _run(1.0e6), 0.01) == []   # the same run misses nothing


def test_a_difference_below_the_unit_floor_is_no_miss_and_unknowns_are_left_out():
    test = {"rebound_velocity_mps": -0.10, "time_of_max_crush_s": 0.070, "asi": None}
    model = {"rebound_velocity_mps": -0.25, "time_of_max_crush_s": 0.0705, "asi": 2.0}
    assert missed_metrics(test, model, 0.10) == []   # 0.15 m/s < 0.2 m/s; 0.5 ms < 2 ms


def test_a_tolerance_per_metric_compares_only_its_keys():
    test = {"max_crush_m": 0.60, "time_of_max_crush_s": 0.072}
    model = {"max_crush_m": 0.70, "time_of_max_crush_s": 0.038}
    assert [m.key for m in missed_metrics(test, model, {"time_of_max_crush_s": 0.2})] == \
        ["time_of_max_crush_s"]
    assert [m.key for m in missed_metrics(test, model, {"max_crush_m": 0.2})] == []
    with pytest.raises(ValueError, match="tolerance"):
        missed_metrics(test, model, -1.0)
