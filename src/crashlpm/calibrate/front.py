"""``crashlpm.calibrate``: the front door of calibration. A test in, a :class:`Fit` out.

It reads the test (a path, a :class:`~crashlpm.io.CrashTest`), picks and
conditions its channels, records their provenance and calibrates
(:func:`crashlpm.calibrate.session.calibrate_request`); ``crashlpm fit`` and a
batch's fits take the same route, so the API, the command line and batches
do the same thing. Light: the function's defaults are the only imports, so
that ``import crashlpm`` shows its signature without loading scipy or numba.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

from ..errors import InputError
from .defaults import DEFAULT_FILTER, DEFAULT_MODEL, DEFAULT_OBJECTIVE, DEFAULT_OPTIMIZER

if TYPE_CHECKING:
    from .result import Fit

__all__ = ["calibrate"]


def calibrate(
    test,
    model=DEFAULT_MODEL,
    *,
    model_options: Mapping[str, Any] | None = None,
    channel: int | str | Sequence[int | str] | None = None,
    channel2: int | str | None = None,
    unit: str | Sequence[str] | None = None,
    mass_kg: float | Sequence[float] | None = None,
    speed_kmh: float | Sequence[float] | None = None,
    speed_mps: float | Sequence[float] | None = None,
    mass2_kg: float | None = None,
    speed2_kmh: float | None = None,
    speed2_mps: float | None = None,
    static_crush_m: float | Sequence[float] | None = None,
    filter: str | None = DEFAULT_FILTER,
    filter2: str | None = None,
    contact: str | float = "file",
    objective: str = DEFAULT_OBJECTIVE,
    weights: Mapping[str, float] | None = None,
    window: str | tuple[float, float] | None = None,
    optimizer: str = DEFAULT_OPTIMIZER,
    seed: int = 0,
    settings: Mapping[str, Any] | None = None,
    polish_settings: Mapping[str, Any] | None = None,
    bounds: Mapping[str, Any] | None = None,
    fixed: Mapping[str, float] | None = None,
    free_line_ends: bool = False,
    scheme: str = "verlet",
    extrapolation: str = "linear",
    test_weights: Sequence[float] | None = None,
    ensemble: bool | Mapping[str, Any] = True,
    progress: Callable[[Any], None] | None = None,
    provenance: Mapping[str, Any] | None = None,
) -> Fit:
    """Read a test (or several tests of one design), condition its channel(s) and
    calibrate ``model`` to them.

    The keywords are the fields of the request (:mod:`crashlpm.calibrate.request`):
    :class:`~crashlpm.calibrate.request.TestReading` (what to read from each test)
    and :class:`~crashlpm.calibrate.request.CalibrationOptions` (how to search);
    ``crashlpm fit``'s options and a batch manifest's keys are the same fields.

    Parameters
    ----------
    test : str, PathLike, CrashTest, Kinematics or list of them
        EV5 folder, ISO-MME folder, CSV file or ``embedded:demo``, or a test
        already read. A list of several tests of one design calibrates one
        parameter set to all of them (the sum of their objectives,
        ``test_weights``); a list of one test is that test. Conditioned
        kinematics (:class:`~crashlpm.signals.integrate.Kinematics`, one per
        body) go to :func:`~crashlpm.calibrate.fit.calibrate_pulses`.
    model : str or crashlpm.models.Model
        A registry name (with ``model_options``) or a model value; default
        ``front-structure`` (:data:`~crashlpm.calibrate.defaults.DEFAULT_MODEL`).
        A name whose options shape none of its form takes the fit defaults of
        its family (:func:`crashlpm.models.fit_default_options`: the
        elasto-plastic two-mass models, the occupant's fitted slack,
        front-structure's two-line unloading and, from several tests, its
        viscous term beside the rate factor), as ``crashlpm fit`` does; a
        model value is used as it is.
    model_options : mapping, optional
        Options of a model name (``{"breakpoints": 3}``).
    channel : int, str or list, optional
        The vehicle's acceleration channel (the only one if omitted);
        ``"93+94"`` averages channels (the provenance's ``average`` keeps the
        channels, the spread between them and each one's Cm). Several tests:
        one for all or a list with one per test (a comma string ``"93,12"``
        is that list; with one test it is refused, ``"93+94"`` averages).
    channel2 : int or str, optional
        The second body's channel: the occupant's chest, the other vehicle,
        the engine block. Needed by models with two bodies.
    unit : {"g", "m/s2"}, optional
        Unit of a CSV file's signal columns.
    mass_kg, speed_kmh, speed_mps : float or list, optional
        Test mass, kg, and impact speed (km/h or m/s, not both), overriding
        the file (CSV input has no metadata: give them).
    mass2_kg : float, optional
        The second body's mass, kg: default the file's vehicle 2
        (two-vehicle) or the test's occupant where the file has one.
    speed2_kmh, speed2_mps : float, optional
        Two-vehicle: the target's speed over the ground toward the bullet.
    static_crush_m : float or list, optional
        Static crush measured after the test, m (CSV and ISO-MME files do not
        carry it; for EV5 the file's largest value is the default).
    filter : str or None
        Filter of the test channels: ``"auto"`` (default: each channel's SAE
        J211-1 class, CFC 60 for vehicle structure, 180 for a chest, 600 for
        an engine block), ``"cfc60"``, ``"cfc180"``, ``"cfc600"``,
        ``"cfc1000"``, ``"fir"`` or ``"none"``.
    filter2 : str, optional
        Filter of the second body's channel; default as ``filter``.
    contact : {"file", "detect"} or float
        Contact time (see :func:`crashlpm.signals.condition`).
    objective : {"nsse", "sae-accel", "mix"}
        Default ``nsse`` (Munyazikwiye et al. 2017a); ``weights`` for nsse/mix.
    window : str or (float, float), optional
        ``contact-tm``, ``contact-end``, ``contact-rebound`` or times in s
        from contact; default ``contact-tm``, ``contact-end`` for a model
        that unloads (:func:`~crashlpm.calibrate.request.default_window`).
    optimizer : str
        ``ga``, ``de``, ``cmaes``, ``pso``, ``lsq``, ``slsqp``, ``ip`` or
        ``GLOBAL+LOCAL``; default ``de+lsq``.
    seed : int
        Reproducibility seed.
    settings, polish_settings : mapping, optional
        Optimizer settings (``crashlpm.calibrate.optimizers.DEFAULTS``).
    bounds : mapping, optional
        ``{name: (lower, upper)}``, SI, over the defaults derived from the test.
    fixed : mapping, optional
        ``{name: value}`` held constant.
    free_line_ends : bool
        Search the ends of the piecewise lines too, instead of fixing them at
        the test's Cm and v0 (Munyazikwiye et al. 2018).
    scheme : {"verlet", "euler-seed", "rk4"}
    extrapolation : str
        Line-end rule of the calibration's runs.
    test_weights : sequence of float, optional
        Several tests: the weight of each test's objective (default 1 each).
    ensemble : bool or mapping
        Keep the parameter sets nearly as good as the best (see
        :mod:`crashlpm.calibrate.ensemble`; a mapping gives its options).
    progress : callable, optional
        Called with the search's counters after every population.
    provenance : mapping, optional
        Conditioned kinematics only: where they came from (kept in the fit;
        a test read here records its own).

    Returns
    -------
    Fit
        The calibrated model; :func:`~crashlpm.calibrate.fit.is_usable` says
        whether its result can be used.

    Raises
    ------
    InputError
        For a bad request (a wrong option, a per-test list of the wrong
        length, a channel with samples without value inside the window).

    Examples
    --------
    >>> import crashlpm
    >>> fit = crashlpm.calibrate("embedded:demo", channel=1)  # doctest: +SKIP
    >>> fit.model, round(fit.speed_kmh, 1)                    # doctest: +SKIP
    ('front-structure', 56.0)
    """
    from .request import CalibrationOptions, reading_from_keywords
    from .session import _is_pulses, _model_of, calibrate_request

    tests = list(test) if isinstance(test, (list, tuple)) and not _is_pulses(test) else [test]
    if not tests:
        raise InputError("calibrate needs the test's kinematics or a test: got an empty list")
    model = _model_of(model, model_options, tests=len(tests))
    reading = reading_from_keywords(
        channel=channel, channel2=channel2, unit=unit, mass_kg=mass_kg, speed_kmh=speed_kmh,
        speed_mps=speed_mps, mass2_kg=mass2_kg, speed2_kmh=speed2_kmh, speed2_mps=speed2_mps,
        static_crush_m=static_crush_m, filter=filter, filter2=filter2, contact=contact)
    options = CalibrationOptions(
        objective=objective, weights=weights, window=window, optimizer=optimizer, seed=seed,
        settings=settings, polish_settings=polish_settings, bounds=bounds, fixed=fixed,
        free_line_ends=free_line_ends, scheme=scheme, extrapolation=extrapolation,
        test_weights=None if test_weights is None else tuple(test_weights),
        ensemble=ensemble)
    return calibrate_request(tests, model, reading, options, progress=progress,
                             provenance=provenance)
