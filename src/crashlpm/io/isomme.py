"""ISO-MME 1.6 test folders (ISO/TS 13499 "multimedia data exchange").

A test folder holds ``<test>.mme`` and a ``Channel/`` folder with
``<test>.chn`` and one file per channel, ``<test>.001``, ``<test>.002``,
... Every header line is ``Key :Value`` (keys padded to column 29);
``NOVALUE`` means no value. A channel file's header (``Channel code``,
``Unit``, ``Sampling interval`` s, ``Time of first sample`` s, ``Number of
samples``, ...) is followed by one value per line; sample ``i`` is at
``first + i * interval``. Files may be ASCII, ISO-8859-1, Windows-1252 or
UTF-8 (detected, see :mod:`crashlpm.io.text`).

Speeds: ``Velocity test object N`` is in m/s (ISO/TS 13499 uses SI);
``Impact velocity`` (for the test, or ``Impact velocity test object N``) is
in km/h. A unit written after the number (``56 km/h``, ``15.6 m/s``,
``1500 kg``) always wins.

The 16-character channel code is test object (1), position (1), main
location (4), fine locations 1-3 (2 each; the third often names the dummy),
physical dimension (2: ``AC``, ``FO``, ``DS``, ``VE``, ...), direction (1:
``X``, ``Y``, ``Z``, ``R``, ...) and filter class (1: ``A`` CFC 1000, ``B``
600, ``C`` 180, ``D`` 60, ``0`` unfiltered, ``P`` prefiltered).
"""

from __future__ import annotations

import os
import re
from dataclasses import replace
from typing import Any

import numpy as np

from ..errors import FormatError
from .isomme_files import _find, _head
from .isomme_header import (
    _QUANTITY,
    ChannelCode,
    ChnTable,
    MmeHeader,
    _key_values,
    _norm,
    decode_channel_code,
    parse_chn,
    parse_mme,
)
from .isomme_units import iso_unit
from .test import Channel, ChannelInfo, CrashTest
from .text import (
    decode_bytes,
    detect_encoding,
    locate_file,
    parse_table,
    read_bytes,
    read_text,
    to_si,
)

__all__ = [
    "ChannelCode",
    "MmeHeader",
    "ChnTable",
    "decode_channel_code",
    "parse_mme",
    "parse_chn",
    "parse_channel_file",
    "read_isomme",
    "iso_unit",
]

#: channel header keys that fix the time base and scale: given twice, they must agree
_TIME_BASE = ("sampling interval", "time of first sample", "number of samples", "unit")

def _same(a: str | None, b: str | None) -> bool:
    """Whether two header values say the same (``1e-4`` and ``1.0E-04`` do)."""
    try:
        return float(a) == float(b)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return (a or "").strip().upper() == (b or "").strip().upper()


def _channel_header(text: str, *, path, number: int, name: str | None):
    """ChannelInfo from a channel file's header; also the lines and where data start."""
    fields, lines, end = _key_values(text, stop_at_data=True)
    head = {}
    where = {}
    for key, value, line in fields:
        k = _norm(key)
        if k in _TIME_BASE and k in head and not _same(value, head[k]):
            raise FormatError(f"'{key}' is given twice, {head[k]!r} on line {where[k]} and "
                              f"{value!r}: which one holds?", path=path, line=line)
        head.setdefault(k, value)
        where.setdefault(k, line)

    def need_float(key: str) -> float:
        value = head.get(key)
        if value is None:
            raise FormatError(f"no '{key.capitalize()}' in the channel header", path=path)
        try:
            return float(value)
        except ValueError:
            raise FormatError(f"'{key.capitalize()}' is {value!r}; expected a number",
                              path=path, line=where[key]) from None

    reference = (head.get("reference channel") or "").strip().lower()
    ref_name = (head.get("reference channel name") or "").strip()
    if reference == "explicit" and head.get("sampling interval") is None:
        # ISO/TS 13499: the times are the values of a time channel (11TIRS000000TIRP ...)
        if not ref_name:
            raise FormatError("'Reference channel' is explicit but no 'Reference channel name' "
                              "says which channel holds the times", path=path,
                              line=where.get("reference channel"))
        dt, t0 = None, None
    else:
        ref_name = ""
        dt = need_float("sampling interval")
        if not np.isfinite(dt) or dt <= 0:
            raise FormatError(f"'Sampling interval' is {dt}; expected a positive number of s",
                              path=path, line=where["sampling interval"])
        t0 = need_float("time of first sample")
        if not np.isfinite(t0):
            raise FormatError("'Time of first sample' is not finite", path=path,
                              line=where["time of first sample"])
    n_declared = None
    if head.get("number of samples") is not None:
        text_n = head["number of samples"]
        if not re.fullmatch(r"\d{1,18}", text_n):
            raise FormatError(f"'Number of samples' is {text_n[:40]!r}; expected a whole number",
                              path=path, line=where["number of samples"])
        n_declared = int(text_n)
    unit = head.get("unit") or ""
    try:
        si, factor, quantity = iso_unit(unit)
    except KeyError:
        raise FormatError(f"unit {unit!r} is not a unit crashlpm knows", path=path,
                          line=where.get("unit")) from None
    code = head.get("channel code") or ""
    parts = decode_channel_code(code)
    cfc_text = head.get("channel frequency class") or ""
    digits = re.search(r"\d+", cfc_text)
    cfc = int(digits.group()) if digits else (parts.cfc if parts else None)
    obj = head.get("test object number") or ""
    vehicle = int(obj) if re.fullmatch(r"[0-9]{1,9}", obj) else (parts.vehicle if parts else None)
    info = ChannelInfo(
        number=number,
        name=name or head.get("name of the channel") or head.get("channel name") or code,
        quantity=quantity,
        unit=si,
        source_unit=unit,
        vehicle=vehicle,
        location=(parts.main_location + parts.fine_location_1 + parts.fine_location_2
                  + parts.fine_location_3) if parts else (head.get("location") or ""),
        axis=parts.direction if parts else (head.get("direction") or ""),
        sensor=parts.dimension if parts else (head.get("dimension") or ""),
        position=parts.position if parts else "",
        code=code,
        cfc=cfc,
        file=None if path is None else str(path),
        n_samples=n_declared,
        dt_s=dt,
        status=head.get("data status") or "",
        t_start_s=t0,
        t_end_s=None if (t0 is None or n_declared is None or dt is None)
        else t0 + (n_declared - 1) * dt,
    )
    return info, factor, t0, lines, end, where, ref_name


def parse_channel_file(
    text: str,
    *,
    path: str | os.PathLike[str] | None = None,
    number: int = 1,
    name: str | None = None,
    time=None,
) -> Channel:
    """Parse an ISO-MME channel file into a :class:`Channel` in SI units.

    ``NOVALUE`` samples become NaN (gaps: see :mod:`crashlpm.io.quality`).
    A channel whose header says ``Reference channel :explicit`` takes its
    sample times from ``time`` (the values of the time channel its
    ``Reference channel name`` names, in s).

    Raises
    ------
    FormatError
        with the line: header without ``Sampling interval`` (> 0) or ``Time
        of first sample`` (and no explicit time reference), one of these,
        ``Number of samples`` or ``Unit`` given twice with different values,
        an unknown unit, a value that is not a finite number or NOVALUE
        (also once in SI), fewer than 2 values, a ``Number of samples`` that
        differs from the values present, or an explicit time reference
        without the times or with another number of them.
    """
    info, factor, t0, lines, end, where, ref_name = _channel_header(
        text, path=path, number=number, name=name)
    if info.file is None:
        info = replace(info, file="<text>")
    data = lines[end:]
    gaps = [i for i, line in enumerate(data) if line.strip().upper() == "NOVALUE"]
    if gaps:  # a placeholder the parser accepts; the samples become NaN below
        data = ["0" if i in set(gaps) else line for i, line in enumerate(data)]
    body = "\n" * end + "\n".join(data)
    table = parse_table(body, path=path, ncols=1, min_rows=2, what="sample")
    values = to_si(table, 0, factor, text=body, path=path)
    if gaps:
        rows = np.cumsum([bool(line.strip()) for line in data]) - 1
        values = values.copy()
        values[rows[gaps]] = np.nan
    if info.n_samples is not None and info.n_samples != values.size:
        raise FormatError(
            f"'Number of samples' says {info.n_samples} but the file has {values.size} values",
            path=path,
            line=where["number of samples"],
        )
    if ref_name:
        if time is None:
            raise FormatError(f"the sample times are in the time channel {ref_name}, which "
                              "was not given (read the channel through its test folder)",
                              path=path)
        time = np.asarray(time, dtype=float)
        if time.size != values.size or not (np.isfinite(time).all()
                                            and (np.diff(time) > 0).all()):
            raise FormatError(
                f"the time channel {ref_name} has {time.size} finite increasing times for "
                f"{values.size} values", path=path)
        dt = float(np.median(np.diff(time)))
        info = replace(info, dt_s=dt, t_start_s=float(time[0]), t_end_s=float(time[-1]))
        return Channel(info=replace(info, n_samples=int(values.size)), time=time,
                       values=values)
    with np.errstate(over="ignore", invalid="ignore"):
        time = t0 + np.arange(values.size) * info.dt_s
        ok = (np.isfinite(time).all() and (np.diff(time) > 0).all()
              and np.isfinite(time[-1] - time[0]))
    if not ok:
        raise FormatError(
            f"'Sampling interval' {info.dt_s!r} s from 'Time of first sample' {t0!r} s does not "
            "give finite, increasing sample times",
            path=path,
            line=where["sampling interval"],
        )
    return Channel(info=replace(info, n_samples=int(values.size)), time=time, values=values)


def _info_from_code(number: int, name: str, code: str) -> ChannelInfo:
    """A table row from the channel code alone (for a listed channel without file)."""
    parts = decode_channel_code(code)
    if parts is None:
        return ChannelInfo(number=number, name=name, code=code)
    quantity, unit = _QUANTITY.get(parts.dimension, ("unknown", "1"))
    return ChannelInfo(
        number=number, name=name, quantity=quantity, unit=unit, vehicle=parts.vehicle,
        location=code[2:12], axis=parts.direction, sensor=parts.dimension,
        position=parts.position, code=code, cfc=parts.cfc,
    )


def read_isomme(path: str | os.PathLike[str]) -> CrashTest:
    """Read an ISO-MME test: headers now, channel values when asked.

    Parameters
    ----------
    path : str or PathLike
        The test folder or its ``.mme`` file.

    Returns
    -------
    CrashTest
        ``format="iso-mme"``; channels numbered as in the ``.chn`` list.
        Channels listed without a file have ``file=None`` and a warning.

    Raises
    ------
    FormatError
        for a missing ``.mme`` or ``Channel/<test>.chn``, or a malformed
        header (``.mme``, ``.chn`` or a channel file's header).
    """
    mme_path = locate_file(path, ".mme", "*.mme file", expected="ISO-MME .mme file")
    mme_bytes = read_bytes(mme_path)
    header = parse_mme(decode_bytes(mme_bytes, path=mme_path), path=mme_path)
    stem = mme_path.stem
    channel_dir = _find(mme_path.parent, "Channel")
    if channel_dir is None:
        raise FormatError("no Channel/ folder beside the .mme file", path=mme_path.parent)
    chn_path = _find(channel_dir, f"{stem}.chn")
    if chn_path is None:
        chns = [q for q in sorted(channel_dir.iterdir()) if q.suffix.lower() == ".chn"]
        if len(chns) != 1:
            raise FormatError(f"no {stem}.chn channel list", path=channel_dir)
        chn_path = chns[0]
    table = parse_chn(read_text(chn_path), path=chn_path)
    warnings = list(header.warnings)
    channels = []
    references: dict[int, str] = {}
    for number, code, name, _ in table.entries:
        file = _find(channel_dir, f"{chn_path.stem}.{number:03d}")
        if file is None:
            warnings.append(f"channel {number} ({name}) is listed in {chn_path.name} but has "
                            f"no file {chn_path.stem}.{number:03d}")
            channels.append(_info_from_code(number, name, code))
            continue
        try:
            info, *_, ref_name = _channel_header(_head(file), path=file, number=number,
                                                 name=name)
        except FormatError as exc:
            # one channel that cannot be read (an unknown unit, a broken header) does
            # not make the test unreadable: it is listed with its reason
            reason = str(exc)
            warnings.append(f"channel {number} ({name}) cannot be read: {reason}")
            channels.append(replace(_info_from_code(number, name, code), file=str(file),
                                    unreadable=reason))
            continue
        if ref_name:
            references[number] = ref_name
        if code and info.code and code != info.code:
            warnings.append(f"channel {number}: code {info.code} in {file.name} differs from "
                            f"{code} in {chn_path.name}")
        channels.append(info)
    by_code = {c.code.upper(): c for c in channels if c.code}
    for number, ref_name in references.items():
        ref = by_code.get(ref_name.upper())
        if ref is None or not ref.present or ref.unreadable:
            i = next(k for k, c in enumerate(channels) if c.number == number)
            reason = (f"its times are in the time channel {ref_name}, which the test does not "
                      "have" if ref is None else f"its time channel {ref_name} cannot be read")
            warnings.append(f"channel {number} ({channels[i].name}) cannot be read: {reason}")
            channels[i] = replace(channels[i], unreadable=reason)

    def load(info: ChannelInfo) -> Channel:
        if info.unreadable:  # the reader's own error, naming the file and line
            _channel_header(read_text(info.file), path=info.file, number=info.number,
                            name=info.name)
            raise FormatError(f"channel {info.number} cannot be read: {info.unreadable}",
                              path=info.file)
        time = None
        if info.number in references:
            ref = by_code[references[info.number].upper()]
            time = parse_channel_file(read_text(ref.file), path=ref.file, number=ref.number,
                                      name=ref.name).values
        ch = parse_channel_file(read_text(info.file), path=info.file, number=info.number,
                                name=info.name, time=time)
        return Channel(info=info, time=ch.time, values=ch.values)

    closing = header.impact_velocity_mps
    if closing is None and len(header.test_objects) == 1:
        closing = header.test_objects[0].speed_mps
    metadata = {
        "fields": _fields_dict(header.fields),
        "comments": list(header.comments),
        "encoding": detect_encoding(mme_bytes),
        "channel_list": str(chn_path),
        "instrumentation_standard": table.instrumentation_standard,
    }
    return CrashTest(
        source=str(path),
        format="iso-mme",
        test_id=header.test_number or stem,
        title=header.title,
        test_type="",
        closing_speed_mps=closing,
        vehicles=header.test_objects,
        channels=tuple(channels),
        metadata=metadata,
        warnings=tuple(warnings),
        _loader=load,
    )


def _fields_dict(fields) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value, _ in fields:
        if key in out:
            prev = out[key]
            out[key] = (prev if isinstance(prev, list) else [prev]) + [value]
        else:
            out[key] = value
    return out
