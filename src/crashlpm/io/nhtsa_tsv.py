"""NHTSA's per-channel signal export: ``vNNNNNtsv.CCC``.

The NHTSA Vehicle Crash Test Database serves each channel of a test on its
own as a two-column tab-separated text file: time in seconds from contact,
then the value in the channel's unit, no header::

    -0.0100<TAB>0.0213
    -0.0099<TAB>0.0305
    ...

The file name carries the test and the channel: ``v02320tsv.078`` is test
2320's channel (NHTSA "curve") 78. The test becomes a one-channel
:class:`~crashlpm.io.test.CrashTest` whose channel number is that curve
number (``--channel 78``, or no channel at all), in the unit given by the
user (``unit="g"``), with mass and speed from the options (the export has
no header to hold them).

Some exports are zero-filled after the data end: the record goes on at
exactly 0 to a fixed length. A run of :data:`FILL_MIN_SAMPLES` or more
samples at exactly zero at the end of the file (a measured signal is never
exactly 0 for that long) is taken as fill: the channel says "no valid data
after" the last measured sample, so ``inspect`` flags it ``truncated`` and
the analysis (and a fit's window) stops there.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from ..errors import FormatError, InputError
from .csvtest import _unit, vehicle_from_options
from .test import Channel, ChannelInfo, CrashTest
from .text import parse_table, read_text, to_si

__all__ = ["parse_nhtsa_tsv", "read_nhtsa_tsv", "tsv_name", "FILL_MIN_SAMPLES"]

#: the file name of a channel export: test number, channel (curve) number
_NAME = re.compile(r"^v(\d+)tsv\.(\d+)$", re.IGNORECASE)
#: the shortest run of exact zeros at the end of a record taken as fill
FILL_MIN_SAMPLES = 20


def tsv_name(path: str | os.PathLike[str]) -> tuple[int, int] | None:
    """``(test number, curve number)`` of an export's file name, or None."""
    m = _NAME.match(Path(path).name)
    return None if m is None else (int(m.group(1)), int(m.group(2)))


def _fill_start(values: np.ndarray) -> int | None:
    """Index of the first sample of a zero-filled tail, or None."""
    nz = np.flatnonzero(values != 0.0)
    if nz.size == 0:
        return None
    start = int(nz[-1]) + 1
    return start if values.size - start >= FILL_MIN_SAMPLES else None


def parse_nhtsa_tsv(text: str, *, path: str | os.PathLike[str], unit: str | None,
                    mass_kg: float | None = None, speed_kmh: float | None = None) -> CrashTest:
    """Parse one channel export (see the module) from its text.

    Parameters
    ----------
    text : str
        The file's content.
    path : str or PathLike
        The file: its name gives the test and curve numbers.
    unit : str
        The channel's unit (``"g"``, ``"m/s2"``, ...). Required.
    mass_kg, speed_kmh : float, optional
        Test mass (kg) and impact speed (km/h) of the vehicle.

    Raises
    ------
    FormatError
        naming the file (and line): a name not of the form ``vNNNNNtsv.CCC``,
        rows that are not two numbers, time not increasing, fewer than 2 samples.
    InputError
        for a missing or unknown unit, a bad mass or speed.
    """
    if unit is None:
        raise InputError(f"{path}: an NHTSA channel export has no header to name its unit: "
                         "give it (unit 'g' or 'm/s2'; --unit g)")
    si, factor, quantity = _unit(unit)
    vehicle = vehicle_from_options(mass_kg=mass_kg, speed_kmh=speed_kmh)
    numbers = tsv_name(path)
    if numbers is None:
        raise FormatError("not an NHTSA channel export name: expected vNNNNNtsv.CCC "
                          "(test number, channel number)", path=path)
    test_no, curve = numbers
    table = parse_table(text, path=path, ncols=2, delimiter=None, increasing=0, min_rows=2,
                        what="sample")
    t = table[:, 0]
    values = to_si(table, 1, factor, text=text, path=path)
    fill = _fill_start(table[:, 1])
    comments = {}
    notes = []
    if fill is not None:
        last = float(t[fill - 1])
        comments[curve] = (f"NO VALID DATA AFTER {1e3 * last:.4f} MS (zero-filled from "
                           f"{t[fill]:.6g} s to the end of the file, {t.size - fill} samples)")
        notes.append(f"{Path(path).name}: zero-filled after {last:.6g} s "
                     f"({t.size - fill} samples at exactly 0): the data end there")
    where = str(path)
    info = ChannelInfo(number=curve, name=f"test {test_no} curve {curve}", quantity=quantity,
                       unit=si, source_unit=str(unit), vehicle=1, file=where,
                       n_samples=int(t.size), dt_s=float((t[-1] - t[0]) / (t.size - 1)),
                       t_start_s=float(t[0]), t_end_s=float(t[-1]))
    channel = Channel(info=info, time=t, values=values)
    return CrashTest(
        source=where, format="nhtsa-tsv", test_id=str(test_no),
        title=f"NHTSA test {test_no}, curve {curve} (signal export {Path(path).name})",
        closing_speed_mps=vehicle.speed_mps, vehicles=(vehicle,), channels=(info,),
        metadata={"nhtsa_test": test_no, "curve": curve, "unit": str(unit),
                  "channel_comments": comments,
                  "data_end_s": float(t[fill - 1]) if fill is not None else float(t[-1])},
        warnings=tuple(notes), _loader=lambda _info: channel)


def read_nhtsa_tsv(path: str | os.PathLike[str], *, unit: str | None,
                   mass_kg: float | None = None, speed_kmh: float | None = None) -> CrashTest:
    """Read one channel export (:func:`parse_nhtsa_tsv` of the file's text)."""
    return parse_nhtsa_tsv(read_text(path), path=path, unit=unit, mass_kg=mass_kg,
                           speed_kmh=speed_kmh)
