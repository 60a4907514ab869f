"""crashlpm: lumped-parameter crash models, from a crash test to predictions.

The front door (each name imported on first use, so ``import crashlpm`` and
``crashlpm --help`` stay light)::

    import crashlpm
    fit = crashlpm.calibrate("embedded:demo", "kelvin-piecewise", channel=1)
    pred = fit.predict(speeds_kmh=[40, 48, 56, 64, 72])   # crashlpm.predict(fit, ...)
    fit.save("fit.json"); fit.report("fit.html")
    fit = crashlpm.load_fit("fit.json")

``open_test`` (read a test), ``get_model`` (a model by name),
``calibrate`` (a test to a :class:`Fit`), ``predict`` (a fit at other
speeds and masses), ``collide`` (two barrier fits head-on), ``load_fit``
and ``Fit``. See ``docs/api.md``.

The package is layered, lowest first: ``units``/``errors`` -> ``signals`` ->
``io`` -> ``models`` -> ``metrics`` -> ``analysis`` -> ``calibrate`` ->
``predict`` -> ``report`` -> ``batch`` -> ``cli``. Everything inside is in SI
units.
"""

import importlib

from ._lazy import lazy_names

__version__ = "0.1.0"

__all__ = ["__version__", "open_test", "get_model", "calibrate", "predict", "collide",
           "load_fit", "Fit"]

_LAZY = {"open_test": "io", "get_model": "models", "load_fit": "calibrate.result",
         "Fit": "calibrate.result"}

_lazy_getattr, __dir__ = lazy_names(__name__, _LAZY, globals())


def __getattr__(name: str):
    # calibrate, predict and collide are subpackages that are called as their front doors
    # (a subpackage becomes an attribute of its parent once imported, so the name
    # has to be the package; see crashlpm.calibrate.__init__)
    if name in ("calibrate", "predict", "collide"):
        return importlib.import_module(f"{__name__}.{name}")
    return _lazy_getattr(name)
