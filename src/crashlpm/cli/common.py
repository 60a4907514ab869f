"""Pieces shared by the subcommands: test options, tables, JSON output."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "contact_time",
    "add_test_options",
    "load_test",
    "positive_float",
    "finite_float",
    "print_json",
    "format_table",
    "pick_channel",
    "add_model_flags",
    "model_options",
    "check_output",
    "whole_number",
]


def finite_float(text: str) -> float:
    """argparse type: a finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def contact_time(text: str):
    """``--contact``: ``file`` (t = 0 of the file), ``detect`` (from the signal) or a
    time in s."""
    if text in ("file", "detect"):
        return text
    try:
        return finite_float(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(
            f"expected 'file', 'detect' or a time in s, got {text!r}") from None


def whole_number(minimum: int):
    """argparse type: a whole number >= ``minimum``."""
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if n < minimum:
            raise argparse.ArgumentTypeError(f"expected a whole number >= {minimum}, got {n}")
        return n
    return parse


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def add_test_options(p: argparse.ArgumentParser, *, channel: bool = True) -> None:
    """Options that say how to read a test: path, channel, CSV unit, mass, speed."""
    p.add_argument("path", metavar="PATH",
                   help="EV5 folder, ISO-MME folder, CSV file, or embedded:demo")
    if channel:
        p.add_argument("--channel", metavar="N",
                       help="channel number, code or name (CSV: header or 1-based signal index)")
    p.add_argument("--unit", choices=("g", "m/s2"),
                   help="unit of the CSV signal columns")
    p.add_argument("--time-unit", choices=("s", "ms"),
                   help="unit of the CSV time column (default s, or what its header says)")
    p.add_argument("--mass-kg", type=positive_float, metavar="M",
                   help="test mass, kg (overrides the file)")
    p.add_argument("--speed-kmh", type=positive_float, metavar="V",
                   help="impact speed, km/h (overrides the file)")


def add_model_flags(p: argparse.ArgumentParser, *, shape: bool = True) -> None:
    """Options that shape a model: ``--breakpoints``, ``--unloading`` (when
    ``shape``), ``--barrier-contact`` and ``--option KEY=VALUE``."""
    if shape:
        p.add_argument("--breakpoints", type=int, metavar="N",
                       help="interior breakpoints of piecewise lines (default 2, Munyazikwiye et al.'s; "
                       "for a parameter file, from its parameter names)")
        p.add_argument("--unloading", choices=("none", "plastic"),
                       help="Kelvin models' unloading rule: none (elastic, Munyazikwiye et al.'s) or "
                       "plastic (unloading stiffness ratio ku_ratio and permanent set)")
    p.add_argument("--barrier-contact", choices=("compression", "bilateral"),
                   help="compression (default: the barrier cannot pull) or bilateral "
                   "(Munyazikwiye et al.'s element, which may pull)")
    p.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                   help="model option, e.g. breakpoints=3, contact=bilateral, "
                   "unloading=plastic, slack_m=0.05, variant=piecewise (repeatable)")


def _option_value(text: str) -> Any:
    low = text.strip().lower()
    if low in ("none", "null"):
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text.strip()


def model_options(args: argparse.Namespace, base: dict | None = None) -> dict:
    """Model options from :func:`add_model_flags`'s options over ``base``."""
    options = dict(base or {})
    if getattr(args, "breakpoints", None) is not None:
        options["breakpoints"] = args.breakpoints
    if getattr(args, "unloading", None) is not None:
        options["unloading"] = None if args.unloading == "none" else args.unloading
    if getattr(args, "barrier_contact", None) is not None:
        options["contact"] = args.barrier_contact
    for item in getattr(args, "option", []) or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            from ..errors import InputError

            raise InputError(f"--option {item!r}: expected KEY=VALUE")
        options[key.strip()] = _option_value(value)
    return options


def check_output(path: str, *, option: str, folder: bool = False) -> None:
    """Refuse, before any work is done, an output path that cannot be written.

    ``path`` (a file, or with ``folder`` a folder) may be missing, parent
    folders too (they are made); it may not be a folder (a file for
    ``folder``), nor lie below an existing file.

    Raises
    ------
    InputError
        naming the option and the path.
    """
    from ..errors import InputError

    p = Path(path)
    try:
        if p.exists() and p.is_dir() != folder:
            raise InputError(f"{option} {path}: is a {'file' if folder else 'folder'}; "
                             f"give {'a folder' if folder else 'a file name'}")
        above = next((q for q in p.parents if q.exists()), None)
        if above is not None and not above.is_dir():
            raise InputError(f"{option} {path}: {above} is a file, not a folder")
    except OSError as exc:
        raise InputError(f"{option} {path}: cannot be written ({exc.strerror or exc})") from None


def pick_channel(test, key):
    """The channel asked for, or the test's only acceleration channel
    (:func:`crashlpm.analysis.pick_channel`, imported when used)."""
    from ..analysis import pick_channel as pick

    return pick(test, key)


def load_test(args: argparse.Namespace):
    """Open the test named by ``args.path`` with the test options."""
    from ..io import open_test

    return open_test(args.path, unit=getattr(args, "unit", None),
                     mass_kg=getattr(args, "mass_kg", None),
                     speed_kmh=getattr(args, "speed_kmh", None),
                     time_unit=getattr(args, "time_unit", None))


def print_json(obj: Any, *, stream=None) -> None:
    """Print ``obj`` as JSON (NaN as null)."""
    from ..io import dumps_json

    print(dumps_json(obj), file=stream or sys.stdout)


def _cell(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        if not math.isfinite(v):
            return "-"
        return f"{v:.4g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.3e}"
    return str(v)


def format_table(headers: Sequence[str], rows: Iterable[Sequence[Any]],
                 *, align: str | None = None) -> str:
    """A plain text table with aligned columns (numbers right, text left)."""
    raw = [list(r) for r in rows]
    body = [[_cell(v) for v in r] for r in raw]
    widths = [len(h) for h in headers]
    for r in body:
        for i, c in enumerate(r):
            widths[i] = max(widths[i], len(c))
    if align is None:
        align = ""
        for i in range(len(headers)):
            col = [r[i] for r in raw] if raw else []
            num = all(isinstance(v, (int, float)) or v is None for v in col) and col
            align += "r" if num else "l"

    def fmt(cells):
        out = []
        for i, c in enumerate(cells):
            out.append(c.rjust(widths[i]) if align[i] == "r" else c.ljust(widths[i]))
        return "  ".join(out).rstrip()

    lines = [fmt(headers), fmt(["-" * w for w in widths])]
    lines += [fmt(r) for r in body]
    return "\n".join(lines)
