"""``crashlpm collide A.json B.json --speed-kmh V1 --speed2-kmh V2``: two barrier fits head-on.

Prints each car's metrics (its own front's crush, delta-V, peak, energy) and
the mutual ones with their band, then every warning; ``--json`` prints the
:class:`~crashlpm.collide.Collision` object (``model``, ``vehicles``,
``metrics``, ``band``, ``warnings``, ...); ``--csv``/``--isomme`` write the
time histories (car a as ``bullet``, car b as ``target``; the CSV also each
front's crush and the mutual crush), ``--report`` the
HTML report. Every file is written atomically, and only after the whole
collision has run. Bad input exits 2 with one line naming the file.
"""

from __future__ import annotations

import argparse
import math

from ..metricspec import MK
from .common import check_output, finite_float, format_table, positive_float, print_json
from .help_text import ExamplesFormatter, examples
from .series_out import add_series_options, check_series_options, write_simulation

__all__ = ["add_parser", "run"]

#: the rows of the terminal table, each car's keys
_TABLE_KEYS = (MK.max_crush_m, MK.time_of_max_crush_s, MK.delta_v_mps, MK.rebound_velocity_mps,
               MK.peak_accel_g, MK.clip3ms_g, MK.olc_g, MK.asi, MK.energy_absorbed_j,
               "equivalent_barrier_speed_kmh", "crush_share")


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "collide", help="two barrier fits head-on: each car's delta-V, crush and peak",
        description="Predict a head-on collision of two cars from each car's own barrier "
        "fit: the fronts in series through a massless interface, each car's own motion "
        "from its own mass; each car's delta-V, own crush, peak and energy, the mutual "
        "crush, a band from both fits' members, and warnings.",
        formatter_class=ExamplesFormatter, epilog=examples(
            "crashlpm collide camry.json taurus.json --speed-kmh 56 --speed2-kmh 56",
            "crashlpm collide a.json b.json --speed-kmh 90 --speed2-kmh 0 --mass2-kg 2100 "
            "--json --report headon.html"))
    p.add_argument("fit_a", metavar="A.json", help="fit file of car a (a one-mass barrier model)")
    p.add_argument("fit_b", metavar="B.json", help="fit file of car b")
    p.add_argument("--speed-kmh", type=finite_float, required=True, metavar="V1",
                   help="car a's speed over the ground toward car b, km/h")
    p.add_argument("--speed2-kmh", type=finite_float, required=True, metavar="V2",
                   help="car b's speed over the ground toward car a, km/h (0: parked)")
    p.add_argument("--mass-kg", type=positive_float, metavar="M1",
                   help="car a's mass, kg (default: its fit's test mass)")
    p.add_argument("--mass2-kg", type=positive_float, metavar="M2",
                   help="car b's mass, kg (default: its fit's test mass)")
    p.add_argument("--no-band", action="store_true",
                   help="run the best sets only (no member pairs, no band)")
    p.add_argument("--dt", type=positive_float, metavar="S",
                   help="time step, s (default: the finer of the fits')")
    p.add_argument("--duration", type=positive_float, metavar="S",
                   help="simulated time from contact, s (default: until the fronts part)")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_series_options(p)
    for action in p._actions:   # the collision's CSV: both cars and their fronts
        if action.dest == "csv":
            action.help = ("write the time histories: t_s and, per car (bullet: car a, "
                           "target: car b), x_m, v_mps, a_mps2, force_n and its front's "
                           "crush_m, and the mutual crush")
    p.add_argument("--report", metavar="OUT.html", help="write the HTML report")
    return p


def _cell(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.4g}"


def _band(col, path: str) -> str:
    b = col.band.get(path)
    return "" if not b or b[0] is None else f"[{_cell(b[0])}, {_cell(b[1])}]"


def run(args: argparse.Namespace) -> int:
    from ..collide import collide
    from ..metricspec import heading

    check_series_options(args)
    if args.report:
        check_output(args.report, option="--report")
    col = collide(args.fit_a, args.fit_b, speed_kmh=args.speed_kmh, speed2_kmh=args.speed2_kmh,
                  mass_kg=args.mass_kg, mass2_kg=args.mass2_kg, band=not args.no_band,
                  dt_s=args.dt, duration_s=args.duration)
    written = []
    if args.csv:   # the simulation's columns and each front's crush
        from ..io import write_text_atomic
        from .series_out import columns_csv_text, simulation_columns

        cols = simulation_columns(col.run)
        for body in col.run.bodies:
            cols[f"{body.name}_crush_m"] = body.extra["crush_m"]
        cols["mutual_crush_m"] = col.mutual_crush
        write_text_atomic(args.csv, columns_csv_text(cols))
        written.append(f"time histories written to {args.csv}")
    if args.isomme:
        written += write_simulation(argparse.Namespace(isomme=args.isomme), col.run,
                                    test_number="CLPMCOLL")
    if args.report:
        from ..report.collision import write_collision_report

        write_collision_report(col, args.report)
        written.append(f"report written to {args.report}")
    if args.json:
        print_json(col.to_dict())
        return 0
    a, b = col.vehicles
    print(f"car a {a.fit}: {a.model}, {a.mass_kg:g} kg at {a.speed_kmh:g} km/h; "
          f"car b {b.fit}: {b.model}, {b.mass_kg:g} kg at {b.speed_kmh:g} km/h; "
          f"dt {col.run.dt_s:g} s")
    rows = []
    for k in _TABLE_KEYS:
        rows.append([heading(k), *(v for i, car in enumerate(col.vehicles)
                                   for v in (_cell(car.metrics.get(k)),
                                             _band(col, f"vehicles.{i}.{k}")))])
    print(format_table(["metric", "car a", "band", "car b", "band"], rows))
    mutual = [[heading(k), _cell(v), _band(col, f"metrics.{k}")] for k, v in col.metrics.items()]
    print(format_table(["mutual", "value", "band"], mutual))
    for car, name in zip(col.vehicles, "ab"):
        if car.envelope is not None:
            print(f"car {name}: {car.envelope} the crush its barrier test(s) reached "
                  f"({car.tested_crush_m:.4g} m)")
    for w in col.warnings:
        print(f"warning: {w}")
    for line in written:
        print(line)
    return 0
