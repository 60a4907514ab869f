"""Kelvin models of a vehicle against a rigid barrier (Munyazikwiye et al. 2018, 2017b, 003).

``m x'' = -F``, ``F = k(x) x + c(v) v`` with ``x`` the crush (forward
displacement since contact) and ``v = x'``:

``kelvin-linear``    ``k``, ``c``
``kelvin-cubic``     ``k x + kn x^3`` and ``c v + cn v^3`` (Munyazikwiye et al. 2016)
``kelvin-piecewise`` ``k(x)``, ``c(v)`` piecewise linear (Munyazikwiye et al. 2018, Eq. 5),
                     any number of interior breakpoints (2 = Munyazikwiye et al.'s 12
                     values plus the line ends ``x3``, ``v3``)

Contact (``contact=``)
    ``"compression"`` (default): a barrier cannot pull the car back, so
    the force is ``max(k x + c v, 0)`` while ``x >= 0`` and zero after the
    car has left (``x < 0``). Contact ends the moment the damper would
    pull harder than the spring pushes; the car then flies off at its
    rebound velocity. ``"bilateral"``: Munyazikwiye et al.'s Kelvin element, which
    may pull (tension) and acts at any ``x``: use it to repeat their numbers.

Unloading (``unloading=``), an extension of Munyazikwiye et al.: real crush is mostly
plastic, so a car rebounds much less than an elastic spring returns.
``None`` (default) is Munyazikwiye et al.'s elastic spring: it unloads along its
loading curve and gives back all its energy. ``"plastic"`` adds the
parameter ``ku_ratio`` (r >= 1) and makes the spring elasto-plastic: once
the crush falls below its running maximum ``xm`` (spring force ``Fm =
k(xm) xm``), the structure unloads along the straight line of its own
stiffness ``ku = r Fm / xm`` (r times the secant stiffness at ``xm``),
``Fs = max(0, Fm + ku (x - xm))``, whatever the loading curve does below
``xm``; it reloads along the same line back to ``(xm, Fm)`` and then
follows the loading curve again. The permanent set is ``xp = xm - Fm / ku
= xm (1 - 1/r)`` and the energy given back ``Fm^2 / (2 ku) = Fm xm /
(2 r)``; with no damping a car of mass ``m`` leaves the barrier at
``e v0`` with ``e = sqrt(Fm^2 / (ku m v0^2))`` (all of ``m v0^2 / 2`` went
into the spring at ``xm``). ``r = 1`` unloads along the secant to the
origin (no permanent set; for a linear spring the elastic case). The
damper acts on top of the spring and the barrier never pulls.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..errors import InputError, ParameterError
from .base import Model
from .elements import Element
from .engine import Prepared
from .engine_sdof import KU_RATIO, contact_limits, run_sdof
from .params import ParameterSpec
from .stability import R_CT, R_KMAX, R_KT, energy_reach, line_parts, sdof_rates, tangents

# run_sdof, contact_limits and KU_RATIO live in .engine_sdof (importable from here too)
__all__ = ["KelvinModel", "UNLOADING", "run_sdof", "contact_limits", "KU_RATIO"]

UNLOADING = (None, "plastic")


@dataclass(frozen=True)
class KelvinModel(Model):
    """A vehicle into a rigid barrier, one Kelvin element.

    Parameters
    ----------
    kind : {"linear", "cubic", "piecewise"}
    breakpoints : int
        Interior breakpoints of the piecewise lines (default 2, Munyazikwiye et al.'s).
    contact : {"compression", "bilateral"}
        See the module docstring.
    unloading : {None, "plastic"}
        See the module docstring; ``"plastic"`` adds ``ku_ratio``.
    """

    kind: str = "piecewise"
    breakpoints: int = 2
    contact: str = "compression"
    unloading: str | None = None
    element: Element = field(init=False, repr=False)

    body_names: ClassVar[tuple[str, ...]] = ("vehicle",)

    def __post_init__(self) -> None:
        if self.kind not in ("linear", "cubic", "piecewise"):
            raise InputError(f"unknown Kelvin kind {self.kind!r}")
        if not isinstance(self.breakpoints, (int, np.integer)) or isinstance(
                self.breakpoints, bool) or self.breakpoints < 0:
            raise InputError(f"breakpoints must be an integer >= 0, got {self.breakpoints!r}")
        contact_limits(self.contact)
        if self.unloading not in UNLOADING:
            raise InputError(f"unknown unloading {self.unloading!r} (expected None or 'plastic')")
        object.__setattr__(self, "element", Element(self.kind, int(self.breakpoints)))

    @property
    def name(self) -> str:  # type: ignore[override]
        return f"kelvin-{self.kind}"

    @property
    def specs(self) -> tuple[ParameterSpec, ...]:
        extra = (KU_RATIO,) if self.unloading == "plastic" else ()
        return self.element.specs + extra

    def options(self) -> dict[str, Any]:
        opts: dict[str, Any] = {"contact": self.contact, "unloading": self.unloading}
        if self.kind == "piecewise":
            opts = {"breakpoints": int(self.breakpoints), **opts}
        return opts

    def _prepare(self, P, m1, v1, m2, v2, extrapolation) -> Prepared:
        ne = len(self.element.specs)
        coef = self.element.coefficients(P[:, :ne], extrapolation=extrapolation)
        ns = P.shape[0]
        body = np.zeros((3, ns))
        body[0] = 1.0 / m1
        body[1] = v1
        if self.unloading == "plastic":
            body[2] = P[:, ne]
            if (body[2] < 1.0).any():
                i = int(np.argmax(body[2] < 1.0))
                raise ParameterError(f"set {i}: parameter 'ku_ratio' must be >= 1, "
                                     f"got {body[2, i]!r}")
        fusable = (self.kind != "cubic" and self.element.n_hinges <= 2
                   and (extrapolation == "linear" or self.kind == "linear"))
        return Prepared(n_sets=ns, masses=m1[:, None], speeds=v1[:, None],
                        args={"coef": coef, "body": body, "fusable": fusable})

    def _kernel(self, prep, ref, wts, code, dt, n, store, nterm=4):
        gate, floor = contact_limits(self.contact)
        maps = np.zeros((1, 2, prep.n_sets))
        return run_sdof(prep.args["coef"], prep.args["body"], maps, ref, wts, code,
                        plastic=int(self.unloading == "plastic"), gate=gate,
                        floor=floor, dt=dt, n=n, store=store, nterm=nterm,
                        fusable=prep.args["fusable"])

    def _permanent_set(self, prep, track):
        if self.unloading != "plastic":
            return None
        return track[0] * (1.0 - 1.0 / prep.args["body"][2])

    def _responses(self, prep, out, t):
        x, v, a, f = (np.ascontiguousarray(out[k].T)[:, None, :] for k in range(4))
        return x, v, a, f, {}

    def _step_rates(self, prep, run, crush_limit_m):
        coef = prep.args["coef"]
        body = prep.args["body"]
        m_inv, v0 = body[0], body[1]
        plastic = self.unloading == "plastic"
        bilateral = self.contact == "bilateral"
        if run is None:
            reach = energy_reach(coef, 0.5 * v0 * v0 / m_inv, crush_limit_m)
            T = tangents(coef, -reach if bilateral else 0.0, reach, 0.0, v0)
            with np.errstate(over="ignore", invalid="ignore"):
                kt = np.maximum(T[R_KT], body[2] * T[R_KMAX]) if plastic else T[R_KT]
                w2, rate = kt * m_inv, T[R_CT] * m_inv
        else:  # one compiled pass: this runs after every population of a calibration
            last, track = run
            T = np.empty((8, prep.n_sets))
            sdof_rates(coef.lin, coef.hk, coef.hb, coef.hc, coef.hw, body, last[0], last[1],
                       track[0], int(plastic), int(bilateral), T)
            kt, w2, rate = T[R_KT], T[6], T[7]
        return w2, rate, lambda: line_parts(self.element, T, offset=0, mass=1.0 / m_inv,
                                            k_rate=w2, c_rate=rate, k_tangent=kt)

    def spring_force(self, params, x) -> np.ndarray:
        """Loading-curve spring force ``k(x) x`` of one set at crushes ``x``, N."""
        coef = self.element.coefficients(self.vector(params)[None, :len(self.element.specs)])
        x = np.asarray(x, float)
        return coef.stiffness(x) * x

    def damper_force(self, params, v) -> np.ndarray:
        """Damper force ``c(v) v`` of one set at speeds ``v``, N."""
        coef = self.element.coefficients(self.vector(params)[None, :len(self.element.specs)])
        v = np.asarray(v, float)
        return coef.damping(v) * v
