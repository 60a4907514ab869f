"""Vehicle and occupant into a rigid barrier, two masses
(Munyazikwiye, Karimi and Robbersmyr 2016 and 2017).

The vehicle (``x1``, mass ``m1``) crushes its front structure against the
barrier; the occupant (``x2``, ``m2``) moves forward relative to it by
``s = x2 - x1`` and is held by the restraint once its slack ``delta`` is
taken up (Munyazikwiye, Karimi and Robbersmyr 2017, Eq 5)::

    m1 x1'' = -F_str + F_rest,   m2 x2'' = -F_rest
    F_str  = k(x1) x1 + c(x1') x1'                      (barrier contact)
    F_rest = kr(d) d + cr(s') s'   for s >= delta, else 0,  d = s - delta

Variants (parameter names are the barrier models' for the structure and the
same with an ``r`` prefix for the restraint):

``"cubic"``      the 2016 paper's Model 1: structure ``k, kn, c, cn``
                 (linear plus cubic), restraint linear ``rk, rc``: 6
                 parameters.
``"piecewise"``  the 2016 paper's Model 2 and the 2017 paper: both elements
                 piecewise linear with ``breakpoints`` interior breakpoints.
                 The papers count 18 values for one breakpoint and 24 for
                 two: they leave out the ends of the lines (the crush at the
                 end of the stiffness line and the impact speed, fixed from
                 the test), which are named parameters here (``x(n+1)``,
                 ``v(n+1)``, ``rx(n+1)``, ``rv(n+1)``), marked ``end_of``
                 like ``kelvin-piecewise``'s ``x3``/``v3``: 20 and 28
                 names, 16 and 24 free values.
``"front"``      the vehicle as :class:`~crashlpm.models.front.FrontStructureModel`
                 (``f0..fn``, ``xn``, ``ku`` and the rate law's parameters;
                 options ``segments``, default 8, and ``rate``), always
                 elasto-plastic; restraint linear ``rk, rc``.

Unloading of the vehicle element (``unloading``): ``None`` (the papers'
elastic spring, default of the cubic and piecewise variants) or
``"plastic"`` (adds ``ku_ratio``): elasto-plastic, the rule of the
one-mass models (see :mod:`crashlpm.models.kelvin`), run by the same
compiled rule in :mod:`crashlpm.models.kernel_2dof`.

Options: ``slack_m`` (delta, m, default 0; ``"fit"`` makes it the
parameter ``delta``, fitted with the others); ``slack_rule="offset"`` (the
belt stretches by ``s - delta``: the force starts from zero, default; its
damper force is limited to its spring force, so it grows in with the stretch,
see :mod:`crashlpm.models.kernel_2dof`) or
``"seed"`` (the printed form ``kr s`` of the 2017 paper once ``s >=
delta``: a jump of ``kr delta`` at engagement); ``contact="compression"``
(the barrier only pushes and the restraint only pulls, default) or
``"bilateral"`` (the papers' elements, which may act both ways).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..errors import InputError, ParameterError
from ..metricspec import MK
from .base import Model
from .elements import Element
from .engine import Prepared
from .engine_chain import (
    chain_energy_ratio,
    chain_permanent_set,
    chain_prepared,
    chain_rates,
    chain_responses,
    run_chain,
)
from .engine_sdof import KU_RATIO, contact_limits
from .front import FrontStructureModel
from .params import ParameterSpec
from .stability import R_CT, R_KMAX, R_KT

# the chain engine (run_chain, chain_*) lives in .engine_chain (importable from here too)
__all__ = ["OccupantModel", "run_chain"]

SLACK_RULES = ("offset", "seed")
VARIANTS = ("front", "cubic", "piecewise")
#: the restraint slack as a parameter (``slack_m="fit"``)
SLACK_SPEC = ParameterSpec("delta", "m", 0.0, 0.15, 0.02,
                           "restraint slack: occupant travel before the restraint acts",
                           "slack")
UNLOADING = (None, "plastic")


def _front_tangent(front, P, body, run):
    """Tangent stiffness and damping of a tabulated front structure (element 1),
    :meth:`FrontStructureModel.tangents` at the fastest crush."""
    v0 = np.abs(body[2])
    vmax = v0 if run is None else np.maximum(v0, np.abs(run[0][1]))
    return front.tangents(P, body[3], body[4], body[5], vmax)


@dataclass(frozen=True)
class OccupantModel(Model):
    """Vehicle plus occupant; see the module docstring."""

    variant: str = "cubic"
    breakpoints: int = 2
    slack_m: float | str = 0.0
    slack_rule: str = "offset"
    contact: str = "compression"
    unloading: str | None = None
    segments: int = 8
    rate: str | None = "cowper-symonds"
    structure: Element = field(init=False, repr=False)
    restraint: Element = field(init=False, repr=False)
    front: FrontStructureModel | None = field(init=False, repr=False)

    name: ClassVar[str] = "occupant"
    body_names: ClassVar[tuple[str, ...]] = ("vehicle", "occupant")
    second_mass: ClassVar[str | None] = "the occupant's mass"
    #: the test mass of these formats includes the occupant (an NHTSA test
    #: weight includes its dummies)
    parts_of_test_mass: ClassVar[tuple[str, ...]] = ("ev5",)

    def __post_init__(self) -> None:
        if self.variant not in VARIANTS:
            raise InputError(f"unknown occupant variant {self.variant!r} (expected "
                             f"{', '.join(VARIANTS)})")
        if not isinstance(self.breakpoints, (int, np.integer)) or isinstance(
                self.breakpoints, bool) or self.breakpoints < 0:
            raise InputError(f"breakpoints must be an integer >= 0, got {self.breakpoints!r}")
        if self.slack_m != "fit" and not (
                isinstance(self.slack_m, (int, float)) and not isinstance(self.slack_m, bool)
                and math.isfinite(self.slack_m) and self.slack_m >= 0):
            raise InputError(f"slack_m must be a length >= 0 in m or 'fit' (the parameter "
                             f"delta), got {self.slack_m!r}")
        if self.slack_rule not in SLACK_RULES:
            raise InputError(f"unknown slack_rule {self.slack_rule!r} (expected offset or seed)")
        if self.unloading not in UNLOADING:
            raise InputError(f"unknown unloading {self.unloading!r} (expected plastic or None)")
        contact_limits(self.contact)
        bp = int(self.breakpoints)
        front = None
        if self.variant == "front":
            # a tabulated front is always elasto-plastic (its ku is a parameter)
            object.__setattr__(self, "unloading", "plastic")
            if self.contact != "compression":
                raise InputError("occupant variant 'front' has contact 'compression' only, "
                                 f"got {self.contact!r}")
            front = FrontStructureModel(segments=self.segments, rate=self.rate)
            st = Element("linear", what="front structure")
            object.__setattr__(st, "specs", front.specs)
            rs = Element("linear", prefix="r", what="restraint", typical_k=6.0e4,
                         typical_c=1.5e3)
        elif self.variant == "cubic":
            st = Element("cubic", what="front structure")
            rs = Element("linear", prefix="r", what="restraint", typical_k=6.0e4,
                         typical_c=1.5e3)
        else:
            st = Element("piecewise", bp, what="front structure")
            rs = Element("piecewise", bp, prefix="r", what="restraint", typical_k=6.0e4,
                         typical_c=1.5e3, x_end=0.3, v_end=10.0)
        if self.variant != "front" and self.unloading == "plastic":
            specs = st.specs + (KU_RATIO,)
            st = Element(st.kind, bp, what="front structure") if st.kind == "piecewise" \
                else Element(st.kind, what="front structure")
            object.__setattr__(st, "specs", specs)
        object.__setattr__(self, "structure", st)
        object.__setattr__(self, "restraint", rs)
        object.__setattr__(self, "front", front)

    @property
    def plastic(self) -> int:
        """Element 1's unloading code in the two-mass kernel (0, 1, 2)."""
        return 2 if self.variant == "front" else 1 if self.unloading == "plastic" else 0

    @property
    def fitted_slack(self) -> bool:
        """Whether the slack is a parameter (``delta``) rather than an option."""
        return isinstance(self.slack_m, str)

    @property
    def specs(self) -> tuple[ParameterSpec, ...]:
        return self.structure.specs + self.restraint.specs + (
            (SLACK_SPEC,) if self.fitted_slack else ())

    def slack_of(self, params) -> float:
        """The restraint slack of one parameter set, m."""
        return float(self.as_dict(self.vector(params))["delta"]) if self.fitted_slack \
            else float(self.slack_m)

    def options(self) -> dict[str, Any]:
        opts: dict[str, Any] = {"variant": self.variant}
        if self.variant == "piecewise":
            opts["breakpoints"] = int(self.breakpoints)
        if self.variant == "front":
            opts.update(segments=int(self.segments), rate=self.rate)
        opts.update(slack_m=self.slack_m if self.fitted_slack else float(self.slack_m),
                    slack_rule=self.slack_rule,
                    contact=self.contact, unloading=self.unloading)
        return opts

    def _prepare(self, P, m1, v1, m2, v2, extrapolation) -> Prepared:
        kw = self._chain_args(P, m1, m2, v1, extrapolation)
        return chain_prepared(P.shape[0], *kw.pop("elements"), m1, m2, v1, **kw)

    def _chain_args(self, P, m1, m2, v1, extrapolation) -> dict[str, Any]:
        k = len(self.structure.specs)
        e2 = self.restraint.coefficients(P[:, k:k + len(self.restraint.specs)],
                                         extrapolation=extrapolation)
        slack = P[:, -1] if self.fitted_slack else float(self.slack_m)
        kw: dict[str, Any] = {"slack": slack,
                              "shift": slack if self.slack_rule == "offset" else 0.0}
        if self.front is not None:
            P1 = P[:, :k]
            n = int(self.segments)
            if (P1[:, n + 1] <= 0).any():
                i = int(np.argmax(P1[:, n + 1] <= 0))
                raise ParameterError(f"set {i}: parameter 'x{n}' must be > 0 m, "
                                     f"got {P1[i, n + 1]!r}")
            e1 = self.front.coefficients(P1, extrapolation=extrapolation)
            kw.update(unload=P1[:, n + 2], rate=self.front._rate_rows(P1), P1=P1)
        elif self.plastic == 1:
            e1 = self.structure.coefficients(P[:, :k - 1], extrapolation=extrapolation)
            kw.update(unload=P[:, k - 1])
        else:
            e1 = self.structure.coefficients(P[:, :k], extrapolation=extrapolation)
        kw["elements"] = (e1, e2)
        return kw

    def _kernel(self, prep, ref, wts, code, dt, n, store, nterm):
        gate, floor = contact_limits(self.contact)
        return run_chain(prep.args["e1"], prep.args["e2"], prep.args["body"], ref, wts, code,
                         gate1=gate, floor1=floor, floor2=floor, dt=dt, n=n, store=store,
                         nterm=nterm, plastic=self.plastic)

    def _tangent1(self, prep):
        body = prep.args["body"]
        if self.plastic == 2:
            return lambda T1, run: _front_tangent(self.front, prep.args["P1"], body, run)
        if self.plastic == 1:
            return lambda T1, run: (np.maximum(T1[R_KT], body[3] * T1[R_KMAX]), T1[R_CT])
        return None

    def _step_rates(self, prep, run, crush_limit_m):
        body = prep.args["body"]
        link_lo = -np.inf if self.contact == "bilateral" else 0.0 \
            if self.slack_rule == "offset" else body[6]
        return chain_rates(prep.args["e1"], prep.args["e2"], body, run,
                           crush_limit_m, elements=(self.structure, self.restraint),
                           offset2=len(self.structure.specs),
                           bilateral1=self.contact == "bilateral", link_lo=link_lo,
                           shift=body[7], tangent1=self._tangent1(prep))

    def _permanent_set(self, prep, track):
        return chain_permanent_set(self.plastic, prep, track)

    def _energy_ratio(self, prep, last):
        return chain_energy_ratio(prep, last)

    def barrier_parts(self, result) -> dict:
        """Force of each element on the barrier, N (``{name: series}``): the
        front structure element, which carries all of it."""
        return {"front structure": result.bodies[0].force}

    def _responses(self, prep, out, t):
        x, v, a, f = chain_responses(out)
        excursion = x[:, 1] - x[:, 0]
        extra = {MK.excursion_m: np.stack([np.full_like(excursion, np.nan), excursion], axis=1)}
        return x, v, a, f, extra
