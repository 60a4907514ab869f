"""The model-form allowance of a prediction band (crashlpm.predict.allowance)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import crashlpm
from crashlpm.calibrate.multi import TestPulses as Pulses
from crashlpm.calibrate.multi import calibrate_tests
from crashlpm.models import get_model
from crashlpm.predict.allowance import (
    FORM_COEFFICIENT,
    FORM_COEFFICIENTS,
    TEST_ACCURACY,
    allowance,
    calibration_points,
    crush_distance,
    form_coefficient,
)
from crashlpm.predict.result import METRIC_KEYS
from crashlpm.signals.integrate import Kinematics

M = 1500.0
V56 = 56.0 / 3.6
CM56 = V56 * math.sqrt(M / 1.0e6)  # undamped spring: v0 sqrt(m / k)


def _fit(test_cm, ks=(0.9e6, 1.1e6), **more):
    """kelvin-linear without damping, calibrated (by hand) on a 56 km/h test of Cm test_cm."""
    return crashlpm.load_fit({
        "model": "kelvin-linear", "parameters": {"k": 1.0e6, "c": 0.0}, "mass_kg": M,
        "speed_kmh": 56.0,
        "metrics_model": {"max_crush_m": CM56, "time_of_max_crush_s": 0.5 * math.pi * math.sqrt(
            M / 1.0e6)},
        "metrics_test": {"max_crush_m": test_cm, "time_of_max_crush_s": 0.060},
        "ensemble": [{"parameters": {"k": k, "c": 0.0}, "cost": 1.0, "origin": "hand"}
                     for k in ks], **more})


def test_every_band_holds_the_central_value_and_the_ensembles_range():
    p = _fit(0.62).predict(speeds_kmh=[30.0, 40.0, 56.0, 72.0, 90.0])
    for r in p.rows:
        assert set(r.band) == set(METRIC_KEYS) == set(r.band_ensemble)
        for key, (lo, hi) in r.band.items():
            c = r.metrics[key]
            if lo is None or not math.isfinite(c):
                continue
            elo, ehi = r.band_ensemble[key]
            assert lo <= elo <= c <= ehi <= hi, key
            a = r.band_allowance[key]
            # the allowance alone inside the tested crush; beyond it the band may be wider
            # (the continuations beyond the tested crush), and never outside the domain
            if r.envelope == "inside" and key not in r.band_clipped:
                assert lo == pytest.approx(elo - a) and hi == pytest.approx(ehi + a)
            elif key not in r.band_clipped:
                assert lo <= elo - a + 1e-12 and hi >= ehi + a - 1e-12


def test_allowance_at_the_test_is_the_fits_miss_plus_the_tests_accuracy():
    p = _fit(0.62).predict(speeds_kmh=[56.0])
    want = abs(CM56 - 0.62) + TEST_ACCURACY * 0.62
    assert p.rows[0].band_allowance["max_crush_m"] == pytest.approx(want, rel=1e-3)


def test_allowance_widens_monotonically_with_the_distance_from_the_test():
    speeds = [56.0, 60.0, 64.0, 72.0, 80.0]
    p = _fit(0.62).predict(speeds_kmh=speeds)
    a = [r.band_allowance["max_crush_m"] for r in p.rows]
    assert all(x < y for x, y in itertools.pairwise(a))
    low = _fit(0.62).predict(speeds_kmh=[50.0, 44.0, 40.0, 30.0])
    a = [r.band_allowance["max_crush_m"] for r in low.rows]
    assert all(x < y for x, y in itertools.pairwise(a))


def test_allowance_grows_with_the_miss_and_with_the_coefficient():
    pts = calibration_points(_fit(0.62))
    far = calibration_points(_fit(0.70))
    row = {"max_crush_m": 0.78, "asi": 2.0}
    a = allowance(row, pts, speed_kmh=72.0, mass_kg=M, coefficient=0.2)
    assert allowance(row, far, speed_kmh=72.0, mass_kg=M, coefficient=0.2)["max_crush_m"] > \
        a["max_crush_m"]
    assert allowance(row, pts, speed_kmh=72.0, mass_kg=M, coefficient=0.4)["max_crush_m"] > \
        a["max_crush_m"]
    # a metric the test did not measure: the distance term alone
    d = crush_distance(0.78, pts, speed_kmh=72.0, mass_kg=M)
    assert a["asi"] == pytest.approx(0.2 * d * 2.0)
    with pytest.raises(ValueError, match="coefficient"):
        allowance(row, pts, speed_kmh=72.0, mass_kg=M, coefficient=-1.0)


def test_distance_counts_the_speed_and_mass_even_where_the_crush_hardly_changes():
    (pt,) = calibration_points(_fit(0.62))
    assert crush_distance(CM56, [pt], speed_kmh=56.0, mass_kg=M) == pytest.approx(0.0)
    # a prediction whose Cm did not move at 40 km/h is still 16/56 away
    assert crush_distance(CM56, [pt], speed_kmh=40.0, mass_kg=M) == pytest.approx(16 / 56)
    # the same speed at four times the mass: v sqrt(m) doubles
    assert crush_distance(CM56, [pt], speed_kmh=56.0, mass_kg=4 * M) == pytest.approx(1.0)
    assert math.isnan(crush_distance(math.nan, [pt], speed_kmh=40.0, mass_kg=M))


def test_a_models_coefficient_is_its_own_and_unvalidated_models_take_the_largest():
    assert form_coefficient("front-structure") == FORM_COEFFICIENTS["front-structure"]
    assert form_coefficient("front-structure", {"segments": 12}) == \
        FORM_COEFFICIENTS["front-structure"]
    assert form_coefficient("kelvin-piecewise", {"unloading": "elastic"}) == \
        FORM_COEFFICIENTS["kelvin-piecewise"]
    assert form_coefficient("kelvin-piecewise", {"unloading": "plastic"}) == \
        FORM_COEFFICIENTS["kelvin-piecewise:unloading=plastic"]
    assert form_coefficient("kelvin-linear") == FORM_COEFFICIENT == max(
        FORM_COEFFICIENTS.values())


def test_json_keeps_band_and_adds_the_ensemble_range_and_the_allowance():
    row = _fit(0.62).predict(speeds_kmh=[48.0]).to_dict()["rows"][0]
    assert set(row["band"]) == set(METRIC_KEYS)
    lo, hi = row["band"]["max_crush_m"]
    elo, ehi = row["band_ensemble"]["max_crush_m"]
    a = row["band_allowance"]["max_crush_m"]
    assert a > 0 and lo == pytest.approx(elo - a) and hi == pytest.approx(ehi + a)


def test_a_hand_written_ensemble_without_a_test_keeps_its_own_range():
    fit = crashlpm.load_fit({
        "model": "kelvin-linear", "parameters": {"k": 1.0e6, "c": 0.0}, "mass_kg": M,
        "speed_kmh": 56.0,
        "ensemble": [{"parameters": {"k": 0.9e6, "c": 0.0}, "cost": 1.0, "origin": "hand"}]})
    r = fit.predict(speeds_kmh=[48.0]).rows[0]
    assert r.band == r.band_ensemble and r.band_allowance is None
    assert "band_allowance" not in fit.predict(speeds_kmh=[48.0]).to_dict()["rows"][0]


def test_a_fit_whose_ensemble_is_its_best_alone_still_has_the_allowance():
    fit = _fit(0.62, ks=()).replace(ensemble=[{"parameters": {"k": 1.0e6, "c": 0.0},
                                               "cost": 1.0, "origin": "best"}])
    r = fit.predict(speeds_kmh=[72.0]).rows[0]
    c = r.metrics["max_crush_m"]
    assert r.band_ensemble["max_crush_m"] == (c, c)
    lo, hi = r.band["max_crush_m"]
    assert lo < c < hi


def test_band_of_a_synthetic_stiffening_structure_holds_its_truth_at_other_speeds():
    """A linear spring fitted to a cubic one at 56 km/h: the form cannot follow the
    stiffening, and its band, widened by the allowance, holds the cubic spring's Cm."""
    truth_model, fitted = get_model("kelvin-cubic"), get_model("kelvin-linear")
    truth = {"k": 3.0e5, "kn": 4.0e6, "c": 4.0e3, "cn": 0.0}
    t = np.arange(2001) * 1.0e-4

    def run(v_kmh):
        return truth_model.simulate(truth, time=t, mass_kg=M, speed_mps=v_kmh / 3.6)

    r = run(56.0)
    test = Pulses(pulses=(Kinematics(t=t, a=r.a, v=r.v, x=r.x),), mass_kg=M,
                      speed_mps=56.0 / 3.6)
    fit = calibrate_tests([test], fitted, seed=0)
    speeds = [40.0, 48.0, 64.0, 72.0]
    p = fit.predict(speeds_kmh=speeds)
    outside = 0
    for v, row in zip(speeds, p.rows):
        want = float(np.max(run(v).x))
        lo, hi = row.band["max_crush_m"]
        assert lo <= want <= hi, (v, lo, want, hi)
        elo, ehi = row.band_ensemble["max_crush_m"]
        outside += not (elo <= want <= ehi)
    # the form's error is real: the ensemble's range alone misses the truth there
    assert outside >= 2
    assert abs(p.rows[0].metrics["max_crush_m"] - float(np.max(run(40.0).x))) > 0.01
