"""One channel of a crash test, from file to pulse metrics.

:func:`analyze_channel` is the chain that ``crashlpm metrics`` runs and that
calibration starts from: pick the channel, check it is an acceleration,
find the impact speed of its vehicle, condition the signal (bias, filter,
sign, contact) and compute the pulse metrics; for a head accelerometer also
HIC15/HIC36 of the resultant when the three axes are present.

The channel's class (:func:`crashlpm.signals.channel_class.classify_channel`)
gives its default filter (``filter="auto"``: SAE J211-1's class for that
kind of channel) and the metrics that mean something for it: a vehicle
structure channel gets every pulse metric, a chest its peak, 3 ms clip and
excursion relative to the vehicle, a head its peak, 3 ms clip and HIC. The
other metric keys stay in the JSON as null (see ``docs/metrics.md``).

Two vehicles front to front and the metrics of model runs (barrier force)
are in :mod:`crashlpm.analysis.runs`, re-exported here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..io.test import ChannelInfo, CrashTest, Vehicle
from ..metricspec import MK
from ..signals.channel_class import ChannelClass, classify_channel
from ..signals.conditioning import ConditionedPulse, condition, remove_bias
from ..signals.filters import apply_filter, filter_name, parse_filter
from ..units import kmh_to_mps, mps_to_kmh
from .runs import (
    PairMetrics,
    barrier_force,
    barrier_metrics,
    own_speed,
    pair_metrics,
    run_metrics,
)

__all__ = ["ChannelAnalysis", "analyze_channel", "impact_speed", "head_triplet", "pick_channel",
           "channel_class", "AUTO_FILTER",
           "own_speed", "PairMetrics", "pair_metrics", "run_metrics", "barrier_force",
           "barrier_metrics"]

#: ``filter`` value that takes the channel class's SAE J211-1 default
AUTO_FILTER = "auto"

#: default filter of a head channel for HIC (SAE J211-1: CFC 1000)
HEAD_FILTER = "cfc1000"


def impact_speed(test: CrashTest, info: ChannelInfo, speed_kmh: float | None = None, *,
                 option: str = "--speed-kmh") -> float:
    """Impact speed of the vehicle carrying ``info``, m/s.

    ``speed_kmh`` (from the user) wins over the file. Raises InputError when
    neither gives a positive speed; ``option`` is how the user gives the
    speed (``--speed-kmh``, or ``--speed2-kmh`` for a second vehicle), named
    in the messages.
    """
    if speed_kmh is not None:
        if not (math.isfinite(speed_kmh) and speed_kmh > 0):
            raise InputError(f"{option} must be a positive speed in km/h, got {speed_kmh:g}")
        return kmh_to_mps(speed_kmh)
    veh = test.vehicle_of(info)
    if veh is not None and veh.speed_mps and veh.speed_mps > 0:
        return float(veh.speed_mps)
    if len(test.vehicles) <= 1 and test.closing_speed_mps and test.closing_speed_mps > 0:
        return float(test.closing_speed_mps)
    who = f"vehicle {info.vehicle}" if info.vehicle is not None else "the test"
    raise InputError(
        f"{test.source}: {who} has no impact speed in the file; give it with {option}"
    )


def pick_channel(test: CrashTest, key: int | str | None) -> ChannelInfo:
    """The channel asked for, or the test's only acceleration channel."""
    if key is not None:
        return test.info(key)
    acc = [c for c in test.channels if c.quantity == "acceleration" and c.present]
    if len(acc) == 1:
        return acc[0]
    raise InputError(
        f"{test.source}: the test has {len(acc)} acceleration channels; choose one with "
        f"--channel (see 'crashlpm inspect {test.source}')"
    )


def head_triplet(test: CrashTest, info: ChannelInfo) -> tuple[ChannelInfo, ...] | None:
    """The x, y, z accelerometers of the head that ``info`` belongs to, or None.

    A channel counts as a head channel when its location code starts with
    ``HD`` (EV5 ``HDCG``) or its name says HEAD; its partners share vehicle,
    occupant position, location, sensor type and redundancy status.
    """
    if info.quantity != "acceleration":
        return None
    if not (info.location.upper().startswith("HD") or "HEAD" in info.name.upper()):
        return None

    def group(c: ChannelInfo):
        red = c.name.upper().rstrip().endswith(("XR", "YR", "ZR"))
        return (c.vehicle, c.position, c.location, c.sensor, red)

    key = group(info)
    axes: dict[str, ChannelInfo] = {}
    for c in test.channels:
        if c.quantity == "acceleration" and c.present and group(c) == key and c.axis:
            axes.setdefault(c.axis[0].upper(), c)
    if all(k in axes for k in "XYZ"):
        return axes["X"], axes["Y"], axes["Z"]
    return None


@dataclass(frozen=True, eq=False)
class ChannelAnalysis:
    """Metrics of one acceleration channel.

    Attributes
    ----------
    source : str
        Test path.
    test_id : str
    channel : ChannelInfo
    vehicle : Vehicle or None
    pulse : ConditionedPulse
        The conditioned signal (time from contact).
    metrics : object
        :class:`crashlpm.metrics.PulseMetrics`.
    head : object or None
        :class:`crashlpm.metrics.HeadMetrics` for a head channel.
    channel_class : ChannelClass or None
        What kind of channel it is, its default CFC and its metrics.
    extra : dict
        Metrics of the channel class beyond :class:`PulseMetrics`
        (``excursion_m``, ``excursion_time_s``, ``excursion_reference``).
    warnings : tuple of str
        Data-quality warnings about the channel(s) used.
    average : dict or None
        For an average of channels: the channels and their spread.
    """

    source: str
    test_id: str
    channel: ChannelInfo
    vehicle: Vehicle | None
    pulse: ConditionedPulse
    metrics: Any
    head: Any = None
    channel_class: ChannelClass | None = None
    extra: dict[str, Any] | None = None
    warnings: tuple[str, ...] = ()
    average: dict[str, Any] | None = None

    def metrics_dict(self) -> dict[str, Any]:
        """The metric keys of the spec plus the class's own; those that do
        not apply to the channel's class are None (null in JSON)."""
        d = self.metrics.to_dict()
        d.update(self.extra or {})
        cls = self.channel_class
        if cls is not None:
            keep = set(cls.metrics) | {"impact_speed_mps", "notes", "excursion_reference"}
            for key in d:
                if key not in keep:
                    d[key] = None
        return d

    def to_dict(self) -> dict[str, Any]:
        out = {
            "source": self.source,
            "test_id": self.test_id,
            "channel": self.channel.to_dict(),
            "mass_kg": None if self.vehicle is None else self.vehicle.mass_kg,
            "speed_kmh": mps_to_kmh(self.pulse.speed_mps),
            "conditioning": self.pulse.to_dict(),
            "metrics": self.metrics_dict(),
            "channel_class": None if self.channel_class is None else self.channel_class.to_dict(),
            "warnings": list(self.warnings),
        }
        if self.average is not None:
            out["average"] = self.average
        if self.head is not None:
            out["head"] = self.head.to_dict()
        return out


def channel_class(info: ChannelInfo) -> ChannelClass:
    """The class of a channel (its kind, default CFC and metrics)."""
    return classify_channel(quantity=info.quantity, location=info.location, sensor=info.sensor,
                            code=info.code, name=info.name, vehicle=info.vehicle,
                            position=info.position)


def analyze_channel(
    test: CrashTest,
    channel: int | str,
    *,
    filter: str | None = AUTO_FILTER,
    speed_kmh: float | None = None,
    contact: str | float = "file",
    sign: float | str = "auto",
    head_filter: str | None = HEAD_FILTER,
    reference: int | str | None = "auto",
    speed_option: str = "--speed-kmh",
) -> ChannelAnalysis:
    """Condition one acceleration channel and compute its pulse metrics.

    Parameters
    ----------
    test : CrashTest
    channel : int or str
        Channel number, code or name; several numbers (``"93+94"`` or
        ``"93,94"``) give their average, with the spread between them in
        ``average``.
    filter : str or None
        Filter for the pulse: ``"auto"`` (default: the SAE J211-1 class of
        the channel's kind, CFC 60 for vehicle structure, 180 for a chest,
        1000 for a head), ``cfc60``, ``cfc180``, ``fir``, ``none``.
    speed_kmh : float, optional
        Impact speed, km/h; default the file's speed of the channel's vehicle.
    contact : "file", "detect" or float
        Contact time (see :func:`crashlpm.signals.condition`).
    sign : "auto", 1 or -1
    head_filter : str or None
        Filter for HIC on a head triplet (CFC 1000 per SAE J211-1).
    reference : int, str, "auto" or None
        Vehicle channel for an occupant channel's excursion (its travel
        relative to the vehicle); ``"auto"`` takes the first vehicle
        structure x accelerometer of the same vehicle; None: no excursion.
    speed_option : str
        The option that gave ``speed_kmh``, named in its error messages.
    """
    from ..metrics import head_metrics, pulse_metrics

    keys = channel_keys(channel)
    if len(keys) > 1:
        return _analyze_average(test, keys, filter=filter, speed_kmh=speed_kmh,
                                contact=contact, sign=sign, reference=reference)
    info = test.info(channel)
    if not info.present or info.unreadable:
        test.channel(info.number)  # raises ChannelError: no data file, or unreadable
    if info.quantity != "acceleration":
        raise InputError(
            f"{test.source}: channel {info.number} ({info.name}) is not an acceleration "
            f"channel (quantity: {info.quantity}, unit {info.unit}); pulse metrics need "
            "an acceleration channel"
        )
    ch = _bridged(test, info)
    cls = channel_class(info)
    v0 = impact_speed(test, info, speed_kmh, option=speed_option)
    pulse = condition(
        ch.time, ch.values, speed_mps=v0, filter=_resolve_filter(filter, cls, ch),
        contact=contact, sign=sign,
        source={"path": test.source, "channel": info.number, "name": info.name},
    )
    kin = pulse.kinematics
    metrics = pulse_metrics(kin.t, kin.a, v0=v0)
    head = None
    trip = head_triplet(test, info)
    if trip is not None:
        spec = parse_filter(head_filter)
        chans = [test.channel(c.number) for c in trip]
        n = min(c.n for c in chans)
        t = chans[0].time[:n]
        # the same conditioning as the pulse: pre-trigger bias off, then the
        # filter (SAE J211-1 CFC 1000 for HIC), then the resultant
        comps = [
            apply_filter(remove_bias(t, c.values[:n])[0], dt=chans[0].dt, spec=spec)
            for c in chans
        ]
        keep = t >= pulse.contact.time_s
        head = head_metrics(t[keep], *(np.asarray(c)[keep] for c in comps))
        head = _Labelled(head, filter_name(spec), tuple(c.number for c in trip))
    return ChannelAnalysis(
        source=test.source,
        test_id=test.test_id,
        channel=info,
        vehicle=test.vehicle_of(info),
        pulse=pulse,
        metrics=metrics,
        head=head,
        channel_class=cls,
        extra=_class_extra(test, info, cls, pulse, reference=reference, filter=filter,
                           sign=sign),
        warnings=channel_warnings(test, info),
    )


def _analyze_average(test: CrashTest, keys, **options) -> ChannelAnalysis:
    """The chain on the mean of several channels; ``average`` holds the
    spread of the raw signals and each metric of each channel alone."""
    import dataclasses

    from ..io.combine import average_channels

    avg = average_channels(test, keys)
    res = analyze_channel(avg.test, avg.info.number, **options)
    parts = [analyze_channel(test, c.number, **options) for c in avg.channels]
    per = {}
    mean = res.metrics_dict()
    for key, value in mean.items():
        values = [p.metrics_dict().get(key) for p in parts]
        if isinstance(value, float) and all(isinstance(v, float) for v in values):
            per[key] = {"channels": values, "range": float(max(values) - min(values))}
    warnings = list(res.warnings) + [w for p in parts for w in p.warnings]
    average = {"channels": [c.number for c in avg.channels], "spread": avg.spread,
               "metrics": per}
    return dataclasses.replace(res, warnings=tuple(dict.fromkeys(warnings)), average=average)


def _bridged(test: CrashTest, info: ChannelInfo):
    """The channel's data, gaps (samples without value) bridged by straight
    lines (every fit refuses a gap inside its calibration window before it
    gets here: :mod:`crashlpm.calibrate.data_checks`), and
    cut where the file says its valid data end ("NO VALID DATA AFTER 64.6
    MS": the samples after it are not measurements)."""
    import dataclasses

    from ..io.quality import bridge_gaps, channel_quality

    ch = test.channel(info.number)  # the reader's own errors pass through unchanged
    try:
        ch = bridge_gaps(ch)
    except ValueError as exc:
        raise InputError(f"{test.source}: {exc}") from None
    until = channel_quality(test, info, load=False).valid_until_s
    if until is not None and ch.time[-1] > until:
        keep = ch.time <= until
        if int(keep.sum()) >= 16:
            ch = dataclasses.replace(ch, time=ch.time[keep], values=ch.values[keep])
    return ch


def channel_keys(channel: int | str | list | tuple) -> list:
    """``[93, 94]`` for ``"93+94"``, ``"93,94"`` or a list; ``[key]`` for one channel.

    ``+`` is the spelling of an average wherever a comma means something else
    (``fit``'s one channel per test: ``--channel 93+94,12``).
    """
    if isinstance(channel, (list, tuple)):
        return list(channel)
    if isinstance(channel, str) and ("," in channel or "+" in channel):
        if "," in channel and "+" in channel:
            raise InputError(f"--channel {channel!r}: expected N+N+... or N,N,... (channels "
                             "to average), not both")
        sep = "+" if "+" in channel else ","
        keys = [k.strip() for k in channel.split(sep)]
        if len(keys) < 2 or not all(keys):
            raise InputError(f"--channel {channel!r}: expected N{sep}N{sep}... (channels to "
                             "average)")
        return keys
    return [channel]


def channel_warnings(test: CrashTest, info: ChannelInfo) -> tuple[str, ...]:
    """Data-quality warnings about a channel (see :mod:`crashlpm.io.quality`)."""
    from ..io.quality import channel_quality

    q = channel_quality(test, info)
    # an unreadable channel is not warned about: using it fails with the reader's error
    return tuple(f"{test.source}: channel {info.number} ({info.name}): {w}"
                 for f, w in zip(q.flags, q.messages) if f != "unreadable")


def _resolve_filter(filter: str | None, cls: ChannelClass, ch) -> str | None:
    """The filter to apply: the class default for ``"auto"``, unless the lab
    filtered the channel already to a lower class than the default."""
    if filter != AUTO_FILTER:
        return filter
    if ch.info.cfc is not None and 0 < ch.info.cfc < cls.cfc:
        return f"cfc{ch.info.cfc}"
    return cls.filter


def _class_extra(test: CrashTest, info: ChannelInfo, cls: ChannelClass,
                 pulse: ConditionedPulse, *, reference, filter, sign) -> dict[str, Any]:
    """Metrics of an occupant channel beyond the pulse metrics: its excursion,
    the largest forward travel relative to the vehicle after contact (both
    integrated from contact at the same impact speed)."""
    if MK.excursion_m not in cls.metrics:
        return {}
    out: dict[str, Any] = {MK.excursion_m: None, MK.excursion_time_s: None,
                           "excursion_reference": None}
    ref = _reference_channel(test, info, reference)
    if ref is None:
        return out
    ch = _bridged(test, ref)
    ref_cls = channel_class(ref)
    try:
        base = condition(ch.time, ch.values, speed_mps=pulse.speed_mps,
                         filter=_resolve_filter(filter, ref_cls, ch),
                         contact=pulse.contact.time_s, sign=sign)
    except InputError:
        return out
    k, b = pulse.kinematics, base.kinematics
    n = min(k.t.size, b.t.size)
    if n < 2 or abs(k.t[1] - k.t[0] - (b.t[1] - b.t[0])) > 1e-9:
        rel = k.x - np.interp(k.t, b.t, b.x)
    else:
        rel = k.x[:n] - b.x[:n]
    i = int(np.argmax(rel))
    out.update(excursion_m=float(rel[i]), excursion_time_s=float(k.t[i]),
               excursion_reference=ref.number)
    return out


def _reference_channel(test: CrashTest, info: ChannelInfo, reference) -> ChannelInfo | None:
    if reference is None:
        return None
    if reference != "auto":
        return test.info(reference)
    from ..io.quality import channel_quality

    for c in test.channels:
        if (c.present and c.quantity == "acceleration" and c.vehicle == info.vehicle
                and c.axis[:1].upper() == "X" and channel_class(c).kind == "vehicle"
                and not channel_quality(test, c, load=False).flags):
            return c
    return None


@dataclass(frozen=True, eq=False)
class _Labelled:
    """Head metrics with the channels and filter they came from."""

    result: Any
    filter: str
    channels: tuple[int, ...]

    def __getattr__(self, name: str) -> Any:
        return getattr(self.result, name)

    def to_dict(self) -> dict[str, Any]:
        return {**self.result.to_dict(), "filter": self.filter, "channels": list(self.channels)}
