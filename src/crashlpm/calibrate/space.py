"""Parameter spaces: bounds, positivity and breakpoint order by construction.

An optimizer sees a box ``z in [0, 1]^d``; :meth:`ParameterSpace.decode`
turns every point of the box into a valid parameter set of the model:

- stiffness, damping and ratio parameters are searched on a log scale
  between their bounds (they span orders of magnitude; a lower bound of 0
  becomes ``upper * 1e-4``, which a crash model cannot tell from zero);
- other parameters on a linear scale;
- breakpoints of a piecewise line are decoded from the top down, each one
  inside its own bounds *and* below the next one by at least 2 %
  (``0 < x1 < x2 < ... < x_end``, ``0 < v1 < ... < v_end``), so no point
  of the box breaks the order and no penalty is needed;
- fixed parameters (the ends of the lines, set from the test: ``x3 = Cm``
  and ``v3 = v0`` in Munyazikwiye et al. 2018) are not searched.

:func:`default_bounds` derives bounds from the test (mass, impact speed,
maximum crush) so that a user does not have to guess them.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError, ParameterError

__all__ = ["ParameterSpace", "default_bounds", "GAP"]

#: smallest relative spacing of neighbouring breakpoints
GAP = 0.02
_LOG_KINDS = ("stiffness", "damping", "ratio", "force", "rate")
_BREAK_KINDS = ("breakpoint_crush", "breakpoint_speed")


def _order_key(name: str) -> tuple[str, int]:
    m = re.match(r"^(.*?)(\d+)$", name)
    return (m.group(1), int(m.group(2))) if m else (name, 0)


def default_bounds(specs, *, mass_kg: float, speed_mps: float, crush_m: float,
                   prefixes: Sequence[str] = ("",)) -> dict[str, tuple[float, float]]:
    """Bounds scaled to the test, for the parameters of the vehicle element.

    With the equivalent linear stiffness ``k_eq = m v0^2 / Cm^2`` (all the
    kinetic energy in a linear spring at the maximum crush) and its critical
    damping ``c_cr = 2 sqrt(k_eq m)``: stiffness in ``[1e-3, 30] k_eq``,
    damping in ``[1e-3, 10] c_cr``, cubic stiffness (N/m^3) in
    ``[1e-3, 30] k_eq / Cm^2``, cubic damping (N s^3/m^3) in
    ``[1e-3, 10] c_cr / v0^2``, crush breakpoints up to ``1.5 Cm`` and speed
    breakpoints up to ``1.2 v0``. The force nodes of a front structure
    (kind ``force``, N) get ``[1e-3, 5] F_eq`` with the mean crush force
    ``F_eq = m v0^2 / (2 Cm)``, and its unloading stiffness ``ku`` ``[1,
    300] F_eq / Cm`` (the lower end a permanent set near zero), its
    Cowper-Symonds constant ``rate_c`` ``[1, 1000] v0`` (a dynamic factor
    of at most 2 at the impact speed).
    Parameters of other elements (names with another prefix) keep the
    model's own bounds.
    """
    for name, val in (("mass", mass_kg), ("speed", speed_mps), ("crush", crush_m)):
        if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
            raise InputError(f"default bounds need a positive {name}, got {val!r}")
    k_eq = mass_kg * speed_mps**2 / crush_m**2
    c_cr = 2.0 * math.sqrt(k_eq * mass_kg)
    f_eq = 0.5 * mass_kg * speed_mps**2 / crush_m
    out: dict[str, tuple[float, float]] = {}
    for s in specs:
        if s.kind == "force" and "" in prefixes:
            out[s.name] = (1e-3 * f_eq, 5.0 * f_eq)
            continue
        if s.name == "ku" and "" in prefixes:
            out[s.name] = (f_eq / crush_m, 300.0 * f_eq / crush_m)
            continue
        if s.name == "rate_c" and "" in prefixes:
            # C >= v0: a dynamic factor 1 + (v0/C)^(1/p) of at most 2 at the impact speed
            out[s.name] = (speed_mps, 1.0e3 * speed_mps)
            continue
        prefix = re.sub(r"(kn|cn|k|c|x|v)\d*$", "", s.name)
        if prefix == s.name or prefix not in prefixes:
            continue
        unit = s.unit.replace(" ", "")
        if unit == "N/m":
            out[s.name] = (1e-3 * k_eq, 30.0 * k_eq)
        elif unit in ("N/m^3", "N/m3"):
            out[s.name] = (1e-3 * k_eq / crush_m**2, 30.0 * k_eq / crush_m**2)
        elif unit in ("N*s/m", "Ns/m"):
            out[s.name] = (1e-3 * c_cr, 10.0 * c_cr)
        elif unit in ("N*s^3/m^3", "Ns^3/m^3"):
            out[s.name] = (1e-3 * c_cr / speed_mps**2, 10.0 * c_cr / speed_mps**2)
        elif s.kind == "breakpoint_crush":
            out[s.name] = (max(s.lower, 0.005 * crush_m), 1.5 * crush_m)
        elif s.kind == "breakpoint_speed":
            out[s.name] = (max(s.lower, 0.005 * speed_mps), 1.2 * speed_mps)
    return out


@dataclass(frozen=True)
class _Var:
    index: int          # column in the parameter vector
    lo: float
    hi: float
    scale: str          # "log", "linear" or "order"
    above: int | None   # for "order": column of the next breakpoint up


class ParameterSpace:
    """The search space of a model's parameters.

    Parameters
    ----------
    specs : sequence of ParameterSpec
        The model's declaration (``model.specs``).
    bounds : mapping, optional
        ``{name: (lower, upper)}`` overriding the declared bounds.
    fixed : mapping, optional
        ``{name: value}`` held constant (not searched).

    Raises
    ------
    ParameterError
        for an unknown name, bounds that contradict each other (lower >
        upper, negative, non-finite) or a fixed value outside the model's
        sign rules.
    """

    def __init__(self, specs, *, bounds: Mapping[str, Sequence[float]] | None = None,
                 fixed: Mapping[str, float] | None = None) -> None:
        self.specs = tuple(specs)
        self.names = tuple(s.name for s in self.specs)
        bounds = dict(bounds or {})
        fixed = dict(fixed or {})
        for name in list(bounds) + list(fixed):
            if name not in self.names:
                raise ParameterError(
                    f"unknown parameter {name!r} (expected: {', '.join(self.names)})")
        both = set(bounds) & set(fixed)
        if both:
            raise ParameterError(f"parameter {sorted(both)[0]!r} is both bounded and fixed")
        self.fixed = {k: self.specs[self.names.index(k)].check(v) for k, v in fixed.items()}
        lo = np.empty(len(self.specs))
        hi = np.empty(len(self.specs))
        for i, s in enumerate(self.specs):
            b = bounds.get(s.name, (s.lower, s.upper))
            try:
                a, c = float(b[0]), float(b[1])
            except (TypeError, ValueError, IndexError):
                raise ParameterError(f"bounds of {s.name!r} must be two numbers, got {b!r}") from None
            if not (math.isfinite(a) and math.isfinite(c)):
                raise ParameterError(f"bounds of {s.name!r} must be finite, got {b!r}")
            if a > c:
                raise ParameterError(
                    f"bounds of {s.name!r} contradict each other: lower {a:g} > upper {c:g} {s.unit}")
            if a < 0 or (s.positive and c <= 0):
                raise ParameterError(
                    f"bounds of {s.name!r} must be >= 0{' and upper > 0' if s.positive else ''}"
                    f" {s.unit}, got ({a:g}, {c:g})")
            lo[i], hi[i] = a, c
        self.lower, self.upper = lo, hi
        self._vars = self._layout()
        self._check_order_feasible()

    # -- layout ---------------------------------------------------------------------
    def _layout(self) -> tuple[_Var, ...]:
        out: list[_Var] = []
        groups: dict[tuple[str, str], list[int]] = {}
        for i, s in enumerate(self.specs):
            if s.kind in _BREAK_KINDS:
                groups.setdefault((s.kind, _order_key(s.name)[0]), []).append(i)
        above: dict[int, int | None] = {}
        for cols in groups.values():
            cols.sort(key=lambda j: _order_key(self.names[j])[1])
            for j, nxt in zip(cols, cols[1:] + [None]):
                above[j] = nxt
        # decode order: breakpoints from the top of each line down
        for i, s in enumerate(self.specs):
            if s.name in self.fixed:
                continue
            if i in above and above[i] is not None:
                continue  # placed below
            scale = "log" if s.kind in _LOG_KINDS else "linear"
            out.append(_Var(i, self.lower[i], self.upper[i], scale, None))
        for cols in groups.values():
            for j in reversed(cols[:-1]):
                if self.names[j] in self.fixed:
                    continue
                out.append(_Var(j, self.lower[j], self.upper[j], "order", above[j]))
        return tuple(out)

    def _check_order_feasible(self) -> None:
        for v in self._vars:
            if v.scale != "order":
                continue
            top = self.names[v.above]
            top_hi = self.fixed.get(top, self.upper[v.above])
            if v.lo >= top_hi * (1 - GAP):
                raise ParameterError(
                    f"bounds contradict the breakpoint order: {self.names[v.index]} >= "
                    f"{v.lo:g} but must stay below {top} <= {top_hi:g}")
        for name, val in self.fixed.items():
            i = self.names.index(name)
            for v in self._vars:
                if v.above == i and v.lo >= val * (1 - GAP):
                    raise ParameterError(
                        f"bounds contradict the breakpoint order: {self.names[v.index]} >= "
                        f"{v.lo:g} but {name} is fixed at {val:g}")

    @property
    def dim(self) -> int:
        """Number of searched variables."""
        return len(self._vars)

    @property
    def free_names(self) -> tuple[str, ...]:
        return tuple(self.names[v.index] for v in self._vars)

    def _log_range(self, v: _Var) -> tuple[float, float]:
        lo = v.lo if v.lo > 0 else v.hi * 1e-4
        return math.log(lo), math.log(max(v.hi, lo))

    # -- maps -----------------------------------------------------------------------
    def decode(self, Z) -> np.ndarray:
        """Parameter population ``(n, n_params)`` of box points ``Z (n, dim)`` in [0, 1]."""
        Z = np.clip(np.atleast_2d(np.asarray(Z, dtype=float)), 0.0, 1.0)
        if Z.shape[1] != self.dim:
            raise InputError(f"expected points with {self.dim} coordinates, got {Z.shape[1]}")
        P = np.empty((Z.shape[0], len(self.specs)))
        for name, val in self.fixed.items():
            P[:, self.names.index(name)] = val
        for k, v in enumerate(self._vars):
            z = Z[:, k]
            if v.scale == "log":
                a, b = self._log_range(v)
                # exp(log) may round past a bound in the last digit: the box ends are the bounds
                lo = v.lo if v.lo > 0 else v.hi * 1e-4
                P[:, v.index] = np.clip(np.exp(a + z * (b - a)), lo, max(v.hi, lo))
            elif v.scale == "linear":
                P[:, v.index] = v.lo + z * (v.hi - v.lo)
            else:
                top = P[:, v.above] * (1 - GAP)
                b = np.minimum(v.hi, top)
                a = np.minimum(v.lo, 0.5 * b)
                P[:, v.index] = a + z * (b - a)
        return P

    def encode(self, P) -> np.ndarray:
        """Box points of parameter sets (the inverse of :meth:`decode`, clipped)."""
        P = np.atleast_2d(np.asarray(P, dtype=float))
        Z = np.empty((P.shape[0], self.dim))
        for k, v in enumerate(self._vars):
            p = P[:, v.index]
            if v.scale == "log":
                a, b = self._log_range(v)
                Z[:, k] = (np.log(np.maximum(p, 1e-300)) - a) / (b - a) if b > a else 0.5
            elif v.scale == "linear":
                Z[:, k] = (p - v.lo) / (v.hi - v.lo) if v.hi > v.lo else 0.5
            else:
                b = np.minimum(v.hi, P[:, v.above] * (1 - GAP))
                a = np.minimum(v.lo, 0.5 * b)
                Z[:, k] = np.where(b > a, (p - a) / np.where(b > a, b - a, 1.0), 0.5)
        return np.clip(Z, 0.0, 1.0)

    def search_bounds(self) -> dict[str, tuple[float, float]]:
        """``{name: (lower, upper)}`` the search actually spans, of each searched
        parameter: a log-scaled lower bound of 0 is the floor ``upper * 1e-4``
        the search starts from (the declared 0 cannot be reached on a log
        scale), a breakpoint's upper bound the one given (the order may hold it
        lower, point by point)."""
        out = {}
        for v in self._vars:
            lo = v.lo
            if v.scale == "log" and not lo > 0:
                lo = v.hi * 1e-4
            out[self.names[v.index]] = (float(lo), float(v.hi))
        return out

    def as_dict(self, vector) -> dict[str, float]:
        return {n: float(x) for n, x in zip(self.names, np.asarray(vector, dtype=float))}

    def to_dict(self) -> dict[str, Any]:
        return {
            "free": list(self.free_names),
            "fixed": dict(self.fixed),
            # the bounds the search spans (a log-scale floor instead of a declared 0)
            "bounds": {k: list(b) for k, b in self.search_bounds().items()},
            "scales": {self.names[v.index]: v.scale for v in self._vars},
        }
