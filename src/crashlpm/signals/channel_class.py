"""Channel classes: what a channel measures, its default CFC, which metrics apply.

SAE J211-1 recommends a channel frequency class for each kind of
measurement (the table of typical applications in SAE J211-1, Rev. MAR95
and later; the same classes in ISO 6487:2015, Annex A). crashlpm uses it
to choose a channel's default filter from its location code and sensor
type:

========================================================  =========
measurement                                               CFC
========================================================  =========
vehicle structure acceleration, total vehicle comparison   60
  (crash pulse, collision simulation input, sled)
vehicle structure acceleration, integration (v, x)         180
vehicle structure acceleration, component analysis         600
barrier face force, seat belt load                         60
steering column load                                       600
head acceleration                                          1000
neck force / neck moment                                   1000 / 600
thorax: spine acceleration                                 180
thorax: rib and sternum acceleration                       1000
thorax deflection                                          600
lumbar force and moment                                    1000
pelvis acceleration, force, moment                         1000
femur, knee, tibia, ankle: force, moment, displacement     600
========================================================  =========

A vehicle structure channel gets CFC 60 by default, the class for the
crash pulse compared between vehicles: the pulse metrics (ASI, OLC, THIV,
3 ms clip) are defined on it, and the integrated crush moves by less than
a millimetre between CFC 60 and CFC 180 (test 10146, channel 93:
0.7505 m at CFC 60, 0.7507 m at CFC 180). Give ``cfc180`` to follow the
integration row to the letter.

Only names and codes are looked at here (this layer knows no file
format): NHTSA location codes (``HDCG``, ``CHST``, ``FLLR``, ...) and
sensor types (``AC``, ``LC``, ``DS``), or the main location of an ISO-MME
channel code (``HEAD``, ``CHST``, ``VEHC``, ...).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..metricspec import keys_for_kind

__all__ = ["ChannelClass", "classify_channel", "KINDS", "METRICS_BY_KIND"]

#: pulse-metric keys that apply to each kind (the others are null in JSON), as
#: crashlpm.metricspec declares them
METRICS_BY_KIND: dict[str, tuple[str, ...]] = {
    kind: keys_for_kind(kind)
    for kind in ("vehicle", "component", "head", "chest", "pelvis", "occupant", "unknown")}
KINDS = tuple(METRICS_BY_KIND)


@dataclass(frozen=True)
class ChannelClass:
    """What kind of channel a channel is, and its SAE J211-1 default filter.

    Attributes
    ----------
    kind : str
        ``"vehicle"`` (structure acceleration: the crash pulse),
        ``"component"`` (engine and other parts that move against the
        body), ``"head"``, ``"chest"`` (spine / thorax acceleration),
        ``"pelvis"``, ``"occupant"`` (other dummy accelerations: feet,
        tibiae, ribs), or ``"unknown"``; force, moment and displacement
        channels get ``"force"``, ``"moment"``, ``"deflection"``.
    measurement : str
        The row of the SAE J211-1 table the CFC comes from.
    cfc : int
        Default channel frequency class.
    basis : str
        What the class was decided from (``"NHTSA location CHST"``, ...).
    """

    kind: str
    measurement: str
    cfc: int
    basis: str

    @property
    def metrics(self) -> tuple[str, ...]:
        """Pulse-metric keys that mean something for this kind of channel."""
        return METRICS_BY_KIND.get(self.kind, ())

    @property
    def filter(self) -> str:
        """Default filter name (``"cfc180"``)."""
        return f"cfc{self.cfc}"

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "measurement": self.measurement, "cfc": self.cfc,
                "filter": self.filter, "basis": self.basis, "metrics": list(self.metrics)}


# NHTSA location codes (EV5 INSTRUMENTATION field 5), by prefix
_NHTSA_ACCEL: tuple[tuple[str, str, str, int], ...] = (
    # prefix, kind, J211-1 measurement, CFC
    ("HD", "head", "head acceleration", 1000),
    ("CHST", "chest", "thorax: spine acceleration", 180),
    ("SPN", "chest", "thorax: spine acceleration", 180),
    ("TH", "chest", "thorax: spine acceleration", 180),
    ("CH", "occupant", "thorax: rib and sternum acceleration", 1000),
    ("STRN", "occupant", "thorax: rib and sternum acceleration", 1000),
    ("RIB", "occupant", "thorax: rib and sternum acceleration", 1000),
    ("PV", "pelvis", "pelvis acceleration", 1000),
    ("FT", "occupant", "femur, knee, tibia, ankle", 600),
    ("FOT", "occupant", "femur, knee, tibia, ankle", 600),
    ("TB", "occupant", "femur, knee, tibia, ankle", 600),
    ("TIB", "occupant", "femur, knee, tibia, ankle", 600),
    ("FM", "occupant", "femur, knee, tibia, ankle", 600),
    ("KNE", "occupant", "femur, knee, tibia, ankle", 600),
    ("ENGN", "component", "vehicle structure acceleration, component analysis", 600),
    ("TRNS", "component", "vehicle structure acceleration, component analysis", 600),
    ("STCL", "component", "vehicle structure acceleration, component analysis", 600),
    ("STWH", "component", "vehicle structure acceleration, component analysis", 600),
    ("BRAK", "component", "vehicle structure acceleration, component analysis", 600),
    ("FL", "vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
    ("DS", "vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
    ("VECG", "vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
    ("SILL", "vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
    ("SEAT", "vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
    ("CRSM", "vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
    ("FRRL", "vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
    ("PILR", "vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
)
# ISO-MME main locations (characters 3-6 of the channel code)
_ISO_ACCEL: dict[str, tuple[str, str, int]] = {
    "HEAD": ("head", "head acceleration", 1000),
    "CHST": ("chest", "thorax: spine acceleration", 180),
    "THSP": ("chest", "thorax: spine acceleration", 180),
    "SPIN": ("chest", "thorax: spine acceleration", 180),
    "RIBS": ("occupant", "thorax: rib and sternum acceleration", 1000),
    "STRN": ("occupant", "thorax: rib and sternum acceleration", 1000),
    "PELV": ("pelvis", "pelvis acceleration", 1000),
    "FEMR": ("occupant", "femur, knee, tibia, ankle", 600),
    "TIBI": ("occupant", "femur, knee, tibia, ankle", 600),
    "FOOT": ("occupant", "femur, knee, tibia, ankle", 600),
    "ANKL": ("occupant", "femur, knee, tibia, ankle", 600),
    "KNEE": ("occupant", "femur, knee, tibia, ankle", 600),
    "VEHC": ("vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
    "SILL": ("vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
    "BPIL": ("vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
    "FLOR": ("vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
    "SEAT": ("vehicle", "vehicle structure acceleration, total vehicle comparison", 60),
    "ENGN": ("component", "vehicle structure acceleration, component analysis", 600),
    "ENGI": ("component", "vehicle structure acceleration, component analysis", 600),
    "STCO": ("component", "vehicle structure acceleration, component analysis", 600),
    "SLED": ("vehicle", "sled acceleration", 60),
}
_OTHER = {
    "force": ("force", "force (femur, tibia, belt, barrier: see the table)", 600),
    "moment": ("moment", "moment", 600),
    "displacement": ("deflection", "deflection", 600),
}
_ISO_FORCE = {"HEAD": 1000, "NECK": 1000, "LUSP": 1000, "PELV": 1000, "BARR": 60, "SEBE": 60,
              "BELT": 60, "STCO": 600}
_NHTSA_FORCE = (("NEK", 1000, 600), ("SPNL", 1000, 1000), ("PVA", 1000, 1000),
                ("SHBT", 60, 60), ("LPB", 60, 60), ("LC", 60, 60), ("STCL", 600, 600))


def classify_channel(*, quantity: str, location: str = "", sensor: str = "", code: str = "",
                     name: str = "", vehicle: int | None = None,
                     position: str = "") -> ChannelClass:
    """The class of a channel from its table row.

    Parameters
    ----------
    quantity : str
        ``"acceleration"``, ``"force"``, ``"moment"``, ``"displacement"``, ...
    location : str
        NHTSA location code (``CHST``) or ISO-MME fine location.
    sensor : str
        NHTSA sensor type (``AC``, ``LC``) or ISO-MME physical dimension.
    code : str
        16-character ISO-MME channel code, if any (its characters 3-6 are
        the main location: ``HEAD``, ``CHST``, ``VEHC``, ...).
    name : str
        Description, looked at when the codes say nothing (``"... HEAD X"``).
    vehicle : int, optional
        Test object (0: the barrier).
    position : str
        Occupant position (NHTSA ``01`` driver; ``NA`` structure).

    Examples
    --------
    >>> classify_channel(quantity="acceleration", location="CHST").cfc
    180
    >>> classify_channel(quantity="acceleration", code="10VEHC0000ACXP").kind
    'vehicle'
    """
    loc = (location or "").strip().upper()
    iso = code.strip().upper()[2:6] if len(code.strip()) == 16 else ""
    if quantity == "acceleration":
        if iso and iso in _ISO_ACCEL:
            kind, what, cfc = _ISO_ACCEL[iso]
            return ChannelClass(kind, what, cfc, f"ISO-MME main location {iso}")
        for prefix, kind, what, cfc in _NHTSA_ACCEL:
            if loc.startswith(prefix):
                return ChannelClass(kind, what, cfc, f"NHTSA location {loc}")
        text = name.upper()
        for word, kind, what, cfc in (
                ("HEAD", "head", "head acceleration", 1000),
                ("CHEST", "chest", "thorax: spine acceleration", 180),
                ("PELVIS", "pelvis", "pelvis acceleration", 1000),
                ("ENGINE", "component", "vehicle structure acceleration, component analysis",
                 600)):
            if word in text:
                return ChannelClass(kind, what, cfc, f"name {name!r}")
        dummy = position.strip().upper() not in ("", "NA", "0", "00")
        if dummy:
            return ChannelClass("occupant", "dummy acceleration (not in the table)", 1000,
                                f"occupant position {position}")
        return ChannelClass(
            "unknown", "vehicle structure acceleration, total vehicle comparison", 60,
            "no known location code: taken as vehicle structure")
    if quantity in ("force", "moment"):
        is_moment = quantity == "moment"
        if vehicle == 0 or iso == "BARR":
            return ChannelClass("force", "barrier face force", 60,
                                "barrier channel" if vehicle == 0 else "ISO-MME BARR")
        if iso in _ISO_FORCE:
            cfc = 600 if (iso == "NECK" and is_moment) else _ISO_FORCE[iso]
            return ChannelClass(quantity, f"{iso.lower()} {quantity}", cfc,
                                f"ISO-MME main location {iso}")
        for prefix, f_cfc, m_cfc in _NHTSA_FORCE:
            if loc.startswith(prefix):
                return ChannelClass(quantity, f"{loc} {quantity}", m_cfc if is_moment else f_cfc,
                                    f"NHTSA location {loc}")
        return ChannelClass(quantity, "femur, knee, tibia, ankle", 600,
                            f"location {loc or iso or '?'}: default for dummy loads")
    if quantity in _OTHER:
        kind, what, cfc = _OTHER[quantity]
        return ChannelClass(kind, what, cfc, f"{quantity} channel")
    return ChannelClass(quantity or "unknown", "not in the table", 60, f"{quantity} channel")
