"""The one in-memory model of a crash test, whatever file it came from.

Readers (EV5, CSV, ISO-MME, the embedded demo) all return a
:class:`CrashTest`: metadata, one :class:`Vehicle` per test object and a
channel table of :class:`ChannelInfo`. Channel data are loaded on demand
with :meth:`CrashTest.channel` and come back as a :class:`Channel` in SI
units (time in s, acceleration in m/s^2, force in N, displacement in m,
angles in rad).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ChannelError, FormatError
from ..units import G, kmh_to_mps, mps_to_kmh

__all__ = ["Vehicle", "ChannelInfo", "Channel", "CrashTest", "PLAUSIBLE_LIMITS",
           "check_plausible"]

#: largest magnitude a measured sample of each quantity can have, SI units.
#: Far beyond any crash test (an accelerometer for impact work reads up to
#: about 1e4 g, a barrier load cell 1e6 N): a sample past these is a corrupt
#: file or a wrong unit, and would otherwise flow into the metrics as
#: nonsense (1e300 m/s^2 gave a dynamic crush of 3.7e291 m). Voltages,
#: events and unknown quantities are not checked.
PLAUSIBLE_LIMITS: dict[str, tuple[float, str]] = {
    "acceleration": (1.0e5 * G, "1e5 g"),
    "force": (1.0e8, "1e8 N"),
    "moment": (1.0e7, "1e7 N*m"),
    "displacement": (1.0e3, "1000 m"),
    "velocity": (1.0e3, "1000 m/s"),
    "angular_velocity": (1.0e5, "1e5 rad/s"),
    "angle": (1.0e4, "1e4 rad"),
    "angular_acceleration": (1.0e8, "1e8 rad/s2"),
}


@dataclass(frozen=True)
class Vehicle:
    """One test object (vehicle 1, 2, ...; the barrier is not a vehicle).

    Attributes
    ----------
    number : int
        Test object number as in the file (1-based).
    mass_kg : float or None
        Test mass, kg.
    speed_mps : float or None
        Impact speed, m/s, positive forward.
    description : str
        Make, model, year or whatever the file gives.
    static_crush_m : tuple of float
        Static crush profile measured after the test (EV5 VEHICLE fields 48
        to 53, C1..C6), m; or the one value a user gave for a CSV or ISO-MME
        test. :attr:`max_static_crush_m` is the largest.
    """

    number: int
    mass_kg: float | None = None
    speed_mps: float | None = None
    description: str = ""
    static_crush_m: tuple[float, ...] = ()

    @property
    def max_static_crush_m(self) -> float | None:
        """Largest static crush of the profile, m (None when the file has none): the
        permanent crush of the front, a calibration target."""
        return max(self.static_crush_m) if self.static_crush_m else None

    def to_dict(self) -> dict[str, Any]:
        return {
            "number": self.number,
            "mass_kg": self.mass_kg,
            "speed_mps": self.speed_mps,
            "speed_kmh": None if self.speed_mps is None else mps_to_kmh(self.speed_mps),
            "description": self.description,
            "static_crush_m": list(self.static_crush_m),
            "max_static_crush_m": self.max_static_crush_m,
        }


@dataclass(frozen=True)
class ChannelInfo:
    """A row of a test's channel table (no data).

    Attributes
    ----------
    number : int
        The channel's number in its test (EV5 channel number, ISO-MME index,
        CSV 1-based signal column).
    name : str
        Description or column header (``"LEFT REAR SEAT CROSSMEMBER X"``).
    quantity : str
        ``"acceleration"``, ``"force"``, ``"moment"``, ``"displacement"``,
        ``"velocity"``, ``"angular_velocity"``, ``"angle"``, ``"voltage"``,
        ``"event"`` or ``"unknown"``.
    unit : str
        SI unit of the loaded values (``"m/s2"``, ``"N"``, ...).
    source_unit : str
        Unit as written in the file (``"G'S"``).
    vehicle : int or None
        Test object the sensor is on (0 = barrier).
    location : str
        Location code (EV5 ``FLLR``, ISO-MME fine location).
    axis : str
        Axis code (``XG``, ``XL``, ISO-MME ``X``).
    sensor : str
        Sensor type code (EV5 ``AC``, ``LC``, ...; ISO-MME physical dimension).
    position : str
        Occupant/seat position (``NA`` for structure).
    code : str
        Full channel code where the format has one (ISO-MME 16 characters).
    cfc : int or None
        Filter class already applied by the lab, where stated.
    file : str or None
        Path of the data file; None when the channel is listed but absent.
    n_samples : int or None
        Number of samples announced by the header, where stated.
    dt_s : float or None
        Sample interval announced by the header, s.
    status : str
        Data status where the file gives one (EV5 ``AM``/``NO``/``CF``).
    t_start_s, t_end_s : float or None
        Time of the first and last sample announced by the header, s.
    unreadable : str
        Why the channel cannot be read ('' when it can): an unknown unit,
        a malformed header. The rest of the test opens all the same.
    """

    number: int
    name: str
    quantity: str = "unknown"
    unit: str = "1"
    source_unit: str = ""
    vehicle: int | None = None
    location: str = ""
    axis: str = ""
    sensor: str = ""
    position: str = ""
    code: str = ""
    cfc: int | None = None
    file: str | None = None
    n_samples: int | None = None
    dt_s: float | None = None
    status: str = ""
    t_start_s: float | None = None
    t_end_s: float | None = None
    unreadable: str = ""

    @property
    def present(self) -> bool:
        """Whether the channel has a data file."""
        return self.file is not None

    def to_dict(self) -> dict[str, Any]:
        return {
            "number": self.number,
            "name": self.name,
            "quantity": self.quantity,
            "unit": self.unit,
            "source_unit": self.source_unit,
            "vehicle": self.vehicle,
            "location": self.location,
            "axis": self.axis,
            "sensor": self.sensor,
            "position": self.position,
            "code": self.code,
            "cfc": self.cfc,
            "file": self.file,
            "present": self.present,
            "n_samples": self.n_samples,
            "dt_s": self.dt_s,
            "status": self.status,
            "t_start_s": self.t_start_s,
            "t_end_s": self.t_end_s,
            "unreadable": self.unreadable or None,
        }


@dataclass(frozen=True, eq=False)
class Channel:
    """One channel's data in SI units.

    Attributes
    ----------
    info : ChannelInfo
        The channel's table row.
    time : ndarray, shape (n,)
        Sample times, s, strictly increasing and finite.
    values : ndarray, shape (n,)
        Samples in ``info.unit``, finite.
    """

    info: ChannelInfo
    time: np.ndarray
    values: np.ndarray

    def __post_init__(self) -> None:
        t = np.ascontiguousarray(self.time, dtype=float)
        y = np.ascontiguousarray(self.values, dtype=float)
        t.setflags(write=False)
        y.setflags(write=False)
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "values", y)

    @property
    def n(self) -> int:
        return int(self.time.size)

    @property
    def dt(self) -> float:
        """Median sample interval, s."""
        return float(np.median(np.diff(self.time))) if self.n > 1 else float("nan")

    @property
    def fs(self) -> float:
        """Sample rate, Hz."""
        return 1.0 / self.dt

    @property
    def number(self) -> int:
        return self.info.number

    @property
    def name(self) -> str:
        return self.info.name

    @property
    def unit(self) -> str:
        return self.info.unit

    def to_dict(self) -> dict[str, Any]:
        return {
            "info": self.info.to_dict(),
            "t_s": self.time.tolist(),
            "values": self.values.tolist(),
        }


Loader = Callable[[ChannelInfo], Channel]


def check_plausible(ch: Channel, *, source: str = "") -> Channel:
    """``ch`` unchanged if every sample is physically possible (:data:`PLAUSIBLE_LIMITS`).

    Raises
    ------
    FormatError
        naming the file, the channel and the first offending sample (index
        and time).
    """
    info = ch.info
    limit = PLAUSIBLE_LIMITS.get(info.quantity)
    if limit is None or ch.values.size == 0:
        return ch
    bound, text = limit
    bad = np.abs(ch.values) > bound
    if not bad.any():
        return ch
    i = int(np.argmax(bad))
    value = float(ch.values[i])
    shown = f"{value:.4g} {info.unit}"
    if info.quantity == "acceleration":
        shown += f" ({value / G:.4g} g)"
    raise FormatError(
        f"channel {info.number} ({info.name}): sample {i} (t = {float(ch.time[i]):.6g} s) "
        f"is {shown}, beyond the {text} that any measured {info.quantity.replace('_', ' ')} "
        "stays within: the file is corrupt or its unit is wrong",
        path=info.file or source or None,
    )


@dataclass(frozen=True, eq=False)
class CrashTest:
    """A crash test: metadata, vehicles and a channel table.

    Attributes
    ----------
    source : str
        Path of the folder or file it was read from (``"embedded:demo"`` for
        the shipped synthetic test).
    format : str
        ``"ev5"``, ``"csv"``, ``"iso-mme"`` or ``"embedded"``.
    test_id : str
        Test number or name.
    title : str
        Test title.
    test_type : str
        ``"VTB"`` vehicle to barrier, ``"VTV"`` vehicle to vehicle, ...
    closing_speed_mps : float or None
        Closing speed, m/s.
    vehicles : tuple of Vehicle
    channels : tuple of ChannelInfo
        The channel table, in file order, including listed channels that have
        no file (``info.present`` is False for those).
    metadata : dict
        Further fields by name (date, lab, barrier, ...), JSON-serialisable.
    warnings : tuple of str
        What the reader noticed and tolerated (missing channel files, ...).
    """

    source: str
    format: str
    test_id: str = ""
    title: str = ""
    test_type: str = ""
    closing_speed_mps: float | None = None
    vehicles: tuple[Vehicle, ...] = ()
    channels: tuple[ChannelInfo, ...] = ()
    metadata: dict[str, Any] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    _loader: Loader | None = field(default=None, repr=False, compare=False)
    _cache: dict[int, Channel] = field(default_factory=dict, repr=False, compare=False)

    # -- channel table -------------------------------------------------------
    @property
    def missing_channels(self) -> tuple[ChannelInfo, ...]:
        """Channels listed in the header that have no data file."""
        return tuple(c for c in self.channels if not c.present)

    def __iter__(self) -> Iterator[ChannelInfo]:
        return iter(self.channels)

    def info(self, key: int | str) -> ChannelInfo:
        """The table row of a channel.

        Parameters
        ----------
        key : int or str
            Channel number, or a string: a number (``"93"``), the channel
            code or the channel name (case-insensitive, exact).

        Raises
        ------
        ChannelError
            if no channel matches, naming the test and what exists.
        """
        if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
            for c in self.channels:
                if c.number == int(key):
                    return c
        else:
            text = str(key).strip()
            if text.lstrip("+").isdigit():
                return self.info(int(text))
            low = text.casefold()
            hits = [c for c in self.channels if low in (c.code.casefold(), c.name.casefold())]
            if len(hits) == 1:
                return hits[0]
            if len(hits) > 1:
                raise ChannelError(
                    f"{self.source}: channel {text!r} is ambiguous: numbers "
                    + ", ".join(str(c.number) for c in hits)
                )
        numbers = [c.number for c in self.channels]
        span = f"{min(numbers)}..{max(numbers)}" if numbers else "none"
        if self.format == "csv" and numbers:  # a CSV's channels are its named columns
            span = ", ".join(f"{c.number} {c.name!r}" for c in self.channels)
            span = f"signal columns {span}"
        raise ChannelError(
            f"{self.source}: no channel {key!r} (channels: {span}; "
            f"run 'crashlpm inspect {self.source}' for the table)"
        )

    def channel(self, key: int | str) -> Channel:
        """Load one channel's data, in SI units (cached).

        Raises
        ------
        ChannelError
            if the channel does not exist or is listed without a data file.
        FormatError
            if its file is malformed.
        """
        info = self.info(key)
        if not info.present:
            raise ChannelError(
                f"{self.source}: channel {info.number} ({info.name}) is listed "
                "in the header but has no data file"
            )
        if info.unreadable and self._loader is None:
            raise ChannelError(
                f"{self.source}: channel {info.number} ({info.name}) cannot be read: "
                f"{info.unreadable}"
            )
        hit = self._cache.get(info.number)
        if hit is not None:
            return hit
        if self._loader is None:
            raise ChannelError(f"{self.source}: channel {info.number} has no loader")
        ch = check_plausible(self._loader(info), source=self.source)
        self._cache[info.number] = ch
        return ch

    # -- vehicles ------------------------------------------------------------
    def vehicle(self, number: int = 1) -> Vehicle:
        """Test object ``number`` (1-based)."""
        for v in self.vehicles:
            if v.number == number:
                return v
        raise ChannelError(f"{self.source}: no vehicle {number} in the test")

    def with_vehicle(self, number: int = 1, *, mass_kg: float | None = None,
                     speed_kmh: float | None = None,
                     static_crush_m: float | None = None) -> CrashTest:
        """A copy with vehicle ``number``'s mass (kg), impact speed (km/h) and/or
        static crush (m, replacing the profile by one value) replaced; the
        vehicle is added if the test has none.

        Raises
        ------
        InputError
            for a mass that is not positive and finite, a speed that is not
            finite or a static crush that is not finite and >= 0.
        """
        import dataclasses
        import math

        from ..errors import InputError

        if mass_kg is not None and not (math.isfinite(mass_kg) and mass_kg > 0):
            raise InputError(f"{self.source}: mass must be positive and finite, got {mass_kg!r} kg")
        if speed_kmh is not None and not math.isfinite(speed_kmh):
            raise InputError(f"{self.source}: speed must be finite, got {speed_kmh!r} km/h")
        if static_crush_m is not None and not (
                isinstance(static_crush_m, (int, float)) and not isinstance(static_crush_m, bool)
                and math.isfinite(static_crush_m) and static_crush_m >= 0):
            raise InputError(f"{self.source}: static crush must be a finite number of m >= 0, "
                             f"got {static_crush_m!r}")
        old = next((v for v in self.vehicles if v.number == number), Vehicle(number=number))
        new = dataclasses.replace(
            old,
            mass_kg=old.mass_kg if mass_kg is None else float(mass_kg),
            speed_mps=old.speed_mps if speed_kmh is None else kmh_to_mps(speed_kmh),
            static_crush_m=(old.static_crush_m if static_crush_m is None
                            else (float(static_crush_m),)),
        )
        vehicles = tuple(new if v.number == number else v for v in self.vehicles)
        if new not in vehicles:
            vehicles = tuple(sorted(vehicles + (new,), key=lambda v: v.number))
        return dataclasses.replace(self, vehicles=vehicles, _cache=self._cache)

    def vehicle_of(self, info: ChannelInfo) -> Vehicle | None:
        """The vehicle a channel is mounted on, if any."""
        if info.vehicle is None:
            return self.vehicles[0] if len(self.vehicles) == 1 else None
        for v in self.vehicles:
            if v.number == info.vehicle:
                return v
        return None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no channel data)."""
        return {
            "source": self.source,
            "format": self.format,
            "test_id": self.test_id,
            "title": self.title,
            "test_type": self.test_type,
            "closing_speed_mps": self.closing_speed_mps,
            "closing_speed_kmh": None
            if self.closing_speed_mps is None
            else mps_to_kmh(self.closing_speed_mps),
            "vehicles": [v.to_dict() for v in self.vehicles],
            "channels": [c.to_dict() for c in self.channels],
            "missing_channels": [c.number for c in self.missing_channels],
            "metadata": self.metadata,
            "warnings": list(self.warnings),
        }
