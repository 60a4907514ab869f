"""``crashlpm fit PATH --channel N --model NAME --out FIT.json``."""

from __future__ import annotations

import argparse
import sys
import time

from .common import (
    add_model_flags,
    check_output,
    contact_time,
    finite_float,
    model_options,
    positive_float,
    print_json,
)
from .fit_summary import print_summary
from .help_text import ExamplesFormatter, examples


def _pairs(text: str) -> dict[str, str]:
    out = {}
    for item in text.split(","):
        if not item.strip():
            continue
        if "=" not in item:
            raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def _num(text: str, what: str) -> float:
    """:func:`finite_float` with the parameter's name in the message."""
    try:
        return finite_float(text)
    except argparse.ArgumentTypeError as exc:
        raise argparse.ArgumentTypeError(f"{what}: {exc}") from None


def _bounds(text: str) -> dict[str, tuple[float, float]]:
    out = {}
    for k, v in _pairs(text).items():
        if ":" not in v:
            raise argparse.ArgumentTypeError(f"bounds of {k}: expected LOWER:UPPER, got {v!r}")
        lo, hi = v.split(":", 1)
        out[k] = (_num(lo, k), _num(hi, k))
    return out


def _fixed(text: str) -> dict[str, float]:
    return {k: _num(v, k) for k, v in _pairs(text).items()}


def _setting(text: str):
    out = {}
    for k, v in _pairs(text).items():
        try:
            out[k] = int(v)
        except ValueError:
            out[k] = _num(v, k)
    return out


def _per_test(kind, option: str | None = None):
    """One value for every test, or a comma list with one value per test (``option``:
    the option's name, kept for callers that give it)."""
    def parse(text: str):
        items = [t.strip() for t in str(text).split(",")]
        if any(not t for t in items):
            raise argparse.ArgumentTypeError(f"empty item in {text!r}: give one value or one "
                                             "per test, separated by commas")
        vals = [kind(t) for t in items]
        return vals[0] if len(vals) == 1 else vals
    return parse


def _unit(text: str) -> str:
    if text not in ("g", "m/s2"):
        raise argparse.ArgumentTypeError(f"invalid choice {text!r} (choose from 'g', 'm/s2')")
    return text


def _nonnegative(text: str) -> float:
    x = finite_float(text)
    if x < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}")
    return x


def _scheme(text: str) -> str:
    if text not in ("verlet", "euler-seed", "rk4"):
        raise argparse.ArgumentTypeError(
            f"invalid choice {text!r} (choose from 'verlet', 'euler-seed', 'rk4')")
    return text


#: kind of a request field (:class:`crashlpm.calibrate.request.Spelling`) -> the
#: argparse type of its option's text (None: a flag)
KINDS = {
    "channel": str, "unit": _unit, "positive": positive_float, "number": finite_float,
    "nonnegative": _nonnegative, "filter": str, "contact": contact_time, "str": str, "int": int,
    "weights": _fixed, "window": str, "settings": _setting, "bounds": _bounds,
    "fixed": _fixed, "bool": None, "scheme": _scheme, "positive_list": positive_float,
}
#: help groups of ``crashlpm fit --help``, in order
GROUPS = {"test": "the test(s): what is read and how it is conditioned",
          "model": "the model", "search": "the search", "output": "output"}

EXAMPLES = examples("crashlpm fit embedded:demo --channel 1 --out demo-fit.json",
                    "crashlpm fit embedded:demo embedded:demo64 --channel 1 --out two-tests.json")


def _add_request_options(groups: dict) -> None:
    """``crashlpm fit``'s options of the request, one per field of
    :class:`~crashlpm.calibrate.request.TestReading` and
    :class:`~crashlpm.calibrate.request.CalibrationOptions` (dest: the field)."""
    from ..calibrate.request import request_spellings

    for name, (_cls, _api, s) in request_spellings().items():
        if s.option is None:
            continue
        kind = KINDS[s.kind]
        g = groups[s.group]
        if kind is None:
            g.add_argument(s.option, dest=name, action="store_true", help=s.help)
            continue
        per = s.per_test or s.kind == "positive_list"
        g.add_argument(s.option, dest=name, type=_per_test(kind) if per else kind,
                       default=None, metavar=s.metavar, help=s.help)


def model_from_args(args):
    from ..models import fit_default_options, get_model

    options = model_options(args)
    defaults = fit_default_options(args.model, options, tests=len(args.path))
    return get_model(args.model, **{**defaults, **options})


def add_parser(sub) -> argparse.ArgumentParser:
    from ..calibrate.defaults import DEFAULT_MODEL
    from ..families import model_help

    p = sub.add_parser(
        "fit", help="calibrate a model to a test channel and write a fit file",
        description="Calibrate a lumped-parameter model to a measured crash pulse and "
        "write the fit file (JSON).", epilog=EXAMPLES, formatter_class=ExamplesFormatter)
    groups = {k: p.add_argument_group(title) for k, title in GROUPS.items()}
    groups["test"].add_argument(
        "path", metavar="PATH", nargs="+",
        help="EV5 folder, ISO-MME folder, CSV file, or embedded:demo; several tests of one "
        "design get one parameter set")
    groups["model"].add_argument("--model", default=DEFAULT_MODEL, metavar="NAME",
                                 help=model_help(fit=True))
    add_model_flags(groups["model"])
    _add_request_options(groups)
    out = groups["output"]
    out.add_argument("--out", required=True, metavar="FIT.json", help="fit file to write")
    out.add_argument("--json", action="store_true", help="print the fit file")
    out.add_argument("--quiet", action="store_true", help="no progress on stderr")
    return p


def request_from_args(args):
    """``(TestReading, CalibrationOptions)`` of ``crashlpm fit``'s options."""
    from ..calibrate.request import build_request

    return build_request({k: v for k, v in vars(args).items() if v is not None},
                         by="field")


def get_model_bodies(result) -> str:
    """Name of the second body of a fit's model (``"compartment"``, ...)."""
    from .fit_summary import _second_body

    return _second_body(result)


class _Progress:
    def __init__(self, stream, every_s: float = 0.5) -> None:
        self.stream, self.every, self.start = stream, every_s, time.perf_counter()
        self.last = self.start
        self.shown = False

    def __call__(self, c) -> None:
        now = time.perf_counter()
        if now - self.last >= self.every:
            self.last = now
            self.shown = True
            self.stream.write(f"\r  fit: {c.nfev} evaluations, best cost {c.best:.6g}, "
                              f"{now - self.start:.1f} s ")
            self.stream.flush()

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")


def run(args: argparse.Namespace) -> int:
    from ..calibrate.fit import is_usable
    from ..calibrate.request import cli_names
    from ..calibrate.session import calibrate_request
    from ..io import write_json_atomic
    from ..spelling import spelled_as

    check_output(args.out, option="--out")
    if (getattr(args, "time_unit", None) or "s") != "s":
        from ..errors import InputError

        raise InputError("fit: --time-unit ms does not reach the calibration; name the CSV's "
                         "time column time_ms (its header then gives the unit) and leave "
                         "--time-unit out")
    progress = None if (args.quiet or not sys.stderr.isatty()) else _Progress(sys.stderr)
    with spelled_as(cli_names()):
        model = model_from_args(args)
        reading, options = request_from_args(args)
        try:
            result = calibrate_request(list(args.path), model, reading, options,
                                       progress=progress)
        finally:
            if progress is not None:
                progress.close()
    data = result.to_dict()
    write_json_atomic(args.out, data)
    # each warning once on a terminal: in the summary when it is shown there, on stderr
    # as well only when stdout goes elsewhere (a file, a pipe, --json)
    on_terminal = sys.stdout.isatty() and sys.stderr.isatty()
    if args.json or not on_terminal:
        for note in data.get("warnings") or ():
            print(f"crashlpm fit: warning: {note}", file=sys.stderr)
    if args.json:
        print_json(data)
    else:
        print_summary(result)
        for w in result.warnings:
            print(f"warning: {w}")
        print(f"fit written to {args.out}")
    if not is_usable(result):
        # no usable result (no finite cost, or the best run diverged): the work failed.
        # A search stopped at its budget (status 1) with a usable run is a fit: its
        # file says so ("success": false, "status": 1) and its warnings say why.
        print(f"crashlpm fit: the fit failed: {result.message}; the fit file is written "
              f"with \"success\": false", file=sys.stderr)
        return 1
    return 0
