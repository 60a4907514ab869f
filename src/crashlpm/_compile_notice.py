"""A line on the terminal when crashlpm's simulation kernels are compiled.

numba compiles a kernel the first time it runs on a machine (tens of
seconds for the one-mass kernel) and keeps it in its disk cache
(``cache=True``) for every later process. Without a word, that first run looks
hung. :func:`install` registers a listener for numba's ``numba:compile``
event, which numba sends only when it compiles (a kernel loaded from the cache
sends none), and the listener prints one line on stderr before the first
compilation of a crashlpm kernel in the process::

    crashlpm: compiling the simulation kernels, once per machine (...)

It prints only when stderr is a terminal: a pipe, a log or a test that
reads stderr gets exactly what it got before. The kernel modules' users call
:func:`install` once numba is imported (installing imports
``numba.core.event``).
"""

from __future__ import annotations

import sys

__all__ = ["install", "MESSAGE"]

MESSAGE = ("crashlpm: compiling the simulation kernels, once per machine (numba; about "
           "half a minute, later runs load them from its cache)")

_state = {"installed": False, "said": False}


def _ours(event) -> bool:
    data = getattr(event, "data", None) or {}
    func = getattr(data.get("dispatcher"), "py_func", None)
    return str(getattr(func, "__module__", "")).startswith("crashlpm.")


def _say(stream) -> None:
    _state["said"] = True
    try:
        if stream.isatty():
            print(MESSAGE, file=stream, flush=True)
    except (AttributeError, OSError, ValueError):  # a closed or odd stream: stay silent
        pass


def install(stream=None) -> None:
    """Register the listener (once per process); ``stream`` defaults to
    ``sys.stderr`` at the time of the compilation."""
    if _state["installed"]:
        return
    from numba.core import event

    class _Notice(event.Listener):
        def on_start(self, ev) -> None:
            if not _state["said"] and _ours(ev):
                _say(stream or sys.stderr)

        def on_end(self, ev) -> None:
            pass

    event.register("numba:compile", _Notice())
    _state["installed"] = True
