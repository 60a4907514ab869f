"""ISO-MME 1.6 headers: the ``.mme`` test file, the ``.chn`` channel table
and the 16-character channel code (see :mod:`crashlpm.io.isomme`).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from typing import Any

from ..errors import FormatError
from ..units import KMH_PER_MPS
from .test import Vehicle

__all__ = ["ChannelCode", "MmeHeader", "ChnTable", "decode_channel_code", "parse_mme",
           "parse_chn"]

_CFC = {"A": 1000, "B": 600, "C": 180, "D": 60}
_QUANTITY = {
    "AC": ("acceleration", "m/s2"), "FO": ("force", "N"), "MO": ("moment", "N*m"),
    "DS": ("displacement", "m"), "VE": ("velocity", "m/s"), "AV": ("angular_velocity", "rad/s"),
    "AN": ("angle", "rad"), "AA": ("angular_acceleration", "rad/s2"), "VO": ("voltage", "V"),
}
_NUMBER_UNIT = re.compile(r"([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*([A-Za-z/]*)\Z")
_SPEED = {"km/h": 1 / KMH_PER_MPS, "kmh": 1 / KMH_PER_MPS, "kph": 1 / KMH_PER_MPS, "m/s": 1.0, "mps": 1.0, "mph": 0.44704}
_MASS = {"kg": 1.0, "t": 1000.0, "g": 1e-3}
_OBJ = r"(?:of\s+)?(?:the\s+)?(?:test\s*object|tob|object)\s*(\d{1,9})"
#: test objects a .mme may declare (the channel code has one character for it)
MAX_TEST_OBJECTS = 99


@dataclass(frozen=True)
class ChannelCode:
    """The parts of a 16-character ISO-MME channel code."""

    code: str
    test_object: str
    position: str
    main_location: str
    fine_location_1: str
    fine_location_2: str
    fine_location_3: str
    dimension: str
    direction: str
    filter_class: str

    @property
    def cfc(self) -> int | None:
        """CFC of the filter class letter, None for unfiltered/prefiltered."""
        return _CFC.get(self.filter_class.upper())

    @property
    def vehicle(self) -> int | None:
        return int(self.test_object) if self.test_object.isdigit() else None

    def to_dict(self) -> dict[str, Any]:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        d["cfc"] = self.cfc
        return d


def decode_channel_code(code: str) -> ChannelCode | None:
    """Split an ISO-MME channel code; None unless it has 16 characters."""
    c = code.strip()
    if len(c) != 16 or not c.isascii() or not c.isalnum():
        return None
    return ChannelCode(c, c[0], c[1], c[2:6], c[6:8], c[8:10], c[10:12], c[12:14], c[14], c[15])


def _key_values(text: str, *, stop_at_data: bool = False):
    """``(key, value, line)`` for each ``Key :Value`` line; values None for NOVALUE.

    With ``stop_at_data`` the header ends at the first line that is not a
    key/value line; returns also the index of that line (0-based).
    """
    out: list[tuple[str, str | None, int]] = []
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    if lines and lines[0].startswith("\ufeff"):
        lines[0] = lines[0][1:]
    end = len(lines)
    for i, raw in enumerate(lines):
        s = raw.strip()
        key, colon, value = s.partition(":")
        key = key.strip()
        if not colon or not key or _NUMBER_UNIT.match(key):
            if stop_at_data and s:
                end = i
                break
            continue
        value = value.strip()
        out.append((key, None if value.upper() in ("NOVALUE", "") else value, i + 1))
    return out, lines, end


def _norm(key: str) -> str:
    return " ".join(key.lower().replace(".", " ").split())


def _first(fields, *keys: str) -> str:
    """First non-empty value of the first of ``keys`` present, or ''."""
    for key in keys:
        k = _norm(key)
        for kk, v, _ in fields:
            if v and _norm(kk) == k:
                return v
    return ""


def _quantity(value: str, units: dict[str, float], default: str, what: str, path, line):
    m = _NUMBER_UNIT.match(value.strip())
    if not m:
        raise FormatError(f"{what} is {value!r}; expected a number", path=path, line=line)
    unit = m.group(2).lower() or default
    if unit not in units:
        raise FormatError(
            f"{what}: unit {m.group(2)!r} is not one of {', '.join(units)}", path=path, line=line
        )
    value = float(m.group(1)) * units[unit]
    if not math.isfinite(value):
        raise FormatError(f"{what} is {value!r} ({_clip(m.group(1))}); expected a finite number",
                          path=path, line=line)
    return value


def _object(m: re.Match, key: str, path, line) -> int:
    """The test object number a key names, at most :data:`MAX_TEST_OBJECTS`."""
    number = int(m.group(1))
    if number > MAX_TEST_OBJECTS:
        raise FormatError(f"'{key}': test object {number}; expected 1 to {MAX_TEST_OBJECTS}",
                          path=path, line=line)
    return number


def _clip(s: str, limit: int = 40) -> str:
    return s if len(s) <= limit else s[:limit] + "..."


@dataclass(frozen=True)
class MmeHeader:
    """What a ``.mme`` file says. Speeds in m/s, masses in kg."""

    fields: tuple[tuple[str, str | None, int], ...]
    test_number: str
    title: str
    comments: tuple[str, ...]
    test_objects: tuple[Vehicle, ...]
    impact_velocity_mps: float | None
    warnings: tuple[str, ...] = ()

    def get(self, key: str) -> str | None:
        """First value of ``key`` (case- and padding-insensitive)."""
        return _first(self.fields, key) or None

    def to_dict(self) -> dict[str, Any]:
        return {
            "fields": [[k, v, n] for k, v, n in self.fields],
            "test_number": self.test_number,
            "title": self.title,
            "comments": list(self.comments),
            "test_objects": [v.to_dict() for v in self.test_objects],
            "impact_velocity_mps": self.impact_velocity_mps,
            "warnings": list(self.warnings),
        }


def parse_mme(text: str, *, path: str | os.PathLike[str] | None = None) -> MmeHeader:
    """Parse a ``.mme`` test header.

    Raises
    ------
    FormatError
        for no ``Key :Value`` lines at all, or a velocity, mass or number of
        test objects that is not a finite number (or has an unknown unit), a
        negative mass, or more than :data:`MAX_TEST_OBJECTS` test objects.
    """
    fields, _, _ = _key_values(text)
    if not fields:
        raise FormatError("no 'Key :Value' lines; not an ISO-MME .mme file", path=path)
    warnings: list[str] = []
    objects: dict[int, dict[str, Any]] = {}
    impact = None
    declared = None
    comments = []
    for key, value, line in fields:
        k = _norm(key)
        if k.startswith("comment"):
            if value:
                comments.append(value)
            continue
        if value is None:
            continue
        if k == "number of test objects":
            if not re.fullmatch(r"\d{1,9}", value) or int(value) > MAX_TEST_OBJECTS:
                raise FormatError(f"'{key}' is {_clip(value)!r}; expected a whole number up to "
                                  f"{MAX_TEST_OBJECTS}", path=path, line=line)
            declared = int(value)
        elif m := re.fullmatch(r"(?:impact\s+)?(?:velocity|speed)\s+(?:long(?:itudinal)?\s+)?"
                               + _OBJ + r"(?:\s+lon(?:g(?:itudinal)?)?)?", k):
            default = "km/h" if k.startswith("impact") else "m/s"
            objects.setdefault(_object(m, key, path, line), {})["speed"] = _quantity(
                value, _SPEED, default, f"'{key}'", path, line)
        elif k in ("impact velocity", "impact speed", "test speed"):
            impact = _quantity(value, _SPEED, "km/h", f"'{key}'", path, line)
        elif m := re.fullmatch(r"(?:test\s+)?mass\s+" + _OBJ, k):
            mass = _mass(key, value, path, line, warnings)
            if mass is not None:
                objects.setdefault(_object(m, key, path, line), {})["mass"] = mass
        elif m := re.fullmatch(r"name\s+" + _OBJ, k):
            objects.setdefault(_object(m, key, path, line), {})["name"] = value
    vehicles = _test_objects(objects, declared, impact)
    number = _first(fields, "Test number", "Laboratory test ref number")
    title = _first(fields, "Title", "Test type", "Type of the test")
    return MmeHeader(
        fields=tuple(fields),
        test_number=number,
        title=title,
        comments=tuple(comments),
        test_objects=tuple(vehicles),
        impact_velocity_mps=impact,
        warnings=tuple(warnings),
    )



def _mass(key: str, value: str, path, line: int, warnings: list[str]) -> float | None:
    """A test object's mass in kg; None for 0 (not given, with a warning)."""
    mass = _quantity(value, _MASS, "kg", f"'{key}'", path, line)
    if mass < 0:
        raise FormatError(f"'{key}' is negative ({value})", path=path, line=line)
    if mass == 0:
        warnings.append(f"'{key}' is 0 (line {line}); taken as not given")
        return None
    return mass


def _test_objects(objects: dict[int, dict[str, Any]], declared: int | None,
                  impact: float | None) -> list[Vehicle]:
    """The test objects: as many as declared (else the highest numbered, else one for
    an impact velocity alone); vehicle 1 without its own speed has the impact velocity."""
    count = declared if declared is not None else max(objects, default=0)
    if count == 0 and impact is not None:
        count = 1
    vehicles = []
    for n in range(1, count + 1):
        o = objects.get(n, {})
        speed = o.get("speed")
        if speed is None and n == 1 and impact is not None:
            speed = impact
        vehicles.append(Vehicle(number=n, mass_kg=o.get("mass"), speed_mps=speed,
                                description=o.get("name", "")))
    return vehicles


@dataclass(frozen=True)
class ChnTable:
    """The ``.chn`` channel list: ``(number, code, name, line)`` entries."""

    fields: tuple[tuple[str, str | None, int], ...]
    entries: tuple[tuple[int, str, str, int], ...]
    instrumentation_standard: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {
            "instrumentation_standard": self.instrumentation_standard,
            "channels": [{"number": n, "code": c, "name": m} for n, c, m, _ in self.entries],
        }


def _code_and_name(value: str) -> tuple[str, str]:
    head, slash, tail = value.partition("/")
    head = head.strip()
    if slash and decode_channel_code(head) is not None:
        return head, tail.strip() or head
    if decode_channel_code(value) is not None:
        return value.strip(), value.strip()
    return "", value.strip()


def parse_chn(text: str, *, path: str | os.PathLike[str] | None = None) -> ChnTable:
    """Parse a ``.chn`` channel list.

    Raises
    ------
    FormatError
        if ``Number of channels`` is missing or not a whole number, a
        channel is listed twice, or the count differs from the entries.
    """
    fields, _, _ = _key_values(text)
    declared = None
    declared_line = None
    entries: dict[int, tuple[int, str, str, int]] = {}
    standard = ""
    for key, value, line in fields:
        k = _norm(key)
        if k == "number of channels":
            if value is None or not re.fullmatch(r"\d{1,9}", value):
                raise FormatError(f"'Number of channels' is {_clip(value or '')!r}; expected a "
                                  "whole number", path=path, line=line)
            declared, declared_line = int(value), line
        elif m := re.fullmatch(r"name of channel\s*(\d{1,9})", k):
            number = int(m.group(1))
            if number in entries:
                raise FormatError(f"channel {number} is listed twice", path=path, line=line)
            code, name = _code_and_name(value or "")
            entries[number] = (number, code, name or f"channel {number:03d}", line)
        elif k == "instrumentation standard":
            standard = value or ""
    if declared is None:
        raise FormatError("no 'Number of channels' line; not an ISO-MME .chn file", path=path)
    if declared != len(entries):
        raise FormatError(
            f"'Number of channels' says {declared} but {len(entries)} channels are named "
            "(truncated file?)",
            path=path,
            line=declared_line,
        )
    return ChnTable(tuple(fields), tuple(entries[n] for n in sorted(entries)), standard)
