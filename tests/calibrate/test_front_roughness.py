"""The front structure's table roughness: the term as derived, in the cost and the
least-squares residuals alike, and a ringing sensor that no longer zig-zags the table."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from crashlpm.calibrate import calibrate
from crashlpm.calibrate.objectives import Objective
from crashlpm.calibrate.problem import Problem
from crashlpm.calibrate.space import ParameterSpace
from crashlpm.errors import InputError
from crashlpm.models import get_model, model_from_dict
from crashlpm.models.front import roughness
from crashlpm.models.objective import Reference
from crashlpm.signals.integrate import integrate

calibrate = functools.partial(calibrate, ensemble=False)

M, V0 = 1500.0, 56.0 / 3.6
T = np.arange(1501) * 1.0e-4


def _table(model, forces, x_end, ku):
    n = model.segments
    p = {f"f{i}": float(f) for i, f in enumerate(forces)}
    p.update({f"x{n}": x_end, "ku": ku})
    return p


def test_roughness_is_zero_on_lines_curves_and_corners_and_derived_on_a_zigzag():
    assert np.allclose(roughness(np.linspace(1e5, 4e5, 9)), 0.0)
    x = np.arange(7.0)
    assert np.allclose(roughness(1e5 + 3e3 * x**2), 0.0)          # bends one way
    assert np.allclose(roughness([1e5, 2e5, 3e5, 3e5, 3e5, 3e5]), 0.0)  # one corner
    assert np.allclose(roughness([2e5, 2e5, 2e5, 9e5, 16e5]), 0.0)    # a firewall
    # 1, 0, 1, 0, 1: mean 0.6, second differences 2, -2, 2: sqrt(4) / 0.6 per pair
    r = roughness([1.0, 0.0, 1.0, 0.0, 1.0])
    assert r == pytest.approx(np.array([[2.0, 2.0]]) / 0.6)
    # one node pulled down by d: second differences d, -2d, d
    r = roughness([3.0, 3.0, 3.0 - 0.5, 3.0, 3.0])
    assert r == pytest.approx(np.array([[1.0, 1.0]]) * np.sqrt(0.5 * 1.0) / 2.9)
    assert roughness([[0.0, 0.0, 0.0, 0.0, 0.0]]) == pytest.approx(np.zeros((1, 2)))


def test_the_option_is_checked_recorded_and_leaves_the_simulation_alone():
    for bad in (-1.0, float("nan"), "0.1", True):
        with pytest.raises(InputError, match="smoothing"):
            get_model("front-structure", smoothing=bad)
    plain = get_model("front-structure", segments=4, rate=None)
    smooth = get_model("front-structure", segments=4, rate=None, smoothing=0.05)
    assert "smoothing" not in plain.options() and smooth.options()["smoothing"] == 0.05
    p = _table(plain, [1e5, 2.6e5, 1.8e5, 3.4e5, 4.6e5], 0.62, 3e6)
    again = model_from_dict({"model": "front-structure", "model_options": smooth.options(),
                             "parameters": p})
    assert again == smooth
    a = plain.simulate(p, time=T, mass_kg=M, speed_mps=V0)
    b = smooth.simulate(p, time=T, mass_kg=M, speed_mps=V0)
    assert np.array_equal(a.a, b.a)
    assert plain.roughness_rows(plain.vector(p)) is None


@pytest.mark.parametrize("objective", ["nsse", "sae-accel"])
def test_the_cost_and_the_residuals_carry_the_same_term(objective):
    """cost(w) - cost(0) = w * scale * mean(roughness^2), and the residual rows
    that least squares sees add exactly that sum of squares."""
    w = 0.02
    forces = [1e5, 2.6e5, 1.8e5, 3.4e5, 2.9e5]
    plain = get_model("front-structure", segments=4, rate=None)
    smooth = get_model("front-structure", segments=4, rate=None, smoothing=w)
    p = _table(plain, forces, 0.62, 3e6)
    r = plain.simulate(p, time=T, mass_kg=M, speed_mps=V0)
    ref = Reference.from_arrays(T, a=r.a * 1.01, v=r.v, x=r.x)
    obj = Objective(objective)
    sim = {"mass_kg": M, "speed_mps": V0}
    probs = [Problem(m, ref, ParameterSpace(m.specs), obj, sim) for m in (plain, smooth)]
    P = plain.vector(p)[None]
    term = probs[1].parameter_cost(P)[0] - probs[0].parameter_cost(P)[0]
    scale = obj.term_scale(probs[0].norms)
    r = roughness(forces)[0]
    assert term > 0 and term == pytest.approx(w * scale * np.mean(r**2), rel=1e-9)
    z = probs[0].space.encode(P)
    R0, R1 = probs[0].residuals(z), probs[1].residuals(z)
    assert R1.shape[1] == R0.shape[1] + 2
    assert (R1[0, -2:] ** 2).sum() == pytest.approx(term, rel=1e-9)
    assert probs[1].cost(z)[0] - probs[0].cost(z)[0] == pytest.approx(term, rel=1e-9)


def _ringing_test():
    """A smooth rising table (rate-free) measured on a vibrating floor: a decaying
    55 Hz mode of 6 g, whose period in crush (about 0.17 m at 9 m/s) is two of the
    table's eight segments, so that a table taking it up alternates node by node."""
    model = get_model("front-structure", segments=8, rate=None)
    forces = np.linspace(1.5e5, 4.2e5, 9)
    p = _table(model, forces, 0.7, 2e7)
    r = model.simulate(p, time=T, mass_kg=M, speed_mps=V0)
    p[f"x{model.segments}"] = float(r.max_crush_m)
    r = model.simulate(p, time=T, mass_kg=M, speed_mps=V0)
    ring = 6.0 * 9.80665 * np.exp(-T / 0.08) * np.sin(2 * np.pi * 55.0 * T)
    kin = integrate(T, r.a + ring, v0=V0)
    return p, forces, kin


@pytest.mark.slow
def test_a_vibrating_floor_zigzags_an_unsmoothed_table_and_less_a_smoothed_one():
    p, forces, kin = _ringing_test()
    out = {}
    for w in (0.0, 0.03):
        model = get_model("front-structure", segments=8, rate=None, smoothing=w)
        res = calibrate(kin, model, mass_kg=M, speed_mps=V0, optimizer="de+lsq", seed=0)
        f = np.array([res.parameters[f"f{i}"] for i in range(9)])
        out[w] = (float(np.sqrt(np.mean(roughness(f) ** 2))),
                  float(np.sqrt(np.mean((f - forces) ** 2)) / forces.mean()),
                  res.metrics_model["max_crush_m"])
    (rough0, err0, _cm0), (rough1, err1, cm1) = out[0.0], out[0.03]
    assert rough0 > 0.4             # the table took up the floor's vibration (0.72)
    assert rough1 < 0.5 * rough0    # the smoothed one much less (0.26)
    assert err1 < 0.75 * err0       # and is nearer the true table (12 % against 21 %)
    assert cm1 == pytest.approx(p["x8"], abs=0.01)


# -- a measured barrier force as a target -------------------------------------------

def _barrier_problem(w_b, tol=0.0, *, scale=1.0):
    from crashlpm.calibrate.objectives import Objective as Obj

    model = get_model("front-structure", segments=4, rate=None)
    p = _table(model, [1e5, 2.6e5, 1.8e5, 3.4e5, 4.6e5], 0.62, 3e6)
    r = model.simulate(p, time=T, mass_kg=M, speed_mps=V0)
    ref = Reference.from_arrays(T, a=r.a, v=r.v, x=r.x)
    obj = Obj("nsse", weights={"barrier": w_b, "barrier_tol": tol})
    prob = Problem(model, ref, ParameterSpace(model.specs), obj,
                   {"mass_kg": M, "speed_mps": V0}, barrier=(T, scale * r.force))
    return model, p, r, prob


def test_the_barrier_term_is_zero_on_the_wall_and_derived_off_it():
    model, p, _r, prob = _barrier_problem(0.5)
    P = model.vector(p)[None]
    assert prob.barrier_cost(P)[0] == pytest.approx(0.0, abs=1e-20)
    # a wall 10 % stronger than the model: the term is w (0.1)^2 sum F^2 / (1.1^2 sum F^2)
    model, p, _r, prob = _barrier_problem(0.5, scale=1.1)
    assert prob.barrier_cost(P)[0] == pytest.approx(0.5 * 0.1**2 / 1.1**2, rel=1e-9)
    # with a tolerance of 5 % of the wall's peak the same miss costs less, and with
    # 10 % (the miss is at most 0.1 F <= 0.1 max(1.1 F)) nothing
    _, _, _, loose = _barrier_problem(0.5, tol=0.05, scale=1.1)
    assert 0.0 < loose.barrier_cost(P)[0] < prob.barrier_cost(P)[0]
    _, _, _, wide = _barrier_problem(0.5, tol=0.1, scale=1.1)
    assert wide.barrier_cost(P)[0] == 0.0
    # the cost and the residuals carry it alike
    z = prob.space.encode(P)
    base = prob.parameter_cost(P)[0] - prob.barrier_cost(P)[0]
    assert prob.cost(z)[0] == pytest.approx(base + prob.barrier_cost(P)[0], rel=1e-9)
    R = prob.residuals(z)
    n = int(prob._mask[0].sum())
    assert (R[0, -n:] ** 2).sum() == pytest.approx(prob.barrier_cost(P)[0], rel=1e-9)


def test_a_barrier_target_without_its_weight_changes_nothing_and_is_not_recorded():
    from crashlpm.calibrate.objectives import Objective as Obj

    *_rest, prob = _barrier_problem(0.0, scale=1.3)
    assert prob.barrier_n is None
    assert "barrier" not in Obj("nsse").to_dict()["weights"]
    assert Obj("nsse", weights={"barrier": 1.0}).to_dict()["weights"]["barrier_tol"] == 0.1
    with pytest.raises(InputError, match="one-mass"):
        body = get_model("body-engine")
        Problem(body, Reference.from_arrays(T, a=np.zeros((2, T.size)), v=np.zeros((2, T.size)),
                                            x=np.zeros((2, T.size))),
                ParameterSpace(body.specs), Obj("nsse", weights={"barrier": 1.0}),
                {"mass_kg": M, "speed_mps": V0}, barrier=(T, np.zeros(T.size)))
