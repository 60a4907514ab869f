"""Data-quality checks of the channels a fit uses, below every front door.

:func:`~crashlpm.calibrate.session.prepare_fit` calls :func:`check_channels`
for each channel it conditions, so that ``crashlpm.calibrate``, ``crashlpm
fit`` and a batch's fits check alike: every quality flag of a channel used
(questionable, truncated, spike, saturated, gaps; see
:mod:`crashlpm.io.quality`) becomes a warning of the fit, and a channel with
samples without value inside the calibration window is refused, since the
model would be fitted to values that were never measured. Gaps outside the
window are bridged by straight lines for conditioning, with a warning.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..errors import InputError
from ..spelling import spell

__all__ = ["check_channels", "gap_in_window"]


def check_channels(test, used: Sequence[tuple[Any, Any]], *, window) -> list[str]:
    """Warnings about the channels of a fit, each once.

    Parameters
    ----------
    test : CrashTest
    used : sequence of (ChannelInfo, ChannelAnalysis)
        Each channel conditioned for the fit and the analysis that gives its
        contact time and tm (an averaged channel's members share the
        average's analysis).
    window : str or (float, float)
        The calibration window (:func:`crashlpm.calibrate.objectives.resolve_window`).

    Raises
    ------
    InputError
        for samples without value inside the window, naming the test, the
        channel, the gap and the window.
    """
    from ..io.quality import channel_quality

    out: list[str] = []
    for info, analysis in used:
        q = channel_quality(test, info)
        if "unreadable" in q.flags:  # the conditioning has failed with the reader's error
            continue
        out += [f"{test.source}: channel {info.number} ({info.name}): {m}" for m in q.messages]
        gap = gap_in_window(q.gaps_s, analysis, window)
        if gap is not None:
            (a, b), (lo, hi) = gap
            raise InputError(
                f"{test.source}: channel {info.number} ({info.name}) has samples without value "
                f"at {a:.5g}..{b:.5g} s, inside the fit window {lo:.4g}..{hi:.4g} s; choose "
                f"another channel or a window ({spell('window')} START:END) that avoids the gap")
    return list(dict.fromkeys(out))


def gap_in_window(gaps_s, analysis, window):
    """``((start, end), (lo, hi))``: the first gap (file times, s) that meets the window
    ``lo..hi`` (file times: contact plus the window), or None."""
    from .objectives import resolve_window

    if not gaps_s:
        return None
    pulse = analysis.pulse
    lo, hi = resolve_window(window, t_end=float(pulse.t[-1]),
                            tm=analysis.metrics.time_of_max_crush_s)
    t0 = pulse.contact.time_s
    for a, b in gaps_s:
        if b >= t0 + lo and a <= t0 + hi:
            return (a, b), (t0 + lo, t0 + hi)
    return None
