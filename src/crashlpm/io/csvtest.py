"""Crash tests as delimited text: a header row, time in s, signal columns.

::

    # lines starting with '#' are comments; blank lines are skipped
    time,sled_x,dummy_chest_x
    -0.0100,0.02,0.01
    -0.0099,0.03,0.00
    ...

The first column is time in seconds (or milliseconds: a header that says
so, ``time_ms``, ``t [ms]``, ``time (ms)``, or ``time_unit="ms"``;
a time column that looks like milliseconds, a span of 5 to 1e5 and steps
of 0.01 to 10, is refused with that hint rather than read as a 10 Hz
signal), every further column one signal, all
in one unit given by the user (``unit="g"`` or ``unit="m/s2"``; any
acceleration, force, ... spelling :func:`crashlpm.units.si_unit` knows).
The separator is detected (comma, semicolon, tab, whitespace) unless given.
Signal columns become channels 1, 2, ... named by their header. Mass and
impact speed, when given, make up vehicle 1.

Without ``unit``, each column's header says its unit, as crashlpm's own
exports do (``crashlpm simulate --csv``, ``metrics --csv``, ``predict
--pulses``): a unit suffix of the key style, ``a_mps2``, ``vehicle_x_g``,
``x_m``, ``v_mps``, ``force_n`` (see :data:`SUFFIX_UNITS`), or a unit in
brackets, ``accel [g]``, ``a (m/s2)``. A comment line ``# crashlpm:
mass_kg=1500 speed_kmh=64`` before the header gives vehicle 1's mass and
impact speed (and ``mass2_kg``, ``speed2_kmh`` a second body's); options
given to the reader override it. So a file crashlpm wrote reads back as it is::

    # crashlpm: model=kelvin-linear mass_kg=1500 speed_kmh=64
    t_s,x_m,v_mps,a_mps2,force_n
    0.0,0.0,17.77777777777778,0.0,0.0
    ...
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np

from ..errors import FormatError, InputError
from ..units import si_unit
from .csv_header import (
    HEADER_KEYS,
    SUFFIX_UNITS,
    closing,
    column_unit,
    column_units,
    header_line,
    header_values,
)
from .test import Channel, ChannelInfo, CrashTest, Vehicle
from .text import parse_table, read_text, to_si

__all__ = ["parse_csv", "read_csv", "vehicle_from_options", "SUFFIX_UNITS", "column_unit",
           "header_line", "HEADER_KEYS"]

_CANDIDATES = (",", ";", "\t", None)
_TIME_UNITS = {"s": 1.0, "ms": 1e-3}
_MS_HEADER = re.compile(r"(?:^|[_\s(\[])ms(?:$|[_\s)\]])|millisec", re.IGNORECASE)
_S_HEADER = re.compile(r"(?:^|[_\s(\[])(?:s|sec|seconds?)(?:$|[_\s)\]])", re.IGNORECASE)
_NAMES = {",": "comma", ";": "semicolon", "\t": "tab", None: "whitespace"}


def vehicle_from_options(
    *, mass_kg: float | None, speed_kmh: float | None, number: int = 1
) -> Vehicle:
    """A :class:`Vehicle` from user options, validated.

    Raises
    ------
    InputError
        if ``mass_kg`` is not a positive finite number or ``speed_kmh`` is
        not finite.
    """
    mass = None
    if mass_kg is not None:
        try:
            mass = float(mass_kg)
        except (TypeError, ValueError):
            raise InputError(f"mass_kg must be a number of kg, got {mass_kg!r}") from None
        if not math.isfinite(mass) or mass <= 0:
            raise InputError(f"mass_kg must be positive and finite, got {mass_kg!r}")
    speed = None
    if speed_kmh is not None:
        try:
            speed = float(speed_kmh)
        except (TypeError, ValueError):
            raise InputError(f"speed_kmh must be a number of km/h, got {speed_kmh!r}") from None
        if not math.isfinite(speed):
            raise InputError(f"speed_kmh must be finite, got {speed_kmh!r}")
    return Vehicle(number=number, mass_kg=mass, speed_mps=None if speed is None else speed / 3.6)


def _split(line: str, delimiter: str | None) -> list[str]:
    if delimiter is None:
        return line.split()
    return [f.strip() for f in line.split(delimiter)]


_NOT_FOUND = object()


def _detect(header: str, first: str):
    """The first separator giving >= 2 columns, the same in header and data."""
    for d in _CANDIDATES:
        h = _split(header, d)
        if len(h) >= 2 and len(_split(first, d)) == len(h):
            return d
    return _NOT_FOUND


def _unit(unit) -> tuple[str, float, str]:
    if unit is None:
        raise InputError("CSV input needs the unit of its signal columns: unit='g' or 'm/s2'")
    try:
        return si_unit(str(unit))
    except KeyError:
        raise InputError(f"unknown unit {unit!r} for the CSV signals; use 'g' or 'm/s2'") from None


def parse_csv(
    text: str,
    *,
    path: str | os.PathLike[str] | None = None,
    unit: str | None = None,
    mass_kg: float | None = None,
    speed_kmh: float | None = None,
    delimiter: str | None = None,
    time_unit: str | None = None,
) -> CrashTest:
    """Parse a CSV test from its text.

    Parameters
    ----------
    text : str
        The file's content.
    path : str or PathLike, optional
        The file, for messages and provenance.
    unit : str, optional
        Unit of every signal column (``"g"``, ``"m/s2"``, ...); without it,
        each column's header names its own (``a_mps2``, ``accel [g]``).
    mass_kg : float, optional
        Test mass of vehicle 1, kg (> 0); default the ``# crashlpm:`` line's.
    speed_kmh : float, optional
        Impact speed of vehicle 1, km/h; default the ``# crashlpm:`` line's.
    delimiter : str, optional
        ``","``, ``";"``, ``"\\t"`` or ``" "`` (any whitespace); detected when
        None.
    time_unit : {"s", "ms"}, optional
        Unit of the time column; by default seconds, or milliseconds when
        the time column's header says ``ms`` (converted, with a warning).

    Returns
    -------
    CrashTest
        ``format="csv"``, channels 1..n in SI units (data parsed eagerly).

    Raises
    ------
    InputError
        for an unknown unit, no unit given nor in a column's header, a bad mass
        or speed, a bad delimiter.
    FormatError
        with the line: no header, header only, fewer than 2 columns,
        duplicated or empty column names, rows of the wrong length, values
        that are not finite numbers (also once in SI), time not strictly
        increasing, fewer than 2 samples.
    """
    given = _check_options(unit=unit, time_unit=time_unit, mass_kg=mass_kg,
                           speed_kmh=speed_kmh, delimiter=delimiter)
    where = "<text>" if path is None else str(path)
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    if lines and lines[0].startswith("\ufeff"):
        lines[0] = lines[0][1:]
    header_at, body, first_data = _header_and_body(lines, path)
    header = lines[header_at].strip()
    sep = _separator(header, first_data, delimiter, path=path, line=header_at + 1)
    names = _column_names(header, sep, path=path, line=header_at + 1)
    units = column_units(names[1:], given, unit, path=path, line=header_at + 1)
    found = header_values(lines, header_at, path)
    vehicle = vehicle_from_options(
        mass_kg=mass_kg if mass_kg is not None else found.get("mass_kg"),
        speed_kmh=speed_kmh if speed_kmh is not None else found.get("speed_kmh"))
    vehicles = [vehicle]
    if "mass2_kg" in found or "speed2_kmh" in found:
        vehicles.append(vehicle_from_options(mass_kg=found.get("mass2_kg"),
                                             speed_kmh=found.get("speed2_kmh"), number=2))
    data_text = "\n".join(body)
    table = parse_table(
        data_text,
        path=path,
        ncols=len(names),
        delimiter=sep,
        increasing=0,
        min_rows=2,
        what="sample",
    )
    t, notes = _time_seconds(table[:, 0], names[0], time_unit, path=path,
                             line=header_at + 1)
    channels = []
    data = {}
    for k, name in enumerate(names[1:], start=1):
        spelling, (si, factor, quantity) = units[k - 1]
        info = ChannelInfo(
            number=k,
            name=name,
            quantity=quantity,
            unit=si,
            source_unit=spelling,
            vehicle=1,
            file=where,
            n_samples=int(t.size),
            dt_s=float((t[-1] - t[0]) / (t.size - 1)),
        )
        channels.append(info)
        data[k] = Channel(info=info, time=t,
                          values=to_si(table, k, factor, text=data_text, path=path))

    def load(info: ChannelInfo) -> Channel:
        return data[info.number]

    stem = Path(where).stem if path is not None else "csv"
    return CrashTest(
        source=where,
        format="csv",
        test_id=stem,
        title=Path(where).name if path is not None else "",
        closing_speed_mps=closing(vehicles),
        vehicles=tuple(vehicles),
        channels=tuple(channels),
        metadata={
            "time_column": names[0],
            "delimiter": _NAMES[sep],
            "unit": str(unit) if unit is not None else "from the column headers",
            **({"crashlpm_header": found} if found else {}),
            "time_unit": "ms" if notes else (time_unit or "s"),
        },
        warnings=tuple(notes),
        _loader=load,
    )


def _check_options(*, unit, time_unit, mass_kg, speed_kmh, delimiter):
    """The given unit in SI (or None), once the options are checked before the text."""
    given = None if unit is None else _unit(unit)
    _time_factor(time_unit)
    vehicle_from_options(mass_kg=mass_kg, speed_kmh=speed_kmh)
    if delimiter is not None and delimiter not in (",", ";", "\t", " "):
        raise InputError(f"delimiter must be ',', ';', tab or ' ', got {delimiter!r}")
    return given


def _header_and_body(lines: list[str], path) -> tuple[int, list[str], str]:
    """The header's index, the data lines (the others blank, so that line numbers
    stay) and the first data line, stripped."""
    body = [""] * len(lines)
    header_at = None
    first_data = None
    for i, line in enumerate(lines):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        if header_at is None:
            header_at = i
        else:
            body[i] = line
            if first_data is None:
                first_data = s
    if header_at is None:
        raise FormatError("no header row and no data (empty file)", path=path)
    if first_data is None:
        raise FormatError("only a header row, no data rows", path=path, line=header_at + 1)
    return header_at, body, first_data


def _separator(header: str, first_data: str, delimiter, *, path, line: int):
    """The column separator: the given one, else the one header and data share."""
    if delimiter is not None:
        return None if delimiter == " " else delimiter
    sep = _detect(header, first_data)
    if sep is _NOT_FOUND:  # let the table reader name the ragged row
        wide = [d for d in _CANDIDATES if len(_split(header, d)) >= 2]
        if not wide:
            raise FormatError(
                "the header needs a time column and at least one signal column "
                "(separated by comma, semicolon, tab or spaces)",
                path=path,
                line=line,
            )
        sep = wide[0]
    return sep


def _column_names(header: str, sep, *, path, line: int) -> list[str]:
    """The header's column names: at least two, not numbers, each named once."""
    names = [n.strip().strip('"').strip("'").strip() for n in _split(header, sep)]
    if len(names) < 2:
        raise FormatError(
            f"the header has {len(names)} column; need time and at least one signal "
            f"({_NAMES[sep]}-separated)",
            path=path,
            line=line,
        )
    if all(_is_number(n) for n in names):
        raise FormatError(
            "the first row is numbers; expected a header row of column names",
            path=path,
            line=line,
        )
    folded = [n.casefold() for n in names]
    for k, n in enumerate(names):
        if not n:
            raise FormatError(f"column {k + 1} has no name", path=path, line=line)
        if folded[k] in folded[:k]:
            raise FormatError(
                f"column name {n!r} appears twice (columns {folded.index(folded[k]) + 1} and "
                f"{k + 1}); names must be unique",
                path=path,
                line=line,
            )
    return names


def _time_factor(time_unit: str | None) -> float:
    if time_unit is None:
        return 1.0
    key = str(time_unit).strip().lower()
    if key not in _TIME_UNITS:
        raise InputError(f"time unit must be 's' or 'ms', got {time_unit!r}")
    return _TIME_UNITS[key]


def _time_seconds(t, header: str, time_unit: str | None, *, path, line):
    """The time column in s, and a note when it was converted from ms.

    Raises
    ------
    FormatError
        for a time column that looks like milliseconds (span 5 to 1e5, steps
        0.01 to 10) when neither the header nor ``time_unit`` says so:
        read as seconds, a crash record of 300 ms would be a 10 Hz signal.
    """
    if time_unit is not None:
        f = _time_factor(time_unit)
        return (t * f, [f"time column {header!r} converted from ms to s (time unit ms)"]
                if f != 1.0 else [])
    if _MS_HEADER.search(header) and not _S_HEADER.search(header):
        return t * 1e-3, [f"time column {header!r} is in ms (its header says so): "
                          "converted to s"]
    with np.errstate(over="ignore", invalid="ignore"):
        span = float(t[-1] - t[0])
    step = span / max(t.size - 1, 1)
    # a crash record in ms: 5 ms to 100 s long, sampled every 0.01 to 10 ms (anything
    # else is left to the other checks of the time column)
    if 5 < span <= 1e5 and 0.01 <= step <= 10 and not _S_HEADER.search(header):
        raise FormatError(
            f"the time column {header!r} spans {t[0]:g} .. {t[-1]:g} with steps of {step:g}: "
            f"in seconds that is a {1 / step:.3g} Hz signal of {span:g} s, but it looks "
            "like milliseconds; give --time-unit ms (Python: time_unit='ms'), or name the "
            "column time_ms",
            path=path, line=line)
    return t, []


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def read_csv(
    path: str | os.PathLike[str],
    *,
    unit: str | None = None,
    mass_kg: float | None = None,
    speed_kmh: float | None = None,
    delimiter: str | None = None,
    time_unit: str | None = None,
) -> CrashTest:
    """Read a CSV test file; see :func:`parse_csv` for the options.

    Raises
    ------
    FormatError
        for a missing, empty or malformed file (naming it).
    InputError
        for bad options.
    """
    if unit is not None:
        _unit(unit)  # option errors before touching the file
    _time_factor(time_unit)
    vehicle_from_options(mass_kg=mass_kg, speed_kmh=speed_kmh)
    text = read_text(path)
    test = parse_csv(
        text, path=path, unit=unit, mass_kg=mass_kg, speed_kmh=speed_kmh, delimiter=delimiter,
        time_unit=time_unit,
    )
    return test
