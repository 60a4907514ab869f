"""The frozen result of a collision: each car, the pair, the band, the warnings."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..metricspec import MK

__all__ = ["Collision", "CollisionVehicle"]


def _num(x: Any) -> Any:
    """A JSON number (NaN stays NaN: the atomic JSON writer makes it null)."""
    if isinstance(x, (bool, str)) or x is None:
        return x
    return float(x)


@dataclass(frozen=True, eq=False)
class CollisionVehicle:
    """One car of a collision.

    Attributes
    ----------
    fit : str
        The fit's file (or ``"<fit>"``).
    model : str
        Its model.
    mass_kg, speed_kmh : float
        Its mass and its speed over the ground toward the other car at contact.
    metrics : dict
        Its own metrics (:mod:`crashlpm.collide.metrics`): the spec's metric
        keys in its own frame (``max_crush_m`` its own front's largest
        crush), ``energy_absorbed_j`` and the further keys.
    envelope : str or None
        ``"inside"`` or ``"outside"`` the largest crush its barrier test(s)
        reached (None when the fit records no test crush).
    extrapolated : tuple of str
        What was driven past the tests (``"crush"``).
    tested_crush_m : float
        That largest tested crush, m (NaN when unknown).
    t, crush, velocity, acceleration, force : ndarray
        Time history from contact: s, its front's crush (m), its velocity
        (own frame, m/s), its acceleration (m/s^2) and the force on its
        front (N).
    """

    fit: str
    model: str
    mass_kg: float
    speed_kmh: float
    metrics: dict
    envelope: str | None
    extrapolated: tuple[str, ...]
    tested_crush_m: float
    t: np.ndarray = field(repr=False)
    crush: np.ndarray = field(repr=False)
    velocity: np.ndarray = field(repr=False)
    acceleration: np.ndarray = field(repr=False)
    force: np.ndarray = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        return {"fit": self.fit, "model": self.model, "mass_kg": self.mass_kg,
                "speed_kmh": self.speed_kmh,
                "metrics": {k: _num(v) for k, v in self.metrics.items()},
                "envelope": self.envelope, "extrapolated": list(self.extrapolated),
                "tested_crush_m": _num(self.tested_crush_m)}


@dataclass(frozen=True, eq=False)
class Collision:
    """A head-on collision of two barrier fits (:func:`crashlpm.collide`).

    Attributes
    ----------
    vehicles : (CollisionVehicle, CollisionVehicle)
        Car a and car b, in the order given.
    metrics : dict
        The mutual metrics (:data:`crashlpm.collide.metrics.MUTUAL_KEYS`).
    band : dict
        ``{path: (low, high)}`` with paths ``"vehicles.0.<key>"``,
        ``"vehicles.1.<key>"`` and ``"metrics.<key>"``: the range over the
        pairs of the two fits' members widened by each car's model-form
        allowance, inside each metric's physical domain (empty when the
        band was not asked for).
    band_ensemble : dict
        The same paths over the member pairs alone.
    band_clipped : tuple of str
        Paths whose band was clipped into the metric's domain.
    allowance : dict
        ``{path: half-width}`` of the model-form allowance added on each side.
    fits : (Fit, Fit)
        The two fits.
    members : (int, int)
        Members of each fit in the band (the best set included).
    pairs_lost : int
        Member pairs left out of the band (their run did not finish).
    separated : bool
        Whether the fronts parted within the run.
    warnings : tuple of str
    run : crashlpm.models.SimulationResult
        The central run as a two-body simulation (bodies ``bullet``, car a,
        and ``target``, car b; ``extra`` holds each front's ``crush_m``):
        what ``--csv`` and ``--isomme`` write.
    """

    vehicles: tuple[CollisionVehicle, CollisionVehicle]
    metrics: dict
    band: dict
    band_ensemble: dict
    band_clipped: tuple[str, ...]
    members: tuple[int, int]
    pairs_lost: int
    separated: bool
    warnings: tuple[str, ...]
    run: Any = field(repr=False)
    allowance: dict = field(default_factory=dict, repr=False)
    fits: tuple = field(default=(), repr=False)

    @property
    def t(self) -> np.ndarray:
        return self.vehicles[0].t

    @property
    def mutual_crush(self) -> np.ndarray:
        """The mutual crush over time (the sum of the fronts' crushes), m."""
        return self.vehicles[0].crush + self.vehicles[1].crush

    def to_dict(self) -> dict[str, Any]:
        """The ``collide --json`` object."""
        def pair(b):
            return [_num(b[0]), _num(b[1])]

        return {
            "model": "collision",
            "vehicles": [v.to_dict() for v in self.vehicles],
            "metrics": {k: _num(v) for k, v in self.metrics.items()},
            "band": {k: pair(b) for k, b in self.band.items()},
            "band_ensemble": {k: pair(b) for k, b in self.band_ensemble.items()},
            "band_clipped": list(self.band_clipped),
            "band_allowance": {k: _num(v) for k, v in self.allowance.items()},
            "members": list(self.members),
            "pairs_lost": self.pairs_lost,
            "separated": self.separated,
            "dt_s": self.run.dt_s,
            "warnings": list(self.warnings),
        }

    def __repr__(self) -> str:
        a, b = self.vehicles
        cm = self.metrics.get(MK.max_crush_m, math.nan)
        return (f"Collision({a.model} {a.mass_kg:g} kg at {a.speed_kmh:g} km/h vs {b.model} "
                f"{b.mass_kg:g} kg at {b.speed_kmh:g} km/h: mutual crush {cm:.3f} m, "
                f"dV {a.metrics.get('delta_v_mps', math.nan):.2f} / "
                f"{b.metrics.get('delta_v_mps', math.nan):.2f} m/s, "
                f"{len(self.warnings)} warnings)")
