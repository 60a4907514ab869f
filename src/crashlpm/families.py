"""The model families, declared once: what each is, without importing its physics.

Each :class:`Family` says what a family of models is: its name (``--model``),
its options, how to read its parameter names, whether it meets a rigid
barrier, whether it has a modal analysis, and its help line. The class and
the reader of parameter names are named ``"module:attribute"`` (the form of a
package's entry points) and loaded when first used, so that the command
line's help, which lists the families, imports no numerical library.
:mod:`crashlpm.models.registry` builds models from these declarations; a new
family is its model file, its kernel and one entry of :data:`FAMILIES`.

The fit defaults of the families (the options a fit gives a family when the
user shapes none) are :data:`crashlpm.models.FIT_DEFAULTS`.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

__all__ = ["Family", "FAMILIES", "register", "unregister", "family_names", "model_help"]

_SHAPING = ("variant", "unloading", "breakpoints", "segments", "rate")


@dataclass(frozen=True)
class Family:
    """What a model family is.

    Attributes
    ----------
    name : str
        The registry name (``--model``).
    make : str
        ``"module:attribute"`` of ``make(**options) -> Model``.
    options : tuple of str
        The options it accepts (keyword-only; unknown ones are an error).
    read_names : str
        ``"module:attribute"`` of ``read(parameter names) -> options`` they
        imply (``k1..k5``: three breakpoints, ``ku_ratio``: plastic unloading).
    help : str
        Its entry in the help of ``fit``, ``simulate`` and ``modal``.
    meets_barrier : bool
        Whether the model runs into a rigid barrier (its runs have a barrier
        force); two vehicles meet each other instead.
    modal : bool
        Whether it has a linear modal analysis (``crashlpm modal``).
    shaping : tuple of str
        Options that shape its form: given any of them, its fit defaults all
        give way, unless ``per_option_defaults``.
    per_option_defaults : bool
        Each fit default gives way only to its own option.
    """

    name: str
    make: str
    options: tuple[str, ...]
    read_names: str
    help: str
    meets_barrier: bool = True
    modal: bool = False
    shaping: tuple[str, ...] = _SHAPING
    per_option_defaults: bool = False

    def load(self, what: str):
        """The object named by ``make`` or ``read_names``."""
        module, _, attr = getattr(self, what).partition(":")
        return getattr(importlib.import_module(module), attr)


_R = "crashlpm.models.registry"

#: the model families, in the order the help lists them
FAMILIES: dict[str, Family] = {f.name: f for f in (
    Family("front-structure", "crashlpm.models.front:FrontStructureModel",
           ("segments", "rate", "contact", "unloading_curve", "smoothing"), f"{_R}:read_front",
           "front-structure (default; a tabulated crush force with a rate law and "
           "elasto-plastic unloading)", per_option_defaults=True),
    Family("kelvin-linear", f"{_R}:kelvin_linear", ("contact", "unloading"),
           f"{_R}:read_kelvin", "kelvin-linear"),
    Family("kelvin-cubic", f"{_R}:kelvin_cubic", ("contact", "unloading"),
           f"{_R}:read_kelvin", "kelvin-cubic"),
    Family("kelvin-piecewise", f"{_R}:kelvin_piecewise", ("breakpoints", "contact", "unloading"),
           f"{_R}:read_kelvin_piecewise", "kelvin-piecewise (Munyazikwiye et al. 2018)"),
    Family("occupant", "crashlpm.models.occupant:OccupantModel",
           ("variant", "breakpoints", "slack_m", "slack_rule", "contact", "unloading",
            "segments", "rate"), f"{_R}:read_occupant",
           "occupant (vehicle and restrained occupant; --channel2 the chest)"),
    Family("two-vehicle", "crashlpm.models.twovehicle:TwoVehicleModel",
           ("variant", "breakpoints", "contact"), f"{_R}:read_two_vehicle",
           "two-vehicle (bullet and target in series; --channel2 the target)",
           meets_barrier=False),
    Family("double-smd", "crashlpm.models.doublesmd:DoubleSMDModel", ("contact", "unloading"),
           f"{_R}:read_double_smd",
           "double-smd (chassis and compartment, with a modal analysis)", modal=True),
    Family("body-engine", "crashlpm.models.bodyengine:BodyEngineModel",
           ("variant", "breakpoints", "engine_fraction", "contact", "unloading"),
           f"{_R}:read_body_engine", "body-engine (body and engine block; --channel2 the engine)"),
)}


def register(family: Family) -> Family:
    """Make ``family`` one of crashlpm's model families: the one registration a new
    family needs besides its own files (``get_model``, the fit, the fit file,
    ``predict`` and the help all read :data:`FAMILIES`). Returns the family.

    Raises
    ------
    ValueError
        for a name that is a family already.
    """
    if not isinstance(family, Family):
        raise TypeError(f"register takes a Family, got {type(family).__name__}")
    if family.name in FAMILIES:
        raise ValueError(f"model family {family.name!r} is registered already")
    FAMILIES[family.name] = family
    return family


def unregister(name: str) -> Family:
    """Take a registered family out again (a test's own family); the family taken."""
    return FAMILIES.pop(name)


def family_names() -> tuple[str, ...]:
    return tuple(FAMILIES)


def model_help(*, fit: bool = False, modal: bool = False) -> str:
    """The help of ``--model``: each family's line (``modal``: those with a modal
    analysis; ``fit``: with the fit defaults that shape them)."""
    text = ", ".join(f.help for f in FAMILIES.values() if f.modal or not modal)
    if fit:
        text += ("; a fit gives occupant variant=front with a fitted slack, double-smd "
                 "unloading=plastic, front-structure unloading_curve=bilinear and from "
                 "several tests rate=cowper-symonds+viscous, each unless --option or "
                 "--unloading shapes it")
    return text
