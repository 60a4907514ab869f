"""The front structure's two-line unloading in calibration: the shape is held at the
line's without a static crush, it follows a static crush when there is one, and on
NHTSA test 10146 the fit meets the rebound and the measured static crush together."""

from __future__ import annotations

import numpy as np
import pytest

from crashlpm.calibrate import calibrate
from crashlpm.models import fit_default_options, get_model
from crashlpm.signals.integrate import Kinematics

M, V0 = 1500.0, 56.0 / 3.6
T = np.arange(2001) * 1.0e-4
TRUE = {"f0": 1.0e5, "f1": 2.6e5, "f2": 1.8e5, "f3": 3.4e5, "f4": 4.6e5, "x4": 0.6,
        "ku": 1.5e7}
QUICK = {"max_generations": 4}


def _model():
    return get_model("front-structure", segments=4, rate=None, unloading_curve="bilinear")


def _pulse(q):
    model = _model()
    r = model.simulate(dict(TRUE, ku_shape=q), time=T, mass_kg=M, speed_mps=V0)
    return r, Kinematics(t=T, a=r.a, v=r.v, x=r.x)


def test_without_a_static_crush_the_shape_is_held_at_the_line():
    _, kin = _pulse(1.0)
    res = calibrate(kin, _model(), mass_kg=M, speed_mps=V0, seed=0, settings=QUICK,
                    ensemble=False)
    assert res.parameters["ku_shape"] == 1.0
    bounds = res.to_dict()["space"]["bounds"]
    assert "ku" in bounds and "ku_shape" not in bounds


def test_with_a_static_crush_the_set_follows_it():
    r, kin = _pulse(1.0)
    xm = float(r.max_crush_m)
    fm = float(_model().spring_force(dict(TRUE, ku_shape=1.0), xm))
    target = xm - 8.0 * fm / TRUE["ku"]            # the set of q = 8
    res = calibrate(kin, _model(), mass_kg=M, speed_mps=V0, seed=0, settings=QUICK,
                    ensemble=False, static_crush_m=target)
    model = res.get_model()
    xp = model.permanent_set(res.parameters, res.metrics_model["max_crush_m"])
    assert xp == pytest.approx(target, abs=0.02)
    assert res.metrics_model["permanent_crush_m"] == pytest.approx(xp, abs=0.005)
    # the pulse's rebound is kept: the tail adds b (q - 1) of the energy, not q times
    assert res.metrics_model["rebound_velocity_mps"] == pytest.approx(r.v.min(), abs=0.1)


@pytest.mark.slow
def test_v10146_default_fit_meets_the_static_crush_and_the_rebound(v10146):
    """Measured (seeds 0-3): Cm 0.7427-0.7429 m (test 0.7505), tm 74.4 ms (74.2),
    rebound -2.19 m/s (-2.51), permanent crush 0.541-0.544 m (static crush 0.518),
    ISO/TS 18571 0.911 (docs/calibration.md)."""
    model = get_model("front-structure", **fit_default_options("front-structure", {}))
    res = calibrate(str(v10146), model, channel=93, seed=0)
    mt, mm = res.metrics_test, res.metrics_model
    assert mt["permanent_crush_m"] == pytest.approx(0.518)
    assert abs(mm["permanent_crush_m"] - 0.518) < 0.10
    assert abs(mm["rebound_velocity_mps"] - mt["rebound_velocity_mps"]) < 0.5
    assert abs(mm["max_crush_m"] - mt["max_crush_m"]) < 0.01
    assert abs(mm["time_of_max_crush_s"] - mt["time_of_max_crush_s"]) < 0.002
    assert res.iso18571["overall"] >= 0.90


def test_permanent_crush_of_the_residuals_is_interpolated_at_the_crossing():
    """Least squares differentiates the set: between samples it must move with the
    crossing, not jump from sample to sample."""
    from crashlpm.calibrate.problem import permanent_crush_rows

    x = np.linspace(0.0, 1.0, 11)
    xx = np.concatenate([x, x[::-1][1:]])[None, :]           # load to 1, unload to 0
    for xp in (0.33, 0.37, 0.61):
        force = np.where(np.arange(xx.shape[1]) <= 10, 1.0e5 * xx[0],
                         np.maximum(1.0e5 * (xx[0] - xp) / (1.0 - xp), 0.0))[None, :]
        assert permanent_crush_rows(xx, force)[0] == pytest.approx(xp, abs=1e-6)
    # a force that never returns to zero: the last crush
    assert permanent_crush_rows(x[None, :], 1.0 + x[None, :])[0] == 1.0
