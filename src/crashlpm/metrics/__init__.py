"""Crash-pulse metrics (spec section 3): pure functions over sampled arrays.

Conventions: time in s, acceleration in m/s^2 of vehicle x (forward
positive, so a frontal crash pulse is negative), speeds in m/s; results in
the units their names say. Every result in g uses
:data:`crashlpm.units.G` = 9.80665 m/s^2 (a ``gravity`` option changes it,
e.g. to the 9.81 that EN 1317-1 and Euro NCAP write). Undefined metrics are
NaN with a note, bad arrays raise :class:`crashlpm.errors.InputError`.

========================  ==================================================
function                  standard
========================  ==================================================
:func:`crush`             Cm, tm, rebound, delta-V, restitution (Huang 2002)
:func:`peak_acceleration` largest ``|a|``
:func:`clip3ms`           3 ms clip, cumulative (FMVSS No. 208) or continuous
:func:`olc`               OLC (Euro NCAP MPDB protocol v1.0 / Kübler 2008)
:func:`asi`               ASI (EN 1317-1:2010), class by EN 1317-2:2010
:func:`thiv`              THIV and PHD (EN 1317-1:2010)
:func:`hic`               HIC15 / HIC36 (FMVSS No. 208, SAE J885)
:func:`barrier_metrics`   permanent crush, peak barrier force (model runs)
:func:`iso18571`          ISO/TS 18571 rating (corridor, phase, magnitude, slope)
:func:`pulse_metrics`     all vehicle metrics, spec keys
:func:`head_metrics`      HIC15, HIC36, peak and 3 ms clip of a head
========================  ==================================================

:func:`occupant_restraint_metrics`: a restrained occupant against its vehicle
(chest peak and 3 ms clip, restraint onset, slack taken up, excursion).
"""

from ..metricspec import BARRIER_KEYS, METRICS, MetricSpec
from ..metricspec import METRIC_KEYS as _ROW_KEYS
from .acceleration import Clip, Peak, clip3ms, peak_acceleration
from .barrier import BarrierMetrics, barrier_metrics, permanent_crush
from .head import HIC, hic, hic15, hic36, resultant
from .kinematics import CrushMetrics, crush
from .missed import MetricMiss, missed_metrics
from .occupant import OLC, THIV, olc, thiv
from .rating import ISO18571Rating, iso18571
from .restraint import OccupantRestraintMetrics, occupant_restraint_metrics
from .severity import ASI, ASI_CLASSES, ASI_LIMITS_G, asi, asi_class
from .summary import HeadMetrics, PulseMetrics, head_metrics, pulse_metrics

#: the spec's metric keys, in its order (``PulseMetrics.to_dict`` has them all), as
#: crashlpm.metricspec declares them
METRIC_KEYS = (*_ROW_KEYS, *BARRIER_KEYS)

__all__ = [
    "MetricMiss",
    "missed_metrics",
    "METRIC_KEYS",
    "METRICS",
    "MetricSpec",
    "PulseMetrics",
    "pulse_metrics",
    "BarrierMetrics",
    "barrier_metrics",
    "permanent_crush",
    "ISO18571Rating",
    "iso18571",
    "HeadMetrics",
    "head_metrics",
    "CrushMetrics",
    "crush",
    "Peak",
    "Clip",
    "peak_acceleration",
    "clip3ms",
    "OLC",
    "THIV",
    "olc",
    "thiv",
    "OccupantRestraintMetrics",
    "occupant_restraint_metrics",
    "ASI",
    "ASI_CLASSES",
    "ASI_LIMITS_G",
    "asi",
    "asi_class",
    "HIC",
    "hic",
    "hic15",
    "hic36",
    "resultant",
]
