"""The front structure's declaration: its rate laws, unloading curves, parameters
and the sources of their default bounds, and the table's roughness.

See :mod:`crashlpm.models.front` for the model and docs/models.md for the
bounds ("Bounds of the front structure").
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .params import ParameterSpec

__all__ = ["RATE_LAWS", "UNLOADING_CURVES", "TAIL_FRACTION", "SHAPE_MAX", "SHAPE_TYPICAL",
           "BOUND_REASONS", "front_specs", "roughness", "unloading_energy_factor"]

#: rate laws of the front structure
RATE_LAWS = (None, "cowper-symonds", "viscous", "cowper-symonds+viscous")
#: unloading curves of the front structure and their kernel codes (``plastic``)
UNLOADING_CURVES = {"line": 2, "power": 3, "bilinear": 4}
#: force at which the ``bilinear`` unloading turns from the steep line to its tail,
#: a fraction of the force at the largest crush: a low tail (on NHTSA test 10146
#: the pulse after its separation is within +-20 kN of zero, 5 % of the 420 kN at
#: Cm), yet one a barrier force of a millionth of its peak tells from zero
TAIL_FRACTION = 0.005
#: upper bound and typical value of the unloading shape ``ku_shape``
SHAPE_MAX = 100.0
SHAPE_TYPICAL = 5.0


def unloading_energy_factor(curve: str, q, tail: float = TAIL_FRACTION) -> np.ndarray:
    """Energy an unloading curve gives back from ``(xm, Fm)`` to its set, in units
    of ``Fm^2 / ku``: ``1/2`` for the line, ``(1 + b (q - 1)) / 2`` for the
    two lines (``b = tail``), ``q / (q + 1)`` for the power law."""
    q = np.asarray(q, dtype=float)
    if curve == "line":
        return np.full_like(q, 0.5)
    if curve == "bilinear":
        return 0.5 * (1.0 + tail * (q - 1.0))
    if curve == "power":
        return q / (q + 1.0)
    raise InputError(f"unknown unloading curve {curve!r} (expected {', '.join(UNLOADING_CURVES)})")


def roughness(forces) -> np.ndarray:
    """The zig-zag of force tables: for each pair of neighbouring second differences
    ``d2_i = f(i-1) - 2 f(i) + f(i+1)`` of opposite sign, ``sqrt(-d2_i d2_(i+1))``
    over the table's mean force, else 0; shape ``(n_sets, n - 2)`` for tables
    ``(n_sets, n + 1)`` (N). A line, a parabola or a single corner (one large
    second difference between small ones) costs nothing; a node that alternates
    against both neighbours costs its own size. The residual rows of the
    roughness term, before its weight (none for fewer than four nodes, 0 for a
    table of zero mean)."""
    f = np.atleast_2d(np.asarray(forces, dtype=float))
    if f.shape[1] < 4:
        return np.zeros((f.shape[0], 0))
    fbar = np.abs(f).mean(axis=1)
    d2 = np.diff(f, n=2, axis=1)
    prod = np.maximum(-d2[:, :-1] * d2[:, 1:], 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.sqrt(prod) / fbar[:, None]
    return np.where(fbar[:, None] > 0, r, 0.0)


#: where the front structure's default calibration bounds come from (the bounds
#: themselves are scaled to the test by crashlpm.calibrate.space.default_bounds;
#: docs/models.md, "Bounds of the front structure")
BOUND_REASONS: dict[str, tuple[str, str]] = {
    "force": (
        "a thousandth of the mean crush force m v0^2 / (2 Cm), the floor of the search on "
        "a log scale: a node there is a front that gives no force at that crush",
        "five times the mean crush force m v0^2 / (2 Cm): a node above it would take the "
        "car's whole kinetic energy within a fifth of the crush"),
    "ku": (
        "the mean crush force over Cm: an unloading that springs back by about the whole "
        "crush, an elastic front; below it the front would return more crush than it took",
        "300 times the mean crush force over Cm: a spring-back of Cm / 300 at the mean "
        "force, a rigid unloading"),
    "rate_c": (
        "C >= v0 holds the rate factor at the impact speed to at most 2, about what mild "
        "steel, the most rate-sensitive metal of a car front, gives (C = D L, a Cowper-Symonds D over a crushing zone L of 0.1 "
        "to 0.5 m: mild steel, D = 40.4 /s and p = 5 in Jones 1989, 1.9 to 2.3 at 57 km/h; "
        "aluminium, 6500 /s and p = 4, 1.3 to 1.4); one test cannot tell a rate factor "
        "from a lower table, so from one test this bound, not the test, decides the split "
        "(tests at two speeds identify it)",
        "1000 v0: a factor of 1 + 1000^(-1/p) at the impact speed, 1.001 for p = 1 and "
        "1.25 for p = 5, practically rate-free"),
    "rate_p": (
        "1, the linear law, the smallest exponent of the Cowper-Symonds form",
        "10, the largest Cowper-Symonds exponent of the metals in Jones (1989) "
        "(stainless steel 304, D = 100 /s)"),
    "c": (
        "a thousandth of the critical damping 2 sqrt(k_eq m) of the equivalent linear "
        "front (k_eq = m v0^2 / Cm^2), the floor of the search on a log scale: a viscous "
        "force a crash pulse cannot tell from none, so the test shows no viscous force",
        "ten times the critical damping of the equivalent linear front"),
    "ku_shape": (
        "1, the straight unloading line: a shape below it would give back more than the "
        "line does from the same force and stiffness",
        "a recovery 100 times the line's Fm / ku, far beyond any measured static crush"),
}


def _reasons(key: str) -> dict[str, str]:
    lo, hi = BOUND_REASONS[key]
    return {"lower_reason": lo, "upper_reason": hi}


def front_specs(segments: int, rate: str | None,
                unloading_curve: str = "line") -> tuple[ParameterSpec, ...]:
    """Parameters of a front structure with ``segments`` segments, rate law ``rate``
    and an unloading curve (``ku_shape`` last for a curve other than the line)."""
    n = int(segments)
    specs = [ParameterSpec(f"f{i}", "N", 0.0, 3.0e6, 1.0e5 + 3.0e5 * i / n,
                           f"crush force at crush {i}/{n} x{n}", "force", **_reasons("force"))
             for i in range(n + 1)]
    specs.append(ParameterSpec(
        f"x{n}", "m", 0.05, 1.5, 0.7,
        "crush of the last force node, end of the crush range (Cm at calibration)",
        "breakpoint_crush", end_of="max_crush", positive=True))
    specs.append(ParameterSpec("ku", "N/m", 1.0e4, 1.0e8, 2.0e6,
                               "unloading (and reloading) stiffness of the crushed structure",
                               "stiffness", positive=True, **_reasons("ku")))
    if rate in ("cowper-symonds", "cowper-symonds+viscous"):
        specs += [
            ParameterSpec("rate_c", "m/s", 0.1, 1.0e4, 50.0,
                          "Cowper-Symonds rate constant C: factor 1 + (v/C)^(1/p)", "rate",
                          positive=True, **_reasons("rate_c")),
            ParameterSpec("rate_p", "1", 1.0, 10.0, 4.0,
                          "Cowper-Symonds exponent p (>= 1)", "ratio", positive=True,
                          **_reasons("rate_p")),
        ]
    if rate in ("viscous", "cowper-symonds+viscous"):
        specs.append(ParameterSpec("c", "N*s/m", 0.0, 1.0e6, 5.0e3,
                                   "viscous damping of the crushing structure", "damping",
                                   **_reasons("c")))
    if unloading_curve != "line":
        specs.append(ParameterSpec(
            "ku_shape", "1", 1.0, SHAPE_MAX, SHAPE_TYPICAL,
            "recovery of the unloading over the line's Fm / ku (>= 1; 1: the line)",
            "ratio", positive=True, **_reasons("ku_shape")))
    return tuple(specs)
