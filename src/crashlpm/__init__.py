"""crashlpm: lumped-parameter crash models, from a crash test to predictions.

The front door (each name imported on first use, so ``import crashlpm`` and
``crashlpm --help`` stay light)::

    import crashlpm
    fit = crashlpm.calibrate("embedded:demo", channel=1)   # front-structure, de+lsq
    pred = fit.predict(speeds_kmh=[40, 48, 56, 64, 72])   # crashlpm.predict(fit, ...)
    fit.save("fit.json"); fit.report("fit.html")
    fit = crashlpm.load_fit("fit.json")

``open_test`` (read a test), ``get_model`` (a model by name),
``calibrate`` (a test to a :class:`Fit`), ``predict`` (a fit at other
speeds and masses), ``collide`` (two barrier fits head-on), ``load_fit``
and ``Fit``. ``calibrate`` and ``predict`` are plain functions
(``help(crashlpm.calibrate)``, ``inspect.signature``); their packages are
``crashlpm.calibrate`` and ``crashlpm.predict`` for imports (``from
crashlpm.calibrate import request``). See ``docs/api.md``.

The package is layered, lowest first: ``units``/``errors`` -> ``signals`` ->
``io`` | ``models`` | ``metrics`` -> ``analysis`` -> ``calibrate`` ->
``predict`` -> ``collide`` -> ``report`` -> ``batch`` -> ``cli``. Everything
inside is in SI units.
"""

import importlib
import sys

from ._lazy import lazy_names

__version__ = "0.1.0"

__all__ = ["__version__", "open_test", "get_model", "calibrate", "predict", "collide",
           "load_fit", "Fit"]

_LAZY = {"open_test": "io", "get_model": "models", "load_fit": "calibrate.result",
         "Fit": "calibrate.result"}

_lazy_getattr, __dir__ = lazy_names(__name__, _LAZY, globals())


def __getattr__(name: str):
    # collide is a subpackage called as its front door (see crashlpm.collide)
    if name == "collide":
        return importlib.import_module(f"{__name__}.collide")
    return _lazy_getattr(name)


# The front doors calibrate and predict are functions. Python makes an imported
# subpackage an attribute of its parent once, when it is first imported, so the two
# packages are imported here (light: their names load on first use) and their names
# then bound to the functions.
importlib.import_module(f"{__name__}.calibrate")
importlib.import_module(f"{__name__}.predict")
calibrate = importlib.import_module(f"{__name__}.calibrate.front").calibrate
predict = sys.modules[f"{__name__}.predict"].predict
