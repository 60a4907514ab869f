"""Prediction for the two-body families: occupant, two-vehicle, and their second body."""

from __future__ import annotations

import math

import numpy as np
import pytest

from crashlpm.errors import InputError
from crashlpm.models import get_model
from crashlpm.predict import predict


def test_occupant_without_restraint_is_the_vehicle_alone():
    """rk = rc = 0: the occupant flies free and the vehicle is an undamped SDOF."""
    params = {"k": 7.0e5, "kn": 0.0, "c": 0.0, "cn": 0.0, "rk": 0.0, "rc": 0.0}
    fit = {"model": "occupant", "parameters": params, "mass_kg": 1500.0, "mass2_kg": 80.0,
           "speed_kmh": 56.0}
    p = predict(fit, speeds_kmh=[40.0, 56.0, 64.0], masses_kg=[1200.0, 1500.0])
    for j, r in enumerate(p.rows):
        assert r.mass2_kg == 80.0                       # the fit file's occupant
        v0 = r.speed_kmh / 3.6
        assert r.metrics["max_crush_m"] == pytest.approx(v0 * math.sqrt(r.mass_kg / 7.0e5),
                                                         rel=3e-6)
        occ = p.batch.result(j).bodies[1]
        assert np.max(np.abs(occ.v - v0)) <= 1e-12    # no force on the occupant
        # the occupant's pulse is zero: its metrics say it never stopped
        assert r.metrics2 is not None and math.isnan(r.metrics2["max_crush_m"])


def test_occupant_mass2_override_and_missing_mass2():
    model = get_model("occupant", variant="piecewise", breakpoints=1)
    fit = {"model": "occupant", "parameters": model.typical(), "mass_kg": 1500.0,
           "speed_kmh": 56.0}
    with pytest.raises(InputError, match="needs the second mass .*give mass2_kg"):
        predict(fit, speeds_kmh=[56.0])
    light = predict(fit, speeds_kmh=[56.0], mass2_kg=50.0).rows[0]
    heavy = predict(fit, speeds_kmh=[56.0], mass2_kg=110.0).rows[0]
    assert light.mass2_kg == 50.0 and heavy.mass2_kg == 110.0
    # the same restraint stops a heavier occupant over a longer travel
    assert heavy.metrics2["max_crush_m"] > light.metrics2["max_crush_m"] + 0.05
    # the fit records no occupant mass: nothing to differ from
    assert not any("second mass" in w for w in light.warnings + heavy.warnings)
    with pytest.raises(InputError, match="speed2_kmh does not apply"):
        predict(dict(fit, mass2_kg=80.0), speeds_kmh=[56.0], speed2_kmh=10.0)


def test_occupant_piecewise_rules_and_warnings_cover_the_restraint():
    model = get_model("occupant", variant="piecewise", breakpoints=1)
    params = model.typical()                     # both damping lines fall at their ends
    assert params["c3"] < params["c2"] and params["rc3"] < params["rc2"]
    fit = {"model": "occupant", "parameters": params, "mass_kg": 1500.0, "mass2_kg": 80.0,
           "speed_kmh": 56.0}
    lin = predict(fit, speeds_kmh=[80.0], extrapolation="linear", duration_s=0.3)
    flo = predict(fit, speeds_kmh=[80.0], extrapolation="linear-floor", duration_s=0.3)
    assert {(e.prefix, e.line) for e in flo.line_ends if e.falling} == {
        ("", "damping"), ("r", "damping")}
    # at 80 km/h both elements run beyond both their line ends
    for p in (lin, flo):
        assert p.rows[0].extrapolated == ("x2", "v2", "rx2", "rv2", "crush")
    # the seed's rule takes both falling damping lines below zero; linear-floor none
    guards = [w for w in lin.rows[0].warnings if w.startswith("guard:")]
    assert lin.rows[0].flags["unphysical"] and len(guards) == 2
    assert any("rc(v) of the restraint" in w for w in guards)
    assert not flo.rows[0].flags["unphysical"]
    assert not [w for w in flo.rows[0].warnings if w.startswith("guard:")]


def test_two_vehicle_piecewise_total_crush_grows_and_target_speed_defaults_from_fit():
    model = get_model("two-vehicle")
    fit = {"model": "two-vehicle", "parameters": model.typical(), "mass_kg": 1500.0,
           "mass2_kg": 1200.0, "speed_kmh": 50.0, "speed2_kmh": 20.0}
    p = predict(fit, speeds_kmh=[30.0, 40.0, 50.0, 60.0])
    crush = [r.model_crush_m for r in p.rows]
    assert np.all(np.diff(crush) > 0)
    for j, r in enumerate(p.rows):
        assert r.speed2_kmh == 20.0 and r.mass2_kg == 1200.0
        b, t = p.batch.result(j).bodies
        assert t.speed_mps == pytest.approx(20.0 / 3.6)
        mom = 1500.0 * b.v - 1200.0 * t.v
        assert np.ptp(mom) <= 1e-9 * abs(mom[0])
        assert r.metrics2 is not None                  # the target moves: its own pulse
        # each car's delta-V in proportion to the other's mass (momentum)
        assert 1500.0 * r.metrics["delta_v_mps"] == pytest.approx(
            1200.0 * (t.v[-1] - t.v[0]), rel=1e-9)
    parked = predict(fit, speeds_kmh=[50.0], speed2_kmh=0.0).rows[0]
    assert parked.speed2_kmh == 0.0 and parked.model_crush_m < p.rows[2].model_crush_m
    assert any("second body's speed 0 km/h differs" in w for w in parked.warnings)
