"""``crashlpm simulate [FIT.json]``: one run of a model with given parameters.

The file (positional, or ``--params``) is either ``{name: value}`` (SI)
or a fit file (``model``, ``parameters``, ``mass_kg``, ``speed_kmh`` and
optionally ``model_options``, ``mass2_kg``, ``speed2_kmh``); with a fit
file, ``--model``, ``--mass-kg`` and ``--speed-kmh`` default from it.
Model options not given are taken from the fit file or inferred from the
parameter names (``k1..k5``: three breakpoints; ``ku_ratio``: plastic
unloading). The run is :meth:`crashlpm.calibrate.Fit.simulate`, the same as
one row of ``crashlpm predict`` (same extrapolation default, step and
length).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping

from ..calibrate.fitfile import load_parameters
from ..calibrate.fitfile import positive_number as _number
from ..errors import FormatError, InputError
from ..metricspec import METRIC_KEYS, METRICS, MK
from ..units import mps_to_kmh
from .common import (
    add_model_flags,
    finite_float,
    format_table,
    model_options,
    positive_float,
    print_json,
)
from .fit_options import add_extrapolation_option, add_fit_argument, add_speeds_option, fit_path
from .help_text import ExamplesFormatter, examples
from .series_out import add_series_options, check_series_options, write_simulation

__all__ = ["add_parser", "run", "load_parameters", "add_run_options"]


def add_run_options(p: argparse.ArgumentParser, *, modal: bool = False) -> None:
    """``--model``, ``--params`` and the masses, shared with ``modal``."""
    from ..families import model_help

    p.add_argument("--model", metavar="NAME",
                   help=f"{model_help(modal=modal)} (default: the fit file's)")
    add_fit_argument(p, what="{name: value} in SI units, or a fit file")
    p.add_argument("--mass-kg", type=positive_float, metavar="M",
                   help="mass of the (first) vehicle, kg; double-smd: chassis M1")
    p.add_argument("--mass2-kg", type=positive_float, metavar="M2",
                   help="second mass, kg: occupant, target vehicle or compartment M2")
    if not modal:
        add_speeds_option(p, help="impact speed of the (first) vehicle, km/h", one=True)
        p.add_argument("--speed2-kmh", type=finite_float, metavar="V2",
                       help="two-vehicle: the target's speed towards the bullet, km/h (default 0)")
    add_model_flags(p, shape=not modal)
    p.add_argument("--json", action="store_true", help="print JSON")


#: ``simulate``'s and ``modal``'s spelling of the run's keywords, for the messages of
#: :meth:`crashlpm.calibrate.Fit.simulation_settings`
RUN_OPTIONS = {"mass_kg": "--mass-kg", "mass2_kg": "--mass2-kg", "speed_kmh": "--speed-kmh",
               "speed_mps": "--speed-kmh", "speed2_kmh": "--speed2-kmh",
               "speed2_mps": "--speed2-kmh"}


def _model_and_file(args: argparse.Namespace):
    """``(model, params, file)``: the model of the options and the parameter file."""
    from ..models import model_for_parameters

    args.params = fit_path(args)
    params, fit = load_parameters(args.params)
    if fit.get("model") is not None and not isinstance(fit["model"], str):
        raise FormatError(f"\"model\" must be a model name, got {fit['model']!r}",
                          path=args.params)
    name = args.model or fit.get("model")
    if not name:
        raise InputError(f"{args.params}: not a fit file: give the model with --model")
    if args.model and fit.get("model") and fit["model"] != args.model:
        raise InputError(f"{args.params}: a fit of model {fit['model']!r}, "
                         f"but --model is {args.model!r}")
    base = fit.get("model_options") or fit.get("options") or {}
    if not isinstance(base, Mapping):
        raise FormatError("\"model_options\" must be an object {option: value}",
                          path=args.params)
    base = dict(base) if args.model in (None, fit.get("model")) else {}
    options = model_options(args, base)
    try:
        model = model_for_parameters(name, params, options)
    except InputError as exc:
        if args.model:  # the model named on the command line
            raise
        raise InputError(f"{args.params}: {exc}") from None  # the file's model
    model.vector(params, source=args.params)
    return model, params, fit


def resolve(args: argparse.Namespace, *, modal: bool = False):
    """``(model, params, run)``: the model, its parameters and the masses and speeds of
    the run (:meth:`~crashlpm.calibrate.Fit.simulation_settings` of :func:`as_fit`)."""
    fit, run = as_fit(args, modal=modal)
    return fit.get_model(), dict(fit.parameters), run


def _first_body(args, raw, model, *, modal: bool) -> tuple[float, float | None]:
    """The first body's mass and speed: the options', else the file's (named when missing)."""
    m1 = args.mass_kg if args.mass_kg is not None else _number(raw, "mass_kg", args.params,
                                                               mass=True)
    if m1 is None:
        raise InputError(f"give the mass with --mass-kg (the parameter file {args.params} "
                         "has no mass_kg)")
    if model.second_mass is not None and args.mass2_kg is None \
            and _number(raw, "mass2_kg", args.params, mass=True) is None:
        raise InputError(f"model {model.name!r} needs --mass2-kg ({model.second_mass}); "
                         f"the parameter file {args.params} has no mass2_kg")
    if modal:
        return m1, None
    speeds = args.speeds_kmh or []
    if len(speeds) > 1:
        raise InputError(f"simulate runs one speed, got {len(speeds)} "
                         "(crashlpm predict runs several)")
    v = speeds[0] if speeds else _number(raw, "speed_kmh", args.params)
    if v is None:
        raise InputError("give the impact speed with --speed-kmh "
                         f"(the parameter file {args.params} has no speed_kmh)")
    v2 = raw.get("speed2_kmh")
    if v2 is not None and (isinstance(v2, bool) or not isinstance(v2, (int, float))
                           or not math.isfinite(v2)):
        raise FormatError(f"\"speed2_kmh\" must be a finite number, got {v2!r}",
                          path=args.params)
    return m1, v


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("simulate", help="one run of a model with given parameters",
                       description="Simulate a lumped-parameter model with given parameters "
                       "and print its metrics and time series.",
        formatter_class=ExamplesFormatter, epilog=examples(
        "crashlpm simulate --params fit.json --speed-kmh 64 --csv run64.csv",
        "crashlpm simulate --model kelvin-linear --params p.json --mass-kg 1500 --speed-kmh 56 --json"))
    add_run_options(p)
    p.add_argument("--scheme", default=None, choices=("verlet", "euler-seed", "rk4"),
                   help="integration scheme (default: the fit's, else verlet; euler-seed: "
                   "Munyazikwiye et al.'s explicit Euler, Eqs 3-4)")
    p.add_argument("--dt", type=positive_float, default=None, metavar="S",
                   help="time step, s (default: the fit's, else 1e-4: 10 kHz)")
    p.add_argument("--duration", type=positive_float, default=None, metavar="S",
                   help="simulated time from contact, s (default 0.2, longer when the fit's "
                   "tm needs it, as predict)")
    add_extrapolation_option(p)
    add_series_options(p)
    return p


def as_fit(args: argparse.Namespace, *, modal: bool = False):
    """``(fit, run)``: the :class:`~crashlpm.calibrate.Fit` of the options and the
    parameter file, and the masses and speeds of the run: the options' over the
    fit's (:meth:`~crashlpm.calibrate.Fit.simulation_settings`, the rule of
    ``predict`` and ``Fit.simulate`` too)."""
    from ..calibrate import Fit, load_fit
    from ..spelling import spelled_as

    model, params, raw = _model_and_file(args)
    m1, v = _first_body(args, raw, model, modal=modal)
    shaped = any(getattr(args, k, None) is not None
                 for k in ("breakpoints", "unloading", "barrier_contact")) or args.option
    with spelled_as(RUN_OPTIONS):
        if raw and all(raw.get(k) is not None for k in ("model", "mass_kg", "speed_kmh")) \
                and not shaped and model.name == raw["model"]:
            fit = load_fit(raw, source=args.params)
        else:
            built = {"model": model.name, "model_options": model.options(),
                     "parameters": params, "mass_kg": m1,
                     "speed_kmh": raw.get("speed_kmh") if v is None else v}
            if built["speed_kmh"] is None:  # modal: no run, a speed the fit file needs
                built["speed_kmh"] = 1.0
            for key in ("dt_s", "metrics_model", "scheme", "mass2_kg", "speed2_kmh"):
                if raw.get(key) is not None and (key not in ("mass2_kg", "speed2_kmh")
                                                 or model.second_mass is not None):
                    built[key] = raw[key]
            fit = Fit.from_dict(built, source=args.params)
        run = fit.simulation_settings(
            mass_kg=m1, speed_kmh=None if modal else v, mass2_kg=args.mass2_kg,
            speed2_kmh=None if modal else getattr(args, "speed2_kmh", None))
    if modal:
        run.pop("speed_mps", None)
        run.pop("speed2_mps", None)
    return fit, run


def _label(key: str) -> str:
    """A metric's declared name, with its symbol where it is not a word of the name."""
    spec = METRICS[key]
    return spec.name if spec.symbol.lower() in spec.name.lower() else spec.label


def _prediction_warnings(fit, masses, args) -> tuple[list[str], list[str]]:
    """The warnings and notes ``crashlpm predict`` gives this run (outside the
    calibrated range, a line extrapolated or clamped, ...), in its words: the run
    as a one-row prediction."""
    from ..predict import predict

    v2 = masses.get("speed2_mps")
    pred = predict(fit, points=[(masses["mass_kg"], mps_to_kmh(masses["speed_mps"]))],
                   mass2_kg=masses.get("mass2_kg"),
                   speed2_kmh=None if v2 is None else mps_to_kmh(v2),
                   extrapolation=args.extrapolation, scheme=args.scheme, dt_s=args.dt,
                   duration_s=args.duration, band=False)
    return list(pred.warnings), list(pred.notes)


def run(args: argparse.Namespace) -> int:
    from ..analysis import barrier_force, run_metrics
    from ..errors import ParameterError

    check_series_options(args)
    fit, masses = as_fit(args)
    model = fit.get_model()
    try:
        res = fit.simulate(dt_s=args.dt, duration_s=args.duration, scheme=args.scheme,
                           extrapolation=args.extrapolation, **masses)
    except ParameterError as exc:  # the step limit of the parameters: name their file
        if str(args.params) in str(exc):
            raise
        raise ParameterError(f"{args.params}: {exc}") from None
    finite = not (res.nonfinite or res.diverged)
    written = write_simulation(args, res)
    metrics = run_metrics(res) if finite else [{} for _ in res.bodies]
    series = res.series()
    if len(res.bodies) > 1:
        for m, d in zip(metrics, series["masses"]):
            d["metrics"] = m
    payload = {
        "model": model.name,
        "options": model.options(),
        "parameters": res.parameters,
        "mass_kg": masses["mass_kg"],
        "speed_kmh": mps_to_kmh(masses["speed_mps"]),
        "scheme": res.scheme,
        "dt_s": res.dt_s,
        "extrapolation": res.extrapolation,
        "flags": res.flags,
        "notes": list(res.notes),
        "metrics": metrics[0],
        "series": series,
    }
    warnings, notes = _prediction_warnings(fit, masses, args) if finite else ([], [])
    payload["warnings"] = warnings
    barrier = barrier_force(res)
    if barrier is not None:
        payload["barrier"] = barrier
    if "mass2_kg" in masses:
        payload["mass2_kg"] = masses["mass2_kg"]
    if "speed2_mps" in masses:
        payload["speed2_kmh"] = mps_to_kmh(masses["speed2_mps"])
    if args.json:
        print_json(payload)
        return 0
    opts = ", ".join(f"{k} {v}" for k, v in model.options().items())
    print(f"{model.name} ({opts}) at {mps_to_kmh(masses['speed_mps']):.4g} km/h, "
          f"{masses['mass_kg']:g} kg; scheme {res.scheme}, dt {res.dt_s:g} s, "
          f"{res.t.size} samples")
    rows = []
    keys = METRIC_KEYS
    if any(MK.crush_share_m in m for m in metrics):   # two-vehicle: each car's part
        keys += (MK.crush_share_m,)
    for k in keys:
        rows.append([_label(k)] + [m.get(k) for m in metrics] + [METRICS[k].unit])
    print(format_table(["metric"] + [b.name for b in res.bodies] + ["unit"], rows,
                       align="l" + "r" * len(res.bodies) + "l"))
    for note in dict.fromkeys([*res.notes, *notes]):
        print(f"note: {note}")
    for w in warnings:
        print(f"warning: {w}")
    for line in written:
        print(line)
    return 0
