"""Text files of test data: encoding detection and numeric tables.

Crash-test files come from many labs and tools: ASCII, UTF-8 with or
without a byte-order mark, ISO-8859-1 or Windows-1252. :func:`decode_bytes`
detects the encoding instead of assuming one; :func:`read_text` opens a file
and turns every way of not being readable text into a
:class:`~crashlpm.errors.FormatError` naming the file.

:func:`parse_table` reads whitespace- or delimiter-separated numeric columns
fast (one C-level pass of :func:`numpy.loadtxt` over a pre-screened text)
and, when anything is wrong, re-reads the text line by line to report the
first offending line (1-based) and what was expected.
"""

from __future__ import annotations

import codecs
import errno
import io
import math
import os
import re
import stat
from pathlib import Path

import numpy as np

from ..errors import FormatError

__all__ = ["detect_encoding", "decode_bytes", "path_kind", "locate_file", "read_bytes",
           "read_text", "parse_table", "to_si"]

_BOMS = (
    (codecs.BOM_UTF32_LE, "utf-32"),
    (codecs.BOM_UTF32_BE, "utf-32"),
    (codecs.BOM_UTF8, "utf-8-sig"),
    (codecs.BOM_UTF16_LE, "utf-16"),
    (codecs.BOM_UTF16_BE, "utf-16"),
)


def detect_encoding(data: bytes) -> str:
    """The codec name to decode ``data`` with.

    Order of preference: a byte-order mark (UTF-8/16/32), strict UTF-8
    (which covers ASCII), then, for data with NUL bytes (UTF-16/32 without a
    mark), charset-normalizer's best guess; otherwise Windows-1252, and
    ISO-8859-1 for the five bytes Windows-1252 leaves undefined.

    Returns
    -------
    str
        ``"ascii"``, ``"utf-8"``, ``"utf-8-sig"``, ``"utf-16"``, ``"utf-32"``,
        ``"cp1252"``, ``"latin-1"`` or a name charset-normalizer gives.
    """
    for bom, name in _BOMS:
        if data.startswith(bom):
            return name
    try:
        data.decode("utf-8")
    except UnicodeDecodeError:
        pass
    else:
        return "ascii" if data.isascii() else "utf-8"
    if b"\x00" in data:
        guess = _charset_normalizer_guess(data)
        if guess is not None:
            return guess
    try:
        data.decode("cp1252")
    except UnicodeDecodeError:
        return "latin-1"
    return "cp1252"


def _charset_normalizer_guess(data: bytes) -> str | None:
    try:
        from charset_normalizer import from_bytes
    except ImportError:  # pragma: no cover - a declared dependency
        return None
    best = from_bytes(data).best()
    return None if best is None else str(best.encoding)


def decode_bytes(data: bytes, *, path: str | os.PathLike[str] | None = None) -> str:
    """Decode a file's bytes to text, detecting the encoding.

    Parameters
    ----------
    data : bytes
        The file's content.
    path : str or PathLike, optional
        The file, for error messages.

    Returns
    -------
    str
        The text, without a byte-order mark.

    Raises
    ------
    FormatError
        if the bytes are not text in any encoding tried (binary data with
        NUL bytes, a broken UTF-16 file).
    """
    name = detect_encoding(data)
    try:
        text = data.decode(name)
    except (UnicodeDecodeError, LookupError) as exc:
        raise FormatError(f"cannot decode the file as {name} text ({exc})", path=path) from None
    if "\x00" in text:
        raise FormatError("binary data (NUL characters), not a text file", path=path)
    return text


def path_kind(path: str | os.PathLike[str]) -> str | None:
    """``"file"``, ``"folder"``, ``"other"`` (device, pipe, socket) or None (nothing
    there); FormatError naming the path if the system cannot look at it (a name
    too long, a loop of symbolic links, no permission)."""
    p = Path(path)
    try:
        mode = p.stat().st_mode
    except ValueError:  # an embedded NUL: no file has that name
        return None
    except OSError as exc:
        if exc.errno in (errno.ENOENT, errno.ENOTDIR):
            return None
        raise FormatError(f"cannot look at the path ({exc.strerror or exc})", path=p) from None
    if stat.S_ISDIR(mode):
        return "folder"
    return "file" if stat.S_ISREG(mode) else "other"


def locate_file(path: str | os.PathLike[str], suffix: str, what: str, *, expected: str) -> Path:
    """The ``*suffix`` file a reader was given, or the one in the folder it was given.

    ``what`` names such files in messages (``"*.EV5 header file"``), ``expected``
    the file a user should give (``"EV5 header file (*.EV5)"``). A folder
    with several such files is accepted when exactly one is named like the folder;
    otherwise FormatError lists them.
    """
    p = Path(path)
    kind = path_kind(p)
    if kind is None:
        raise FormatError("no such file or folder", path=p)
    if kind != "folder":
        if kind != "file" or p.suffix.lower() != suffix:
            raise FormatError(f"expected an {expected} or its folder", path=p)
        return p
    found = sorted(q for q in p.iterdir() if q.suffix.lower() == suffix and q.is_file())
    if not found:
        raise FormatError(f"no {what} in the folder", path=p)
    if len(found) > 1:
        same = [q for q in found if q.stem.lower() == p.name.lower()]
        if len(same) != 1:
            names = ", ".join(q.name for q in found)
            raise FormatError(f"several {what}s ({names}); give one of them", path=p)
        return same[0]
    return found[0]


def read_bytes(path: str | os.PathLike[str]) -> bytes:
    """A file's bytes; FormatError (naming it) if missing, a folder, not a
    regular file, unreadable or empty."""
    p = Path(path)
    kind = path_kind(p)
    if kind is None:
        raise FormatError("no such file", path=p)
    if kind == "folder":
        raise FormatError("is a folder, expected a file", path=p)
    if kind == "other":
        raise FormatError("not a regular file (a device, pipe or socket)", path=p)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise FormatError(f"cannot read the file ({exc.strerror or exc})", path=p) from None
    if not data:
        raise FormatError("the file is empty", path=p)
    return data


def read_text(path: str | os.PathLike[str]) -> str:
    """Read a text file, detecting its encoding (see :func:`decode_bytes`).

    Raises
    ------
    FormatError
        naming the file if it is missing, a folder, unreadable, empty or not
        text.
    """
    return decode_bytes(read_bytes(path), path=path)


# -- numeric tables -------------------------------------------------------------

# a text with any byte outside this set goes to the line-by-line reader,
# which reports the exact problem; inside it numpy.loadtxt and Python agree.
_PLAIN = b"0123456789eE+-. \t\n,;"
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\Z")
_NONFINITE = re.compile(r"[+-]?(?:nan|inf|infinity)\Z", re.IGNORECASE)


def _normalise_newlines(text: str) -> str:
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    return text


def parse_table(
    text: str,
    *,
    path: str | os.PathLike[str] | None = None,
    ncols: int | None = None,
    delimiter: str | None = None,
    first_line: int = 1,
    min_rows: int = 2,
    increasing: int | None = None,
    what: str = "row",
) -> np.ndarray:
    """Numeric columns of a text, validated.

    Blank lines are skipped (they still count for line numbers).

    Parameters
    ----------
    text : str
        The data lines.
    path : str or PathLike, optional
        The file, for error messages.
    ncols : int, optional
        Columns every row must have; by default the first row decides.
    delimiter : str, optional
        Column separator; None for any run of spaces/tabs.
    first_line : int
        Line number of the first line of ``text`` in its file (1-based).
    min_rows : int
        Fewest rows accepted.
    increasing : int, optional
        Index of a column that must increase strictly (the time column).
    what : str
        How a row is called in messages (``"sample"``).

    Returns
    -------
    ndarray, shape (n_rows, ncols)
        Finite float64 values.

    Raises
    ------
    FormatError
        with the file and the 1-based line of the first problem: no data,
        too few rows, wrong number of columns, a value that is not a number,
        a NaN or infinite value, or the ``increasing`` column not increasing
        (or spanning more than a float holds).
    """
    text = _normalise_newlines(text)
    table = _fast(text, ncols=ncols, delimiter=delimiter)
    if table is not None and _acceptable(table, ncols, min_rows, increasing):
        return table
    return _slow(
        text,
        path=path,
        ncols=ncols,
        delimiter=delimiter,
        first_line=first_line,
        min_rows=min_rows,
        increasing=increasing,
        what=what,
    )


def _fast(text: str, *, ncols: int | None, delimiter: str | None) -> np.ndarray | None:
    if delimiter is not None and delimiter not in (",", ";", "\t"):
        return None
    try:
        data = text.encode("ascii")
    except UnicodeEncodeError:
        return None
    if data.translate(None, _PLAIN) or not data.strip():
        return None
    try:
        table = np.loadtxt(
            io.StringIO(text), dtype=float, delimiter=delimiter, comments=None, ndmin=2
        )
    except (ValueError, TypeError, IndexError):
        return None
    return table


def _acceptable(table: np.ndarray, ncols, min_rows, increasing) -> bool:
    if table.ndim != 2 or table.shape[0] < max(min_rows, 1):
        return False
    if ncols is not None and table.shape[1] != ncols:
        return False
    if not np.isfinite(table).all():
        return False
    if increasing is not None:
        if table.shape[1] <= increasing:
            return False
        with np.errstate(over="ignore", invalid="ignore"):
            if table.shape[0] > 1 and not (np.diff(table[:, increasing]) > 0).all():
                return False
            if not np.isfinite(table[-1, increasing] - table[0, increasing]):
                return False
    return True


def _slow(text, *, path, ncols, delimiter, first_line, min_rows, increasing, what) -> np.ndarray:
    rows: list[list[float]] = []
    lines: list[int] = []
    for number, line in enumerate(text.split("\n"), start=first_line):
        stripped = line.strip()
        if not stripped:
            continue
        if delimiter is None:
            fields = stripped.split()
        else:
            fields = [f.strip() for f in stripped.split(delimiter)]
        if ncols is None:
            ncols = len(fields)
        if len(fields) != ncols:
            raise FormatError(
                f"expected {ncols} column{'s' if ncols != 1 else ''}, found {len(fields)}"
                f" ({_show(stripped)})",
                path=path,
                line=number,
            )
        values = _row_values(fields, delimiter, path=path, line=number)
        if increasing is not None and rows and ncols > increasing:
            _check_time(values[increasing], rows, lines, increasing, path=path, line=number)
        rows.append(values)
        lines.append(number)
    if not rows:
        raise FormatError("no data lines", path=path)
    if len(rows) < min_rows:
        raise FormatError(
            f"{len(rows)} {what}{'s' if len(rows) != 1 else ''}, need at least {min_rows}",
            path=path,
            line=lines[-1],
        )
    return np.array(rows, dtype=float).reshape(len(rows), ncols)



def _row_values(fields: list[str], delimiter, *, path, line: int) -> list[float]:
    """A row's fields as finite numbers; a field that is not one fails with its column."""
    values = []
    for k, field in enumerate(fields, start=1):
        if _NUMBER.match(field):
            value = float(field)
        elif _NONFINITE.match(field):
            raise FormatError(
                f"column {k}: value {field!r} is not finite", path=path, line=line
            )
        else:
            hint = ""
            if "," in field and delimiter != ",":
                hint = " (a decimal comma? use '.' as the decimal separator)"
            raise FormatError(
                f"column {k}: {_show(field)} is not a number{hint}", path=path, line=line
            )
        if not np.isfinite(value):
            raise FormatError(
                f"column {k}: value {field!r} overflows (not finite)", path=path, line=line
            )
        values.append(value)
    return values


def _check_time(value: float, rows: list[list[float]], lines: list[int], increasing: int, *,
                path, line: int) -> None:
    """The time ``value`` of a row after ``rows``: later than the previous row's, and
    within a finite span of the first row's."""
    prev = rows[-1][increasing]
    if not value > prev:
        kind = "repeats" if value == prev else "goes backwards"
        raise FormatError(
            f"column {increasing + 1} (time) {kind}: {value:.9g} after "
            f"{prev:.9g} on line {lines[-1]}; it must increase strictly",
            path=path,
            line=line,
        )
    if not math.isfinite(value - rows[0][increasing]):
        raise FormatError(
            f"column {increasing + 1} (time): {value:.9g} is too far from "
            f"the first time {rows[0][increasing]:.9g} (line {lines[0]}): the time "
            "span overflows",
            path=path,
            line=line,
        )


def to_si(
    table: np.ndarray,
    column: int,
    factor: float,
    *,
    text: str,
    path: str | os.PathLike[str] | None = None,
    first_line: int = 1,
) -> np.ndarray:
    """Column ``column`` (0-based) of :func:`parse_table`'s result for ``text``
    times ``factor`` (file unit to SI, 9.80665 for g), checked to stay finite.

    Raises
    ------
    FormatError
        with the line of the first value that overflows in SI (above 1.8e307 g).
    """
    with np.errstate(over="ignore", invalid="ignore"):
        values = table[:, column] * factor
    bad = ~np.isfinite(values)
    if bad.any():
        row = int(np.argmax(bad))
        raise FormatError(
            f"column {column + 1}: value {table[row, column]:.9g} overflows once converted "
            f"to SI (x {factor:g})",
            path=path,
            line=_row_line(text, row, first_line),
        )
    return values


def _row_line(text: str, row: int, first_line: int) -> int | None:
    """The line number of the ``row``-th data (non-blank) line of ``text``."""
    k = -1
    for number, line in enumerate(_normalise_newlines(text).split("\n"), start=first_line):
        if line.strip():
            k += 1
            if k == row:
                return number
    return None


def _show(s: str, limit: int = 40) -> str:
    return repr(s if len(s) <= limit else s[:limit] + "...")
