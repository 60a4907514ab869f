"""The units and the ``# crashlpm:`` line of a CSV test's header (see
:mod:`crashlpm.io.csvtest`): what lets a file crashlpm wrote read back with
no options."""

from __future__ import annotations

import math
import re

from ..errors import FormatError, InputError
from ..units import si_unit

__all__ = ["SUFFIX_UNITS", "HEADER_KEYS", "column_unit", "header_line", "header_values",
           "column_units", "closing"]

#: unit suffixes of a column name (crashlpm's key style) -> the unit's spelling
SUFFIX_UNITS = {"g": "g", "mps2": "m/s2", "m": "m", "mm": "mm", "mps": "m/s", "kmh": "km/h",
                "n": "N", "kn": "kN"}
_BRACKET_UNIT = re.compile(r"[\[(]\s*([^\[\]()]+?)\s*[\])]\s*$")
#: the keys of a ``# crashlpm:`` comment line, each a number
HEADER_KEYS = ("mass_kg", "speed_kmh", "mass2_kg", "speed2_kmh")
_HEADER_LINE = re.compile(r"^#\s*crashlpm:\s*(.*)$", re.IGNORECASE)


def column_unit(name: str) -> str | None:
    """The unit a column's header names, or None: a bracketed unit (``accel [g]``,
    ``a (m/s2)``) or a key-style suffix (``a_mps2``, ``vehicle_x_g``, ``force_n``)."""
    m = _BRACKET_UNIT.search(name)
    if m and m.group(1).strip() and _known(m.group(1)):
        return m.group(1).strip()
    stem, sep, suffix = name.strip().rpartition("_")
    if sep and stem and suffix.lower() in SUFFIX_UNITS:
        return SUFFIX_UNITS[suffix.lower()]
    return None


def _known(unit: str) -> bool:
    try:
        si_unit(unit)
    except KeyError:
        return False
    return True


def header_line(**values: float | str | None) -> str:
    """The ``# crashlpm: key=value ...`` comment line of an export (None left out);
    :func:`parse_csv` reads its :data:`HEADER_KEYS` back."""
    parts = [f"{k}={v:.10g}" if isinstance(v, float) else f"{k}={v}"
             for k, v in values.items() if v is not None]
    return "# crashlpm: " + " ".join(parts)


def header_values(lines: list[str], upto: int, path) -> dict[str, float]:
    """The :data:`HEADER_KEYS` of the ``# crashlpm:`` comment lines before the header."""
    out: dict[str, float] = {}
    for i in range(upto):
        m = _HEADER_LINE.match(lines[i].strip())
        if not m:
            continue
        for item in re.split(r"[\s,;]+", m.group(1).strip()):
            key, eq, value = item.partition("=")
            if not eq or key not in HEADER_KEYS:
                continue
            try:
                v = float(value)
            except ValueError:
                v = math.nan
            if not math.isfinite(v):
                raise FormatError(f"'# crashlpm:' line: {key} must be a number, got {value!r}",
                                  path=path, line=i + 1)
            out[key] = v
    return out


def closing(vehicles) -> float | None:
    """Vehicle 1's speed, plus a second body's towards it where the file gives one."""
    v1 = vehicles[0].speed_mps
    if v1 is None or len(vehicles) < 2 or vehicles[1].speed_mps is None:
        return v1
    return v1 + vehicles[1].speed_mps


def column_units(names, given, unit, *, path, line):
    """``(spelling, (SI unit, factor, quantity))`` of each signal column: ``unit`` for
    every column when given, else what each header says."""
    if given is not None:
        return [(str(unit), given)] * len(names)
    spelled = [column_unit(n) for n in names]
    missing = [n for n, u in zip(names, spelled) if u is None]
    if missing:
        raise InputError(
            f"{path or '<text>'}: CSV input needs the unit of its signal columns (unit 'g' "
            f"or 'm/s2'): no unit in the header of column(s) {', '.join(map(repr, missing))} "
            "(a header names one as 'a_mps2', 'accel_g' or 'accel [g]')")
    return [(u, si_unit(u)) for u in spelled]


