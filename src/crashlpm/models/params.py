"""Parameter declarations: every model states its parameters once, here.

A :class:`ParameterSpec` carries the JSON name, the SI unit, the default
bounds of calibration, a typical value and a one-line description.
Calibration, prediction, reports and the JSON files read this one
declaration; nothing else lists parameter names.

Piecewise-linear elements (Munyazikwiye et al. 2018, Eq. 5) are declared by
:func:`piecewise_specs`: with ``n`` interior breakpoints a stiffness line
through ``(0, k1), (x1, k2), ..., (x(n+1), k(n+2))`` and a damping line
through ``(0, c1), (v1, c2), ..., (v(n+1), c(n+2))``. The last abscissae
(``x(n+1)``, ``v(n+1)``) are the ends of the lines: the maximum crush and
the impact speed of the calibration test (spec section 4); their
``end_of`` field says so, so that calibration can fix them from the test.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError

__all__ = [
    "ParameterSpec",
    "piecewise_specs",
    "piecewise_names",
    "parameter_vector",
    "parameter_matrix",
    "parameter_dict",
]


@dataclass(frozen=True)
class ParameterSpec:
    """One model parameter.

    Attributes
    ----------
    name : str
        JSON name (``k1``, ``x2``, ``c``, ...).
    unit : str
        SI unit (``N/m``, ``N*s/m``, ``m``, ``m/s``, ``N/m^3``, ``1``).
    lower, upper : float
        Default calibration bounds, SI.
    typical : float
        A plausible value for a passenger car (demos, starting points); never
        an expected test value.
    description : str
        One line for tables and ``--help``.
    kind : str
        ``stiffness``, ``damping``, ``breakpoint_crush``, ``breakpoint_speed``,
        ``ratio``: what the value means physically.
    end_of : str or None
        ``"max_crush"`` or ``"impact_speed"`` when the parameter is the end
        of a piecewise line, set from the calibration test (Cm or v0).
    positive : bool
        Whether the value must be > 0 (breakpoints, ratios) rather than >= 0.
    lower_reason, upper_reason : str
        Where the default calibration bound on that side comes from, when it
        is deliberate (physics or the literature rather than a search range);
        a fit whose value ends on that bound says why instead of advising to
        widen it (:func:`crashlpm.calibrate.guards.bound_warnings`).
    """

    name: str
    unit: str
    lower: float
    upper: float
    typical: float
    description: str
    kind: str
    end_of: str | None = None
    positive: bool = False
    lower_reason: str = ""
    upper_reason: str = ""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def check(self, value: float, *, where: str = "") -> float:
        """``value`` as float, or raise :class:`ParameterError` (a bool or a string
        is not a number here, though ``float()`` would take it)."""
        try:
            if isinstance(value, (bool, str, bytes)):
                raise TypeError
            v = float(value)
        except OverflowError:
            raise ParameterError(f"{where}parameter {self.name!r} is beyond the range of a "
                                 "float") from None
        except (TypeError, ValueError):
            raise ParameterError(
                f"{where}parameter {self.name!r} must be a number ({self.unit}), "
                f"got {value!r}"
            ) from None
        if not math.isfinite(v):
            raise ParameterError(f"{where}parameter {self.name!r} is not finite ({v!r})")
        if self.positive and v <= 0:
            raise ParameterError(
                f"{where}parameter {self.name!r} must be > 0 {self.unit}, got {v!r}"
            )
        if v < 0:
            raise ParameterError(
                f"{where}parameter {self.name!r} must be >= 0 {self.unit}, got {v!r}"
            )
        return v


def piecewise_names(n_breakpoints: int, prefix: str = "") -> tuple[str, ...]:
    """Names of a piecewise element with ``n_breakpoints`` interior breakpoints.

    ``k1..k(n+2), x1..x(n+1), c1..c(n+2), v1..v(n+1)``, each with ``prefix``.

    >>> piecewise_names(2)[:7]
    ('k1', 'k2', 'k3', 'k4', 'x1', 'x2', 'x3')
    """
    n = int(n_breakpoints)
    out = [f"{prefix}k{i}" for i in range(1, n + 3)]
    out += [f"{prefix}x{i}" for i in range(1, n + 2)]
    out += [f"{prefix}c{i}" for i in range(1, n + 3)]
    out += [f"{prefix}v{i}" for i in range(1, n + 2)]
    return tuple(out)


def piecewise_specs(
    n_breakpoints: int,
    *,
    prefix: str = "",
    what: str = "front structure",
    k_upper: float = 5.0e6,
    c_upper: float = 1.0e6,
    x_upper: float = 1.5,
    v_upper: float = 40.0,
    k_typical: Sequence[float] | None = None,
    c_typical: Sequence[float] | None = None,
    x_end: float = 0.7,
    v_end: float = 15.6,
) -> tuple[ParameterSpec, ...]:
    """Specs of a piecewise-linear Kelvin element (Munyazikwiye et al. 2018, Eq. 5, Munyazikwiye et al. 2016, Eqs. 8-11).

    Parameters
    ----------
    n_breakpoints : int
        Interior breakpoints of each line (>= 0; Munyazikwiye et al. use 1 and 2).
    prefix : str
        Name prefix (``""`` for a barrier model, ``"r"`` for a restraint,
        ``"b"``/``"t"`` for the bullet and target vehicles).
    what : str
        Which element, for descriptions.
    k_upper, c_upper, x_upper, v_upper : float
        Upper bounds of stiffness (N/m), damping (N*s/m), crush breakpoints (m)
        and speed breakpoints (m/s).
    k_typical, c_typical : sequence of float, optional
        Typical values of the ``n + 2`` stiffness and damping ordinates.
    x_end, v_end : float
        Typical line ends (m, m/s); breakpoints are spread evenly below them.
    """
    n = int(n_breakpoints)
    if n < 0:
        raise ParameterError(f"breakpoints must be >= 0, got {n_breakpoints!r}")
    nk = n + 2
    if k_typical is None:
        k_typical = np.geomspace(2.0e4, 6.0e5, nk)
    if c_typical is None:
        c_typical = np.geomspace(5.0e4, 2.0e3, nk)
    if len(k_typical) != nk or len(c_typical) != nk:
        raise ParameterError(f"need {nk} typical stiffness and damping values")
    return (_line_specs(prefix, "k", "x", "N/m", "m", k_upper, x_upper, k_typical, x_end, 0.005,
                        what=what, force="stiffness", at="crush", breakpoint="breakpoint_crush",
                        end="Cm", end_of="max_crush")
            + _line_specs(prefix, "c", "v", "N*s/m", "m/s", c_upper, v_upper, c_typical, v_end,
                          0.01, what=what, force="damping", at="speed",
                          breakpoint="breakpoint_speed", end="v0", end_of="impact_speed"))


def _line_specs(prefix, y, u, y_unit, u_unit, y_upper, u_upper, y_typical, u_end, u_lower, *,
                what, force, at, breakpoint, end, end_of) -> tuple[ParameterSpec, ...]:
    """The ordinates ``y1..y(n+2)`` and breakpoints ``u1..u(n+1)`` of one line."""
    nk = len(y_typical)
    n = nk - 2
    specs = []
    for i in range(nk):
        where = "0" if i == 0 else f"{prefix}{u}{i}"
        specs.append(ParameterSpec(
            f"{prefix}{y}{i + 1}", y_unit, 0.0, y_upper, float(y_typical[i]),
            f"{what} {force} at {at} {where}", force))
    for i in range(n + 1):
        last = i == n
        specs.append(ParameterSpec(
            f"{prefix}{u}{i + 1}", u_unit, u_lower, u_upper, u_end * (i + 1) / (n + 1),
            f"{what} {at} " + (f"at the end of the {force} line ({end} at calibration)"
                               if last else f"breakpoint {i + 1}"),
            breakpoint, end_of=end_of if last else None, positive=True))
    return tuple(specs)


def _names(specs: Iterable[ParameterSpec]) -> list[str]:
    return [s.name for s in specs]


def parameter_vector(
    specs: Sequence[ParameterSpec],
    values: Mapping[str, Any],
    *,
    model: str,
    source: str | None = None,
) -> np.ndarray:
    """Order and check a ``{name: value}`` mapping into a float vector.

    Raises
    ------
    ParameterError
        naming the missing, unknown, non-numeric, non-finite or negative
        parameter (and ``source``, a file, when given).
    """
    where = f"{source}: " if source else ""
    if not isinstance(values, Mapping):
        raise ParameterError(f"{where}parameters must be an object {{name: value}}")
    names = _names(specs)
    unknown = [k for k in values if k not in names]
    if unknown:
        raise ParameterError(
            f"{where}unknown parameter {unknown[0]!r} for model {model!r} "
            f"(expected: {', '.join(names)})"
        )
    missing = [k for k in names if k not in values]
    if missing:
        raise ParameterError(
            f"{where}missing parameter {missing[0]!r} for model {model!r} "
            f"(expected: {', '.join(names)})"
        )
    return np.array([s.check(values[s.name], where=where) for s in specs], dtype=float)


def parameter_matrix(
    specs: Sequence[ParameterSpec], params: Any, *, model: str
) -> np.ndarray:
    """A population ``(n_sets, n_params)`` from an array, a mapping or a list of mappings.

    Every value must be finite; the sign rules of the specs are checked
    column by column (the error names the first offending set).
    """
    if isinstance(params, Mapping):
        return parameter_vector(specs, params, model=model)[None, :]
    if isinstance(params, (list, tuple)) and params and isinstance(params[0], Mapping):
        return np.vstack([parameter_vector(specs, p, model=model) for p in params])
    try:
        arr = np.array(params, dtype=float, ndmin=2, copy=True)
    except (TypeError, ValueError):
        raise ParameterError(f"model {model!r}: parameters must be numbers") from None
    if arr.ndim != 2 or arr.shape[1] != len(specs):
        raise ParameterError(
            f"model {model!r} has {len(specs)} parameters ({', '.join(_names(specs))}); "
            f"got an array of shape {np.shape(params)}"
        )
    positive = np.array([s.positive for s in specs])
    bad = ~np.isfinite(arr) | (arr < 0) | (positive & (arr <= 0))
    if bad.any():
        i, col = np.argwhere(bad)[0]
        specs[col].check(arr[i, col], where=f"set {i}: ")
    return np.ascontiguousarray(arr)


def parameter_dict(specs: Sequence[ParameterSpec], vector) -> dict[str, float]:
    """``{name: value}`` of one parameter vector."""
    vec = np.asarray(vector, dtype=float).ravel()
    if vec.size != len(specs):
        raise ParameterError(f"expected {len(specs)} values, got {vec.size}")
    return {s.name: float(v) for s, v in zip(specs, vec)}
