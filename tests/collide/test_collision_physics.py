"""A head-on of two barrier fronts against what can be derived: closed forms, limits,
balances, an independent solve_ivp integration, convergence in dt."""

from __future__ import annotations

import math

import numpy as np
import pytest
from collide_helpers import front_fit, linear_fit
from scipy.integrate import solve_ivp

import crashlpm
from crashlpm.models import get_model
from crashlpm.models.collision import front_of, run_collision
from crashlpm.models.kernel_collision import front_force


def _barrier(fit: dict, speed_kmh: float, dt: float = 1e-4) -> dict:
    """The barrier fit's own prediction at ``speed_kmh``: its metrics."""
    row = crashlpm.load_fit(fit).predict(speeds_kmh=[speed_kmh], dt_s=dt).rows[0]
    return row.metrics


def test_two_linear_springs_in_series_are_the_effective_spring():
    ka, kb, ma, mb = 8.0e5, 2.0e5, 1200.0, 1800.0
    va, vb = 40 / 3.6, 25 / 3.6
    col = crashlpm.collide(linear_fit(ka), linear_fit(kb), speed_kmh=40, speed2_kmh=25,
                           mass_kg=ma, mass2_kg=mb, dt_s=2e-5)
    keff, me, vc = ka * kb / (ka + kb), ma * mb / (ma + mb), va + vb
    w = math.sqrt(keff / me)
    m = col.metrics
    assert m["max_crush_m"] == pytest.approx(vc / w, rel=1e-6)
    assert m["time_of_max_crush_s"] == pytest.approx(math.pi / (2 * w), abs=2e-5)
    assert m["separation_time_s"] == pytest.approx(math.pi / w, abs=4e-5)
    # the springs' split: each front's crush is F / k, the same force in both
    a, b = col.vehicles
    assert a.metrics["max_crush_m"] == pytest.approx(kb / (ka + kb) * vc / w, rel=1e-6)
    assert b.metrics["max_crush_m"] == pytest.approx(ka / (ka + kb) * vc / w, rel=1e-6)
    # elastic: the closing speed comes back reversed; each car's delta-V by momentum
    assert m["restitution"] == pytest.approx(1.0, abs=1e-4)
    assert a.metrics["delta_v_mps"] == pytest.approx(-2 * mb / (ma + mb) * vc, rel=1e-4)
    assert b.metrics["delta_v_mps"] == pytest.approx(-2 * ma / (ma + mb) * vc, rel=1e-4)
    assert m["common_velocity_mps"] == pytest.approx((ma * va - mb * vb) / (ma + mb), rel=1e-9)
    # all the relative kinetic energy is in the springs at the largest crush
    e_peak = a.metrics["energy_peak_j"] + b.metrics["energy_peak_j"]
    assert e_peak == pytest.approx(0.5 * me * vc ** 2, rel=1e-6)


def test_equal_cars_head_on_are_each_into_a_rigid_wall():
    fit = front_fit()
    col = crashlpm.collide(fit, fit, speed_kmh=50, speed2_kmh=50, band=False)
    wall = _barrier(fit, 50)
    for car in col.vehicles:
        assert car.metrics["max_crush_m"] == pytest.approx(wall["max_crush_m"], rel=2e-4)
        assert car.metrics["delta_v_mps"] == pytest.approx(wall["delta_v_mps"], abs=0.01)
        assert car.metrics["peak_accel_g"] == pytest.approx(wall["peak_accel_g"], rel=5e-3)
        assert car.metrics["crush_share"] == pytest.approx(0.5, abs=1e-6)
    assert col.metrics["max_crush_m"] == pytest.approx(2 * wall["max_crush_m"], rel=2e-4)
    assert col.metrics["common_velocity_mps"] == pytest.approx(0.0, abs=1e-9)


def test_a_parked_car_of_very_large_mass_and_rigid_front_is_the_barrier():
    fit = front_fit(rate="cowper-symonds+viscous", c=4.0e3)
    # a front whose force at zero crush (1e9 N) is beyond anything the car can put on
    # it: rigid, it never crushes
    wall = front_fit(scale=1.0e4, mass_kg=1.0e9)
    col = crashlpm.collide(fit, wall, speed_kmh=56, speed2_kmh=0, band=False)
    own = _barrier(fit, 56)
    a, b = col.vehicles
    assert a.metrics["max_crush_m"] == pytest.approx(own["max_crush_m"], rel=2e-4)
    assert a.metrics["delta_v_mps"] == pytest.approx(own["delta_v_mps"], abs=0.01)
    assert a.metrics["rebound_velocity_mps"] == pytest.approx(own["rebound_velocity_mps"],
                                                              abs=0.01)
    assert a.metrics["peak_accel_g"] == pytest.approx(own["peak_accel_g"], rel=5e-3)
    assert b.metrics["max_crush_m"] < 1e-9         # the wall's front stays rigid
    assert abs(b.metrics["delta_v_mps"]) < 1e-4   # and the wall hardly moves


#: a damping line whose force c(v) v rises with the rate at every rate, the rebound's
#: too (a line extrapolated below zero rate falls there unless it is flat)
_DAMPER = {"c1": 8.0e3, "c2": 8.0e3, "c3": 8.0e3, "c4": 8.0e3}


def _front_a():
    """Front-structure with a rate factor."""
    fa = get_model("front-structure", segments=6, rate="cowper-symonds")
    return front_of(fa, fa.vector(front_fit()["parameters"])[None])


def _front_b(kind: str = "kelvin-piecewise"):
    """A plastic Kelvin piecewise front (a rising damper), or a front-structure 1.8
    times as strong as :func:`_front_a`."""
    if kind == "front-structure":
        fa = get_model("front-structure", segments=6, rate="cowper-symonds")
        return front_of(fa, fa.vector(front_fit(scale=1.8)["parameters"])[None])
    fb = get_model("kelvin-piecewise", breakpoints=2, unloading="plastic")
    pb = dict(fb.typical(), k1=8e5, k2=1.2e6, k3=1.6e6, k4=2.0e6, ku_ratio=6.0, **_DAMPER)
    return front_of(fb, fb.vector(pb)[None])


def _pair(dt: float, duration: float = 0.25, kind: str = "kelvin-piecewise"):
    """Car a (1500 kg, 18 m/s) against car b, 2.1 times as heavy (3150 kg, 12 m/s)."""
    return run_collision(_front_a(), _front_b(kind), mass_kg=[1500.0, 3150.0],
                         speed_mps=[18.0, 12.0], dt=dt, duration=duration)


def test_momentum_is_conserved_to_round_off():
    b = _pair(1e-4)
    p = b.momentum()[0]
    assert np.abs(p - p[0]).max() <= 1e-9 * abs(p[0])
    # each car's own motion from its own mass: m_a a_a = m_b a_b = -F
    assert np.allclose(b.mass_kg[0, 0] * b.a[0, 0], -b.force[0], rtol=1e-12, atol=1e-6)
    assert np.allclose(b.mass_kg[1, 0] * b.a[1, 0], -b.force[0], rtol=1e-12, atol=1e-6)


def test_energy_lost_by_the_cars_is_the_work_done_on_the_fronts():
    for dt, tol in ((1e-4, 2e-4), (2.5e-5, 2e-5)):
        b = _pair(dt)
        m = b.mass_kg[:, 0]
        ke = 0.5 * (m[0] * b.w[0, 0] ** 2 + m[1] * b.w[1, 0] ** 2)
        work = b.energy_absorbed()[:, 0].sum(axis=0)
        assert np.abs(ke[0] - ke - work).max() <= tol * ke[0], dt
    # the plastic fronts keep most of it: the cars part with little energy of relative motion
    assert 0 < work[-1] < ke[0]


def test_converges_with_the_step():
    cms = [float(_pair(dt).mutual_crush[0].max()) for dt in (4e-4, 2e-4, 1e-4, 5e-5)]
    diffs = np.abs(np.diff(cms))
    assert diffs[0] < 2e-5 and (diffs[1:] < 2e-6).all()   # m: converged to a micron
    assert diffs[1] < 0.3 * diffs[0]                       # from 4e-4 s on: second order


def test_agrees_with_an_independent_solve_ivp_integration():
    """Two viscous fronts (force-crush table plus c u'): while both crush, the node's
    balance Fs_a(u_a) + c_a u_a' = Fs_b(alpha - u_a) + c_b (alpha' - u_a') is an ODE
    for u_a; integrate it with the cars' motion by Radau to tm."""
    fa = front_fit(rate="viscous", segments=4, c=6.0e3)
    fb = front_fit(rate="viscous", segments=4, scale=1.6, c=9.0e3, x4=0.6)
    ma, mb, va, vb = 1400.0, 2100.0, 15.0, 10.0
    col = crashlpm.collide(fa, fb, speed_kmh=va * 3.6, speed2_kmh=vb * 3.6, mass_kg=ma,
                           mass2_kg=mb, band=False, dt_s=2e-5)

    def table(fit):
        p = fit["parameters"]
        x = np.linspace(0.0, p["x4"], 5)
        f = np.array([p[f"f{i}"] for i in range(5)])
        slope = (f[-1] - f[-2]) / (x[-1] - x[-2])
        return lambda u: np.interp(u, x, f) + slope * max(u - x[-1], 0.0), p["c"]

    (sa, ca), (sb, cb) = table(fa), table(fb)

    def rhs(_t, y):
        xa, wa, xb, wb, ua = y
        alpha, rate = xa + xb, wa + wb
        ra = (sb(alpha - ua) - sa(ua) + cb * rate) / (ca + cb)
        force = sa(ua) + ca * ra
        return [wa, -force / ma, wb, -force / mb, ra]

    def front_a_rate(_t, y):   # both fronts crush until one's rate reaches zero
        return rhs(_t, y)[4]

    def front_b_rate(_t, y):
        return y[1] + y[3] - rhs(_t, y)[4]

    for ev in (front_a_rate, front_b_rate):
        ev.terminal, ev.direction = True, -1
    # from contact: both tables start at f0 > 0, so the split starts where the rates
    # balance it, (f0_b - f0_a + c_b vc) / (c_a + c_b)
    sol = solve_ivp(rhs, (0, 0.3), [0, va, 0, vb, 0], method="Radau", rtol=1e-10,
                    atol=1e-12, events=(front_a_rate, front_b_rate), max_step=1e-4)
    t1 = sol.t[-1]
    xa, wa, xb, wb, ua = sol.y[:, -1]
    assert 0.03 < t1 < col.metrics["time_of_max_crush_s"]   # most of the crush
    a, b = col.vehicles
    at = lambda q: float(np.interp(t1, a.t, q))   # noqa: E731
    assert at(a.crush) + at(b.crush) == pytest.approx(xa + xb, abs=2e-6)
    assert at(a.crush) == pytest.approx(ua, abs=2e-6)
    assert at(a.velocity) == pytest.approx(wa, abs=1e-4)
    assert at(b.velocity) == pytest.approx(wb, abs=1e-4)


@pytest.mark.parametrize("kind", ["front-structure", "kelvin-piecewise"])
def test_the_interface_balance_has_one_root(kind):
    """At states along a run, g(u) = F_a(u, (u - u_a)/h) - F_b(alpha - u, ...) over the
    bracket is non-decreasing and changes sign once (each front's force rises with its
    own crush rate)."""
    h = 1e-4
    b = _pair(h, kind=kind)
    front_a, front_b = _front_a(), _front_b(kind)
    u_grid = np.linspace(0.0, 1.0, 4001)
    for i in (5, 50, 200, 400):   # loading states: largest crush so far at the state
        ua, ub = float(b.u[0, 0, i]), float(b.u[1, 0, i])
        alpha = ua + ub + 0.5 * h * float(b.w[0, 0, i] + b.w[1, 0, i])
        u = u_grid * alpha
        fm = np.empty(1)
        front_force(front_a.par, front_a.kind, 0, np.array([ua]), np.zeros(1), ua, 0.0, fm)
        fm_a = float(fm[0])
        front_force(front_b.par, front_b.kind, 0, np.array([ub]), np.zeros(1), ub, 0.0, fm)
        fm_b = float(fm[0])
        fa_u, fb_u = np.empty_like(u), np.empty_like(u)
        front_force(front_a.par, front_a.kind, 0, u, (u - ua) / h, ua, fm_a, fa_u)
        front_force(front_b.par, front_b.kind, 0, alpha - u, (alpha - u - ub) / h, ub, fm_b,
                    fb_u)
        g = fa_u - fb_u
        assert (np.diff(g) >= -1e-6 * np.abs(g).max()).all(), i
        assert g[0] <= 0 <= g[-1]
        assert np.count_nonzero(np.diff(np.sign(g[np.abs(g) > 1e-9])) != 0) == 1, i


def test_a_damper_whose_force_falls_with_the_rate_is_named():
    """crashlpm's typical piecewise damping line falls (c1 > c4): its force c(v) v
    falls above some rate, the interface balance may then have several roots, and
    the collision says so."""
    fb = get_model("kelvin-piecewise", breakpoints=2, unloading="plastic")
    falling = {"model": "kelvin-piecewise", "model_options": fb.options(),
               "parameters": dict(fb.typical(), ku_ratio=6.0), "mass_kg": 1500.0,
               "speed_kmh": 56.0}
    col = crashlpm.collide(front_fit(), falling, speed_kmh=40, speed2_kmh=40, band=False)
    assert any("falls with its crush rate" in w and "car b" in w for w in col.warnings)
    rising = dict(falling, parameters=dict(falling["parameters"], **_DAMPER))
    col = crashlpm.collide(front_fit(), rising, speed_kmh=40, speed2_kmh=40, band=False)
    assert not any("falls with its crush rate" in w for w in col.warnings)
