"""One frozen description of a run: masses, speeds, step and scheme.

:class:`RunSpec` replaces the run keywords that ``simulate``,
``simulate_batch``, ``step_limit``, ``objective`` and ``evaluator`` all take,
so that new code passes one value instead of repeating the signature:

>>> from crashlpm.models import get_model
>>> from crashlpm.models.runspec import RunSpec
>>> spec = RunSpec(mass_kg=1500.0, speed_mps=15.0, duration=0.1)
>>> r = spec.simulate(get_model("kelvin-linear"), {"k": 1.0e6, "c": 0.0})
>>> round(r.max_crush_m, 4)
0.5809
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

__all__ = ["RunSpec", "DEFAULT_SCHEME", "DEFAULT_CRUSH_LIMIT"]

#: integration scheme of a run unless told (see crashlpm.models.base for why)
DEFAULT_SCHEME = "verlet"
#: crush beyond which a run counts as diverged, m (a car front is ~1 m deep)
DEFAULT_CRUSH_LIMIT = 3.0


@dataclass(frozen=True)
class RunSpec:
    """The bodies' masses and speeds and how to integrate (SI).

    ``mass2_kg``/``speed2_mps`` for the two-body models that take them
    (``speed2_mps`` of a parked target is 0); ``time`` (a uniform grid from
    0) or ``dt`` and ``duration``.
    """

    mass_kg: Any
    speed_mps: Any
    mass2_kg: Any = None
    speed2_mps: Any = None
    time: Any = None
    dt: float | None = None
    duration: float | None = None
    scheme: str = DEFAULT_SCHEME
    extrapolation: str = "linear"
    crush_limit_m: float = DEFAULT_CRUSH_LIMIT

    def bodies(self) -> dict[str, Any]:
        """The mass and speed keywords (second body only where given)."""
        out = {"mass_kg": self.mass_kg, "speed_mps": self.speed_mps}
        if self.mass2_kg is not None:
            out["mass2_kg"] = self.mass2_kg
        if self.speed2_mps is not None:
            out["speed2_mps"] = self.speed2_mps
        return out

    def run_kwargs(self) -> dict[str, Any]:
        """Keywords of ``Model.simulate``/``simulate_batch``."""
        return {**self.bodies(), "time": self.time, "dt": self.dt, "duration": self.duration,
                "scheme": self.scheme, "extrapolation": self.extrapolation,
                "crush_limit_m": self.crush_limit_m}

    def evaluator_kwargs(self) -> dict[str, Any]:
        """Keywords of ``Model.evaluator``/``objective`` (the step is the reference's)."""
        return {**self.bodies(), "scheme": self.scheme, "extrapolation": self.extrapolation,
                "crush_limit_m": self.crush_limit_m}

    def with_(self, **changes) -> RunSpec:
        """A copy with ``changes`` (unknown names are an error)."""
        names = {f.name for f in fields(self)}
        bad = sorted(set(changes) - names)
        if bad:
            from ..errors import InputError

            raise InputError(f"RunSpec has no field {', '.join(bad)}")
        return replace(self, **changes)

    def simulate(self, model, params, *, step_check: str = "error"):
        """``model.simulate(params, ...)`` with this run's keywords."""
        return model.simulate(params, step_check=step_check, **self.run_kwargs())

    def simulate_batch(self, model, P, *, step_check: str = "flag"):
        return model.simulate_batch(P, step_check=step_check, **self.run_kwargs())

    def evaluator(self, model, reference, *, terms: str = "all"):
        return model.evaluator(reference, terms=terms, **self.evaluator_kwargs())
