"""``crashlpm fit PATH --channel N --model NAME --out FIT.json``."""

from __future__ import annotations

import argparse
import math
import sys
import time

from ..metricspec import FIT_SUMMARY_KEYS, heading
from .common import (
    add_model_flags,
    check_output,
    finite_float,
    format_table,
    model_options,
    positive_float,
    print_json,
)


def _pairs(text: str) -> dict[str, str]:
    out = {}
    for item in text.split(","):
        if not item.strip():
            continue
        if "=" not in item:
            raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def _num(text: str, what: str) -> float:
    """:func:`finite_float` with the parameter's name in the message."""
    try:
        return finite_float(text)
    except argparse.ArgumentTypeError as exc:
        raise argparse.ArgumentTypeError(f"{what}: {exc}") from None


def _bounds(text: str) -> dict[str, tuple[float, float]]:
    out = {}
    for k, v in _pairs(text).items():
        if ":" not in v:
            raise argparse.ArgumentTypeError(f"bounds of {k}: expected LOWER:UPPER, got {v!r}")
        lo, hi = v.split(":", 1)
        out[k] = (_num(lo, k), _num(hi, k))
    return out


def _fixed(text: str) -> dict[str, float]:
    return {k: _num(v, k) for k, v in _pairs(text).items()}


def _setting(text: str):
    out = {}
    for k, v in _pairs(text).items():
        try:
            out[k] = int(v)
        except ValueError:
            out[k] = _num(v, k)
    return out


def _per_test(kind, option: str):
    """One value for every test, or a comma list with one value per test."""
    def parse(text: str):
        items = [t.strip() for t in str(text).split(",")]
        if any(not t for t in items):
            raise argparse.ArgumentTypeError(f"empty item in {text!r}: give one value or one "
                                             "per test, separated by commas")
        vals = [kind(t) for t in items]
        return vals[0] if len(vals) == 1 else vals
    return parse


def _add_tests(p: argparse.ArgumentParser) -> None:
    """The tests and how to read them: one value for all tests or one per test."""
    p.add_argument("path", metavar="PATH", nargs="+",
                   help="EV5 folder, ISO-MME folder, CSV file, or embedded:demo; several "
                   "tests of one design get one parameter set")
    p.add_argument("--channel", type=_per_test(str, "--channel"), metavar="N[,N...]",
                   help="channel number, code or name (CSV: header or 1-based signal index); "
                   "one for all tests or one per test; N+N averages channels (e.g. 93+94, "
                   "the left and right rear floor; 93+94,12 for two tests): the fit file "
                   "keeps the spread between them and each one's Cm")
    p.add_argument("--unit", type=_per_test(_unit, "--unit"), metavar="g|m/s2",
                   help="unit of the CSV signal columns (one for all tests or one per test)")
    p.add_argument("--mass-kg", type=_per_test(positive_float, "--mass-kg"), metavar="M[,M...]",
                   help="test mass, kg (overrides the file; one per test allowed)")
    p.add_argument("--speed-kmh", type=_per_test(positive_float, "--speed-kmh"),
                   metavar="V[,V...]",
                   help="impact speed, km/h (overrides the file; e.g. 48,64 for two tests)")
    p.add_argument("--test-weights", type=_per_test(positive_float, "--test-weights"),
                   metavar="W,W...",
                   help="weight of each test's objective (default equal)")


def _unit(text: str) -> str:
    if text not in ("g", "m/s2"):
        raise argparse.ArgumentTypeError(f"invalid choice {text!r} (choose from 'g', 'm/s2')")
    return text


def model_from_args(args):
    from ..models import fit_default_options, get_model

    options = model_options(args)
    defaults = fit_default_options(args.model, options, tests=len(args.path))
    return get_model(args.model, **{**defaults, **options})


def add_parser(sub) -> argparse.ArgumentParser:
    from ..calibrate.defaults import (
        DEFAULT_MODEL,
        DEFAULT_OBJECTIVE,
        DEFAULT_OPTIMIZER,
        DEFAULT_WINDOW,
    )

    p = sub.add_parser(
        "fit", help="calibrate a model to a test channel and write a fit file",
        description="Calibrate a lumped-parameter model to a measured crash pulse and "
        "write the fit file (JSON).")
    _add_tests(p)
    p.add_argument("--channel2", metavar="N",
                   help="second body's channel: the occupant's chest, or the other vehicle")
    p.add_argument("--mass2-kg", type=positive_float, metavar="M",
                   help="second body's mass, kg (occupant: default the file's dummy; "
                   "double-smd: the compartment, the chassis is the rest of the test mass)")
    p.add_argument("--speed2-kmh", type=finite_float, metavar="V",
                   help="two-vehicle: the target's speed over the ground toward the bullet, "
                   "km/h (0: parked; default the file's)")
    p.add_argument("--static-crush-m", type=_per_test(finite_float, "--static-crush-m"),
                   metavar="X[,X...]",
                   help="static crush measured after the test, m (CSV and ISO-MME; an EV5 "
                   "file's largest VEHICLE crush value is the default): the model's "
                   "permanent set is fitted to it when the model unloads plastically")
    p.add_argument("--model", default=DEFAULT_MODEL, metavar="NAME",
                   help="front-structure (default), kelvin-linear, kelvin-cubic, "
                   "kelvin-piecewise, occupant, two-vehicle, double-smd or body-engine "
                   "(occupant fits variant=front with a fitted slack and double-smd "
                   "unloading=plastic unless --option/--unloading shape them; "
                   "front-structure unloading_curve=bilinear, and from several tests "
                   "rate=cowper-symonds+viscous, each unless --option names it)")
    add_model_flags(p)
    p.add_argument("--optimizer", default=DEFAULT_OPTIMIZER, metavar="NAME",
                   help=f"ga, de, cmaes, pso, lsq, slsqp, ip or GLOBAL+LOCAL "
                   f"(default {DEFAULT_OPTIMIZER})")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--settings", type=_setting, default={}, metavar="K=V,...",
                   help="optimizer settings, e.g. pop_size=200,max_generations=300")
    p.add_argument("--objective", default=DEFAULT_OBJECTIVE,
                   help=f"sae-accel (Munyazikwiye et al. 2018), nsse (Munyazikwiye et al. 2017a) or mix (default "
                   f"{DEFAULT_OBJECTIVE})")
    p.add_argument("--weights", type=_fixed, default={}, metavar="K=W,...",
                   help="objective weights sae, x, v, a for nsse/mix")
    p.add_argument("--window", default=None, metavar="W",
                   help=f"contact-tm, contact-end, contact-rebound or START:END in s "
                   f"(default {DEFAULT_WINDOW}; contact-end for a model that unloads: "
                   f"front-structure, --unloading plastic)")
    p.add_argument("--bounds", type=_bounds, default={}, metavar="P=LO:HI,...",
                   help="bounds of parameters, SI")
    p.add_argument("--fix", type=_fixed, default={}, metavar="P=V,...",
                   help="parameters held fixed, SI")
    p.add_argument("--free-line-ends", action="store_true",
                   help="search the ends of the piecewise lines instead of fixing them at "
                   "the test's Cm and v0")
    p.add_argument("--scheme", default="verlet", choices=("verlet", "euler-seed", "rk4"),
                   help="integration scheme (default verlet)")
    p.add_argument("--filter", default="cfc60", metavar="NAME",
                   help="filter of the test channels (default cfc60)")
    p.add_argument("--out", required=True, metavar="FIT.json", help="fit file to write")
    p.add_argument("--json", action="store_true", help="print the fit file")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    return p


def get_model_bodies(result) -> str:
    """Name of the second body of a fit's model (``"compartment"``, ...)."""
    from ..models import get_model

    return get_model(result.model, **result.model_options).body_names[1]


#: occupant rows of the summary (keys of :func:`crashlpm.metrics.occupant_restraint_metrics`)
_OCCUPANT_ROWS = (("chest_peak_g", "chest peak (g)"), ("chest_clip3ms_g", "chest 3 ms (g)"),
                  ("restraint_onset_s", "restraint onset (s)"),
                  ("slack_taken_up_s", "slack taken up (s)"),
                  ("max_excursion_m", "excursion (m)"),
                  ("time_of_max_excursion_s", "t excursion (s)"))


def _print_averages(data) -> None:
    """One line per averaged channel: the spread between the channels and their Cm."""
    tests = data.get("tests") or [{"path": (data.get("provenance") or {}).get("path"),
                                   "average": (data.get("provenance") or {}).get("average")}]
    for t in tests:
        avg = t.get("average")
        if not avg:
            continue
        raw, cond = avg.get("spread") or {}, avg.get("spread_conditioned") or {}
        nan = float("nan")
        cms = ", ".join(f"{c:.4g}" for c in avg.get("max_crush_m") or [])
        where = f"{t['path']}: " if len(tests) > 1 else ""
        print(f"{where}average of channels {'+'.join(map(str, avg['channels']))}: rms "
              f"difference between them {cond.get('rms_between_g', nan):.4g} g conditioned "
              f"({raw.get('rms_between_g', nan):.4g} g raw), largest from the mean "
              f"{cond.get('max_abs_diff_g', nan):.4g} g; Cm of each {cms} m")


class _Progress:
    def __init__(self, stream, every_s: float = 0.5) -> None:
        self.stream, self.every, self.start = stream, every_s, time.perf_counter()
        self.last = self.start
        self.shown = False

    def __call__(self, c) -> None:
        now = time.perf_counter()
        if now - self.last >= self.every:
            self.last = now
            self.shown = True
            self.stream.write(f"\r  fit: {c.nfev} evaluations, best cost {c.best:.6g}, "
                              f"{now - self.start:.1f} s ")
            self.stream.flush()

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")


def run(args: argparse.Namespace) -> int:
    from ..calibrate.session import calibrate
    from ..io import write_json_atomic
    from .data_checks import add_warnings, check_fit_channels

    check_output(args.out, option="--out")
    data_warnings = check_fit_channels(args)
    model = model_from_args(args)
    progress = None if (args.quiet or not sys.stderr.isatty()) else _Progress(sys.stderr)
    paths = args.path[0] if len(args.path) == 1 else list(args.path)
    weights = args.test_weights
    if weights is not None and not isinstance(weights, list):
        weights = [weights]
    try:
        result = calibrate(
            paths, model, test_weights=weights, channel=args.channel, channel2=args.channel2, unit=args.unit,
            mass_kg=args.mass_kg, speed_kmh=args.speed_kmh, mass2_kg=args.mass2_kg,
            speed2_kmh=args.speed2_kmh, filter=args.filter, objective=args.objective,
            weights=args.weights, window=args.window, optimizer=args.optimizer,
            seed=args.seed, settings=args.settings, bounds=args.bounds, fixed=args.fix,
            free_line_ends=args.free_line_ends, scheme=args.scheme, progress=progress,
            static_crush_m=args.static_crush_m)
    finally:
        if progress is not None:
            progress.close()
    data = add_warnings(result.to_dict(), data_warnings)
    write_json_atomic(args.out, data)
    for note in data.get("warnings") or ():
        print(f"crashlpm fit: warning: {note}", file=sys.stderr)
    if args.json:
        print_json(data)
    else:
        mt, mm = result.metrics_test, result.metrics_model
        print(f"{result.model} fitted with {result.optimizer} (seed {result.seed}): cost "
              f"{result.cost:.6g}, {result.nfev} evaluations, {result.elapsed_s:.2f} s "
              f"({result.kernel_s:.2f} s in the kernel), {result.termination}")
        keys = [(k, heading(k)) for k in FIT_SUMMARY_KEYS]
        tests = result.data.get("tests") or []
        if len(tests) > 1:
            heads, cells = [""], [[lab] for _k, lab in keys]
            for i, t in enumerate(tests, start=1):
                heads += [f"test {i} ({t['speed_kmh']:.4g} km/h)", "model"]
                for row, (k, _lab) in zip(cells, keys):
                    row += [t["metrics_test"].get(k), (t["metrics_model"] or {}).get(k)]
            print(format_table(heads, cells, align="l" + "r" * (len(heads) - 1)))
        else:
            print(format_table(["", "test", "model"],
                               [[lab, mt.get(k), mm.get(k)] for k, lab in keys], align="lrr"))
        if result.metrics_test2 is not None and not result.data.get("occupant"):
            t2, m2 = result.metrics_test2, result.metrics_model2 or {}
            body = get_model_bodies(result)
            print()
            print(format_table([body, "test", "model"],
                               [[lab, t2.get(k), m2.get(k)] for k, lab in keys], align="lrr"))
        occ = result.data.get("occupant")
        if occ:
            print()
            print(format_table(["occupant", "test", "model"],
                               [[lab, occ["test"].get(k), occ["model"].get(k)]
                                for k, lab in _OCCUPANT_ROWS], align="lrr"))
        modes = result.data.get("modes")
        if modes:
            print()
            print(format_table(["mode", "omega (rad/s)", "f (Hz)", "damping ratio"],
                               [[i + 1, w, w / (2 * math.pi), z] for i, (w, z) in
                                enumerate(zip(modes["natural_frequencies_rad_s"],
                                              modes["damping_ratios"]))], align="rrrr"))
        _print_averages(result.data)
        rule = result.data.get("ensemble_rule")
        if rule:
            print(f"ensemble: {len(result.ensemble or [])} parameter sets within cost "
                  f"{rule['threshold']:.6g} ({rule['factor']:.3g} x the best; likelihood "
                  f"ratio, N_eff {rule['n_eff']:.3g})")
        for w in result.warnings:
            print(f"warning: {w}")
        print(f"fit written to {args.out}")
    if not result.success and result.status != 1:
        # no usable result (no finite cost, or the best run diverged): the work failed.
        # A search stopped at its budget (status 1) with a usable run is a fit: its
        # file says so ("success": false, "status": 1) and its warnings say why.
        print(f"crashlpm fit: the fit failed: {result.message}; the fit file is written "
              f"with \"success\": false", file=sys.stderr)
        return 1
    return 0
