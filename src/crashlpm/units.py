"""Units: SI inside, conversions only at the boundary (``io`` and ``cli``).

Constants and converters are plain functions over floats and arrays. numpy
is imported only when an array is converted: the command line reads this
module while it builds its parsers, and its help imports no numerical library.
"""

from __future__ import annotations

import math

__all__ = [
    "G",
    "kmh_to_mps",
    "mps_to_kmh",
    "g_to_mps2",
    "mps2_to_g",
    "unit_factor",
    "si_unit",
]

#: standard gravity, m/s^2 (ISO 80000-3; SAE J211 and ISO 6487 use it)
G = 9.80665
#: km/h in one m/s: the one factor between what a person types or reads and SI
KMH_PER_MPS = 3.6


def kmh_to_mps(v):
    """Speed in km/h to m/s."""
    if isinstance(v, (int, float)):
        return float(v) / KMH_PER_MPS
    import numpy as np

    return np.asarray(v, dtype=float) / KMH_PER_MPS if np.ndim(v) else float(v) / KMH_PER_MPS


def mps_to_kmh(v):
    """Speed in m/s to km/h."""
    if isinstance(v, (int, float)):
        return float(v) * KMH_PER_MPS
    import numpy as np

    return np.asarray(v, dtype=float) * KMH_PER_MPS if np.ndim(v) else float(v) * KMH_PER_MPS


def g_to_mps2(a):
    """Acceleration in g to m/s^2."""
    if isinstance(a, (int, float)):
        return float(a) * G
    import numpy as np

    return np.asarray(a, dtype=float) * G if np.ndim(a) else float(a) * G


def mps2_to_g(a):
    """Acceleration in m/s^2 to g."""
    if isinstance(a, (int, float)):
        return float(a) / G
    import numpy as np

    return np.asarray(a, dtype=float) / G if np.ndim(a) else float(a) / G


# unit spelling (upper case, as written in EV5, ISO-MME and CSV headers)
#   -> (SI unit, factor to SI, physical quantity)
_UNITS: dict[str, tuple[str, float, str]] = {
    "G'S": ("m/s2", G, "acceleration"),
    "G": ("m/s2", G, "acceleration"),
    "GS": ("m/s2", G, "acceleration"),
    "M/S2": ("m/s2", 1.0, "acceleration"),
    "M/S**2": ("m/s2", 1.0, "acceleration"),
    "M/S^2": ("m/s2", 1.0, "acceleration"),
    "M/(S*S)": ("m/s2", 1.0, "acceleration"),
    "MPS2": ("m/s2", 1.0, "acceleration"),
    "NWT": ("N", 1.0, "force"),
    "N": ("N", 1.0, "force"),
    "KN": ("N", 1.0e3, "force"),
    "NWM": ("N*m", 1.0, "moment"),
    "NM": ("N*m", 1.0, "moment"),
    "N*M": ("N*m", 1.0, "moment"),
    "MM": ("m", 1.0e-3, "displacement"),
    "M": ("m", 1.0, "displacement"),
    "CM": ("m", 1.0e-2, "displacement"),
    "DPS": ("rad/s", math.pi / 180.0, "angular_velocity"),
    "DEG/S": ("rad/s", math.pi / 180.0, "angular_velocity"),
    "RAD/S": ("rad/s", 1.0, "angular_velocity"),
    "DEG": ("rad", math.pi / 180.0, "angle"),
    "RAD": ("rad", 1.0, "angle"),
    "VOL": ("V", 1.0, "voltage"),
    "V": ("V", 1.0, "voltage"),
    "M/S": ("m/s", 1.0, "velocity"),
    "KM/H": ("m/s", 1.0 / KMH_PER_MPS, "velocity"),
    "S": ("s", 1.0, "time"),
    "MS": ("s", 1.0e-3, "time"),
    "NONE": ("1", 1.0, "unknown"),
    "NO": ("1", 1.0, "unknown"),
    "": ("1", 1.0, "unknown"),
}


def _key(unit: str) -> str:
    return unit.strip().upper().replace(" ", "")


def unit_factor(unit: str) -> float:
    """Factor that turns a value in ``unit`` into SI.

    Raises
    ------
    KeyError
        for a unit crashlpm does not know (readers turn this into a
        :class:`~crashlpm.errors.FormatError` naming the file).
    """
    return _UNITS[_key(unit)][1]


def si_unit(unit: str) -> tuple[str, float, str]:
    """``(SI unit, factor, quantity)`` for a unit spelling, or raise KeyError."""
    return _UNITS[_key(unit)]

