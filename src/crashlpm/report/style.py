"""What every part of a report shares: one unit system, one palette, one
wording of the ASI classes, one rule for the prediction rows that are not
drawn as predictions.

Units: the fit file's own (its JSON keys): metres, seconds, metres per
second, newtons, kilograms; accelerations in g. An impact speed is given in
m/s, the km/h the user typed beside it in parentheses.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

from ..units import G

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

UNITS_LINE = (f"Units: SI, as in the fit file's keys: length m, time s, speed m/s (an "
              f"impact speed also in km/h, in parentheses), mass kg, force N, stiffness N/m, "
              f"damping N*s/m; acceleration in g (g = {G} m/s<sup>2</sup>).")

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
    """``"15.56 m/s (56 km/h)"``: the SI value first, the km/h beside it."""
    return f"{speed_mps:.4g} m/s ({speed_mps * 3.6:.4g} km/h)"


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


#: speeds in km/h in a text: one number, a comma list or a range ("64, 72 km/h",
#: "54.32-57.68 km/h")
_KMH = re.compile(r"(?<![\w.])(\d+(?:\.\d+)?(?:(?:, |-)\d+(?:\.\d+)?)*) km/h")


def si_text(text: str) -> str:
    """A warning of the prediction layer in the report's units: every speed in km/h
    becomes m/s with the km/h beside it (``"64, 72 km/h"`` -> ``"17.78, 20 m/s (64,
    72 km/h)"``); a km/h already beside an m/s value is left as it is."""
    def conv(m: re.Match) -> str:
        if m.string[:m.start()].endswith("m/s ("):
            return m.group(0)
        parts = re.split(r"(, |-)", m.group(1))
        si = "".join(f"{float(p) / 3.6:.4g}" if i % 2 == 0 else p for i, p in enumerate(parts))
        return f"{si} m/s ({m.group(1)} km/h)"

    return _KMH.sub(conv, str(text))
