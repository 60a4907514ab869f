"""Finding the files of an ISO-MME test folder (see :mod:`crashlpm.io.isomme`)."""

from __future__ import annotations

from pathlib import Path

from ..errors import FormatError
from .text import decode_bytes, read_text

__all__ = ["_find", "_head"]


def _find(folder: Path, name: str) -> Path | None:
    """``folder/name`` matched case-insensitively."""
    if not folder.is_dir():
        return None
    want = name.lower()
    return next((p for p in sorted(folder.iterdir()) if p.name.lower() == want), None)


def _head(path: Path, limit: int = 1 << 16) -> str:
    """The first bytes of a file, decoded (for its header only)."""
    if not path.is_file():
        raise FormatError("no such file", path=path)
    with open(path, "rb") as fh:
        data = fh.read(limit)
    if not data:
        raise FormatError("the file is empty", path=path)
    if len(data) == limit and b"\n" in data:
        try:
            return decode_bytes(data[: data.rindex(b"\n")], path=path)
        except FormatError:  # the cut split a character (UTF-16/32 big-endian): read all
            return read_text(path)
    return decode_bytes(data, path=path)


