"""Messages spelt as the user spelt the request: ``--mass-kg`` on the command line,
``mass_kg`` in Python, the manifest's key in a batch.

The code that checks a request names a field with :func:`spell`; a front door
that spells fields otherwise says so for the duration of the call
(:func:`spelled_as`). Below every layer: the standard library only.

>>> spell("mass_kg")
'mass_kg'
>>> with spelled_as({"mass_kg": "--mass-kg"}):
...     spell("mass_kg")
'--mass-kg'
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping
from contextvars import ContextVar

__all__ = ["spell", "spelled_as"]

_NAMES: ContextVar[Mapping[str, str] | None] = ContextVar("crashlpm_spelling", default=None)


def spell(name: str) -> str:
    """``name`` (an API keyword) as the current front door spells it."""
    return (_NAMES.get() or {}).get(name, name)


@contextlib.contextmanager
def spelled_as(names: Mapping[str, str]) -> Iterator[None]:
    """Spell the API keywords of ``names`` as its values while the block runs."""
    token = _NAMES.set(dict(names))
    try:
        yield
    finally:
        _NAMES.reset(token)
