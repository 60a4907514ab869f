"""The fit request, declared once: what to read from each test and how to calibrate.

A calibration is asked for with two frozen values:

- :class:`TestReading`: which channel(s) of a test, their unit, the masses
  and speeds (m/s), the filters, the contact time and the static crush;
  each per-test field holds one value for every test or one per test
  (:meth:`TestReading.per_test` expands it, :func:`per_test_values` is the
  one rule);
- :class:`CalibrationOptions`: objective, weights, window, optimizer, seed,
  settings, bounds, fixed parameters, scheme, extrapolation, ensemble.

:func:`crashlpm.calibrate` builds both from its keywords; ``crashlpm fit``
builds its options from their fields (each field's :class:`Spelling`: the
option, the manifest key, the kind of value, the help group and line) and
a batch manifest's ``[[fit]]`` keys are the same fields
(:func:`request_spellings`). A field added here is an API keyword, a
command-line option and a manifest key at once.

Light: the standard library and the defaults only, so that building the
command line's parser imports no numerical library.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ..errors import InputError
from ..spelling import spell
from .defaults import DEFAULT_FILTER, DEFAULT_OBJECTIVE, DEFAULT_OPTIMIZER, DEFAULT_WINDOW

__all__ = ["Spelling", "TestReading", "CalibrationOptions", "MODEL_SPELLINGS",
           "request_spellings", "build_request", "per_test_values", "default_window",
           "cli_names", "manifest_names", "AUTO_FILTER", "KMH"]

#: the filter default (:data:`~crashlpm.calibrate.defaults.DEFAULT_FILTER`)
AUTO_FILTER = DEFAULT_FILTER
#: km/h per m/s: :data:`crashlpm.units.KMH_PER_MPS` (which imports numpy; this module
#: stays light for the command line's parser; a test keeps the two equal)
KMH = 3.6


@dataclass(frozen=True)
class Spelling:
    """How one request field is given at each front door.

    Attributes
    ----------
    option : str or None
        ``crashlpm fit``'s option (``"--mass-kg"``); None: an API keyword only.
    kind : str
        The kind of value: the command line parses its text by it, a
        manifest checks its value by it (``"positive"``, ``"channel"``, ...).
    group : {"test", "model", "search", "output"}
        The help group of ``crashlpm fit --help``.
    help : str
        The help line.
    metavar : str, optional
    per_test : bool
        One value for every test, or one per test.
    per_si : float
        Units given per SI unit (a speed given in km/h: :data:`KMH`); the
        field holds the value given divided by it.
    key : str, optional
        The manifest key; default the option without its dashes, ``_`` for ``-``.
    api : str, optional
        The API keyword, where it differs from the field (``speed_kmh`` for
        ``speed_mps``).
    """

    option: str | None
    kind: str
    group: str
    help: str
    metavar: str | None = None
    per_test: bool = False
    per_si: float = 1.0
    key: str | None = None
    api: str | None = None

    @property
    def manifest_key(self) -> str | None:
        if self.key is not None:
            return self.key
        return None if self.option is None else self.option.lstrip("-").replace("-", "_")


def _sp(**spelling: Any) -> dict[str, Spelling]:
    """A request field's metadata: its :class:`Spelling`."""
    return {"spelling": Spelling(**spelling)}


def per_test_values(value: Any, n: int, name: str) -> list:
    """A per-test field for ``n`` tests: one value for all, or a list with one per test.

    The one rule of every front door (the API, ``crashlpm fit``, a batch
    manifest): a scalar or a one-item list applies to every test; a list of
    ``n`` values gives each test its own; any other length is an error
    naming the field as the user spelt it. With one test a list of several
    channels is refused with the spelling that averages them (``93+94``).

    Raises
    ------
    InputError
    """
    if isinstance(value, str) and "," in value and name == "channel":
        value = [v.strip() for v in value.split(",")]
    if not isinstance(value, (list, tuple)):
        return [value] * n
    items = list(value)
    if len(items) == 1:
        return items * n
    if len(items) == n:
        return items
    given = ",".join(str(v) for v in items)
    if name == "channel" and n == 1:
        raise InputError(
            f"{spell(name)} {given}: one test and {len(items)} channels; to fit their "
            f"average give {spell(name)} {'+'.join(str(v) for v in items)} (a comma list "
            "names one channel per test)")
    raise InputError(f"{spell(name)} {given}: {len(items)} values for {n} test"
                     f"{'s' if n != 1 else ''}; give one value for all or one per test")


@dataclass(frozen=True)
class TestReading:
    """What to read from each test: channels, unit, masses, speeds, filters, contact.

    Per-test fields (``channel``, ``unit``, ``mass_kg``, ``speed_mps``,
    ``static_crush_m``) hold a value for every test or a tuple with one
    value per test; :meth:`per_test` gives each test its own reading.
    Speeds are in m/s (the API takes ``speed_kmh`` too, the command line
    and manifests km/h). None: the file's value.
    """

    __test__ = False  # a reading of a crash test, not a pytest class

    channel: Any = field(default=None, metadata=_sp(
        option="--channel", kind="channel", group="test", per_test=True, metavar="N[,N...]",
        help="channel number, code or name (CSV: header or 1-based signal index); one for all "
        "tests or one per test; N+N averages channels (e.g. 93+94, the left and right rear "
        "floor; 93+94,12 for two tests): the fit file keeps the spread between them and each "
        "one's Cm"))
    channel2: Any = field(default=None, metadata=_sp(
        option="--channel2", kind="channel", group="test", metavar="N",
        help="second body's channel: the occupant's chest, or the other vehicle"))
    unit: Any = field(default=None, metadata=_sp(
        option="--unit", kind="unit", group="test", per_test=True, metavar="g|m/s2",
        help="unit of the CSV signal columns (one for all tests or one per test)"))
    mass_kg: Any = field(default=None, metadata=_sp(
        option="--mass-kg", kind="positive", group="test", per_test=True, metavar="M[,M...]",
        help="test mass, kg (overrides the file; one per test allowed)"))
    speed_mps: Any = field(default=None, metadata=_sp(
        option="--speed-kmh", kind="positive", group="test", per_test=True, metavar="V[,V...]",
        per_si=KMH, api="speed_kmh",
        help="impact speed, km/h (overrides the file; e.g. 48,64 for two tests)"))
    mass2_kg: Any = field(default=None, metadata=_sp(
        option="--mass2-kg", kind="positive", group="test", metavar="M",
        help="second body's mass, kg (occupant: default the file's dummy; double-smd: the "
        "compartment, the chassis is the rest of the test mass)"))
    speed2_mps: Any = field(default=None, metadata=_sp(
        option="--speed2-kmh", kind="number", group="test", metavar="V", per_si=KMH,
        api="speed2_kmh",
        help="two-vehicle: the target's speed over the ground toward the bullet, km/h (0: "
        "parked; default the file's)"))
    static_crush_m: Any = field(default=None, metadata=_sp(
        option="--static-crush-m", kind="nonnegative", group="test", per_test=True,
        metavar="X[,X...]",
        help="static crush measured after the test, m (CSV and ISO-MME; an EV5 file's largest "
        "VEHICLE crush value is the default): the model's permanent set is fitted to it when "
        "the model unloads plastically"))
    filter: Any = field(default=AUTO_FILTER, metadata=_sp(
        option="--filter", kind="filter", group="test", metavar="NAME",
        help="filter of the test channel(s): auto (default: each channel's SAE J211-1 class, "
        "CFC 60 for vehicle structure, 180 for a chest, 600 for an engine), cfc60, cfc180, "
        "cfc600, cfc1000, fir or none"))
    filter2: Any = field(default=None, metadata=_sp(
        option="--filter2", kind="filter", group="test", metavar="NAME",
        help="filter of the second body's channel (default: as --filter, auto giving that "
        "channel its own J211 class)"))
    contact: Any = field(default="file", metadata=_sp(
        option="--contact", kind="contact", group="test", metavar="file|detect|S",
        help="contact time: file (t = 0 of the file, default), detect (from the signal) or a "
        "time in s"))

    def per_test(self, n: int) -> list[TestReading]:
        """One reading per test: each per-test field's value of that test (one rule,
        :func:`per_test_values`)."""
        names = [f.name for f in dataclasses.fields(self) if _spelling(f).per_test]
        values = {k: per_test_values(getattr(self, k), n, _api_name(self, k)) for k in names}
        return [dataclasses.replace(self, **{k: v[i] for k, v in values.items()})
                for i in range(n)]

    @property
    def filter_second(self) -> Any:
        """The second body's filter: ``filter2``, else ``filter`` (``auto``: its class)."""
        return self.filter if self.filter2 is None else self.filter2

    @property
    def speed_kmh(self) -> Any:
        """``speed_mps`` in km/h, for the readers (which take a person's unit)."""
        return _scaled(self.speed_mps, KMH)

    @property
    def speed2_kmh(self) -> Any:
        return _scaled(self.speed2_mps, KMH)


def _scaled(v, factor, *, divide: bool = False):
    """``v`` (a value, None or a sequence of them) times ``factor`` (or divided by it)."""
    def one(x):
        return None if x is None else (float(x) / factor if divide else float(x) * factor)
    if isinstance(v, (list, tuple)):
        return type(v)(one(x) for x in v)
    return one(v)


@dataclass(frozen=True)
class CalibrationOptions:
    """How to calibrate: objective, window, optimizer, seed, bounds, ensemble.

    See :func:`crashlpm.calibrate` for each field. ``window`` None is the
    model's default (:func:`default_window`).
    """

    objective: Any = field(default=DEFAULT_OBJECTIVE, metadata=_sp(
        option="--objective", kind="str", group="search", metavar="NAME",
        help=f"sae-accel (Munyazikwiye et al. 2018), nsse (Munyazikwiye et al. 2017a) or "
        f"mix (default {DEFAULT_OBJECTIVE})"))
    weights: Any = field(default=None, metadata=_sp(
        option="--weights", kind="weights", group="search", metavar="K=W,...",
        help="objective weights sae, x, v, a for nsse/mix"))
    window: Any = field(default=None, metadata=_sp(
        option="--window", kind="window", group="search", metavar="W",
        help=f"contact-tm, contact-end, contact-rebound or START:END in s (default "
        f"{DEFAULT_WINDOW}; contact-end for a model that unloads: front-structure, "
        "--unloading plastic)"))
    optimizer: Any = field(default=DEFAULT_OPTIMIZER, metadata=_sp(
        option="--optimizer", kind="str", group="search", metavar="NAME",
        help=f"ga, de, cmaes, pso, lsq, slsqp, ip or GLOBAL+LOCAL (default "
        f"{DEFAULT_OPTIMIZER})"))
    seed: Any = field(default=0, metadata=_sp(
        option="--seed", kind="int", group="search", metavar="S",
        help="random seed (default 0)"))
    settings: Any = field(default=None, metadata=_sp(
        option="--settings", kind="settings", group="search", metavar="K=V,...",
        help="optimizer settings, e.g. pop_size=200,max_generations=300"))
    polish_settings: Any = field(default=None, metadata=_sp(
        option=None, kind="settings", group="search",
        help="settings of a two-stage optimizer's polish"))
    bounds: Any = field(default=None, metadata=_sp(
        option="--bounds", kind="bounds", group="search", metavar="P=LO:HI,...",
        help="bounds of parameters, SI"))
    fixed: Any = field(default=None, metadata=_sp(
        option="--fix", kind="fixed", group="search", metavar="P=V,...",
        help="parameters held fixed, SI"))
    free_line_ends: Any = field(default=False, metadata=_sp(
        option="--free-line-ends", kind="bool", group="search",
        help="search the ends of the piecewise lines instead of fixing them at the test's Cm "
        "and v0"))
    scheme: Any = field(default="verlet", metadata=_sp(
        option="--scheme", kind="scheme", group="search", metavar="NAME",
        help="integration scheme: verlet (default), euler-seed (Munyazikwiye et al.'s explicit "
        "Euler) or rk4"))
    extrapolation: Any = field(default="linear", metadata=_sp(
        option=None, kind="str", group="search",
        help="line-end rule of the calibration's runs"))
    test_weights: Any = field(default=None, metadata=_sp(
        option="--test-weights", kind="positive_list", group="search", metavar="W,W...",
        help="weight of each test's objective (default equal)"))
    ensemble: Any = field(default=True, metadata=_sp(
        option=None, kind="bool", group="search",
        help="keep the parameter sets nearly as good as the best"))

    def search_keywords(self) -> dict[str, Any]:
        """The keywords of :func:`~crashlpm.calibrate.multi.calibrate_tests`."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if out["test_weights"] is not None and not isinstance(out["test_weights"],
                                                              (list, tuple)):
            out["test_weights"] = [out["test_weights"]]
        return out


def _spelling(f: dataclasses.Field) -> Spelling:
    return f.metadata["spelling"]


def _api_name(obj, name: str) -> str:
    f = next(f for f in dataclasses.fields(obj) if f.name == name)
    return _spelling(f).api or name


#: the model part of a request: the model and what shapes it (``crashlpm fit``'s
#: --model and the model flags it shares with ``simulate``; the manifest's keys)
MODEL_SPELLINGS: dict[str, Spelling] = {
    "model": Spelling("--model", "str", "model", "model name", "NAME"),
    "breakpoints": Spelling("--breakpoints", "int", "model", "interior breakpoints", "N"),
    "unloading": Spelling("--unloading", "unloading", "model", "Kelvin unloading rule"),
    "barrier_contact": Spelling("--barrier-contact", "barrier_contact", "model",
                                "barrier element: compression or bilateral"),
    "options": Spelling("--option", "options", "model", "model options", "KEY=VALUE",
                        key="options"),
}


def request_spellings() -> dict[str, tuple[type, str, Spelling]]:
    """Every request field: ``{field: (TestReading or CalibrationOptions, API keyword,
    Spelling)}``, in declaration order (the reading first)."""
    out = {}
    for cls in (TestReading, CalibrationOptions):
        for f in dataclasses.fields(cls):
            s = _spelling(f)
            out[f.name] = (cls, s.api or f.name, s)
    return out


def default_window(model) -> str:
    """The calibration window of ``model`` when none is given: ``contact-end`` for a
    model that unloads (within contact..tm its unloading has no effect on the cost),
    else :data:`~crashlpm.calibrate.defaults.DEFAULT_WINDOW`."""
    return "contact-end" if getattr(model, "unloading", None) else DEFAULT_WINDOW


def reading_from_keywords(*, channel=None, channel2=None, unit=None, mass_kg=None,
                          speed_kmh=None, speed_mps=None, mass2_kg=None, speed2_kmh=None,
                          speed2_mps=None, static_crush_m=None, filter=AUTO_FILTER,
                          filter2=None, contact="file") -> TestReading:
    """A :class:`TestReading` from the API's keywords (speeds in km/h or m/s, not both)."""
    return TestReading(
        channel=_tuple(channel), channel2=channel2, unit=_tuple(unit),
        mass_kg=_tuple(mass_kg),
        speed_mps=_speed(speed_kmh, speed_mps, "speed"), mass2_kg=mass2_kg,
        speed2_mps=_speed(speed2_kmh, speed2_mps, "speed2"),
        static_crush_m=_tuple(static_crush_m), filter=filter, filter2=filter2,
        contact=contact)


def _tuple(v):
    return tuple(v) if isinstance(v, list) else v


def _speed(kmh, mps, name: str):
    """A speed (or per-test speeds) in m/s from km/h or m/s, each checked finite."""
    from .fitfile import speed_in_mps

    if kmh is not None and mps is not None:
        raise InputError(f"give {spell(name + '_kmh')} or {spell(name + '_mps')}, not both")
    given, unit = (kmh, "kmh") if kmh is not None else (mps, "mps")
    if given is None:
        return None

    def one(x):
        return speed_in_mps(**{f"speed_{unit}": x}, name=name) if x is not None else None
    return tuple(one(x) for x in given) if isinstance(given, (list, tuple)) else one(given)


def options_from_keywords(**kw: Any) -> CalibrationOptions:
    """A :class:`CalibrationOptions` from the API's keywords; unknown ones are an error."""
    names = {f.name for f in dataclasses.fields(CalibrationOptions)}
    unknown = sorted(set(kw) - names)
    if unknown:
        raise InputError(f"unknown option(s) of calibrate: {', '.join(unknown)}")
    return CalibrationOptions(**{k: (_tuple(v) if k == "test_weights" else v)
                                 for k, v in kw.items()})


def cli_names() -> dict[str, str]:
    """API keyword -> ``crashlpm fit`` option, for messages spelt as on the command line."""
    out = {api: s.option for _cls, api, s in request_spellings().values() if s.option}
    out.update({name: s.option for name, s in MODEL_SPELLINGS.items()})
    out.update({"speed_mps": "--speed-kmh", "speed2_mps": "--speed2-kmh"})
    return out


def manifest_names() -> dict[str, str]:
    """API keyword -> manifest key, for messages of a batch."""
    out = {api: s.manifest_key for _cls, api, s in request_spellings().values()
           if s.manifest_key}
    out.update({"speed_mps": "speed_kmh", "speed2_mps": "speed2_kmh"})
    return out



def build_request(values: Mapping[str, Any], *, by: str = "key"
                  ) -> tuple[TestReading, CalibrationOptions]:
    """The request of a front door's values: ``by="field"`` (``crashlpm fit``'s
    options, keyed by field) or ``by="key"`` (a manifest entry, keyed by its keys).

    Values are as the front door takes them (speeds in km/h); each field's
    :class:`Spelling` scales it to SI. Absent or None: the field's default.
    """
    parts: dict[type, dict[str, Any]] = {TestReading: {}, CalibrationOptions: {}}
    for name, (cls, _api, s) in request_spellings().items():
        k = name if by == "field" else s.manifest_key
        if k is None or values.get(k) is None:
            continue
        v = values[k]
        if s.per_test or s.kind == "positive_list":
            v = _tuple(v)
        if s.kind == "window" and isinstance(v, list):
            v = tuple(v)
        if s.kind == "bounds":
            v = {p: tuple(b) for p, b in dict(v).items()}
        parts[cls][name] = _scaled(v, s.per_si, divide=True) if s.per_si != 1.0 else v
    return TestReading(**parts[TestReading]), CalibrationOptions(**parts[CalibrationOptions])
