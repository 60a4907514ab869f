"""A fit at a bound says which bound the search spanned and, for a deliberate bound,
why it is there instead of advising to widen it."""

from __future__ import annotations

import pytest

from crashlpm.calibrate.guards import at_bound, bound_warnings
from crashlpm.calibrate.space import ParameterSpace, default_bounds
from crashlpm.models import get_model

M, V0, CM = 1719.0, 15.86, 0.75


def _front_space(rate="cowper-symonds", **extra):
    model = get_model("front-structure", rate=rate)
    b = default_bounds(model.specs, mass_kg=M, speed_mps=V0, crush_m=CM)
    b.pop("x12", None)
    return model, ParameterSpace(model.specs, bounds={**b, **extra}, fixed={"x12": CM})


def _params(model, **values):
    p = model.typical()
    p.update(x12=CM, ku=2e7, rate_c=100.0, rate_p=4.0)
    p.update(values)
    return p


def test_rate_c_on_its_lower_bound_says_why_and_never_to_widen():
    model, space = _front_space()
    (w,) = bound_warnings(space, _params(model, rate_c=V0))
    assert w.startswith(f"parameter rate_c = {V0:.4g} m/s is at its lower bound ({V0:.4g} m/s)")
    assert "deliberate" in w and "Jones 1989" in w and "widen" not in w


def test_a_log_scale_floor_is_printed_as_the_bound_the_search_used():
    """A damping declared from 0 is searched from upper * 1e-4: the warning and the fit
    file's space give that floor, not 0, and say why a damping has a floor."""
    model = get_model("kelvin-linear")
    space = ParameterSpace(model.specs, bounds={"k": (1e4, 1e7), "c": (0.0, 1e6)})
    assert space.search_bounds()["c"] == (100.0, 1e6)
    assert space.to_dict()["bounds"]["c"] == [100.0, 1e6]
    assert space.decode([[0.5, 0.0]])[0, 1] == pytest.approx(100.0)
    (w,) = bound_warnings(space, {"k": 3e5, "c": 100.0})
    assert "at its lower bound (100 N*s/m)" in w and "(0" not in w
    assert "cannot tell from none" in w and "widen" not in w


def test_a_search_range_bound_still_advises_widening():
    model = get_model("kelvin-linear")
    space = ParameterSpace(model.specs, bounds={"k": (1e4, 1e7), "c": (0.0, 1e6)})
    (w,) = bound_warnings(space, {"k": 1e7, "c": 5e3})
    assert "k = 1e+07 N/m is at its upper bound (1e+07 N/m)" in w and "widen its bounds" in w


def test_every_front_structure_bound_has_a_reason():
    model = get_model("front-structure", rate="cowper-symonds+viscous",
                      unloading_curve="bilinear")
    for s in model.specs:
        if s.end_of is None:
            assert s.lower_reason and s.upper_reason, s.name


def test_at_bound_measures_in_decades_on_a_log_scale():
    assert at_bound(1.0001, 1.0, 1e6, log=True) == "lower"
    assert at_bound(1.1, 1.0, 1e6, log=True) is None
    assert at_bound(1.1, 1.0, 1e6, log=False) == "lower"
    assert at_bound(999.9, 0.0, 1e3, log=False) == "upper"
