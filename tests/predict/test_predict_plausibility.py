"""The plausibility rule of a prediction row: a passive structure never gives back
more than it took, nor deforms far faster than the bodies close."""

from __future__ import annotations

import math

import pytest

from crashlpm.predict import predict
from crashlpm.predict.guards import ELEMENT_SPEED_FACTOR, plausibility_warnings
from crashlpm.predict.table import row_marks

V40 = 40 / 3.6


def test_a_rebound_faster_than_the_closing_speed_is_implausible():
    found = plausibility_warnings({"rebound_velocity_mps": -12.0, "restitution": 1.08}, V40)
    kinds = [f.kind for f in found]
    assert kinds == ["plausibility:rebound", "plausibility:restitution"]
    assert found[0].text == ("implausible: rebound 12 m/s is faster than the closing speed "
                             "11.11 m/s")
    assert found[0].value == 12.0 and "1.08 > 1" in found[1].text


def test_element_rates_far_beyond_the_closing_speed_are_implausible():
    found = plausibility_warnings({"rebound_velocity_mps": 4.0, "restitution": 0.36}, V40,
                                  {"b": 783.0, "t": 5.6})
    assert [f.kind for f in found] == ["plausibility:rate:b"]
    assert "783 m/s" in found[0].text and f"{ELEMENT_SPEED_FACTOR:g} x" in found[0].text
    # at the limit, and a physical rebound: nothing
    ok = {"b": ELEMENT_SPEED_FACTOR * V40 * (1 - 1e-9)}
    assert plausibility_warnings({"rebound_velocity_mps": -V40, "restitution": 1.0}, V40,
                                 ok) == []
    assert plausibility_warnings({"rebound_velocity_mps": math.nan}, V40) == []


def test_a_physical_sweep_is_plausible_and_a_row_flagged_otherwise_is_marked():
    fit = {"model": "kelvin-linear", "parameters": {"k": 8e5, "c": 2e4}, "mass_kg": 1500.0,
           "speed_kmh": 56.0}
    p = predict(fit, speeds_kmh=[40.0, 56.0, 72.0])
    for r in p.rows:
        assert not r.flags["implausible"]
        assert 0 < r.metrics["restitution"] < 1
        assert not any(w.startswith("implausible") for w in r.warnings)
    row = p.rows[0]
    import dataclasses

    bad = dataclasses.replace(row, flags={**row.flags, "implausible": True})
    assert "implausible" in row_marks(bad).split()


@pytest.mark.parametrize("v2_kmh", [0.0, 20.0])
def test_the_closing_speed_of_two_vehicles_adds_the_targets_speed(v2_kmh, monkeypatch):
    from crashlpm.predict import sweep

    seen = []
    real = sweep.plausibility_warnings

    def spy(metrics, closing_mps, rates=None):
        seen.append((closing_mps, dict(rates or {})))
        return real(metrics, closing_mps, rates)

    monkeypatch.setattr(sweep, "plausibility_warnings", spy)
    fit = {"model": "two-vehicle", "model_options": {"variant": "linear"},
           "parameters": {"bk": 8e5, "bc": 4e4, "tk": 6e5, "tc": 5e3}, "mass_kg": 1735.0,
           "mass2_kg": 1730.0, "speed_kmh": 60.0, "speed2_kmh": 0.0}
    r = predict(fit, speeds_kmh=[40.0], speed2_kmh=v2_kmh, band=False).rows[0]
    assert len(seen) == 1 and seen[0][0] == pytest.approx((40.0 + v2_kmh) / 3.6, rel=1e-12)
    assert set(seen[0][1]) == {"b", "t"}   # each element's own rate is checked
    assert not r.flags["implausible"] and not r.flags["diverged"]
    assert abs(r.metrics["rebound_velocity_mps"]) <= (40.0 + v2_kmh) / 3.6
