"""``crashlpm predict FIT.json --speeds-kmh 40,48,56,64,72``: a calibrated model at other speeds.

Prints a table in the manner of Munyazikwiye et al.'s (2018) Table 2 (speed, Cm, tm, ASI,
rebound, peak acceleration), then every warning; ``--json`` prints
``{"model", "calibrated_speed_kmh", "extrapolation", "rows", "warnings",
...}``; ``--csv OUT.csv`` writes the rows (atomically, only after the
whole prediction has succeeded: not when every run diverged). Exit 0, or 1
when every run diverged;
bad input exits 2 with one line naming the file or option.
"""

from __future__ import annotations

import argparse

from ..predict.table import parse_list
from .common import check_output, finite_float, format_table, positive_float, print_json
from .fit_options import (
    add_extrapolation_option,
    add_fit_argument,
    add_speeds_option,
    fit_path,
    list_type,
)
from .help_text import ExamplesFormatter, examples
from .series_out import add_series_options, check_series_options, write_prediction_pulses

__all__ = ["add_parser", "run"]

DEFAULT_SPEEDS = "40,48,56,64,72"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "predict", help="run a fitted model at other speeds and masses",
        description="Predict crash-pulse metrics at other impact speeds and masses from a "
        "fit file (Munyazikwiye et al. 2018: calibrate at one speed, predict the others).",
        formatter_class=ExamplesFormatter, epilog=examples(
        "crashlpm predict fit.json --speeds-kmh 40,48,56,64,72",
        "crashlpm predict fit.json --speeds-kmh 56 --mass-kg 1300,1500,1700 --csv sweep.csv"))
    add_fit_argument(p, what="fit file of 'crashlpm fit' (or model, parameters, mass_kg, "
                     "speed_kmh)")
    add_speeds_option(p, help=f"impact speeds, km/h, comma-separated (default {DEFAULT_SPEEDS})")
    p.add_argument("--mass-kg", type=list_type("--mass-kg"), default=None, metavar="M[,M...]",
                   help="mass(es) of the (first) vehicle, kg (default: the fit's); with "
                   "several speeds and masses every combination is run")
    p.add_argument("--mass2-kg", type=positive_float, metavar="M2",
                   help="second body's mass, kg: occupant, target or compartment "
                   "(default: the fit's)")
    p.add_argument("--speed2-kmh", type=finite_float, metavar="V2",
                   help="two-vehicle: the target's speed towards the bullet, km/h "
                   "(default: the fit's, else 0)")
    add_extrapolation_option(p)
    p.add_argument("--scheme", choices=("verlet", "euler-seed", "rk4"),
                   help="integration scheme (default: the fit's)")
    p.add_argument("--dt", type=positive_float, metavar="S",
                   help="time step, s (default: the fit's, else 1e-4)")
    p.add_argument("--duration", type=positive_float, metavar="S",
                   help="simulated time from contact, s (default 0.2, longer when the "
                   "fit's tm needs it)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--csv", metavar="OUT.csv", help="write the rows as CSV")
    add_series_options(p, predict=True)
    return p


def run(args: argparse.Namespace) -> int:
    from ..calibrate.result import calibration_tests, calibration_text
    from ..io import write_text_atomic
    from ..predict import load_fit, predict
    from ..predict.table import csv_text, table_legend, table_rows

    path = fit_path(args)
    if args.csv:
        check_output(args.csv, option="--csv")
    check_series_options(args)
    speeds = args.speeds_kmh if args.speeds_kmh is not None else parse_list(
        DEFAULT_SPEEDS, name="--speeds-kmh")
    fit = load_fit(path)
    pred = predict(fit, speeds_kmh=speeds, masses_kg=args.mass_kg,
                   extrapolation=args.extrapolation, speed2_kmh=args.speed2_kmh,
                   mass2_kg=args.mass2_kg, duration_s=args.duration, scheme=args.scheme,
                   dt_s=args.dt)
    if args.csv and pred.ok:  # every run diverged (exit 1): the old table stays
        write_text_atomic(args.csv, csv_text(pred))
    written = write_prediction_pulses(args, pred) if pred.ok else []
    if args.json:
        print_json(pred.to_dict())
    else:
        second = ""
        r0 = pred.rows[0]
        if r0.mass2_kg is not None:
            second = f", second mass {r0.mass2_kg:g} kg"
        if r0.speed2_kmh is not None:
            second += f" at {r0.speed2_kmh:g} km/h"
        print(f"{pred.model} calibrated at {calibration_text(calibration_tests(fit.data))}"
              f"{second}; extrapolation {pred.extrapolation}, "
              f"scheme {pred.scheme}, dt {pred.dt_s:g} s, {pred.duration_s:g} s")
        heads, rows = table_rows(pred)
        print(format_table(heads, rows))
        for line in table_legend(pred):
            print(line)
        for note in pred.notes:
            print(f"note: {note}")
        for w in pred.warnings:
            print(f"warning: {w}")
        if args.csv:
            print(f"table written to {args.csv}" if pred.ok else
                  f"every run diverged: {args.csv} not written")
        for line in written:
            print(line)
    return 0 if pred.ok else 1
