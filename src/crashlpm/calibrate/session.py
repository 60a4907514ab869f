"""``calibrate``: the front door of calibration. A test in, a :class:`Fit` out.

It reads the test (a path, a :class:`~crashlpm.io.CrashTest`), picks and
conditions its channels, records their provenance and calibrates with
:func:`~crashlpm.calibrate.fit.calibrate_pulses`. ``crashlpm fit`` runs it,
so the API and the command line do the same thing.

>>> import crashlpm
>>> fit = crashlpm.calibrate("embedded:demo", "kelvin-linear", channel=1,
...                          settings={"max_generations": 20})
>>> fit.model, round(fit.speed_kmh, 1)
('kelvin-linear', 56.0)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .. import __version__
from ..errors import InputError
from ..signals.integrate import Kinematics
from ..units import G
from .defaults import DEFAULT_MODEL
from .fit import DEFAULT_OBJECTIVE, DEFAULT_OPTIMIZER, DEFAULT_WINDOW, calibrate_pulses
from .result import Fit

__all__ = ["calibrate", "fit_test", "prepare_fit", "calibrate_prepared"]


def _common_grid(k1: Kinematics, k2: Kinematics) -> tuple[Kinematics, Kinematics]:
    """Both bodies' kinematics on the first one's grid, cut to the shorter record."""
    end = min(k1.t[-1], k2.t[-1])
    n = int(np.searchsorted(k1.t, end + 1e-12))
    t = k1.t[:n]
    if k2.t.size >= n and np.allclose(k2.t[:n], t, rtol=0, atol=1e-9):
        cut = slice(0, n)
        return (Kinematics(t=t, a=k1.a[:n], v=k1.v[:n], x=k1.x[:n]),
                Kinematics(t=t, a=k2.a[cut], v=k2.v[cut], x=k2.x[cut]))
    i = [np.interp(t, k2.t, q) for q in (k2.a, k2.v, k2.x)]
    return (Kinematics(t=t, a=k1.a[:n], v=k1.v[:n], x=k1.x[:n]),
            Kinematics(t=t, a=i[0], v=i[1], x=i[2]))


def _is_pulses(obj) -> bool:
    if isinstance(obj, Kinematics):
        return True
    return (isinstance(obj, Sequence) and not isinstance(obj, str) and len(obj) > 0
            and all(isinstance(k, Kinematics) for k in obj))


def calibrate(
    test,
    model=DEFAULT_MODEL,
    *,
    model_options: Mapping[str, Any] | None = None,
    channel: int | str | None = None,
    channel2: int | str | None = None,
    unit: str | None = None,
    mass_kg: float | None = None,
    speed_kmh: float | None = None,
    speed_mps: float | None = None,
    mass2_kg: float | None = None,
    speed2_kmh: float | None = None,
    speed2_mps: float | None = None,
    filter: str | None = "cfc60",
    contact: str | float = "file",
    objective: str = DEFAULT_OBJECTIVE,
    weights: Mapping[str, float] | None = None,
    window: str | tuple[float, float] | None = None,
    optimizer: str = DEFAULT_OPTIMIZER,
    seed: int = 0,
    settings: Mapping[str, Any] | None = None,
    bounds: Mapping[str, Any] | None = None,
    fixed: Mapping[str, float] | None = None,
    free_line_ends: bool = False,
    scheme: str = "verlet",
    progress=None,
    static_crush_m: float | None = None,
    test_weights: Sequence[float] | None = None,
    ensemble: bool | Mapping[str, Any] = True,
    **pulse_options: Any,
) -> Fit:
    """Read a test, condition its channel(s) and calibrate ``model`` to them.

    Parameters
    ----------
    test : str, PathLike, CrashTest or list of them
        EV5 folder, ISO-MME folder, CSV file or ``embedded:demo``, or a test
        already read. A list of several tests of one design calibrates one
        parameter set to all of them (the sum of their objectives,
        ``test_weights``); a list of one test is that test. (Conditioned kinematics,
        :class:`~crashlpm.signals.integrate.Kinematics`, go on to
        :func:`~crashlpm.calibrate.fit.calibrate_pulses`.)
    model : str or crashlpm.models.Model
        A registry name (with ``model_options``) or a model value; default
        :data:`~crashlpm.calibrate.defaults.DEFAULT_MODEL` (``front-structure``).
        A name whose options shape none of its form takes the fit defaults of
        :data:`~crashlpm.models.FIT_DEFAULTS` (the elasto-plastic two-mass
        models, the occupant's fitted slack, front-structure's two-line
        unloading, and from several tests its viscous term beside the rate
        factor: :data:`~crashlpm.models.FIT_DEFAULTS_SEVERAL_TESTS`), as
        ``crashlpm fit`` does; a model value is used as it is.
    channel : int or str, optional
        The vehicle's acceleration channel (the only one if omitted);
        ``"93+94"`` averages channels (the provenance's ``average`` keeps the
        channels, the spread between them and each one's Cm).
    channel2 : int or str, optional
        The second body's channel: the occupant's chest for the occupant
        model, the other vehicle for the two-vehicle model. Needed by
        models with two bodies.
    mass_kg, mass2_kg : float, optional
        Override the file (CSV input has no metadata: give mass and speed).
        ``mass2_kg`` defaults to the file's vehicle 2 (two-vehicle) or the
        test's occupant mass where the file has one.
    speed_kmh, speed_mps, speed2_kmh, speed2_mps : float, optional
        Impact speeds overriding the file (either unit, not both).
    filter, contact :
        Conditioning (see :func:`crashlpm.signals.condition`).
    window : optional
        Default ``contact-tm``; ``contact-end`` when the model has an
        unloading rule (rebound is what it is for).
    static_crush_m : float, optional
        Static crush measured after the test, m (CSV and ISO-MME files do not
        carry it; for EV5 the file's largest value is the default).
    test_weights : sequence of float, optional
        Several tests: the weight of each test's objective (default 1 each).
        ``channel``, ``unit``, ``mass_kg``, ``speed_kmh`` (``speed_mps``)
        and ``static_crush_m`` take one value for every test or a list with
        one value per test.
    ensemble : bool or mapping
        Keep the parameter sets nearly as good as the best (see
        :mod:`crashlpm.calibrate.ensemble`; a mapping gives its options).
    The other arguments are those of :func:`~crashlpm.calibrate.fit.calibrate_pulses`.

    Returns
    -------
    Fit
    """
    from ..models import Model, fit_default_options, get_model
    from .fitfile import speed_in_mps

    if isinstance(model, str):  # a name takes the fit's defaults, as `crashlpm fit` does
        options = dict(model_options or {})
        tests = len(test) if isinstance(test, (list, tuple)) else 1
        defaults = fit_default_options(model, options, tests=tests)
        model = get_model(model, **{**defaults, **options})
    elif not isinstance(model, Model):
        raise InputError(f"model must be a model name or a crashlpm.models model, got {model!r}")
    elif model_options:
        raise InputError("model_options apply to a model name, not to a model value")
    common = dict(objective=objective, weights=weights, window=window, optimizer=optimizer,
                  seed=seed, settings=settings, bounds=bounds, fixed=fixed,
                  free_line_ends=free_line_ends, scheme=scheme, progress=progress,
                  ensemble=ensemble)
    if _is_pulses(test):  # the pulse-level calibration, under its former name
        return calibrate_pulses(test, model, mass_kg=mass_kg, speed_kmh=speed_kmh,
                                speed_mps=speed_mps, mass2_kg=mass2_kg, speed2_kmh=speed2_kmh,
                                speed2_mps=speed2_mps, static_crush_m=static_crush_m,
                                **common, **pulse_options)
    if pulse_options:
        raise InputError(f"unknown option(s) of calibrate: {', '.join(sorted(pulse_options))}")
    if isinstance(test, (list, tuple)):
        if not test:
            raise InputError("calibrate needs the test's kinematics or a test: got an empty list")
        if len(test) > 1:
            return _calibrate_many(
                list(test), model, channel=channel, channel2=channel2, unit=unit,
                mass_kg=mass_kg, speed_kmh=speed_kmh, speed_mps=speed_mps, mass2_kg=mass2_kg,
                speed2_kmh=speed2_kmh, speed2_mps=speed2_mps, filter=filter, contact=contact,
                static_crush_m=static_crush_m, test_weights=test_weights, **common)
        test = test[0]
        channel, unit, mass_kg, speed_kmh, speed_mps, static_crush_m = (
            _first(v) for v in (channel, unit, mass_kg, speed_kmh, speed_mps, static_crush_m))
    if test_weights is not None and len(list(test_weights)) != 1:
        raise InputError(f"test_weights: one test, got {len(list(test_weights))} weights")
    v1 = speed_in_mps(speed_kmh, speed_mps)
    v2 = speed_in_mps(speed2_kmh, speed2_mps, name="speed2")
    return _calibrate_test(
        test, model, channel=channel, channel2=channel2, unit=unit, mass_kg=mass_kg,
        speed_kmh=None if v1 is None else v1 * 3.6, mass2_kg=mass2_kg,
        speed2_kmh=None if v2 is None else v2 * 3.6, filter=filter, contact=contact,
        static_crush_m=static_crush_m, **common)


def _first(v):
    """One test: a one-item list of a per-test option is its value."""
    if isinstance(v, (list, tuple)):
        if len(v) != 1:
            raise InputError(f"one test, but {len(v)} values of a per-test option: {list(v)}")
        return v[0]
    return v


def _per_test(value, n: int, name: str) -> list:
    """A per-test option: one value for every test, or one value per test."""
    if isinstance(value, (list, tuple)):
        if len(value) != n:
            raise InputError(f"{name}: {len(value)} values for {n} tests; give one value "
                             "for all or one per test")
        return list(value)
    return [value] * n


_PER_TEST = ("channel", "unit", "mass_kg", "speed_kmh", "speed_mps", "static_crush_m")


def _calibrate_many(tests: list, model, *, channel2, mass2_kg, speed2_kmh, speed2_mps,
                    filter, contact, test_weights, free_line_ends, fixed, window,
                    **options) -> Fit:
    """Several tests of one design, one parameter set (see :func:`calibrate`)."""
    from .fitfile import speed_in_mps
    from .multi import calibrate_tests

    n = len(tests)
    per = {k: _per_test(options.pop(k), n, k) for k in _PER_TEST}
    v2 = speed_in_mps(speed2_kmh, speed2_mps, name="speed2")
    prepared = []
    for i, test in enumerate(tests):
        if isinstance(test, Kinematics) or _is_pulses(test):
            raise InputError("several tests: give paths or CrashTest values (conditioned "
                             "kinematics go to calibrate_tests)")
        v = speed_in_mps(per["speed_kmh"][i], per["speed_mps"][i])
        prepared.append(prepare_fit(
            test, model, channel=per["channel"][i], channel2=channel2, unit=per["unit"][i],
            mass_kg=per["mass_kg"][i], speed_kmh=None if v is None else v * 3.6,
            mass2_kg=mass2_kg, speed2_kmh=None if v2 is None else v2 * 3.6, filter=filter,
            contact=contact, free_line_ends=free_line_ends,
            static_crush_m=per["static_crush_m"][i]))
    if window is None:
        window = "contact-end" if getattr(model, "unloading", None) else DEFAULT_WINDOW
    return calibrate_tests(prepared, model, test_weights=test_weights, window=window,
                           fixed=fixed, free_line_ends=free_line_ends, **options)


def _open(test, *, unit, mass_kg, speed_kmh, static_crush_m=None):
    from ..io import CrashTest, open_test

    if isinstance(test, CrashTest):
        if unit is not None:
            raise InputError("unit applies to a CSV file, not to a test already read")
        if mass_kg is None and speed_kmh is None and static_crush_m is None:
            return test
        number = test.vehicles[0].number if test.vehicles else 1
        return test.with_vehicle(number, mass_kg=mass_kg, speed_kmh=speed_kmh,
                                 static_crush_m=static_crush_m)
    return open_test(test, unit=unit, mass_kg=mass_kg, speed_kmh=speed_kmh,
                     static_crush_m=static_crush_m)


def fit_test(path, model, **options: Any) -> Fit:
    """The former name of :func:`calibrate` (a test and a model value)."""
    return calibrate(path, model, **options)


def _calibrate_test(test, model, *, channel, channel2, unit, mass_kg, speed_kmh, mass2_kg,
                    speed2_kmh, filter, contact, free_line_ends, fixed, window,
                    static_crush_m=None, **options) -> Fit:
    prepared = prepare_fit(test, model, channel=channel, channel2=channel2, unit=unit,
                           mass_kg=mass_kg, speed_kmh=speed_kmh, mass2_kg=mass2_kg,
                           speed2_kmh=speed2_kmh, filter=filter, contact=contact,
                           free_line_ends=free_line_ends, static_crush_m=static_crush_m)
    return calibrate_prepared(prepared, model, fixed=fixed, window=window,
                              free_line_ends=free_line_ends, **options)


def prepare_fit(
    test,
    model,
    *,
    channel: int | str | None = None,
    channel2: int | str | None = None,
    unit: str | None = None,
    mass_kg: float | None = None,
    speed_kmh: float | None = None,
    mass2_kg: float | None = None,
    speed2_kmh: float | None = None,
    filter: str | None = "cfc60",
    contact: str | float = "file",
    free_line_ends: bool = False,
    static_crush_m: float | None = None,
) -> dict[str, Any]:
    """Read a test and condition its channel(s): everything a fit needs from the test.

    The arguments are those of :func:`calibrate`. The returned dict is plain
    data (the pulses as :class:`~crashlpm.signals.integrate.Kinematics`, the
    masses and speeds, the restraint's fixed line ends, the provenance), so
    it can be sent to a process that cannot read the test's path
    (:func:`calibrate_prepared` runs the calibration from it).
    """
    from ..analysis import analyze_channel, channel_keys, own_speed, pick_channel

    test = _open(test, unit=unit, mass_kg=mass_kg, speed_kmh=speed_kmh,
                 static_crush_m=static_crush_m)
    average = None
    if channel is not None and len(channel_keys(channel)) > 1:
        # the mean of several channels ("93+94"): conditioned as one channel, the
        # spread between them and each one's Cm kept in the provenance
        first = analyze_channel(test, channel, filter=filter, contact=contact)
        info = first.channel
        per = first.average["metrics"]
        alone = [analyze_channel(test, k, filter=filter, contact=contact).pulse
                 for k in first.average["channels"]]
        average = {"channels": first.average["channels"], "spread": first.average["spread"],
                   "spread_conditioned": _pulse_spread([p.kinematics for p in alone]),
                   "max_crush_m": (per.get("max_crush_m") or {}).get("channels"),
                   "metrics": per}
    else:
        info = pick_channel(test, None if channel is None else str(channel))
        first = analyze_channel(test, info.number, filter=filter, contact=contact)
    veh = first.vehicle
    m1 = mass_kg if mass_kg is not None else (None if veh is None else veh.mass_kg)
    if m1 is None or not (m1 > 0):
        raise InputError(f"{test.source}: no test mass for channel {info.number}; "
                         "give mass_kg")
    v1 = first.pulse.speed_mps
    pulses = [first.pulse.kinematics]
    prov: dict[str, Any] = {
        "path": str(test.source), "format": test.format, "test_id": test.test_id,
        "title": test.title, "channel": info.number, "channel_name": info.name,
        "filter": first.pulse.filter, "contact": first.pulse.contact.to_dict(),
        "bias_mps2": first.pulse.bias_mps2, "sign": first.pulse.sign,
        "crashlpm_version": __version__,
    }
    if average is not None:  # a channel that can be read again: "93+94"
        prov.update({"channel": info.code, "average": average})
    m2 = v2 = None
    two = len(model.body_names) > 1
    if two:
        info2 = test.info(str(channel2)) if channel2 is not None else None
        if model.second_mass is not None:
            m2, src = (mass2_kg, "given") if mass2_kg is not None else _file_mass2(
                test, model, info2)
            if m2 is None:
                raise InputError(f"model {model.name!r} needs {model.second_mass}: "
                                 "give mass2_kg")
            prov["mass2_source"] = src
            if (test.format in getattr(model, "parts_of_test_mass", ()) and mass_kg is None
                    and src != "file" and m1 > m2):
                # the test mass holds both bodies (an NHTSA test weight includes the
                # dummies; a compartment is part of its vehicle): the first body is
                # the rest, so that both carry the test's momentum
                m1 = m1 - m2
                prov["mass_note"] = f"first body = test mass less the second's {m2:g} kg"
        if info2 is not None:
            if getattr(model, "second_speed", False):
                # speeds over the ground as the file gives them (a parked target: 0);
                # condition in the frame where the target meets the bullet at the
                # closing speed, then shift back to the target's own speed
                v2 = own_speed(test, info2, speed2_kmh)
                vc = v1 + v2
                second = analyze_channel(test, info2.number, filter=filter, contact=contact,
                                         speed_kmh=vc * 3.6)
                k2 = second.pulse.kinematics
                shift = vc - v2
                second_kin = Kinematics(t=k2.t, a=k2.a, v=k2.v - shift, x=k2.x - shift * k2.t)
            else:
                second = analyze_channel(test, info2.number, filter=filter, contact=contact,
                                         speed_kmh=v1 * 3.6)
            if not getattr(model, "second_speed", False):
                second_kin = second.pulse.kinematics
            k1, k2 = _common_grid(pulses[0], second_kin)
            pulses = [k1, k2]
            prov.update({"channel2": info2.number, "channel2_name": info2.name})
        elif getattr(model, "second_speed", False) and speed2_kmh is not None:
            if not (speed2_kmh >= 0):
                raise InputError(f"--speed2-kmh must be a speed >= 0 km/h, got {speed2_kmh!r}")
            v2 = speed2_kmh / 3.6
    elif channel2 is not None:
        raise InputError(f"model {model.name!r} has one body: channel2 does not apply")
    ends = _restraint_ends(model, pulses) if not free_line_ends else {}
    return {"pulses": pulses, "mass_kg": float(m1), "speed_mps": v1, "mass2_kg": m2,
            "speed2_mps": v2, "fixed": ends, "provenance": prov,
            "static_crush_m": None if veh is None or two else veh.max_static_crush_m}


def _pulse_spread(kins) -> dict[str, float]:
    """Spread between conditioned pulses of one test (same step, from contact), g:
    ``rms_between_g`` over every pair's difference and ``max_abs_diff_g`` of any
    pulse from their mean, over the span they share."""
    n = min(k.a.size for k in kins)
    stack = np.vstack([np.asarray(k.a[:n], float) for k in kins])
    pairs = [stack[i] - stack[j] for i in range(len(kins)) for j in range(i + 1, len(kins))]
    return {"rms_between_g": float(np.sqrt(np.mean(np.square(pairs))) / G),
            "max_abs_diff_g": float(np.abs(stack - stack.mean(axis=0)).max() / G),
            "t_span_s": [float(kins[0].t[0]), float(kins[0].t[n - 1])]}


def calibrate_prepared(test: Mapping[str, Any], model, *, fixed=None, window=None,
                       **options) -> Fit:
    """Calibrate ``model`` to a test read by :func:`prepare_fit` (or a list of them:
    one parameter set for several tests, see :func:`calibrate`).

    ``options`` are the calibration keywords of :func:`calibrate`
    (objective, optimizer, seed, settings, bounds, ...); ``fixed`` adds to
    the test's fixed line ends.
    """
    if isinstance(test, (list, tuple)):
        from .multi import calibrate_tests

        if window is None:
            window = "contact-end" if getattr(model, "unloading", None) else DEFAULT_WINDOW
        return calibrate_tests(list(test), model, fixed=fixed, window=window, **options)
    fixed_all = dict(test["fixed"])
    fixed_all.update(dict(fixed or {}))
    if window is None:
        window = "contact-end" if getattr(model, "unloading", None) else DEFAULT_WINDOW
    return calibrate_pulses(
        test["pulses"], model, mass_kg=test["mass_kg"], speed_mps=test["speed_mps"],
        mass2_kg=test["mass2_kg"], speed2_mps=test["speed2_mps"], window=window,
        fixed=fixed_all, provenance=test["provenance"],
        static_crush_m=test.get("static_crush_m"), **options)


def _restraint_ends(model, pulses) -> dict[str, float]:
    """Ends of a piecewise restraint's lines from the test (occupant model).

    The restraint's stiffness line ends at the largest belt stretch of the
    test (occupant travel relative to the vehicle less the slack) and its
    damping line at the largest relative speed, as the structure's lines
    end at Cm and v0.
    """
    out: dict[str, float] = {}
    if len(pulses) < 2 or model.name != "occupant":
        return out
    slack = getattr(model, "slack_m", 0.0)
    rel_x = pulses[1].x - pulses[0].x - (slack if isinstance(slack, (int, float)) else 0.0)
    rel_v = pulses[1].v - pulses[0].v
    for spec in model.specs:
        if spec.end_of is None or not spec.name.startswith("r"):
            continue
        if spec.end_of == "max_crush" and rel_x.max() > 0:
            out[spec.name] = float(rel_x.max())
        elif spec.end_of == "impact_speed" and rel_v.max() > 0:
            out[spec.name] = float(rel_v.max())
    return out


def _file_mass2(test, model, info2=None) -> tuple[float | None, str]:
    """The second body's mass from the file and where it comes from: the
    occupant's (the embedded demo's metadata, or the dummy of the EV5 OCCUPANT
    record at the seat of ``info2``, see :mod:`crashlpm.io.atd`) or vehicle 2's."""
    if model.second_mass and "occupant" in model.second_mass:
        m = test.metadata.get("occupant_mass_kg")
        if m:
            return float(m), "file"
        occ = [o for o in test.metadata.get("occupants", []) if o.get("mass_kg")]
        if info2 is not None:
            occ = [o for o in occ if o.get("position") == info2.position
                   and (info2.vehicle is None or o.get("vehicle") == info2.vehicle)]
        if len(occ) == 1:
            o = occ[0]
            return float(o["mass_kg"]), f"dummy {o['dummy']} ({o['mass_source']})"
        return None, ""
    for v in test.vehicles:
        if v.number == 2 and v.mass_kg:
            return float(v.mass_kg), "file"
    return None, ""
