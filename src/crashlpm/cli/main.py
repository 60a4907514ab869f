"""Entry point of the ``crashlpm`` command.

Exit codes: 0 success, 1 the work failed, 2 bad input or usage. Errors are
one line on stderr naming the file and what is wrong; no traceback unless
``CRASHLPM_DEBUG=1``.
"""

from __future__ import annotations

import argparse
import atexit
import importlib
import os
import sys
import threading
from collections.abc import Sequence

from .. import __version__
from ..errors import CrashLPMError

__all__ = ["main", "entry", "build_parser", "command_of", "refuse_missing_inputs", "COMMANDS"]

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


def command_of(argv: Sequence[str]) -> str | None:
    """The subcommand that ``argv`` names, or None (no command, or an unknown one).

    The top-level options (``--help``, ``--version``) take no value, so the
    command is the first argument that is not an option.
    """
    for arg in argv:
        if arg == "--":
            return None
        if not arg.startswith("-"):
            return arg if arg in COMMANDS else None
    return None


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``crashlpm`` parser; with ``command``, that subcommand's options only.

    Each subcommand's module is imported to build its options, so a command
    line that names one imports only that one (the others are known by name,
    for argparse's usage and its "invalid choice" message).
    """
    parser = _Parser(
        prog="crashlpm",
        description="Lumped-parameter crash models: read a crash test, condition "
        "its signals, compute pulse metrics, calibrate, predict, report.",
    )
    parser.add_argument("--version", action="version", version=f"crashlpm {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, module in COMMANDS.items():
        if command is not None and name != command:
            sub.add_parser(name)
            continue
        mod = importlib.import_module(f"{__package__}.{module}")
        p = mod.add_parser(sub)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default: ``sys.argv[1:]``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        parser = build_parser(command_of(argv))
        args = parser.parse_args(argv)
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
        refuse_missing_inputs(args)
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


def refuse_missing_inputs(args: argparse.Namespace) -> None:
    """Report an input file or folder that does not exist before the command
    imports its libraries (scipy, numba and the models take seconds to load),
    with the message of the reader that would have found it missing.

    Raises
    ------
    CrashLPMError
        (an input error, exit code 2) naming the path.
    """
    tests = getattr(args, "path", None)
    for path in [tests] if isinstance(tests, str) else tests or []:
        if isinstance(path, str) and not os.path.lexists(path):
            from ..io import is_embedded
            from ..io.reader import detect_format

            if not is_embedded(path):
                detect_format(path)
    fits = [getattr(args, "params_option", None), getattr(args, "fit", None)]
    for path in [p for f in fits for p in ([f] if isinstance(f, str) else f or [])]:
        if isinstance(path, str) and not os.path.lexists(path):
            from ..calibrate.fitfile import load_parameters

            load_parameters(path)


def entry() -> None:
    """Console-script entry point.

    When the command is done, every output is written and closed: the exit
    handlers run (temporary files, logging, Dask's clean-up), stdout and stderr
    are flushed, and the process ends without the interpreter's module-by-module
    teardown of numba, scipy and dask, which took 0.4-0.8 s after every command
    (longer than the rest of a batch's exit after Ctrl-C). Under a profiler,
    coverage or a debugger, the interpreter exits as usual.
    """
    code = main()
    if sys.getprofile() is not None or sys.gettrace() is not None:
        sys.exit(code)   # a profiler, coverage or a debugger writes its results at exit
    threading_shutdown = getattr(threading, "_shutdown", None)
    try:
        if threading_shutdown is not None:
            threading_shutdown()     # what the interpreter does first: join running threads
        atexit._run_exitfuncs()
        for stream in (sys.stdout, sys.stderr):
            stream.flush()
    except BrokenPipeError:           # a reader that went away: nothing more to say
        pass
    except Exception:                 # anything odd: the interpreter's own exit
        sys.exit(code)
    os._exit(code)


if __name__ == "__main__":
    entry()
