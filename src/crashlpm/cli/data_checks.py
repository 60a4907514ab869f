"""Data-quality checks of the channels a ``fit`` uses, in one call.

``fit`` calls :func:`check_fit_channels` before calibrating: it warns on
stderr about every quality flag of the channels used (questionable,
truncated, spike, saturated, gaps; see :mod:`crashlpm.io.quality`), and
refuses (exit 2) a channel with samples without value inside the fit
window, where the model would be fitted to values that were never
measured. Gaps outside the window are bridged by straight lines for
conditioning, with a warning. The warnings go into the fit file's
``warnings`` (:func:`add_warnings`).
"""

from __future__ import annotations

import sys

__all__ = ["check_fit_channels", "add_warnings"]


def check_fit_channels(args, *, stream=None) -> list[str]:
    """Warnings about the channels of a fit; raises InputError for a gap in
    the fit window. ``args`` are the ``fit`` command's options."""
    from ..analysis import analyze_channel, channel_keys, pick_channel
    from ..calibrate.defaults import DEFAULT_WINDOW
    from ..calibrate.objectives import resolve_window
    from ..errors import CrashLPMError, InputError
    from ..io import open_test
    from ..io.quality import channel_quality

    if (getattr(args, "time_unit", None) or "s") != "s":
        raise InputError("fit: --time-unit ms does not reach the calibration; name the CSV's "
                         "time column time_ms (its header then gives the unit) and leave "
                         "--time-unit out")
    paths = args.path if isinstance(args.path, (list, tuple)) else [args.path]
    warnings: list[str] = []
    for i, path in enumerate(paths):
        try:
            test = open_test(path, unit=args.unit, mass_kg=_nth(args.mass_kg, i),
                             speed_kmh=_nth(args.speed_kmh, i))
        except (CrashLPMError, ValueError, TypeError):
            return warnings  # the fit itself says what is wrong with the input
        for option, key in (("--channel", args.channel),
                            ("--channel2", getattr(args, "channel2", None))):
            if key is None and option == "--channel2":
                continue
            try:
                if isinstance(key, (list, tuple)):  # one channel (or average) per test
                    key = key[i] if len(key) == len(paths) else None
                keys = [None] if key is None else channel_keys(str(key))
                if len(paths) > 1 and len(keys) == len(paths) and "+" not in str(key):
                    keys = [keys[i]]
                infos = [pick_channel(test, k) for k in keys]
            except (CrashLPMError, ValueError):
                continue
            for info in infos:
                warnings += _check(test, info, args, analyze_channel, resolve_window,
                                   DEFAULT_WINDOW, channel_quality)
    out = list(dict.fromkeys(warnings))
    for w in out:
        print(f"warning: {w}", file=stream or sys.stderr)
    return out


def _check(test, info, args, analyze_channel, resolve_window, default_window,
           channel_quality) -> list[str]:
    from ..errors import CrashLPMError, InputError

    q = channel_quality(test, info)
    if "unreadable" in q.flags:  # the fit fails with the reader's own error
        return []
    out = [f"{test.source}: channel {info.number} ({info.name}): {m}" for m in q.messages]
    if not q.gaps_s:
        return out
    try:
        res = analyze_channel(test, info.number, filter=args.filter)
        lo, hi = resolve_window(getattr(args, "window", None) or default_window,
                                t_end=float(res.pulse.t[-1]),
                                tm=res.metrics.time_of_max_crush_s)
        t0 = res.pulse.contact.time_s
    except (CrashLPMError, ValueError):
        lo, hi, t0 = 0.0, float("inf"), 0.0
    inside = [(a, b) for a, b in q.gaps_s if b >= t0 + lo and a <= t0 + hi]
    if inside:
        a, b = inside[0]
        raise InputError(
            f"{test.source}: channel {info.number} ({info.name}) has samples without value "
            f"at {a:.5g}..{b:.5g} s, inside the fit window {t0 + lo:.4g}..{t0 + hi:.4g} s; "
            "choose another channel or a window (--window START:END) that avoids the gap")
    return out


def add_warnings(data: dict, warnings: list[str]) -> dict:
    """``data`` with ``warnings`` extended by ``warnings`` (no duplicates)."""
    if warnings:
        data["warnings"] = list(dict.fromkeys(list(data.get("warnings") or []) + warnings))
    return data


def _nth(value, i: int):
    """The ``i``-th of a per-test list of values (or the value)."""
    if isinstance(value, (list, tuple)):
        return value[i] if i < len(value) else (value[0] if value else None)
    return value
