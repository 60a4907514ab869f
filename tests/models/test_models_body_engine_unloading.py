"""Body-engine model's elasto-plastic barrier springs against closed forms and balances.

With the mounts cut (``mk = mc = 0``) and no damping, body and engine are two
independent masses into the barrier, each on a linear loading curve: the body
crushes to ``xm = v0 sqrt(mb / k)`` and leaves at ``v0 sqrt(k / ku)`` with the
set ``xm (1 - k / ku)``; the engine, after its gap, deforms its element to
``dm = v0 sqrt(me / ek)`` and leaves at ``v0 / sqrt(r)`` (``r = eku_ratio``)
with the set ``dm (1 - 1 / r)``. With an elastic mount the energy lost is the
area between each loading curve and its unloading line.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from crashlpm.analysis import run_metrics
from crashlpm.models import get_model, model_for_parameters

M, V0 = 1600.0, 15.6
K, KU, KE, R, GAP = 6.0e5, 2.4e6, 1.5e6, 4.0, 0.3
CUT = {"k": K, "c": 0.0, "ek": KE, "ec": 0.0, "eg": GAP, "mk": 0.0, "mc": 0.0, "ku": KU,
       "eku_ratio": R}


def _run(params, scheme="rk4", dt=1.0e-5, duration=0.3, **options):
    m = get_model("body-engine", variant="linear", **options)
    return m, m.simulate(params, mass_kg=M, speed_mps=V0, dt=dt, duration=duration,
                         scheme=scheme)


def _separation(x, force):
    im = int(np.argmax(x))
    return im + int(np.argmax(force[im:] <= 0.0))


def test_cut_mounts_give_each_mass_its_own_restitution_and_set():
    _, r = _run(CUT)
    b, e = r.bodies
    xm = V0 * math.sqrt(b.mass_kg / K)
    dm = V0 * math.sqrt(e.mass_kg / KE)
    assert b.x.max() == pytest.approx(xm, rel=1e-6)
    assert b.v[-1] == pytest.approx(-V0 * math.sqrt(K / KU), rel=1e-6)
    assert b.x[_separation(b.x, b.force)] == pytest.approx(xm * (1 - K / KU), abs=2 * V0 * 1e-5)
    assert e.x.max() - GAP == pytest.approx(dm, rel=1e-6)
    assert e.v[-1] == pytest.approx(-V0 / math.sqrt(R), rel=1e-6)
    d = e.x - GAP
    assert d[_separation(d, e.force)] == pytest.approx(dm * (1 - 1 / R), abs=2 * V0 * 1e-5)
    # the energy each spring gives back is Sm^2 / (2 ku)
    assert 0.5 * b.mass_kg * b.v[-1] ** 2 == pytest.approx((K * xm) ** 2 / (2 * KU), rel=1e-6)
    # the model's permanent set and the metric agree with the closed form
    met = run_metrics(r)[0]
    assert met["permanent_crush_m"] == pytest.approx(xm * (1 - K / KU), abs=2 * V0 * 1e-5)


def test_permanent_set_in_the_objective_terms_is_the_closed_form():
    from crashlpm.models import Reference

    m = get_model("body-engine", variant="linear")
    t = np.arange(3001) * 1e-4
    z = np.zeros((2, t.size))
    ref = Reference.from_arrays(t, a=z, v=z, x=z, window=(0.0, 0.3))
    P = np.vstack([m.vector(CUT), m.vector({**CUT, "ku": 2 * KU})])
    terms = m.objective(P, ref, mass_kg=M, speed_mps=V0, scheme="verlet")
    xm = V0 * math.sqrt(0.8 * M / K)
    np.testing.assert_allclose(terms.permanent_set_m, [xm * (1 - K / KU), xm * (1 - K / (2 * KU))],
                               rtol=2e-3)


def test_energy_lost_is_the_area_between_curves_and_unloading_lines():
    """Undamped, elastic mount: initial kinetic energy = final kinetic energy + the
    mount's spring energy + what each barrier spring kept (loading area minus the
    line's Sm^2 / (2 ku))."""
    p = {**CUT, "mk": 4.0e5}
    _, r = _run(p, duration=0.4)
    b, e = r.bodies
    assert b.force[-1] == 0.0 and e.force[-1] == 0.0
    xm = b.x.max()
    dm = e.x.max() - GAP
    kept = (0.5 * K * xm**2 - (K * xm) ** 2 / (2 * KU)
            + 0.5 * KE * dm**2 - (KE * dm) ** 2 / (2 * R * KE))
    end = (0.5 * b.mass_kg * b.v[-1] ** 2 + 0.5 * e.mass_kg * e.v[-1] ** 2
           + 0.5 * p["mk"] * (e.x[-1] - b.x[-1]) ** 2)
    assert end + kept == pytest.approx(0.5 * M * V0 * V0, rel=1e-6)
    assert kept > 0.5 * 0.5 * M * V0 * V0   # most of the energy stays in the crushed front


def test_barrier_impulse_equals_the_momentum_lost_with_plastic_springs():
    m = get_model("body-engine")
    r = m.simulate(m.typical(), mass_kg=1719.0, speed_mps=15.86, duration=0.25)
    b, e = r.bodies
    impulse = np.trapezoid(b.force + e.force, r.t)
    lost = -(b.mass_kg * (b.v[-1] - b.v[0]) + e.mass_kg * (e.v[-1] - e.v[0]))
    assert impulse == pytest.approx(lost, rel=1e-9)


def test_kernel_forces_follow_the_hysteresis_rule_along_their_own_paths():
    """The mount pulls the struck engine back and pushes it on again, so its element
    unloads and reloads along the line while in contact: the kernel's front and
    engine forces are the elasto-plastic rule applied to their own paths."""
    p = {**CUT, "mk": 1.0e6}
    _, r = _run(p, scheme="verlet", dt=1e-5)
    b, e = r.bodies
    for u, f, k, ku in ((b.x, b.force, K, KU), (e.x - GAP, e.force, KE, R * KE)):
        um = sm = 0.0
        rule = np.empty_like(u)
        for i, ui in enumerate(u):
            if ui >= um:
                um, sm = ui, k * ui
                rule[i] = max(sm, 0.0)
            else:
                rule[i] = max(sm + ku * (ui - um), 0.0) if ui >= 0 else 0.0
        np.testing.assert_allclose(f, rule, rtol=1e-9, atol=1e-6 * np.abs(f).max())
    d = e.x - GAP
    below = (d < np.maximum.accumulate(d) - 1e-4) & (e.force > 0)
    assert (below[1:] & (np.diff(d) > 0)).sum() > 100   # reloading in contact


def test_elastic_option_returns_all_the_energy_and_old_files_load_elastic():
    p = {k: v for k, v in CUT.items() if k not in ("ku", "eku_ratio")}
    m, r = _run(p, unloading=None)
    assert m.parameter_names == ("k", "c", "ek", "ec", "eg", "mk", "mc")
    b, e = r.bodies
    assert b.v[-1] == pytest.approx(-V0, rel=1e-6) and e.v[-1] == pytest.approx(-V0, rel=1e-6)
    assert model_for_parameters("body-engine", p).unloading is None
    assert model_for_parameters("body-engine", CUT).unloading == "plastic"
    assert get_model("body-engine").unloading == "plastic"
    with pytest.raises(ValueError, match="unloading"):
        get_model("body-engine", unloading="rigid")


def test_unloading_parameters_are_checked():
    m = get_model("body-engine", variant="linear")
    with pytest.raises(ValueError, match="eku_ratio"):
        m.simulate({**CUT, "eku_ratio": 0.5}, mass_kg=M, speed_mps=V0, duration=0.01)


def test_one_permanent_set_for_the_search_the_polish_and_the_report():
    """With a damper on the front the spring's own set xm - Sm/ku is not where the front
    leaves the barrier (it still carries the damper's pull c|v| there); the search's
    value, the least-squares polish's and the report's are one: the body's crush when
    the front force first returns to zero."""
    from crashlpm.calibrate.problem import permanent_crush_rows
    from crashlpm.models import Reference

    p = {**CUT, "c": 3.0e4, "mk": 3.0e5, "mc": 3.0e3}
    m = get_model("body-engine", variant="linear")
    t = np.arange(4001) * 1e-4
    z = np.zeros((2, t.size))
    ref = Reference.from_arrays(t, a=z, v=z, x=z, window=(0.0, 0.4))
    terms = m.objective(m.vector(p)[None], ref, mass_kg=M, speed_mps=V0, scheme="verlet")
    r = m.simulate(p, mass_kg=M, speed_mps=V0, time=t, scheme="verlet")
    b = r.bodies[0]
    report = run_metrics(r)[0]["permanent_crush_m"]
    polish = permanent_crush_rows(b.x[None], b.force[None])[0]
    search = terms.permanent_set_m[0]
    assert search == pytest.approx(polish, abs=1e-9)
    assert report == pytest.approx(polish, abs=V0 * 1e-4)   # the report takes the sample
    xm = b.x.max()
    spring_set = xm - K * xm / KU
    assert search - spring_set > 5e-3     # the former closed form was off by this much
