"""One front door for reading a crash test from disk, whatever its format.

:func:`read_test` looks at what the path is: a folder with an ``*.EV5``
header (NHTSA), a folder with an ``*.mme`` file (ISO-MME), or a ``.csv``,
``.txt`` or ``.tsv`` file (CSV, which needs ``unit``). ``fmt`` forces one.
(``embedded:demo`` is handled by :func:`crashlpm.io.open_test`.)
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

from ..errors import FormatError, InputError
from .csvtest import read_csv, vehicle_from_options
from .ev5 import read_ev5
from .isomme import read_isomme
from .test import CrashTest
from .text import path_kind

__all__ = ["read_test", "detect_format", "FORMATS"]

#: format names accepted by ``fmt`` (aliases map to the first spelling)
FORMATS = {"ev5": "ev5", "nhtsa": "ev5", "csv": "csv", "iso-mme": "iso-mme",
           "isomme": "iso-mme", "mme": "iso-mme"}
_CSV_SUFFIXES = (".csv", ".txt", ".tsv", ".dat")
_UNDERSTOOD = ("an NHTSA EV5 folder (or its .EV5 file), an ISO-MME folder (or its .mme "
               "file), or a CSV file (.csv, .txt, .tsv) with unit= given")


def detect_format(path: str | os.PathLike[str]) -> str:
    """``"ev5"``, ``"iso-mme"`` or ``"csv"`` for a path, from what it is.

    Raises
    ------
    FormatError
        if the path does not exist or is none of the understood formats.
    """
    p = Path(path)
    kind = path_kind(p)
    if kind is None:
        raise FormatError(f"no such file or folder (expected {_UNDERSTOOD})", path=p)
    if kind == "other":
        raise FormatError(f"not a regular file or folder (expected {_UNDERSTOOD})", path=p)
    if kind == "folder":
        suffixes = {q.suffix.lower() for q in p.iterdir() if q.is_file()}
        if ".ev5" in suffixes:
            return "ev5"
        if ".mme" in suffixes:
            return "iso-mme"
        raise FormatError(f"folder holds no .EV5 or .mme file; expected {_UNDERSTOOD}", path=p)
    suffix = p.suffix.lower()
    if suffix == ".ev5":
        return "ev5"
    if suffix == ".mme":
        return "iso-mme"
    if suffix in _CSV_SUFFIXES:
        return "csv"
    raise FormatError(f"unknown kind of file {p.name!r}; expected {_UNDERSTOOD}", path=p)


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
    fmt : {"ev5", "iso-mme", "csv"}, optional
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
            raise InputError(f"unknown format {fmt!r}; use one of ev5, iso-mme, csv")
        kind = FORMATS[key]
        if path_kind(path) is None:
            raise FormatError("no such file or folder", path=path)
    else:
        kind = detect_format(path)
    if kind == "csv":  # without unit, each column's header names its own (or it fails)
        return read_csv(path, unit=unit, mass_kg=mass_kg, speed_kmh=speed_kmh,
                        time_unit=time_unit)
    if time_unit is not None and str(time_unit).strip().lower() != "s":
        raise InputError(f"{path}: time unit applies to CSV input only; {kind} files state "
                         "their own time base")
    if unit is not None:
        raise InputError(
            f"{path}: unit applies to CSV input only; {kind} files state their own units"
        )
    test = read_ev5(path) if kind == "ev5" else read_isomme(path)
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
