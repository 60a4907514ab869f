"""Bands from the model forms the tests cannot tell apart (crashlpm.calibrate.forms and
the members of crashlpm.predict.band)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import crashlpm
from crashlpm.calibrate.forms import form_alternatives, likelihood_weight
from crashlpm.calibrate.multi import TestPulses as Pulses
from crashlpm.calibrate.multi import calibrate_tests
from crashlpm.models import get_model
from crashlpm.predict.band import MEMBER_WEIGHT_MIN, BandRule
from crashlpm.signals.integrate import Kinematics

M = 1500.0
T = np.arange(3001) * 1.0e-4
#: a viscous front: the form the tests must find among the others
TRUTH = get_model("front-structure", rate="viscous", unloading_curve="line")
P = TRUTH.typical()


def _test(v_kmh: float, seed: int) -> Pulses:
    r = TRUTH.simulate(P, time=T, mass_kg=M, speed_mps=v_kmh / 3.6)
    a = r.a + np.random.default_rng(seed).normal(0.0, 3.0, T.size)
    return Pulses(pulses=(Kinematics(t=T, a=a, v=r.v, x=r.x),), mass_kg=M,
                  speed_mps=v_kmh / 3.6, provenance={"filter": "cfc60"})


def _truth_cm(v_kmh: float) -> float:
    return float(TRUTH.simulate(P, time=T, mass_kg=M, speed_mps=v_kmh / 3.6).max_crush_m)


def test_likelihood_weight_is_the_ratio_of_gaussian_likelihoods():
    assert likelihood_weight(2.0, 2.0, 60.0) == 1.0
    assert likelihood_weight(2.2, 2.0, 60.0) == pytest.approx((2.0 / 2.2) ** 30.0)
    assert likelihood_weight(math.inf, 2.0, 60.0) == 0.0
    # the band's cut is the ensemble's threshold: N ln(c / best) = chi2_{1,0.95}
    c = 2.0 * math.exp(3.841458820694124 / 60.0)
    assert likelihood_weight(c, 2.0, 60.0) == pytest.approx(MEMBER_WEIGHT_MIN)


def test_front_structures_other_forms_are_every_rate_law_and_unloading_curve_once():
    one = form_alternatives(get_model("front-structure", unloading_curve="bilinear"))
    rates = {f["rate"] for f in one if f.get("unloading_curve") == "bilinear"}
    assert rates == {None, "viscous", "cowper-symonds+viscous"}
    assert {"rate": "cowper-symonds", "unloading_curve": "line"}.items() <= \
        next(f for f in one if f.get("unloading_curve") == "line").items()
    assert len(one) == 4
    assert form_alternatives(get_model("kelvin-linear")) == []


def test_a_member_of_another_form_runs_as_its_own_model_and_a_ruled_out_one_is_left_out():
    own = get_model("front-structure", rate=None).typical()
    fit = {"model": "front-structure", "model_options": {"rate": None},
           "parameters": own, "mass_kg": M, "speed_kmh": 56.0}
    soft = dict(own, c=2.0e4)
    member = {"parameters": soft, "cost": 1.0, "origin": "form rate=viscous",
              "model_options": {"rate": "viscous"}}
    alone = crashlpm.load_fit(fit).predict(speeds_kmh=[40.0]).rows[0]
    assert alone.band is None
    row = crashlpm.load_fit(dict(fit, ensemble=[dict(member, weight=1.0)])).predict(
        speeds_kmh=[40.0]).rows[0]
    viscous = get_model("front-structure", rate="viscous").simulate(
        soft, mass_kg=M, speed_mps=40 / 3.6, dt=1e-4, duration=0.2)
    lo, hi = row.band_ensemble["max_crush_m"]
    assert lo == pytest.approx(float(viscous.max_crush_m), abs=1e-4)   # the member's own form
    assert hi == pytest.approx(row.metrics["max_crush_m"])
    out = crashlpm.load_fit(dict(fit, ensemble=[dict(member, weight=0.5 * MEMBER_WEIGHT_MIN)]))
    r = out.predict(speeds_kmh=[40.0]).rows[0]
    assert r.band_ensemble["max_crush_m"][0] == pytest.approx(r.metrics["max_crush_m"])
    # a rule without the other forms leaves them out too
    from crashlpm.predict import predict
    from crashlpm.predict.band import with_band
    from crashlpm.predict.sweep import run_members

    fi = crashlpm.load_fit(dict(fit, ensemble=[dict(member, weight=1.0)]))
    base = predict(fi, speeds_kmh=[40.0], band=False)
    opts = {"duration_s": base.duration_s, "dt_s": base.dt_s}
    rule = BandRule(forms=False)
    runs = run_members(base, fi, [(M, 40.0)], opts, rule=rule)
    no_forms = with_band(base, fi, [(M, 40.0)], opts, rule=rule, runs=runs).rows[0]
    assert no_forms.band_ensemble["max_crush_m"][0] == pytest.approx(
        no_forms.metrics["max_crush_m"])


@pytest.mark.slow
def test_one_test_keeps_the_forms_it_cannot_tell_apart_and_a_second_test_drops_them():
    model = get_model("front-structure", rate="cowper-symonds", unloading_curve="line")
    forms = {"forms": [{"rate": None}, {"rate": "viscous"}]}
    one = calibrate_tests([_test(56.0, 1)], model, seed=0, ensemble=forms)
    w1 = {m["origin"]: m["weight"] for m in one.data["ensemble"]}
    assert w1["best"] == pytest.approx(1.0) or max(w1.values()) == pytest.approx(1.0)
    assert {"form rate=None", "form rate=viscous"} <= set(w1)
    # from one test every law fits as well: none is ruled out
    assert min(w1[k] for k in ("best", "form rate=None", "form rate=viscous")) \
        >= MEMBER_WEIGHT_MIN
    for m in one.data["ensemble"]:
        if m["origin"].startswith("form"):
            assert m["model_options"]["rate"] in (None, "viscous")
    two = calibrate_tests([_test(48.0, 2), _test(64.0, 3)], model, seed=0, ensemble=forms)
    w2 = {m["origin"]: m["weight"] for m in two.data["ensemble"]}
    # two speeds tell the viscous front from a factor and from none: only it stays
    assert w2["form rate=viscous"] == pytest.approx(1.0)
    assert w2["form rate=None"] < MEMBER_WEIGHT_MIN and w2["best"] < MEMBER_WEIGHT_MIN
    cm40 = _truth_cm(40.0)
    r1 = one.predict(speeds_kmh=[40.0]).rows[0]
    r2 = two.predict(speeds_kmh=[40.0]).rows[0]
    lo1, hi1 = r1.band_ensemble["max_crush_m"]
    lo2, hi2 = r2.band_ensemble["max_crush_m"]
    assert lo1 <= cm40 <= hi1                      # the forms' range holds the truth
    assert hi2 - lo2 < hi1 - lo1                   # and narrows with the second test
