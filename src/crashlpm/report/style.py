"""What every part of a report shares: one unit system, one palette, one
wording of the ASI classes, one rule for the prediction rows that are not
drawn as predictions.

Units: those of the command line, one per quantity: metres, seconds, newtons,
kilograms; accelerations in g; impact speeds and THIV in km/h (as typed and
as printed by ``crashlpm predict``), the velocities of a pulse (rebound,
delta-V, the velocity curves, crush rates) in m/s.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..units import G, mps_to_kmh

__all__ = ["OKABE_ITO", "PALETTE", "FIT_COLOURS", "SPEED_COLOURS", "UNITS_LINE",
           "asi_class_label", "speed_text", "excluded_reason", "EXCLUDED_LABEL", "si_text"]

#: the colour-blind-safe palette of Okabe and Ito (2008): black, orange, sky blue,
#: bluish green, yellow, blue, vermillion, reddish purple
OKABE_ITO = ("#000000", "#E69F00", "#56B4E9", "#009E73", "#F0E442", "#0072B2", "#D55E00",
             "#CC79A7")

#: the role of each colour, the same in every figure
PALETTE = {
    "test": "#000000",          # the measured pulse
    "test2": "#56B4E9",         # the second body's measured pulse
    "model": "#D55E00",         # the calibrated model at the test
    "model2": "#CC79A7",        # the model's second body
    "prediction": "#0072B2",    # the model at other speeds
    "calibration": "#009E73",   # the calibration speed (reference line)
    "range": "#56B4E9",         # the calibrated range (shaded)
    "line_end": "#E69F00",      # the end of a calibrated line (reference line)
    "unphysical": "#CC79A7",    # a prediction row left out of the curve
}

#: one colour per fit of a comparison report
FIT_COLOURS = ("#D55E00", "#0072B2", "#009E73", "#CC79A7", "#E69F00", "#56B4E9")

#: one colour per speed of the predicted pulses
SPEED_COLOURS = ("#0072B2", "#009E73", "#E69F00", "#CC79A7", "#56B4E9", "#D55E00", "#000000")

UNITS_LINE = (f"Units, as on the command line: impact speed and THIV km/h; length m, "
              f"time s, velocity (rebound, delta-V, crush rate) m/s, mass kg, force N, "
              f"stiffness N/m, damping N*s/m; acceleration in g "
              f"(g = {G} m/s<sup>2</sup>).")

#: legend entry and table mark of the rows left out of the prediction curves
EXCLUDED_LABEL = "unphysical: excluded from the curve"

_ASI = {"A": "A (ASI <= 1.0)", "B": "B (ASI <= 1.4)", "C": "C (ASI <= 1.9)",
        "none": "none (ASI > 1.9, above C)"}


def asi_class_label(code: str | None) -> str:
    """The EN 1317-2 class as table and plot both write it (``"none (ASI > 1.9,
    above C)"`` for the class :func:`crashlpm.metrics.asi_class` calls ``"none"``)."""
    if code is None:
        return "-"
    return _ASI.get(str(code), str(code))


def speed_text(speed_mps: float) -> str:
    """``"56 km/h"``: an impact speed (given in m/s, SI inside) as a person reads it."""
    return f"{mps_to_kmh(speed_mps):.4g} km/h"


def excluded_reason(row: Mapping[str, Any]) -> str:
    """Why a prediction row (``predict --json``'s) is not drawn as a prediction,
    or ``""``: the run diverged or went NaN, a line fell below zero and was
    clamped (``unphysical``), or it failed the plausibility rule
    (:func:`crashlpm.predict.guards.plausibility_warnings`)."""
    f = row.get("flags") or {}
    warns = [str(w) for w in row.get("warnings") or ()]
    out = []
    if f.get("nonfinite"):
        out.append("the run became NaN or infinite: no metrics")
    elif f.get("diverged"):
        out.append("the run diverged: no metrics")
    if f.get("unphysical"):
        out.append("a stiffness or damping line fell below zero and was clamped at zero")
    if f.get("implausible"):
        out += [w for w in warns if w.startswith("implausible:")] or ["implausible run"]
    return "; ".join(out)


def si_text(text: str) -> str:
    """A warning of the prediction layer as the report shows it: as it is (the
    report and the command line say speeds in km/h alike)."""
    return str(text)
