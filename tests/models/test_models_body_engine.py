"""Body-engine model: impulse on the barrier, engine strike, recovery of known parameters."""

from __future__ import annotations

import numpy as np
import pytest

from crashlpm.analysis import barrier_force, run_metrics
from crashlpm.models import get_model
from crashlpm.signals.integrate import Kinematics

M, V0 = 1719.0, 57.09 / 3.6
TRUE = {"k": 9.0e5, "c": 2.0e4, "ek": 3.0e6, "ec": 1.0e4, "eg": 0.35, "mk": 8.0e5,
        "mc": 1.0e4, "ku": 1.0e7, "eku_ratio": 10.0}


def test_barrier_impulse_equals_the_momentum_both_masses_lose():
    m = get_model("body-engine")
    r = m.simulate(m.typical(), mass_kg=M, speed_mps=V0, duration=0.2)
    b, e = r.bodies
    assert b.mass_kg == pytest.approx(0.8 * M) and e.mass_kg == pytest.approx(0.2 * M)
    bf = barrier_force(r)
    assert set(bf["elements"]) == {"front structure", "engine to barrier"}
    impulse = np.trapezoid(bf["force_n"], r.t)
    lost = -(b.mass_kg * (b.v[-1] - b.v[0]) + e.mass_kg * (e.v[-1] - e.v[0]))
    assert impulse == pytest.approx(lost, rel=1e-9)
    met = run_metrics(r)[0]
    assert met["peak_barrier_force_n"] == pytest.approx(bf["force_n"].max())
    # the engine strikes once it has travelled the gap
    t_hit = met["engine_strike_time_s"]
    i = round(t_hit / r.dt_s)
    assert e.x[i] >= m.typical()["eg"] > e.x[i - 1]


def test_engine_strikes_earlier_at_higher_speed():
    m = get_model("body-engine", variant="linear")
    times = [m.engine_strike_time(m.simulate(TRUE, mass_kg=M, speed_mps=v / 3.6,
                                             duration=0.15)) for v in (40.0, 56.0, 72.0)]
    assert times[0] > times[1] > times[2] > 0


@pytest.mark.slow
def test_recovers_known_parameters_from_its_own_noisy_pulses():
    from crashlpm.calibrate import calibrate

    m = get_model("body-engine", variant="linear")
    t = np.arange(1501) * 1e-4
    r = m.simulate(TRUE, mass_kg=M, speed_mps=V0, time=t, scheme="rk4")
    rng = np.random.default_rng(7)
    pulses = []
    for body in r.bodies:
        a = body.a + rng.normal(0.0, 0.01 * np.abs(body.a).max(), t.size)
        pulses.append(Kinematics(t=t, a=a, v=body.v, x=body.x))
    bounds = {"k": (1e5, 5e6), "c": (1e3, 1e5), "ek": (1e5, 2e7), "ec": (100.0, 1e5),
              "eg": (0.05, 0.7), "mk": (1e4, 5e6), "mc": (100.0, 1e5), "ku": (1e6, 1e8),
              "eku_ratio": (1.0, 50.0)}
    fit = calibrate(pulses, m, mass_kg=M, speed_mps=V0, bounds=bounds, seed=1,
                    window="contact-end", settings={"max_generations": 120})
    p = fit.parameters
    assert p["eg"] == pytest.approx(TRUE["eg"], rel=0.05)
    assert p["k"] == pytest.approx(TRUE["k"], rel=0.1)
    assert p["ek"] == pytest.approx(TRUE["ek"], rel=0.25)
    strike = fit.metrics_model["engine_strike_time_s"]
    assert strike == pytest.approx(m.engine_strike_time(r), abs=1e-3)
