"""Extrapolation rules of the piecewise lines (kept here for old imports).

The rules live one layer down (:mod:`crashlpm.calibrate.rules`), so
that one run of a model, a prediction, a report and a fit's ``simulate``
apply the same rule with the same default.
"""

from __future__ import annotations

from ..calibrate.rules import *  # noqa: F403  (the same names, for old imports)
from ..calibrate.rules import __all__  # noqa: F401
