"""The average of several channels of a test (left and right sills, two
floor sensors), with the spread between them.

Averaging two structure accelerometers on either side of the vehicle
cancels most of the yaw and much of the local ringing; their difference
says how far one sensor alone can be trusted. :func:`average_channels`
puts the mean on the common span of the channels and returns a test that
holds it as one more channel, so the usual chain (bias, filter, metrics)
runs on it unchanged.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ChannelError, InputError
from ..units import G
from .test import Channel, ChannelInfo, CrashTest

__all__ = ["AveragedChannel", "average_channels", "spread"]


@dataclass(frozen=True, eq=False)
class AveragedChannel:
    """The mean of several channels.

    Attributes
    ----------
    test : CrashTest
        The test with the mean added as channel ``info.number``.
    info : ChannelInfo
        The mean's table row (``code`` ``"93+94"``).
    channels : tuple of ChannelInfo
        The channels averaged.
    spread : dict
        Of the raw signals (as the files hold them: before bias removal and
        filtering; ``"signals": "raw"`` says so): ``max_abs_diff_g``
        (largest difference of any channel from the mean, g),
        ``rms_diff_g`` (rms difference of the channels from the mean, g),
        ``rms_between_g`` (rms difference between the channels, every pair:
        for two channels the rms of ``a - b``, g) and ``t_span_s`` (the
        common span averaged over). :func:`spread` gives the same of the
        conditioned pulses.

    An average is no channel of the file: its ``info.number`` is one past the
    file's last channel (a key for the test's cache only); its name is its
    ``code``, ``"93+94"``, and the JSON of ``crashlpm metrics`` gives it no
    number (null).
    """

    test: CrashTest
    info: ChannelInfo
    channels: tuple[ChannelInfo, ...]
    spread: dict[str, Any]


def average_channels(test: CrashTest, keys) -> AveragedChannel:
    """Average channels of one quantity and unit on their common time span.

    Parameters
    ----------
    test : CrashTest
    keys : sequence of int or str
        At least two channels (numbers, codes or names; ``crashlpm`` spells
        them ``93+94``, or ``93,94`` in ``metrics``).

    Raises
    ------
    InputError
        for fewer than two channels, a channel given twice, channels of
        different quantities or units, or no common span.
    ChannelError
        for a channel that does not exist or has no file.
    """
    infos = [test.info(k) for k in keys]
    if len(infos) < 2:
        raise InputError(f"{test.source}: averaging needs at least two channels")
    numbers = [c.number for c in infos]
    if len(set(numbers)) != len(numbers):
        raise InputError(f"{test.source}: channel given twice in {','.join(map(str, keys))}")
    kinds = {(c.quantity, c.unit) for c in infos}
    if len(kinds) != 1:
        what = ", ".join(f"{c.number}: {c.quantity} in {c.unit}" for c in infos)
        raise InputError(f"{test.source}: cannot average channels of different kinds ({what})")
    chans = [test.channel(c.number) for c in infos]
    t0 = max(c.time[0] for c in chans)
    t1 = min(c.time[-1] for c in chans)
    if not t1 > t0:
        raise InputError(f"{test.source}: channels {numbers} share no time span")
    base = chans[0]
    keep = (base.time >= t0 - 1e-12) & (base.time <= t1 + 1e-12)
    t = base.time[keep]
    stack = np.vstack([np.interp(t, c.time, c.values) for c in chans])
    mean = stack.mean(axis=0)
    accel = infos[0].quantity == "acceleration"
    spread_raw = {"signals": "raw",
                  **spread(stack, unit="g" if accel else infos[0].unit,
                           scale=G if accel else 1.0),
                  "t_span_s": [float(t[0]), float(t[-1])]}
    number = max(c.number for c in test.channels) + 1
    code = "+".join(str(n) for n in numbers)
    first = infos[0]
    same = {f: getattr(first, f) for f in ("vehicle", "location", "axis", "sensor", "position")
            if all(getattr(c, f) == getattr(first, f) for c in infos)}
    if "location" not in same:  # FLLR and FLRR: the class still comes from a location
        same["location"] = first.location
    info = ChannelInfo(
        number=number,
        name=f"mean of channels {', '.join(map(str, numbers))}",
        quantity=first.quantity, unit=first.unit, source_unit=first.source_unit,
        code=code, cfc=first.cfc if all(c.cfc == first.cfc for c in infos) else None,
        file=f"{code} (average)", n_samples=int(t.size), dt_s=base.dt,
        status="average", **same,
    )
    if any(c.number == number for c in test.channels):  # pragma: no cover - max + 1
        raise ChannelError(f"{test.source}: no free channel number for the average")
    cache = dict(test._cache)
    cache[number] = Channel(info=info, time=t, values=mean)
    new = dataclasses.replace(test, channels=test.channels + (info,), _cache=cache)
    return AveragedChannel(test=new, info=info, channels=tuple(infos), spread=spread_raw)


def spread(stack, *, unit: str = "g", scale: float = G) -> dict[str, float]:
    """The spread between signals on one time base (rows of ``stack``, SI):
    ``max_abs_diff_<unit>`` (largest difference of any from their mean),
    ``rms_diff_<unit>`` (rms difference from the mean) and ``rms_between_<unit>``
    (rms of every pair's difference: for two, of ``a - b``), in ``unit`` (SI
    divided by ``scale``: g for accelerations)."""
    stack = np.asarray(stack, dtype=float)
    diff = stack - stack.mean(axis=0)
    n = stack.shape[0]
    pairs = [stack[i] - stack[j] for i in range(n) for j in range(i + 1, n)]
    return {f"max_abs_diff_{unit}": float(np.abs(diff).max() / scale),
            f"rms_diff_{unit}": float(np.sqrt(np.mean(diff ** 2)) / scale),
            f"rms_between_{unit}": float(np.sqrt(np.mean(np.square(pairs))) / scale)}
