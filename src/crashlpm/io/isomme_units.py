"""Units of ISO-MME channel files (ISO/TS 13499 and NHTSA's ISO-MME downloads)."""

from __future__ import annotations

import numpy as np

from ..units import KMH_PER_MPS, si_unit

__all__ = ["iso_unit"]

#: ISO/TS 13499 unit spellings beyond :mod:`crashlpm.units` (and those NHTSA's ISO-MME
#: downloads use: ``um`` for chest deflection): spelling -> (SI unit, factor, quantity)
_ISO_UNITS: dict[str, tuple[str, float, str]] = {
    "UM": ("m", 1e-6, "displacement"), "MICROM": ("m", 1e-6, "displacement"),
    "\u039cM": ("m", 1e-6, "displacement"),  # µm and μm, upper-cased
    "KM": ("m", 1e3, "displacement"),
    "MM/S": ("m/s", 1e-3, "velocity"), "KMH": ("m/s", 1 / KMH_PER_MPS, "velocity"),
    "KPH": ("m/s", 1 / KMH_PER_MPS, "velocity"), "MPH": ("m/s", 0.44704, "velocity"),
    "G'S": ("m/s2", 9.80665, "acceleration"), "M/S/S": ("m/s2", 1.0, "acceleration"),
    "MM/S**2": ("m/s2", 1e-3, "acceleration"), "MM/S2": ("m/s2", 1e-3, "acceleration"),
    "KN*M": ("N*m", 1e3, "moment"), "KNM": ("N*m", 1e3, "moment"),
    "NMM": ("N*m", 1e-3, "moment"), "N*MM": ("N*m", 1e-3, "moment"), "NM": ("N*m", 1.0, "moment"),
    "DAN": ("N", 10.0, "force"), "MN": ("N", 1e6, "force"),
    "RAD/S**2": ("rad/s2", 1.0, "angular_acceleration"),
    "RAD/S2": ("rad/s2", 1.0, "angular_acceleration"),
    "DEG/S**2": ("rad/s2", np.pi / 180, "angular_acceleration"),
    "DEG/S2": ("rad/s2", np.pi / 180, "angular_acceleration"),
    "DEGREE": ("rad", np.pi / 180, "angle"), "GRAD": ("rad", np.pi / 180, "angle"),
    "DEGREE/S": ("rad/s", np.pi / 180, "angular_velocity"),
    "US": ("s", 1e-6, "time"), "SEC": ("s", 1.0, "time"),
    "KG": ("kg", 1.0, "mass"),
    "PA": ("Pa", 1.0, "pressure"), "KPA": ("Pa", 1e3, "pressure"),
    "BAR": ("Pa", 1e5, "pressure"), "MBAR": ("Pa", 1e2, "pressure"),
    "MV": ("V", 1e-3, "voltage"), "A": ("A", 1.0, "current"),
    "C": ("degC", 1.0, "temperature"), "DEGC": ("degC", 1.0, "temperature"),
    "\u00b0C": ("degC", 1.0, "temperature"), "%": ("1", 0.01, "ratio"),
    "1": ("1", 1.0, "unknown"), "-": ("1", 1.0, "unknown"),
}


def iso_unit(unit: str) -> tuple[str, float, str]:
    """``(SI unit, factor, quantity)`` of an ISO-MME unit spelling; KeyError if unknown."""
    text = unit.replace("\u00b2", "2").replace("\u00b3", "3")  # 'm/s²' as Windows tools write it
    try:
        return si_unit(text)
    except KeyError:
        key = text.strip().upper().replace(" ", "").replace("^", "**")
        if key in _ISO_UNITS:
            return _ISO_UNITS[key]
        raise
