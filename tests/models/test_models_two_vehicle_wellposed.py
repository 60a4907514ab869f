"""Two-vehicle model: damper forces non-decreasing in rate make the series node unique.

The seed's published lines (Munyazikwiye et al. 2017a, a Caravan into a Neon)
have damping coefficients that fall so steeply that the force ``c(v) v``
falls with the rate; crashlpm limits them (crashlpm.models.damper). Checked
here: the rule itself, the uniqueness of the node's rate, convergence in
the step, and an independent solution (scipy solve_ivp, the node as an
algebraic constraint solved by a bracketed root at every evaluation).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from two_vehicle_lines import M1, M2, PW, V1, V2

from crashlpm.models import get_model
from crashlpm.models.damper import monotone_damping


def _coefficients(params, extrapolation="linear"):
    model = get_model("two-vehicle")
    P = model.matrix(params)
    nb = len(model.bullet.specs)
    return (model.bullet.coefficients(P[:, :nb], extrapolation=extrapolation),
            model.target.coefficients(P[:, nb:], extrapolation=extrapolation))


@pytest.mark.parametrize("extrapolation", ["linear", "hold"])
def test_damper_force_never_falls_and_a_rising_line_is_unchanged(extrapolation):
    rng = np.random.default_rng(3)
    model = get_model("two-vehicle")
    el = model.bullet
    v = np.linspace(-10.0, 120.0, 13001)
    base = model.vector(model.typical())[:len(el.specs)]
    for _ in range(40):
        cols = base.copy()
        names = el.names
        # damping points in any order of size (falling lines included), speeds sorted
        ci = [i for i, s in enumerate(names) if s.startswith("bc")]
        cols[ci] = rng.uniform(0.0, 1e5, len(ci))
        vi = [i for i, s in enumerate(names) if s.startswith("bv")]
        cols[vi] = np.sort(rng.uniform(0.5, 40.0, len(vi)))
        raw = el.coefficients(cols[None], extrapolation=extrapolation)
        got = monotone_damping(raw)
        force = got.damping(v) * v
        assert np.all(np.diff(force) >= -1e-9 * np.max(np.abs(force)))
        assert np.all(got.damping(v) >= 0.0)
        # the line through the first point is kept: the force at zero rate is zero and
        # its first slope is the raw coefficient at rest
        assert got.damping(0.0) == pytest.approx(raw.damping(0.0), rel=1e-12)
    # a line that rises everywhere (from zero rate on) is left as it is
    rising = dict(PW, bc1=1e4, bc2=2e4, bc3=3e4, bc4=3.5e4)
    cb, _ = _coefficients(rising)
    w = np.linspace(0.0, 80.0, 801)
    np.testing.assert_array_equal(monotone_damping(cb).damping(w), cb.damping(w))


def test_the_published_lines_would_have_several_node_rates_and_now_have_one():
    """At contact (springs unloaded) the node's rate r solves Db(r) = Dt(vc - r)."""
    cb, ct = _coefficients(PW)
    vc = V1 + V2
    r = np.linspace(0.0, vc, 20001)

    def roots(b, t):
        g = b.damping(r) * r - t.damping(vc - r) * (vc - r)
        return int(np.sum(np.sign(g[1:]) != np.sign(g[:-1])))

    assert roots(cb, ct) == 5
    assert roots(monotone_damping(cb), monotone_damping(ct)) == 1


def _run(dt, params=PW, contact="compression", t_end=0.2):
    t = np.arange(round(t_end / dt) + 1) * dt
    r = get_model("two-vehicle", contact=contact).simulate(
        params, mass_kg=M1, speed_mps=V1, mass2_kg=M2, speed2_mps=V2, time=t)
    return t, r


def test_mutual_crush_and_peak_converge_with_the_step():
    got = {}
    for dt in (8e-5, 4e-5, 2e-5):
        _, r = _run(dt)
        got[dt] = (r.max_crush_m, float(np.max(np.abs(r.bodies[0].a))))
    cm = [c for c, _ in got.values()]
    peak = [p for _, p in got.values()]
    assert max(cm) - min(cm) < 2e-3
    assert (max(peak) - min(peak)) / max(peak) < 0.02
    assert 0.5 < cm[-1] < 1.6   # the cars did crush each other


@pytest.mark.slow
def test_node_as_an_algebraic_constraint_with_solve_ivp():
    """Independent DAE solution: state (alpha, alpha', ub); at every evaluation the
    node's rate is the bracketed root of Sb(ub) + Db(r) = St(alpha - ub) + Dt(alpha' - r)
    (unique: both damper forces non-decreasing)."""
    cb, ct = get_model("two-vehicle").fronts(PW)
    me = M1 * M2 / (M1 + M2)

    def spring(c, u):
        return float(c.stiffness(u)[()] * u)

    def damper(c, r):
        return float(c.damping(r)[()] * r)

    def node_rate(alpha, dalpha, ub):
        q = spring(ct, alpha - ub) - spring(cb, ub)
        g = lambda r: damper(cb, r) - damper(ct, dalpha - r) - q  # noqa: E731
        lo, hi = -50.0, 50.0 + abs(dalpha)
        return brentq(g, lo, hi, xtol=1e-13, rtol=1e-14)

    def rhs(_, y):
        alpha, dalpha, ub = y
        r = node_rate(alpha, dalpha, ub)
        f = spring(cb, ub) + damper(cb, r)
        return [dalpha, -f / me, r]

    # bilateral contact: the node stays closed, the DAE holds over the whole run
    dt = 2e-5
    t, res = _run(dt, contact="bilateral", t_end=0.1)
    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, V1 + V2, 0.0], method="LSODA", t_eval=t,
                    rtol=1e-9, atol=1e-11)
    assert sol.success
    b = res.bodies[0]
    alpha, ub = b.extra["total_crush_m"], b.extra["crush_m"]
    assert np.max(np.abs(alpha - sol.y[0])) < 1e-3
    assert np.max(np.abs(ub - sol.y[2])) < 2e-3
    # contact force: within 2 % of its peak
    force = -me * np.gradient(sol.y[1], t)
    assert np.max(np.abs(b.force[5:-5] - force[5:-5])) < 0.02 * np.max(b.force)


def test_spring_force_never_falls_up_to_the_line_end():
    from crashlpm.models.damper import monotone_stiffness

    rng = np.random.default_rng(5)
    model = get_model("two-vehicle")
    el = model.bullet
    names = el.names
    base = model.vector(model.typical())[:len(el.specs)]
    ki = [i for i, s in enumerate(names) if s[1] == "k"]
    xi = [i for i, s in enumerate(names) if s[1] == "x"]
    for _ in range(40):
        cols = base.copy()
        cols[ki] = rng.uniform(0.0, 2e6, len(ki))
        cols[xi] = np.sort(rng.uniform(0.05, 1.5, len(xi)))
        end = cols[xi[-1]]
        got = monotone_stiffness(el.coefficients(cols[None]), end)
        x = np.linspace(0.0, end, 5001)
        force = got.stiffness(x) * x
        assert np.all(np.diff(force) >= -1e-9 * np.max(force))
        assert got.stiffness(0.0) == pytest.approx(cols[ki[0]], rel=1e-12)


#: a fit of the vehicle-to-vehicle reference (bullet into a parked target at 56 km/h)
#: whose target line collapses between its own tested crush (0.40 m) and the line's end
#: at the mutual crush (0.58 m): 561 kN/m at 0.41 m, 1.4 kN/m at 0.58 m
COLLAPSING = {"bk1": 556202.1, "bk2": 21498.1, "bk3": 321085.9, "bk4": 443269.8, "bx1": 0.201,
              "bx2": 0.245, "bx3": 0.583, "bc1": 61480.8, "bc2": 1113.8, "bc3": 1755.7,
              "bc4": 276.2, "bv1": 8.474, "bv2": 9.616, "bv3": 15.556, "tk1": 501.2,
              "tk2": 632321.2, "tk3": 561246.5, "tk4": 1367.2, "tx1": 0.025, "tx2": 0.409,
              "tx3": 0.583, "tc1": 2466.9, "tc2": 1155.9, "tc3": 2308.5, "tc4": 1394.0,
              "tv1": 1.652, "tv2": 9.857, "tv3": 15.556}


def test_a_front_keeps_the_force_it_reached_beyond_its_tested_crush():
    """25 % above the calibration speed the collapsing target front let the mutual crush
    run to 1.78 m (the reference's truth: 0.75 m); kept level, it stays a front."""
    m = get_model("two-vehicle")
    r = m.simulate(COLLAPSING, mass_kg=1500.0, speed_mps=70 / 3.6, mass2_kg=1500.0,
                   speed2_mps=0.0, dt=1e-4, duration=0.3)
    assert 0.6 < r.max_crush_m < 0.9
    _, ct = m.fronts(COLLAPSING)
    assert ct.stiffness(0.583) * 0.583 >= ct.stiffness(0.409) * 0.409


#: NHTSA 7292's default two-vehicle fits: the former one (its damper forces fell with
#: the rate: 984 kN s/m at rest, 118 N s/m at 11.7 m/s) and the refit with the rule
V07292_FORMER = {
    "bk1": 125772, "bk2": 1152.21, "bk3": 9007.42, "bk4": 1.01119e+06, "bx1": 0.313653,
    "bx2": 0.684706, "bx3": 2.20054, "bc1": 983767, "bc2": 118.365, "bc3": 6466.44,
    "bc4": 448.45, "bv1": 11.6804, "bv2": 17.3452, "bv3": 31.5, "tk1": 214151,
    "tk2": 10985.4, "tk3": 19424, "tk4": 2407.86, "tx1": 0.211813, "tx2": 1.34878,
    "tx3": 2.20054, "tc1": 701.729, "tc2": 57641.2, "tc3": 11881.8, "tc4": 37505.5,
    "tv1": 9.84011, "tv2": 13.7242, "tv3": 31.5}
V07292_REFIT = {
    "bk1": 522.805, "bk2": 70158.1, "bk3": 476718, "bk4": 89358.6, "bx1": 0.533464,
    "bx2": 0.622294, "bx3": 2.20054, "bc1": 100.703, "bc2": 8338.65, "bc3": 2603.01,
    "bc4": 911.008, "bv1": 2.75073, "bv2": 15.5214, "bv3": 31.5, "tk1": 27051.2,
    "tk2": 5009.85, "tk3": 18890.9, "tk4": 9700.58, "tx1": 0.734567, "tx2": 1.19624,
    "tx3": 2.20054, "tc1": 8783.4, "tc2": 843.119, "tc3": 2816.2, "tc4": 117263,
    "tv1": 4.4941, "tv2": 14.8359, "tv3": 31.5}


@pytest.mark.parametrize("params", [V07292_FORMER, V07292_REFIT], ids=["former", "refit"])
def test_v07292_fits_converge_with_the_step(params):
    """1735 kg into a parked 1730 kg car at 113.4 km/h: Cm within 2 mm and the peak
    within 2 % from dt 8e-5 to 2e-5 (the former fit's node hopped: 37.3 to 41.6 g)."""
    m = get_model("two-vehicle")
    got = []
    for dt in (8e-5, 7.99999e-5, 4e-5, 2e-5):
        t = np.arange(round(0.3 / dt) + 1) * dt
        r = m.simulate(params, mass_kg=1735.0, speed_mps=31.5, mass2_kg=1730.0,
                       speed2_mps=0.0, time=t)
        got.append((r.max_crush_m, float(np.max(np.abs(r.bodies[0].a)))))
    cm = [c for c, _ in got]
    peak = [p for _, p in got]
    assert max(cm) - min(cm) < 2e-3
    assert (max(peak) - min(peak)) / max(peak) < 0.02
