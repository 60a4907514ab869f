"""The front structure's unloading curves against closed forms: permanent set, energy
given back (the integral of the curve), restitution, the reload path, an energy
balance over a run and convergence with the step.

A mass ``m`` at ``v0`` into a rigid barrier, constant crush force ``F`` (rigid
plastic), no rate factor: ``xm = m v0^2 / (2 F)``. From ``(xm, F)`` the structure
unloads with stiffness ``ku`` to the set ``xp = xm - q F / ku`` and gives back
``E = F^2 / ku * h(q)``: ``h = (1 + b (q - 1)) / 2`` for the two lines (the steep
line to ``b F``, then the tail line to ``(xp, 0)``), ``q / (q + 1)`` for the
power law ``F s^q``; the car leaves at ``sqrt(2 E / m)``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.integrate import quad

from crashlpm.errors import ParameterError
from crashlpm.models import fit_default_options, get_model
from crashlpm.models.front import TAIL_FRACTION, unloading_energy_factor

M, V0 = 1600.0, 15.6
DT = 1.0e-5
F, KU = 3.2e5, 1.0e7


def _model(curve, segments=4):
    return get_model("front-structure", segments=segments, rate=None, unloading_curve=curve)


def _params(model, forces, x_end, ku, q):
    n = model.segments
    p = {f"f{i}": float(f) for i, f in enumerate(forces)}
    p.update({f"x{n}": x_end, "ku": ku})
    if model.unloading_curve != "line":
        p["ku_shape"] = q
    return p


def _rigid(curve, q, **run):
    model = _model(curve)
    p = _params(model, [F] * 5, 1.0, KU, q)
    return model, p, model.simulate(p, mass_kg=M, speed_mps=V0, **{"dt": DT, "duration": 0.3,
                                                                     **run})


def _separation(r):
    """Index where the barrier force first returns to zero after the maximum crush."""
    im = int(np.argmax(r.x))
    return im + int(np.argmax(r.force[im:] <= 0.0))


def _energy(curve, q):
    return F * F / KU * float(unloading_energy_factor(curve, q))


@pytest.mark.parametrize(("curve", "q"), [("bilinear", 1.0), ("bilinear", 4.0),
                                          ("bilinear", 12.0), ("power", 3.0),
                                          ("power", 12.0)])
def test_rigid_plastic_set_energy_and_restitution_are_the_closed_forms(curve, q):
    model, p, r = _rigid(curve, q)
    xm = M * V0 * V0 / (2.0 * F)
    h = (1.0 + TAIL_FRACTION * (q - 1.0)) / 2.0 if curve == "bilinear" else q / (q + 1.0)
    returned = F * F / KU * h
    assert r.max_crush_m == pytest.approx(xm, rel=1e-6)
    assert model.permanent_set(p, xm) == pytest.approx(xm - q * F / KU, rel=1e-12)
    assert r.x[_separation(r)] == pytest.approx(xm - q * F / KU, abs=V0 * DT * 2)
    assert model.unloading_energy(p, xm) == pytest.approx(returned, rel=1e-12)
    assert 0.5 * M * r.v[-1] ** 2 == pytest.approx(returned, rel=1e-6)
    # restitution e = sqrt(2 h / (ku m)) F / v0
    assert -r.v[-1] / V0 == pytest.approx(F * math.sqrt(2.0 * h / (KU * M)) / V0, rel=1e-6)
    assert not r.diverged


def test_the_tail_moves_the_set_and_adds_only_b_q_of_the_energy():
    """The point of the two lines: at q = 10 the recovery is ten times the line's and
    the energy given back 1 + b (q - 1) times it, not ten times."""
    _, _, line = _rigid("line", 1.0)
    _, _, two = _rigid("bilinear", 10.0)
    recovery = (two.max_crush_m - two.x[_separation(two)]) / (
        line.max_crush_m - line.x[_separation(line)])
    assert recovery == pytest.approx(10.0, rel=1e-3)
    assert (two.v[-1] / line.v[-1]) ** 2 == pytest.approx(1.0 + TAIL_FRACTION * 9.0, rel=1e-6)


@pytest.mark.parametrize(("curve", "q"), [("line", 1.0), ("bilinear", 1.0), ("bilinear", 7.5),
                                          ("power", 1.0), ("power", 7.5)])
def test_energy_given_back_is_the_integral_of_the_unloading_curve(curve, q):
    model = _model(curve, segments=5)
    p = _params(model, [1.0e5, 2.0e5, 3.5e5, 3.0e5, 4.0e5, 4.5e5], 0.8, 6.0e6, q)
    xm = 0.62
    xp = model.permanent_set(p, xm)
    fm = float(model.spring_force(p, xm))
    assert xp == pytest.approx(xm - q * fm / 6.0e6, rel=1e-12)
    knee = xm - (1.0 - TAIL_FRACTION) * fm / 6.0e6
    area = sum(quad(lambda x: float(model.unloading_force(p, x, xm)), a, b, epsabs=1e-9)[0]
               for a, b in ((xp, knee), (knee, xm)))
    assert model.unloading_energy(p, xm) == pytest.approx(area, rel=1e-9)
    assert float(model.unloading_force(p, xm, xm)) == pytest.approx(fm, rel=1e-12)
    assert float(model.unloading_force(p, xp, xm)) == pytest.approx(0.0, abs=1e-6 * fm)
    # the stiffness at (xm, Fm) is ku whatever the shape
    h = 1e-7
    slope = (fm - float(model.unloading_force(p, xm - h, xm))) / h
    assert slope == pytest.approx(6.0e6, rel=1e-4)


def test_the_energy_factor_of_every_curve_is_the_line_s_at_q_1():
    for curve in ("line", "bilinear"):
        assert float(unloading_energy_factor(curve, 1.0)) == 0.5
    assert float(unloading_energy_factor("power", 1.0)) == 0.5
    assert float(unloading_energy_factor("bilinear", 11.0)) == pytest.approx(
        0.5 * (1.0 + 10.0 * TAIL_FRACTION))


@pytest.mark.parametrize("curve", ["bilinear", "power"])
def test_shape_1_is_the_line_bit_for_bit(curve):
    line = _model("line", segments=5)
    other = _model(curve, segments=5)
    p = _params(line, [5.0e4, 3.0e5, 2.0e5, 4.5e5, 5.0e5, 5.5e5], 0.7, 2.0e6, 1.0)
    q = dict(p, ku_shape=1.0)
    for scheme in ("verlet", "rk4", "euler-seed"):
        a = line.simulate(p, mass_kg=M, speed_mps=V0, scheme=scheme)
        b = other.simulate(q, mass_kg=M, speed_mps=V0, scheme=scheme)
        for key in ("x", "v", "a", "force"):
            assert np.array_equal(getattr(a, key), getattr(b, key)), (scheme, key)


def test_bilinear_hysteresis_reloads_along_the_same_curve_then_the_loading_curve():
    model = _model("bilinear")
    ku, q = 1.0e7, 6.0
    p = _params(model, [1.0e5, 2.0e5, 2.5e5, 3.0e5, 4.0e5], 0.8, ku, q)
    fm = float(model.spring_force(p, 0.5))
    b = TAIL_FRACTION
    xp = 0.5 - q * fm / ku
    knee = 0.5 - (1.0 - b) * fm / ku
    tail = 0.5 * (knee + xp)                  # a crush on the tail line
    path = np.array([0.0, 0.2, 0.5, 0.49, tail, 0.49, 0.5, 0.6, 0.45])
    f = model.hysteresis_force(p, path)
    fs = model.spring_force(p, path)
    assert f[:3] == pytest.approx(fs[:3])
    assert f[3] == pytest.approx(fm - ku * 0.01)                    # the steep line
    assert f[4] == pytest.approx(0.5 * b * fm)                      # half-way down the tail
    assert f[5] == pytest.approx(f[3])                              # reloaded on the same curve
    assert f[6] == pytest.approx(fm)                                # back at (xm, Fm)
    assert f[7] == pytest.approx(fs[7])                             # then the loading curve
    fm2 = fs[7]                                                     # new curve from (0.6, fm2)
    assert f[8] == pytest.approx(b * (ku * (0.45 - 0.6) + q * fm2) / (q - 1.0 + b))
    assert 0 < f[8] < b * fm2
    assert model.hysteresis_force(p, [0.5, xp - 1e-3])[1] == 0.0   # below the set: no force


@pytest.mark.parametrize("curve", ["bilinear", "power"])
def test_kernel_force_is_the_hysteresis_rule_along_its_own_path(curve):
    model = _model(curve)
    p = _params(model, [5.0e4, 3.0e5, 2.0e5, 4.5e5, 5.0e5], 0.7, 2.0e7, 8.0)
    r = model.simulate(p, mass_kg=M, speed_mps=V0, dt=1e-4, duration=0.3)
    inside = r.x >= 0
    assert np.allclose(r.force[inside], model.hysteresis_force(p, r.x[inside]),
                       rtol=1e-9, atol=1e-6)
    # the force stays >= 0 and the car leaves at the set
    assert (r.force >= 0).all()
    xm = r.max_crush_m
    assert r.x[_separation(r)] == pytest.approx(model.permanent_set(p, xm), abs=V0 * 1e-4 * 2)


@pytest.mark.parametrize("curve", ["bilinear", "power"])
def test_energy_balance_over_a_run(curve):
    """A stiffening loading curve: the kinetic energy lost equals the work of the
    barrier force along the run's own path (trapezoids over the stored x, F) and
    the structure's loop ``int Fs dx - E`` to 1e-6."""
    model = _model(curve, segments=5)
    forces = 1.0e5 + 8.0e5 * (np.arange(6) / 5) ** 2
    p = _params(model, forces, 0.9, 3.0e7, 9.0)
    r = model.simulate(p, mass_kg=M, speed_mps=V0, dt=2.0e-6, duration=0.3, scheme="rk4")
    lost = 0.5 * M * (V0 * V0 - r.v[-1] ** 2)
    work = float(np.sum(0.5 * (r.force[1:] + r.force[:-1]) * np.diff(r.x)))
    xm = r.max_crush_m
    stored = quad(lambda x: float(model.spring_force(p, x)), 0.0, xm, epsabs=1e-9)[0]
    assert work == pytest.approx(lost, rel=1e-6)
    assert stored - model.unloading_energy(p, xm) == pytest.approx(lost, rel=1e-6)


def test_rebound_converges_with_the_step():
    """Linear loading F = K x (smooth), two-line unloading: the error of the rebound
    speed against the closed form falls with the step (at least first order, the
    kinks of the curve)."""
    model = _model("bilinear", segments=5)
    K, q = 6.0e5, 8.0
    p = _params(model, K * 1.2 * np.arange(6) / 5, 1.2, 2.0e7, q)
    xm = V0 * math.sqrt(M / K)
    fm = K * xm
    exact = math.sqrt(2.0 * fm * fm / 2.0e7 * (1.0 + TAIL_FRACTION * (q - 1.0)) / 2.0 / M)
    errs = []
    for dt in (4.0e-4, 1.0e-4, 2.5e-5):   # steps a factor 4 apart
        r = model.simulate(p, mass_kg=M, speed_mps=V0, dt=dt, duration=0.6)
        errs.append(abs(-r.v[-1] - exact))
    # each quartering of the step cuts the error by more than first order's 4 (with
    # a margin for where the kinks fall between samples)
    assert all(b < a / 3.0 for a, b in itertools.pairwise(errs))
    assert errs[-1] < 1e-5 * exact


def test_a_shape_below_1_is_refused_and_the_options_round_trip():
    model = _model("bilinear")
    p = _params(model, [F] * 5, 1.0, KU, 0.5)
    with pytest.raises(ParameterError, match="ku_shape"):
        model.simulate(p, mass_kg=M, speed_mps=V0)
    assert model.parameter_names[-1] == "ku_shape"
    assert model.options()["unloading_curve"] == "bilinear"
    assert "unloading_curve" not in _model("line").options()
    assert get_model("front-structure", **model.options()) == model
    from crashlpm.models import model_for_parameters

    assert model_for_parameters("front-structure", model.typical()).unloading_curve == "bilinear"


def test_fit_defaults_give_the_front_structure_the_two_line_unloading():
    assert fit_default_options("front-structure", {}) == {"unloading_curve": "bilinear"}
    # shaping the table or the rate law keeps it; naming the curve replaces it
    assert fit_default_options("front-structure", {"segments": 8}) == {
        "unloading_curve": "bilinear"}
    assert fit_default_options("front-structure", {"unloading_curve": "line"}) == {}
    assert get_model("front-structure").unloading_curve == "line"   # the model's own default


def test_from_several_tests_the_front_structure_takes_both_rate_terms():
    assert fit_default_options("front-structure", {}, tests=2) == {
        "unloading_curve": "bilinear", "rate": "cowper-symonds+viscous"}
    # each option replaces its own default only
    assert fit_default_options("front-structure", {"rate": "viscous"}, tests=3) == {
        "unloading_curve": "bilinear"}
    assert fit_default_options("front-structure", {"unloading_curve": "line"}, tests=2) == {
        "rate": "cowper-symonds+viscous"}
    # one test keeps the factor alone; other models are not touched by the count
    assert "rate" not in fit_default_options("front-structure", {}, tests=1)
    assert fit_default_options("occupant", {}, tests=2) == fit_default_options("occupant", {})
