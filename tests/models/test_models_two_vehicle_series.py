"""Two-vehicle model: the exact series of two Kelvin elements through a massless node.

The independent solution is scipy's solve_ivp (Radau) on the same cars with a
small node mass ``mn`` between the fronts; as ``mn -> 0`` it tends to the
massless node, and the kernel's step error falls with ``dt``.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from crashlpm.models import get_model

M1, M2 = 1735.0, 1730.0          # the two cars of NHTSA test 7292
V1, V2 = 113.4 / 3.6, 0.0        # bullet at the closing speed, target parked
#: k_b / c_b = 20 1/s, k_t / c_t = 120 1/s: the combined element is not exact
P = {"bk": 8e5, "bc": 4e4, "tk": 6e5, "tc": 5e3}
T_END = 0.12


def _node_mass_solution(mn: float, t: np.ndarray, p=P):
    """Closing displacement, bullet crush and both cars' own velocities with a node of
    mass ``mn`` between the two (bilateral) Kelvin elements."""
    kb, cb, kt, ct = p["bk"], p["bc"], p["tk"], p["tc"]

    def rhs(_, y):
        x1, xn, x2, v1, vn, v2 = y   # ground frame, along the bullet's direction
        fb = kb * (x1 - xn) + cb * (v1 - vn)
        ft = kt * (xn - x2) + ct * (vn - v2)
        return [v1, vn, v2, -fb / M1, (fb - ft) / mn, ft / M2]

    rate_b = ct * (V1 + V2) / (cb + ct)        # the massless node's start
    sol = solve_ivp(rhs, (0.0, t[-1]), [0, 0, 0, V1, V1 - rate_b, -V2], method="Radau",
                    t_eval=t, rtol=1e-11, atol=1e-13)
    x1, xn, x2, v1, _vn, v2 = sol.y
    return x1 - x2, x1 - xn, v1, -v2


def _model(t, **kw):
    r = get_model("two-vehicle", variant="linear", contact="bilateral").simulate(
        kw.get("p", P), mass_kg=M1, speed_mps=V1, mass2_kg=M2, speed2_mps=V2, time=t)
    b, tg = r.bodies
    return b.extra["total_crush_m"], b.extra["crush_m"], b.v, tg.v


@pytest.mark.slow
def test_series_node_agrees_with_a_vanishing_node_mass_and_converges_with_the_step():
    errors = {}
    for dt in (1e-4, 5e-5, 2.5e-5):
        t = np.arange(round(T_END / dt) + 1) * dt
        got = _model(t)
        for mn in (1.0, 0.01):
            ref = _node_mass_solution(mn, t)
            errors[dt, mn] = max(float(np.max(np.abs(g - r))) for g, r in zip(got[:2], ref[:2]))
            errors[dt, mn, "v"] = max(float(np.max(np.abs(g - r)))
                                      for g, r in zip(got[2:], ref[2:]))
    # at 10 kHz the kernel is within 0.2 mm and 2 mm/s of the 0.01 kg node (crush ~1.2 m)
    assert errors[1e-4, 0.01] < 2e-4
    assert errors[1e-4, 0.01, "v"] < 2e-3
    # first order in the step (backward-Euler node): halving dt about halves the error
    assert errors[5e-5, 0.01] < 0.6 * errors[1e-4, 0.01]
    assert errors[2.5e-5, 0.01] < 0.6 * errors[5e-5, 0.01]
    # and a heavier node is further from the massless one
    assert errors[2.5e-5, 1.0] > 2 * errors[2.5e-5, 0.01]


def test_combined_element_is_not_the_series_when_time_constants_differ():
    """kb/cb != kt/ct: the papers' combined element kb kt/(kb+kt), cb ct/(cb+ct) misses the
    bullet's crush share and each car's velocity by a lot."""
    dt = 1e-4
    t = np.arange(round(0.2 / dt) + 1) * dt
    r = get_model("two-vehicle", variant="linear").simulate(
        P, mass_kg=M1, speed_mps=V1, mass2_kg=M2, speed2_mps=V2, time=t)
    b, _ = r.bodies
    alpha, ub = b.extra["total_crush_m"], b.extra["crush_m"]
    me = M1 * M2 / (M1 + M2)
    one = get_model("kelvin-linear").simulate(
        {"k": 8e5 * 6e5 / 1.4e6, "c": 4e4 * 5e3 / 4.5e4}, mass_kg=me, speed_mps=V1, time=t)
    v1_combined = V1 + M2 / (M1 + M2) * (one.v - V1)
    assert np.max(np.abs(v1_combined - b.v)) > 1.0
    im = int(np.argmax(alpha))
    assert ub[im] == pytest.approx(0.403, abs=0.005)
    assert one.max_crush_m * 6e5 / 1.4e6 == pytest.approx(0.563, abs=0.005)


def test_pure_springs_in_series_close_form():
    """cb = ct = 0: the node is algebraic, the springs share one force and the
    closing motion is the effective-mass oscillator with kb kt / (kb + kt)."""
    p = {"bk": 8e5, "bc": 0.0, "tk": 6e5, "tc": 0.0}
    t = np.arange(1501) * 1e-4
    alpha, ub, _, _ = _model(t, p=p)
    me = M1 * M2 / (M1 + M2)
    w = np.sqrt(8e5 * 6e5 / 1.4e6 / me)
    np.testing.assert_allclose(alpha, V1 / w * np.sin(w * t), atol=2e-4 * V1 / w)
    np.testing.assert_allclose(ub, alpha * 6e5 / 1.4e6, atol=1e-12)


def test_one_damper_zero_the_pure_spring_carries_the_force():
    """cb = 0: the bullet's front is a pure spring, so the contact force is kb ub."""
    p = {"bk": 8e5, "bc": 0.0, "tk": 6e5, "tc": 5e3}
    r = get_model("two-vehicle", variant="linear").simulate(
        p, mass_kg=M1, speed_mps=V1, mass2_kg=M2, speed2_mps=V2, duration=0.15)
    b, _ = r.bodies
    touching = b.force > 0
    np.testing.assert_allclose(b.force[touching], 8e5 * b.extra["crush_m"][touching],
                               rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize("scheme", ["verlet", "euler-seed", "rk4"])
def test_momentum_to_round_off_with_a_parked_target(scheme):
    r = get_model("two-vehicle").simulate(
        get_model("two-vehicle").typical(), mass_kg=M1, speed_mps=V1, mass2_kg=M2,
        speed2_mps=0.0, scheme=scheme, duration=0.25)
    b, tg = r.bodies
    p = M1 * b.v - M2 * tg.v
    assert np.max(np.abs(p - M1 * V1)) < 1e-12 * M1 * V1
    # the parked target is pushed backward: negative in its own frame
    assert tg.v[0] == 0.0 and tg.v[-1] < -5.0


def test_rebound_and_restitution_do_not_depend_on_the_run_length():
    """Fronts that still touch at the end of a run: the run is continued to where they
    part, so a short run and a long one give one rebound (and say so)."""
    from crashlpm.analysis import run_metrics

    model = get_model("two-vehicle", variant="linear")
    p = {"bk": 3e5, "bc": 3e4, "tk": 3e5, "tc": 3e4}
    got = {}
    for dur in (0.15, 0.6):
        r = model.simulate(p, mass_kg=M1, speed_mps=15.0, mass2_kg=M2, speed2_mps=0.0,
                           duration=dur, dt=1e-4)
        got[dur] = run_metrics(r), r.bodies[0].force[-1]
    (short, f_short), (long, f_long) = got[0.15], got[0.6]
    assert f_short > 1e4 and f_long == 0.0       # still in contact at 0.15 s, apart at 0.6
    for a, b in zip(short, long):
        for k in ("rebound_velocity_mps", "delta_v_mps", "restitution"):
            assert a[k] == pytest.approx(b[k], rel=1e-9)
    assert any("the fronts part at" in n for n in short[0]["notes"])
    # momentum: M1 dv1 = M2 dv2 at separation
    assert M1 * short[0]["delta_v_mps"] == pytest.approx(M2 * short[1]["delta_v_mps"], rel=1e-9)
