"""Every run method takes one RunSpec; the keyword form is the same run."""

from __future__ import annotations

import numpy as np
import pytest

from crashlpm.errors import InputError
from crashlpm.models import Reference, get_model
from crashlpm.models.runspec import RunSpec

M, V0 = 1500.0, 15.0
P = {"k": 4.0e5, "c": 2.0e4}


def _ref(model):
    r = model.simulate(P, mass_kg=M, speed_mps=V0, duration=0.1)
    return Reference.from_arrays(r.t, a=r.a, v=r.v, x=r.x, window=(0.0, 0.06))


def test_a_runspec_gives_the_same_batch_as_the_keywords():
    m = get_model("kelvin-linear")
    spec = RunSpec(mass_kg=M, speed_mps=V0, duration=0.1, scheme="rk4")
    a = m.simulate_batch([P, P], spec)
    b = m.simulate_batch([P, P], mass_kg=M, speed_mps=V0, duration=0.1, scheme="rk4")
    np.testing.assert_array_equal(a.a, b.a)
    np.testing.assert_array_equal(m.simulate(P, spec).x, b.x[0, 0])
    assert m.step_limit(P, spec).limit_s[0] == m.step_limit(P, mass_kg=M, speed_mps=V0,
                                                             scheme="rk4").limit_s[0]


def test_a_runspec_gives_the_same_objective_as_the_keywords():
    m = get_model("kelvin-linear")
    ref = _ref(m)
    spec = RunSpec(mass_kg=M, speed_mps=V0, duration=5.0)   # the step is the reference's
    Q = np.array([[4.4e5, 2.0e4], [3.6e5, 2.2e4]])
    a = m.objective(Q, ref, spec)
    b = m.objective(Q, ref, mass_kg=M, speed_mps=V0)
    np.testing.assert_array_equal(a.sae_a, b.sae_a)
    np.testing.assert_array_equal(m.evaluator(ref, spec, terms="sae_a")(Q).sae_a,
                                  m.evaluator(ref, mass_kg=M, speed_mps=V0,
                                              terms="sae_a")(Q).sae_a)


def test_an_unknown_run_keyword_is_a_type_error_naming_it():
    m = get_model("kelvin-linear")
    with pytest.raises(TypeError, match="speed_kmh"):
        m.simulate(P, mass_kg=M, speed_kmh=54.0)
    with pytest.raises(TypeError, match="'duration'"):
        m.step_limit(P, mass_kg=M, speed_mps=V0, duration=0.1)
    with pytest.raises(TypeError, match="'dt'"):
        m.evaluator(_ref(m), mass_kg=M, speed_mps=V0, dt=1e-4)


def test_a_missing_mass_is_a_type_error_naming_it():
    with pytest.raises(TypeError, match="'speed_mps'"):
        get_model("kelvin-linear").simulate(P, mass_kg=M)


def test_a_runspec_and_run_keywords_together_are_an_error():
    spec = RunSpec(mass_kg=M, speed_mps=V0)
    with pytest.raises(TypeError, match="not both"):
        get_model("kelvin-linear").simulate(P, spec, scheme="rk4")


def test_a_run_that_is_not_a_runspec_is_an_input_error():
    with pytest.raises(InputError, match="RunSpec"):
        get_model("kelvin-linear").simulate_batch([P], {"mass_kg": M, "speed_mps": V0})
