"""The validation harness: calibrate crashlpm on reference tests, predict, compare.

One function, :func:`calibrate_on`, does "calibrate this model on these
tests" through crashlpm's public front doors, so that new models, options
and multi-test fits run here as soon as crashlpm has them:

- one test, ``backend="api"``: ``crashlpm.calibrate.session.fit_test``
  (what ``crashlpm fit`` runs);
- several tests: the top-level ``crashlpm.calibrate(paths, model, ...)``
  when crashlpm has it, else ``crashlpm fit P1 P2 ... --speed-kmh 48,64``
  when the command takes several paths, else :class:`NotAvailable`;
- ``backend="cli"``: always the ``crashlpm fit`` and ``crashlpm predict
  --json`` commands (the stable contract of SPEC.md).

A model is written ``NAME[:KEY=VALUE,...]``: keys that are calibration
options (:data:`FIT_KEYS`) go to the fit, the others are model options
(``kelvin-piecewise:unloading=plastic,breakpoints=3``); ``forms=true`` fits the
ensemble's other model forms too (:mod:`crashlpm.calibrate.forms`). ``damping_max=C``
bounds every damping parameter ``c``, ``c1``, ``c2``, ... of the model to
``[0, C]`` N s/m (the "best configuration" of the earlier single-reference
study was ``damping_max=3000`` with plastic unloading). ``channel2=2`` gives
a two-body model the second column of the test: the engine's accelerometer
of the references with an engine (``body-engine:channel2=2``).
"""

from __future__ import annotations

import functools
import inspect
import json
import math
import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

#: calibration options a model spec may carry (the rest are model options)
FIT_KEYS = ("optimizer", "objective", "window", "filter", "scheme", "free_line_ends",
            "damping_max", "channel2", "ensemble", "forms")
SPEEDS_KMH = (40.0, 48.0, 56.0, 64.0, 72.0)
#: the calibration configurations: name -> speeds of the calibration tests, km/h
CONFIGS = {"1@56": (56.0,), "2@48+64": (48.0, 64.0), "3@40+56+72": (40.0, 56.0, 72.0)}
#: metrics compared with the reference's truth (keys of prediction rows and truths;
#: ``permanent_crush_m`` only where the prediction rows carry it)
COMPARED = ("max_crush_m", "time_of_max_crush_s", "asi", "rebound_velocity_mps",
            "permanent_crush_m")


class NotAvailable(RuntimeError):
    """This crashlpm cannot run the configuration (e.g. no multi-test fit yet)."""


def _value(text: str):
    low = text.lower()
    if low in ("none", "null"):
        return None
    if low in ("true", "false"):
        return low == "true"
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


@dataclass(frozen=True)
class ModelSpec:
    """A crashlpm model, its options and the calibration options of a run."""

    name: str
    options: dict = field(default_factory=dict)
    fit: dict = field(default_factory=dict)
    text: str = ""

    @classmethod
    def parse(cls, text: str) -> ModelSpec:
        name, _, rest = text.partition(":")
        opts, fit = {}, {}
        for item in filter(None, rest.split(",")):
            key, eq, val = item.partition("=")
            if not eq:
                raise ValueError(f"model spec {text!r}: expected KEY=VALUE, got {item!r}")
            (fit if key in FIT_KEYS else opts)[key] = _value(val)
        return cls(name=name, options=opts, fit=fit, text=text)

    @property
    def label(self) -> str:
        return self.text or self.name


@dataclass(frozen=True)
class TestFile:
    """A reference test on disk and the options a fit of it needs."""

    path: str
    options: dict


def _front():
    """crashlpm's calibration front door and the keywords it takes.

    The top-level ``crashlpm.calibrate`` may be a thin ``(*args, **kwargs)``
    wrapper; the keywords are read from ``crashlpm.calibrate.front.calibrate``
    (the function it runs) where that exists.
    """
    import crashlpm

    front = getattr(crashlpm, "calibrate", None)
    if not callable(front):
        from crashlpm.calibrate.session import fit_test as front
    try:
        from crashlpm.calibrate.front import calibrate as target
    except ImportError:
        target = front
    try:
        params = inspect.signature(target).parameters
    except (TypeError, ValueError):
        return front, None
    if any(p.kind == p.VAR_KEYWORD for p in params.values()) and len(params) <= 3:
        return front, None
    return front, set(params)


def _model(spec: ModelSpec, tests: int = 1):
    """The model ``crashlpm fit --model NAME --option ... PATH x tests`` fits: the
    spec's options over the model's fit defaults (``crashlpm.models.FIT_DEFAULTS``,
    for several tests ``FIT_DEFAULTS_SEVERAL_TESTS``) that they leave open."""
    from crashlpm.models import get_model

    try:
        from crashlpm.models import fit_default_options
    except ImportError:  # a crashlpm without fit defaults
        return get_model(spec.name, **spec.options)
    defaults = fit_default_options(spec.name, spec.options, tests=tests)
    return get_model(spec.name, **{**defaults, **spec.options})


def _api_fit_one(test: TestFile, spec: ModelSpec, seed: int, settings: dict | None) -> dict:
    front, accepted = _front()
    opts = {k: v for k, v in test.options.items() if accepted is None or k in accepted}
    model = _model(spec)
    kw = {**opts, **_fit_kwargs(spec, model)}
    res = front(test.path, model, seed=seed, settings=settings, **kw)
    return res.to_dict()


def _fit_kwargs(spec: ModelSpec, model) -> dict:
    """The spec's calibration options, ``damping_max`` turned into bounds."""
    fit = dict(spec.fit)
    forms = fit.pop("forms", None)
    if forms is not None and fit.get("ensemble", True) is not False:
        fit["ensemble"] = {"forms": bool(forms)}  # the ensemble's other model forms
    c_max = fit.pop("damping_max", None)
    if c_max is not None:
        fit["bounds"] = {p.name: (0.0, float(c_max)) for p in model.specs
                         if p.name.rstrip("0123456789") == "c"}
    return fit


def _api_fit_many(tests, spec: ModelSpec, seed: int, settings: dict | None) -> dict:
    front, accepted = _front()
    if accepted is not None and "test_weights" not in accepted:
        raise NotAvailable("no crashlpm.calibrate(paths, model, ...)")
    per = {k: [t.options[k] for t in tests] for k in ("mass_kg", "speed_kmh", "static_crush_m")
           if all(k in t.options for t in tests)}
    per = {k: v for k, v in per.items() if accepted is None or k in accepted}
    model = _model(spec, len(tests))
    fit = front([t.path for t in tests], model,
                channel=tests[0].options["channel"], unit=tests[0].options["unit"],
                seed=seed, settings=settings, **{**per, **_fit_kwargs(spec, model)})
    return fit.to_dict()


def _cli(args: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "crashlpm", *args], capture_output=True,
                          text=True, check=False, env=os.environ.copy())


@functools.cache
def _fit_help() -> str:
    return _cli(["fit", "--help"]).stdout


def cli_takes_several_paths() -> bool:
    """Whether ``crashlpm fit`` accepts several test paths."""
    out = _fit_help()
    return "PATH [PATH ...]" in out or "PATH ..." in out


def _fmt(v) -> str:
    return "none" if v is None else str(v)


def _cli_fit(tests, spec: ModelSpec, seed: int, settings: dict | None) -> dict:
    if len(tests) > 1 and not cli_takes_several_paths():
        raise NotAvailable("crashlpm fit takes one PATH")
    o = tests[0].options
    args = ["fit", *[t.path for t in tests], "--model", spec.name, "--seed", str(seed),
            "--channel", str(o["channel"]), "--unit", o["unit"], "--quiet",
            "--mass-kg", ",".join(f"{t.options['mass_kg']:g}" for t in tests),
            "--speed-kmh", ",".join(f"{t.options['speed_kmh']:g}" for t in tests)]
    for key in ("channel2", "mass2_kg", "speed2_kmh"):
        if key in o and key not in spec.fit:
            args += ["--" + key.replace("_", "-"), f"{o[key]:g}"]
    if "static_crush_m" in o and "--static-crush-m" in _fit_help():
        args += ["--static-crush-m", ",".join(f"{t.options['static_crush_m']:.4f}"
                                              for t in tests)]
    for k, v in spec.options.items():
        args += ["--option", f"{k}={_fmt(v)}"]
    fit = dict(spec.fit)
    if fit.pop("forms", None):
        raise NotAvailable("crashlpm fit has no option for the ensemble's other model forms")
    if "damping_max" in fit:
        bounds = _fit_kwargs(spec, _model(spec, len(tests)))["bounds"]
        del fit["damping_max"]
        args += ["--bounds", ",".join(f"{k}={lo:g}:{hi:g}" for k, (lo, hi) in bounds.items())]
    for k, v in fit.items():
        flag = "--" + k.replace("_", "-")
        args += [flag] if v is True else ([] if v is False else [flag, _fmt(v)])
    if settings:
        args += ["--settings", ",".join(f"{k}={v}" for k, v in settings.items())]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "fit.json"
        r = _cli([*args, "--out", str(out)])
        if r.returncode != 0:
            raise RuntimeError(f"crashlpm fit exited {r.returncode}: {r.stderr.strip()}")
        return json.loads(out.read_text())


def calibrate_on(tests: list[TestFile], spec: ModelSpec, *, seed: int = 0,
                 settings: dict | None = None, backend: str = "api") -> dict:
    """Calibrate ``spec`` on ``tests``; the fit file's content (a dict).

    Raises :class:`NotAvailable` when this crashlpm cannot fit several tests.
    """
    if backend == "cli":
        return _cli_fit(tests, spec, seed, settings)
    if len(tests) == 1:
        return _api_fit_one(tests[0], spec, seed, settings)
    try:
        return _api_fit_many(tests, spec, seed, settings)
    except NotAvailable:
        return _cli_fit(tests, spec, seed, settings)


def predict_at(fit: dict, speeds_kmh, *, backend: str = "api") -> list[dict]:
    """Prediction rows (``crashlpm predict --json``'s) at ``speeds_kmh``."""
    if backend == "cli":
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "fit.json"
            path.write_text(json.dumps(fit))
            r = _cli(["predict", str(path), "--speeds-kmh",
                      ",".join(f"{v:g}" for v in speeds_kmh), "--json"])
            if r.returncode != 0:
                raise RuntimeError(f"crashlpm predict exited {r.returncode}: {r.stderr.strip()}")
            return json.loads(r.stdout)["rows"]
    from crashlpm.predict import predict

    return [row.to_dict() for row in predict(fit, speeds_kmh=list(speeds_kmh)).rows]


def kappa_scan(fit: dict, speeds_kmh, kappas, truths: dict) -> dict:
    """The band of Cm at each speed for each form coefficient ``kappa`` of the
    model-form allowance in place of crashlpm's own
    (``crashlpm.predict.allowance.FORM_COEFFICIENTS``), on the same fit:
    ``{"0.25": {"inside": [True, ...], "width": [m, ...]}, ...}`` in the order of
    ``speeds_kmh`` (None where a row has no band)."""
    from crashlpm.predict import band, predict

    own = band.form_coefficient
    out = {}
    try:
        for kappa in kappas:
            band.form_coefficient = lambda *_a, k=float(kappa), **_kw: k
            inside, width = [], []
            for r in predict(fit, speeds_kmh=list(speeds_kmh)).rows:
                lo_hi = (r.to_dict().get("band") or {}).get("max_crush_m")
                if lo_hi is None or None in lo_hi:
                    inside.append(None)
                    width.append(None)
                    continue
                ref = float(truths[float(r.speed_kmh)]["max_crush_m"])
                inside.append(bool(float(lo_hi[0]) <= ref <= float(lo_hi[1])))
                width.append(float(lo_hi[1]) - float(lo_hi[0]))
            out[f"{float(kappa):g}"] = {"inside": inside, "width": width}
    finally:
        band.form_coefficient = own
    return out


def band_scan(fit: dict, speeds_kmh, rules: dict, truths: dict) -> dict:
    """The band of every compared metric at each speed under each of ``rules``
    (``{label: crashlpm.predict.band.BandRule}``) on the same fit, without fitting
    again: ``{label: [{"speed_kmh", <metric>: {"inside", "width", "low", "high"}}, ...]}``
    (a metric without a band: None)."""
    from crashlpm.calibrate import Fit
    from crashlpm.predict import predict
    from crashlpm.predict.band import with_band
    from crashlpm.predict.sweep import run_members

    fi = Fit.from_dict(fit)
    speeds = [float(v) for v in speeds_kmh]
    base = predict(fi, speeds_kmh=speeds, band=False)
    grid = [(fi.mass_kg, v) for v in speeds]
    from crashlpm.predict.envelope import tested_crush

    opts = {"extrapolation": base.extrapolation, "duration_s": base.duration_s,
            "scheme": base.scheme, "dt_s": base.dt_s, "tested_crush_m": tested_crush(fi)}
    out, runs = {}, {}
    for label, rule in rules.items():
        key = (rule.forms, rule.cost_ratio)
        if fi.ensemble and key not in runs:
            runs[key] = run_members(base, fi, grid, opts, rule=rule)
        p = with_band(base, fi, grid, opts, rule=rule, runs=runs.get(key)) \
            if fi.ensemble else base
        rows = []
        for r in p.rows:
            item = {"speed_kmh": r.speed_kmh, "envelope": r.envelope,
                    "clipped": list(r.band_clipped)}
            truth = truths[float(r.speed_kmh)]
            for key in COMPARED:
                lo_hi = (r.band or {}).get(key)
                if key not in truth or lo_hi is None or None in lo_hi:
                    item[key] = None
                    continue
                lo, hi = float(lo_hi[0]), float(lo_hi[1])
                item[key] = {"inside": bool(lo <= float(truth[key]) <= hi),
                             "width": hi - lo, "low": lo, "high": hi}
            rows.append(item)
        out[label] = rows
    return out


def _num(x) -> float:
    return float("nan") if x is None else float(x)


def compare(rows: list[dict], truths: dict) -> list[dict]:
    """Per speed: prediction, truth, error and band membership of each compared metric.

    ``inside`` and ``width`` (the band's ``high - low``) are None where the
    row has no band for that metric; ``inside_ensemble`` and
    ``width_ensemble`` the same of the ensemble's range alone
    (``band_ensemble``, before the model-form allowance), and
    ``ensemble_range`` that range, where the row has it.
    """
    out = []
    for row in rows:
        truth = truths[float(row["speed_kmh"])]
        band = row.get("band") or {}
        ens = row.get("band_ensemble") or {}
        item = {"speed_kmh": float(row["speed_kmh"]), "warnings": len(row.get("warnings", []))}
        for key in COMPARED:
            if key not in truth:
                continue
            pred, ref = _num(row.get(key)), float(truth[key])
            lo_hi = band.get(key)
            inside = width = None
            if lo_hi is not None and None not in lo_hi:
                inside = bool(float(lo_hi[0]) <= ref <= float(lo_hi[1]))
                width = float(lo_hi[1]) - float(lo_hi[0])
            item[key] = {"pred": pred, "ref": ref, "error": pred - ref, "inside": inside,
                         "width": width}
            e = ens.get(key)
            if e is not None and None not in e:
                item[key]["inside_ensemble"] = bool(float(e[0]) <= ref <= float(e[1]))
                item[key]["width_ensemble"] = float(e[1]) - float(e[0])
                item[key]["ensemble_range"] = [float(e[0]), float(e[1])]
        out.append(item)
    return out


def evaluate(task: dict) -> dict:
    """One (reference, model, configuration, seed): calibrate, predict, compare.

    ``task`` holds ``ref``, ``model`` (spec text), ``config``, ``seed``,
    ``tests`` (list of ``{"path", "options"}``), ``truths`` (speed -> truth),
    ``settings``, ``backend`` and optionally ``kappas`` (form coefficients to
    scan the band's allowance over: :func:`kappa_scan`, the result's
    ``kappa_scan``). Never raises: a failure is a status.
    """
    import time

    spec = ModelSpec.parse(task["model"])
    tests = [TestFile(**t) for t in task["tests"]]
    base = {k: task[k] for k in ("ref", "model", "config", "seed")}
    start, cpu = time.perf_counter(), time.process_time()
    try:
        fit = calibrate_on(tests, spec, seed=task["seed"], settings=task.get("settings"),
                           backend=task.get("backend", "api"))
        fit_cpu_s = time.process_time() - cpu
        rows = predict_at(fit, SPEEDS_KMH, backend=task.get("backend", "api"))
    except NotAvailable as exc:
        return {**base, "status": "skipped", "note": str(exc)}
    except Exception as exc:  # a failed fit is a result of the validation, not a crash
        return {**base, "status": "failed", "note": f"{type(exc).__name__}: {exc}"}
    cost = fit.get("cost")
    extra = {}
    if task.get("kappas") and task.get("backend", "api") == "api":
        extra["kappa_scan"] = kappa_scan(fit, SPEEDS_KMH, task["kappas"],
                                         {float(k): v for k, v in task["truths"].items()})
    if task.get("keep_fit"):  # the fit itself, to recompute its bands under other rules
        extra["fit"] = {k: v for k, v in fit.items() if k not in ("test_pulse", "history")}
        ens = fit.get("ensemble_rule") or {}
        extra["forms_elapsed_s"] = ens.get("forms_elapsed_s")
    return {**base, **extra, "status": "ok", "cost": None if cost is None else float(cost),
            "elapsed_s": time.perf_counter() - start,
            # CPU of this process (the API backend; the CLI's fit runs in a child)
            "fit_cpu_s": fit_cpu_s, "cpu_s": time.process_time() - cpu,
            "tests": len(fit.get("tests") or []) or len(tests),
            "ensemble_members": len(fit.get("ensemble") or []),
            "has_band": any("band" in r for r in rows),
            "rows": compare(rows, {float(k): v for k, v in task["truths"].items()})}


def finite(x) -> bool:
    return x is not None and math.isfinite(x)
