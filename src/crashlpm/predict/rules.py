"""Former home of the extrapolation rules; removed in crashlpm 0.3.

The rules live one layer down (:mod:`crashlpm.calibrate.rules`), so that one
run of a model, a prediction, a report and a fit's ``simulate`` apply the
same rule with the same default. Importing this module warns (FutureWarning)
and gives the same names.
"""

from __future__ import annotations

import warnings

from ..calibrate.rules import *  # noqa: F403  (the same names, for old imports)
from ..calibrate.rules import __all__  # noqa: F401

warnings.warn("crashlpm.predict.rules is crashlpm.calibrate.rules; this module is removed "
              "in crashlpm 0.3", FutureWarning, stacklevel=2)
