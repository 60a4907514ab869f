"""NHTSA EV5 header parsing (``vNNNNN.EV5``); see :mod:`crashlpm.io.ev5` for
the field positions and the folder reader."""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import FormatError
from ..units import kmh_to_mps, si_unit
from .atd import dummy_mass
from .test import ChannelInfo, Vehicle

__all__ = ["Ev5Header", "parse_ev5", "ev5_unit"]

_SECTION = re.compile(r"-{3,}\s*([A-Za-z][A-Za-z0-9 _]*?)\s*-{3,}\Z")
_TEST_NUMBER = re.compile(r"test\s*number\s*:\s*(\S+)", re.IGNORECASE)

# EV5 unit spellings that crashlpm.units does not list (yet)
_EV5_UNITS: dict[str, tuple[str, float, str]] = {
    "RP2": ("rad/s2", 1.0, "angular_acceleration"),  # radians per second squared
}
_SILENT = {"", "NO COMMENTS", "NONE", "N/A", "NA"}


def ev5_unit(unit: str) -> tuple[str, float, str] | None:
    """``(SI unit, factor, quantity)`` of an EV5 unit spelling, None if unknown."""
    try:
        return si_unit(unit)
    except KeyError:
        return _EV5_UNITS.get(unit.strip().upper())


@dataclass(frozen=True)
class Ev5Header:
    """What an EV5 header says, in SI units.

    Attributes
    ----------
    test_id : str
    title : str
    test_type : str
        TEST field 9 (``VTB``, ``VTV``, ...).
    closing_speed_mps : float or None
    vehicles : tuple of Vehicle
    channels : tuple of ChannelInfo
        The INSTRUMENTATION table; ``file`` is None until a folder is matched.
    channel_lines : dict
        Channel number -> header line, for messages.
    metadata : dict
        Test fields, barrier, occupants, restraints (JSON-ready).
    warnings : tuple of str
    """

    test_id: str
    title: str
    test_type: str
    closing_speed_mps: float | None
    vehicles: tuple[Vehicle, ...]
    channels: tuple[ChannelInfo, ...]
    channel_lines: dict[int, int] = field(default_factory=dict)
    metadata: dict[str, Any] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {
            "test_id": self.test_id,
            "title": self.title,
            "test_type": self.test_type,
            "closing_speed_mps": self.closing_speed_mps,
            "vehicles": [v.to_dict() for v in self.vehicles],
            "channels": [c.to_dict() for c in self.channels],
            "metadata": self.metadata,
            "warnings": list(self.warnings),
        }


def _get(fields: list[str], k: int) -> str:
    """Field ``k`` counted from 1, '' when the line is shorter."""
    return fields[k - 1] if 0 < k <= len(fields) else ""


def _float(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def _int(text: str) -> int | None:
    text = text.strip()  # at most 18 digits: a 5000-digit 'number' is not an index
    return int(text) if re.fullmatch(r"[+-]?\d{1,18}", text) else None


def _sections(text: str, path) -> tuple[list[str], dict[str, list[tuple[int, list[str]]]]]:
    comments: list[str] = []
    sections: dict[str, list[tuple[int, list[str]]]] = {}
    current: str | None = None
    ended = False
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            comments.append(line[1:].strip())
            continue
        m = _SECTION.match(line)
        if m:
            current = " ".join(m.group(1).upper().split())
            if current == "END":
                ended = True
                break
            sections.setdefault(current, [])
            continue
        if current is None:
            raise FormatError(
                "data before the first '----- SECTION -----' line; not an EV5 header",
                path=path,
                line=number,
            )
        sections[current].append((number, [f.strip() for f in raw.split("|")]))
    if not ended:  # name the last line there is (a final newline starts no line)
        last = len(lines) - 1 if len(lines) > 1 and not lines[-1] else len(lines)
        raise FormatError(
            "no '----- END -----' line: the header is truncated", path=path, line=last
        )
    return comments, sections


def _vehicle(number_line: int, f: list[str], path) -> Vehicle:
    number = _int(_get(f, 1))
    if number is None or number < 1:
        raise FormatError(
            f"VEHICLE field 1 (vehicle number) is {_get(f, 1)!r}; expected 1, 2, ...",
            path=path,
            line=number_line,
        )
    raw_mass = _get(f, 11)
    mass = _float(raw_mass)
    if mass is None or mass <= 0:
        raise FormatError(
            f"vehicle {number}: test mass (VEHICLE field 11) is {raw_mass!r}; "
            "expected a positive number of kg",
            path=path,
            line=number_line,
        )
    speed = _float(_get(f, 42))
    crush_raw = [_float(_get(f, k)) for k in range(48, 54)]
    crush: tuple[float, ...] = ()
    if all(c is not None for c in crush_raw) and any(c != 0 for c in crush_raw):
        crush = tuple(c / 1000.0 for c in crush_raw)  # type: ignore[operator]
    year, make, model, body, vin = (_get(f, k) for k in (4, 2, 3, 6, 7))
    parts = [p for p in (year, f"make code {make}" if make else "",
                         f"model code {model}" if model else "", body) if p]
    if vin:
        parts.append(f"VIN {vin}")
    return Vehicle(
        number=number,
        mass_kg=mass,
        speed_mps=None if speed is None else kmh_to_mps(speed),
        description=", ".join(parts),
        static_crush_m=crush,
    )


def _channel(number_line: int, f: list[str], path, warnings: list[str]) -> ChannelInfo:
    number = _int(_get(f, 2))
    if number is None or number < 0:
        raise FormatError(
            f"INSTRUMENTATION field 2 (channel number) is {_get(f, 2)!r}; expected an integer",
            path=path,
            line=number_line,
        )
    vehicle = _int(_get(f, 1))
    sensor, position, location, axis = (_get(f, k) for k in (3, 4, 5, 6))
    unit = _get(f, 8)
    first, last, step_us = _int(_get(f, 15)), _int(_get(f, 16)), _float(_get(f, 17))
    n_samples = None
    if first is not None and last is not None and last >= first:
        n_samples = last - first + 1
    dt = step_us / 1e6 if step_us is not None and step_us / 1e6 > 0 else None
    described = _get(f, len(f)) if len(f) >= 10 else ""
    if described.upper() in _SILENT:
        described = " ".join(p for p in (location, axis, sensor) if p)
        if position and position.upper() != "NA":
            described += f" occupant {position}"
        if _get(f, 19).upper() == "R":
            described += " redundant"
        if vehicle is not None:
            described += f" vehicle {vehicle}"
    known = ev5_unit(unit)
    if known is None:
        warnings.append(f"channel {number}: unit {unit!r} is not known; it cannot be loaded")
        si, quantity = "", "unknown"
    else:
        si, _, quantity = known
    if sensor.upper() == "ET":
        quantity = "event"
    return ChannelInfo(
        number=number,
        name=described,
        quantity=quantity,
        unit=si,
        source_unit=unit,
        vehicle=vehicle,
        location=location,
        axis=axis,
        sensor=sensor,
        position=position,
        n_samples=n_samples,
        dt_s=dt,
        status=_get(f, 18),
        t_start_s=None if (dt is None or first is None) else first * dt,
        t_end_s=None if (dt is None or last is None) else last * dt,
    )


def _occupant(f: list[str]) -> dict[str, Any]:
    """An OCCUPANT record: seat, dummy type (field 3, ``OCCTYP``; field 8 when 3
    is empty) and size (field 9, ``DUMSIZ``), and the dummy's mass from
    :data:`crashlpm.io.atd.ATD_MASSES` (None when the dummy is not listed)."""
    kind = _get(f, 3) or _get(f, 8)
    size = _get(f, 9)
    known = dummy_mass(kind, size) if kind and size else None
    return {"vehicle": _int(_get(f, 1)), "position": _get(f, 2), "type": _get(f, 3),
            "sex": _get(f, 5), "size": size, "description": _get(f, 10),
            "dummy": None if known is None else known.name,
            "mass_kg": None if known is None else known.mass_kg,
            "mass_source": None if known is None else known.source}


_TEST_FIELDS = {
    1: "version", 2: "title", 3: "purpose", 4: "date", 5: "laboratory", 6: "contract",
    7: "laboratory_test_ref", 8: "test_category", 9: "configuration", 10: "track_surface",
    11: "track_condition", 12: "temperature_c", 13: "recorder_type", 14: "link_type",
    15: "closing_speed_kmh", 16: "impact_angle_deg", 17: "offset_mm", 18: "impact_point",
    19: "number_of_channels", 20: "comment",
}


def parse_ev5(text: str, *, path: str | os.PathLike[str] | None = None) -> Ev5Header:
    """Parse the text of an EV5 header.

    Parameters
    ----------
    text : str
        The ``.EV5`` file's content.
    path : str or PathLike, optional
        The file, for messages; its stem (``v10146``) is the fallback test id.

    Returns
    -------
    Ev5Header

    Raises
    ------
    FormatError
        naming the file and line: no END line (truncated), no TEST or
        VEHICLE record, a vehicle without a positive test mass (field 11),
        a channel line without an integer channel number, a channel listed
        twice.
    """
    comments, sections = _sections(text, path)
    warnings: list[str] = []
    tests = sections.get("TEST", [])
    if not tests:
        raise FormatError("no TEST record (section '----- TEST -----')", path=path)
    _test_line, tf = tests[0]
    test = {name: _get(tf, k) for k, name in _TEST_FIELDS.items() if _get(tf, k)}
    closing = _float(_get(tf, 15))

    vehicle_rows = sections.get("VEHICLE", [])
    if not vehicle_rows:
        raise FormatError(
            "no VEHICLE record: the test mass (VEHICLE field 11) is missing", path=path
        )
    vehicles = [_vehicle(line, f, path) for line, f in vehicle_rows]
    seen = set()
    for (line, _), v in zip(vehicle_rows, vehicles):
        if v.number in seen:
            raise FormatError(f"vehicle {v.number} is listed twice", path=path, line=line)
        seen.add(v.number)

    channels: list[ChannelInfo] = []
    lines: dict[int, int] = {}
    for line, f in sections.get("INSTRUMENTATION", []):
        info = _channel(line, f, path, warnings)
        if info.number in lines:
            raise FormatError(
                f"channel {info.number} is listed twice (first on line {lines[info.number]})",
                path=path,
                line=line,
            )
        lines[info.number] = line
        channels.append(info)
    if not channels:
        warnings.append("the header lists no channels (no INSTRUMENTATION records)")

    test_id = ""
    for c in comments:
        m = _TEST_NUMBER.search(c)
        if m:
            test_id = m.group(1)
            break
    if not test_id and path is not None:
        test_id = Path(path).stem.lstrip("vV")

    metadata: dict[str, Any] = {
        "header_comments": comments,
        "test": test,
        "vehicles": [
            {"number": v.number, "year": _get(f, 4), "make_code": _get(f, 2),
             "model_code": _get(f, 3), "body": _get(f, 6), "vin": _get(f, 7),
             "curb_mass_kg": _float(_get(f, 12)), "comment": _get(f, len(f)) if len(f) > 80 else ""}
            for v, (_, f) in zip(vehicles, vehicle_rows)
        ],
        "barrier": [
            {"rigidity": _get(f, 1), "shape": _get(f, 2), "angle_deg": _float(_get(f, 3)),
             "diameter_mm": _float(_get(f, 4)), "comment": _get(f, 5)}
            for _, f in sections.get("BARRIER", [])
        ],
        "occupants": [_occupant(f) for _, f in sections.get("OCCUPANT", [])],
        "restraints": [
            {"vehicle": _int(_get(f, 1)), "position": _get(f, 2), "number": _int(_get(f, 3)),
             "type": _get(f, 4), "mounting": _get(f, 5), "deployment": _get(f, 6),
             "description": _get(f, 7)}
            for _, f in sections.get("RESTRAINT", [])
        ],
    }
    return Ev5Header(
        test_id=test_id,
        title=_get(tf, 2),
        test_type=_get(tf, 9).upper(),
        closing_speed_mps=None if closing is None else kmh_to_mps(closing),
        vehicles=tuple(vehicles),
        channels=tuple(channels),
        channel_lines=lines,
        metadata=metadata,
        warnings=tuple(warnings),
    )
