"""Options that ``simulate``, ``predict`` and ``report`` share, spelt one way.

A fit file is the positional ``FIT.json`` or ``--params FIT.json`` (either
spelling, in every command); speeds are ``--speeds-kmh V[,V...]``, with
``--speed-kmh`` accepted as the same option; the rule beyond the piecewise
lines' ends is ``--extrapolation`` with one default for the three commands
(:data:`crashlpm.calibrate.rules.DEFAULT_EXTRAPOLATION`). Light: no models are
imported while the parser is built.
"""

from __future__ import annotations

import argparse

from ..calibrate.defaults import DEFAULT_EXTRAPOLATION, EXTRAPOLATIONS
from ..predict.table import parse_list

__all__ = ["add_fit_argument", "fit_path", "add_speeds_option", "add_extrapolation_option",
           "list_type", "EXTRAPOLATION_HELP"]

EXTRAPOLATION_HELP = (f"beyond the piecewise lines' ends: {DEFAULT_EXTRAPOLATION} (default: "
                      "linear, but a falling end segment is held at its end value), linear "
                      "(Munyazikwiye et al. 2018, Eq. 6) or hold")


def add_fit_argument(p: argparse.ArgumentParser, *, what: str) -> None:
    """The fit (or parameter) file: positional ``FIT.json`` or ``--params FIT.json``."""
    p.add_argument("fit", nargs="?", default=None, metavar="FIT.json", help=what)
    p.add_argument("--params", dest="params_option", default=None, metavar="FIT.json",
                   help="the same file, as an option")


def fit_path(args: argparse.Namespace) -> str:
    """The file named by :func:`add_fit_argument`'s options.

    Raises
    ------
    InputError
        when neither or two different files are given.
    """
    from ..errors import InputError

    a, b = args.fit, args.params_option
    if a is not None and b is not None and a != b:
        raise InputError(f"two files given: {a} and --params {b}; give one")
    path = a if a is not None else b
    if path is None:
        raise InputError("a fit or parameter file is required: give FIT.json "
                         "(or --params FIT.json)")
    return path


def list_type(option: str):
    """argparse type: a comma list of positive numbers, errors naming ``option``."""
    def parse(text: str) -> list[float]:
        try:
            return parse_list(text, name=option)
        except ValueError as exc:
            msg = str(exc)
            prefix = f"{option}: "
            raise argparse.ArgumentTypeError(msg[len(prefix):] if msg.startswith(prefix)
                                             else msg) from None
    return parse


def add_speeds_option(p: argparse.ArgumentParser, *, help: str, one: bool = False) -> None:
    """``--speeds-kmh V[,V...]`` and ``--speed-kmh``: one option, dest ``speeds_kmh``
    (``one``: a command that runs one speed shows ``--speed-kmh V`` first)."""
    names = ("--speed-kmh", "--speeds-kmh") if one else ("--speeds-kmh", "--speed-kmh")
    p.add_argument(*names, dest="speeds_kmh", type=list_type(names[0]), default=None,
                   metavar="V" if one else "V[,V...]", help=help)


def add_extrapolation_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--extrapolation", choices=EXTRAPOLATIONS, default=None,
                   help=EXTRAPOLATION_HELP)
