"""``crashlpm report FIT.json --out report.html``: the HTML report of a fit;
``crashlpm report A.json B.json -o report.html``: several fits compared in one."""

from __future__ import annotations

import argparse

from .common import check_output
from .fit_options import add_extrapolation_option, add_speeds_option
from .help_text import ExamplesFormatter, examples


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("report", help="write the self-contained HTML report of a fit, or of "
                       "several fits compared",
                       description="Write a self-contained HTML report of a fit file: test "
                       "and model curves, force-crush, characteristics, speed sweep, "
                       "parameters, metrics, history, provenance. Given several fit files, "
                       "one report compares them: curves and predictions overlaid, each fit "
                       "in its own colour, parameters and metrics side by side. Units as "
                       "on the command line: impact speeds and THIV in km/h, velocities "
                       "m/s, m, s, N, kg; accelerations in g.",
                       formatter_class=ExamplesFormatter, epilog=examples(
                           "crashlpm report fit.json --out report.html",
                           "crashlpm report a.json b.json -o compare.html --figures figs/"))
    p.add_argument("fit", nargs="*", metavar="FIT.json",
                   help="fit file (crashlpm fit, or hand-written); several: a comparison")
    p.add_argument("--params", dest="params_option", default=None, metavar="FIT.json",
                   help="the (single) fit file, as an option")
    p.add_argument("--out", "-o", required=True, metavar="report.html",
                   help="HTML file to write")
    add_speeds_option(p, help="speeds of the sweep, km/h (default 40,48,56,64,72)")
    add_extrapolation_option(p)
    p.add_argument("--figures", metavar="DIR", help="also save the figures in DIR")
    p.add_argument("--format", choices=("png", "svg"), default="png",
                   help="format of --figures (default png)")
    return p


def _paths(args: argparse.Namespace) -> list[str]:
    from ..errors import InputError
    from .fit_options import fit_path

    if len(args.fit) > 1:
        if args.params_option is not None:
            raise InputError(f"several fit files given and --params {args.params_option}: "
                             "give the files as arguments only")
        return list(args.fit)
    one = argparse.Namespace(fit=args.fit[0] if args.fit else None,
                             params_option=args.params_option)
    return [fit_path(one)]


def run(args: argparse.Namespace) -> int:
    from ..io import write_text_atomic
    from ..report.fit_report import build_fit_report

    paths = _paths(args)
    check_output(args.out, option="--out")
    if args.figures:
        check_output(args.figures, option="--figures", folder=True)
    if len(paths) == 1:
        rep = build_fit_report(paths[0], speeds_kmh=args.speeds_kmh,
                               extrapolation=args.extrapolation)
    else:
        from ..report.compare import build_compare_report

        rep = build_compare_report(paths, speeds_kmh=args.speeds_kmh,
                                   extrapolation=args.extrapolation)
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
