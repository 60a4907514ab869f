"""The sweep table (Munyazikwiye et al. 2018, Table 2: speed, Cm, tm, ASI, rebound, peak) and its CSV.

Light: no models are imported, so the command line can use
:func:`parse_list` while it builds its parser.
"""

from __future__ import annotations

import csv
import io
import math
from typing import Any

from ..families import FAMILIES
from ..metricspec import METRIC_KEYS, METRICS, MK, SWEEP_KEYS, heading

__all__ = ["TABLE_COLUMNS", "CSV_COLUMNS", "BAND_COLUMNS", "parse_list", "table_rows", "csv_text", "row_marks",
           "table_legend"]

#: (row key, heading) of the terminal table, in Munyazikwiye et al. 2018, Table 2's quantities
TABLE_COLUMNS = (
    ("speed_kmh", "speed (km/h)"),
    ("mass_kg", "mass (kg)"),
    *((k, heading(k)) for k in SWEEP_KEYS[:3]),
    (MK.asi_class, "class"),
    *((k, heading(k)) for k in SWEEP_KEYS[3:]),
)

#: metrics whose band (low-high over the fit's ensemble) the table and the CSV show
BAND_COLUMNS = tuple((k, f"{METRICS[k].symbol} band" + (f" ({METRICS[k].unit})"
                                                         if METRICS[k].unit != "-" else ""), d)
                     for k, d in ((MK.max_crush_m, 4), (MK.time_of_max_crush_s, 4), (MK.asi, 3)))

_METRICS = METRIC_KEYS
_FLAGS = ("diverged", "nonfinite", "unphysical", "outside_range", "extrapolated",
          "implausible")

#: columns of the CSV file (``mass2_kg``/``speed2_kmh`` only for two-body models)
CSV_COLUMNS = ("speed_kmh", "mass_kg", "mass2_kg", "speed2_kmh", *_METRICS, MK.restitution,
               MK.asi_class, "model_crush_m", "model_crush_time_s", "calibration_point", *_FLAGS,
               "extrapolated_ends", "envelope", "warnings")


def parse_list(text: str, *, name: str) -> list[float]:
    """Numbers from ``"40,48,56"`` (commas, optional spaces), each finite and > 0.

    Raises
    ------
    ValueError
        naming ``name`` and the offending item (argparse turns it into a
        usage error when wrapped in ``ArgumentTypeError``).
    """
    items = [s.strip() for s in str(text).split(",")]
    if not items or all(not s for s in items):
        raise ValueError(f"{name}: expected numbers separated by commas, got {text!r}")
    out = []
    for s in items:
        if not s:
            raise ValueError(f"{name}: empty item in {text!r} (expected e.g. 40,48,56)")
        try:
            v = float(s)
        except ValueError:
            raise ValueError(f"{name}: {s!r} is not a number (expected e.g. 40,48,56)") from None
        if not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name}: every value must be positive and finite, got {s!r}")
        out.append(v)
    return out


def row_marks(row) -> str:
    """Short marks of a row: ``cal`` calibration point, ``ext`` beyond a line end
    (``ext:crush``: beyond the tested crush), ``out`` outside the calibrated range, ``clamp``, ``implausible``, ``DIVERGED``,
    ``NaN``."""
    f = row.flags
    marks = []
    if row.calibration_point:
        marks.append("cal")
    if f.get("outside_range") and not row.calibration_point:
        marks.append("out")
    if f.get("extrapolated"):
        marks.append("ext:" + "+".join(row.extrapolated))
    if f.get("unphysical"):
        marks.append("clamp")
    if f.get("implausible"):
        marks.append("implausible")
    if f.get("nonfinite"):
        marks.append("NaN")
    elif f.get("diverged"):
        marks.append("DIVERGED")
    return " ".join(marks)


def table_legend(prediction) -> list[str]:
    """Lines that explain every code of the table's notes column that occurs in it."""
    lo, hi = prediction.calibrated_range["speed_kmh"]
    mlo, mhi = prediction.calibrated_range["mass_kg"]
    seen: dict[str, str] = {}
    for r in prediction.rows:
        for mark in row_marks(r).split():
            if mark.startswith("ext:"):
                for name in mark[4:].split("+"):
                    seen.setdefault(f"ext:{name}", _ext_meaning(prediction, name))
            else:
                seen.setdefault(mark, "")
    text = {
        "cal": "a calibration test's speed and mass",
        "out": f"outside the calibrated range ({lo:.4g}-{hi:.4g} km/h, "
               f"{mlo:.4g}-{mhi:.4g} kg)",
        "clamp": "a stiffness or damping line fell below zero and was clamped at zero "
                 "(unphysical)",
        "implausible": "the run gave back more than a passive structure can (rebound "
                       "faster than the closing speed, restitution > 1 or an element far "
                       "faster than the closing speed): not a prediction",
        "NaN": "the run became NaN or infinite: no metrics",
        "DIVERGED": "the run diverged (the structure did not stop the mass): no metrics",
    }
    out = [f"  {code:<8} {text.get(code, '') or meaning}" for code, meaning in seen.items()]
    return ["notes:"] + out if out else []


def _ext_meaning(prediction, name: str) -> str:
    if name == "crush":
        return ("crush beyond the largest crush of the calibration tests: outside the tested "
                "envelope, where the structure is unknown (the band holds its stiffest and "
                "softest continuations)")
    for e in prediction.line_ends:
        if e.end_name == name:
            qty = "crush" if e.line == "stiffness" else "speed"
            cal = ""
            if e.prefix == "":
                cal = " (the calibrated Cm)" if e.line == "stiffness" else " (the calibrated v0)"
            return (f"{qty} beyond {name} = {e.end:.4g} {e.unit}{cal}: the {e.label()} is "
                    f"extrapolated ({prediction.extrapolation})")
    return f"beyond the line end {name}: the line is extrapolated ({prediction.extrapolation})"


def table_rows(prediction) -> tuple[list[str], list[list[Any]]]:
    """``(headings, rows)`` of the terminal table, with a marks column."""
    heads = [h for _k, h in TABLE_COLUMNS]
    two = not FAMILIES[prediction.model].meets_barrier
    if two:  # a bullet's own displacement is not its crush: show the total crush
        heads[2], heads[3] = "crush (m)", "t crush (s)"
    banded = any(r.band is not None for r in prediction.rows)
    rows = []
    for r in prediction.rows:
        d = r.to_dict()
        cells = [d.get(k) for k, _h in TABLE_COLUMNS]
        if two:
            bad = r.flags["diverged"]
            cells[2] = None if bad else r.model_crush_m
            cells[3] = None if bad else r.model_crush_time_s
        if banded:
            cells += [_band_cell(r, k, digits) for k, _h, digits in BAND_COLUMNS]
        rows.append(cells + [row_marks(r)])
    if banded:
        heads += [h for _k, h, _d in BAND_COLUMNS]
    return heads + ["notes"], rows


def _band_cell(row, key: str, digits: int) -> str:
    lo, hi = (row.band or {}).get(key, (None, None))
    if lo is None or hi is None:
        return ""
    return f"{lo:.{digits}g}-{hi:.{digits}g}"


def _csv_value(v: Any) -> Any:
    if v is None:
        return ""
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, float):
        return "" if not math.isfinite(v) else repr(v)
    return v


def csv_text(prediction) -> str:
    """The CSV file of a prediction: a header row, one row per prediction row.

    Numbers in SI (and km/h, kg, g as their column names say), full
    precision; undefined metrics are empty cells; flags 0/1; ``warnings``
    joined with ``" | "``.
    """
    cols = [c for c in CSV_COLUMNS
            if c not in ("mass2_kg", "speed2_kmh")
            or any(getattr(r, c) is not None for r in prediction.rows)]
    banded = any(r.band is not None for r in prediction.rows)
    if banded:  # low and high of every metric's band, after the columns of before
        cols += [f"{k}_{end}" for k in _METRICS for end in ("low", "high")]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in prediction.rows:
        d = r.to_dict()
        d.update(r.flags)
        # the line ends run past; beyond the tested crush is the envelope column's
        d["extrapolated_ends"] = " ".join(e for e in r.extrapolated if e != "crush")
        d["envelope"] = r.envelope
        d["warnings"] = " | ".join(r.warnings)
        for k, (lo, hi) in (r.band or {}).items():
            d[f"{k}_low"], d[f"{k}_high"] = lo, hi
        w.writerow([_csv_value(d.get(c)) for c in cols])
    return buf.getvalue()
