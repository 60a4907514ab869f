"""Vehicle-to-vehicle prediction from two barrier fits: ``crashlpm.collide``.

A crash lab has each car's full-width barrier test; :func:`collide` puts
two barrier fits head-on, each car's calibrated front in series with the
other's through a massless interface (:mod:`crashlpm.models.collision`),
and returns a :class:`Collision`: each car's time history and metrics (its
delta-V, its own crush, its peak), the mutual ones, a band from both fits'
members and each car's model-form allowance, and warnings. The package may
be called as that function: ``crashlpm.collide(fit_a, fit_b, ...)``.
"""

from __future__ import annotations

import sys
import types

from .._lazy import lazy_names

__all__ = ["collide", "Collision", "CollisionVehicle"]

_LAZY = {"collide": "run", "Collision": "result", "CollisionVehicle": "result"}

__getattr__, __dir__ = lazy_names(__name__, _LAZY, globals())


class _CallablePackage(types.ModuleType):
    """The package and, called, :func:`crashlpm.collide.run.collide` (Python makes a
    package's submodule an attribute of its parent, so one name must be both)."""

    def __call__(self, *args, **kwargs):
        return self.collide(*args, **kwargs)


sys.modules[__name__].__class__ = _CallablePackage
