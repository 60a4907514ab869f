"""The keys a batch manifest may hold, each with the check of its value.

``[[fit]]`` (and ``[defaults]``) keys are the ``fit`` command's options
with underscores, plus a fit's predictions; ``[[study]]`` keys describe a
parameter study. Every check returns the value as the tasks use it, or
raises :class:`ValueError` with what was expected.

``key = false`` in a ``[[fit]]`` entry, for a key whose value is not a
boolean, unsets it: the entry has neither its own value nor the
``[defaults]`` one, and the ``fit`` command's default applies
(:func:`is_unset`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

__all__ = ["FIT_KEYS", "STUDY_KEYS", "is_unset"]


def _str(v):
    if not isinstance(v, str) or not v.strip():
        raise ValueError(f"expected a non-empty string, got {v!r}")
    return v


def _int(v):
    if isinstance(v, bool) or not isinstance(v, int):
        raise ValueError(f"expected an integer, got {v!r}")
    return v


def _number(v):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"expected a finite number, got {v!r}")
    return float(v)


def _positive(v):
    x = _number(v)
    if x <= 0:
        raise ValueError(f"expected a positive number, got {v!r}")
    return x


def _bool(v):
    if not isinstance(v, bool):
        raise ValueError(f"expected true or false, got {v!r}")
    return v


def _channel(v):
    if isinstance(v, bool) or not isinstance(v, (int, str)) or v == "":
        raise ValueError(f"expected a channel number or name, got {v!r}")
    return v


def _choice(*names):
    def check(v):
        if v not in names:
            raise ValueError(f"expected one of {', '.join(map(repr, names))}, got {v!r}")
        return v
    return check


def _table(value_check):
    def check(v):
        if not isinstance(v, dict):
            raise ValueError(f"expected a table, got {v!r}")
        out = {}
        for k, x in v.items():
            try:
                out[str(k)] = value_check(x)
            except ValueError as exc:
                raise ValueError(f"{k}: {exc}") from None
        return out
    return check


def _pair(v):
    if not isinstance(v, list) or len(v) != 2:
        raise ValueError(f"expected [LOWER, UPPER], got {v!r}")
    lo, hi = _number(v[0]), _number(v[1])
    if not lo < hi:
        raise ValueError(f"expected LOWER < UPPER, got {v!r}")
    return [lo, hi]


def _setting(v):
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise ValueError(f"expected a number or a string, got {v!r}")
    return _number(v) if isinstance(v, float) else v


def _option(v):
    if not isinstance(v, (int, float, str, bool)):
        raise ValueError(f"expected a number, string or boolean, got {v!r}")
    return v


def _window(v):
    if isinstance(v, str):
        return _str(v)
    return _pair(v)


def _positive_list(v):
    if not isinstance(v, list) or not v:
        raise ValueError(f"expected a non-empty list of numbers, got {v!r}")
    return [_positive(x) for x in v]


def _axis(v):
    """A study axis: a list of values, or ``{min, max}`` (``n`` values on a grid)."""
    if isinstance(v, list):
        return {"values": _positive_list(v)}
    if not isinstance(v, dict):
        raise ValueError(f"expected a list of values or {{min = .., max = .., n = ..}}, got {v!r}")
    extra = set(v) - {"min", "max", "n"}
    if extra or "min" not in v or "max" not in v:
        raise ValueError(f"expected {{min = .., max = .., n = ..}}, got {v!r}")
    lo, hi = _positive(v["min"]), _positive(v["max"])
    if not lo < hi:
        raise ValueError(f"expected min < max, got {v!r}")
    out: dict[str, Any] = {"min": lo, "max": hi}
    if "n" in v:
        n = _int(v["n"])
        if n < 2:
            raise ValueError(f"n must be at least 2, got {n}")
        out["n"] = n
    return out


def _per_test(value_check):
    """One value, or a list of them (one per test of a fit of several tests)."""
    def check(v):
        if isinstance(v, list):
            if not v:
                raise ValueError("expected a value or a non-empty list, one per test")
            return [value_check(x) for x in v]
        return value_check(v)
    return check


def _nonnegative(v):
    x = _number(v)
    if x < 0:
        raise ValueError(f"expected a number >= 0, got {v!r}")
    return x


def _contact(v):
    if isinstance(v, str):
        return _choice("file", "detect")(v)
    return _number(v)


#: kind of a request field (:class:`crashlpm.calibrate.request.Spelling`) -> the
#: check of a manifest value of that kind
KINDS: dict[str, Callable[[Any], Any]] = {
    "channel": _channel, "unit": _choice("g", "m/s2"), "positive": _positive,
    "number": _number, "nonnegative": _nonnegative, "filter": _str, "contact": _contact,
    "str": _str, "int": _int, "weights": _table(_number), "window": _window,
    "settings": _table(_setting), "bounds": _table(_pair), "fixed": _table(_number),
    "bool": _bool, "scheme": _choice("verlet", "euler-seed", "rk4"),
    "positive_list": _positive_list, "unloading": _choice("none", "plastic"),
    "barrier_contact": _choice("compression", "bilateral"), "options": _table(_option),
}


def _fit_keys() -> dict[str, Callable[[Any], Any]]:
    """The ``[[fit]]`` keys: the entry's name and test path(s), the model's keys and
    every field of the fit request (the ``fit`` command's options, spelt with
    underscores), then a fit's predictions."""
    from ..calibrate.request import MODEL_SPELLINGS, request_spellings

    out: dict[str, Callable[[Any], Any]] = {"name": _str, "path": _per_test(_str)}
    spellings = [*MODEL_SPELLINGS.values(), *(s for _c, _a, s in request_spellings().values())]
    for s in spellings:
        if s.manifest_key is None:
            continue
        check = KINDS[s.kind]
        out[s.manifest_key] = _per_test(check) if s.per_test else check
    out.update({"predict_speeds_kmh": _positive_list, "predict_masses_kg": _positive_list,
                "extrapolation": _choice("linear-floor", "linear", "hold")})
    return out


#: keys of a ``[[fit]]`` entry (and of ``[defaults]``) -> value check
FIT_KEYS: dict[str, Callable[[Any], Any]] = _fit_keys()


def is_unset(key: str, value: Any) -> bool:
    """Whether ``key = value`` of a fit entry unsets the key (``false`` for a non-boolean key)."""
    return value is False and FIT_KEYS.get(key) is not _bool


#: keys of a ``[[study]]`` entry -> value check
STUDY_KEYS: dict[str, Callable[[Any], Any]] = {
    "name": _str,
    "fit": _str,
    "fit_file": _str,
    "speeds_kmh": _axis,
    "masses_kg": _axis,
    "sample": _choice("grid", "random", "lhs"),
    "n": _int,
    "seed": _int,
    "extrapolation": _choice("linear-floor", "linear", "hold"),
    "mass2_kg": _positive,
    "speed2_kmh": _number,
    "metric": _str,
    "plot": _str,
    "chunk": _int,
}
