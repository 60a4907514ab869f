"""Joint identification: a second test at another speed fixes what the first leaves open.

A front structure's force table is known only as far as a test crushes it:
the nodes beyond a test's largest crush never act in its run, so that test
says nothing about them. Synthetic tests of a known front structure
(4 segments to 0.75 m, rate-free) at 40 km/h (crush about 0.47 m) and at
64 km/h (beyond 0.75 m): the 40 km/h test alone cannot tell the last node
``f4`` (at 0.75 m) from any other value, the fit of both tests recovers
every node and the unloading stiffness. With the 64 km/h record cut at its
maximum crush, that test is blind to the unloading stiffness in turn: neither
test alone identifies the structure, the pair does (measured: the 40 km/h fit
alone ends with f4 at 0.25 of its value, the cut 64 km/h fit with ku at 1.09,
both at costs below 1e-12; the pair recovers both). The same holds of the
rate law: one test cannot tell a viscous force from a rate factor on the
crush force, tests at two speeds can.
"""

from __future__ import annotations

import numpy as np
import pytest

from crashlpm.calibrate.multi import TestPulses, calibrate_tests
from crashlpm.models import get_model
from crashlpm.signals.integrate import Kinematics

M = 1500.0
T = np.arange(1801) * 1.0e-4
TRUE = {"f0": 1.5e5, "f1": 1.9e5, "f2": 2.2e5, "f3": 2.8e5, "f4": 4.0e5, "x4": 0.75,
        "ku": 5.0e6}
#: the same table for every fit: four segments to 0.75 m
FIXED = {"x4": TRUE["x4"]}


def _run(model, params, v_kmh: float):
    return model.simulate(params, time=T, mass_kg=M, speed_mps=v_kmh / 3.6)


def _test(model, v_kmh: float) -> TestPulses:
    r = _run(model, TRUE, v_kmh)
    return TestPulses(pulses=(Kinematics(t=T, a=r.a, v=r.v, x=r.x),), mass_kg=M,
                      speed_mps=v_kmh / 3.6)


@pytest.mark.slow
def test_a_second_speed_identifies_the_force_node_the_first_never_reaches():
    model = get_model("front-structure", segments=4, rate=None)
    low, high = _test(model, 40.0), _test(model, 64.0)
    assert float(low.pulses[0].x.max()) < 0.75 * TRUE["x4"] < TRUE["x4"] < float(
        high.pulses[0].x.max())
    one = calibrate_tests([low], model, seed=0, fixed=FIXED, ensemble=False)
    # the 40 km/h test alone: any f4 draws the same pulse, so its fit cannot know f4
    a = [_run(model, dict(one.parameters, f4=one.parameters["f4"] * s), 40.0).a
         for s in (0.25, 1.0, 4.0)]
    assert np.array_equal(a[0], a[1]) and np.array_equal(a[1], a[2])
    two = calibrate_tests([low, high], model, seed=0, fixed=FIXED, ensemble=False)
    for name in ("f0", "f1", "f2", "f3", "f4", "ku"):
        assert two.parameters[name] == pytest.approx(TRUE[name], rel=0.03), name
    # and f4 matters to the pair: a quarter off costs clearly more than the fit's own cost
    off = calibrate_tests([low, high], model, seed=0, ensemble=False,
                          fixed=dict(FIXED, f4=0.75 * TRUE["f4"]))
    assert off.cost > 10.0 * two.cost


@pytest.mark.slow
def test_two_tests_each_blind_to_a_different_parameter_identify_both():
    """Neither test alone identifies the structure; the pair does.

    The 40 km/h test (whole record, rebound included) never reaches ``f4``;
    the 64 km/h test reaches it but its record ends at the maximum crush, so
    the unloading stiffness ``ku`` never acts in it (while the crush grows the
    structure only loads). Each test draws the same pulse whatever the value
    of the parameter it is blind to; the fit of both recovers every node and
    ``ku``.
    """
    model = get_model("front-structure", segments=4, rate=None)
    low, high = _test(model, 40.0), _test(model, 64.0)
    k = high.pulses[0]
    tm = int(np.argmax(k.x)) + 1
    high = TestPulses(pulses=(Kinematics(t=k.t[:tm], a=k.a[:tm], v=k.v[:tm], x=k.x[:tm]),),
                      mass_kg=M, speed_mps=high.speed_mps)
    assert float(k.x[:tm].max()) > TRUE["x4"] and float(low.pulses[0].x.max()) < TRUE["x4"]

    def pulse(params, v_kmh, n):
        return _run(model, params, v_kmh).a[:n]

    # each test is blind to one parameter: scaling it leaves that test's pulse unchanged
    blind = {"f4": (40.0, T.size), "ku": (64.0, tm)}
    for name, (v, n) in blind.items():
        a = [pulse(dict(TRUE, **{name: TRUE[name] * s}), v, n) for s in (0.25, 1.0, 4.0)]
        assert np.array_equal(a[0], a[1]) and np.array_equal(a[1], a[2]), name
    # ... and not to the other one
    for name, (v, n) in (("f4", (64.0, tm)), ("ku", (40.0, T.size))):
        a = pulse(dict(TRUE, **{name: TRUE[name] * 1.25}), v, n)
        assert not np.allclose(a, pulse(TRUE, v, n), rtol=0.0, atol=1e-3), name
    two = calibrate_tests([low, high], model, seed=0, fixed=FIXED, ensemble=False)
    for name in ("f0", "f1", "f2", "f3", "f4", "ku"):
        assert two.parameters[name] == pytest.approx(TRUE[name], rel=0.03), name


RATE_TRUE = {"f0": 1.5e5, "f1": 1.9e5, "f2": 2.2e5, "f3": 2.8e5, "f4": 4.0e5, "x4": 0.75,
             "ku": 5.0e6, "rate_c": 60.0, "rate_p": 3.0, "c": 6.0e3}


@pytest.mark.slow
def test_two_speeds_tell_a_viscous_force_from_a_rate_factor():
    """The rate law ``Fs(x) (1 + (v/C)^(1/p)) + c v``: one test at 56 km/h is drawn
    nearly as well with no viscous term as with twice the true one (the table and
    ``C`` take what ``c`` leaves); tests at 40 and 64 km/h recover ``c`` and ``C``,
    and cost a hundred times more with either wrong ``c``."""
    model = get_model("front-structure", segments=4, rate="cowper-symonds+viscous")

    def test(v_kmh):
        r = model.simulate(RATE_TRUE, time=T, mass_kg=M, speed_mps=v_kmh / 3.6)
        return TestPulses(pulses=(Kinematics(t=T, a=r.a, v=r.v, x=r.x),), mass_kg=M,
                          speed_mps=v_kmh / 3.6)

    fixed = {"x4": RATE_TRUE["x4"], "rate_p": RATE_TRUE["rate_p"]}
    low, mid, high = test(40.0), test(56.0), test(64.0)
    two = calibrate_tests([low, high], model, seed=0, fixed=fixed, ensemble=False)
    for name in ("c", "rate_c", "ku", "f0", "f3"):
        assert two.parameters[name] == pytest.approx(RATE_TRUE[name], rel=0.02), name
    for c in (0.0, 2.0 * RATE_TRUE["c"]):
        one = calibrate_tests([mid], model, seed=0, fixed=dict(fixed, c=c), ensemble=False)
        pair = calibrate_tests([low, high], model, seed=0, fixed=dict(fixed, c=c),
                               ensemble=False)
        assert one.cost < 1e-4, c
        assert pair.cost > 1e-3 > 100.0 * two.cost, c
