"""The end of a command's ``--help``: one or two examples, kept as written.

argparse re-wraps a parser's description and epilog alike;
:class:`ExamplesFormatter` keeps the lines of an epilog made by
:func:`examples` as they are (each example on its own line) and wraps the
rest as argparse does.
"""

from __future__ import annotations

import argparse

__all__ = ["ExamplesFormatter", "examples"]

_HEAD = "examples:\n"


def examples(*lines: str) -> str:
    """An epilog of example command lines, one per line (``$ `` before each)."""
    return _HEAD + "\n".join(f"  $ {line}" for line in lines)


class ExamplesFormatter(argparse.HelpFormatter):
    """argparse's formatter, but an :func:`examples` epilog keeps its lines."""

    def _fill_text(self, text, width, indent):
        if text.startswith(_HEAD):
            return "\n".join(indent + line for line in text.splitlines())
        return super()._fill_text(text, width, indent)
