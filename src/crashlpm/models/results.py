"""Frozen results of simulations and of in-kernel objectives.

Sign convention (as for a test record): x forward positive, so a vehicle
hitting a barrier has ``v(0) = v0 > 0``, a negative crash pulse and a
displacement equal to its crush; forces are reported positive in
compression (barrier and structures) and in tension (restraint).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..metricspec import MK

__all__ = ["BodyResponse", "SimulationResult", "BatchResult", "ObjectiveTerms"]


@dataclass(frozen=True, eq=False)
class BodyResponse:
    """Motion of one mass.

    Attributes
    ----------
    name : str
        ``vehicle``, ``occupant``, ``bullet``, ``target``, ``chassis``, ``compartment``.
    mass_kg : float
    speed_mps : float
        Initial speed in the body's own forward direction, m/s.
    x, v, a : ndarray
        Displacement (m), velocity (m/s) and acceleration (m/s^2) in the
        body's own frame (forward positive).
    force : ndarray
        Force of the body's element, N (see the model for which).
    extra : mapping of str to ndarray
        Further series, e.g. ``crush_m`` of a car in a two-vehicle impact.
    """

    name: str
    mass_kg: float
    speed_mps: float
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    force: np.ndarray
    extra: Mapping[str, np.ndarray] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "name": self.name,
            "mass_kg": self.mass_kg,
            "speed_mps": self.speed_mps,
            "x_m": self.x,
            "v_mps": self.v,
            "a_mps2": self.a,
            "force_n": self.force,
        }
        out.update({k: v for k, v in self.extra.items()})
        return out


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """One run of a model.

    Attributes
    ----------
    model : str
        Registry name.
    parameters : dict
        ``{name: SI value}``.
    options : dict
        Model options (breakpoints, contact, unloading, ...).
    t : ndarray
        Time from contact, s.
    bodies : tuple of BodyResponse
        One per mass; the first is the vehicle (or bullet, or chassis).
    scheme : str
        Integration scheme used (``euler-seed``, ``verlet``, ``rk4``).
    dt_s : float
    extrapolation : str
        Rule beyond the piecewise lines' ends (``linear`` or ``hold``).
    diverged : bool
        Crush beyond ``crush_limit_m``, energy gained, non-finite state, or a
        step beyond the scheme's stability limit (``unstable``).
    nonfinite : bool
        NaN or inf appeared.
    unphysical : bool
        Stiffness or damping would have been negative while in contact (it
        was clamped at zero).
    max_crush_m : float
        Largest crush coordinate reached (barrier crush, or total crush of a
        two-vehicle impact).
    notes : tuple of str
        Plain-language remarks on the flags.
    unstable : bool
        The step was beyond the stability limit of the scheme for the
        stiffness and damping the run met (then ``diverged`` too).
    step_limit_s : float or None
        That limit, s (see :mod:`crashlpm.models.stability`).
    """

    model: str
    parameters: dict
    options: dict
    t: np.ndarray
    bodies: tuple[BodyResponse, ...]
    scheme: str
    dt_s: float
    extrapolation: str
    diverged: bool
    nonfinite: bool
    unphysical: bool
    max_crush_m: float
    notes: tuple[str, ...] = ()
    unstable: bool = False
    step_limit_s: float | None = None

    @property
    def x(self) -> np.ndarray:
        """Displacement of the first body, m."""
        return self.bodies[0].x

    @property
    def v(self) -> np.ndarray:
        return self.bodies[0].v

    @property
    def a(self) -> np.ndarray:
        return self.bodies[0].a

    @property
    def force(self) -> np.ndarray:
        return self.bodies[0].force

    def body(self, name: str) -> BodyResponse:
        """The body called ``name``."""
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(f"no body {name!r} (bodies: {', '.join(b.name for b in self.bodies)})")

    @property
    def flags(self) -> dict[str, bool]:
        return {"diverged": self.diverged, "nonfinite": self.nonfinite,
                "unphysical": self.unphysical}

    def series(self) -> dict[str, Any]:
        """The ``series`` object of ``simulate --json``."""
        if len(self.bodies) == 1:
            b = self.bodies[0]
            return {"t_s": self.t, "x_m": b.x, "v_mps": b.v, "a_mps2": b.a, "force_n": b.force}
        return {"t_s": self.t,
                "masses": [dict(b.to_dict(), t_s=self.t) for b in self.bodies]}

    def to_dict(self) -> dict[str, Any]:
        return {
            "model": self.model,
            "parameters": dict(self.parameters),
            "options": dict(self.options),
            "scheme": self.scheme,
            "dt_s": self.dt_s,
            "extrapolation": self.extrapolation,
            "flags": self.flags,
            MK.max_crush_m: self.max_crush_m,
            "notes": list(self.notes),
            "series": self.series(),
        }


@dataclass(frozen=True, eq=False)
class BatchResult:
    """Full responses of a population.

    Arrays have shape ``(n_sets, n_bodies, n_samples)``; flags ``(n_sets,)``.
    :meth:`result` gives one set as a :class:`SimulationResult`.
    """

    model: str
    options: dict
    parameter_names: tuple[str, ...]
    parameters: np.ndarray
    body_names: tuple[str, ...]
    masses_kg: np.ndarray
    speeds_mps: np.ndarray
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    force: np.ndarray
    extra: Mapping[str, np.ndarray]
    scheme: str
    dt_s: float
    extrapolation: str
    diverged: np.ndarray
    nonfinite: np.ndarray
    unphysical: np.ndarray
    max_crush_m: np.ndarray
    #: step beyond the stability limit over the range each set met (see ``diverged``)
    unstable: np.ndarray | None = None
    #: that limit per set, s
    step_limit_s: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.parameters.shape[0])

    def result(self, j: int) -> SimulationResult:
        """Set ``j`` as a single result."""
        bodies = []
        for b, name in enumerate(self.body_names):
            extra = {k: v[j, b] for k, v in self.extra.items() if not np.all(np.isnan(v[j, b]))}
            bodies.append(BodyResponse(
                name=name, mass_kg=float(self.masses_kg[j, b]),
                speed_mps=float(self.speeds_mps[j, b]),
                x=self.x[j, b], v=self.v[j, b], a=self.a[j, b], force=self.force[j, b],
                extra=extra))
        notes = []
        unstable = bool(self.unstable[j]) if self.unstable is not None else False
        limit = None if self.step_limit_s is None else float(self.step_limit_s[j])
        if unstable:
            notes.append(f"the time step {self.dt_s:.4g} s is larger than the stability limit "
                         f"{limit:.4g} s of the {self.scheme} scheme for the stiffness and "
                         "damping this run met: the response is not a solution")
        if self.nonfinite[j]:
            notes.append("the response became NaN or infinite")
        elif self.diverged[j] and not unstable:
            notes.append("the crush grew beyond the crush limit: the structure did not stop the mass")
        if self.unphysical[j]:
            notes.append("stiffness or damping would have been negative (clamped at zero): "
                         "the run is outside the calibrated range")
        return SimulationResult(
            model=self.model,
            parameters={n: float(p) for n, p in zip(self.parameter_names, self.parameters[j])},
            options=dict(self.options), t=self.t, bodies=tuple(bodies), scheme=self.scheme,
            dt_s=self.dt_s, extrapolation=self.extrapolation,
            diverged=bool(self.diverged[j]), nonfinite=bool(self.nonfinite[j]),
            unphysical=bool(self.unphysical[j]), max_crush_m=float(self.max_crush_m[j]),
            notes=tuple(notes), unstable=unstable, step_limit_s=limit)

    def to_dict(self) -> dict[str, Any]:
        return {"model": self.model, "n_sets": len(self),
                "results": [self.result(j).to_dict() for j in range(len(self))]}


@dataclass(frozen=True, eq=False)
class ObjectiveTerms:
    """Objective sums computed inside the kernel, per set and body.

    Every sum runs over the samples with non-zero weight (the window) and
    is weighted: ``sae_a = sum w |a_ref - a|`` (Munyazikwiye et al. 2018, Eq. 7),
    ``sse_x = sum w (x_ref - x)^2``, ``sse_v``, ``sse_a`` (Munyazikwiye et al. 2017a, Eq. 20,
    before normalisation). Sets that went non-finite get ``inf``.

    Attributes
    ----------
    sae_a, sse_x, sse_v, sse_a : ndarray, shape (n_sets, n_bodies)
    weight_sum : ndarray, shape (n_bodies,)
        Sum of the weights (the number of window samples for 0/1 weights).
    diverged, nonfinite, unphysical : ndarray of bool, shape (n_sets,)
        ``diverged`` includes ``unstable``.
    max_crush_m : ndarray, shape (n_sets,)
    scheme : str
    unstable : ndarray of bool, shape (n_sets,), optional
        The step was beyond the stability limit over the range the set met.
    permanent_set_m : ndarray, shape (n_sets,), optional
        Permanent set of the structure's spring after unloading from the
        largest crush, ``xm - Fm / ku`` (m; ``xm - q Fm / ku`` for the front
        structure's unloading curves of shape ``q``), for models with plastic
        unloading; None otherwise.
    """

    sae_a: np.ndarray
    sse_x: np.ndarray
    sse_v: np.ndarray
    sse_a: np.ndarray
    weight_sum: np.ndarray
    diverged: np.ndarray
    nonfinite: np.ndarray
    unphysical: np.ndarray
    max_crush_m: np.ndarray
    scheme: str
    unstable: np.ndarray | None = None
    permanent_set_m: np.ndarray | None = None

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in (
            "sae_a", "sse_x", "sse_v", "sse_a", "weight_sum", "diverged", "nonfinite",
            "unphysical", MK.max_crush_m, "scheme", "unstable", "permanent_set_m")}
