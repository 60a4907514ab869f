"""The tested envelope of a prediction (crashlpm.predict.envelope): closed forms of an
undamped linear spring, the rows' fields and words, and every model's fronts."""

from __future__ import annotations

import math

import numpy as np
import pytest

import crashlpm
from crashlpm.models import get_model
from crashlpm.predict import predict
from crashlpm.predict.envelope import (
    EDGE_SPAN,
    SOFTENING,
    envelope_term,
    front_crush,
)
from crashlpm.predict.envelope import tested_crush as crush_of_tests
from crashlpm.predict.table import row_marks, table_legend

M, K = 1500.0, 1.0e6


def _cm(v_kmh: float, m: float = M) -> float:
    return v_kmh / 3.6 * math.sqrt(m / K)  # undamped spring: v0 sqrt(m / k)


def _spring(**more) -> crashlpm.Fit:
    return crashlpm.load_fit({"model": "kelvin-linear", "parameters": {"k": K, "c": 0.0},
                              "mass_kg": M, "speed_kmh": 56.0, **more})


def test_tested_crush_is_the_calibration_runs_own_or_the_measured_one_if_larger():
    assert crush_of_tests(_spring())["front"] == pytest.approx(_cm(56.0), rel=2e-3)
    measured = _spring(metrics_test={"max_crush_m": 0.70})
    assert crush_of_tests(measured) == {"front": 0.70}
    two = _spring(tests=[{"mass_kg": M, "speed_kmh": 48.0}, {"mass_kg": M, "speed_kmh": 64.0}])
    assert crush_of_tests(two)["front"] == pytest.approx(_cm(64.0), rel=2e-3)


def test_rows_past_the_tested_crush_say_so_by_how_much_and_mark_the_table():
    p = _spring().predict(speeds_kmh=[40.0, 56.0, 72.0])
    inside, cal, out = p.rows
    assert inside.envelope == cal.envelope == "inside" and "crush" not in cal.extrapolated
    assert out.envelope == "outside" and "crush" in out.extrapolated and out.flags["extrapolated"]
    beyond = _cm(72.0) - _cm(56.0)
    (w,) = [w for w in out.warnings if "beyond the largest crush" in w]
    assert f"{100 * beyond:.1f} cm beyond" in w
    assert any("beyond the largest crush of the calibration tests" in g for g in p.warnings)
    assert p.to_dict()["tested_crush_m"] == p.tested_crush_m == crush_of_tests(_spring())
    d = out.to_dict()
    assert d["envelope"] == "outside" and d["extrapolated"] == ["crush"]
    assert d["envelope_fronts"]["front"]["beyond_m"] == pytest.approx(beyond, rel=5e-3)
    assert "ext:crush" in row_marks(out).split() and "ext:crush" not in row_marks(inside)
    assert any("ext:crush" in line and "tested envelope" in line for line in table_legend(p))


def test_envelope_term_of_a_spring_is_its_energy_beyond_the_crush_of_tests():
    model = get_model("kelvin-linear")
    x_t = _cm(56.0)
    res = model.simulate({"k": K, "c": 0.0}, mass_kg=M, speed_mps=72.0 / 3.6, dt=1e-5,
                         duration=0.12)
    top = _cm(72.0)
    energy = 0.5 * K * (top ** 2 - x_t ** 2)
    f_t = K * x_t * (1.0 - EDGE_SPAN / 2.0)  # mean of k x over the edge
    (e,) = envelope_term(model, res, {"front": x_t}, params={"k": K}).values()
    assert e.outside and e.crush_m == pytest.approx(top, rel=1e-4)
    assert e.energy_j == pytest.approx(energy, rel=2e-3)
    assert e.force_n == pytest.approx(f_t, rel=1e-2)  # a mean over samples, not over x
    # no unloading stiffness: the stiffest continuation is a rigid block at the edge
    assert e.crush_low_m == pytest.approx(x_t, rel=1e-6)
    assert e.crush_high_m == pytest.approx(x_t + energy / (SOFTENING * f_t), rel=3e-3)
    # a front with its own elastic stiffness ku: F d + ku d^2 / 2 = E
    ku = 5.0e6
    (s,) = envelope_term(model, res, {"front": x_t}, params={"k": K, "ku": ku}).values()
    d = s.crush_low_m - x_t
    assert s.force_n * d + 0.5 * ku * d * d == pytest.approx(s.energy_j, rel=1e-9)
    assert x_t < s.crush_low_m < top < s.crush_high_m
    assert s.peak_high_g == pytest.approx((s.force_n + ku * d) / (M * 9.80665), rel=1e-9)
    # a softening to half the tested force ends farther than a plateau, as high() says
    (p,) = envelope_term(model, res, {"front": x_t}, params={"k": K}, softening=0.5).values()
    assert p.crush_high_m > e.crush_high_m if SOFTENING > 0.5 else True
    assert p.crush_high_m == pytest.approx(x_t + energy / (0.5 * f_t), rel=3e-3)
    assert e.high(0.5)[0] == pytest.approx(p.crush_high_m)
    with pytest.raises(ValueError, match="softening"):
        envelope_term(model, res, {"front": x_t}, softening=0.0)


def test_band_beyond_the_envelope_holds_both_continuations():
    fit = _spring(ensemble=[{"parameters": {"k": 1.05 * K, "c": 0.0}, "cost": 1.0,
                             "origin": "hand"}])
    r = fit.predict(speeds_kmh=[72.0]).rows[0]
    lo, hi = r.band["max_crush_m"]
    elo, ehi = r.band_envelope["max_crush_m"]
    assert lo <= elo and hi >= ehi and lo <= r.metrics["max_crush_m"] <= hi
    assert elo == pytest.approx(crush_of_tests(fit)["front"], rel=1e-4)
    inside = fit.predict(speeds_kmh=[40.0]).rows[0]
    assert inside.band_envelope is None


def test_every_models_fronts_are_named_and_a_two_vehicle_row_checks_both():
    m = get_model("two-vehicle")
    fit = {"model": "two-vehicle", "parameters": m.typical(), "mass_kg": 1500.0,
           "mass2_kg": 1200.0, "speed_kmh": 50.0, "speed2_kmh": 0.0}
    tested = crush_of_tests(fit)
    assert set(tested) == {"bullet", "target"} and all(x > 0 for x in tested.values())
    p = predict(fit, speeds_kmh=[40.0, 50.0, 65.0], speed2_kmh=0.0)
    assert [r.envelope for r in p.rows] == ["inside", "inside", "outside"]
    fronts = p.rows[2].to_dict()["envelope_fronts"]
    assert set(fronts) == {"bullet", "target"}
    res = p.batch.result(2)
    crush = front_crush(m, res)
    for name, b in zip(("bullet", "target"), res.bodies):
        assert crush[name] == pytest.approx(float(np.max(b.extra["crush_m"])))
        assert fronts[name]["crush_m"] == pytest.approx(crush[name])
    be = get_model("body-engine")
    params = be.typical()
    bfit = {"model": "body-engine", "parameters": params, "mass_kg": 1500.0, "speed_kmh": 56.0}
    assert set(crush_of_tests(bfit)) == {"front", "engine"}
    run = crashlpm.load_fit(bfit).simulate(speed_kmh=56.0)
    eng = front_crush(be, run, params)["engine"]
    assert eng == pytest.approx(max(0.0, float(np.max(run.bodies[1].x)) - params["eg"]))
