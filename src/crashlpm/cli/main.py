"""Entry point of the ``crashlpm`` command.

Exit codes: 0 success, 1 the work failed, 2 bad input or usage. Errors are
one line on stderr naming the file and what is wrong; no traceback unless
``CRASHLPM_DEBUG=1``.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from .. import __version__
from ..errors import CrashLPMError

__all__ = ["main", "entry", "build_parser", "COMMANDS"]

#: subcommand name -> module under crashlpm.cli
COMMANDS: dict[str, str] = {
    "demo": "demo",
    "inspect": "inspect_cmd",
    "metrics": "metrics_cmd",
    "fit": "fit",
    "report": "report",
    "simulate": "simulate",
    "predict": "predict",
    "collide": "collide",
    "modal": "modal",
    "bench": "bench",
    "batch": "batch",
    "catalog": "catalog",
}


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"crashlpm {self.prog.split(' ', 1)[-1]}: error: {message}\n"
                  if " " in self.prog else f"crashlpm: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="crashlpm",
        description="Lumped-parameter crash models: read a crash test, condition "
        "its signals, compute pulse metrics, calibrate, predict, report.",
    )
    parser.add_argument("--version", action="version", version=f"crashlpm {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for _name, module in COMMANDS.items():
        mod = importlib.import_module(f"{__package__}.{module}")
        p = mod.add_parser(sub)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default: ``sys.argv[1:]``)."""
    try:
        parser = build_parser()
        args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    except SystemExit as exc:  # argparse: --help (0) or usage error (2)
        return int(exc.code or 0)
    except KeyboardInterrupt:  # before any command ran
        print("crashlpm: interrupted; nothing was written", file=sys.stderr)
        return 130
    if not getattr(args, "_run", None):
        parser.print_help(sys.stderr)
        return 2
    from ..io.atomic import OutputJournal, output_journal, sigterm_as_interrupt

    journal = OutputJournal()
    try:
        with sigterm_as_interrupt(), output_journal(
                _planned_outputs(args), defer=args.command in ALL_OR_NOTHING) as journal:
            return int(args._run(args))
    except CrashLPMError as exc:
        if os.environ.get("CRASHLPM_DEBUG"):
            raise
        print(f"crashlpm {args.command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print(f"crashlpm {args.command}: interrupted; {journal.summary()}", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


#: commands whose outputs are one unit: every file is renamed at the end, or none
ALL_OR_NOTHING = frozenset({"demo", "report"})
#: options that name a command's output file or folder
OUTPUT_OPTIONS = ("out", "csv", "figures")


def _planned_outputs(args) -> list[str]:
    return [v for k in OUTPUT_OPTIONS if isinstance(v := getattr(args, k, None), str) and v]


def entry() -> None:
    """Console-script entry point."""
    sys.exit(main())


if __name__ == "__main__":
    entry()
