"""Elasto-plastic unloading against closed forms, the hysteresis reload path and the
front-structure model's force-crush curve.

A single mass into a rigid barrier with no damping: all of ``m v0^2 / 2`` is in
the spring at the largest crush ``xm`` (force ``Fm``); the straight unloading line
of stiffness ``ku`` gives back ``Fm^2 / (2 ku)``, so the car leaves at ``e v0`` with
``e = sqrt(Fm^2 / (2 ku) / (m v0^2 / 2))`` and the crush left is ``xm - Fm / ku``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from crashlpm.models import get_model

M, V0 = 1600.0, 15.6
DT = 1.0e-5


def _separation(r):
    """Index where the barrier force first returns to zero after the maximum crush."""
    im = int(np.argmax(r.x))
    return im + int(np.argmax(r.force[im:] <= 0.0))


@pytest.mark.parametrize("ratio", [3.0, 6.0])
def test_plastic_unloading_of_a_stiffening_curve_follows_its_own_line(ratio):
    """k x + kn x^3 stiffens: its loading curve lies below the line from (xm, Fm) of
    slope r Fm / xm for r up to the tangent ratio (2.8 here), where a
    min(curve, line) rule unloads elastically. The set, the energy returned and e
    must be the line's."""
    k, kn = 2.0e5, 4.0e6
    model = get_model("kelvin-cubic", unloading="plastic")
    r = model.simulate({"k": k, "kn": kn, "c": 0.0, "cn": 0.0, "ku_ratio": ratio},
                       mass_kg=M, speed_mps=V0, dt=DT, duration=0.3)
    xm = brentq(lambda x: 0.5 * k * x * x + 0.25 * kn * x**4 - 0.5 * M * V0 * V0, 0.0, 5.0)
    fm = k * xm + kn * xm**3
    assert ratio > (k + 3 * kn * xm**2) / (k + kn * xm**2)  # the line is under the curve
    ku = ratio * fm / xm
    returned = fm * fm / (2.0 * ku)
    e = math.sqrt(returned / (0.5 * M * V0 * V0))
    assert r.max_crush_m == pytest.approx(xm, rel=1e-5)
    assert -r.v[-1] == pytest.approx(e * V0, rel=1e-4)
    assert 0.5 * M * r.v[-1] ** 2 == pytest.approx(returned, rel=2e-4)
    assert r.x[_separation(r)] == pytest.approx(xm - fm / ku, abs=V0 * DT * 2)
    assert e < 0.8 and not r.diverged


def test_an_unloading_line_above_the_loading_curve_is_flagged():
    """r = 1.2 on the same stiffening curve: the line returns more than the curve
    stored (e > 1): not passive, and the run says so."""
    model = get_model("kelvin-cubic", unloading="plastic")
    r = model.simulate({"k": 2.0e5, "kn": 4.0e6, "c": 0.0, "cn": 0.0, "ku_ratio": 1.2},
                       mass_kg=M, speed_mps=V0, dt=DT, duration=0.3)
    assert -r.v[-1] > V0 and r.diverged


def _table(model, forces, x_end, ku, **extra):
    n = model.segments
    p = {f"f{i}": float(f) for i, f in enumerate(forces)}
    p.update({f"x{n}": x_end, "ku": ku, **extra})
    return p


def test_front_structure_rigid_plastic_closed_forms():
    """Constant crush force F: xm = m v0^2 / (2 F), set xm - F/ku, e = F / sqrt(ku m) / v0."""
    model = get_model("front-structure", segments=4, rate=None)
    F, ku = 3.2e5, 4.0e6
    r = model.simulate(_table(model, [F] * 5, 1.0, ku), mass_kg=M, speed_mps=V0, dt=DT,
                       duration=0.3)
    xm = M * V0 * V0 / (2.0 * F)
    assert r.max_crush_m == pytest.approx(xm, rel=1e-5)
    assert r.x[_separation(r)] == pytest.approx(xm - F / ku, abs=V0 * DT * 2)
    assert -r.v[-1] == pytest.approx(F / math.sqrt(ku * M), rel=1e-4)
    assert 0.5 * M * r.v[-1] ** 2 == pytest.approx(F * F / (2.0 * ku), rel=2e-4)


@pytest.mark.parametrize("ku_over_k", [1.0, 2.0, 10.0])
def test_front_structure_linear_curve_restitution_is_sqrt_k_over_ku(ku_over_k):
    """Force table on a line F = K x: xm = v0 sqrt(m/K), Fm = K xm, e = sqrt(K / ku);
    ku = K is the elastic case (e = 1, no set)."""
    model = get_model("front-structure", segments=5, rate=None)
    K = 6.0e5
    x_end = 1.2
    forces = K * x_end * np.arange(6) / 5
    ku = ku_over_k * K
    r = model.simulate(_table(model, forces, x_end, ku), mass_kg=M, speed_mps=V0, dt=DT,
                       duration=0.3)
    xm = V0 * math.sqrt(M / K)
    assert r.max_crush_m == pytest.approx(xm, rel=1e-5)
    assert -r.v[-1] / V0 == pytest.approx(math.sqrt(1.0 / ku_over_k), rel=1e-4)
    assert r.x[_separation(r)] == pytest.approx(xm - K * xm / ku, abs=V0 * DT * 2)


def test_cowper_symonds_factor_with_p_1_shortens_the_crush_as_derived():
    """F = F0 (1 + v/C): m v dv/dx = -F0 (1 + v/C) integrates to
    xm = (m C / F0) (v0 - C ln(1 + v0/C))."""
    model = get_model("front-structure", segments=2)
    F0, C = 2.5e5, 20.0
    p = _table(model, [F0] * 3, 1.5, 5.0e6, rate_c=C, rate_p=1.0)
    r = model.simulate(p, mass_kg=M, speed_mps=V0, dt=DT, duration=0.2)
    xm = M * C / F0 * (V0 - C * math.log1p(V0 / C))
    assert r.max_crush_m == pytest.approx(xm, rel=1e-4)
    # the force at contact is F0 times the factor at v0
    assert r.force[1] == pytest.approx(F0 * (1.0 + V0 / C), rel=1e-3)
    assert model.rate_factor(p, V0) == pytest.approx(1.0 + V0 / C)


def test_hysteresis_reloads_along_the_line_then_follows_the_curve():
    model = get_model("front-structure", segments=4, rate=None)
    p = _table(model, [1.0e5, 2.0e5, 2.5e5, 3.0e5, 4.0e5], 0.8, 1.0e6)
    path = np.array([0.0, 0.2, 0.5, 0.4, 0.45, 0.5, 0.6, 0.55])
    f = model.hysteresis_force(p, path)
    fs = model.spring_force(p, path)
    fm = float(model.spring_force(p, 0.5))
    assert f[:3] == pytest.approx(fs[:3])
    assert f[3] == pytest.approx(fm - 1.0e6 * 0.1)      # unloading line
    assert f[4] == pytest.approx(fm - 1.0e6 * 0.05)     # reloading on the same line
    assert f[5] == pytest.approx(fm)                    # back at (xm, Fm)
    assert f[6] == pytest.approx(fs[6])                 # then the loading curve
    fm2 = fs[6]
    assert f[7] == pytest.approx(fm2 - 1.0e6 * 0.05)    # new, higher unloading line
    assert model.hysteresis_force(p, [0.5, 0.0])[1] == 0.0  # never tension


def test_kernel_force_is_the_hysteresis_rule_along_its_own_path():
    model = get_model("front-structure", segments=4, rate=None)
    p = _table(model, [5.0e4, 3.0e5, 2.0e5, 4.5e5, 5.0e5], 0.7, 2.0e6)
    r = model.simulate(p, mass_kg=M, speed_mps=V0, dt=1e-4, duration=0.2)
    inside = r.x >= 0
    assert np.allclose(r.force[inside], model.hysteresis_force(p, r.x[inside]),
                       rtol=1e-9, atol=1e-6)


force = st.floats(0.0, 2.0e6, allow_nan=False)


#: the curves most likely to go below zero, tried first under both rules beyond the ends:
#: the last segment falling to zero (extrapolated, it goes on falling), the first rising
#: from zero (extrapolated below x = 0), the steepest zigzag on the shortest table, zero
#: and the largest force everywhere on the longest
_EDGES = [([2.0e6] * 6 + [0.0], 1.5), ([0.0] + [2.0e6] * 6, 0.05),
          ([0.0, 2.0e6] * 3 + [0.0], 0.05), ([2.0e6, 0.0] * 3 + [2.0e6], 1.5),
          ([0.0] * 7, 0.05), ([2.0e6] * 7, 1.5)]


def _edge_examples(test):
    for forces, x_end in _EDGES:
        for rule in ("linear", "hold"):
            test = example(forces, x_end, rule)(test)
    return test


@settings(max_examples=20, deadline=None)
@given(st.lists(force, min_size=7, max_size=7), st.floats(0.05, 1.5),
       st.sampled_from(["linear", "hold"]))
@_edge_examples
def test_force_crush_curve_is_never_negative(forces, x_end, extrapolation):
    model = get_model("front-structure", segments=6, rate=None)
    p = _table(model, forces, x_end, 1.0e6)
    x = np.linspace(-0.5, 3.0, 701)
    f = model.spring_force(p, x, extrapolation=extrapolation)
    assert (f >= 0.0).all()
    assert (model.hysteresis_force(p, np.r_[x[x >= 0], x[::-1]]) >= 0.0).all()


def test_front_structure_declares_its_parameters_once():
    m = get_model("front-structure")
    assert m.parameter_names == (*(f"f{i}" for i in range(13)), "x12", "ku", "rate_c",
                                 "rate_p")
    units = {s.name: s.unit for s in m.specs}
    assert units["f3"] == "N" and units["ku"] == "N/m" and units["rate_c"] == "m/s"
    assert [s.end_of for s in m.specs if s.end_of] == ["max_crush"]
    assert get_model("front-structure", rate="viscous").parameter_names[-1] == "c"
    from crashlpm.models import model_for_parameters

    again = model_for_parameters("front-structure", m.typical())
    assert again.options() == m.options()
