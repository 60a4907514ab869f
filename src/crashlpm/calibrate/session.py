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

import sys
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .. import __version__
from ..errors import InputError
from ..signals.integrate import Kinematics
from ..spelling import spell
from ..units import G, kmh_to_mps, mps_to_kmh
from .fit import calibrate_pulses
from .request import (
    CalibrationOptions,
    TestReading,
    default_window,
    options_from_keywords,
    reading_from_keywords,
)
from .result import Fit

__all__ = ["calibrate_request", "prepare_fit", "prepare_tests",
           "calibrate_prepared", "fit_test"]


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


def calibrate_request(tests: Sequence[Any], model, reading: TestReading,
                      options: CalibrationOptions, *, progress=None,
                      provenance: Mapping[str, Any] | None = None) -> Fit:
    """Calibrate ``model`` to ``tests`` read by ``reading`` with ``options``: the one
    route of :func:`calibrate`, ``crashlpm fit`` and a batch's fits (``provenance``:
    of conditioned kinematics, which carry none)."""
    tests = list(tests)
    if len(tests) == 1 and _is_pulses(tests[0]):
        return _calibrate_kinematics(tests[0], model, reading, options, progress,
                                     provenance=provenance)
    if provenance is not None:
        raise InputError("provenance applies to conditioned kinematics; a test read by "
                         "calibrate records its own")
    prepared = prepare_tests(tests, model, reading, window=options.window,
                             free_line_ends=options.free_line_ends)
    return calibrate_prepared(prepared, model, options=options, progress=progress)


def _model_of(model, model_options, *, tests: int):
    from ..models import Model, fit_default_options, get_model

    if isinstance(model, str):  # a name takes the fit's defaults, as `crashlpm fit` does
        options = dict(model_options or {})
        defaults = fit_default_options(model, options, tests=tests)
        return get_model(model, **{**defaults, **options})
    if not isinstance(model, Model):
        raise InputError(f"model must be a model name or a crashlpm.models model, got {model!r}")
    if model_options:
        raise InputError("model_options apply to a model name, not to a model value")
    return model


def _calibrate_kinematics(pulses, model, reading: TestReading, options: CalibrationOptions,
                          progress, provenance=None) -> Fit:
    """Conditioned kinematics: :func:`~crashlpm.calibrate.fit.calibrate_pulses`."""
    (one,) = reading.per_test(1)
    kw = options.search_keywords()
    if kw.pop("test_weights") not in (None, (1.0,), [1.0]):
        raise InputError("test_weights: the kinematics of one test take no weights")
    return calibrate_pulses(pulses, model, mass_kg=one.mass_kg, speed_mps=one.speed_mps,
                            mass2_kg=one.mass2_kg, speed2_mps=one.speed2_mps,
                            static_crush_m=one.static_crush_m, progress=progress,
                            provenance=provenance, **kw)


def prepare_tests(tests: Sequence[Any], model, reading: TestReading, *, window=None,
                  free_line_ends: bool = False) -> list[dict[str, Any]]:
    """:func:`prepare_fit` of every test, each with its own reading
    (:meth:`TestReading.per_test`, the one per-test rule)."""
    readings = reading.per_test(len(tests))
    out = []
    for test, one in zip(tests, readings):
        if _is_pulses(test):
            raise InputError("several tests: give paths or CrashTest values (conditioned "
                             "kinematics go to calibrate_tests)")
        out.append(prepare_fit(test, model, one, window=window, free_line_ends=free_line_ends))
    return out


def _open(test, reading: TestReading):
    from ..io import CrashTest, open_test

    mass_kg, speed_kmh, static = reading.mass_kg, reading.speed_kmh, reading.static_crush_m
    if isinstance(test, CrashTest):
        if reading.unit is not None:
            raise InputError(f"{spell('unit')} applies to a CSV file, not to a test already read")
        if mass_kg is None and speed_kmh is None and static is None:
            return test
        number = test.vehicles[0].number if test.vehicles else 1
        return test.with_vehicle(number, mass_kg=mass_kg, speed_kmh=speed_kmh,
                                 static_crush_m=static)
    return open_test(test, unit=reading.unit, mass_kg=mass_kg, speed_kmh=speed_kmh,
                     static_crush_m=static)


def fit_test(path, model, **options: Any) -> Fit:
    """The former name of :func:`calibrate`; removed in crashlpm 0.3."""
    import warnings

    warnings.warn("crashlpm.calibrate.session.fit_test is crashlpm.calibrate; fit_test is "
                  "removed in crashlpm 0.3", FutureWarning, stacklevel=2)
    return _front_door()(path, model, **options)


def _front_door():
    """:func:`crashlpm.calibrate`, read from this module's package (which binds it from
    :mod:`crashlpm.calibrate.front`): the front door calls this module, so this
    module does not import it back."""
    return sys.modules[__package__].calibrate


def __getattr__(name: str):
    if name == "calibrate":  # its former home
        import warnings

        warnings.warn("crashlpm.calibrate.session.calibrate is crashlpm.calibrate; the "
                      "name here is removed in crashlpm 0.3", FutureWarning, stacklevel=2)
        return _front_door()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def prepare_fit(test, model, reading: TestReading | None = None, *,
                window: str | tuple[float, float] | None = None,
                free_line_ends: bool = False, **keywords: Any) -> dict[str, Any]:
    """Read one test and condition its channel(s): everything a fit needs from the test.

    ``reading`` is the test's :class:`~crashlpm.calibrate.request.TestReading`
    (one value per field), or its fields as keywords (those of
    :func:`calibrate`). The channels are checked first
    (:func:`~crashlpm.calibrate.data_checks.check_channels`): their quality
    flags become the fit's warnings, and samples without value inside the
    calibration window (``window``, default the model's) are refused. The
    returned dict is plain data (the pulses as
    :class:`~crashlpm.signals.integrate.Kinematics`, the masses and speeds,
    the restraint's fixed line ends, the provenance, the warnings), so it
    can be sent to a process that cannot read the test's path
    (:func:`calibrate_prepared` runs the calibration from it).
    """
    from ..analysis import analyze_channel, channel_keys, own_speed, pick_channel
    from .data_checks import check_channels

    if reading is None:
        reading = reading_from_keywords(**keywords)
    elif keywords:
        raise InputError(f"give a reading or its keywords, not both: {', '.join(keywords)}")
    (reading,) = reading.per_test(1)
    channel, filter, contact = reading.channel, reading.filter, reading.contact
    test = _open(test, reading)
    average = None
    if channel is not None and len(channel_keys(channel)) > 1:
        # the mean of several channels ("93+94"): conditioned as one channel, the
        # spread between them and each one's Cm kept in the provenance
        first = analyze_channel(test, channel, filter=filter, contact=contact)
        info = first.channel
        per = first.average["metrics"]
        alone = [analyze_channel(test, k, filter=filter, contact=contact)
                 for k in first.average["channels"]]
        used = [a.channel for a in alone]
        average = {"channels": first.average["channels"], "spread": first.average["spread"],
                   "spread_conditioned": _pulse_spread([a.pulse.kinematics for a in alone]),
                   "max_crush_m": (per.get("max_crush_m") or {}).get("channels"),
                   "metrics": per}
    else:
        info = pick_channel(test, None if channel is None else str(channel))
        first = analyze_channel(test, info.number, filter=filter, contact=contact)
        used = [info]
    veh = first.vehicle
    m1 = reading.mass_kg if reading.mass_kg is not None else (
        None if veh is None else veh.mass_kg)
    if m1 is None or not (m1 > 0):
        raise InputError(f"{test.source}: no test mass for channel {info.number}; "
                         f"give {spell('mass_kg')}")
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
    second = None
    if two:
        info2 = test.info(str(reading.channel2)) if reading.channel2 is not None else None
        if model.second_mass is not None:
            m2, src = (reading.mass2_kg, "given") if reading.mass2_kg is not None \
                else _file_mass2(test, model, info2)
            if m2 is None:
                raise InputError(f"model {model.name!r} needs {model.second_mass}: "
                                 f"give {spell('mass2_kg')}")
            prov["mass2_source"] = src
            if (test.format in getattr(model, "parts_of_test_mass", ())
                    and reading.mass_kg is None and src != "file" and m1 > m2):
                # the test mass holds both bodies (an NHTSA test weight includes the
                # dummies; a compartment is part of its vehicle): the first body is
                # the rest, so that both carry the test's momentum
                m1 = m1 - m2
                prov["mass_note"] = f"first body = test mass less the second's {m2:g} kg"
        speed2_kmh = reading.speed2_kmh
        if info2 is not None:
            filter2 = reading.filter_second
            if getattr(model, "second_speed", False):
                # speeds over the ground as the file gives them (a parked target: 0);
                # condition in the frame where the target meets the bullet at the
                # closing speed, then shift back to the target's own speed
                v2 = own_speed(test, info2, speed2_kmh)
                vc = v1 + v2
                second = analyze_channel(test, info2.number, filter=filter2, contact=contact,
                                         speed_kmh=mps_to_kmh(vc))
                k2 = second.pulse.kinematics
                shift = vc - v2
                second_kin = Kinematics(t=k2.t, a=k2.a, v=k2.v - shift, x=k2.x - shift * k2.t)
            else:
                second = analyze_channel(test, info2.number, filter=filter2, contact=contact,
                                         speed_kmh=mps_to_kmh(v1))
                second_kin = second.pulse.kinematics
            k1, k2 = _common_grid(pulses[0], second_kin)
            pulses = [k1, k2]
            prov.update({"channel2": info2.number, "channel2_name": info2.name,
                         "filter2": second.pulse.filter})
        elif getattr(model, "second_speed", False) and speed2_kmh is not None:
            if not (speed2_kmh >= 0):
                raise InputError(f"{spell('speed2_kmh')} must be a speed >= 0 km/h, got "
                                 f"{speed2_kmh!r}")
            v2 = kmh_to_mps(speed2_kmh)
    elif reading.channel2 is not None:
        raise InputError(f"model {model.name!r} has one body: {spell('channel2')} does not apply")
    warnings = check_channels(test, [(a, first) for a in used]
                              + ([] if second is None else [(second.channel, second)]),
                              window=default_window(model) if window is None else window)
    ends = _restraint_ends(model, pulses) if not free_line_ends else {}
    return {"pulses": pulses, "mass_kg": float(m1), "speed_mps": v1, "mass2_kg": m2,
            "speed2_mps": v2, "fixed": ends, "provenance": prov, "warnings": warnings,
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


def calibrate_prepared(test: Mapping[str, Any] | Sequence[Mapping[str, Any]], model, *,
                       options: CalibrationOptions | None = None, progress=None,
                       **keywords: Any) -> Fit:
    """Calibrate ``model`` to a test read by :func:`prepare_fit` (or a list of them:
    one parameter set for several tests, see :func:`calibrate`).

    ``options`` (:class:`~crashlpm.calibrate.request.CalibrationOptions`), or
    its fields as keywords; ``fixed`` adds to each test's fixed line ends.
    """
    from .multi import calibrate_tests

    if options is None:
        options = options_from_keywords(**keywords)
    elif keywords:
        raise InputError(f"give options or their keywords, not both: {', '.join(keywords)}")
    tests = list(test) if isinstance(test, (list, tuple)) else [test]
    kw = options.search_keywords()
    if len(tests) > 1:
        return calibrate_tests(tests, model, progress=progress, **kw)
    (one,) = tests
    if kw.pop("test_weights") not in (None, (1.0,), [1.0]):
        raise InputError(f"{spell('test_weights')}: one test, one weight at most")
    return calibrate_pulses(
        one["pulses"], model, mass_kg=one["mass_kg"], speed_mps=one["speed_mps"],
        mass2_kg=one["mass2_kg"], speed2_mps=one["speed2_mps"],
        static_crush_m=one.get("static_crush_m"), provenance=one["provenance"],
        warnings=one.get("warnings") or (), progress=progress,
        **{**kw, "fixed": {**dict(one["fixed"]), **dict(kw["fixed"] or {})}})


def _restraint_ends(model, pulses) -> dict[str, float]:
    """Ends of a piecewise restraint's lines from the test (occupant model).

    The restraint's stiffness line ends at the largest belt stretch of the
    test (occupant travel relative to the vehicle less the slack) and its
    damping line at the largest relative speed, as the structure's lines
    end at Cm and v0.
    """
    out: dict[str, float] = {}
    if len(pulses) < 2 or not callable(getattr(model, "slack_of", None)):  # no restraint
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
    if callable(getattr(model, "slack_of", None)):  # a restrained occupant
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
