"""Data-quality checks of the channels of ``fit``'s options, before any fit runs.

The checks live below the command line (:mod:`crashlpm.calibrate.data_checks`,
run by every fit: the API, ``crashlpm fit`` and a batch's), and a fit file's
``warnings`` carry what they found. :func:`check_fit_channels` runs them on
the command's options alone, for a tool that wants the warnings without a
fit; :func:`add_warnings` merges warnings into a fit file's.
"""

from __future__ import annotations

import sys

__all__ = ["check_fit_channels", "add_warnings"]


def check_fit_channels(args, *, stream=None) -> list[str]:
    """Warnings about the channels of a fit's options (printed on ``stream``, default
    stderr); raises InputError for a gap in the fit window. ``args`` are the ``fit``
    command's options; a test or channel that cannot be read gives no warning (the
    fit says what is wrong with it)."""
    from ..analysis import analyze_channel, channel_keys, pick_channel
    from ..calibrate.data_checks import check_channels
    from ..calibrate.request import DEFAULT_WINDOW, TestReading, per_test_values
    from ..errors import CrashLPMError
    from ..io import open_test

    paths = args.path if isinstance(args.path, (list, tuple)) else [args.path]
    n = len(paths)
    try:
        reading = TestReading(channel=args.channel, unit=args.unit, mass_kg=args.mass_kg,
                              speed_mps=None, filter=getattr(args, "filter", "auto") or "auto")
        readings = reading.per_test(n)
        speeds = per_test_values(getattr(args, "speed_kmh", None), n, "speed_kmh")
    except CrashLPMError:
        return []
    warnings: list[str] = []
    for path, one, v in zip(paths, readings, speeds):
        try:
            test = open_test(path, unit=one.unit, mass_kg=one.mass_kg, speed_kmh=v)
        except (CrashLPMError, ValueError, TypeError):
            return warnings
        for second, key in ((False, one.channel), (True, getattr(args, "channel2", None))):
            if second and key is None:
                continue
            try:
                keys = [None] if key is None else channel_keys(str(key))
                used = [(info, analyze_channel(test, info.number, filter=one.filter))
                        for info in (pick_channel(test, k) for k in keys)]
            except (CrashLPMError, ValueError):
                continue
            warnings += check_channels(test, used,
                                       window=getattr(args, "window", None) or DEFAULT_WINDOW)
    out = list(dict.fromkeys(warnings))
    for w in out:
        print(f"warning: {w}", file=stream or sys.stderr)
    return out


def add_warnings(data: dict, warnings: list[str]) -> dict:
    """``data`` with ``warnings`` extended by ``warnings`` (no duplicates)."""
    if warnings:
        data["warnings"] = list(dict.fromkeys(list(data.get("warnings") or []) + warnings))
    return data
