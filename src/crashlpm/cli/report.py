"""``crashlpm report FIT.json --out report.html``: the HTML report of a fit."""

from __future__ import annotations

import argparse

from .common import check_output


def _speeds(text: str) -> list[float]:
    from ..predict.table import parse_list

    try:
        return parse_list(text, name="--speeds-kmh")
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("report", help="write the self-contained HTML report of a fit",
                       description="Write a self-contained HTML report of a fit file: test "
                       "and model curves, force-crush, characteristics, speed sweep, "
                       "parameters, metrics, history, provenance.")
    p.add_argument("fit", metavar="FIT.json", help="fit file (crashlpm fit, or hand-written)")
    p.add_argument("--out", required=True, metavar="report.html", help="HTML file to write")
    p.add_argument("--speeds-kmh", type=_speeds, default=None, metavar="V,V,...",
                   help="speeds of the sweep (default 40,48,56,64,72)")
    p.add_argument("--extrapolation", default=None, metavar="RULE",
                   help="prediction rule of the sweep (see 'crashlpm predict --help')")
    p.add_argument("--figures", metavar="DIR", help="also save the figures in DIR")
    p.add_argument("--format", choices=("png", "svg"), default="png",
                   help="format of --figures (default png)")
    return p


def run(args: argparse.Namespace) -> int:
    from ..io import write_text_atomic
    from ..predict.fitfile import read_fit
    from ..report.fit_report import DEFAULT_SWEEP_KMH, build_fit_report

    check_output(args.out, option="--out")
    if args.figures:
        check_output(args.figures, option="--figures", folder=True)
    fit = read_fit(args.fit)  # build_fit_report checks it, naming the file
    rep = build_fit_report(fit, speeds_kmh=args.speeds_kmh or DEFAULT_SWEEP_KMH,
                           extrapolation=args.extrapolation, source=str(args.fit))
    try:
        out = write_text_atomic(args.out, rep.html)
        saved = rep.save_figures(args.figures, fmt=args.format) if args.figures else []
    finally:
        rep.close()
    for n in rep.notes:
        print(f"note: {n}")
    print(f"report written to {out}")
    for f in saved:
        print(f"figure written to {f}")
    return 0
