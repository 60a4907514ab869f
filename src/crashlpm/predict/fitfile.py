"""Former home of the fit file's readers; removed in crashlpm 0.3.

The fit file and its checks belong to calibration: :mod:`crashlpm.calibrate.fitfile`
(``read_fit``, ``load_parameters``, ``positive_number``) and
:mod:`crashlpm.calibrate.result` (``Fit``, ``load_fit``). Importing this module
warns (FutureWarning) and gives the same names.
"""

from __future__ import annotations

import warnings

from ..calibrate.fitfile import load_parameters, positive_number, read_fit
from ..calibrate.result import Fit, load_fit

__all__ = ["load_parameters", "positive_number", "load_fit", "read_fit", "Fit"]

FitInput = Fit

warnings.warn("crashlpm.predict.fitfile is crashlpm.calibrate.fitfile and "
              "crashlpm.calibrate.result; this module is removed in crashlpm 0.3",
              FutureWarning, stacklevel=2)
