"""One front door for reading a crash test from disk, whatever its format.

:func:`read_test` looks at what the path is: a folder with an ``*.EV5``
header (NHTSA), a folder with an ``*.mme`` file (ISO-MME), or a ``.csv``,
``.txt`` or ``.tsv`` file (CSV, which needs ``unit``). ``fmt`` forces one.
(``embedded:demo`` is handled by :func:`crashlpm.io.open_test`.)

Each format is a :class:`Format` (how to recognise it, how to read it)
registered with one line, ``register(Format(...))``; a new format is its
reader module and that line.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..errors import FormatError, InputError
from ..spelling import spell
from .csvtest import read_csv, vehicle_from_options
from .ev5 import read_ev5
from .isomme import read_isomme
from .nhtsa_tsv import read_nhtsa_tsv, tsv_name
from .test import CrashTest
from .text import path_kind

__all__ = ["read_test", "detect_format", "FORMATS", "Format", "register", "READERS"]


@dataclass(frozen=True)
class Format:
    """A test format: how to recognise it and how to read it.

    Attributes
    ----------
    name : str
        The format's name (``CrashTest.format``, ``fmt=``).
    read : callable
        ``read(path, **options) -> CrashTest``; ``options`` are ``unit``,
        ``mass_kg``, ``speed_kmh`` and ``time_unit`` when ``options_own``,
        else none (the file states its units; mass and speed overrides are
        applied to its vehicle 1 afterwards).
    describe : str
        How a user would name the format, for messages.
    aliases : tuple of str
        Other spellings accepted by ``fmt=``.
    suffixes : tuple of str
        File suffixes of the format (lower case, with the dot).
    marker : str, optional
        A suffix whose file inside a folder makes the folder a test of this
        format (``".ev5"``).
    matches : callable, optional
        ``matches(path) -> bool`` for files that a suffix cannot tell (NHTSA's
        per-channel exports, ``vNNNNNtsv.CCC``); asked before the suffixes.
    options_own : bool
        Whether the reader takes the unit and the overrides itself (CSV).
    """

    name: str
    read: Callable[..., CrashTest]
    describe: str
    aliases: tuple[str, ...] = ()
    suffixes: tuple[str, ...] = ()
    marker: str | None = None
    matches: Callable[[Path], bool] | None = None
    options_own: bool = False


#: the readers, in the order a path is tried (``register`` adds one)
READERS: dict[str, Format] = {}
#: format names accepted by ``fmt`` (aliases map to the format's name)
FORMATS: dict[str, str] = {}


def register(fmt: Format) -> Format:
    """Add a test format to :func:`read_test` and :func:`detect_format`."""
    READERS[fmt.name] = fmt
    for alias in (fmt.name, *fmt.aliases):
        FORMATS[alias] = fmt.name
    return fmt


register(Format("ev5", lambda p, **_: read_ev5(p), "an NHTSA EV5 folder (or its .EV5 file)",
                aliases=("nhtsa",), suffixes=(".ev5",), marker=".ev5"))
register(Format("iso-mme", lambda p, **_: read_isomme(p),
                "an ISO-MME folder (or its .mme file)", aliases=("isomme", "mme"),
                suffixes=(".mme",), marker=".mme"))
register(Format("csv", read_csv, "a CSV file (.csv, .txt, .tsv) whose column headers name "
                "their unit, or with the unit given",
                suffixes=(".csv", ".txt", ".tsv", ".dat"), options_own=True))
register(Format("nhtsa-tsv", lambda p, time_unit=None, **o: read_nhtsa_tsv(p, **o),
                "an NHTSA per-channel TSV export (vNNNNNtsv.CCC)",
                matches=lambda p: tsv_name(p) is not None, options_own=True))


def _understood() -> str:
    names = [f.describe for f in READERS.values()]
    text = ", ".join(names[:-1]) + f", or {names[-1]}" if len(names) > 1 else names[0]
    return text.replace("with the unit given", f"with the unit given ({spell('unit')} "
                        "g or m/s2)")


def detect_format(path: str | os.PathLike[str]) -> str:
    """The name of the format of ``path``, from what it is (``"ev5"``, ``"iso-mme"``,
    ``"csv"``, or a registered format's).

    Raises
    ------
    FormatError
        if the path does not exist or is none of the understood formats.
    """
    p = Path(path)
    kind = path_kind(p)
    if kind is None:
        raise FormatError(f"no such file or folder (expected {_understood()})", path=p)
    if kind == "other":
        raise FormatError(f"not a regular file or folder (expected {_understood()})", path=p)
    if kind == "folder":
        suffixes = {q.suffix.lower() for q in p.iterdir() if q.is_file()}
        for fmt in READERS.values():
            if fmt.marker is not None and fmt.marker in suffixes:
                return fmt.name
        markers = " or ".join(f.marker.upper() if f.marker == ".ev5" else f.marker
                              for f in READERS.values() if f.marker)
        raise FormatError(f"folder holds no {markers} file; expected {_understood()}", path=p)
    for fmt in READERS.values():
        if fmt.matches is not None and fmt.matches(p):
            return fmt.name
    suffix = p.suffix.lower()
    for fmt in READERS.values():
        if suffix in fmt.suffixes:
            return fmt.name
    raise FormatError(f"unknown kind of file {p.name!r}; expected {_understood()}", path=p)


def read_test(
    path: str | os.PathLike[str],
    *,
    unit: str | None = None,
    mass_kg: float | None = None,
    speed_kmh: float | None = None,
    fmt: str | None = None,
    time_unit: str | None = None,
) -> CrashTest:
    """Read a crash test.

    Parameters
    ----------
    path : str or PathLike
        EV5 folder or ``.EV5`` file, ISO-MME folder or ``.mme`` file, or a
        CSV file.
    unit : str, optional
        Unit of the CSV signal columns (``"g"`` or ``"m/s2"``); for a CSV
        whose column headers do not name their units (``a_mps2``, ``accel [g]``:
        see :mod:`crashlpm.io.csvtest`), required; an error for the other
        formats (they carry their units).
    mass_kg : float, optional
        Test mass of vehicle 1, kg; overrides the file's value.
    speed_kmh : float, optional
        Impact speed of vehicle 1, km/h; overrides the file's value.
    fmt : {"ev5", "iso-mme", "csv"} or a registered format, optional
        Skip detection.
    time_unit : {"s", "ms"}, optional
        Unit of a CSV file's time column (default seconds, or what its
        header says); an error for the other formats.

    Returns
    -------
    CrashTest
        With ``metadata["overrides"]`` recording any mass/speed given here.

    Raises
    ------
    FormatError
        for a path that is missing, of no understood format, or malformed.
    InputError
        for a bad option (unknown ``fmt``, ``unit`` missing for CSV or given
        for EV5/ISO-MME, mass not positive and finite, speed not finite).
    """
    vehicle_from_options(mass_kg=mass_kg, speed_kmh=speed_kmh)  # validate early
    if fmt is not None:
        key = str(fmt).strip().lower()
        if key not in FORMATS:
            raise InputError(f"unknown format {fmt!r}; use one of {', '.join(READERS)}")
        kind = FORMATS[key]
        if path_kind(path) is None:
            raise FormatError("no such file or folder", path=path)
    else:
        kind = detect_format(path)
    reader = READERS[kind]
    if reader.options_own:  # CSV: without unit, each column's header names its own
        return reader.read(path, unit=unit, mass_kg=mass_kg, speed_kmh=speed_kmh,
                           time_unit=time_unit)
    if time_unit is not None and str(time_unit).strip().lower() != "s":
        raise InputError(f"{path}: time unit applies to CSV input only; {kind} files state "
                         "their own time base")
    if unit is not None:
        raise InputError(
            f"{path}: {spell('unit')} applies to CSV input only; {kind} files state their "
            "own units"
        )
    test = reader.read(path)
    if mass_kg is None and speed_kmh is None:
        return test
    before = test.vehicle(1).to_dict() if any(v.number == 1 for v in test.vehicles) else None
    test = test.with_vehicle(
        1,
        mass_kg=None if mass_kg is None else float(mass_kg),
        speed_kmh=None if speed_kmh is None else float(speed_kmh),
    )
    overrides = {"vehicle": 1, "mass_kg": mass_kg, "speed_kmh": speed_kmh,
                 "file_mass_kg": None if before is None else before["mass_kg"],
                 "file_speed_kmh": None if before is None else before["speed_kmh"]}
    return dataclasses.replace(test, metadata={**test.metadata, "overrides": overrides})
