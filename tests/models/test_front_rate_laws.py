"""The front structure's rate laws against closed forms and an independent integration.

``rate="cowper-symonds+viscous"`` is ``Fs(x) (1 + (v / C)^(1/p)) + c v``. With a
constant crush force ``F0`` and ``p = 1`` the crushing phase is ``m v dv/dx = -(F0 +
(F0 / C + c) v)``: the Cowper-Symonds law alone with ``C' = F0 / (F0 / C + c)``, so
``xm = (m C' / F0) (v0 - C' ln(1 + v0 / C'))``. For a smooth case (a rising curve,
``p = 3``) the kernel is compared with scipy's ``solve_ivp`` of the same equation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from test_models_unloading import DT, V0, M, _table

from crashlpm.models import get_model, model_for_parameters

BOTH = "cowper-symonds+viscous"


def test_the_combined_law_declares_both_parameter_sets_and_round_trips():
    m = get_model("front-structure", rate=BOTH)
    assert m.parameter_names[-3:] == ("rate_c", "rate_p", "c")
    assert {s.name: s.unit for s in m.specs}["c"] == "N*s/m"
    again = model_for_parameters("front-structure", m.typical())
    assert again.options() == m.options()
    with_shape = get_model("front-structure", rate=BOTH, unloading_curve="bilinear")
    assert with_shape.parameter_names[-4:] == ("rate_c", "rate_p", "c", "ku_shape")
    assert model_for_parameters("front-structure", with_shape.typical()).options() == \
        with_shape.options()


@pytest.mark.parametrize("c", [0.0, 4.0e3, 2.0e4])
def test_constant_force_with_factor_and_damper_crushes_as_derived(c):
    model = get_model("front-structure", segments=2, rate=BOTH)
    F0, C = 2.5e5, 20.0
    p = _table(model, [F0] * 3, 1.5, 5.0e6, rate_c=C, rate_p=1.0, c=c)
    r = model.simulate(p, mass_kg=M, speed_mps=V0, dt=DT, duration=0.2)
    ce = F0 / (F0 / C + c)
    xm = M * ce / F0 * (V0 - ce * math.log1p(V0 / ce))
    assert r.max_crush_m == pytest.approx(xm, rel=1e-4)
    # the force at contact: the factor's and the damper's, both at v0
    assert r.force[1] == pytest.approx(F0 * (1.0 + V0 / C) + c * V0, rel=1e-3)


def test_the_kernel_agrees_with_an_independent_integration():
    """A rising curve F0 + K x, p = 3 and a damper, crushing phase to the largest
    crush: the compiled kernel (RK4) and scipy's solve_ivp (DOP853) of ``m x'' =
    -(Fs(x) (1 + (v/C)^(1/p)) + c v)``."""
    model = get_model("front-structure", segments=4, rate=BOTH)
    F0, K, C, P, c, x_end = 1.2e5, 4.0e5, 60.0, 3.0, 8.0e3, 1.2
    forces = F0 + K * x_end * np.arange(5) / 4
    p = _table(model, forces, x_end, 2.0e7, rate_c=C, rate_p=P, c=c)
    r = model.simulate(p, mass_kg=M, speed_mps=V0, dt=2.0e-5, duration=0.2, scheme="rk4")

    def rhs(_t, y):
        x, v = y
        vp = max(v, 0.0)
        return [v, -((F0 + K * x) * (1.0 + (vp / C) ** (1.0 / P)) + c * v) / M]

    def stop(_t, y):
        return y[1]

    stop.terminal = True
    ref = solve_ivp(rhs, (0.0, 0.2), [0.0, V0], method="DOP853", rtol=1e-11, atol=1e-12,
                    events=stop)
    assert r.max_crush_m == pytest.approx(ref.y_events[0][0][0], rel=2e-5)
    assert r.t[int(np.argmax(r.x))] == pytest.approx(ref.t_events[0][0], abs=4.0e-5)
    # mid-crush, the kernel's speed against the reference's at the same time
    t_mid = 0.5 * ref.t_events[0][0]
    mid = solve_ivp(rhs, (0.0, t_mid), [0.0, V0], method="DOP853", rtol=1e-11, atol=1e-12)
    i = round(t_mid / 2.0e-5)
    assert np.interp(t_mid, r.t[i - 2:i + 3], r.v[i - 2:i + 3]) == pytest.approx(
        mid.y[1, -1], rel=1e-5)


def test_the_rate_law_acts_on_the_loading_curve_only():
    """Elastic unloading (ku equal to the slope of the linear curve ``K x``) and a
    damper: the damper works while the structure crushes, then the structure
    springs back rate-free to its set (zero here). So the car leaves at
    ``sqrt(2 (E0 - W) / m)`` with ``W`` the damper's work to the largest crush, and
    the barrier force returns to zero at the set."""
    model = get_model("front-structure", segments=4, rate=BOTH)
    K, x_end = 6.0e5, 1.5
    forces = K * x_end * np.arange(5) / 4
    # a factor of 1 + 1.5e-11 at v0: the damper alone
    base = _table(model, forces, x_end, K, rate_c=1.0e12, rate_p=1.0)
    free = model.simulate({**base, "c": 0.0}, mass_kg=M, speed_mps=V0, dt=DT, duration=0.3,
                          scheme="rk4")
    assert -free.v[-1] == pytest.approx(V0, rel=1e-4)
    c = 6.0e3
    r = model.simulate({**base, "c": c}, mass_kg=M, speed_mps=V0, dt=DT, duration=0.3,
                       scheme="rk4")
    im = int(np.argmax(r.x))
    power = c * r.v[:im + 1] ** 2
    work = float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(r.t[:im + 1])))
    assert 0.5 * M * r.v[-1] ** 2 == pytest.approx(0.5 * M * V0 * V0 - work, rel=1e-4)
    # no damper force after the largest crush: the force is the unloading line's
    after = slice(im + 1, im + 2000)
    assert np.allclose(r.force[after], K * r.x[after], rtol=1e-9, atol=1e-6)
    ks = im + int(np.argmax(r.force[im:] <= 0.0))
    assert r.x[ks] == pytest.approx(0.0, abs=V0 * DT * 2)
