"""Body-engine fit of NHTSA test 10146 (real data): rebound, crush and barrier force.

Body: left rear floor (channel 93); engine: channel 95. Default fit settings as
``crashlpm fit --model body-engine`` uses them (elasto-plastic barrier springs,
so the window runs to the end of the record). The barrier force the test's
accelerometers imply is ``-(mb ab + me ae)`` with the model's mass split.
"""

from __future__ import annotations

import numpy as np
import pytest

from crashlpm.analysis import analyze_channel, barrier_force
from crashlpm.calibrate.session import fit_test
from crashlpm.io import open_test
from crashlpm.models import get_model, model_from_dict

pytestmark = [pytest.mark.slow, pytest.mark.data]


def test_v10146_body_engine_rebound_crush_and_barrier_force(v10146):
    res = fit_test(v10146, get_model("body-engine"), channel=93, channel2=95, seed=0)
    mt, mm = res.metrics_test, res.metrics_model
    assert mt["rebound_velocity_mps"] == pytest.approx(-2.506, abs=0.01)
    # the elastic front rebounded at about -13 m/s; the plastic one leaves as the car does
    assert abs(mm["rebound_velocity_mps"] - mt["rebound_velocity_mps"]) < 1.0
    # (2.2 cm with the front's damper force kept rising and one permanent set: the set
    # the static-crush term sees is now where the front leaves the barrier)
    assert abs(mm["max_crush_m"] - mt["max_crush_m"]) < 0.025
    assert 0.0 < mm["permanent_crush_m"] < mm["max_crush_m"]

    d = res.to_dict()
    test = open_test(v10146)
    kb = analyze_channel(test, 93).pulse.kinematics
    ke = analyze_channel(test, 95).pulse.kinematics
    n = min(kb.t.size, ke.t.size)
    t = kb.t[:n]
    run = model_from_dict(d).simulate(d["parameters"], mass_kg=d["mass_kg"],
                                      speed_mps=d["speed_kmh"] / 3.6, time=t)
    mb, me = run.bodies[0].mass_kg, run.bodies[1].mass_kg
    implied = -(mb * kb.a[:n] + me * ke.a[:n])
    model_force = barrier_force(run)["force_n"]
    # the implied force peaks twice: the engine strike (about 730 kN at 37 ms) and
    # the body's crush (about 640 kN at 63 ms); the model's one peak is the body's
    w = t <= 0.12
    assert model_force[w].max() == pytest.approx(implied[w].max(), rel=0.2)
    assert np.corrcoef(model_force[w], implied[w])[0, 1] > 0.85
    assert mm["peak_barrier_force_n"] == pytest.approx(model_force.max(), rel=1e-9)
