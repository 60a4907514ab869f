"""Two-vehicle model: momentum, effective mass, series elements."""

from __future__ import annotations

import numpy as np
import pytest
from two_vehicle_lines import M1, M2, PW, V1, V2

from crashlpm.models import get_model


@pytest.mark.parametrize("variant, params", [
    ("piecewise", PW),
    ("linear", {"bk": 8e5, "bc": 2e4, "tk": 4e5, "tc": 1e4}),
    ("cubic", {"bk": 4e5, "bkn": 2e6, "bc": 2e4, "bcn": 30.0,
               "tk": 3e5, "tkn": 1e6, "tc": 1e4, "tcn": 10.0}),
])
@pytest.mark.parametrize("scheme", ["verlet", "euler-seed", "rk4"])
def test_momentum_is_conserved_at_every_sample(variant, params, scheme):
    model = get_model("two-vehicle", variant=variant)
    r = model.simulate(params, mass_kg=M1, speed_mps=V1, mass2_kg=M2, speed2_mps=V2,
                       scheme=scheme)
    b, t = r.bodies
    # own frames face each other: momentum along the bullet's direction is M1 v1 - M2 v2
    p = M1 * b.v - M2 * t.v
    p0 = M1 * V1 - M2 * V2
    scale = M1 * V1 + M2 * V2
    assert np.max(np.abs(p - p0)) / scale < 1e-12
    # Newton's third law: M1 a1 = M2 a2 = -F (both decelerate in their own frame)
    np.testing.assert_allclose(M1 * b.a, -b.force, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(M2 * t.a, -t.force, rtol=1e-9, atol=1e-6)
    # something happened: both cars lost speed
    assert b.v[-1] < V1 - 5 and t.v[-1] < V2 - 5


def test_linear_series_equals_effective_mass_kelvin_model():
    """Linear springs and dampers in series: k = k1 k2 / (k1 + k2), c likewise,
    effective mass M1 M2 / (M1 + M2), closing speed v1 + v2 (seed 001 Eqs 1-13)."""
    kb, cb, kt, ct = 8e5, 2e4, 4e5, 1e4
    two = get_model("two-vehicle", variant="linear").simulate(
        {"bk": kb, "bc": cb, "tk": kt, "tc": ct}, mass_kg=M1, speed_mps=V1, mass2_kg=M2,
        speed2_mps=V2, scheme="rk4")
    me = M1 * M2 / (M1 + M2)
    one = get_model("kelvin-linear").simulate(
        {"k": kb * kt / (kb + kt), "c": cb * ct / (cb + ct)}, mass_kg=me,
        speed_mps=V1 + V2, scheme="rk4")
    b, t = two.bodies
    alpha = b.extra["total_crush_m"]
    np.testing.assert_allclose(alpha, one.x, rtol=1e-10, atol=1e-12)
    assert two.max_crush_m == pytest.approx(one.max_crush_m, rel=1e-10)
    # each car's crush while the fronts touch: the split that loads both springs equally
    inside = (alpha > 1e-3) & (b.force > 0)
    np.testing.assert_allclose(b.extra["crush_m"][inside] / alpha[inside], kt / (kb + kt),
                               rtol=1e-9)
    np.testing.assert_allclose(b.extra["crush_m"][inside] + t.extra["crush_m"][inside],
                               alpha[inside], atol=1e-12)
    # once apart, the fronts recover on their own and the gap opens
    apart = np.arange(alpha.size) > np.flatnonzero(inside).max()
    assert (b.extra["crush_m"][apart] + t.extra["crush_m"][apart] > alpha[apart]).all()
    # gamma factors: a_i = gamma_i alpha''
    np.testing.assert_allclose(b.a, M2 / (M1 + M2) * one.a, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(t.a, M1 / (M1 + M2) * one.a, rtol=1e-9, atol=1e-9)


def test_piecewise_series_both_fronts_carry_the_contact_force():
    """Exact series: each front's spring plus damper force equals the contact force
    (rates from the crush histories; each damper's force is c(v) v with its line
    and spring force kept rising, see crashlpm.models.damper)."""
    pw = dict(PW, bc1=4.2e4, bc2=3.0e4, bc3=2.5e4, bc4=2.0e4, bv1=3.0, bv2=8.0,
              tc1=2.0e4, tc2=1.5e4, tc3=1.0e4, tc4=8.0e3, tv1=3.0, tv2=8.0)
    r = get_model("two-vehicle").simulate(pw, mass_kg=M1, speed_mps=V1, mass2_kg=M2,
                                         speed2_mps=V2, scheme="verlet", dt=2e-5)
    b, t = r.bodies
    cb, ct = get_model("two-vehicle").fronts(pw)
    ub, ut = b.extra["crush_m"], t.extra["crush_m"]
    rb, rt = np.gradient(ub, r.t), np.gradient(ut, r.t)
    fb = cb.stiffness(ub) * ub + cb.damping(rb) * rb
    ft = ct.stiffness(ut) * ut + ct.damping(rt) * rt
    loaded = (b.force > 0.05 * b.force.max()) & (np.arange(r.t.size) > 2)
    peak = b.force.max()
    assert np.max(np.abs(fb - b.force)[loaded]) < 0.01 * peak
    assert np.max(np.abs(ft - b.force)[loaded]) < 0.01 * peak


def test_parked_target_and_energy_of_relative_motion():
    """Target at rest: the relative kinetic energy Me V^2 / 2 is what the fronts take."""
    p = {"bk": 8e5, "bc": 0.0, "tk": 4e5, "tc": 0.0}
    r = get_model("two-vehicle", variant="linear").simulate(
        p, mass_kg=M1, speed_mps=V1, mass2_kg=M2, scheme="verlet", duration=0.3)
    b, t = r.bodies
    me = M1 * M2 / (M1 + M2)
    keq = 8e5 * 4e5 / 1.2e6
    assert r.max_crush_m == pytest.approx(V1 * np.sqrt(me / keq), rel=1e-4)
    # elastic impact of two masses: the bullet leaves at (M1 - M2)/(M1 + M2) v1
    assert b.v[-1] == pytest.approx((M1 - M2) / (M1 + M2) * V1, rel=1e-4)
    # target own frame faces the bullet: it is pushed backwards at 2 M1/(M1+M2) v1
    assert t.v[-1] == pytest.approx(-2 * M1 / (M1 + M2) * V1, rel=1e-4)


def test_closing_speed_must_be_positive():
    from crashlpm.errors import InputError

    with pytest.raises(InputError, match="closing speed"):
        get_model("two-vehicle", variant="linear").simulate(
            {"bk": 1e5, "bc": 0, "tk": 1e5, "tc": 0}, mass_kg=1000, speed_mps=5.0,
            mass2_kg=1000, speed2_mps=-6.0)
