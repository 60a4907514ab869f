"""Extrapolation rules: what a piecewise line does beyond the calibrated range.

A piecewise element (Munyazikwiye et al. 2018, Eq 5) has a stiffness line ``k(x)`` through
``(0, k1), (x1, k2), ..., (x(n+1), k(n+2))`` and a damping line ``c(v)``
through ``(0, c1), ..., (v(n+1), c(n+2))``. Calibration fixes the line
ends at the test's maximum crush and impact speed (``x(n+1) = Cm``,
``v(n+1) = v0``), so a prediction at a higher speed runs the lines beyond
the points they were fitted on. Three named rules say how:

``"linear"``
    Munyazikwiye et al. 2018, Eq 6: the end points are dropped and the first and last
    segments continue without limit. This is how calibration runs the
    model, and the paper's rule. A falling end segment (the paper's
    FEM-calibrated damping falls from ``c3`` = 38812 to ``c4`` = 5703
    N*s/m between 8.29 m/s and 56 km/h) crosses zero not far beyond the
    end (at 16.8 m/s = 60.5 km/h there); the engine then clamps the value
    at zero and flags the run ``unphysical``.
``"hold"``
    The end values hold beyond both ends (``k(x) = k(n+2)`` for ``x >
    x(n+1)``, ``k1`` for ``x < 0``, the same for ``c``). Never negative,
    but it also stops a rising stiffness from rising, and below zero
    (``v < 0``: the rebound) it differs from the calibration's own run.
``"linear-floor"`` (the default, :data:`DEFAULT_EXTRAPOLATION`)
    Linear, but beyond the upper end a line never falls below its end
    value: ``k(x) = max(k_linear(x), k(n+2))`` for ``x > x(n+1)``, the same
    for ``c(v)`` above ``v(n+1)``. A rising end segment continues as in
    the seed (the stiffening of a front structure that stacks up, which
    the paper's predictions at 64 and 72 km/h rely on); a falling one is
    held at its end value. Below the lower end it is linear, as
    calibration ran it.

Why ``linear-floor`` is the default:

* inside the calibrated range it is the calibration's rule, so the
  prediction at the calibration point reproduces the fit (unlike
  ``hold``, which changes the rebound phase, ``v < 0``);
* beyond the end it never needs the clamp at zero: the value stays at or
  above the end value, which calibration found positive, so the run is
  physical by construction instead of by a guard. With it the damper
  force ``c(v) v`` and the spring force ``k(x) x`` keep increasing with
  speed and crush beyond the calibration, as the rate-sensitive flow
  stress of steel and a crushing front structure do; a falling end
  segment extrapolated (``linear``) says instead that the structure gets
  weaker the harder it is hit, and soon that it pulls the car into the
  barrier;
* of the information in the fit it keeps the most that is supported: a
  rising trend where there is one (``hold`` throws it away), the end value
  where the trend is down (there is no evidence for how far it falls).

:func:`simulate_with_rule` is the one way to run a model under a named
rule: ``crashlpm simulate``, ``Fit.simulate``, ``predict`` and the report
all go through it (or, for a population, through :func:`engine_setup`).

The engine (:mod:`crashlpm.models.elements`) has the rules ``linear``
and ``hold``; ``linear-floor`` is run exactly through ``linear`` by
giving every piecewise line one more point, ``2 x(n+1)`` beyond its end:
at the end value (a flat segment: the line holds) when the end segment
falls, on the line's continuation (no change) when it rises. Linear
extrapolation of a flat last segment is the hold, so the kernel,
its schemes and its flags are the calibration's own. Where no line falls
the rule is ``linear`` itself and the fit's model is run unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from ..errors import InputError

# the named rules beyond the lines' ends and the default (the docstring says why) are
# declared in .defaults, which the command line reads without numpy
from .defaults import DEFAULT_EXTRAPOLATION, EXTRAPOLATIONS

__all__ = [
    "EXTRAPOLATIONS",
    "DEFAULT_EXTRAPOLATION",
    "LineEnd",
    "check_rule",
    "piecewise_elements",
    "line_ends",
    "engine_setup",
    "line_values",
    "simulate_with_rule",
]

_LINES = {"stiffness": ("k", "x", "N/m", "m"), "damping": ("c", "v", "N*s/m", "m/s")}


def check_rule(rule) -> str:
    """``rule`` if it names a rule, else :class:`InputError`."""
    if rule not in EXTRAPOLATIONS:
        raise InputError(f"unknown extrapolation {rule!r} "
                         f"(expected {', '.join(EXTRAPOLATIONS)})")
    return rule


@dataclass(frozen=True)
class LineEnd:
    """The upper end of one piecewise line of a calibrated model.

    Attributes
    ----------
    prefix : str
        Parameter prefix of the element (``""``, ``"r"``, ``"b"``, ``"t"``).
    what : str
        The element (``front structure``, ``restraint``, ...).
    line : {"stiffness", "damping"}
    end_name, value_name : str
        Parameters of the end point (``x3`` and ``k4``, ``v3`` and ``c4``).
    end : float
        Abscissa of the end point: crush (m) or speed (m/s).
    value : float
        Ordinate at the end: N/m or N*s/m.
    slope : float
        Slope of the end segment: N/m^2 or N*s^2/m^2.
    unit, value_unit : str
    """

    prefix: str
    what: str
    line: str
    end_name: str
    value_name: str
    end: float
    value: float
    slope: float
    unit: str
    value_unit: str

    @property
    def falling(self) -> bool:
        """Whether the end segment falls (linear extrapolation heads for zero)."""
        return self.slope < 0.0

    @property
    def zero_at(self) -> float:
        """Where the linear continuation reaches zero (m or m/s); inf if it never does."""
        if not self.falling:
            return math.inf
        return self.end + self.value / -self.slope

    def value_at(self, u: float, rule: str) -> float:
        """Value of the line at ``u`` beyond the end under ``rule``, before any clamp."""
        check_rule(rule)
        if u <= self.end:
            raise InputError(f"{u!r} is not beyond the end {self.end_name} = {self.end!r}")
        linear = self.value + self.slope * (u - self.end)
        if rule == "linear":
            return linear
        if rule == "hold":
            return self.value
        return max(linear, self.value)

    def label(self) -> str:
        sym = "k(x)" if self.line == "stiffness" else "c(v)"
        return f"{self.line} line {self.prefix}{sym} of the {self.what}"

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["falling"] = self.falling
        d["zero_at"] = self.zero_at
        return d


def piecewise_elements(model) -> list[tuple[str, Any]]:
    """``[(prefix, Element)]`` of the model's piecewise elements, in parameter order."""
    from ..models.elements import Element

    out = []
    for f in fields(model):
        el = getattr(model, f.name, None)
        if isinstance(el, Element) and el.kind == "piecewise":
            out.append((el.prefix, el))
    return out


def line_ends(model, params: Mapping[str, float]) -> tuple[LineEnd, ...]:
    """The upper ends of every piecewise line of ``model`` with ``params`` (SI)."""
    p = model.as_dict(model.vector(params))
    out = []
    for prefix, el in piecewise_elements(model):
        n = el.n_hinges
        for line, (yl, ul, yunit, uunit) in _LINES.items():
            ys = [p[f"{prefix}{yl}{i}"] for i in range(1, n + 3)]
            us = [p[f"{prefix}{ul}{i}"] for i in range(1, n + 2)]
            lo = us[-2] if n else 0.0
            slope = (ys[-1] - ys[-2]) / (us[-1] - lo)
            out.append(LineEnd(prefix=prefix, what=el.what, line=line,
                               end_name=f"{prefix}{ul}{n + 1}",
                               value_name=f"{prefix}{yl}{n + 2}", end=float(us[-1]),
                               value=float(ys[-1]), slope=float(slope), unit=uunit,
                               value_unit=yunit))
    return tuple(out)


def engine_setup(model, params: Mapping[str, float], rule: str):
    """``(model, params, engine_rule)`` that run ``rule`` through the engine.

    ``linear`` and ``hold`` go to the engine as they are. ``linear-floor``
    is ``linear`` where no line falls beyond its end; otherwise every
    piecewise line gains the point ``(2 u_end, y)`` with ``y`` the end
    value (falling end segment: the line holds) or the continuation
    ``y_end + s u_end`` (rising: unchanged), and the model one breakpoint.
    """
    check_rule(rule)
    p = model.as_dict(model.vector(params))
    if rule != "linear-floor":
        return model, p, rule
    ends = line_ends(model, p)
    if not any(e.falling for e in ends):
        return model, p, "linear"
    from ..models import model_for_parameters

    new = dict(p)
    n = None
    for e in ends:
        yl, ul = _LINES[e.line][:2]
        n = int(e.end_name[len(e.prefix) + 1:]) - 1
        y = e.value if e.falling else e.value + e.slope * e.end
        new[f"{e.prefix}{yl}{n + 3}"] = float(y)
        new[f"{e.prefix}{ul}{n + 2}"] = 2.0 * e.end
    opts = dict(model.options())
    opts["breakpoints"] = n + 1
    engine = model_for_parameters(model.name, new, opts)
    ordered = engine.as_dict(engine.vector(new))
    return engine, ordered, "linear"


def line_values(model, params: Mapping[str, float], u, *, line: str, prefix: str = "",
                rule: str = DEFAULT_EXTRAPOLATION, clamp: bool = True) -> np.ndarray:
    """Values of one piecewise line at ``u`` under ``rule``, as the engine runs it.

    Parameters
    ----------
    model, params
        A piecewise model and its parameters (SI).
    u : array_like
        Crushes (m) for ``line="stiffness"``, speeds (m/s) for ``"damping"``.
    line : {"stiffness", "damping"}
    prefix : str
        The element's parameter prefix (``""`` for the barrier structure).
    rule : str
        One of :data:`EXTRAPOLATIONS`.
    clamp : bool
        Apply the engine's clamp at zero (False: the raw line, negative
        where ``linear`` extrapolation crosses zero).

    Returns
    -------
    ndarray
        N/m or N*s/m.
    """
    if line not in _LINES:
        raise InputError(f"line must be 'stiffness' or 'damping', got {line!r}")
    engine, ep, erule = engine_setup(model, params, rule)
    for pre, el in piecewise_elements(engine):
        if pre == prefix:
            cols = np.array([[ep[name] for name in el.names]])
            coef = el.coefficients(cols, extrapolation=erule)
            if line == "stiffness":
                f = coef.stiffness if clamp else coef.raw_stiffness
            else:
                f = coef.damping if clamp else coef.raw_damping
            return f(np.asarray(u, dtype=float))
    raise InputError(f"model {model.name!r} has no piecewise element with prefix {prefix!r}")


def simulate_with_rule(model, params: Mapping[str, float], *,
                       extrapolation: str = DEFAULT_EXTRAPOLATION, **run: Any):
    """One run of ``model`` with ``params`` (SI) under a named rule.

    ``run`` are the keywords of :meth:`crashlpm.models.Model.simulate`
    (``mass_kg``, ``speed_mps``, ``dt``, ``duration``, ``scheme``, ...).
    The result carries the fit's own parameters and the rule's name, not
    the engine's form of ``linear-floor`` (one more breakpoint).
    """
    from dataclasses import replace

    engine, ep, erule = engine_setup(model, params, check_rule(extrapolation))
    res = engine.simulate(ep, extrapolation=erule, **run)
    return replace(res, model=model.name, options=model.options(),
                   parameters=model.as_dict(model.vector(params)), extrapolation=extrapolation)


def _register() -> None:
    # a two-vehicle run's metrics continue the run to where the fronts part, under its rule
    from ..analysis.runs import register_rule_runner

    register_rule_runner("linear-floor", simulate_with_rule)


_register()
