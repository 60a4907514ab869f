"""Body and engine block into a rigid barrier (Kamal-type lumped model).

Two masses from one test mass ``M``: the engine block ``me = f M``
(``engine_fraction`` f, default 0.2, or the parameter ``ef`` when the option
is None) and the body ``mb = (1 - f) M``, both at the impact speed. The
front structure (a Kelvin element, the barrier models' parameter names)
acts between body and barrier; once the engine has travelled the gap
``eg`` it strikes the barrier through its own element (``ek``, ``ec``),
and the engine mounts (``mk``, ``mc``) tie it to the body::

    mb xb'' = -Ff + Fm,      me xe'' = -Fe - Fm

(see :mod:`crashlpm.models.kernel_bodyengine`). The barrier carries
``Ff + Fe``; :meth:`BodyEngineModel.barrier_parts` gives both parts. The
engine strike time (the first contact of the engine element) is the
metric ``engine_strike_time_s``.

Unloading (``unloading=``, default ``"plastic"``): a crushed front does not
spring back along its loading curve. Both barrier springs are
elasto-plastic, by the rule of the one-vehicle models (the front-structure
model's): below the largest deformation ``um`` reached (spring force
``Sm``) a spring follows the straight line of its unloading stiffness
``ku`` through ``(um, Sm)``, ``max(0, Sm + ku (u - um))``, to the
permanent set ``um - Sm / ku``, where it leaves the barrier (which never
pulls); it reloads along that line back to ``(um, Sm)`` and then follows
its loading curve. The energy it gives back is ``Sm^2 / (2 ku)``. The
front's unloading stiffness is the parameter ``ku`` (N/m); the engine
element's is ``eku_ratio`` times ``ek`` (``eku_ratio >= 1``: the line
never gives back more than the linear element stored). The dampers act on
top of the springs; the front's damper force is kept non-decreasing in the
rate (:mod:`crashlpm.models.damper`). ``unloading=None`` keeps the elastic
springs (fit files written before the rule existed load that way).

Calibration: ``crashlpm fit --model body-engine --channel BODY --channel2
ENGINE`` compares the model with both accelerometers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..errors import InputError, ParameterError
from .base import Model, Prepared
from .damper import monotone_damping
from .elements import Element
from .kelvin import contact_limits
from .kernel_bodyengine import T_SET, run_body_engine
from .params import ParameterSpec
from .stability import R_CT, R_KT, energy_reach, largest_eig, line_parts, tangents

__all__ = ["BodyEngineModel", "ENGINE_FRACTION", "UNLOADING"]

#: default engine share of the test mass
ENGINE_FRACTION = 0.2

_LINKS = (
    ParameterSpec("ek", "N/m", 1.0e4, 2.0e7, 1.5e6, "engine to barrier stiffness", "stiffness"),
    ParameterSpec("ec", "N*s/m", 100.0, 2.0e5, 5.0e3, "engine to barrier damping", "damping"),
    ParameterSpec("eg", "m", 0.02, 0.8, 0.3, "gap the engine travels before it strikes "
                  "the barrier", "gap", positive=True),
    ParameterSpec("mk", "N/m", 1.0e3, 1.0e7, 3.0e5, "engine mount stiffness", "stiffness"),
    ParameterSpec("mc", "N*s/m", 50.0, 1.0e5, 3.0e3, "engine mount damping", "damping"),
)
_UNLOAD = (
    ParameterSpec("ku", "N/m", 1.0e4, 1.0e8, 2.0e7, "unloading (and reloading) stiffness of "
                  "the crushed front structure", "stiffness", positive=True),
    ParameterSpec("eku_ratio", "1", 1.0, 50.0, 5.0, "unloading stiffness of the engine to "
                  "barrier element / its stiffness ek (>= 1)", "ratio", positive=True),
)
#: unloading rules
UNLOADING = (None, "plastic")
_FRACTION = ParameterSpec("ef", "1", 0.08, 0.35, ENGINE_FRACTION,
                          "engine block share of the test mass", "ratio", positive=True)


def _damping_end(element: Element, cols):
    """The damping line's named end ``v(n+1)`` per set, or None."""
    ends = [i for i, s in enumerate(element.specs) if s.end_of == "impact_speed"]
    return cols[:, ends[0]] if ends else None


@dataclass(frozen=True)
class BodyEngineModel(Model):
    """Body and engine block; see the module docstring.

    Parameters
    ----------
    variant : {"piecewise", "linear", "cubic"}
        Kind of the front structure's element.
    breakpoints : int
        Interior breakpoints of a piecewise front structure.
    engine_fraction : float or None
        Engine share of the test mass (default 0.2); None fits it (``ef``).
    contact : {"compression", "bilateral"}
        Whether the front structure and the engine element may pull.
    unloading : {"plastic", None}
        Elasto-plastic barrier springs (default; adds ``ku`` and
        ``eku_ratio``) or elastic ones; see the module docstring.
    """

    variant: str = "piecewise"
    breakpoints: int = 2
    engine_fraction: float | None = ENGINE_FRACTION
    contact: str = "compression"
    unloading: str | None = "plastic"
    front: Element = field(init=False, repr=False)

    name: ClassVar[str] = "body-engine"
    body_names: ClassVar[tuple[str, ...]] = ("body", "engine")


    front_names: ClassVar[tuple[str, ...]] = ("front", "engine")

    def front_crushes(self, res, params=None) -> dict[str, np.ndarray]:
        """The body's front and, after its gap, the engine block's own crush."""
        out = {"front": np.asarray(res.bodies[0].x, float)}
        if len(res.bodies) > 1:
            gap = float((params or {}).get("eg", 0.0) or 0.0)
            out["engine"] = np.maximum(0.0, np.asarray(res.bodies[1].x, float) - gap)
        return out
    def __post_init__(self) -> None:
        if self.variant not in ("piecewise", "linear", "cubic"):
            raise InputError(f"unknown body-engine variant {self.variant!r} "
                             "(expected piecewise, linear, cubic)")
        if not isinstance(self.breakpoints, (int, np.integer)) or isinstance(
                self.breakpoints, bool) or self.breakpoints < 0:
            raise InputError(f"breakpoints must be an integer >= 0, got {self.breakpoints!r}")
        f = self.engine_fraction
        if f is not None and not (isinstance(f, (int, float)) and not isinstance(f, bool)
                                  and math.isfinite(f) and 0 < f < 1):
            raise InputError(f"engine_fraction must be a share between 0 and 1 (or None to "
                             f"fit it), got {f!r}")
        contact_limits(self.contact)
        if self.unloading not in UNLOADING:
            raise InputError(f"unknown unloading {self.unloading!r} (expected 'plastic' or None)")
        object.__setattr__(self, "front", Element(self.variant, int(self.breakpoints),
                                                  what="front structure"))

    @property
    def specs(self) -> tuple[ParameterSpec, ...]:
        return (self.front.specs + _LINKS
                + (_UNLOAD if self.unloading == "plastic" else ())
                + (() if self.engine_fraction is not None else (_FRACTION,)))

    def options(self) -> dict[str, Any]:
        opts: dict[str, Any] = {"variant": self.variant}
        if self.variant == "piecewise":
            opts["breakpoints"] = int(self.breakpoints)
        opts.update(engine_fraction=self.engine_fraction, contact=self.contact,
                    unloading=self.unloading)
        return opts

    @property
    def fit_settings(self) -> dict[str, dict[str, Any]]:
        """Calibration's default search, by optimizer (a user's settings win): DE with
        100 sets for at most 100 generations (about 10100 evaluations, where the
        one-vehicle rule of 10 sets per free parameter for 300 generations gave
        57000) and at most 30 iterations of each least-squares polish start; see
        docs/calibration.md for the figures on NHTSA test 10146."""
        return {"de": {"pop_size": 100, "max_generations": 100},
                "lsq": {"max_iterations": 30}}

    def _prepare(self, P, m1, v1, m2, v2, extrapolation) -> Prepared:
        ns = P.shape[0]
        nf = len(self.front.specs)
        # the front's damper force non-decreasing in rate, as in the two-vehicle model
        front = monotone_damping(self.front.coefficients(P[:, :nf], extrapolation=extrapolation),
                                 _damping_end(self.front, P[:, :nf]))
        plastic = self.unloading == "plastic"
        links = np.zeros((ns, 7))
        links[:, :5] = P[:, nf:nf + 5]
        if plastic:
            ku, ratio = P[:, nf + 5], P[:, nf + 6]
            for name, val, low in (("ku", ku, 0.0), ("eku_ratio", ratio, 1.0)):
                bad = ~(val > low) if low == 0.0 else ~(val >= low)
                if bad.any():
                    i = int(np.argmax(bad))
                    raise ParameterError(f"set {i}: parameter {name!r} must be "
                                         f"{'> 0 N/m' if low == 0.0 else '>= 1'}, got {val[i]!r}")
            links[:, 5] = ku
            links[:, 6] = ratio * links[:, 0]
        nfrac = nf + (7 if plastic else 5)
        frac = (np.full(ns, float(self.engine_fraction)) if self.engine_fraction is not None
                else P[:, nfrac])
        if ((frac <= 0) | (frac >= 1)).any():
            i = int(np.argmax((frac <= 0) | (frac >= 1)))
            raise ParameterError(f"set {i}: parameter 'ef' must be between 0 and 1, got "
                                 f"{frac[i]!r}")
        me = frac * m1
        mb = m1 - me
        body = np.stack([1.0 / mb, 1.0 / me, v1])
        return Prepared(n_sets=ns, masses=np.stack([mb, me], axis=1),
                        speeds=np.stack([v1, v1], axis=1),
                        args={"front": front, "links": links, "body": body})

    def _kernel(self, prep, ref, wts, code, dt, n, store, nterm):
        gate, floor = contact_limits(self.contact)
        return run_body_engine(prep.args["front"], prep.args["links"], prep.args["body"], ref,
                               wts, scheme=code, gate=gate, floor=floor, dt=dt, n=n,
                               store=store, nterm=nterm,
                               plastic=self.unloading == "plastic")

    def _permanent_set(self, prep, track):
        """The body's crush when the front leaves the barrier (None: elastic): the one
        definition of the search, the polish and the report (see
        :func:`~crashlpm.models.kernel_bodyengine.be_kernel`)."""
        if self.unloading != "plastic":
            return None
        return track[T_SET].copy()

    def _responses(self, prep, out, t):
        rows = [np.ascontiguousarray(out[k].T) for k in range(9)]
        x = np.stack([rows[0], rows[4]], axis=1)
        v = np.stack([rows[1], rows[5]], axis=1)
        a = np.stack([rows[2], rows[6]], axis=1)
        f = np.stack([rows[3], rows[7]], axis=1)
        nan = np.full_like(rows[8], np.nan)
        return x, v, a, f, {"mount_force_n": np.stack([rows[8], nan], axis=1)}

    def _energy_ratio(self, prep, last):
        m = prep.masses
        v0 = prep.speeds[:, 0]
        with np.errstate(invalid="ignore", over="ignore"):
            return (m[:, 0] * last[1] ** 2 + m[:, 1] * last[5] ** 2) / (
                (m[:, 0] + m[:, 1]) * v0 ** 2)

    def _step_rates(self, prep, run, crush_limit_m):
        front, links, body = prep.args["front"], prep.args["links"], prep.args["body"]
        mb, me = 1.0 / body[0], 1.0 / body[1]
        v0 = body[2]
        if run is None:
            xhi = energy_reach(front, 0.5 * (mb + me) * v0 * v0, crush_limit_m)
        else:
            xhi = run[1][0]
        T = tangents(front, 0.0, xhi, 0.0, v0)
        k1, c1 = T[R_KT], T[R_CT]
        ke, ce, km, cm = links[:, 0], links[:, 1], links[:, 3], links[:, 4]
        if self.unloading == "plastic":  # the unloading lines are stiffer than the curves
            k1 = np.maximum(k1, links[:, 5])
            ke = links[:, 6]
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            # M^-1 K with both barrier elements engaged (the stiffer case)
            w2 = largest_eig((k1 + km) / mb, -km / mb, -km / me, (ke + km) / me)
            rate = largest_eig((c1 + cm) / mb, -cm / mb, -cm / me, (ce + cm) / me)

        def parts():
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                return line_parts(self.front, T, offset=0, mass=mb, k_rate=k1 / mb,
                                  c_rate=c1 / mb)

        return w2, rate, parts

    # -- what the barrier sees -------------------------------------------------------
    def barrier_parts(self, result) -> dict:
        """Force of each element on the barrier, N: the front structure and the engine."""
        return {"front structure": result.bodies[0].force,
                "engine to barrier": result.bodies[1].force}

    @staticmethod
    def engine_strike_time(result) -> float:
        """First time the engine element carries force, s after contact (NaN: never)."""
        f = np.asarray(result.bodies[1].force)
        hit = np.flatnonzero(f != 0.0)
        return float(result.t[hit[0]]) if hit.size else float("nan")

