"""Model registry: one name per model family, options as keywords.

The families are declared in :mod:`crashlpm.families` (name, options, help
line, how to read parameter names, whether a model meets a barrier); the
registry builds their models and asks them. Their fit defaults are
:data:`FIT_DEFAULTS` below.

>>> from crashlpm.models import get_model
>>> get_model("kelvin-piecewise", breakpoints=2).parameter_names[:4]
('k1', 'k2', 'k3', 'k4')
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from ..errors import InputError
from ..families import FAMILIES, Family, model_help
from .base import Model
from .kelvin import KelvinModel

__all__ = ["MODELS", "FAMILIES", "Family", "family_of", "get_model", "model_from_dict",
           "model_for_parameters", "MODEL_OPTIONS", "model_help"]


def _kelvin(kind: str) -> Callable[..., Model]:
    def make(**options: Any) -> Model:
        if kind != "piecewise" and "breakpoints" in options:
            raise InputError(f"model 'kelvin-{kind}' has no option 'breakpoints'")
        return KelvinModel(kind=kind, **options)
    return make


def _count(names, prefix: str) -> int:
    return sum(1 for n in names if n.startswith(prefix) and n[len(prefix):].isdigit())


def _rate_of(names) -> str | None:
    """The front structure's rate law implied by its parameter names."""
    if "rate_c" in names:
        return "cowper-symonds+viscous" if "c" in names else "cowper-symonds"
    return "viscous" if "c" in names else None


def read_kelvin(names) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if "ku_ratio" in names:
        out["unloading"] = "plastic"
    return out


def read_kelvin_piecewise(names) -> dict[str, Any]:
    out = read_kelvin(names)
    if _count(names, "k") >= 2:
        out["breakpoints"] = _count(names, "k") - 2
    return out


def read_front(names) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if _count(names, "f") >= 2:
        out["segments"] = _count(names, "f") - 1
    if names:
        out["rate"] = _rate_of(names)
        if "ku_shape" in names:
            out["unloading_curve"] = "bilinear"
    return out


def read_occupant(names) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if _count(names, "f") >= 2:
        out["variant"] = "front"
        out["segments"] = _count(names, "f") - 1
        out["rate"] = _rate_of(names)
    elif "kn" in names or "rk" in names:
        out["variant"] = "cubic"
    elif _count(names, "k") >= 2:
        out["variant"] = "piecewise"
        out["breakpoints"] = _count(names, "k") - 2
    if names and out.get("variant") != "front":
        out["unloading"] = "plastic" if "ku_ratio" in names else None
    if "delta" in names:
        out["slack_m"] = "fit"
    return out


def read_double_smd(names) -> dict[str, Any]:
    return {"unloading": "plastic" if "ku_ratio" in names else None} if names else {}


def read_two_vehicle(names) -> dict[str, Any]:
    if _count(names, "bk") >= 2:
        return {"variant": "piecewise", "breakpoints": _count(names, "bk") - 2}
    if "bkn" in names:
        return {"variant": "cubic"}
    if "bk" in names:
        return {"variant": "linear"}
    return {}


def read_body_engine(names) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if _count(names, "k") >= 2:
        out["breakpoints"] = _count(names, "k") - 2
    elif "kn" in names:
        out["variant"] = "cubic"
    elif "k" in names:
        out["variant"] = "linear"
    if "ef" in names:
        out["engine_fraction"] = None
    if names:
        out["unloading"] = "plastic" if "ku" in names else None
    return out


kelvin_linear = _kelvin("linear")
kelvin_cubic = _kelvin("cubic")
kelvin_piecewise = _kelvin("piecewise")


def family_of(model: Model | str) -> Family:
    """The :class:`~crashlpm.families.Family` of a model or a model name."""
    name = model if isinstance(model, str) else model.name
    if name not in FAMILIES:
        raise InputError(f"unknown model {name!r} (expected one of: {', '.join(FAMILIES)})")
    return FAMILIES[name]


class _FamilyTable(Mapping):
    """A read-only view of :data:`~crashlpm.families.FAMILIES`: one value of each
    family, read when asked, so that a family registered later is in it too."""

    def __init__(self, value: Callable[[Family], Any]) -> None:
        self._value = value

    def __getitem__(self, name: str):
        return self._value(FAMILIES[name])

    def __iter__(self):
        return iter(FAMILIES)

    def __len__(self) -> int:
        return len(FAMILIES)


#: name -> factory(**options)
MODELS: Mapping[str, Callable[..., Model]] = _FamilyTable(lambda f: f.load("make"))

#: name -> accepted options (keyword-only, unknown ones are an error)
MODEL_OPTIONS: Mapping[str, tuple[str, ...]] = _FamilyTable(lambda f: f.options)


def get_model(name: str, **options: Any) -> Model:
    """The model called ``name`` with ``options``.

    Raises
    ------
    InputError
        for an unknown model or option, or a bad option value.
    """
    if name not in MODELS:
        raise InputError(f"unknown model {name!r} (expected one of: {', '.join(MODELS)})")
    allowed = MODEL_OPTIONS[name]
    for key in options:
        if key not in allowed:
            raise InputError(
                f"model {name!r} has no option {key!r} (options: {', '.join(allowed)})"
            )
    return MODELS[name](**options)


#: options ``crashlpm fit`` gives a model when the user shapes none of them: the
#: two-mass models fit with an elasto-plastic vehicle element, as a crushed
#: front unloads, and the occupant model fits its restraint slack (the papers'
#: elastic forms stay the models' own defaults)
FIT_DEFAULTS: dict[str, dict[str, Any]] = {
    "occupant": {"variant": "front", "slack_m": "fit"},
    "double-smd": {"unloading": "plastic"},
    # the unloading that meets both the rebound and a measured static crush
    # (docs/models.md, front-structure); without a static crush its shape is held
    # at the line's
    "front-structure": {"unloading_curve": "bilinear"},
}
#: options a calibration on several tests adds to :data:`FIT_DEFAULTS`: tests at two
#: or more speeds tell a viscous force from a rate factor on the crush force (one
#: test cannot: along one pulse crush and crush rate move together), so the front
#: structure takes both (docs/validation.md, "Rate law")
FIT_DEFAULTS_SEVERAL_TESTS: dict[str, dict[str, Any]] = {
    "front-structure": {"rate": "cowper-symonds+viscous"},
}


def fit_default_options(name: str, options: Mapping[str, Any], *,
                        tests: int = 1) -> dict[str, Any]:
    """The fit defaults of model ``name`` (:data:`FIT_DEFAULTS`, and with ``tests``
    of two or more :data:`FIT_DEFAULTS_SEVERAL_TESTS`) that ``options`` leave open.

    For most models any shaping option replaces all of them; for the front
    structure each option replaces its own default only (its family says which)."""
    fam = family_of(name)
    defaults = dict(FIT_DEFAULTS.get(name, {}))
    if int(tests) > 1:
        defaults.update(FIT_DEFAULTS_SEVERAL_TESTS.get(name, {}))
    if fam.per_option_defaults:
        return {k: v for k, v in defaults.items() if k not in options}
    if any(k in options for k in fam.shaping):
        return {}
    return defaults


def infer_options(name: str, names) -> dict[str, Any]:
    """Options implied by a set of parameter names (breakpoints, variant, unloading):
    the family's own reading (:attr:`Family.read_names`)."""
    return family_of(name).load("read_names")(set(names)) if name in FAMILIES else {}


def model_for_parameters(name: str, params: Mapping[str, Any],
                         options: Mapping[str, Any] | None = None) -> Model:
    """The model ``name`` whose parameters are ``params``: options not given are
    inferred from the parameter names (``k1..k5`` -> three breakpoints, ``ku_ratio`` ->
    plastic unloading, ``f0..f8`` -> eight segments, ...). The parameters themselves are checked by the model."""
    opts = dict(infer_options(name, params.keys()) if isinstance(params, Mapping) else {})
    opts.update(dict(options or {}))
    return get_model(name, **opts)


def model_from_dict(obj: Mapping[str, Any], *, source: str | None = None) -> Model:
    """The model of a fit file or model description.

    ``{"model": name, "model_options" (or "options"): {...}, "parameters": {...}}``;
    options left out are inferred from the parameter names.
    """
    where = f"{source}: " if source else ""
    if not isinstance(obj, Mapping) or not isinstance(obj.get("model"), str):
        raise InputError(f"{where}expected an object with a string \"model\"")
    options = obj.get("model_options", obj.get("options")) or {}
    if not isinstance(options, Mapping):
        raise InputError(f"{where}\"model_options\" must be an object")
    params = obj.get("parameters")
    try:
        return model_for_parameters(obj["model"], params if isinstance(params, Mapping) else {},
                                    options)
    except InputError as exc:
        raise InputError(f"{where}{exc}") from None
