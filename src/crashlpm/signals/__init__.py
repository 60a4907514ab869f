"""Signal conditioning: checks, filters (SAE J211 CFC, seed FIR), bias,
resampling, contact detection and integration. numpy/scipy only.

The conditioning and filter names are imported from their modules on first use: scipy.signal (the
filters) and scipy.interpolate (resampling) take most of a second to load, and
a command that filters nothing does not need them.
"""

from .._lazy import lazy_names

# eager: light, and ``integrate`` is both a submodule and its function, which
# must be the package's attribute once the submodule is imported
from .checks import as_series, uniform_step
from .integrate import Kinematics, cumulative, integrate

__all__ = [
    "as_series",
    "uniform_step",
    "ConditionedPulse",
    "Contact",
    "condition",
    "detect_contact",
    "remove_bias",
    "resample",
    "CFC_CLASSES",
    "apply_filter",
    "cfc_coefficients",
    "cfc_filter",
    "filter_name",
    "fir_kaiser_taps",
    "fir_lowpass",
    "parse_filter",
    "Kinematics",
    "cumulative",
    "integrate",
]

_LAZY = {
    "ConditionedPulse": "conditioning", "Contact": "conditioning", "condition": "conditioning",
    "detect_contact": "conditioning", "remove_bias": "conditioning", "resample": "conditioning",
    "CFC_CLASSES": "filters", "apply_filter": "filters", "cfc_coefficients": "filters",
    "cfc_filter": "filters", "filter_name": "filters", "fir_kaiser_taps": "filters",
    "fir_lowpass": "filters", "parse_filter": "filters",
}

__getattr__, __dir__ = lazy_names(__name__, _LAZY, globals())
