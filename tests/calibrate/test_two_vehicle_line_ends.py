"""Two-vehicle calibration: line ends fixed from the test, the family's search budget."""

from __future__ import annotations

import numpy as np
import pytest

from crashlpm.calibrate.front import calibrate
from crashlpm.calibrate.multi import _family_settings
from crashlpm.models import get_model
from crashlpm.signals.integrate import Kinematics


def test_each_car_ends_its_lines_at_the_mutual_crush_and_the_closing_speed():
    m = get_model("two-vehicle")
    ends = m.line_ends(mutual_crush_m=1.2, closing_speed_mps=20.0)
    assert ends == {"bx3": 1.2, "bv3": 20.0, "tx3": 1.2, "tv3": 20.0}
    assert get_model("two-vehicle", variant="linear").line_ends(
        mutual_crush_m=1.2, closing_speed_mps=20.0) == {}
    assert m.line_ends(mutual_crush_m=float("nan"), closing_speed_mps=20.0) == {
        "bv3": 20.0, "tv3": 20.0}


def test_family_budget_fills_only_what_the_user_left_out():
    m = get_model("two-vehicle")
    fam = m.fit_settings["de"]
    assert _family_settings(m, "de", None) == fam
    # the default two-stage search takes them for its DE stage
    assert _family_settings(m, "de+lsq", None) == fam
    assert _family_settings(m, "de+lsq", {"maxiter": 7}) == {
        "maxiter": 7, **{k: v for k, v in fam.items() if k != "max_generations"}}
    assert _family_settings(m, "de", {"max_generations": 7}) == {**fam, "max_generations": 7}
    # a deprecated spelling counts as given
    assert "max_generations" not in _family_settings(m, "de", {"maxiter": 7})
    assert _family_settings(m, "cmaes", {}) == {}
    # the polish stage of a two-stage search takes the family's lsq budget
    assert _family_settings(m, "de+lsq", None, polish=True) == m.fit_settings["lsq"]
    assert _family_settings(m, "de+lsq", {"max_iterations": 5}, polish=True) == {
        "max_iterations": 5}
    assert _family_settings(m, "de", None, polish=True) == {}
    assert _family_settings(m, "de+slsqp", None, polish=True) == {}
    be = get_model("body-engine")
    assert _family_settings(be, "de+lsq", None) == be.fit_settings["de"]
    assert _family_settings(be, "de+lsq", None, polish=True) == be.fit_settings["lsq"]
    assert _family_settings(get_model("kelvin-linear"), "de", {}) == {}
    assert _family_settings(get_model("two-vehicle", variant="linear"), "de", {}) == {}


def test_fit_fixes_the_line_ends_and_searches_the_rest():
    """A short search of a synthetic pair: the four ends are fixed at the pulses'
    mutual crush and closing speed, the other 24 parameters are free."""
    m = get_model("two-vehicle")
    t = np.arange(1501) * 1e-4
    r = m.simulate(m.typical(), mass_kg=1700.0, speed_mps=15.0, mass2_kg=1500.0,
                   speed2_mps=0.0, time=t, scheme="rk4")
    pulses = [Kinematics(t=t, a=b.a, v=b.v, x=b.x) for b in r.bodies]
    fit = calibrate(pulses, m, mass_kg=1700.0, speed_mps=15.0, mass2_kg=1500.0,
                    speed2_mps=0.0, seed=0, settings={"pop_size": 20, "max_generations": 2},
                    ensemble=False)
    space = fit.to_dict()["space"]
    assert len(space["free"]) == 24
    cm = fit.metrics_test["max_crush_m"]
    assert space["fixed"]["bx3"] == pytest.approx(cm)
    assert space["fixed"]["tv3"] == pytest.approx(15.0)
