"""Several tests, one model; the ensemble's threshold rule; the band of a prediction."""

from __future__ import annotations

import math

import numpy as np
import pytest

import crashlpm
from crashlpm.calibrate.ensemble import effective_samples, threshold
from crashlpm.calibrate.multi import MultiProblem, calibrate_tests
from crashlpm.calibrate.multi import TestPulses as Pulses
from crashlpm.calibrate.objectives import Objective
from crashlpm.calibrate.problem import Problem
from crashlpm.calibrate.space import ParameterSpace
from crashlpm.io.embedded import demo_truth
from crashlpm.models import get_model
from crashlpm.models.base import Reference
from crashlpm.signals.integrate import Kinematics

M = 1500.0
T = np.arange(1501) * 1.0e-4
LIN = {"k": 4.0e5, "c": 1.0e4}


def _pulse(model, params, v_kmh, mass=M):
    r = model.simulate(params, time=T, mass_kg=mass, speed_mps=v_kmh / 3.6)
    return Pulses(pulses=(Kinematics(t=T, a=r.a, v=r.v, x=r.x),), mass_kg=mass,
                  speed_mps=v_kmh / 3.6)


def test_threshold_is_the_likelihood_ratio_rule_for_one_quantity():
    assert threshold(2.0, 14.0) == pytest.approx(2.0 * math.exp(3.841458820694124 / 14.0))
    assert threshold(2.0, 1e9) == pytest.approx(2.0)
    # CFC 60: -3 dB at 100 Hz, N_eff = 2 B T; unfiltered: the samples of the window
    assert effective_samples((0.0, 0.07), 1e-4, "cfc60") == pytest.approx(14.0)
    assert effective_samples((0.0, 0.07), 1e-4, None) == pytest.approx(700.0)


def test_summed_problem_costs_the_sum_of_each_tests_problem():
    model = get_model("kelvin-linear")
    tests = [_pulse(model, LIN, 40.0), _pulse(model, LIN, 64.0, mass=1300.0)]
    space = ParameterSpace(model.specs, bounds={"k": (1e4, 1e7), "c": (10.0, 1e5)})
    obj = Objective("nsse")
    probs = []
    for t in tests:
        k = t.pulses[0]
        ref = Reference.from_arrays(T, a=k.a[None], v=k.v[None], x=k.x[None], window=(0, 0.1))
        probs.append(Problem(model, ref, space, obj, {"mass_kg": t.mass_kg,
                                                      "speed_mps": t.speed_mps}))
    multi = MultiProblem(probs, [1.0, 2.5])
    Z = np.random.default_rng(0).random((7, 2))
    want = probs[0].cost(Z) + 2.5 * probs[1].cost(Z)
    assert np.allclose(multi.cost(Z), want, rtol=1e-12)
    R = multi.residuals(Z[:2])
    assert np.allclose((R ** 2).sum(axis=1), want[:2], rtol=1e-8)


def test_two_tests_recover_the_parameters_of_both_speeds_and_span_the_range():
    model = get_model("kelvin-linear")
    tests = [_pulse(model, LIN, 40.0), _pulse(model, LIN, 64.0)]
    fit = calibrate_tests(tests, model, objective="nsse", optimizer="de+lsq", seed=0,
                          settings={"max_generations": 60}, ensemble=False)
    assert fit.parameters["k"] == pytest.approx(LIN["k"], rel=1e-3)
    assert fit.parameters["c"] == pytest.approx(LIN["c"], rel=1e-3)
    assert [t["speed_kmh"] for t in fit.data["tests"]] == pytest.approx([40.0, 64.0])
    assert fit.speed_kmh == pytest.approx(40.0)  # the top-level keys are the first test's
    lo, hi = fit.calibrated_range["speed_kmh"]
    assert lo < 40.0 and hi > 64.0
    for t in fit.data["tests"]:
        assert set(t) >= {"path", "channel", "mass_kg", "speed_kmh", "metrics_test",
                          "metrics_model", "cost", "iso18571"}
        assert t["metrics_model"]["max_crush_m"] == pytest.approx(
            t["metrics_test"]["max_crush_m"], rel=1e-3)


def test_per_test_options_must_have_one_value_per_test():
    from crashlpm.errors import InputError

    with pytest.raises(InputError, match="2 values for 3 tests"):
        crashlpm.calibrate(["embedded:demo"] * 3, "kelvin-linear", channel=1,
                           speed_kmh=[56, 64])


def _hand_fit(ks):
    """kelvin-linear without damping; the ensemble's Cm is v0 sqrt(m / k)."""
    return crashlpm.load_fit({
        "model": "kelvin-linear", "parameters": {"k": 1.0e6, "c": 0.0}, "mass_kg": M,
        "speed_kmh": 56.0,
        "ensemble": [{"parameters": {"k": k, "c": 0.0}, "cost": 1.0, "origin": "hand"}
                     for k in ks]})


def test_band_is_the_closed_form_range_over_the_ensemble_and_orders_low_central_high():
    fit = _hand_fit([0.8e6, 1.3e6])
    p = fit.predict(speeds_kmh=[40.0, 56.0, 72.0])
    assert p.ensemble_size == 2
    for r in p.rows:
        v0 = r.speed_kmh / 3.6
        lo, hi = r.band_ensemble["max_crush_m"]
        assert lo == pytest.approx(v0 * math.sqrt(M / 1.3e6), rel=2e-5)
        assert hi == pytest.approx(v0 * math.sqrt(M / 0.8e6), rel=2e-5)
        # the band is that range, and beyond the tested crush also the continuations there
        blo, bhi = r.band["max_crush_m"]
        assert (blo, bhi) == (lo, hi) if r.envelope == "inside" else blo <= lo <= hi <= bhi
        for key, (lo, hi) in r.band.items():
            c = r.metrics[key]
            if lo is not None and math.isfinite(c):
                assert lo <= c + 1e-12 and c <= hi + 1e-12, key
    d = p.to_dict()
    assert set(d["rows"][0]["band"]) >= {"max_crush_m", "time_of_max_crush_s", "asi",
                                         "peak_accel_g", "rebound_velocity_mps"}


def test_a_band_of_cm_wider_than_5_cm_is_a_warning_naming_a_second_test():
    wide = _hand_fit([0.8e6, 1.3e6]).predict(speeds_kmh=[40.0, 72.0])
    assert any("band of Cm is wider than 5 cm" in w and "second test" in w
               for w in wide.warnings)
    narrow = _hand_fit([0.99e6, 1.01e6]).predict(speeds_kmh=[40.0, 48.0])
    assert not any("band of Cm" in w for w in narrow.warnings)
    assert narrow.to_dict()["rows"][0]["band"]["max_crush_m"][1] > 0


def test_a_fit_without_an_ensemble_has_no_band():
    fit = crashlpm.load_fit({"model": "kelvin-linear", "parameters": {"k": 1.0e6, "c": 0.0},
                             "mass_kg": M, "speed_kmh": 56.0})
    p = fit.predict(speeds_kmh=[56.0])
    assert p.rows[0].band is None and "band" not in p.to_dict()["rows"][0]


def test_one_test_band_covers_the_generating_models_truth_at_40_and_72_kmh():
    """The demo test is made by a richer model (an engine mass, a rate term, plastic
    unloading); a one-test fit's band, the ensemble widened by the model-form allowance,
    holds that model's own Cm at the far speeds."""
    fit = crashlpm.calibrate("embedded:demo", "kelvin-piecewise", channel=1,
                             settings={"max_generations": 60})
    rule = fit.data["ensemble_rule"]
    assert all(m["cost"] <= rule["threshold"] * (1 + 1e-12) for m in fit.ensemble)
    assert fit.ensemble and fit.ensemble[0]["origin"] == "best"
    truth = {r["speed_kmh"]: r["max_crush_m"] for r in demo_truth()["rows"]}
    p = fit.predict(speeds_kmh=[40.0, 72.0])
    for r in p.rows:
        lo, hi = r.band["max_crush_m"]
        assert lo <= truth[r.speed_kmh] <= hi, (r.speed_kmh, lo, truth[r.speed_kmh], hi)
