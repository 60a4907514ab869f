"""Vehicle-occupant model: slack, restraint that only pulls, limits."""

from __future__ import annotations

import numpy as np
import pytest

from crashlpm.models import get_model

M1, M2, V0 = 1500.0, 78.0, 56.5 / 3.6
P = {"k": 3.0e5, "kn": 2.0e6, "c": 2.0e4, "cn": 20.0, "rk": 6.0e4, "rc": 1.5e3}


def test_without_restraint_the_occupant_flies_on_and_the_vehicle_is_a_kelvin_model():
    p = dict(P, rk=0.0, rc=0.0)
    r = get_model("occupant").simulate(p, mass_kg=M1, speed_mps=V0, mass2_kg=M2)
    veh, occ = r.bodies
    np.testing.assert_allclose(occ.v, V0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(occ.x, V0 * r.t, rtol=1e-12)
    alone = get_model("kelvin-cubic").simulate({k: P[k] for k in ("k", "kn", "c", "cn")},
                                               mass_kg=M1, speed_mps=V0)
    np.testing.assert_allclose(veh.x, alone.x, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("rule", ["offset", "seed"])
def test_restraint_acts_only_once_the_slack_is_taken_up(rule):
    slack = 0.08
    # (rk4 evaluates the force at the stored state, so it can be recomputed exactly)
    r = get_model("occupant", slack_m=slack, slack_rule=rule).simulate(
        P, mass_kg=M1, speed_mps=V0, mass2_kg=M2, scheme="rk4")
    veh, occ = r.bodies
    s = occ.x - veh.x
    assert (occ.force[s < slack] == 0).all()
    engaged = s >= slack
    first = int(np.argmax(engaged))
    # until the slack is taken up the occupant flies on at the impact speed
    assert first > 10
    np.testing.assert_allclose(occ.v[:first], V0, atol=1e-9)
    assert (occ.force[engaged] >= 0).all() and occ.force[first] > 0
    if rule == "offset":
        # the belt stretches by s - slack: its force starts from (almost) zero, the
        # damper's part limited to the spring's (continuous at engagement)
        spring = P["rk"] * (s[first] - slack)
        assert spring < 0.05 * P["rk"] * slack
        assert occ.force[first] == pytest.approx(2.0 * spring, rel=1e-9)
    else:
        spring = occ.force[first] - P["rc"] * (occ.v[first] - veh.v[first])
        # the seed's printed form kr * s: a jump of kr * slack at engagement
        assert spring == pytest.approx(P["rk"] * s[first], rel=1e-9)
        assert spring >= P["rk"] * slack


def test_belt_only_pulls_unless_bilateral():
    p = dict(P, rc=2.0e4)          # strong damper: would push during the occupant's rebound
    tension = get_model("occupant").simulate(p, mass_kg=M1, speed_mps=V0, mass2_kg=M2,
                                            duration=0.3)
    both = get_model("occupant", contact="bilateral").simulate(
        p, mass_kg=M1, speed_mps=V0, mass2_kg=M2, duration=0.3)
    assert (tension.bodies[1].force >= 0).all()
    assert both.bodies[1].force.min() < 0
    # the vehicle's barrier force never pulls either, in the default contact
    assert (tension.bodies[0].force >= 0).all()


def test_impulse_balance_of_the_two_masses():
    """m1 dv1 + m2 dv2 = -integral of the barrier force (the restraint is internal)."""
    from scipy.integrate import trapezoid

    r = get_model("occupant", slack_m=0.03).simulate(P, mass_kg=M1, speed_mps=V0,
                                                   mass2_kg=M2, dt=1e-5, scheme="rk4")
    veh, occ = r.bodies
    dp = M1 * (veh.v[-1] - V0) + M2 * (occ.v[-1] - V0)
    impulse = trapezoid(veh.force, r.t)
    assert dp == pytest.approx(-impulse, rel=1e-4)
    # the excursion reported is x2 - x1
    np.testing.assert_allclose(occ.extra["excursion_m"], occ.x - veh.x)


def test_piecewise_occupant_runs_with_one_and_two_breakpoints():
    for bp in (1, 2):
        m = get_model("occupant", variant="piecewise", breakpoints=bp, slack_m=0.05)
        r = m.simulate(m.typical(), mass_kg=M1, speed_mps=V0, mass2_kg=M2)
        veh, occ = r.bodies
        assert not (r.diverged or r.nonfinite)
        # the occupant moves further than the vehicle and both are stopped by 0.2 s
        assert occ.x.max() > veh.x.max() > 0.3
        assert veh.v[-1] < 0 and occ.v[-1] < 0
