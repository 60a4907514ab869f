"""A model family declares what it is (crashlpm.families); the registry asks it."""

from __future__ import annotations

import dataclasses

import pytest

from crashlpm.families import FAMILIES, model_help
from crashlpm.models import MODEL_OPTIONS, MODELS, get_model, model_for_parameters


def test_the_registry_is_built_from_the_families():
    assert list(MODELS) == list(FAMILIES) and list(MODEL_OPTIONS) == list(FAMILIES)
    for name, fam in FAMILIES.items():
        assert MODEL_OPTIONS[name] == fam.options
        model = get_model(name)
        assert model.name == name
        # every declared option is a field the model takes
        fields = {f.name for f in dataclasses.fields(model) if f.init}
        assert set(fam.options) <= fields | {"kind"}, name


#: each family with its defaults and with options that change its parameter names
SHAPES = [(n, {}) for n in FAMILIES] + [
    ("kelvin-piecewise", {"breakpoints": 3, "unloading": "plastic"}),
    ("front-structure", {"segments": 5, "rate": "viscous", "unloading_curve": "bilinear"}),
    ("occupant", {"variant": "piecewise", "breakpoints": 1}),
    ("two-vehicle", {"variant": "cubic"}),
    ("double-smd", {"unloading": "plastic"}),
]


@pytest.mark.parametrize(("name", "options"), SHAPES)
def test_a_family_reads_its_own_parameter_names_back(name, options):
    """The options a family reads from a model's parameter names rebuild that model."""
    model = get_model(name, **options)
    back = model_for_parameters(name, model.typical())
    assert back.options() == model.options() and back.parameter_names == model.parameter_names


def test_the_help_lists_every_family_and_modal_only_the_modal_ones():
    assert all(f.help in model_help() for f in FAMILIES.values())
    assert model_help(modal=True) == ", ".join(f.help for f in FAMILIES.values() if f.modal)
    assert not FAMILIES["two-vehicle"].meets_barrier and FAMILIES["kelvin-linear"].meets_barrier
