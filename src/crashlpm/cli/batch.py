"""``crashlpm batch MANIFEST [--scheduler ADDRESS] [--workers N]``: many fits and predictions.

Runs every ``[[fit]]``, its predictions and every ``[[study]]`` of a TOML
manifest, in this process or as Dask tasks (by default whichever repays:
:func:`crashlpm.batch.executors.choose`; the output says which and why), and
records each in the SQLite catalog (default ``crashlpm.sqlite`` beside the
manifest). A second run skips what is done.
This process reads the tests; the workers get the conditioned pulses with
their tasks. ``--scheduler tls://...`` with ``--tls-ca/--tls-cert/--tls-key``
(or Dask's TLS configuration) for a secured cluster.
Progress on stderr (counts, rate, ETA); a summary table at the end. Exit
0, 1 when a task failed (the failures are listed), 2 for a bad manifest or
option, 130 when interrupted (the catalog keeps every finished task).
"""

from __future__ import annotations

import argparse
import sys

from .common import check_output, format_table, positive_float, print_json, whole_number
from .help_text import ExamplesFormatter, examples

__all__ = ["add_parser", "run"]


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "batch", help="run the fits, predictions and studies of a manifest",
        description="Run every fit, prediction and parameter study of a TOML manifest, in "
        "this process or on Dask workers, and record the results in a SQLite catalog; a "
        "second run resumes.",
        formatter_class=ExamplesFormatter, epilog=examples(
        "crashlpm batch examples/batch-demo.toml --workers 2",
        "crashlpm batch manifest.toml --workers 0 --catalog runs.sqlite"))
    p.add_argument("manifest", metavar="MANIFEST", help="TOML manifest (see docs/batch.md)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="address of a running Dask scheduler, e.g. tcp://host:8786 or "
                   "tls://host:8786 (default: worker processes on this machine, listening "
                   "on 127.0.0.1 only)")
    p.add_argument("--workers", type=whole_number(0), metavar="N",
                   help="local worker processes; 0 runs the tasks in this process, without "
                   "Dask (default: this process for fewer than 8 fits and study chunks, "
                   "else one worker per CPU; the output says which)")
    p.add_argument("--tls-ca", metavar="FILE",
                   help="CA certificate for a tls:// scheduler (with --tls-cert, --tls-key; "
                   "default: Dask's distributed.comm.tls configuration)")
    p.add_argument("--tls-cert", metavar="FILE", help="this client's TLS certificate")
    p.add_argument("--tls-key", metavar="FILE", help="this client's TLS private key")
    p.add_argument("--timeout", type=positive_float, default=10.0, metavar="S",
                   help="seconds to try to reach --scheduler (default 10)")
    p.add_argument("--catalog", metavar="PATH",
                   help="SQLite catalog (default crashlpm.sqlite beside the manifest)")
    p.add_argument("--force", action="store_true", help="run every task again, done or not")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    return p


def _duration(s: float | None) -> str:
    if s is None:
        return "?"
    s = max(0.0, s)
    if s < 60:
        return f"{s:.0f} s"
    if s < 3600:
        return f"{int(s // 60)} min {int(s % 60):02d} s"
    return f"{int(s // 3600)} h {int(s % 3600 // 60):02d} min"


class ProgressBar:
    """One line on stderr: a bar, counts, rate and ETA (rewritten on a terminal;
    on a log file, a line every tenth of the work)."""

    def __init__(self, stream, *, width: int = 24) -> None:
        self.stream, self.width = stream, width
        self.tty = stream.isatty()
        self.shown = False
        self.next_tenth = 1

    def __call__(self, p) -> None:
        frac = p.finished / p.total if p.total else 1.0
        if not self.tty:
            if frac * 10 + 1e-9 < self.next_tenth and p.finished < p.total:
                return
            self.next_tenth = int(frac * 10) + 1
        fill = round(frac * self.width)
        rate = p.rate_per_s or 0.0
        failed = f", {p.failed} failed" if p.failed else ""
        line = (f"batch [{'#' * fill}{'.' * (self.width - fill)}] {p.finished}/{p.total}"
                f"{failed}, {rate:.2f} tasks/s, {_duration(p.elapsed_s)} elapsed, "
                f"ETA {_duration(p.eta_s)}")
        if self.tty:
            self.stream.write("\r" + line + " ")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown and self.tty:
            self.stream.write("\n")
            self.stream.flush()


def run(args: argparse.Namespace) -> int:
    from ..batch.runner import BatchInterrupted, run_batch

    if args.catalog:
        check_output(args.catalog, option="--catalog")
    bar = None if args.quiet else ProgressBar(sys.stderr)
    try:
        summary = run_batch(args.manifest, catalog=args.catalog, workers=args.workers,
                            scheduler=args.scheduler, force=args.force, progress=bar,
                            connect_timeout_s=args.timeout,
                            tls={"ca": args.tls_ca, "cert": args.tls_cert, "key": args.tls_key})
    except BatchInterrupted as exc:
        if bar is not None:
            bar.close()
            bar = None
        print(f"crashlpm batch: {exc}", file=sys.stderr)
        return exc.exit_code
    finally:
        if bar is not None:
            bar.close()
    if args.json:
        print_json(summary.to_dict())
    else:
        rows = [[kind, c["total"], c["skipped"], c["done"], c["failed"]]
                for kind, c in summary.counts.items() if c["total"]]
        print(format_table(["task", "total", "skipped (done before)", "done", "failed"], rows))
        rate = summary.tasks_per_s
        choice = summary.choice
        where = ("in this process" if choice is not None and choice.mode == "in-process"
                 else f"on {summary.workers}")
        print(f"{summary.ran} tasks ran in {summary.elapsed_s:.1f} s {where}"
              + (f" ({rate:.2f} tasks/s)" if rate else "") + f"; catalog {summary.catalog}")
        if choice is not None:
            print(f"where: {choice.reason}")
        for path in summary.surfaces:
            print(f"response surface written to {path}")
        for note in summary.notes:
            print(f"note: {note}")
        if summary.failures:
            print(f"{len(summary.failures)} task(s) failed:")
            for f in summary.failures:
                print(f"  {f['kind']} {f['name']}: {f['error']}")
    return 1 if summary.failures else 0
