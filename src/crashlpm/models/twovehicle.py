"""Two vehicles in a frontal impact: bullet and target (Munyazikwiye, Karimi and
Robbersmyr 2017; 2016).

Each car's front is a Kelvin element (``b`` prefix: bullet, ``t``: target).
The two elements act in series through a massless interface node, so they
carry one force ``F``. The relative motion is one mass, the effective mass
(Munyazikwiye, Karimi and Robbersmyr 2017, Eqs 1-13)::

    Me = M1 M2 / (M1 + M2),   Me alpha'' = -F,   alpha(0) = 0,   alpha'(0) = v1 + v2

with ``alpha`` the closing displacement (the mutual crush while the cars
close). The node is solved exactly, not by a combined element: ``ub + ut =
alpha`` and ``Sb(ub) + cb ub' = St(ut) + ct ut'`` make a first-order
equation for the node, integrated in closed form at every step (see
:mod:`crashlpm.models.kernel_twovehicle`). The papers' combined element
``k = kb kt / (kb + kt)``, ``c = cb ct / (cb + ct)`` is exact only for
linear elements with ``kb / cb = kt / ct``; otherwise the exact series
response differs (``kb 8e5, cb 4e4, kt 6e5, ct 5e3``: the bullet's crush
share by about a third).

Frames: each car's speed is over the ground and positive toward the other
car, as a test file gives them (NHTSA: the bullet at the closing speed, a
parked target at 0). Each car's motion follows from momentum (the gamma
factors ``g1 = M2 / (M1 + M2)``, ``g2 = M1 / (M1 + M2)``), in its own frame
(forward positive, toward the other car, so both crash pulses are
negative)::

    a_i = g_i alpha'',  v_i = v_i(0) + g_i (alpha' - alpha'(0)),
    x_i = v_i(0) t + g_i (alpha - alpha'(0) t)

so ``M1 v1 - M2 v2`` (the momentum in the bullet's direction) stays equal
to its initial value at every sample, up to rounding. A parked target
moves backward: its velocity in its own frame goes negative.

Well posed: each front's spring force is non-decreasing in its crush up to
the end of its stiffness line and its damper force non-decreasing in its
rate (:mod:`crashlpm.models.damper`), so the node's force balance has one
root for every state and the result converges with the step.

``speed2_mps`` is the target's speed toward the bullet (0: parked; negative:
moving away, a rear impact); the closing speed must be positive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..errors import InputError
from .base import Model, Prepared
from .damper import well_posed
from .elements import Element
from .kelvin import contact_limits
from .kernel_twovehicle import T_RBMAX, T_RTMAX, T_UBMAX, T_UTMAX, run_two_vehicle
from .params import ParameterSpec
from .stability import R_CT, R_KT, Part, energy_reach, series, series_reach, tangents

__all__ = ["TwoVehicleModel"]


@dataclass(frozen=True)
class TwoVehicleModel(Model):
    """Bullet into target, Kelvin elements in series.

    Parameters
    ----------
    variant : {"piecewise", "linear", "cubic"}
        Kind of both cars' elements (Munyazikwiye et al. 2017a: piecewise; its Eqs 14-15: cubic).
    breakpoints : int
        Interior breakpoints of each piecewise line (Munyazikwiye et al. 2017a: 2, 24 values).
    contact : {"compression", "bilateral"}
        Whether the cars can pull on each other (Munyazikwiye et al.'s Kelvin element) or not.
    """

    variant: str = "piecewise"
    breakpoints: int = 2
    contact: str = "compression"
    bullet: Element = field(init=False, repr=False)
    target: Element = field(init=False, repr=False)

    name: ClassVar[str] = "two-vehicle"
    body_names: ClassVar[tuple[str, ...]] = ("bullet", "target")
    second_mass: ClassVar[str | None] = "the target vehicle's mass"
    second_speed: ClassVar[bool] = True
    #: where each car's lines end at calibration, as a share of the test's mutual
    #: crush and closing speed: 1, since a car's own crush and rate never exceed
    #: them (on the vehicle-to-vehicle reference a half share predicted no better)
    LINE_END_SHARE: ClassVar[float] = 1.0

    def __post_init__(self) -> None:
        if self.variant not in ("piecewise", "linear", "cubic"):
            raise InputError(
                f"unknown two-vehicle variant {self.variant!r} (expected piecewise, linear, cubic)"
            )
        if not isinstance(self.breakpoints, (int, np.integer)) or isinstance(
                self.breakpoints, bool) or self.breakpoints < 0:
            raise InputError(f"breakpoints must be an integer >= 0, got {self.breakpoints!r}")
        contact_limits(self.contact)
        bp = int(self.breakpoints)
        object.__setattr__(self, "bullet", Element(
            self.variant, bp, prefix="b", what="bullet front structure",
            typical_k=8.0e5, x_end=0.5, v_end=30.0))
        object.__setattr__(self, "target", Element(
            self.variant, bp, prefix="t", what="target front structure",
            typical_k=8.0e5, x_end=0.5, v_end=30.0))

    @property
    def specs(self) -> tuple[ParameterSpec, ...]:
        return self.bullet.specs + self.target.specs

    def options(self) -> dict[str, Any]:
        opts: dict[str, Any] = {"variant": self.variant, "contact": self.contact}
        if self.variant == "piecewise":
            opts["breakpoints"] = int(self.breakpoints)
        return opts

    @property
    def fit_settings(self) -> dict[str, dict[str, Any]]:
        """Calibration's default search, by optimizer (a user's settings win): for the
        piecewise fronts (24 free parameters with the line ends fixed) DE with 72
        sets for 200 generations (no convergence stop: the population's costs
        bunch long before it leaves a basin) and at most 30 iterations of each
        least-squares polish start, see docs/models.md and docs/calibration.md for
        the cost against the budget on NHTSA test 7292; the optimizer's own
        defaults for the linear and cubic fronts."""
        if self.variant != "piecewise":
            return {}
        return {"de": {"pop_size": 72, "max_generations": 200, "tol": 0.0},
                "lsq": {"max_iterations": 30}}

    def line_ends(self, *, mutual_crush_m: float, closing_speed_mps: float) -> dict[str, float]:
        """Fixed ends of each car's piecewise lines at calibration: the last crush
        breakpoint (``bx3``, ``tx3`` with two interior breakpoints) at the test's
        mutual crush, the last rate breakpoint (``bv3``, ``tv3``) at the closing
        speed (times :data:`LINE_END_SHARE`). No breakpoint a car's own crush or
        rate can reach is cut off, and the lines extrapolate beyond their ends.
        Empty for linear and cubic elements."""
        out = {}
        for s in self.specs:
            if s.end_of == "max_crush" and math.isfinite(mutual_crush_m) and mutual_crush_m > 0:
                out[s.name] = self.LINE_END_SHARE * float(mutual_crush_m)
            elif s.end_of == "impact_speed" and closing_speed_mps > 0:
                out[s.name] = self.LINE_END_SHARE * float(closing_speed_mps)
        return out

    def _prepare(self, P, m1, v1, m2, v2, extrapolation) -> Prepared:
        ns = P.shape[0]
        nb = len(self.bullet.specs)
        # both fronts' forces non-decreasing in crush and in rate: the node's balance has
        # one root (crashlpm.models.damper)
        cb = self._well_posed(self.bullet, P[:, :nb], extrapolation)
        ct = self._well_posed(self.target, P[:, nb:], extrapolation)
        v2 = np.zeros(ns) if v2 is None else v2
        closing = v1 + v2
        if (closing <= 0).any():
            i = int(np.argmax(closing <= 0))
            raise InputError(
                f"closing speed v1 + v2 must be positive (set {i}: {v1[i]!r} + {v2[i]!r} m/s)"
            )
        mt = m1 + m2
        body = np.stack([mt / (m1 * m2), closing, m2 / mt, v1, m1 / mt, v2])
        return Prepared(n_sets=ns, masses=np.stack([m1, m2], axis=1),
                        speeds=np.stack([v1, v2], axis=1),
                        args={"cb": cb, "ct": ct, "body": body})

    front_names: ClassVar[tuple[str, ...]] = ("bullet", "target")

    def front_crushes(self, res, params=None) -> dict[str, np.ndarray]:
        """Each car's own crush of its front (the series node's split)."""
        return {name: np.asarray(b.extra["crush_m"], float)
                for name, b in zip(self.front_names, res.bodies)}

    def fronts(self, params, *, extrapolation: str = "linear"):
        """Both fronts' coefficients as the kernel runs them (bullet, target):
        :class:`~crashlpm.models.elements.ElementCoefficients` of one set per row of
        ``params`` (a mapping or a parameter matrix), with the rule of
        :mod:`crashlpm.models.damper` applied."""
        P = self.matrix(params)
        nb = len(self.bullet.specs)
        return (self._well_posed(self.bullet, P[:, :nb], extrapolation),
                self._well_posed(self.target, P[:, nb:], extrapolation))

    @staticmethod
    def _well_posed(element: Element, cols, extrapolation: str):
        """The element's coefficients with its spring force non-decreasing up to the end
        of its stiffness line and its damper force non-decreasing in rate."""
        return well_posed(element, cols, extrapolation)

    def _kernel(self, prep, ref, wts, code, dt, n, store, nterm):
        gate, floor = contact_limits(self.contact)
        return run_two_vehicle(prep.args["cb"], prep.args["ct"], prep.args["body"], ref, wts,
                               scheme=code, gate=gate, floor=floor, dt=dt, n=n, store=store,
                               nterm=nterm)

    def _step_rates(self, prep, run, crush_limit_m):
        cb, ct = prep.args["cb"], prep.args["ct"]
        body = prep.args["body"]
        m_inv, vc = body[0], body[1]
        if run is None:
            e = 0.5 * vc * vc / m_inv
            top = np.maximum(energy_reach(cb, e, crush_limit_m), energy_reach(ct, e, crush_limit_m))
            vlo = 0.0
        else:
            last, track = run
            top = track[0]
            vlo = np.minimum(last[1], 0.0)
        if run is None:
            # each front only as far as the other can push back (one force in series)
            xb, xt = series_reach(cb, ct, "k", top)
            wb, wt = series_reach(cb, ct, "c", vc)
        else:  # the range the run met (this runs after every population of a calibration)
            xb, xt = track[T_UBMAX], track[T_UTMAX]
            wb, wt = track[T_RBMAX], track[T_RTMAX]
        Tb = tangents(cb, 0.0, xb, vlo, wb)
        Tt = tangents(ct, 0.0, xt, vlo, wt)
        ks = series(Tb[R_KT], Tt[R_KT])
        cs = series(Tb[R_CT], Tt[R_CT])
        with np.errstate(over="ignore", invalid="ignore"):
            w2, rate = ks * m_inv, cs * m_inv

        def parts():
            what = "bullet and target fronts in series"
            m = np.broadcast_to(1.0 / m_inv, ks.shape)
            names_k = tuple(s.name for s in self.specs if s.kind == "stiffness")
            names_c = tuple(s.name for s in self.specs if s.kind == "damping")
            return (Part(what, "stiffness", names_k, ks, np.broadcast_to(top, ks.shape), m, w2),
                    Part(what, "damping", names_c, cs, np.broadcast_to(vc, ks.shape), m, rate))

        return w2, rate, parts

    def _responses(self, prep, out, t):
        al, ald, aldd, f, ub, ut = (np.ascontiguousarray(out[k].T) for k in range(6))
        body = prep.args["body"]
        v0 = body[1][:, None]
        ns, n = al.shape
        x = np.empty((ns, 2, n))
        v = np.empty((ns, 2, n))
        a = np.empty((ns, 2, n))
        for b, (g, vb) in enumerate(((body[2], body[3]), (body[4], body[5]))):
            g = g[:, None]
            vb = vb[:, None]
            x[:, b] = vb * t[None, :] + g * (al - v0 * t[None, :])
            v[:, b] = vb + g * (ald - v0)
            a[:, b] = g * aldd
        crush = np.stack([ub, ut], axis=1)
        force = np.stack([f, f], axis=1)
        return x, v, a, force, {"crush_m": crush, "total_crush_m": np.stack([al, al], axis=1)}
