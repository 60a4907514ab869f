"""Energy balance of the nonlinear models and the plastic unloading rule.

Kinetic energy in = kinetic energy now + spring energy stored + energy the
damper dissipated. The spring energy is the integral of the model's own
force-crush curve, by quadrature independent of the trajectory; the damper
work integrates the simulated damper force against the velocity.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from crashlpm.models import get_model

M, V0 = 1739.0, 15.56
PIECEWISE = {"k1": 2.0e5, "k2": 6.0e5, "k3": 9.0e5, "k4": 2.0e6, "x1": 0.15, "x2": 0.4,
             "x3": 0.75, "c1": 6.0e4, "c2": 4.0e4, "c3": 1.5e4, "c4": 5.0e3, "v1": 4.0,
             "v2": 9.0, "v3": 15.56}
CUBIC = {"k": 2.0e5, "kn": 3.0e6, "c": 1.5e4, "cn": 40.0}


def _spring_energy(model, p, x, breaks=()):
    """U(x) = integral of the loading curve k(u) u from 0, on a fine grid of its own
    (breakpoints included, so the trapezoid rule is exact to ~1e-10)."""
    top = max(float(np.max(x)), 1e-9)
    grid = np.unique(np.concatenate([np.linspace(0.0, top, 200001),
                                     [b for b in breaks if b < top]]))
    table = cumulative_trapezoid(model.spring_force(p, grid), grid, initial=0.0)
    return np.interp(x, grid, table)


@pytest.mark.parametrize("name, params, breaks", [
    ("kelvin-piecewise", PIECEWISE, (0.15, 0.4)),
    ("kelvin-cubic", CUBIC, ()),
])
@pytest.mark.parametrize("scheme", ["verlet", "rk4"])
def test_energy_balance_nonlinear(name, params, breaks, scheme):
    model = get_model(name)
    r = model.simulate(params, mass_kg=M, speed_mps=V0, dt=2e-5, duration=0.2, scheme=scheme)
    # up to the end of contact (force > 0), where the spring still holds energy
    n = int(np.argmax(r.force <= 0)) if (r.force <= 0).any() else r.t.size
    t, x, v, f = r.t[:n], r.x[:n], r.v[:n], r.force[:n]
    ke0 = 0.5 * M * V0 ** 2
    spring = _spring_energy(model, params, x, breaks)
    fdamp = f - model.spring_force(params, x)
    dissipated = cumulative_trapezoid(fdamp * v, t, initial=0.0)
    ke = 0.5 * M * v ** 2
    balance = ke + spring + dissipated
    assert np.max(np.abs(balance - ke0)) / ke0 < 2e-4
    # and the damper took a real share of it (the check is not vacuous)
    assert dissipated[-1] > 0.2 * ke0
    assert spring.max() > 0.2 * ke0


def test_undamped_piecewise_spring_conserves_energy_and_rebounds_elastically():
    model = get_model("kelvin-piecewise")
    p = dict(PIECEWISE, c1=0.0, c2=0.0, c3=0.0, c4=0.0)
    r = model.simulate(p, mass_kg=M, speed_mps=V0, dt=1e-4, duration=0.25, scheme="verlet")
    n = int(np.argmax(r.x < 0))
    spring = _spring_energy(model, p, r.x[:n], (0.15, 0.4))
    total = 0.5 * M * r.v[:n] ** 2 + spring
    ke0 = 0.5 * M * V0 ** 2
    assert np.max(np.abs(total - ke0)) / ke0 < 1e-4
    # elastic: the car leaves at the speed it came with
    assert r.v[-1] == pytest.approx(-V0, rel=1e-4)


@pytest.mark.parametrize("ratio", [1.0, 4.0, 9.0])
def test_plastic_unloading_returns_one_over_r_of_the_energy(ratio):
    """Linear loading spring, no damper: Fm xm / 2 = m v0^2 / 2 goes in, the unloading
    line of slope r Fm / xm gives back Fm xm / (2 r): rebound v0 / sqrt(r), permanent
    set xm (1 - 1/r)."""
    model = get_model("kelvin-linear", unloading="plastic")
    k = 8.0e5
    r = model.simulate({"k": k, "c": 0.0, "ku_ratio": ratio}, mass_kg=M, speed_mps=V0,
                       dt=1e-5, duration=0.3, scheme="verlet")
    xm = V0 * math.sqrt(M / k)
    assert r.max_crush_m == pytest.approx(xm, rel=1e-5)
    assert r.v[-1] == pytest.approx(-V0 / math.sqrt(ratio), rel=1e-4)
    gone = r.force <= 0
    sep = int(np.argmax(gone & (r.t > 0.01)))
    assert r.x[sep] == pytest.approx(xm * (1.0 - 1.0 / ratio), abs=V0 * 2e-5 + 1e-6)


def test_plastic_unloading_reduces_rebound_of_the_piecewise_model():
    elastic = get_model("kelvin-piecewise").simulate(PIECEWISE, mass_kg=M, speed_mps=V0)
    plastic = get_model("kelvin-piecewise", unloading="plastic").simulate(
        dict(PIECEWISE, ku_ratio=5.0), mass_kg=M, speed_mps=V0)
    # same loading branch, so the same maximum crush
    assert plastic.max_crush_m == pytest.approx(elastic.max_crush_m, rel=1e-12)
    assert abs(plastic.v[-1]) < abs(elastic.v[-1])
    # permanent set: the car leaves the barrier with crush left
    sep = int(np.argmax((plastic.force <= 0) & (plastic.t > 0.02)))
    assert plastic.x[sep] > 0.5 * plastic.max_crush_m


def test_energy_balance_occupant_model():
    """Two bodies: KE in = KE now + both springs + both dampers."""
    model = get_model("occupant", slack_m=0.0)
    p = {"k": 3.0e5, "kn": 2.0e6, "c": 2.0e4, "cn": 20.0, "rk": 6.0e4, "rc": 1.5e3}
    m1, m2 = 1500.0, 80.0
    r = model.simulate(p, mass_kg=m1, speed_mps=V0, mass2_kg=m2, dt=2e-5, duration=0.08,
                       scheme="rk4")
    veh, occ = r.bodies
    t = r.t
    x1, v1, x2, v2 = veh.x, veh.v, occ.x, occ.v
    s, sd = x2 - x1, v2 - v1
    assert (veh.force > 0).all() and (occ.force[1:] > 0).all()  # in contact throughout
    u_str = 0.5 * p["k"] * x1 ** 2 + 0.25 * p["kn"] * x1 ** 4
    u_rest = 0.5 * p["rk"] * s ** 2
    d_str = cumulative_trapezoid((p["c"] * v1 + p["cn"] * v1 ** 3) * v1, t, initial=0.0)
    # the belt's damper force is limited to its spring force (continuous engagement)
    fs = p["rk"] * s
    d_rest = cumulative_trapezoid(np.clip(p["rc"] * sd, -fs, fs) * sd, t, initial=0.0)
    ke = 0.5 * m1 * v1 ** 2 + 0.5 * m2 * v2 ** 2
    ke0 = 0.5 * (m1 + m2) * V0 ** 2
    balance = ke + u_str + u_rest + d_str + d_rest
    assert np.max(np.abs(balance - ke0)) / ke0 < 1e-5
