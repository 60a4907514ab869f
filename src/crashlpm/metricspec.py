"""The pulse metrics crashlpm reports, each declared once: key, name, unit, domain.

A metric is declared here the way a model declares its parameters
(:class:`crashlpm.models.params.ParameterSpec`): its JSON key (the spec's
names, stable), what a person reads (name, symbol, unit), the range its value
can physically take for a frontal pulse, and the kinds of channel whose pulse
has it. Tables, the command line, the report, the catalog and the band's
physical domain all read this one declaration; none keeps a list of its own.

This module sits beside :mod:`crashlpm.units` at the bottom of the layers, so
that every layer may read it; it imports nothing of crashlpm.

Examples
--------
>>> from crashlpm.metricspec import METRICS, clip_band
>>> METRICS["max_crush_m"].heading
'Cm (m)'
>>> clip_band("peak_accel_g", -7.2, 31.0)
(0.0, 31.0, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, make_dataclass

__all__ = ["MetricSpec", "METRICS", "MK", "METRIC_KEYS", "MODEL_METRIC_KEYS", "BARRIER_KEYS", "SWEEP_KEYS", "FIT_SUMMARY_KEYS",
           "KINDS", "metric", "heading", "clip_band", "in_domain", "keys_for_kind"]

_INF = math.inf

#: kinds of channel (crashlpm.signals.channel_class): structure, moving parts, dummy
_VEHICLE = ("vehicle", "unknown")
_STRUCTURE = ("vehicle", "unknown", "component")
_ANY = ("vehicle", "unknown", "component", "head", "chest", "pelvis", "occupant")
_DUMMY_TORSO = ("chest", "pelvis")
_MODEL = ("model",)
#: the kinds of channel a metric may belong to, and ``"model"`` for model runs only
KINDS = (*_ANY, "model")


@dataclass(frozen=True)
class MetricSpec:
    """One metric: its key, what a person reads, and its physical domain.

    Attributes
    ----------
    key : str
        The JSON key (SI value in the unit the key names: ``_m``, ``_s``,
        ``_mps``, ``_g``, ``_kmh``, ``_n``; none for ratios).
    name : str
        Plain words, e.g. ``"max dynamic crush"``.
    symbol : str
        Short form for table headings (``"Cm"``); the name where there is none.
    unit : str
        The unit of the value (``"-"`` for a ratio).
    domain : tuple of float
        ``(low, high)`` the value can take for a frontal pulse of a passive
        structure: magnitudes are >= 0, a rebound velocity and a delta-V of a
        frontal impact <= 0, times >= 0, a restitution in [0, 1].
    kinds : tuple of str
        Kinds of channel whose pulse has the metric (the others give null).
    standard : str
        The standard or source the computation follows.
    symbol_html : str
        The symbol for HTML (subscripts); the symbol where it has none.
    """

    key: str
    name: str
    symbol: str
    unit: str
    domain: tuple[float, float] = (0.0, _INF)
    kinds: tuple[str, ...] = _VEHICLE
    standard: str = ""
    symbol_html: str = ""

    @property
    def _names_symbol(self) -> bool:
        """Whether the name says the symbol already (``"rebound velocity"``, ``"rebound"``)."""
        return self.symbol == "" or self.symbol.lower() in self.name.lower()

    @property
    def label(self) -> str:
        """Name and symbol for a person: ``"max dynamic crush Cm"``, ``"rebound velocity"``."""
        return self.name if self._names_symbol else f"{self.name} {self.symbol}"

    @property
    def heading(self) -> str:
        """A table column's heading: ``"Cm (m)"``, ``"ASI"``."""
        return self.symbol if self.unit in ("", "-") else f"{self.symbol} ({self.unit})"

    @property
    def html(self) -> str:
        """The label with its symbol in HTML (not escaped: the declaration is trusted)."""
        sym = self.symbol_html or self.symbol
        return self.name if self._names_symbol else f"{self.name} {sym}"

    @property
    def html_heading(self) -> str:
        sym = self.symbol_html or self.symbol
        return sym if self.unit in ("", "-") else f"{sym} ({self.unit})"


def _m(key, name, symbol, unit, domain=(0.0, _INF), kinds=_VEHICLE, standard="", html=""):
    return MetricSpec(key=key, name=name, symbol=symbol or name, unit=unit, domain=domain,
                      kinds=kinds, standard=standard, symbol_html=html)


_DECLARED = (
    # in the order of PulseMetrics.to_dict: the spec's keys with their times and class
    _m("max_crush_m", "max dynamic crush", "Cm", "m", standard="Huang 2002", html="C<sub>m</sub>"),
    _m("time_of_max_crush_s", "time of max crush", "tm", "s", standard="Huang 2002",
       html="t<sub>m</sub>"),
    _m("rebound_velocity_mps", "rebound velocity", "rebound", "m/s", (-_INF, 0.0),
       kinds=_STRUCTURE, standard="Huang 2002"),
    _m("delta_v_mps", "delta-V", "delta-V", "m/s", (-_INF, 0.0), kinds=_STRUCTURE),
    _m("restitution", "coefficient of restitution", "e", "-", (0.0, 1.0), standard="Huang 2002"),
    _m("peak_accel_g", "peak acceleration", "peak", "g", kinds=_ANY),
    _m("peak_accel_time_s", "time of the peak", "t of peak", "s", kinds=_ANY),
    _m("clip3ms_g", "3 ms clip", "3 ms clip", "g", kinds=_ANY, standard="FMVSS No. 208"),
    _m("olc_g", "occupant load criterion", "OLC", "g",
       standard="Euro NCAP MPDB protocol v1.0"),
    _m("olc_t1_s", "OLC free-flight end", "OLC t1", "s"),
    _m("olc_t2_s", "OLC restraint end", "OLC t2", "s"),
    _m("asi", "acceleration severity index", "ASI", "-", standard="EN 1317-1:2010"),
    _m("asi_class", "ASI class (EN 1317-2)", "class", "", (-_INF, _INF),
       standard="EN 1317-2:2010"),
    _m("asi_time_s", "time of the ASI", "t of ASI", "s"),
    _m("thiv_kmh", "theoretical head impact velocity", "THIV", "km/h", standard="EN 1317-1:2010"),
    _m("thiv_time_s", "time of head impact", "t of THIV", "s"),
    _m("phd_g", "post-impact head deceleration", "PHD", "g", standard="EN 1317-1:2010"),
    _m("phd_time_s", "time of the PHD", "t of PHD", "s"),
    _m("permanent_crush_m", "permanent crush", "permanent crush", "m"),
    # of a model run that meets a barrier (no channel's pulse has them)
    _m("peak_barrier_force_n", "peak barrier force", "peak barrier force", "N", kinds=_MODEL),
    _m("time_of_peak_barrier_force_s", "time of peak barrier force", "t of peak force", "s",
       kinds=_MODEL),
    _m("engine_strike_time_s", "time the engine strikes", "engine strike", "s", kinds=_MODEL),
    _m("crush_share_m", "own share of the mutual crush", "own crush", "m", kinds=_MODEL),
    _m("energy_absorbed_j", "energy absorbed by the front", "energy", "J", kinds=_MODEL),
    # of a front-structure run to its largest crush (crashlpm.models.front_energy)
    _m("crush_work_j", "crush work to the max crush", "crush work", "J", kinds=_MODEL),
    _m("table_crush_work_j", "force table's crush work", "table work", "J", kinds=_MODEL),
    _m("rate_crush_work_j", "rate law's crush work", "rate work", "J", kinds=_MODEL),
    _m("rate_work_share", "rate law's share of the crush work", "rate share", "-",
       (0.0, 1.0), kinds=_MODEL),
    _m("rate_factor_at_impact", "rate factor at the impact speed", "rate factor", "-",
       (1.0, _INF), kinds=_MODEL),
    # of a dummy's torso against its vehicle
    _m("excursion_m", "excursion relative to the vehicle", "excursion", "m", kinds=_DUMMY_TORSO),
    _m("excursion_time_s", "time of the excursion", "t of excursion", "s", kinds=_DUMMY_TORSO),
)

#: every declared metric, by key, in declaration order
METRICS: dict[str, MetricSpec] = {m.key: m for m in _DECLARED}

#: every declared key as an attribute, ``MK.max_crush_m == "max_crush_m"``: code names a
#: metric through it, so a misspelt key fails where it is written instead of reading None
MK = make_dataclass("MetricKeys", [(k, str) for k in METRICS], frozen=True)(*METRICS)

#: the spec's pulse metric keys of every prediction row, in the spec's order
METRIC_KEYS: tuple[str, ...] = (
    "max_crush_m", "time_of_max_crush_s", "rebound_velocity_mps", "delta_v_mps",
    "peak_accel_g", "clip3ms_g", "olc_g", "asi", "thiv_kmh", "phd_g")

#: the spec's barrier metrics of models that meet a barrier
BARRIER_KEYS: tuple[str, ...] = ("permanent_crush_m", "peak_barrier_force_n",
                                 "time_of_peak_barrier_force_s")

#: keys that some models add to a row (barrier force, engine strike, two-vehicle share)
MODEL_METRIC_KEYS: tuple[str, ...] = (
    "peak_barrier_force_n", "time_of_peak_barrier_force_s", "engine_strike_time_s",
    "crush_share_m", "permanent_crush_m")

#: the quantities of a speed sweep's table (Munyazikwiye et al. 2018, Table 2)
SWEEP_KEYS: tuple[str, ...] = ("max_crush_m", "time_of_max_crush_s", "asi",
                               "rebound_velocity_mps", "peak_accel_g")


#: the quantities a fit's summary prints, test against model
FIT_SUMMARY_KEYS: tuple[str, ...] = ("max_crush_m", "time_of_max_crush_s",
                                     "rebound_velocity_mps", "peak_accel_g", "asi")


def metric(key: str) -> MetricSpec:
    """The declaration of ``key``.

    Raises
    ------
    KeyError
        naming the key and the declared ones.
    """
    try:
        return METRICS[key]
    except KeyError:
        raise KeyError(f"unknown metric {key!r}; known: {', '.join(METRICS)}") from None


def heading(key: str) -> str:
    """A table heading for ``key``: the declared one, or the key itself for other quantities."""
    spec = METRICS.get(key)
    return spec.heading if spec is not None else key


def keys_for_kind(kind: str) -> tuple[str, ...]:
    """The declared metric keys whose pulse a channel of ``kind`` has."""
    return tuple(m.key for m in _DECLARED if kind in m.kinds)


def in_domain(key: str, value: float) -> bool:
    """Whether ``value`` lies in the physical domain of ``key`` (NaN and undeclared keys: True)."""
    spec = METRICS.get(key)
    if spec is None or value is None or not math.isfinite(value):
        return True
    lo, hi = spec.domain
    return lo <= value <= hi


def clip_band(key: str, low, high) -> tuple:
    """``(low, high, clipped)``: a band of ``key`` kept inside the metric's domain.

    A bound outside the domain is moved to the domain's edge; ``clipped``
    says whether either bound moved. ``None`` and NaN bounds, and keys not
    declared here, are returned as they are.
    """
    spec = METRICS.get(key)
    if spec is None:
        return low, high, False
    lo_d, hi_d = spec.domain
    clipped = False
    if low is not None and math.isfinite(low):
        if low < lo_d:
            low, clipped = lo_d, True
        elif low > hi_d:
            low, clipped = hi_d, True
    if high is not None and math.isfinite(high):
        if high > hi_d:
            high, clipped = hi_d, True
        elif high < lo_d:
            high, clipped = lo_d, True
    return low, high, clipped
