"""Write ISO-MME test folders (ISO/TS 13499), readable by crashlpm and by
other ISO-MME tools.

A folder ``DIR`` gets ``DIR/<test>.mme`` (test header), ``DIR/Channel/<test>.chn``
(the channel list) and one file per channel, ``DIR/Channel/<test>.001``,
... Header lines are ``Key :Value`` with keys padded to column 29; channel
values one per line after the header, in SI units (``m/s**2``, ``m/s``,
``m``, ``N``). Every file is written atomically and the whole folder is
journalled (:mod:`crashlpm.io.atomic`): an interrupted write leaves no
half-written test.

Channel codes are 16 characters (:func:`channel_code`): test object,
position, main location, three fine locations, physical dimension,
direction and filter class, e.g. ``10VEHCCG0000ACX0`` (vehicle 1, vehicle
CG, acceleration, x, unfiltered).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..units import mps_to_kmh
from .atomic import output_journal, write_text_atomic

__all__ = ["IsoChannel", "channel_code", "write_isomme", "isomme_texts", "DIMENSIONS"]

#: physical dimension code -> (quantity, unit written)
DIMENSIONS: dict[str, tuple[str, str]] = {
    "AC": ("acceleration", "m/s**2"),
    "VE": ("velocity", "m/s"),
    "DS": ("displacement", "m"),
    "FO": ("force", "N"),
}
_CFC_LETTER = {1000: "A", 600: "B", 180: "C", 60: "D"}
_PART = re.compile(r"[0-9A-Z]+\Z")


def channel_code(*, test_object: int | str, location: str, dimension: str,
                 direction: str = "X", position: str = "0", fine: str = "000000",
                 cfc: int | None = None) -> str:
    """A 16-character ISO-MME channel code.

    Parameters
    ----------
    test_object : int or str
        1 or 2 for the vehicles, 0 for the barrier (one character).
    location : str
        Main location, 4 characters (``VEHC``, ``BARR``, ``CHST``).
    dimension : str
        ``AC``, ``VE``, ``DS``, ``FO``, ...
    direction : str
        ``X``, ``Y``, ``Z``, ``R``.
    position : str
        One character (``0`` structure, ``1`` driver).
    fine : str
        The three fine locations, 6 characters (``CG0000``).
    cfc : int, optional
        Filter class; None writes ``0`` (unfiltered).

    Examples
    --------
    >>> channel_code(test_object=1, location="VEHC", fine="CG0000", dimension="AC")
    '10VEHCCG0000ACX0'
    """
    parts = (str(test_object), position, location, fine, dimension, direction,
             _CFC_LETTER.get(cfc, "0") if cfc is not None else "0")
    code = "".join(p.upper() for p in parts)
    if len(code) != 16 or not _PART.match(code):
        raise InputError(f"channel code {code!r}: expected 16 letters and digits "
                         "(object 1, position 1, location 4, fine 6, dimension 2, "
                         "direction 1, filter 1)")
    return code


@dataclass(frozen=True, eq=False)
class IsoChannel:
    """One channel to write.

    Attributes
    ----------
    code : str
        16-character channel code (:func:`channel_code`).
    name : str
        Description.
    values : ndarray
        Samples in SI units of the code's dimension (NaN is written
        ``NOVALUE``).
    dt_s : float
        Sampling interval, s.
    t0_s : float
        Time of the first sample, s.
    unit : str, optional
        Unit written (default from the dimension: ``m/s**2``, ``m/s``,
        ``m``, ``N``).
    """

    code: str
    name: str
    values: np.ndarray
    dt_s: float
    t0_s: float = 0.0
    unit: str = ""
    extra: Mapping[str, str] = field(default_factory=dict)


def _line(key: str, value: Any) -> str:
    return f"{key:<28}:{value}"


def _num(x: float) -> str:
    return repr(float(x)) if np.isfinite(x) else "NOVALUE"


def isomme_texts(test_number: str, channels: Sequence[IsoChannel], *,
                 fields: Mapping[str, Any] | None = None,
                 comments: Sequence[str] = (),
                 impact_speed_mps: float | None = None) -> dict[str, str]:
    """The files of an ISO-MME test: relative path -> text.

    ``impact_speed_mps``, the closing speed (m/s), is written as the ``.mme``'s
    ``Impact velocity`` in km/h, the field a reader takes the closing speed from
    (:func:`crashlpm.io.isomme.read_isomme`), unless ``fields`` has one.

    Raises
    ------
    InputError
        for a test number that is not a plain file name, no channels, a
        channel code that is not 16 characters, a non-positive or
        non-finite sampling interval, or fewer than 2 samples.
    """
    if not re.fullmatch(r"[A-Za-z0-9_.-]{1,64}", test_number or "") or test_number[0] == ".":
        raise InputError(f"ISO-MME test number {test_number!r}: expected letters, digits, "
                         "'_', '-' or '.' (it names the files)")
    if not channels:
        raise InputError("an ISO-MME test needs at least one channel")
    objects = sorted({c.code[0] for c in channels if c.code[:1].isdigit() and c.code[0] != "0"})
    mme = [_line("Data format edition number", "1.6"), _line("Laboratory name", "crashlpm"),
           _line("Test number", test_number)]
    mme += [_line(k, v) for k, v in (fields or {}).items()]
    if impact_speed_mps is not None and np.isfinite(impact_speed_mps) and not any(
            k.lower() == "impact velocity" for k in (fields or {})):
        mme.append(_line("Impact velocity", f"{mps_to_kmh(impact_speed_mps):.9g} km/h"))
    if not any(k.lower() == "number of test objects" for k in (fields or {})):
        mme.append(_line("Number of test objects", len(objects) or 1))
    mme += [_line("Comments", c) for c in comments]
    chn = [_line("Instrumentation standard", "ISO/TS 13499"),
           _line("Number of channels", len(channels))]
    files = {f"{test_number}.mme": "\n".join(mme) + "\n"}
    for i, c in enumerate(channels, start=1):
        if len(c.code) != 16:
            raise InputError(f"channel {i}: code {c.code!r} is not 16 characters")
        y = np.asarray(c.values, dtype=float)
        if y.ndim != 1 or y.size < 2:
            raise InputError(f"channel {i} ({c.code}): needs at least 2 samples")
        if not (np.isfinite(c.dt_s) and c.dt_s > 0 and np.isfinite(c.t0_s)):
            raise InputError(f"channel {i} ({c.code}): sampling interval {c.dt_s!r} s and "
                             f"first time {c.t0_s!r} s must be finite, the interval > 0")
        unit = c.unit or DIMENSIONS.get(c.code[12:14], ("", "1"))[1]
        chn.append(_line(f"Name of channel {i:03d}", f"{c.code} / {c.name}"))
        head = [
            _line("Name of the channel", c.name),
            _line("Laboratory channel code", f"{i:03d}"),
            _line("Channel code", c.code),
            _line("Test object number", c.code[0]),
            _line("Unit", unit),
            _line("Reference system", "G"),
            _line("Channel frequency class", "NOVALUE" if c.code[15] in "0P" else
                  {v: k for k, v in _CFC_LETTER.items()}.get(c.code[15], "NOVALUE")),
            _line("Data status", "OK"),
            _line("Time of first sample", _num(c.t0_s)),
            _line("Sampling interval", _num(c.dt_s)),
            _line("Number of samples", y.size),
        ] + [_line(k, v) for k, v in c.extra.items()]
        body = "\n".join(_num(v) for v in y)
        files[f"Channel/{test_number}.{i:03d}"] = "\n".join(head) + "\n" + body + "\n"
    files[f"Channel/{test_number}.chn"] = "\n".join(chn) + "\n"
    return files


def write_isomme(folder: str | os.PathLike[str], test_number: str,
                 channels: Sequence[IsoChannel], *, fields: Mapping[str, Any] | None = None,
                 comments: Sequence[str] = (), impact_speed_mps: float | None = None) -> Path:
    """Write an ISO-MME test into ``folder`` (made if missing); its ``.mme`` path.

    Every file is written atomically, all of them inside one output journal:
    an interrupt removes what was written of the test.
    """
    texts = isomme_texts(test_number, channels, fields=fields, comments=comments,
                         impact_speed_mps=impact_speed_mps)
    base = Path(folder)
    paths = [base / rel for rel in texts]
    with output_journal(paths, defer=True):
        for rel, text in texts.items():
            write_text_atomic(base / rel, text)
    return base / f"{test_number}.mme"
