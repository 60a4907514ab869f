"""``crashlpm metrics PATH --channel N``: pulse metrics of one channel.

The channel's class (vehicle structure, chest, head, ...) sets the default
filter (SAE J211-1's class for it) and the metrics printed; the others are
null in ``--json``. ``--channel 93+94`` (or ``93,94``) averages channels
and reports the spread between them, of the raw signals (``spread``) and of
the conditioned pulses (``spread_conditioned``); the average, no channel of
the file, has no ``number`` in ``--json`` (null: its ``code`` names it).
Data-quality flags of the channels used are warned
about on stderr and listed in the JSON's ``warnings``.
"""

from __future__ import annotations

import argparse
import sys

from ..metricspec import METRICS, MK
from .common import (
    add_test_options,
    check_output,
    contact_time,
    format_table,
    load_test,
    pick_channel,
    print_json,
)
from .help_text import ExamplesFormatter, examples

#: (key, label, unit) of the printed table: the declared metrics of a pulse
_ROWS = [(k, METRICS[k].label, METRICS[k].unit)
         for k in (MK.max_crush_m, MK.time_of_max_crush_s, MK.rebound_velocity_mps, MK.delta_v_mps,
                   MK.restitution, MK.peak_accel_g, MK.clip3ms_g, MK.olc_g, MK.asi, MK.asi_class,
                   MK.thiv_kmh, MK.phd_g, MK.excursion_m, MK.excursion_time_s)]


def _conditioned_spread(test, channels, **options) -> dict:
    """The spread between the averaged channels' conditioned pulses (each through the
    same chain as their mean; same step, from contact), g, over the span they share."""
    import numpy as np

    from ..analysis import analyze_channel
    from ..io.combine import spread

    kins = [analyze_channel(test, c, **options).pulse.kinematics for c in channels]
    n = min(k.a.size for k in kins)
    out = {"signals": "conditioned",
           **spread(np.vstack([np.asarray(k.a[:n], float) for k in kins]))}
    out["t_span_s"] = [float(kins[0].t[0]), float(kins[0].t[n - 1])]
    return out


def _sign(text: str):
    if text == "auto":
        return text
    if text in ("1", "+1", "-1"):
        return float(text)
    raise argparse.ArgumentTypeError(f"expected auto, 1 or -1, got {text!r}")


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("metrics", help="pulse metrics of one acceleration channel",
                       description="Condition one acceleration channel (bias, filter, "
                       "sign, contact) and compute its crash pulse metrics.",
        formatter_class=ExamplesFormatter, epilog=examples(
        "crashlpm metrics embedded:demo --channel 1",
        "crashlpm metrics v10146 --channel 93+94 --json"))
    add_test_options(p)
    for action in p._actions:  # the one command where a comma list also averages
        if action.dest == "channel":
            action.help = ("channel number, code or name (CSV: header or 1-based signal "
                           "index); N+N (or N,N) averages channels and reports the spread")
    p.add_argument("--filter", default="auto", metavar="NAME",
                   help="auto (default: the SAE J211-1 class of the channel's kind: CFC 60 "
                   "vehicle structure, 180 chest, 600 engine, 1000 head and pelvis), none, "
                   "cfc60, cfc180, cfc600, cfc1000, fir (order-30 Kaiser 500 Hz, "
                   "Munyazikwiye et al. 2018) or fir:ORDER:HZ")
    p.add_argument("--reference", metavar="N", default="auto",
                   help="vehicle channel for an occupant channel's excursion (default: the "
                   "first vehicle structure x accelerometer of its vehicle; none: no "
                   "excursion)")
    p.add_argument("--contact", type=contact_time, default="file", metavar="WHEN",
                   help="contact time: file (t = 0 of the file, default), detect, or seconds")
    p.add_argument("--sign", type=_sign, default="auto", metavar="S",
                   help="auto (default: make a frontal pulse negative), 1 or -1")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--csv", metavar="OUT.csv",
                   help="write the conditioned pulse: t_s (from contact), a_mps2, v_mps, x_m")
    return p


def run(args: argparse.Namespace) -> int:
    from ..analysis import analyze_channel, channel_keys
    from .series_out import write_pulse_csv

    if args.csv:
        check_output(args.csv, option="--csv")
    test = load_test(args)
    keys = channel_keys(args.channel) if args.channel is not None else [None]
    channel = args.channel if len(keys) > 1 else pick_channel(test, args.channel).number
    reference = None if str(args.reference).lower() == "none" else args.reference
    res = analyze_channel(test, channel, filter=args.filter, contact=args.contact,
                          sign=args.sign, reference=reference)
    if test.format == "csv":  # e.g. a time column converted from ms
        for w in test.warnings:
            print(f"note: {w}", file=sys.stderr)
    for w in res.warnings:
        print(f"warning: {w}", file=sys.stderr)
    if args.csv:
        write_pulse_csv(args.csv, res.pulse,
                        mass_kg=None if res.vehicle is None else res.vehicle.mass_kg)
    if res.average is not None:  # the spread after conditioning, beside the raw one
        res.average["spread_conditioned"] = _conditioned_spread(
            test, res.average["channels"], filter=args.filter, contact=args.contact,
            sign=args.sign)
    if args.json:
        out = res.to_dict()
        if res.average is not None:  # no channel of the file: named by its code alone
            out["channel"]["number"] = None
        print_json(out)
        return 0
    m = res.metrics_dict()
    shown = _print_summary(test, res, m, args.filter)
    if res.average is not None:
        _print_average(res, shown)
    if res.head is not None:
        _print_head(res.head)
    for note in m.get("notes", []):
        print(f"note: {note}")
    if args.csv:
        print(f"pulse written to {args.csv}")
    return 0


def _print_summary(test, res, m: dict, filter_option: str) -> set:
    """The channel, its class, the pulse's conditioning and the metric table; the
    metrics shown (those of the channel's class)."""
    info = res.channel
    p = res.pulse
    cls = res.channel_class
    label = info.code if res.average is not None else info.number
    print(f"{test.source}  channel {label}: {info.name}")
    if cls is not None:
        chosen = "default" if filter_option == "auto" else "given"
        print(f"channel class {cls.kind} ({cls.measurement}; from {cls.basis}): "
              f"SAE J211-1 CFC {cls.cfc}; filter {p.filter} ({chosen})")
    print(f"impact speed {p.speed_mps * 3.6:.2f} km/h, filter {p.filter}, "
          f"bias {p.bias_mps2 / 9.80665:+.4f} g removed, contact {p.contact.method} "
          f"at {p.contact.time_s:.4f} s")
    shown = set(cls.metrics) if cls is not None else {k for k, _, _ in _ROWS}
    rows = [[label, m.get(key), unit] for key, label, unit in _ROWS if key in shown]
    print(format_table(["metric", "value", "unit"], rows, align="lrl"))
    if m.get("excursion_reference") is not None:
        print(f"excursion relative to channel {m['excursion_reference']}")
    elif MK.excursion_m in shown:
        print("excursion: no vehicle structure x channel to measure it against "
              "(give --reference N)")
    return shown


def _print_average(res, shown: set) -> None:
    """The spread of an averaged channel's members and each member's metrics."""
    nan = float("nan")
    raw, cond = res.average["spread"], res.average["spread_conditioned"]
    print(f"average of channels {', '.join(map(str, res.average['channels']))}: largest "
          f"difference from the mean {cond.get('max_abs_diff_g', nan):.4g} g conditioned "
          f"({res.pulse.filter}), {raw.get('max_abs_diff_g', nan):.4g} g raw; rms "
          f"{cond.get('rms_diff_g', nan):.4g} g conditioned, "
          f"{raw.get('rms_diff_g', nan):.4g} g raw")
    for key, label, unit in _ROWS:
        per = res.average["metrics"].get(key)
        if key in shown and per is not None:
            vals = ", ".join(f"{v:.4g}" for v in per["channels"])
            print(f"  {label}: {vals} {unit} (range {per['range']:.3g})")


def _print_head(head) -> None:
    """The head's resultant acceleration criteria (HIC15, HIC36)."""
    h = head.to_dict()
    print(f"head (resultant of channels {', '.join(map(str, head.channels))}, "
          f"{head.filter}): " + ", ".join(
              f"{k} {h[k]:.4g}" for k in ("hic15", "hic36") if k in h))
