"""Two barrier fronts in series: the head-on collision of two one-mass barrier models.

Each car is a one-mass barrier model (``front-structure`` or a Kelvin
model) with its own mass and speed; its barrier element is its front. The
two fronts meet at a massless interface (:mod:`.kernel_collision`: the
force balance, its one root, the contact rule, the integration), each
crushing at its own rate, so a rate law or damper acts on the front's own
crush rate and not on the closing speed. A one-mass model's front in a
barrier test is the same element: a car parked against a rigid, immovable
partner runs exactly its barrier test. Contact is compression-only
whatever the model's own rule (a Kelvin model's ``bilateral`` element pulls
on a wall; two fronts never pull each other).

:func:`run_collision` runs a population of pairs (set ``j`` of front a
against set ``j`` of front b) in one compiled call and returns a
:class:`CollisionBatch`. Not public: use :func:`crashlpm.collide`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .checks import time_grid
from .front import UNLOADING_CURVES, FrontStructureModel
from .kelvin import KelvinModel
from .kernel_collision import N_OUT, OUT_ROWS, collision_kernel
from .kernel_sdof import P_HINGE, pack_sdof

__all__ = ["Front", "front_of", "run_collision", "CollisionBatch", "FRONT_MODELS"]

#: the model families whose barrier element can be a car's front in a collision
FRONT_MODELS = ("front-structure", "kelvin-linear", "kelvin-cubic", "kelvin-piecewise")


@dataclass(frozen=True, eq=False)
class Front:
    """One car's front for a population: kernel rows and unloading code.

    Attributes
    ----------
    par : ndarray (rows, n_sets)
        The one-mass kernel's parameter rows (:func:`~.kernel_sdof.pack_sdof`).
    kind : ndarray (1, n_sets)
        Unloading code (``plastic``) of each set.
    """

    par: np.ndarray
    kind: np.ndarray

    @property
    def n_sets(self) -> int:
        return self.par.shape[1]

    @property
    def hinges(self) -> int:
        return (self.par.shape[0] - P_HINGE) // 4

    def take(self, index) -> Front:
        """The front of the sets ``index`` (in that order, repeats allowed)."""
        i = np.asarray(index, dtype=int)
        return Front(np.ascontiguousarray(self.par[:, i]), np.ascontiguousarray(self.kind[:, i]))

    def padded(self, hinges: int) -> Front:
        """The same front with ``hinges`` rows per hinge block (the added hinges have
        no slope change and lie at +inf: they add nothing)."""
        nh = self.hinges
        if hinges == nh:
            return self
        ns = self.n_sets
        blocks = [self.par[:P_HINGE]]
        for k in range(4):
            blocks.append(self.par[P_HINGE + k * nh:P_HINGE + (k + 1) * nh])
            blocks.append(np.full((hinges - nh, ns), np.inf) if k % 2 else
                          np.zeros((hinges - nh, ns)))
        return Front(np.ascontiguousarray(np.concatenate(blocks)), self.kind)

    @staticmethod
    def concat(fronts) -> Front:
        """One front of the sets of several (of any models and hinge counts)."""
        nh = max(f.hinges for f in fronts)
        fronts = [f.padded(nh) for f in fronts]
        return Front(np.ascontiguousarray(np.concatenate([f.par for f in fronts], axis=1)),
                     np.ascontiguousarray(np.concatenate([f.kind for f in fronts], axis=1)))


def front_of(model, P, *, extrapolation: str = "linear") -> Front:
    """The front of a one-mass barrier ``model`` for the parameter sets ``P``.

    Parameters
    ----------
    model : FrontStructureModel or KelvinModel
    P : array_like (n_sets, n_params)
    extrapolation : {"linear", "hold"}
        The engine's rule beyond the piecewise lines' ends.

    Raises
    ------
    InputError
        for a model that is not a one-mass barrier model.
    """
    if isinstance(model, FrontStructureModel):
        plastic = UNLOADING_CURVES[model.unloading_curve]
    elif isinstance(model, KelvinModel):
        plastic = int(model.unloading == "plastic")
    else:
        raise InputError(f"model {model.name!r} has no single barrier front (expected one of "
                         f"{', '.join(FRONT_MODELS)})")
    P = np.atleast_2d(np.asarray(P, dtype=float))
    ns = P.shape[0]
    prep = model._prepare(P, np.ones(ns), np.ones(ns), None, None, extrapolation)
    coef = prep.args["coef"]
    par, _ = pack_sdof(coef.lin, coef.hk, coef.hb, coef.hc, coef.hw, prep.args["body"],
                       scheme=1, plastic=plastic, fast=0, nterm=1, gate=0.0, floor=0.0,
                       dt=1e-4, n=1, store=0)
    return Front(np.ascontiguousarray(par), np.full((1, ns), float(plastic)))


@dataclass(frozen=True, eq=False)
class CollisionBatch:
    """Time histories of a population of collisions (each row ``(n_sets, n)``).

    Attributes
    ----------
    t : ndarray (n,)
        Time from contact, s.
    mass_kg, speed_mps : ndarray (2, n_sets)
        Each car's mass and speed toward the other at contact.
    s, w, a : ndarray (2, n_sets, n)
        Each car's own displacement (m), velocity (m/s) and acceleration
        (m/s^2), forward (toward the other car) positive.
    u, r : ndarray (2, n_sets, n)
        Each front's crush (m) and crush rate (m/s).
    force : ndarray (n_sets, n)
        The force between the fronts, N (compression positive).
    largest_crush_m : ndarray (2, n_sets)
        Largest crush each front reached.
    dt_s : float
    """

    t: np.ndarray
    mass_kg: np.ndarray
    speed_mps: np.ndarray
    s: np.ndarray
    w: np.ndarray
    a: np.ndarray
    u: np.ndarray
    r: np.ndarray
    force: np.ndarray
    largest_crush_m: np.ndarray
    dt_s: float

    @property
    def n_sets(self) -> int:
        return self.force.shape[0]

    @property
    def mutual_crush(self) -> np.ndarray:
        """``s_a + s_b`` (m), the closing displacement (the sum of the fronts'
        crushes while they touch)."""
        return self.s[0] + self.s[1]

    def energy_absorbed(self) -> np.ndarray:
        """Work done on each front, ``int F du_i`` (J, trapezoid), ``(2, n_sets, n)``."""
        f = self.force
        fm = 0.5 * (f[:, 1:] + f[:, :-1])
        out = np.zeros_like(self.u)
        out[:, :, 1:] = np.cumsum(fm[None] * np.diff(self.u, axis=2), axis=2)
        return out

    def momentum(self) -> np.ndarray:
        """``m_a w_a - m_b w_b`` (kg m/s), the momentum over the ground along car
        a's direction, ``(n_sets, n)``."""
        return (self.mass_kg[0][:, None] * self.w[0]
                - self.mass_kg[1][:, None] * self.w[1])


def run_collision(front_a: Front, front_b: Front, *, mass_kg, speed_mps, dt: float = 1e-4,
                  duration: float = 0.25) -> CollisionBatch:
    """Run set ``j`` of ``front_a`` against set ``j`` of ``front_b`` for every ``j``.

    Parameters
    ----------
    front_a, front_b : Front
        Of the same number of sets.
    mass_kg, speed_mps : array_like (2,) or (2, n_sets)
        Each car's mass (kg, > 0) and speed over the ground toward the other
        (m/s, >= 0; their sum > 0).
    dt, duration : float
        Step and length of the run, s.
    """
    ns = front_a.n_sets
    if front_b.n_sets != ns:
        raise InputError(f"fronts of {ns} and {front_b.n_sets} sets: pair them set by set")
    m = np.broadcast_to(np.asarray(mass_kg, dtype=float).reshape(2, -1), (2, ns)).copy()
    v = np.broadcast_to(np.asarray(speed_mps, dtype=float).reshape(2, -1), (2, ns)).copy()
    if not (np.isfinite(m).all() and (m > 0).all()):
        raise InputError(f"masses must be finite and > 0 kg, got {m.tolist()!r}")
    if not (np.isfinite(v).all() and (v >= 0).all() and (v.sum(axis=0) > 0).all()):
        raise InputError("speeds must be finite and >= 0 m/s toward each other, with a "
                         f"positive closing speed, got {v.tolist()!r}")
    if not (math.isfinite(dt) and dt > 0 and math.isfinite(duration) and duration > dt):
        raise InputError(f"dt {dt!r} s and duration {duration!r} s: expected 0 < dt < duration")
    dt, n = time_grid(dt=dt, duration=duration)
    t = np.arange(n) * dt
    out = np.zeros((N_OUT, n, ns))
    track = np.zeros((4, ns))
    cfg = np.array([dt, n, 1], dtype=np.float64)
    collision_kernel(front_a.par, front_b.par, front_a.kind, front_b.kind,
                     np.ascontiguousarray(1.0 / m), np.ascontiguousarray(v), cfg, out, track)
    rows = {name: np.ascontiguousarray(out[k].T) for k, name in enumerate(OUT_ROWS)}
    pair = lambda q: np.stack([rows[f"{q}_a"], rows[f"{q}_b"]])  # noqa: E731
    return CollisionBatch(t=t, mass_kg=m, speed_mps=v, s=pair("s"), w=pair("w"), a=pair("a"),
                          u=pair("u"), r=pair("r"), force=rows["force"],
                          largest_crush_m=np.stack([track[0], track[2]]), dt_s=float(dt))
