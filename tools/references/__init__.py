"""Reference models for validating crashlpm's predictions (tooling, not crashlpm).

Written with scipy's ``solve_ivp``, independently of crashlpm's models, and
richer than them. ``get(name)`` gives one; ``CHOOSE`` and ``HOLDOUT`` split
the barrier family into the references on which defaults are chosen and
those kept aside to check them; ``V2V`` is the vehicle-to-vehicle reference.
"""

from __future__ import annotations

from .barrier import BarrierReference, BarrierRun, Engine
from .elements import Crushable
from .family import BARRIER, CHOOSE, HOLDOUT, UNMODELLED
from .hysteretic import BoucWen, HystereticReference
from .sensor import Sensor
from .v2v import V2V, V2V_MASS_RATIOS, V2V_SPEEDS_KMH, VehicleToVehicle

__all__ = ["BARRIER", "CHOOSE", "HOLDOUT", "UNMODELLED", "BarrierReference", "BarrierRun",
           "BoucWen", "Crushable", "Engine", "HystereticReference", "Sensor", "V2V", "V2V_MASS_RATIOS", "V2V_SPEEDS_KMH",
           "VehicleToVehicle", "get", "names"]

_BY_NAME = {r.name: r for r in BARRIER}


def names() -> tuple[str, ...]:
    """Names of the barrier references, the choose subset first."""
    return CHOOSE + HOLDOUT


def get(name: str) -> BarrierReference:
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f"unknown reference {name!r}; known: {', '.join(names())}") from None
