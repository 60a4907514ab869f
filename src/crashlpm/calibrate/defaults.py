"""Defaults of calibration, in a module of their own so that the command
line can show them without importing the optimizers."""

#: default optimizer: see docs/calibration.md for the measurements behind it
DEFAULT_OPTIMIZER = "de+lsq"
#: default model of ``calibrate`` and ``crashlpm fit``: chosen on the choose subset of
#: the validation references, for its speed predictions (docs/validation.md)
DEFAULT_MODEL = "front-structure"
DEFAULT_OBJECTIVE = "nsse"
DEFAULT_WINDOW = "contact-tm"
#: the filter of a fit's test channels: each channel's SAE J211-1 class (CFC 60 for
#: vehicle structure, 180 for a chest, 600 for an engine block, 1000 for a head)
DEFAULT_FILTER = "auto"
#: named rules beyond the ends of piecewise lines (:mod:`crashlpm.calibrate.rules`)
EXTRAPOLATIONS = ("linear-floor", "linear", "hold")
#: the default rule beyond the lines' ends (the rules module says why)
DEFAULT_EXTRAPOLATION = "linear-floor"
