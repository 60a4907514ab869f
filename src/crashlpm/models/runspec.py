"""One frozen description of a run: masses, speeds, step and scheme.

:class:`RunSpec` replaces the run keywords that ``simulate``,
``simulate_batch``, ``step_limit``, ``objective`` and ``evaluator`` all take,
so that new code passes one value instead of repeating the signature:

>>> from crashlpm.models import get_model
>>> from crashlpm.models.runspec import RunSpec
>>> spec = RunSpec(mass_kg=1500.0, speed_mps=15.0, duration=0.1)
>>> r = get_model("kelvin-linear").simulate({"k": 1.0e6, "c": 0.0}, spec)
>>> round(r.max_crush_m, 4)
0.5809

The run keywords of those methods are the fields of :class:`RunSpec`
(:func:`as_run_spec` turns them into one), so the signature lives here once.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

from ..errors import InputError

__all__ = ["RunSpec", "DEFAULT_SCHEME", "DEFAULT_CRUSH_LIMIT", "RUN_FIELDS", "as_run_spec"]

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
        how = {f: getattr(self, f) for f in RUN_FIELDS if f not in _BODY_FIELDS}
        return {**self.bodies(), **how}

    def evaluator_kwargs(self) -> dict[str, Any]:
        """Keywords of ``Model.evaluator``/``objective`` (the step is the reference's)."""
        return {k: v for k, v in self.run_kwargs().items() if k in EVALUATOR_FIELDS}

    def with_(self, **changes) -> RunSpec:
        """A copy with ``changes`` (unknown names are an error)."""
        bad = sorted(set(changes) - set(RUN_FIELDS))
        if bad:
            raise InputError(f"RunSpec has no field {', '.join(bad)}")
        return replace(self, **changes)

    def simulate(self, model, params, *, step_check: str = "error"):
        """``model.simulate(params, self)``."""
        return model.simulate(params, self, step_check=step_check)

    def simulate_batch(self, model, P, *, step_check: str = "flag"):
        """``model.simulate_batch(P, self)``."""
        return model.simulate_batch(P, self, step_check=step_check)

    def evaluator(self, model, reference, *, terms: str = "all"):
        """``model.evaluator(reference, self)`` (the step is the reference's)."""
        return model.evaluator(reference, self, terms=terms)


#: the fields of a :class:`RunSpec`, in order
RUN_FIELDS = tuple(f.name for f in fields(RunSpec))
_BODY_FIELDS = ("mass_kg", "speed_mps", "mass2_kg", "speed2_mps")
#: run keywords of the methods whose step is not the run's own: ``evaluator`` and
#: ``objective`` (the reference's step), ``step_limit`` (a step, no length)
EVALUATOR_FIELDS = tuple(f for f in RUN_FIELDS if f not in ("time", "dt", "duration"))
STEP_LIMIT_FIELDS = tuple(f for f in RUN_FIELDS if f != "duration")


def as_run_spec(run: RunSpec | None, keywords: dict[str, Any], *, method: str,
                allowed: tuple[str, ...] = RUN_FIELDS) -> RunSpec:
    """The run of a model method: ``run`` itself, or a :class:`RunSpec` of the run
    keywords the method was called with (the keyword form of the public API).

    Raises
    ------
    TypeError
        for a keyword the method does not take, a required one left out, or
        both a ``RunSpec`` and run keywords (as Python does for a signature).
    InputError
        when ``run`` is not a :class:`RunSpec`.
    """
    if run is not None:
        if not isinstance(run, RunSpec):
            raise InputError(f"{method}: run must be a crashlpm.models.RunSpec, "
                             f"got {type(run).__name__}")
        if keywords:
            raise TypeError(f"{method}() takes a RunSpec or run keywords, not both "
                            f"(got {', '.join(sorted(keywords))})")
        return run
    for key in keywords:
        if key not in allowed:
            raise TypeError(f"{method}() got an unexpected keyword argument {key!r} "
                            f"(run keywords: {', '.join(allowed)})")
    missing = [k for k in ("mass_kg", "speed_mps") if k not in keywords]
    if missing:
        raise TypeError(f"{method}() missing required keyword argument "
                        f"{' and '.join(repr(k) for k in missing)}")
    return RunSpec(**keywords)
