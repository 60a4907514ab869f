"""NHTSA EV5 ASCII test folders: ``vNNNNN.EV5`` header plus channel files.

The header is pipe-separated, in sections (``----- TEST -----``,
``----- VEHICLE -----``, ..., ``----- END -----``). Fields are counted from 1
as in the NHTSA documentation; only fields whose meaning is stable between
tests are read by position (see ``../shared/data/README.md``):

- TEST: 2 title, 3 purpose, 4 date, 5 laboratory, 8 test category (``NCA``,
  ``RSV``), 9 configuration (``VTB`` vehicle to barrier, ``VTV`` ...),
  15 closing speed km/h, 16 impact angle deg, 19 number of channels.
- VEHICLE: 1 number, 2 make code, 3 model code, 4 year, 6 body, 7 VIN,
  11 test mass kg, 12 curb mass kg, 42 impact speed km/h, 48-53 static crush
  profile mm (measured after the test). The data README counts these two as
  41 and 47-52; the real files (57.09 km/h and 380 ... 370 mm for test 10146)
  put them one field further, after the 21 pre-test measurements 21-41.
- INSTRUMENTATION: 1 vehicle (0 = barrier), 2 channel, 3 sensor type,
  4 occupant position, 5 location, 6 axis, 7 ``SEC``, 8 unit, 9 filter
  figure Hz, 15/16 first/last sample index, 17 sample interval in
  microseconds, 18 data status, last field the description.

Channel ``CCC`` is the file ``vNNNNN.CCC`` (two columns: time s, value in
the header's unit). It is read only when asked for, through
:meth:`CrashTest.channel`, and converted to SI there.

A channel listed without a file stays in the table (``file=None``) with a
warning. When *no* channel of a test object has a file (NHTSA exports often
leave out the barrier's load cells), that object's channels are left out of
the table instead, with one warning and ``metadata["channels_not_exported"]``.

A load-cell barrier (vehicle 0, cells of sensor type ``LC``) gets one more
channel, number 0 and code ``BARRIER_FX``: the sum of its normal-force
cells, positive in compression (:mod:`crashlpm.io.loadcell`; the cells
left out, failed or mislabelled, are warnings of the test).
"""

from __future__ import annotations

import os
from dataclasses import replace

from ..errors import FormatError
from .ev5_header import Ev5Header, ev5_unit, parse_ev5
from .loadcell import with_barrier_force
from .test import Channel, ChannelInfo, CrashTest
from .text import locate_file, parse_table, read_text, to_si

__all__ = ["Ev5Header", "parse_ev5", "parse_ev5_channel", "read_ev5", "ev5_unit"]

def parse_ev5_channel(text: str, *, path: str | os.PathLike[str] | None = None,
                      factor: float = 1.0):
    """Time (s) and values (file unit times ``factor``) of an EV5 channel file.

    Raises
    ------
    FormatError
        with the file and 1-based line: empty, a line without two columns,
        a value that is not a finite number (also once times ``factor``),
        time not strictly increasing, fewer than 2 samples.
    """
    table = parse_table(text, path=path, ncols=2, increasing=0, min_rows=2, what="sample")
    return table[:, 0], to_si(table, 1, factor, text=text, path=path)


def read_ev5(path: str | os.PathLike[str]) -> CrashTest:
    """Read an NHTSA EV5 test: the header now, channel files when asked.

    Parameters
    ----------
    path : str or PathLike
        The test folder or its ``.EV5`` file.

    Returns
    -------
    CrashTest
        ``format="ev5"``. Channels listed without a file have ``file=None``
        and one warning each; a test object none of whose channels has a
        file is left out of the table (one warning, and
        ``metadata["channels_not_exported"]``). A load-cell barrier's total
        force is channel 0 (``BARRIER_FX``).

    Raises
    ------
    FormatError
        for a missing path, no header, or a malformed header (see
        :func:`parse_ev5`). Channel files are checked when loaded.

    Examples
    --------
    >>> test = read_ev5("../shared/data/nhtsa/v10146")   # doctest: +SKIP
    >>> test.channel(93).values[:3]                       # m/s^2  # doctest: +SKIP
    """
    header_path = locate_file(path, ".ev5", "*.EV5 header file",
                              expected="EV5 header file (*.EV5)")
    folder = header_path.parent
    header = parse_ev5(read_text(header_path), path=header_path)
    files = {q.name.lower(): q for q in folder.iterdir()}
    stem = header_path.stem
    warnings = list(header.warnings)
    found = {}
    for info in header.channels:
        hit = files.get(f"{stem}.{info.number:03d}".lower())
        found[info.number] = str(hit) if hit is not None and hit.is_file() else None
    # a test object none of whose channels has a file was left out of the
    # export (NHTSA folders often omit the barrier's load cells): one note
    # for the group instead of a "missing" channel each
    groups: dict[int | None, list[int]] = {}
    for info in header.channels:
        groups.setdefault(info.vehicle, []).append(info.number)
    omitted = {
        v: numbers for v, numbers in groups.items()
        if not any(found[n] for n in numbers) and any(found.values())
    }
    for v, numbers in omitted.items():
        who = "the barrier (vehicle 0)" if v == 0 else f"vehicle {v}"
        warnings.append(
            f"the header lists {len(numbers)} channels of {who}, {_span(numbers)}, and none "
            "has a file: left out of the channel table (not in this export)"
        )
    skip = {n for numbers in omitted.values() for n in numbers}
    channels = []
    for info in header.channels:
        if info.number in skip:
            continue
        if found[info.number] is None:
            warnings.append(
                f"channel {info.number} ({info.name}) is listed in the header but has no "
                f"file {stem}.{info.number:03d}"
            )
            channels.append(info)
        else:
            channels.append(replace(info, file=found[info.number]))
    lines = header.channel_lines

    def load(info: ChannelInfo) -> Channel:
        file = info.file
        assert file is not None
        known = ev5_unit(info.source_unit)
        if known is None:
            raise FormatError(
                f"channel {info.number}: unit {info.source_unit!r} (header {header_path.name}, "
                f"line {lines.get(info.number)}) is not a unit crashlpm knows",
                path=file,
            )
        t, y = parse_ev5_channel(read_text(file), path=file, factor=known[1])
        return Channel(info=info, time=t, values=y)

    metadata = dict(header.metadata)
    metadata["header_file"] = str(header_path)
    metadata["channels_not_exported"] = [
        {"vehicle": v, "channels": numbers} for v, numbers in omitted.items()
    ]
    test = CrashTest(
        source=str(path),
        format="ev5",
        test_id=header.test_id,
        title=header.title,
        test_type=header.test_type,
        closing_speed_mps=header.closing_speed_mps,
        vehicles=header.vehicles,
        channels=tuple(channels),
        metadata=metadata,
        warnings=tuple(warnings),
        _loader=load,
    )
    # a load-cell barrier's total force as one more channel (0, BARRIER_FX)
    return with_barrier_force(test)



def _span(numbers: list[int]) -> str:
    """``"107..634"`` for a contiguous run, else the first few numbers."""
    if len(numbers) == 1:
        return f"channel {numbers[0]}"
    if numbers == list(range(numbers[0], numbers[-1] + 1)):
        return f"channels {numbers[0]}..{numbers[-1]}"
    head = ", ".join(map(str, numbers[:5]))
    return f"channels {head}{', ...' if len(numbers) > 5 else ''}"
