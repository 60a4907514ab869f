"""``crashlpm inspect PATH``: test metadata and channel table.

The table decodes the NHTSA unit, sensor and location codes (``G'S`` is g,
``DSLF`` the left front door sill; ISO-MME main locations likewise) and
lists each channel's data-quality flags (:mod:`crashlpm.io.quality`):
questionable, missing, unreadable, truncated, saturated, spike, gaps.
``--codes`` prints the table of codes crashlpm knows.
"""

from __future__ import annotations

import argparse

from .common import add_test_options, format_table, load_test, print_json
from .help_text import ExamplesFormatter, examples


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("inspect", help="show a test's metadata and channel table",
                       description="Show a crash test's metadata, vehicles and channel "
                       "table (units and location codes decoded, data-quality flags), "
                       "including channels listed without a data file.",
        formatter_class=ExamplesFormatter, epilog=examples(
        "crashlpm inspect embedded:demo",
        "crashlpm inspect v10146 --json"))
    add_test_options(p, channel=False)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--header-only", action="store_true",
                   help="flags from the header only (do not read the channel files: faster; "
                   "no spike, saturation or gap checks)")
    p.add_argument("--codes", action="store_true",
                   help="print the NHTSA location, sensor, axis and unit codes crashlpm "
                   "decodes (PATH is then ignored; give any, e.g. embedded:demo)")
    return p


def channel_row(test, info, quality) -> dict:
    """A channel's JSON row: the table entry, decoded codes, class and flags."""
    from ..io.nhtsa_codes import (
        describe_axis,
        describe_iso_code,
        describe_location,
        describe_sensor,
        describe_unit,
    )
    from ..signals.channel_class import classify_channel

    d = info.to_dict()
    cls = classify_channel(quantity=info.quantity, location=info.location, sensor=info.sensor,
                           code=info.code, name=info.name, vehicle=info.vehicle,
                           position=info.position)
    d.update(
        location_meaning=describe_location(info.location) or describe_iso_code(info.code),
        sensor_meaning=describe_sensor(info.sensor),
        axis_meaning=describe_axis(info.axis),
        unit_meaning=describe_unit(info.source_unit) or info.source_unit,
        channel_class=cls.to_dict(),
        flags=list(quality.flags),
        flag_details=dict(quality.details),
        valid_until_s=quality.valid_until_s,
    )
    return d


def _codes(json_out: bool) -> int:
    from ..io.nhtsa_codes import code_table

    rows = code_table()
    if json_out:
        print_json({"codes": rows})
        return 0
    print(format_table(["field", "code", "meaning"],
                       [[r["field"], r["code"], r["meaning"]] for r in rows], align="lll"))
    return 0


def run(args: argparse.Namespace) -> int:
    from ..io.quality import quality_table

    if args.codes:
        return _codes(args.json)
    test = load_test(args)
    quality = quality_table(test, load=not args.header_only)
    rows_json = [channel_row(test, c, quality[c.number]) for c in test.channels]
    flagged = {r["number"]: r["flags"] for r in rows_json if r["flags"]}
    if args.json:
        d = test.to_dict()
        d["channels"] = rows_json
        d["flagged_channels"] = flagged
        print_json(d)
        return 0
    speed = "-" if test.closing_speed_mps is None else f"{test.closing_speed_mps * 3.6:.2f} km/h"
    print(f"test      {test.test_id}  ({test.format})  {test.source}")
    print(f"title     {test.title}")
    print(f"type      {test.test_type or '-'}   closing speed {speed}")
    for v in test.vehicles:
        mass = "-" if v.mass_kg is None else f"{v.mass_kg:g} kg"
        vs = "-" if v.speed_mps is None else f"{v.speed_mps * 3.6:.2f} km/h"
        print(f"vehicle {v.number} mass {mass}, speed {vs}  {v.description}".rstrip())
        if v.static_crush_m:
            crush = ", ".join(f"{c * 1e3:.0f}" for c in v.static_crush_m)
            print(f"          static crush profile (mm): {crush}")
    for o in test.metadata.get("occupants", []):
        mass = "-" if o.get("mass_kg") is None else f"{o['mass_kg']:g} kg ({o['mass_source']})"
        print(f"occupant  vehicle {o.get('vehicle')} seat {o.get('position')}: "
              f"{o.get('dummy') or o.get('type', '?') + ' ' + o.get('size', '')}, {mass}")
    print()
    rows = []
    for c, r in zip(test.channels, rows_json):
        unit = r["unit_meaning"].split(" (")[0] if r["unit_meaning"] else c.source_unit
        where = c.location + (f" {r['location_meaning']}" if r["location_meaning"] else "")
        rows.append([
            c.number, c.vehicle, c.sensor, c.position, where, c.axis, unit,
            c.n_samples if c.present else "no file",
            None if c.dt_s is None else c.dt_s * 1e6, ",".join(r["flags"]), c.name,
        ])
    print(format_table(
        ["ch", "veh", "type", "pos", "location", "axis", "unit", "samples", "dt_us", "flags",
         "name"], rows, align="rrllllllrll"))
    missing = test.missing_channels
    print()
    print(f"{len(test.channels)} channels, {len(missing)} listed without a data file"
          + (": " + ", ".join(str(c.number) for c in missing) if missing else ""))
    for r in rows_json:
        for flag in r["flags"]:
            if flag != "missing":
                print(f"channel {r['number']} {flag}: {r['flag_details'][flag]}")
    for w in test.warnings:
        print(f"warning: {w}")
    return 0
